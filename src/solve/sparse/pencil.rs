//! The pencil `(K, M)` on the sparse path: input checks (size, finite values, both triangles
//! stored and equal), the lower-triangular union pattern of `K − sM`, one symbolic analysis
//! (AMD ordering, supernodes) shared by every numeric factorization, the factorizations (`LLᵀ`
//! for a definite shift, intranodal Bunch–Kaufman `LBLᵀ` for an indefinite one, `LDLᵀ` for the
//! inertia count) and the products `Kx`, `Mx`.
//!
//! Inertia (Sylvester's law of inertia): the signs of the pivots of `K − sM = P L D Lᵀ Pᵀ`
//! (1 × 1, or 2 × 2 blocks for `LBLᵀ`). For `K`, `M` positive semi-definite without a common
//! null vector, the number of negative pivots equals the number of finite eigenvalues below `s`
//! (Bathe, *Finite Element Procedures*, 2nd ed., §11.4.3, Sturm sequence property); massless
//! DOFs (`λ = ∞`) stay on the positive side.
//!
//! Ordering, measured on the 6-DOF Kronecker shell pencil: AMD on the DOF graph gave the same
//! factor size as an ideal geometric nested dissection (straight separators; 1 % fewer
//! nonzeros, 10–15 % slower numeric factorization, equal solve time at 100k–300k DOFs), and
//! 15 % less fill than AMD on the compressed node graph; so faer's AMD is used as is.

use super::super::SolveError;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::ldlt::factor::LdltRegularization;
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::perm::PermRef;
use faer::reborrow::*;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, IntranodeLbltRef, LltRef,
    SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Conj, MatMut, MatRef, Par, Side};
use std::borrow::Cow;

/// Relative asymmetry `|a_ij − a_ji|` tolerated in the input (assembly round-off).
const SYMMETRY_TOLERANCE: f64 = 1e-10;

/// Counts of negative, zero and positive pivots of `K − sM`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Inertia {
    pub negative: usize,
    pub zero: usize,
    pub positive: usize,
}

/// A numeric factorization of `K − sM` on the shared symbolic structure.
pub enum Factor {
    /// Cholesky `LLᵀ` (the shift lies below the spectrum).
    Llt { values: Vec<f64> },
    /// Intranodal Bunch–Kaufman `LBLᵀ` (indefinite shift).
    Lblt {
        values: Vec<f64>,
        subdiag: Vec<f64>,
        perm_fwd: Vec<usize>,
        perm_inv: Vec<usize>,
    },
}

/// `K`, `M` and the shared symbolic factorization of `K − sM`.
pub struct Pencil<'a> {
    pub k: SparseColMatRef<'a, usize, f64>,
    pub m: SparseColMatRef<'a, usize, f64>,
    n: usize,
    /// Lower triangle of the union pattern (sorted, diagonal first), values of `K` and `M`.
    pattern: SymbolicSparseColMat<usize>,
    k_lower: Vec<f64>,
    m_lower: Vec<f64>,
    symbolic: SymbolicCholesky<usize>,
    par: Par,
    /// Wall time of the ordering and symbolic factorization (part of [`Pencil::new`]).
    pub symbolic_time: std::time::Duration,
}

/// Column `j` of a CSC matrix as (row indices, values); honours `col_nnz`.
fn column<'b>(a: SparseColMatRef<'b, usize, f64>, j: usize) -> (&'b [usize], &'b [f64]) {
    let range = a.symbolic().col_range(j);
    (&a.symbolic().row_idx()[range.clone()], &a.val()[range])
}

