//! Repeated eigen solves of pencils `(K, M)` that share one sparsity pattern: the lowest modes
//! of many designs of one topology (an optimiser's population), each solve a few milliseconds.
//!
//! Model: `K`, `M` symmetric, given by their lower triangles on one fixed CSC pattern (the
//! diagonal present in every column), `K − σM` positive definite for the shift `σ` used
//! (`σ = −10⁻¹⁰ ‖K‖_F/‖M‖_F`, the shared [`super::default_shift`] definition, so singular
//! `K` are allowed as on the other paths).
//!
//! What is reused across solves: the ordering and symbolic Cholesky factorization of the
//! pattern (computed once, [`FixedPatternEigen::new`]; a caller that numbers its DOFs in the
//! pattern's own fill-reducing order, [`FixedPatternEigen::ordering`], builds it with
//! [`FixedPatternEigen::new_ordered`] and no solve permutes the values or the right-hand
//! sides). Per solve: one numeric supernodal
//! `LLᵀ` of `K − σM`, then a **restarted block Krylov Rayleigh–Ritz** iteration on the
//! shift-invert operator `OP = (K − σM)⁻¹ M` (block Lanczos with explicit restarts; Grimes,
//! Lewis & Simon 1994; the subspace-iteration step of Bathe, *Finite Element Procedures*,
//! 2nd ed., §11.6.3, widened to [`KRYLOV_BLOCKS`] Krylov blocks): the basis
//! `[X, OP X, …, OP^(S−1) X]` is made M-orthonormal block by block (classical Gram–Schmidt,
//! then Cholesky QR), the operator is projected on it (`(MV)ᵀ OP V`, symmetric in the
//! M-inner product: no product with `K` is needed), the projected problem is solved densely,
//! and the `q` Ritz vectors of the largest `θ = 1/(λ − σ)` restart the next round as
//! `OP V y / θ` (purified: an image of `OP` carries no component in the null space of `M` —
//! drilling and rotational DOFs without inertia — which `V y` may; Ericsson & Ruhe, *Math.
//! Comp.* 35, 1980). A plain subspace iteration converges like `(λ_p/λ_{q+1})^k`, slowly when
//! the wing's membrane modes cluster just above the wanted ones; the Krylov blocks give the
//! polynomial acceleration of Lanczos instead. The Rayleigh–Ritz step is taken after every
//! block, not only before a restart: the operator relation `(K − σM) W = M V` gives each
//! purified Ritz vector `φ = W c` its `K` image `M V c + σ M W c` without a product with `K`,
//! hence an estimate of its residual from dense products with the stored `M V` and `M W`. The
//! estimate is only a trigger (it holds to the factor's backward error times `‖K‖/λ`, the
//! reason `K` images are not carried through the iteration): when every wanted pair's
//! estimate meets the tolerance, or before a restart, the wanted pairs are measured with
//! explicit products: their eigenvalues are the Rayleigh quotients `φᵀKφ / φᵀMφ`, and
//! the iteration stops when each pair's relative residual
//! `‖Kφ − λMφ‖ / max(‖Kφ‖, |λ|‖Mφ‖, λ₀‖Mφ‖)` (the shared definition,
//! [`super::residual_denominator`]) is at most the tolerance; the eigenvalue error is then of
//! the order of the residual squared times `λ / gap`.
//!
//! A start block close to the wanted modes — the modes of a neighbouring design of the same
//! topology — cuts the iteration count several times; it must not be deficient in a wanted
//! mode, so the caller adds a few other vectors. There is **no Sturm check** here: subspace
//! iteration cannot skip a mode the start block contains, but a start block orthogonal to a
//! low mode would miss it. Callers that need the guarantee check the final result with
//! [`super::solve`] (the full path with its Sturm count).

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::linalg::matmul::matmul;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky,
    SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Accum, Conj, Mat, MatMut, MatRef, Par, Side};
use nalgebra::DMatrix;

use super::SolveError;

/// Largest number of restarts before the solve reports non-convergence.
pub const MAX_ITERATIONS: usize = 100;

/// Largest number of blocks of the Krylov basis `[X, OP X, …]` before a restart (the pairs
/// are checked after every block). Measured on the stroke evaluation of the shipped actuator
/// (3 modes, 5-vector blocks, tolerance 1e-5), block solves per evaluation: 3 blocks 7.42,
/// 4 blocks 7.26, 6 blocks 7.38, 8 blocks 7.15 (checked only before a restart, 3 blocks:
/// 8.22); 4 is taken, the smallest basis within 2 % of the fewest solves (the dense projected
/// problem grows with the basis).
pub const KRYLOV_BLOCKS: usize = 4;

/// Columns of one pass of the symmetric sparse product.
const MUL_CHUNK: usize = 8;

