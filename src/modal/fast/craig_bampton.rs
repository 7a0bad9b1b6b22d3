//! Craig–Bampton reduction of the rigid part for the optimiser's search: the wing's interior
//! DOFs replaced by its static constraint modes and its lowest fixed-interface modes, once for
//! a whole family of designs.
//!
//! Model (Craig & Bampton, *AIAA J.* 6(7), 1968; Craig & Kurdila, *Fundamentals of Structural
//! Dynamics*, 2nd ed., §18.3). In the rigid part's frame ([`super::rigid_part`]) the reduced
//! DOFs split into the **interior** `I` — DOFs only the part's elements touch — and the rest `R`
//! (links, payloads, springs, and the part's nodes where another element or a constraint
//! attaches). The part's matrices are the reference's for every design of the family, so
//!
//! `u_I = Ψ u_B + Φ η`,  `Ψ = −K_II⁻¹ K_IB`,  `K_II Φ = M_II Φ Λ`, `Φᵀ M_II Φ = 1`
//!
//! (`B ⊂ R`: the rest DOFs the part couples to its interior; `Φ`: the fixed-interface modes
//! below [`CUTOFF_FACTOR`] times the reference's highest wanted frequency) are fixed too. The
//! design's pencil on `(u_R, η)` is the rest's own matrices (scattered per design, as in
//! [`super::FastModal`]) plus the constant blocks
//!
//! `K̂_BB = K_BI Ψ`, `M̂_BB = M_BI Ψ + Ψᵀ M_IB + Ψᵀ M_II Ψ`, `M̂_Bη = (M_BI + Ψᵀ M_II) Φ`,
//! `K̂_ηη = Λ`, `M̂_ηη = 1`
//!
//! (`K̂_Bη = 0` by the choice of `Ψ`). It is a Rayleigh–Ritz reduction of the exact pencil, so
//! each frequency is an upper bound of the unreduced one, and the error falls quickly with the
//! fixed-interface modes kept. Measured on the shipped actuator (1,162 DOFs: 1,044 interior,
//! 118 rest of which one DOF carries the wing; its modes 1–3 at 41.3, 86.9, 92.8 Hz) against
//! the unreduced pencil (both solved densely), relative frequency error of modes 1, 2, 3:
//!
//! | cutoff / highest wanted frequency | modes kept | mode 1 | mode 2 | mode 3 |
//! |---|---|---|---|---|
//! | 5 | 51 | 2.0e-5 | 5.4e-8 | 3.3e-7 |
//! | 10 | 61 | 4.1e-7 | 1.1e-9 | 6.6e-9 |
//! | 20 | 71 | 1.2e-7 | 3.2e-10 | 1.9e-9 |
//! | 30 | 76 | 2.4e-8 | 5.8e-11 | 3.7e-10 |
//! | 50 | 87 | 3.7e-9 | 5.2e-12 | 5.3e-11 |
//!
//! 20 is taken: below the search residual's own error (about 5e-7, [`super::SEARCH_TOLERANCE`]),
//! for a pencil of 189 DOFs instead of 1,162. The search uses the reduction
//! ([`super::FastModal::evaluate_search`]); the final front is solved unreduced.
//!
//! The reduction is built only when the interior is held by the rest (`K_II` positive
//! definite), when both `I` and `R` are non-empty, and for at most [`MAX_INTERIOR_DOFS`]
//! interior DOFs (it is dense: `O(n_I³)` once per family). A design whose part is not a rigid
//! motion of the reference's is solved unreduced.

use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::matmul::matmul;
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::{Accum, Mat, MatRef, Par};

use crate::solve::fixed_pattern::{FixedPatternEigen, FixedPatternSolution};
use crate::solve::SolveError;

/// The fixed-interface modes kept are those below this many times the reference's highest
/// wanted frequency (module docs: relative frequency error about 1e-7 on the shipped actuator).
pub const CUTOFF_FACTOR: f64 = 20.0;

/// Largest interior the dense reduction is built for: its set-up is an `n_I³` Cholesky and
/// eigen decomposition (0.47–0.49 s at the shipped actuator's 1,044 interior DOFs on one core,
/// so about 12 s at this bound; four dense `n_I × n_I` matrices, 290 MB at this bound).
pub const MAX_INTERIOR_DOFS: usize = 3000;