/// Lower triangle (`i ≥ j`) and transposed strict upper triangle of `a`, both as sorted
/// per-column lists, for the symmetry check and the union pattern.
fn split_triangles(a: SparseColMatRef<'_, usize, f64>) -> (Csc, Csc) {
    let n = a.ncols();
    // Both triangles stored: about half the entries, plus the diagonal, are in the lower one.
    let mut lower = Csc::with_capacity(n, a.val().len() / 2 + n);
    let mut upper_count = vec![0usize; n + 1];
    let mut buf: Vec<(usize, f64)> = Vec::new();
    for j in 0..n {
        let (rows, vals) = column(a, j);
        buf.clear();
        for (&i, &v) in rows.iter().zip(vals) {
            if i >= j {
                buf.push((i, v));
            } else {
                upper_count[i + 1] += 1;
            }
        }
        buf.sort_by_key(|e| e.0);
        lower.push_column_summing(&buf);
    }
    // Counting sort of the strict upper entries (i, j), i < j, into column i, row j: rows come
    // in increasing j, so every column is sorted.
    for i in 0..n {
        upper_count[i + 1] += upper_count[i];
    }
    let total = upper_count[n];
    let mut fill = upper_count.clone();
    let mut rows = vec![0usize; total];
    let mut vals = vec![0.0; total];
    for j in 0..n {
        let (r, v) = column(a, j);
        for (&i, &x) in r.iter().zip(v) {
            if i < j {
                rows[fill[i]] = j;
                vals[fill[i]] = x;
                fill[i] += 1;
            }
        }
    }
    let mut upper_t = Csc::with_capacity(n, total);
    for i in 0..n {
        buf.clear();
        buf.extend((upper_count[i]..upper_count[i + 1]).map(|p| (rows[p], vals[p])));
        upper_t.push_column_summing(&buf);
    }
    (lower, upper_t)
}

/// Minimal owned CSC builder.
struct Csc {
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    val: Vec<f64>,
}

impl Csc {
    /// An empty matrix of `n` columns with room for `entries` entries.
    fn with_capacity(n: usize, entries: usize) -> Self {
        let mut col_ptr = Vec::with_capacity(n + 1);
        col_ptr.push(0);
        Self {
            col_ptr,
            row_idx: Vec::with_capacity(entries),
            val: Vec::with_capacity(entries),
        }
    }

    /// Appends a column given sorted `(row, value)` pairs, summing duplicates.
    fn push_column_summing(&mut self, entries: &[(usize, f64)]) {
        let start = self.row_idx.len();
        for &(i, v) in entries {
            if self.row_idx.len() > start && self.row_idx[self.row_idx.len() - 1] == i {
                let last = self.val.len() - 1;
                self.val[last] += v;
            } else {
                self.row_idx.push(i);
                self.val.push(v);
            }
        }
        self.col_ptr.push(self.row_idx.len());
    }

    fn col(&self, j: usize) -> (&[usize], &[f64]) {
        let r = self.col_ptr[j]..self.col_ptr[j + 1];
        (&self.row_idx[r.clone()], &self.val[r])
    }
}

/// Checks that `a` is square of size `n`, finite, and stored with both triangles equal.
/// Returns its lower triangle.
fn checked_lower(a: SparseColMatRef<'_, usize, f64>, name: &str) -> Result<(Csc, f64), SolveError> {
    if a.val().iter().any(|v| !v.is_finite()) {
        return Err(SolveError::NonFinite);
    }
    let (lower, upper_t) = split_triangles(a);
    let max_abs = lower.val.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let n = a.ncols();
    for j in 0..n {
        let (lr, lv) = lower.col(j);
        let (ur, uv) = upper_t.col(j);
        // Walk both sorted lists; the diagonal (only in `lower`) has no counterpart.
        let (mut p, mut q) = (0, 0);
        while p < lr.len() || q < ur.len() {
            let (row, lo, up) = match (lr.get(p), ur.get(q)) {
                (Some(&i), Some(&r)) if i == r => {
                    p += 1;
                    q += 1;
                    (i, lv[p - 1], uv[q - 1])
                }
                (Some(&i), Some(&r)) if i < r => {
                    p += 1;
                    (i, lv[p - 1], 0.0)
                }
                (Some(&i), None) => {
                    p += 1;
                    (i, lv[p - 1], 0.0)
                }
                (_, Some(&r)) => {
                    q += 1;
                    (r, 0.0, uv[q - 1])
                }
                (None, None) => break,
            };
            if row == j {
                continue;
            }
            let tol = SYMMETRY_TOLERANCE * (lo.abs() + up.abs()) + 1e-14 * max_abs;
            if (lo - up).abs() > tol {
                return Err(SolveError::InvalidInput(format!(
                    "{name} is not symmetric (both triangles must be stored): entry ({row}, {j}) \
                     = {lo:e} but ({j}, {row}) = {up:e}"
                )));
            }
        }
    }
    Ok((lower, max_abs))
}