/// Classical Gram–Schmidt passes per Krylov block. One: the Rayleigh–Ritz step projects the
/// mass too (`Vᵀ M V`, factored), so a basis that is not exactly M-orthonormal costs no
/// accuracy, and the pairs are checked with explicit products; a second pass was measured to
/// change neither the restart count nor the results on the shipped actuator.
const GS_PASSES: usize = 1;

/// Outcome of [`FixedPatternEigen::check`].
enum Checked {
    Converged(Box<FixedPatternSolution>),
    /// The wanted pairs' residuals, the Ritz vectors and their M image.
    Not(Vec<f64>, Mat<f64>, Mat<f64>),
}

/// The shared symbolic analysis of one lower-triangular pattern.
pub struct FixedPatternEigen {
    n: usize,
    pattern: SymbolicSparseColMat<usize>,
    /// The pattern's column pointers and row indices as `u32`, for the sparse products.
    col_ptr32: Vec<u32>,
    row_idx32: Vec<u32>,
    symbolic: SymbolicCholesky<usize>,
}

/// A symmetric matrix by its lower triangle: CSC with the diagonal first in each column.
#[derive(Clone, Copy)]
struct Lower<'a> {
    col_ptr: &'a [u32],
    row_idx: &'a [u32],
    values: &'a [f64],
}

/// One product of [`Lower::mul`], compiled for the instruction set the CPU has (`pulp`'s
/// runtime dispatch: the crate is built for the baseline x86-64, whose 2-wide SSE2 the
/// product would otherwise be held to). Only the vector width changes, not the order of the
/// operations, so every instruction set gives the same bits.
struct Product<'a, 'b> {
    a: Lower<'a>,
    x: MatRef<'b, f64>,
    y: MatMut<'b, f64>,
}

impl pulp::WithSimd for Product<'_, '_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        self.a.mul_columns(self.x, self.y);
    }
}

impl Lower<'_> {
    /// `y = A x` (`x`, `y`: `n × c`), in one pass over the pattern per chunk of up to
    /// [`MUL_CHUNK`] columns (each entry used for its two triangles; the chunk's values of
    /// one row sit together).
    fn mul(self, x: MatRef<'_, f64>, y: MatMut<'_, f64>) {
        pulp::Arch::new().dispatch(Product { a: self, x, y });
    }

    /// The body of [`Self::mul`].
    #[inline(always)]
    fn mul_columns(self, x: MatRef<'_, f64>, mut y: MatMut<'_, f64>) {
        let mut start = 0;
        while start < x.ncols() {
            let width = (x.ncols() - start).min(MUL_CHUNK);
            let xs = x.subcols(start, width);
            let ys = y.as_mut().subcols_mut(start, width);
            match width {
                1 => self.mul_chunk::<1>(xs, ys),
                2 => self.mul_chunk::<2>(xs, ys),
                3 => self.mul_chunk::<3>(xs, ys),
                4 => self.mul_chunk::<4>(xs, ys),
                5 => self.mul_chunk::<5>(xs, ys),
                6 => self.mul_chunk::<6>(xs, ys),
                7 => self.mul_chunk::<7>(xs, ys),
                _ => self.mul_chunk::<8>(xs, ys),
            }
            start += width;
        }
    }

    /// [`Self::mul`] into a new matrix.
    fn mul_new(self, x: MatRef<'_, f64>) -> Mat<f64> {
        let mut y = Mat::<f64>::zeros(x.nrows(), x.ncols());
        self.mul(x, y.as_mut());
        y
    }

    /// [`Self::mul`] on exactly `C` columns.
    #[inline(always)]
    fn mul_chunk<const C: usize>(self, x: MatRef<'_, f64>, mut y: MatMut<'_, f64>) {
        let (cp, ri, a) = (self.col_ptr, self.row_idx, self.values);
        let n = cp.len() - 1;
        let mut xr = vec![[0.0; C]; n];
        for (r, row) in xr.iter_mut().enumerate() {
            for (c, v) in row.iter_mut().enumerate() {
                *v = x[(r, c)];
            }
        }
        let mut yr = vec![[0.0; C]; n];
        for j in 0..n {
            let (begin, end) = (cp[j] as usize, cp[j + 1] as usize);
            let xj = xr[j];
            let d = a[begin];
            let mut yj = [0.0; C];
            for (t, &xc) in yj.iter_mut().zip(&xj) {
                *t = d * xc;
            }
            for (&i, &v) in ri[begin + 1..end].iter().zip(&a[begin + 1..end]) {
                let xi = xr[i as usize];
                let yi = &mut yr[i as usize];
                for c in 0..C {
                    yi[c] += v * xj[c];
                    yj[c] += v * xi[c];
                }
            }
            for (t, &add) in yr[j].iter_mut().zip(&yj) {
                *t += add;
            }
        }
        for (r, row) in yr.iter().enumerate() {
            for (c, v) in row.iter().enumerate() {
                y[(r, c)] = *v;
            }
        }
    }
}