/// The reduced pencil's structure and the constant blocks of the part.
pub(super) struct CraigBampton {
    /// Positions (in the family solver's numbering) of the kept DOFs `R`, ascending; the
    /// reduced index of `rest[r]` is `r`, of fixed-interface mode `j` it is `rest.len() + j`.
    rest: Vec<usize>,
    /// Positions of the interior DOFs `I`.
    interior: Vec<usize>,
    /// Reduced indices (into `rest`) of the boundary `B`.
    boundary: Vec<usize>,
    /// `Ψ`, `n_I × n_B`.
    psi: Mat<f64>,
    /// `Φ`, `n_I × n_η`.
    phi: Mat<f64>,
    /// `Φᵀ M_II`, `n_η × n_I`: the M-orthogonal projection of an interior vector on `Φ`.
    project: Mat<f64>,
    /// `Φᵀ M_II Ψ`, `n_η × n_B`.
    project_boundary: Mat<f64>,
    /// `(slot in the family pattern, slot in the reduced pattern)` of every `R × R` entry.
    gather: Vec<(u32, u32)>,
    /// The constant blocks on the reduced pattern.
    base_k: Vec<f64>,
    base_m: Vec<f64>,
    /// Each reduced index's position in the reduced solver's (fill-reducing) numbering.
    position: Vec<usize>,
    solver: FixedPatternEigen,
}

// Every dense kernel here runs on one thread (`Par::Seq`, not faer's global setting, which a
// library caller's rayon pool sets): the reduction, and so every search result, is the same
// bits for any thread count.

/// `a b` on one thread.
fn mul(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    let mut c = Mat::<f64>::zeros(a.nrows(), b.ncols());
    matmul(c.as_mut(), Accum::Replace, a, b, 1.0, Par::Seq);
    c
}

/// The lower Cholesky factor of the symmetric `a` (lower triangle read), on one thread;
/// `None` when `a` is not positive definite.
fn cholesky(mut a: Mat<f64>) -> Option<Mat<f64>> {
    use faer::linalg::cholesky::llt::factor;
    let n = a.nrows();
    let mut mem = MemBuffer::new(factor::cholesky_in_place_scratch::<f64>(
        n,
        Par::Seq,
        Default::default(),
    ));
    factor::cholesky_in_place(
        a.as_mut(),
        Default::default(),
        Par::Seq,
        MemStack::new(&mut mem),
        Default::default(),
    )
    .ok()?;
    for j in 0..n {
        for i in 0..j {
            a[(i, j)] = 0.0;
        }
    }
    Some(a)
}

/// Eigenvalues (nondecreasing) and eigenvectors of the symmetric `a`, on one thread.
fn symmetric_eigen(a: MatRef<'_, f64>) -> Result<(Vec<f64>, Mat<f64>), SolveError> {
    use faer::linalg::evd;
    let n = a.nrows();
    let mut u = Mat::<f64>::zeros(n, n);
    let mut s = Diag::<f64>::zeros(n);
    let mut mem = MemBuffer::new(evd::self_adjoint_evd_scratch::<f64>(
        n,
        evd::ComputeEigenvectors::Yes,
        Par::Seq,
        Default::default(),
    ));
    evd::self_adjoint_evd(
        a,
        s.as_mut(),
        Some(u.as_mut()),
        Par::Seq,
        MemStack::new(&mut mem),
        Default::default(),
    )
    .map_err(|e| SolveError::InvalidInput(format!("fixed-interface modes: {e:?}")))?;
    Ok(((0..n).map(|i| s[i]).collect(), u))
}

/// The `(row, column, slot)` entries of a lower-triangular CSC pattern, column by column.
fn entries<'a>(
    col_ptr: &'a [usize],
    row_idx: &'a [usize],
) -> impl Iterator<Item = (usize, usize, usize)> + 'a {
    (0..col_ptr.len() - 1)
        .flat_map(move |j| (col_ptr[j]..col_ptr[j + 1]).map(move |s| (row_idx[s], j, s)))
}