impl<'a> Pencil<'a> {
    /// Checks the input, builds the union pattern and runs the symbolic analysis.
    pub fn new(
        k: SparseColMatRef<'a, usize, f64>,
        m: SparseColMatRef<'a, usize, f64>,
        par: Par,
    ) -> Result<Self, SolveError> {
        let n = k.nrows();
        if k.ncols() != n || m.nrows() != n || m.ncols() != n {
            return Err(SolveError::InvalidInput(format!(
                "K is {}×{} and M is {}×{}: both must be square and of the same size",
                k.nrows(),
                k.ncols(),
                m.nrows(),
                m.ncols()
            )));
        }
        if n == 0 {
            return Err(SolveError::Empty);
        }
        let (kl, _) = checked_lower(k, "K")?;
        let (ml, _) = checked_lower(m, "M")?;
        // Union of the two lower patterns, diagonal always present.
        let mut col_ptr = Vec::with_capacity(n + 1);
        col_ptr.push(0usize);
        let mut row_idx = Vec::with_capacity(kl.row_idx.len() + n);
        let mut k_lower = Vec::with_capacity(kl.row_idx.len() + n);
        let mut m_lower = Vec::with_capacity(kl.row_idx.len() + n);
        for j in 0..n {
            let (kr, kv) = kl.col(j);
            let (mr, mv) = ml.col(j);
            let (mut p, mut q) = (0, 0);
            let mut diagonal_seen = false;
            loop {
                let next_k = kr.get(p).copied().unwrap_or(usize::MAX);
                let next_m = mr.get(q).copied().unwrap_or(usize::MAX);
                let row = next_k.min(next_m);
                if !diagonal_seen && j < row {
                    row_idx.push(j);
                    k_lower.push(0.0);
                    m_lower.push(0.0);
                    diagonal_seen = true;
                    continue;
                }
                if row == usize::MAX {
                    break;
                }
                diagonal_seen |= row == j;
                let kval = if next_k == row {
                    p += 1;
                    kv[p - 1]
                } else {
                    0.0
                };
                let mval = if next_m == row {
                    q += 1;
                    mv[q - 1]
                } else {
                    0.0
                };
                row_idx.push(row);
                k_lower.push(kval);
                m_lower.push(mval);
            }
            col_ptr.push(row_idx.len());
        }
        let pattern = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        let params = CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
            ..Default::default()
        };
        let t_symbolic = std::time::Instant::now();
        let symbolic = factorize_symbolic_cholesky(
            pattern.as_ref(),
            Side::Lower,
            SymmetricOrdering::Amd,
            params,
        )
        .map_err(|e| SolveError::NotConverged(format!("symbolic factorization failed: {e:?}")))?;
        Ok(Self {
            k,
            m,
            n,
            pattern,
            k_lower,
            m_lower,
            symbolic,
            par,
            symbolic_time: t_symbolic.elapsed(),
        })
    }

    pub fn dim(&self) -> usize {
        self.n
    }

    /// Number of nonzeros of the factor (memory: 8 bytes each).
    pub fn factor_len(&self) -> usize {
        self.symbolic.len_val()
    }

    /// `‖K‖_F / ‖M‖_F`: a scale of the upper spectrum (rad²/s²), used to pick the default shift.
    /// (1 when either matrix is zero.) Same definition as [`crate::solve::spectrum_scale`].
    pub fn spectral_scale(&self) -> f64 {
        super::super::spectrum_scale(self.k, self.m).unwrap_or(1.0)
    }

    /// Number of DOFs with a positive mass diagonal: an upper bound on the number of finite
    /// eigenvalues (a PSD matrix with `M_ii = 0` has a zero row `i`).
    pub fn dofs_with_mass(&self) -> usize {
        (0..self.n)
            .filter(|&j| {
                // The diagonal is the first entry of each sorted lower column.
                self.m_lower[self.pattern.col_range(j).start] > 0.0
            })
            .count()
    }

    /// Values of `K − sM` on the lower union pattern.
    fn shifted(&self, s: f64) -> Vec<f64> {
        self.k_lower
            .iter()
            .zip(&self.m_lower)
            .map(|(&kv, &mv)| kv - s * mv)
            .collect()
    }

    /// Cholesky of `K − sM`; `None` when a pivot is not positive.
    pub fn factor_llt(&self, s: f64) -> Option<Factor> {
        let a_values = self.shifted(s);
        let a = SparseColMatRef::new(self.pattern.as_ref(), &a_values);
        let mut values = vec![0.0; self.symbolic.len_val()];
        let req = self
            .symbolic
            .factorize_numeric_llt_scratch::<f64>(self.par, Default::default());
        let mut mem = MemBuffer::new(req);
        let ok = self
            .symbolic
            .factorize_numeric_llt(
                &mut values,
                a,
                Side::Lower,
                LltRegularization::default(),
                self.par,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .is_ok();
        if !ok {
            return None;
        }
        // A pivot that kept only round-off of its diagonal (`L_jj² / A_jj ≤ 10³ ε`) means a
        // direction with neither stiffness nor mass (or the shift on an eigenvalue): treat it
        // as a failed factorization. Legitimate near-rigid pivots keep ~|σ|/‖K‖ of it.
        let piv = self.pivots(&values, true);
        let perm = self.symbolic.perm();
        let singular = (0..self.n).any(|j| {
            let i = perm.as_ref().map_or(j, |p| p.arrays().0[j]);
            let d = a_values[self.pattern.col_range(i).start];
            piv[j].partial_cmp(&(1e3 * f64::EPSILON * d)) != Some(std::cmp::Ordering::Greater)
        });
        (!singular).then_some(Factor::Llt { values })
    }

    /// Intranodal Bunch–Kaufman `LBLᵀ` of `K − sM` (any symmetric matrix).
    pub fn factor_lblt(&self, s: f64) -> Factor {
        let a_values = self.shifted(s);
        let a = SparseColMatRef::new(self.pattern.as_ref(), &a_values);
        let n = self.n;
        let mut values = vec![0.0; self.symbolic.len_val()];
        let mut subdiag = vec![0.0; n];
        let mut perm_fwd = vec![0usize; n];
        let mut perm_inv = vec![0usize; n];
        let req = self
            .symbolic
            .factorize_numeric_intranode_lblt_scratch::<f64>(self.par, Default::default());
        let mut mem = MemBuffer::new(req);
        self.symbolic.factorize_numeric_intranode_lblt(
            &mut values,
            &mut subdiag,
            &mut perm_fwd,
            &mut perm_inv,
            a,
            Side::Lower,
            self.par,
            MemStack::new(&mut mem),
            Default::default(),
        );
        Factor::Lblt {
            values,
            subdiag,
            perm_fwd,
            perm_inv,
        }
    }

    /// Pivots of a factorization in factor order: the diagonal of `D`/`B` (for `LLᵀ`, `L_jj²`).
    fn pivots(&self, values: &[f64], squared: bool) -> Vec<f64> {
        let mut diag = vec![0.0; self.n];
        if let SymbolicCholeskyRaw::Supernodal(sn) = self.symbolic.raw() {
            let begin = sn.supernode_begin();
            let end = sn.supernode_end();
            let cpv = sn.col_ptr_for_val();
            for s in 0..sn.n_supernodes() {
                let ncols = end[s] - begin[s];
                let nrows = (cpv[s + 1] - cpv[s]) / ncols.max(1);
                for j in 0..ncols {
                    diag[begin[s] + j] = values[cpv[s] + j * nrows + j];
                }
            }
        }
        if squared {
            for d in &mut diag {
                *d = *d * *d;
            }
        }
        diag
    }

    /// Inertia of a factored `K − sM` from its pivots (2 × 2 Bunch–Kaufman blocks included).
    pub fn inertia(&self, factor: &Factor) -> Inertia {
        match factor {
            Factor::Llt { values } => count_signs(&self.pivots(values, true), None),
            Factor::Lblt {
                values, subdiag, ..
            } => count_signs(&self.pivots(values, false), Some(subdiag)),
        }
    }

    /// Inertia of `K − sM` (the Sturm count): unpivoted supernodal `LDLᵀ` as in FE practice
    /// (Bathe §11.4.3), Bunch–Kaufman `LBLᵀ` if a pivot is exactly zero.
    pub fn inertia_at(&self, s: f64) -> Inertia {
        let a_values = self.shifted(s);
        let a = SparseColMatRef::new(self.pattern.as_ref(), &a_values);
        let mut values = vec![0.0; self.symbolic.len_val()];
        let req = self
            .symbolic
            .factorize_numeric_ldlt_scratch::<f64>(self.par, Default::default());
        let mut mem = MemBuffer::new(req);
        let ok = self
            .symbolic
            .factorize_numeric_ldlt(
                &mut values,
                a,
                Side::Lower,
                LdltRegularization::default(),
                self.par,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .is_ok();
        drop(a_values);
        if ok {
            count_signs(&self.pivots(&values, false), None)
        } else {
            drop(values);
            let f = self.factor_lblt(s);
            self.inertia(&f)
        }
    }

    /// A DOF with a zero row in both `K` and `M` (zero diagonals of PSD matrices) makes
    /// `K − σM` singular for every `σ`.
    pub fn check_unsupported_dofs(&self, shift: f64) -> Result<(), SolveError> {
        for j in 0..self.n {
            let p = self.pattern.col_range(j).start;
            if self.k_lower[p] <= 0.0 && self.m_lower[p] <= 0.0 {
                return Err(SolveError::NotPositiveDefinite { shift });
            }
        }
        Ok(())
    }

    /// `rhs ← (K − sM)⁻¹ rhs` with a factorization from this pencil, on the calling thread
    /// (callers split the columns across threads; the pencil's parallelism is for the
    /// factorizations).
    pub fn solve_in_place(&self, factor: &Factor, rhs: MatMut<'_, f64>, ws: &mut SolveWorkspace) {
        match factor {
            Factor::Llt { values } => {
                let stack = ws.stack(&self.symbolic, rhs.ncols(), Par::Seq);
                LltRef::new(&self.symbolic, values).solve_in_place_with_conj(
                    Conj::No,
                    rhs,
                    Par::Seq,
                    stack,
                );
            }
            Factor::Lblt {
                values,
                subdiag,
                perm_fwd,
                perm_inv,
            } => {
                let stack = ws.stack(&self.symbolic, rhs.ncols(), Par::Seq);
                let perm = PermRef::new_checked(perm_fwd, perm_inv, self.n);
                IntranodeLbltRef::new(&self.symbolic, values, subdiag, perm)
                    .solve_in_place_with_conj(Conj::No, rhs, Par::Seq, stack);
            }
        }
    }
}

/// Scratch memory of the solves, kept between calls (fresh `n × block` allocations cost a page
/// fault per 4 KiB every step).
#[derive(Default)]
pub struct SolveWorkspace {
    buffers: Vec<(usize, MemBuffer)>,
}

impl SolveWorkspace {
    fn stack(
        &mut self,
        symbolic: &SymbolicCholesky<usize>,
        ncols: usize,
        par: Par,
    ) -> &mut MemStack {
        let pos = match self.buffers.iter().position(|(c, _)| *c == ncols) {
            Some(p) => p,
            None => {
                let req = symbolic.solve_in_place_scratch::<f64>(ncols, par);
                self.buffers.push((ncols, MemBuffer::new(req)));
                self.buffers.len() - 1
            }
        };
        MemStack::new(&mut self.buffers[pos].1)
    }
}

/// Sylvester inertia from pivots; `subdiag[j] ≠ 0` marks a 2 × 2 block at `(j, j + 1)`.
fn count_signs(diag: &[f64], subdiag: Option<&[f64]>) -> Inertia {
    let mut inertia = Inertia {
        negative: 0,
        zero: 0,
        positive: 0,
    };
    let mut count = |v: f64| {
        if v > 0.0 {
            inertia.positive += 1;
        } else if v < 0.0 {
            inertia.negative += 1;
        } else {
            inertia.zero += 1;
        }
    };
    let n = diag.len();
    let mut j = 0;
    while j < n {
        let e = subdiag.map_or(0.0, |s| s[j]);
        if e != 0.0 && j + 1 < n {
            // [[a, e], [e, c]]: one eigenvalue of each sign iff det < 0.
            let (a, c) = (diag[j], diag[j + 1]);
            let det = a * c - e * e;
            if det < 0.0 {
                count(-1.0);
                count(1.0);
            } else if det > 0.0 {
                count(a);
                count(a);
            } else {
                count(0.0);
                count(a + c);
            }
            j += 2;
        } else {
            count(diag[j]);
            j += 1;
        }
    }
    inertia
}

/// `y ← A x` for a symmetric CSC matrix stored with both triangles: row `i` of `A` is column
/// `i`, so each output entry is a gather (dot product) over one column; up to eight
/// right-hand sides share one pass over the matrix.
pub fn sym_matmul(a: SparseColMatRef<'_, usize, f64>, x: MatRef<'_, f64>, mut y: MatMut<'_, f64>) {
    let cols = x.ncols();
    let mut c0 = 0;
    while c0 < cols {
        let width = (cols - c0).min(8);
        let xs: Vec<Cow<'_, [f64]>> = (c0..c0 + width).map(|c| col_slice(x, c)).collect();
        let xs: Vec<&[f64]> = xs.iter().map(|c| c.as_ref()).collect();
        match width {
            8 => gather::<8>(a, &xs, y.rb_mut(), c0),
            4..=7 => {
                gather::<4>(a, &xs[..4], y.rb_mut(), c0);
                for (w, xc) in xs[4..].iter().enumerate() {
                    gather::<1>(a, &[xc], y.rb_mut(), c0 + 4 + w);
                }
            }
            _ => {
                for (w, xc) in xs.iter().enumerate() {
                    gather::<1>(a, &[xc], y.rb_mut(), c0 + w);
                }
            }
        }
        c0 += width;
    }
}

fn gather<const W: usize>(
    a: SparseColMatRef<'_, usize, f64>,
    xs: &[&[f64]],
    mut y: MatMut<'_, f64>,
    c0: usize,
) {
    let n = a.ncols();
    let row_idx = a.symbolic().row_idx();
    let val = a.val();
    let xs: [&[f64]; W] = std::array::from_fn(|w| xs[w]);
    for i in 0..n {
        let range = a.symbolic().col_range(i);
        let mut acc = [0.0f64; W];
        for (&r, &v) in row_idx[range.clone()].iter().zip(&val[range]) {
            for w in 0..W {
                acc[w] += v * xs[w][r];
            }
        }
        for (w, &value) in acc.iter().enumerate() {
            y[(i, c0 + w)] = value;
        }
    }
}

/// `|A| |x|` column by column (the rounding scale of `A x`).
pub fn abs_matmul(a: SparseColMatRef<'_, usize, f64>, x: MatRef<'_, f64>, mut y: MatMut<'_, f64>) {
    let n = a.ncols();
    let row_idx = a.symbolic().row_idx();
    let val = a.val();
    for c in 0..x.ncols() {
        let xc = col_slice(x, c);
        for i in 0..n {
            let range = a.symbolic().col_range(i);
            let acc: f64 = row_idx[range.clone()]
                .iter()
                .zip(&val[range])
                .map(|(&r, &v)| (v * xc[r]).abs())
                .sum();
            y[(i, c)] = acc;
        }
    }
}

/// Column `c` of a view as a slice (borrowed when it is contiguous, as in faer's column-major
/// matrices).
fn col_slice<'b>(x: MatRef<'b, f64>, c: usize) -> Cow<'b, [f64]> {
    match x.col(c).try_as_col_major() {
        Some(col) => Cow::Borrowed(col.as_slice()),
        None => Cow::Owned(x.col(c).iter().copied().collect()),
    }
}