/// Buffers of one solve, kept per thread between solves (the optimiser runs many solves of
/// one size on each thread): the basis and its images, the projections, the factor values,
/// and the shifted matrix.
struct Workspace {
    v: Mat<f64>,
    mv: Mat<f64>,
    w: Mat<f64>,
    mw: Mat<f64>,
    tr: Mat<f64>,
    mr: Mat<f64>,
    factor: Vec<f64>,
    shifted: Vec<f64>,
}

impl Default for Workspace {
    fn default() -> Self {
        Self {
            v: Mat::new(),
            mv: Mat::new(),
            w: Mat::new(),
            mw: Mat::new(),
            tr: Mat::new(),
            mr: Mat::new(),
            factor: Vec::new(),
            shifted: Vec::new(),
        }
    }
}

impl Workspace {
    /// A buffer of at least `rows × cols` (its old values stay: every entry used is written
    /// before it is read).
    fn ensure(mat: &mut Mat<f64>, rows: usize, cols: usize) {
        if mat.nrows() != rows || mat.ncols() < cols {
            *mat = Mat::<f64>::zeros(rows, cols);
        }
    }
}

thread_local! {
    static WORKSPACE: std::cell::RefCell<Workspace> = std::cell::RefCell::new(Workspace::default());
}

/// Lowest eigenpairs of one pencil.
#[derive(Debug, Clone)]
pub struct FixedPatternSolution {
    /// `λ = ω²`, ascending, rad²/s².
    pub eigenvalues: Vec<f64>,
    /// `n × modes`, mass-normalised (`φᵀMφ = 1`).
    pub eigenvectors: Mat<f64>,
    /// Relative residual of each returned pair.
    pub residuals: Vec<f64>,
    /// Restarts of the Krylov basis taken (the first basis counts as one).
    pub iterations: usize,
    /// Block solves with the factor (each of `q` vectors).
    pub block_solves: usize,
    /// The whole converged block (`n × q`, mass-normalised Ritz vectors), a start block for
    /// the next solve of a neighbouring pencil.
    pub block: Mat<f64>,
}

impl FixedPatternEigen {
    /// Ordering (AMD) and symbolic factorization of the lower-triangular pattern `col_ptr`,
    /// `row_idx` (`n` columns, rows sorted, the diagonal first in each column).
    pub fn new(n: usize, col_ptr: Vec<usize>, row_idx: Vec<usize>) -> Result<Self, SolveError> {
        Self::with_ordering(n, col_ptr, row_idx, SymmetricOrdering::Amd)
    }

    /// [`Self::new`] for a pattern already in a fill-reducing order (that of [`Self::ordering`]
    /// of the same pattern, say): the matrix is factored as it is numbered, so each solve
    /// skips the permuted copy of the values and of every right-hand side.
    pub fn new_ordered(
        n: usize,
        col_ptr: Vec<usize>,
        row_idx: Vec<usize>,
    ) -> Result<Self, SolveError> {
        Self::with_ordering(n, col_ptr, row_idx, SymmetricOrdering::Identity)
    }

    /// The factorization's order: `order[new] = old` (the identity for [`Self::new_ordered`]).
    pub fn ordering(&self) -> Vec<usize> {
        match self.symbolic.perm() {
            Some(perm) => perm.arrays().0.to_vec(),
            None => (0..self.n).collect(),
        }
    }