impl CraigBampton {
    /// The reduction of the part whose constant values `part_k`, `part_m` lie on the family's
    /// lower-triangular pattern `(col_ptr, row_idx)` (`n` DOFs, the solver's numbering);
    /// `touched_by_rest[p]` marks the DOFs any other element, mass or spring touches. Keeps the
    /// fixed-interface modes below `cutoff_hz`. `None` where the module docs say so.
    pub(super) fn new(
        col_ptr: &[usize],
        row_idx: &[usize],
        part_k: &[f64],
        part_m: &[f64],
        touched_by_rest: &[bool],
        cutoff_hz: f64,
    ) -> Result<Option<Self>, SolveError> {
        let n = touched_by_rest.len();
        let rest: Vec<usize> = (0..n).filter(|&p| touched_by_rest[p]).collect();
        let interior: Vec<usize> = (0..n).filter(|&p| !touched_by_rest[p]).collect();
        if rest.is_empty() || interior.is_empty() || interior.len() > MAX_INTERIOR_DOFS {
            return Ok(None);
        }
        let mut local = vec![(false, 0usize); n];
        for (r, &p) in rest.iter().enumerate() {
            local[p] = (true, r);
        }
        for (i, &p) in interior.iter().enumerate() {
            local[p] = (false, i);
        }
        let ni = interior.len();
        let (mut kii, mut mii) = (Mat::<f64>::zeros(ni, ni), Mat::<f64>::zeros(ni, ni));
        // Interior–rest couplings: (interior index, rest index, k, m).
        let mut coupling = Vec::new();
        for (row, col, s) in entries(col_ptr, row_idx) {
            match (local[row], local[col]) {
                ((false, a), (false, b)) => {
                    kii[(a, b)] = part_k[s];
                    kii[(b, a)] = part_k[s];
                    mii[(a, b)] = part_m[s];
                    mii[(b, a)] = part_m[s];
                }
                ((false, a), (true, r)) | ((true, r), (false, a))
                    if part_k[s] != 0.0 || part_m[s] != 0.0 =>
                {
                    coupling.push((a, r, part_k[s], part_m[s]));
                }
                _ => {}
            }
        }
        let mut boundary: Vec<usize> = coupling.iter().map(|c| c.1).collect();
        boundary.sort_unstable();
        boundary.dedup();
        if boundary.is_empty() {
            return Ok(None);
        }
        let nb = boundary.len();
        let (mut kib, mut mib) = (Mat::<f64>::zeros(ni, nb), Mat::<f64>::zeros(ni, nb));
        for &(a, r, k, m) in &coupling {
            let b = boundary.binary_search(&r).expect("a boundary DOF");
            kib[(a, b)] += k;
            mib[(a, b)] += m;
        }
        let Some(factor) = cholesky(kii) else {
            return Ok(None);
        };
        let l = factor.as_ref();
        // Ψ = −K_II⁻¹ K_IB = −L⁻ᵀ L⁻¹ K_IB.
        let mut psi = kib.clone();
        solve_lower_triangular_in_place(l, psi.as_mut(), Par::Seq);
        solve_upper_triangular_in_place(l.transpose(), psi.as_mut(), Par::Seq);
        for col in psi.col_iter_mut() {
            col.iter_mut().for_each(|v| *v = -*v);
        }
        // Fixed-interface modes by the stiffness-side reduction C = L⁻¹ M L⁻ᵀ (faer-notes:
        // M_II may be singular, massless rotations), μ = 1/λ.
        let mut c = mii.clone();
        solve_lower_triangular_in_place(l, c.as_mut(), Par::Seq);
        let mut c = c.transpose().to_owned();
        solve_lower_triangular_in_place(l, c.as_mut(), Par::Seq);
        let c = Mat::<f64>::from_fn(ni, ni, |i, j| 0.5 * (c[(i, j)] + c[(j, i)]));
        let (s, u) = symmetric_eigen(c.as_ref())?;
        let omega_cut = 2.0 * std::f64::consts::PI * cutoff_hz;
        let min_mu = 1.0 / (omega_cut * omega_cut);
        // Largest μ first: the lowest modes.
        let kept: Vec<usize> = (0..ni).rev().take_while(|&j| s[j] > min_mu).collect();
        let nm = kept.len();
        let mut phi = Mat::<f64>::from_fn(ni, nm, |i, c| u[(i, kept[c])]);
        solve_upper_triangular_in_place(l.transpose(), phi.as_mut(), Par::Seq);
        let lambda: Vec<f64> = kept.iter().map(|&j| 1.0 / s[j]).collect();
        for (c, &j) in kept.iter().enumerate() {
            let scale = 1.0 / s[j].sqrt();
            phi.col_mut(c).iter_mut().for_each(|v| *v *= scale);
        }
        let mii_phi = mul(mii.as_ref(), phi.as_ref());
        let mii_psi = mul(mii.as_ref(), psi.as_ref());
        let project = mii_phi.transpose().to_owned();
        let project_boundary = mul(project.as_ref(), psi.as_ref());
        let k_bb = mul(kib.transpose(), psi.as_ref());
        let psi_t_mib = mul(psi.transpose(), mib.as_ref());
        let mib_t_psi = mul(mib.transpose(), psi.as_ref());
        let psi_t_mii_psi = mul(psi.transpose(), mii_psi.as_ref());
        let m_bb = Mat::<f64>::from_fn(nb, nb, |x, y| {
            mib_t_psi[(x, y)] + psi_t_mib[(x, y)] + psi_t_mii_psi[(x, y)]
        });
        let mib_t_phi = mul(mib.transpose(), phi.as_ref());
        let psi_t_mii_phi = mul(psi.transpose(), mii_phi.as_ref());
        let m_beta = Mat::<f64>::from_fn(nb, nm, |x, j| mib_t_phi[(x, j)] + psi_t_mii_phi[(x, j)]);

        // The reduced pattern: R × R as in the family's, B × B full, B × η, η diagonal.
        let nr = rest.len();
        let size = nr + nm;
        let mut columns: Vec<Vec<usize>> = (0..size).map(|j| vec![j]).collect();
        for (row, col, _) in entries(col_ptr, row_idx) {
            if let ((true, a), (true, b)) = (local[row], local[col]) {
                columns[b].push(a);
            }
        }
        for (x, &a) in boundary.iter().enumerate() {
            for &b in &boundary[..=x] {
                columns[b].push(a);
            }
            columns[a].extend(nr..size);
        }
        let pattern = |columns: &mut Vec<Vec<usize>>| {
            let mut col_ptr = vec![0];
            let mut row_idx = Vec::new();
            for c in columns.iter_mut() {
                c.sort_unstable();
                c.dedup();
                row_idx.extend_from_slice(c);
                col_ptr.push(row_idx.len());
            }
            (col_ptr, row_idx)
        };
        let (cp, ri) = pattern(&mut columns);
        let order = FixedPatternEigen::new(size, cp.clone(), ri.clone())?.ordering();
        let mut position = vec![0; size];
        for (new, &old) in order.iter().enumerate() {
            position[old] = new;
        }
        let mut renumbered: Vec<Vec<usize>> = vec![Vec::new(); size];
        for (row, col, _) in entries(&cp, &ri) {
            let (a, b) = (position[row], position[col]);
            renumbered[a.min(b)].push(a.max(b));
        }
        let (cp, ri) = pattern(&mut renumbered);
        let slot = |a: usize, b: usize| -> usize {
            let (a, b) = (position[a].max(position[b]), position[a].min(position[b]));
            cp[b]
                + ri[cp[b]..cp[b + 1]]
                    .binary_search(&a)
                    .expect("the reduced pattern holds every coupled pair")
        };
        let gather: Vec<(u32, u32)> = entries(col_ptr, row_idx)
            .filter_map(|(row, col, s)| match (local[row], local[col]) {
                ((true, a), (true, b)) => Some((s as u32, slot(a, b) as u32)),
                _ => None,
            })
            .collect();
        let nnz = ri.len();
        let (mut base_k, mut base_m) = (vec![0.0; nnz], vec![0.0; nnz]);
        for x in 0..nb {
            for y in 0..=x {
                let s = slot(boundary[x], boundary[y]);
                base_k[s] += k_bb[(x, y)];
                base_m[s] += m_bb[(x, y)];
            }
            for j in 0..nm {
                base_m[slot(nr + j, boundary[x])] += m_beta[(x, j)];
            }
        }
        for (j, &l) in lambda.iter().enumerate() {
            let s = slot(nr + j, nr + j);
            base_k[s] += l;
            base_m[s] += 1.0;
        }
        let solver = FixedPatternEigen::new_ordered(size, cp, ri)?;
        Ok(Some(Self {
            rest,
            interior,
            boundary,
            psi,
            phi,
            project,
            project_boundary,
            gather,
            base_k,
            base_m,
            position,
            solver,
        }))
    }

    /// Fixed-interface modes kept.
    pub(super) fn modes(&self) -> usize {
        self.phi.ncols()
    }

    /// DOFs of the reduced pencil.
    pub(super) fn dofs(&self) -> usize {
        self.rest.len() + self.modes()
    }

    /// The `modes` lowest pairs of the family pencil with values `k`, `m` (the part's frame,
    /// the family solver's numbering), solved on the reduced pencil from `start` (`n × q` in
    /// the same numbering, projected on the reduction) to the relative residual `tolerance`
    /// of the reduced pencil; the vectors and the block come back on all `n` DOFs.
    pub(super) fn solve(
        &self,
        k: &[f64],
        m: &[f64],
        modes: usize,
        start: MatRef<'_, f64>,
        tolerance: f64,
    ) -> Result<FixedPatternSolution, SolveError> {
        let (mut rk, mut rm) = (self.base_k.clone(), self.base_m.clone());
        for &(from, to) in &self.gather {
            rk[to as usize] += k[from as usize];
            rm[to as usize] += m[from as usize];
        }
        let q = start.ncols();
        let nr = self.rest.len();
        let mut reduced = Mat::<f64>::zeros(self.dofs(), q);
        for (r, &p) in self.rest.iter().enumerate() {
            for c in 0..q {
                reduced[(self.position[r], c)] = start[(p, c)];
            }
        }
        // η = Φᵀ M_II (x_I − Ψ x_B).
        let x_i = Mat::<f64>::from_fn(self.interior.len(), q, |i, c| start[(self.interior[i], c)]);
        let x_b = Mat::<f64>::from_fn(self.boundary.len(), q, |b, c| {
            start[(self.rest[self.boundary[b]], c)]
        });
        let mut eta = mul(self.project.as_ref(), x_i.as_ref());
        matmul(
            eta.as_mut(),
            Accum::Add,
            self.project_boundary.as_ref(),
            x_b.as_ref(),
            -1.0,
            Par::Seq,
        );
        for j in 0..self.modes() {
            for c in 0..q {
                reduced[(self.position[nr + j], c)] = eta[(j, c)];
            }
        }
        let solution = self
            .solver
            .solve(&rk, &rm, modes, reduced.as_ref(), tolerance)?;
        Ok(FixedPatternSolution {
            eigenvectors: self.expand(solution.eigenvectors.as_ref(), start.nrows()),
            block: self.expand(solution.block.as_ref(), start.nrows()),
            ..solution
        })
    }