    fn with_ordering(
        n: usize,
        col_ptr: Vec<usize>,
        row_idx: Vec<usize>,
        ordering: SymmetricOrdering<'_, usize>,
    ) -> Result<Self, SolveError> {
        if n == 0 {
            return Err(SolveError::Empty);
        }
        let bad = |m: &str| SolveError::InvalidInput(format!("fixed pattern: {m}"));
        if col_ptr.len() != n + 1 || col_ptr[n] != row_idx.len() {
            return Err(bad("column pointers do not match the row indices"));
        }
        for j in 0..n {
            let rows = &row_idx[col_ptr[j]..col_ptr[j + 1]];
            if rows.first() != Some(&j) || rows.windows(2).any(|w| w[0] >= w[1]) {
                return Err(bad(
                    "each column must start with its diagonal, rows ascending",
                ));
            }
            if rows.iter().any(|&i| i >= n) {
                return Err(bad("row index out of range"));
            }
        }
        let to32 = |v: &[usize]| -> Result<Vec<u32>, SolveError> {
            v.iter()
                .map(|&i| u32::try_from(i).map_err(|_| bad("more than 2³² entries")))
                .collect()
        };
        let (col_ptr32, row_idx32) = (to32(&col_ptr)?, to32(&row_idx)?);
        let pattern = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        let params = CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
            ..Default::default()
        };
        let failed = |e| SolveError::NotConverged(format!("symbolic factorization failed: {e:?}"));
        let symbolic = match ordering {
            // faer analyses an unpermuted pattern as it is given, as the upper triangle (a
            // permuted one is copied into the upper triangle first): hand it the transpose.
            SymmetricOrdering::Identity => {
                let upper = pattern.as_ref().transpose().to_col_major().map_err(|e| {
                    SolveError::NotConverged(format!("pattern transpose failed: {e:?}"))
                })?;
                factorize_symbolic_cholesky(upper.as_ref(), Side::Upper, ordering, params)
            }
            _ => factorize_symbolic_cholesky(pattern.as_ref(), Side::Lower, ordering, params),
        }
        .map_err(failed)?;
        Ok(Self {
            n,
            pattern,
            col_ptr32,
            row_idx32,
            symbolic,
        })
    }

    /// Number of rows and columns.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// Number of stored (lower-triangle) entries of the pattern: the length of the value
    /// arrays [`Self::solve`] takes.
    pub fn nnz(&self) -> usize {
        self.pattern.row_idx().len()
    }

    /// Nonzeros of the Cholesky factor.
    pub fn factor_nonzeros(&self) -> usize {
        self.symbolic.len_val()
    }

    /// `K` (or any matrix on the pattern) by its lower-triangle values.
    fn lower<'a>(&'a self, values: &'a [f64]) -> Lower<'a> {
        Lower {
            col_ptr: &self.col_ptr32,
            row_idx: &self.row_idx32,
            values,
        }
    }

    /// `a b` on one thread (the caller may run many solves in parallel).
    fn product(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
        let mut out = Mat::<f64>::zeros(a.nrows(), b.ncols());
        matmul(out.as_mut(), Accum::Replace, a, b, 1.0, Par::Seq);
        out
    }

    /// `out −= a b` on one thread.
    fn subtract_product(out: MatMut<'_, f64>, a: MatRef<'_, f64>, b: MatRef<'_, f64>) {
        matmul(out, Accum::Add, a, b, -1.0, Par::Seq);
    }

    /// Relative residuals of the pairs `(λ_i, x_i)` from `K x_i` and `M x_i`.
    fn residuals(
        lambdas: &[f64],
        kx: MatRef<'_, f64>,
        mx: MatRef<'_, f64>,
        zero_scale: f64,
    ) -> Vec<f64> {
        lambdas
            .iter()
            .enumerate()
            .map(|(i, &lambda)| {
                let (kc, mc) = (kx.col(i), mx.col(i));
                let (mut r2, mut k2, mut m2) = (0.0, 0.0, 0.0);
                for r in 0..kx.nrows() {
                    let res = kc[r] - lambda * mc[r];
                    r2 += res * res;
                    k2 += kc[r] * kc[r];
                    m2 += mc[r] * mc[r];
                }
                let denom = super::residual_denominator(k2.sqrt(), m2.sqrt(), lambda, zero_scale);
                if denom > 0.0 {
                    r2.sqrt() / denom
                } else {
                    0.0
                }
            })
            .collect()
    }

    /// Rayleigh–Ritz on the shift-invert operator from the projections `tr = (M V)ᵀ W` and
    /// `mr = Vᵀ M V`: `tr y = θ mr y`, the largest θ = 1/(λ − σ) being the lowest λ. Returns
    /// the `q` largest θ, descending, and the coefficients `c = y / θ` (columns), so that the
    /// purified Ritz vectors are `W c` (`OP V y / θ`: the images of OP carry no component in
    /// the null space of M — drilling and rotational DOFs without inertia — which `V y` may;
    /// its start block is arbitrary there and M-orthogonalisation does not see it; Ericsson
    /// & Ruhe, Math. Comp. 35, 1980).
    fn ritz(
        tr: MatRef<'_, f64>,
        mr: MatRef<'_, f64>,
        q: usize,
    ) -> Result<(Vec<f64>, Mat<f64>), SolveError> {
        let filled = tr.nrows();
        let sym = |a: MatRef<'_, f64>| {
            DMatrix::from_fn(filled, filled, |i, j| 0.5 * (a[(i, j)] + a[(j, i)]))
        };
        let (tr_d, mr_d) = (sym(tr), sym(mr));
        let Some(chol) = mr_d.cholesky() else {
            return Err(SolveError::NotConverged(
                "the Krylov basis lost M-orthogonality".into(),
            ));
        };
        let l_inv = chol
            .l()
            .try_inverse()
            .ok_or_else(|| SolveError::NotConverged("singular projected mass".into()))?;
        let c = &l_inv * &tr_d * l_inv.transpose();
        let c = (&c + c.transpose()) * 0.5;
        let eig = c.symmetric_eigen();
        let mut order: Vec<usize> = (0..filled).collect();
        order.sort_by(|&i, &j| eig.eigenvalues[j].total_cmp(&eig.eigenvalues[i]));
        let vecs = l_inv.transpose() * &eig.eigenvectors;
        let q = q.min(filled);
        let theta: Vec<f64> = order[..q].iter().map(|&o| eig.eigenvalues[o]).collect();
        let coef = Mat::<f64>::from_fn(filled, q, |i, j| vecs[(i, order[j])] / theta[j]);
        Ok((theta, coef))
    }

    /// The Ritz vectors `x = W c` (and `M x = (M W) c`) of the basis images `w`, `mw`, with
    /// the wanted pairs measured by explicit products with `K` (`k`): Rayleigh quotients and
    /// relative residuals. Converged when every wanted residual is at most `tolerance`.
    #[allow(clippy::too_many_arguments)]
    fn check(
        k: Lower<'_>,
        w: MatRef<'_, f64>,
        mw: MatRef<'_, f64>,
        c: &Mat<f64>,
        modes: usize,
        tolerance: f64,
        zero_scale: f64,
    ) -> Checked {
        let x = Self::product(w, c.as_ref());
        let mx = Self::product(mw, c.as_ref());
        let wanted = x.as_ref().subcols(0, modes);
        let (kw, mwd) = (k.mul_new(wanted), mx.as_ref().subcols(0, modes));
        let lambdas: Vec<f64> = (0..modes)
            .map(|i| {
                let dot = |a: MatRef<'_, f64>| {
                    a.col(i)
                        .iter()
                        .zip(wanted.col(i).iter())
                        .map(|(p, q)| p * q)
                        .sum::<f64>()
                };
                dot(kw.as_ref()) / dot(mwd)
            })
            .collect();
        let residuals = Self::residuals(&lambdas, kw.as_ref(), mwd, zero_scale);
        if !residuals.iter().all(|&r| r <= tolerance) {
            return Checked::Not(residuals, x, mx);
        }
        let mut eigenvectors = wanted.to_owned();
        for i in 0..modes {
            let norm = eigenvectors
                .col(i)
                .iter()
                .zip(mwd.col(i).iter())
                .map(|(p, q)| p * q)
                .sum::<f64>()
                .sqrt();
            for e in eigenvectors.col_mut(i).iter_mut() {
                *e /= norm;
            }
        }
        super::normalize_sign(&mut eigenvectors);
        Checked::Converged(Box::new(FixedPatternSolution {
            eigenvalues: lambdas,
            eigenvectors,
            residuals,
            iterations: 0,
            block_solves: 0,
            block: x,
        }))
    }

    /// The `modes` lowest eigenpairs of `(K, M)` given by their lower-triangle values on the
    /// pattern, by restarted block Krylov Rayleigh–Ritz from the start block `start` (`n × q`,
    /// `q > modes`; its columns need not be orthogonal) with [`KRYLOV_BLOCKS`] blocks per
    /// restart. `tolerance` is the relative residual each returned pair must meet.
    pub fn solve(
        &self,
        k: &[f64],
        m: &[f64],
        modes: usize,
        start: MatRef<'_, f64>,
        tolerance: f64,
    ) -> Result<FixedPatternSolution, SolveError> {
        self.solve_with_blocks(k, m, modes, start, tolerance, KRYLOV_BLOCKS)
    }

    /// [`Self::solve`] with `blocks` Krylov blocks per restart (at least 2).
    ///
    /// Work per block: one block solve with the factor, one product with `M` of the block's
    /// image, the Gram–Schmidt, the new rows of the projections and the dense projected
    /// problem; per check, one product with `K` of the wanted pairs (their Rayleigh quotients
    /// and residuals).
    pub fn solve_with_blocks(
        &self,
        k: &[f64],
        m: &[f64],
        modes: usize,
        start: MatRef<'_, f64>,
        tolerance: f64,
        blocks: usize,
    ) -> Result<FixedPatternSolution, SolveError> {
        let n = self.n;
        let q = start.ncols();
        if k.len() != self.nnz() || m.len() != self.nnz() || start.nrows() != n {
            return Err(SolveError::InvalidInput(
                "values or start block do not match the pattern".into(),
            ));
        }
        if modes == 0 || q <= modes || q > n {
            return Err(SolveError::InvalidInput(format!(
                "{modes} modes need a start block of more than {modes} and at most {n} vectors, found {q}"
            )));
        }
        if !(tolerance > 0.0 && tolerance < 1.0) {
            return Err(SolveError::InvalidInput(format!(
                "a relative residual tolerance of {tolerance}: it must lie between 0 and 1"
            )));
        }
        if blocks < 2 {
            return Err(SolveError::InvalidInput(format!(
                "the Krylov basis needs at least 2 blocks, found {blocks}"
            )));
        }
        if k.iter().chain(m).any(|v| !v.is_finite()) {
            return Err(SolveError::NonFinite);
        }
        // ‖·‖_F over both triangles: diagonal once, off-diagonal twice.
        let frob = |a: &[f64]| {
            let mut s = 0.0;
            for j in 0..n {
                let r = self.pattern.col_range(j);
                s += a[r.start] * a[r.start];
                s += 2.0 * a[r.start + 1..r.end].iter().map(|v| v * v).sum::<f64>();
            }
            s.sqrt()
        };
        let (kf, mf) = (frob(k), frob(m));
        if mf <= 0.0 || mf.is_nan() {
            return Err(SolveError::TooManyModes {
                requested: modes,
                available: 0,
            });
        }
        let scale = if kf > 0.0 { kf / mf } else { 1.0 };
        let sigma = -super::DEFAULT_SHIFT_FRACTION * scale;
        let zero_scale = f64::EPSILON.sqrt() * scale;
        // The thread's buffers, or fresh (empty, unallocated) ones if they are in use.
        WORKSPACE.with(|cell| {
            let mut shared = cell.try_borrow_mut().ok();
            let mut fresh = Workspace::default();
            let ws = shared.as_deref_mut().unwrap_or(&mut fresh);
            self.iterate(k, m, modes, start, tolerance, blocks, sigma, zero_scale, ws)
        })
    }

    /// The factorization and the restarted block Krylov iteration of
    /// [`Self::solve_with_blocks`], on checked input.
    #[allow(clippy::too_many_arguments)]
    fn iterate(
        &self,
        k: &[f64],
        m: &[f64],
        modes: usize,
        start: MatRef<'_, f64>,
        tolerance: f64,
        blocks: usize,
        sigma: f64,
        zero_scale: f64,
        ws: &mut Workspace,
    ) -> Result<FixedPatternSolution, SolveError> {
        let n = self.n;
        let q = start.ncols();
        let Workspace {
            v,
            mv,
            w,
            mw,
            tr,
            mr,
            factor,
            shifted,
        } = ws;
        shifted.clear();
        shifted.extend(k.iter().zip(m).map(|(a, b)| a - sigma * b));
        let a = SparseColMatRef::new(self.pattern.as_ref(), shifted);
        factor.resize(self.symbolic.len_val(), 0.0);
        let req = self
            .symbolic
            .factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default());
        let mut mem = MemBuffer::new(req);
        self.symbolic
            .factorize_numeric_llt(
                factor,
                a,
                Side::Lower,
                LltRegularization::default(),
                Par::Seq,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .map_err(|_| SolveError::NotPositiveDefinite { shift: sigma })?;
        let llt = LltRef::new(&self.symbolic, factor);
        let mut solve_mem =
            MemBuffer::new(self.symbolic.solve_in_place_scratch::<f64>(q, Par::Seq));
        let lm = self.lower(m);
        let lk = self.lower(k);

        // The M-orthonormal basis V = [X, OP X, …] (block s in columns s·q…(s+1)·q), its M
        // image, the operator images W = OP V = (K − σM)⁻¹ M V and their M image, and the
        // projections (M V)ᵀ W and Vᵀ M V, grown block by block.
        let width = blocks * q;
        for buffer in [&mut *v, &mut *mv, &mut *w, &mut *mw] {
            Workspace::ensure(buffer, n, width);
        }
        for buffer in [&mut *tr, &mut *mr] {
            Workspace::ensure(buffer, width, width);
        }
        // The explicit check of the Ritz pairs `W c` of the first `filled` basis columns, and
        // its outcome: the solution (with the counts so far), or the Ritz vectors to restart
        // from (the residuals kept for the error message).
        let check = |w: MatRef<'_, f64>, mw: MatRef<'_, f64>, filled: usize, c: &Mat<f64>| {
            Self::check(
                lk,
                w.subcols(0, filled),
                mw.subcols(0, filled),
                c,
                modes,
                tolerance,
                zero_scale,
            )
        };
        let finish = |checked: Checked,
                      iterations: usize,
                      block_solves: usize,
                      last_residuals: &mut Vec<f64>| match checked {
            Checked::Converged(mut solution) => {
                solution.iterations = iterations;
                solution.block_solves = block_solves;
                Ok(*solution)
            }
            Checked::Not(residuals, x, mx) => {
                *last_residuals = residuals;
                Err((x, mx))
            }
        };
        let mut next = start.to_owned();
        let mut m_next = lm.mul_new(next.as_ref());
        let mut iterations = 0;
        let mut block_solves = 0;
        let mut last_residuals = Vec::new();
        while iterations < MAX_ITERATIONS {
            iterations += 1;
            let mut filled = 0;
            // The Ritz coefficients of the current basis, and the Ritz vectors to restart
            // from once they are checked and found not converged.
            let mut coef: Option<Mat<f64>> = None;
            let mut restart_from: Option<(Mat<f64>, Mat<f64>)> = None;
            for s in 0..blocks {
                if s > 0 {
                    next.copy_from(w.as_ref().subcols(filled - q, q));
                    m_next.copy_from(mw.as_ref().subcols(filled - q, q));
                }
                // M-orthogonalise against the basis (Vᵀ M Y = (M V)ᵀ Y), the M image
                // with the same combinations, then Cholesky QR in the M-inner product.
                if filled > 0 {
                    for _ in 0..GS_PASSES {
                        let (vb, mvb) = (
                            v.as_ref().subcols(0, filled),
                            mv.as_ref().subcols(0, filled),
                        );
                        let c = Self::product(mvb.transpose(), next.as_ref());
                        Self::subtract_product(next.as_mut(), vb, c.as_ref());
                        Self::subtract_product(m_next.as_mut(), mvb, c.as_ref());
                    }
                }
                let g = Self::product(next.transpose(), m_next.as_ref());
                let gd = DMatrix::from_fn(q, q, |i, j| 0.5 * (g[(i, j)] + g[(j, i)]));
                let Some(chol) = gd.cholesky() else {
                    if s == 0 {
                        return Err(SolveError::NotConverged(
                            "the start block is rank deficient".into(),
                        ));
                    }
                    break; // the Krylov space is exhausted: converged directions
                };
                let l_inv = chol
                    .l()
                    .try_inverse()
                    .ok_or_else(|| SolveError::NotConverged("singular block".into()))?;
                let r = Mat::<f64>::from_fn(q, q, |i, j| l_inv[(j, i)]);
                for (dst, src) in [(&mut *v, &next), (&mut *mv, &m_next)] {
                    matmul(
                        dst.as_mut().subcols_mut(filled, q),
                        Accum::Replace,
                        src.as_ref(),
                        r.as_ref(),
                        1.0,
                        Par::Seq,
                    );
                }
                let mut ws = w.as_mut().subcols_mut(filled, q);
                ws.copy_from(mv.as_ref().subcols(filled, q));
                llt.solve_in_place_with_conj(Conj::No, ws, Par::Seq, MemStack::new(&mut solve_mem));
                block_solves += 1;
                lm.mul(
                    w.as_ref().subcols(filled, q),
                    mw.as_mut().subcols_mut(filled, q),
                );
                // The new block's rows and columns of the projections.
                let grown = filled + q;
                for (proj, left, right) in [(&mut *tr, &*mv, &*w), (&mut *mr, &*v, &*mv)] {
                    matmul(
                        proj.as_mut().submatrix_mut(0, filled, grown, q),
                        Accum::Replace,
                        left.as_ref().subcols(0, grown).transpose(),
                        right.as_ref().subcols(filled, q),
                        1.0,
                        Par::Seq,
                    );
                    matmul(
                        proj.as_mut().submatrix_mut(filled, 0, q, filled),
                        Accum::Replace,
                        left.as_ref().subcols(filled, q).transpose(),
                        right.as_ref().subcols(0, filled),
                        1.0,
                        Par::Seq,
                    );
                }
                filled = grown;
                let last = s + 1 == blocks;
                let (theta, c) = Self::ritz(
                    tr.as_ref().submatrix(0, 0, filled, filled),
                    mr.as_ref().submatrix(0, 0, filled, filled),
                    q,
                )?;
                // The wanted pairs' residuals as the operator relation gives them, without
                // a product with K: for φ = W c (c = y/θ), K φ = M V c + σ M W c. Only a
                // trigger: the pairs are then measured with explicit products.
                let estimated = {
                    let cw = c.as_ref().subcols(0, modes);
                    let mphi = Self::product(mw.as_ref().subcols(0, filled), cw);
                    let mut kphi = Self::product(mv.as_ref().subcols(0, filled), cw);
                    for j in 0..modes {
                        for (kv, &mval) in kphi.col_mut(j).iter_mut().zip(mphi.col(j).iter()) {
                            *kv += sigma * mval;
                        }
                    }
                    let ritz_values: Vec<f64> =
                        theta[..modes].iter().map(|&t| sigma + 1.0 / t).collect();
                    Self::residuals(&ritz_values, kphi.as_ref(), mphi.as_ref(), zero_scale)
                };
                if last || estimated.iter().all(|&r| r <= tolerance) {
                    let checked = check(w.as_ref(), mw.as_ref(), filled, &c);
                    match finish(checked, iterations, block_solves, &mut last_residuals) {
                        Ok(solution) => return Ok(solution),
                        Err(restart) => restart_from = Some(restart),
                    }
                } else {
                    restart_from = None;
                }
                coef = Some(c);
            }
            // After the last block, or when the Krylov space was exhausted before it: restart
            // from the Ritz vectors of what was filled (checked once).
            if restart_from.is_none() {
                if let Some(c) = &coef {
                    let checked = check(w.as_ref(), mw.as_ref(), filled, c);
                    match finish(checked, iterations, block_solves, &mut last_residuals) {
                        Ok(solution) => return Ok(solution),
                        Err(restart) => restart_from = Some(restart),
                    }
                }
            }
            let Some((x, mx)) = restart_from else {
                return Err(SolveError::NotConverged(
                    "the Krylov basis is empty after the start block".into(),
                ));
            };
            next = x;
            m_next = mx;
        }
        Err(SolveError::NotConverged(format!(
            "block Krylov iteration: residuals {last_residuals:?} after {iterations} restarts"
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The lower-triangle pattern and values of a fixed–free chain of `n` unit springs and unit
    /// masses whose DOF `i` (from the fixed end) is numbered `label[i]`.
    fn chain(label: &[usize]) -> (Vec<usize>, Vec<usize>, Vec<f64>, Vec<f64>) {
        let n = label.len();
        let mut columns: Vec<Vec<(usize, f64, f64)>> = vec![Vec::new(); n];
        for i in 0..n {
            // Spring i joins DOF i − 1 (the support for i = 0) to DOF i.
            let diagonal = if i + 1 < n { 2.0 } else { 1.0 };
            columns[label[i]].push((label[i], diagonal, 1.0));
            if i + 1 < n {
                let (a, b) = (label[i].max(label[i + 1]), label[i].min(label[i + 1]));
                columns[b].push((a, -1.0, 0.0));
            }
        }
        let (mut col_ptr, mut row_idx, mut k, mut m) =
            (vec![0], Vec::new(), Vec::new(), Vec::new());
        for c in &mut columns {
            c.sort_by_key(|e| e.0);
            for &(r, kv, mv) in c.iter() {
                row_idx.push(r);
                k.push(kv);
                m.push(mv);
            }
            col_ptr.push(row_idx.len());
        }
        (col_ptr, row_idx, k, m)
    }

    /// A pattern renumbered in its own fill-reducing order and factored as numbered gives the
    /// same factor size as the AMD-ordered one and the chain's closed-form eigenvalues
    /// `λ_j = 4 sin²((2j − 1)π / (2(2n + 1)))` (fixed–free chain of unit springs and masses).
    #[test]
    fn a_pre_ordered_pattern_solves_as_the_amd_ordered_one() {
        let n = 60;
        // A scrambled numbering (multiplication by 7 modulo a prime above n, ranked).
        let mut keys: Vec<(usize, usize)> = (0..n).map(|i| ((7 * i + 3) % 61, i)).collect();
        keys.sort_unstable();
        let mut label = vec![0; n];
        for (rank, &(_, i)) in keys.iter().enumerate() {
            label[i] = rank;
        }
        let (col_ptr, row_idx, _, _) = chain(&label);
        let amd = FixedPatternEigen::new(n, col_ptr, row_idx).expect("pattern");
        let order = amd.ordering();
        let mut position = vec![0; n];
        for (new, &old) in order.iter().enumerate() {
            position[old] = new;
        }
        let relabelled: Vec<usize> = label.iter().map(|&l| position[l]).collect();
        let (col_ptr, row_idx, k, m) = chain(&relabelled);
        let ordered = FixedPatternEigen::new_ordered(n, col_ptr, row_idx).expect("pattern");
        assert_eq!(ordered.factor_nonzeros(), amd.factor_nonzeros());
        assert_eq!(ordered.ordering(), (0..n).collect::<Vec<_>>());
        let start = Mat::<f64>::from_fn(n, 5, |i, j| ((i * (j + 2)) % 11) as f64 - 5.0);
        let solution = ordered
            .solve(&k, &m, 3, start.as_ref(), 1e-8)
            .expect("converges");
        for (j, &got) in solution.eigenvalues.iter().enumerate() {
            let angle = (2 * j + 1) as f64 * std::f64::consts::PI / (2 * (2 * n + 1)) as f64;
            let want = 4.0 * angle.sin().powi(2);
            assert!(
                ((got - want) / want).abs() <= 1e-9,
                "λ{}: {got} vs {want}",
                j + 1
            );
        }
    }

    /// A residual tolerance outside (0, 1) is refused before any work: 0 or NaN could never be
    /// met, 1 or more would accept any vector.
    #[test]
    fn a_tolerance_outside_zero_one_is_refused() {
        let n = 60;
        let label: Vec<usize> = (0..n).collect();
        let (col_ptr, row_idx, k, m) = chain(&label);
        let solver = FixedPatternEigen::new_ordered(n, col_ptr, row_idx).expect("pattern");
        let start = Mat::<f64>::from_fn(n, 5, |i, j| ((i * (j + 2)) % 11) as f64 - 5.0);
        for tolerance in [0.0, -1e-5, 1.0, f64::NAN, f64::INFINITY] {
            match solver.solve(&k, &m, 3, start.as_ref(), tolerance) {
                Err(SolveError::InvalidInput(message)) => {
                    assert!(message.contains("tolerance"), "{message}")
                }
                other => panic!("tolerance {tolerance}: {other:?}"),
            }
        }
        assert!(solver.solve(&k, &m, 3, start.as_ref(), 1e-8).is_ok());
    }
}