    /// `[u_R; u_I = Ψ u_B + Φ η]` of reduced vectors, on all `n` DOFs.
    fn expand(&self, y: MatRef<'_, f64>, n: usize) -> Mat<f64> {
        let q = y.ncols();
        let nr = self.rest.len();
        let mut x = Mat::<f64>::zeros(n, q);
        for (r, &p) in self.rest.iter().enumerate() {
            for c in 0..q {
                x[(p, c)] = y[(self.position[r], c)];
            }
        }
        let y_b = Mat::<f64>::from_fn(self.boundary.len(), q, |b, c| {
            y[(self.position[self.boundary[b]], c)]
        });
        let eta = Mat::<f64>::from_fn(self.modes(), q, |j, c| y[(self.position[nr + j], c)]);
        let mut x_i = mul(self.psi.as_ref(), y_b.as_ref());
        matmul(
            x_i.as_mut(),
            Accum::Add,
            self.phi.as_ref(),
            eta.as_ref(),
            1.0,
            Par::Seq,
        );
        for (i, &p) in self.interior.iter().enumerate() {
            for c in 0..q {
                x[(p, c)] = x_i[(i, c)];
            }
        }
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Lower-triangle pattern and values of a fixed–free chain of `n` unit springs and unit
    /// masses, DOF `i` counted from the fixed end.
    fn chain(n: usize) -> (Vec<usize>, Vec<usize>, Vec<f64>, Vec<f64>) {
        let (mut col_ptr, mut row_idx, mut k, mut m) =
            (vec![0], Vec::new(), Vec::new(), Vec::new());
        for i in 0..n {
            row_idx.push(i);
            k.push(if i + 1 < n { 2.0 } else { 1.0 });
            m.push(1.0);
            if i + 1 < n {
                row_idx.push(i + 1);
                k.push(-1.0);
                m.push(0.0);
            }
            col_ptr.push(row_idx.len());
        }
        (col_ptr, row_idx, k, m)
    }

    /// `λ_j = 4 sin²((2j − 1)π / (2(2n + 1)))`: the fixed–free chain of unit springs and
    /// masses (the discrete string's closed form; Gantmacher & Krein, *Oscillation Matrices*,
    /// ch. II).
    fn closed_form(n: usize, j: usize) -> f64 {
        let x = (2 * j - 1) as f64 * std::f64::consts::PI / (2.0 * (2 * n + 1) as f64);
        4.0 * x.sin().powi(2)
    }

    /// A chain of 60 whose DOFs 40…59 are the "part" (only the part touches them) hung at DOF
    /// 39. With every fixed-interface mode kept the reduction is only a change of basis: the
    /// lowest eigenvalues are the closed form's to round-off, and the expanded vectors are
    /// mass-normalised eigenvectors of the whole chain. With two modes kept it is a
    /// Rayleigh–Ritz reduction: no eigenvalue falls below the closed form's.
    #[test]
    fn all_modes_kept_is_exact_and_fewer_bound_from_above() {
        let (n, hung) = (60, 40);
        let (col_ptr, row_idx, k, m) = chain(n);
        let touched: Vec<bool> = (0..n).map(|i| i < hung).collect();
        let modes = 3;
        let start = Mat::<f64>::from_fn(n, modes + 2, |i, j| ((i * (j + 2)) % 11) as f64 - 5.0);
        let full = |j: usize| closed_form(n, j);
        let exact = CraigBampton::new(&col_ptr, &row_idx, &k, &m, &touched, f64::INFINITY)
            .unwrap()
            .expect("a reduction");
        assert_eq!((exact.modes(), exact.dofs()), (n - hung, n));
        let s = exact.solve(&k, &m, modes, start.as_ref(), 1e-8).unwrap();
        for j in 0..modes {
            let rel = (s.eigenvalues[j] - full(j + 1)).abs() / full(j + 1);
            assert!(
                rel < 1e-9,
                "mode {}: {} vs {}",
                j + 1,
                s.eigenvalues[j],
                full(j + 1)
            );
            // (K − λM) φ ≈ 0 (relative residual 1e-8, ‖K‖ ≈ 4) and φᵀMφ = 1 on the whole chain.
            let phi = |i: usize| s.eigenvectors[(i, j)];
            let mut mass = 0.0;
            for i in 0..n {
                let left = if i > 0 { phi(i - 1) } else { 0.0 };
                let right = if i + 1 < n { phi(i + 1) } else { 0.0 };
                let kphi = if i + 1 < n { 2.0 * phi(i) } else { phi(i) } - left - right;
                assert!((kphi - s.eigenvalues[j] * phi(i)).abs() < 1e-7, "row {i}");
                mass += phi(i) * phi(i);
            }
            assert!((mass - 1.0).abs() < 1e-12, "mass {mass}");
        }
        // The fixed-interface modes of the 20 hanging DOFs are those of a 20-chain, the second
        // at 4 sin²(3π/82) = 0.0527 rad²/s² (0.0365 Hz), the third at 0.1452 (0.0607 Hz): a
        // cutoff of 0.05 Hz keeps two.
        let coarse = CraigBampton::new(&col_ptr, &row_idx, &k, &m, &touched, 0.05)
            .unwrap()
            .expect("a reduction");
        assert_eq!(coarse.modes(), 2);
        let s = coarse.solve(&k, &m, modes, start.as_ref(), 1e-8).unwrap();
        let above = (s.eigenvalues[modes - 1] - full(modes)) / full(modes);
        eprintln!("two fixed-interface modes: mode {modes} {above:.2e} above the closed form");
        assert!(
            above > 1e-6,
            "a truncated reduction is not exact: {above:e}"
        );
        for j in 0..modes {
            assert!(
                s.eigenvalues[j] >= full(j + 1) * (1.0 - 1e-9),
                "mode {}: {} below {}",
                j + 1,
                s.eigenvalues[j],
                full(j + 1)
            );
        }
    }

    /// Nothing to reduce: no interior, or an interior that nothing holds (a singular `K_II`).
    #[test]
    fn no_reduction_without_a_held_interior() {
        let (col_ptr, row_idx, k, m) = chain(6);
        let all = vec![true; 6];
        let none = CraigBampton::new(&col_ptr, &row_idx, &k, &m, &all, 1.0).unwrap();
        assert!(none.is_none());
        // The interior DOFs 3…5 cut loose: their couplings to DOF 2 and their springs removed,
        // so K_II is singular.
        let mut loose = k.clone();
        for j in 2..6 {
            for s in col_ptr[j]..col_ptr[j + 1] {
                if row_idx[s] >= 3 {
                    loose[s] = 0.0;
                }
            }
        }
        let touched: Vec<bool> = (0..6).map(|i| i < 3).collect();
        let none = CraigBampton::new(&col_ptr, &row_idx, &loose, &m, &touched, 1.0).unwrap();
        assert!(none.is_none());
    }
}
