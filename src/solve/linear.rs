//! Static equilibrium `K q = f` on the reduced (constrained) stiffness: sparse Cholesky with
//! faer, and a check that the structure is held against every rigid motion.
//!
//! Model: K symmetric positive semi-definite, stored with both triangles (the assembly's
//! `Tᵀ K T`). The factorization is the eigen solvers' ([`super::sparse`]): AMD ordering,
//! supernodal `LLᵀ`, with a pivot that keeps only round-off of its diagonal treated as a failure.
//!
//! A pivot test alone cannot tell a structure that is free to move from a very soft one: on a
//! floating-point K the pivot of a rigid motion keeps round-off, which may be positive and then
//! yields a huge displacement, not an error. So, as in the production codes' mechanism checks
//! (Nastran's MAXRATIO), the factor is probed: a few steps of block inverse iteration
//! `X ← K⁻¹ M X` from a fixed pseudo-random start amplify any near-null motion by `1/λ`, and a
//! Rayleigh–Ritz step on the block gives candidate motions that the caller judges by geometry
//! (does any element deform? see [`crate::modal::rigid`]), not by the size of an eigenvalue.
//! When the factorization of K fails outright, `K − σM` with a small negative `σ` (the eigen
//! solvers' default shift) is factored instead and probed more thoroughly to find every free
//! motion, so the error can name them. Reference: Bathe, *Finite Element Procedures*, §8.2.5
//! (singular stiffness, inverse iteration) and §11.2.

use faer::sparse::SparseColMatRef;
use faer::{Mat, Par};
use nalgebra::DMatrix;

use super::sparse::{pencil_matmul, PencilFactor, PencilWorkspace, SparsePencil};
use super::SolveError;

/// Outcome of a static solve.
#[derive(Debug, Clone)]
pub enum StaticSolution {
    /// `K q = f` solved: the reduced displacement and the factor's nonzero count.
    Solved { q: Vec<f64>, factor_nonzeros: usize },
    /// The structure is not held: reduced vectors of the free motions found (each accepted
    /// by the caller's test), lowest first. Empty when K is singular but no probed motion
    /// was accepted as free.
    Free { motions: Vec<Vec<f64>> },
}

/// Block size and inverse-iteration steps of the probe after a successful factorization
/// (cheap: four solves) and of the search on the failure path (to name every free motion of
/// a body that may have up to six).
const PROBE: (usize, usize) = (2, 2);
const SEARCH: (usize, usize) = (8, 4);

/// Solves `K q = f`; `is_free(v)` judges whether a reduced vector is a free (rigid-body or
/// mechanism) motion. `m` is the reduced mass (the probe's weighting).
pub fn solve_static(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
    f: &[f64],
    is_free: &dyn Fn(&[f64]) -> bool,
) -> Result<StaticSolution, SolveError> {
    if f.len() != k.nrows() {
        return Err(SolveError::InvalidInput(format!(
            "the load vector has {} entries for a {}-DOF stiffness",
            f.len(),
            k.nrows()
        )));
    }
    if f.iter().any(|v| !v.is_finite()) {
        return Err(SolveError::NonFinite);
    }
    let pencil = SparsePencil::new(k, m, Par::Seq)?;
    let needed = 8 * (pencil.factor_len() as u64 + 16 * k.nrows() as u64);
    crate::memory::check(needed, crate::memory::available_bytes()).map_err(
        |(needed_bytes, available_bytes)| SolveError::OutOfMemory {
            needed_bytes,
            available_bytes,
        },
    )?;
    let mut ws = PencilWorkspace::default();
    if let Some(factor) = pencil.factor_llt(0.0) {
        // One block solve serves the load and the probe's first inverse-iteration step:
        // `[f, M X₀]` (the factor is read once for all columns).
        let (block, steps) = PROBE;
        let x0 = probe_start(f.len(), block);
        let mx0 = if is_massless(m) { x0 } else { apply(m, &x0) };
        let mut rhs = Mat::<f64>::from_fn(f.len(), 1 + mx0.ncols(), |i, j| {
            if j == 0 {
                f[i]
            } else {
                mx0[(i, j - 1)]
            }
        });
        pencil.solve_in_place(&factor, rhs.as_mut(), &mut ws);
        let mut q: Vec<f64> = (0..f.len()).map(|i| rhs[(i, 0)]).collect();
        refine(&pencil, &factor, f, &mut q, &mut ws);
        let finite = q.iter().all(|v| v.is_finite());
        let first = rhs.as_ref().subcols(1, mx0.ncols()).to_owned();
        let probe = ritz_vectors_from(&pencil, &factor, m, first, steps.saturating_sub(1), &mut ws);
        if finite && !probe.iter().any(|v| is_free(v)) {
            return Ok(StaticSolution::Solved {
                q,
                factor_nonzeros: pencil.factor_len(),
            });
        }
    }
    // Not held (or not factorizable): find the free motions on a shifted factorization.
    let scale = pencil.spectral_scale();
    let mut sigma = -super::DEFAULT_SHIFT_FRACTION * scale;
    for _ in 0..4 {
        if let Some(factor) = pencil.factor_llt(sigma) {
            let motions: Vec<Vec<f64>> = ritz_vectors(&pencil, &factor, m, SEARCH, &mut ws)
                .into_iter()
                .filter(|v| is_free(v))
                .collect();
            return Ok(StaticSolution::Free { motions });
        }
        sigma *= 1e3;
    }
    Err(SolveError::NotPositiveDefinite {
        shift: -super::DEFAULT_SHIFT_FRACTION * scale,
    })
}

/// Iterative refinement `q ← q + K⁻¹(f − K q)` in working precision, driven by the
/// componentwise backward error `ω = maxᵢ |f − K q|ᵢ / (|K| |q| + |f|)ᵢ` as in LAPACK's
/// `dporfs` (Arioli, Demmel & Duff, *SIAM J. Matrix Anal. Appl.* 10, 1989): a step is taken
/// while ω exceeds the rounding floor of its own evaluation and the previous step at least
/// halved it (at most [`REFINEMENT_STEPS`] steps). The floor is `γ_{c+1} = (c+1)u / (1 − (c+1)u)`
/// with `c` the most nonzeros in a column of K and `u = 2⁻⁵³`: the computed residual of a row
/// with `c` terms is only known to within `γ_{c+1} (|K| |q| + |f|)ᵢ` (Higham, *Accuracy and
/// Stability of Numerical Algorithms*, 2nd ed., §3.5 and §12.2), so below it a step cannot
/// lower ω. Refinement recovers the digits the factorization of an ill-conditioned K (thin
/// shells on stiff beams) loses, so the reactions balance the loads to round-off; a backward
/// stable solve, the usual case, takes no step.
fn refine(
    pencil: &SparsePencil<'_>,
    factor: &PencilFactor,
    f: &[f64],
    q: &mut [f64],
    ws: &mut PencilWorkspace,
) {
    let k = pencil.k;
    let widest = (0..k.ncols())
        .map(|j| k.symbolic().col_range(j).len())
        .max()
        .unwrap_or(0);
    let cu = (widest + 1) as f64 * f64::EPSILON / 2.0;
    let floor = cu / (1.0 - cu);
    let (mut r, mut omega) = residual_and_backward_error(k, f, q);
    let mut previous = f64::INFINITY;
    for _ in 0..REFINEMENT_STEPS {
        if !(omega > floor && omega <= 0.5 * previous) {
            return;
        }
        let mut dq = Mat::<f64>::from_fn(q.len(), 1, |i, _| r[i]);
        pencil.solve_in_place(factor, dq.as_mut(), ws);
        let trial: Vec<f64> = q.iter().enumerate().map(|(i, v)| v + dq[(i, 0)]).collect();
        let (r_trial, omega_trial) = residual_and_backward_error(k, f, &trial);
        if omega_trial.is_nan() || omega_trial >= omega {
            return;
        }
        q.copy_from_slice(&trial);
        (r, previous, omega) = (r_trial, omega, omega_trial);
    }
}

/// Most refinement steps of a static solve.
const REFINEMENT_STEPS: usize = 3;

/// The residual `r = f − K q` and the componentwise backward error
/// `maxᵢ |rᵢ| / (|K| |q| + |f|)ᵢ` (rows whose denominator vanishes count only if their
/// residual does not; NaN if anything is not finite), in one pass over `K`.
fn residual_and_backward_error(
    k: SparseColMatRef<'_, usize, f64>,
    f: &[f64],
    q: &[f64],
) -> (Vec<f64>, f64) {
    let mut r = f.to_vec();
    let mut scale: Vec<f64> = f.iter().map(|v| v.abs()).collect();
    for (j, &qj) in q.iter().enumerate() {
        let range = k.symbolic().col_range(j);
        let rows = &k.symbolic().row_idx()[range.clone()];
        for (&i, &v) in rows.iter().zip(&k.val()[range]) {
            r[i] -= v * qj;
            scale[i] += (v * qj).abs();
        }
    }
    let mut omega = 0.0f64;
    for (ri, si) in r.iter().zip(&scale) {
        let ratio = if *si > 0.0 {
            ri.abs() / si
        } else if *ri == 0.0 {
            0.0
        } else {
            f64::INFINITY
        };
        if ratio.is_nan() {
            return (r, f64::NAN);
        }
        omega = omega.max(ratio);
    }
    (r, omega)
}

/// `y = A x` for one vector.
fn apply(a: SparseColMatRef<'_, usize, f64>, x: &Mat<f64>) -> Mat<f64> {
    let mut y = Mat::<f64>::zeros(x.nrows(), x.ncols());
    pencil_matmul(a, x.as_ref(), y.as_mut());
    y
}

/// Orthonormalises the columns of `x` in place (modified Gram–Schmidt, twice); a column that
/// vanishes is replaced by zeros.
fn orthonormalize(x: &mut Mat<f64>) {
    let (n, b) = (x.nrows(), x.ncols());
    for _pass in 0..2 {
        for j in 0..b {
            for i in 0..j {
                let dot: f64 = (0..n).map(|r| x[(r, i)] * x[(r, j)]).sum();
                for r in 0..n {
                    let v = x[(r, i)];
                    x[(r, j)] -= dot * v;
                }
            }
            let norm = (0..n).map(|r| x[(r, j)].powi(2)).sum::<f64>().sqrt();
            let inv = if norm > 0.0 && norm.is_finite() {
                1.0 / norm
            } else {
                0.0
            };
            for r in 0..n {
                x[(r, j)] *= inv;
            }
        }
    }
}

/// The probe's fixed start block: `block` orthonormal columns from an xorshift sequence (the
/// same probe, and the same report, on every run).
fn probe_start(n: usize, block: usize) -> Mat<f64> {
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut x = Mat::<f64>::from_fn(n, block.min(n), |_, _| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    });
    orthonormalize(&mut x);
    x
}

/// Ritz vectors of `(K, M)` from `steps` of block inverse iteration with `block` vectors on a
/// factorization of `K − σM`, lowest Ritz value first.
fn ritz_vectors(
    pencil: &SparsePencil<'_>,
    factor: &PencilFactor,
    m: SparseColMatRef<'_, usize, f64>,
    (block, steps): (usize, usize),
    ws: &mut PencilWorkspace,
) -> Vec<Vec<f64>> {
    let x = probe_start(pencil.dim(), block);
    let mut y = if is_massless(m) { x } else { apply(m, &x) };
    pencil.solve_in_place(factor, y.as_mut(), ws);
    ritz_vectors_from(pencil, factor, m, y, steps.saturating_sub(1), ws)
}

fn is_massless(m: SparseColMatRef<'_, usize, f64>) -> bool {
    m.val().iter().all(|&v| v == 0.0)
}

/// [`ritz_vectors`] continued from the first step's images `y = (K − σM)⁻¹ M X₀`: `steps`
/// more steps, then the Rayleigh–Ritz step.
fn ritz_vectors_from(
    pencil: &SparsePencil<'_>,
    factor: &PencilFactor,
    m: SparseColMatRef<'_, usize, f64>,
    mut x: Mat<f64>,
    steps: usize,
    ws: &mut PencilWorkspace,
) -> Vec<Vec<f64>> {
    let (n, b) = (x.nrows(), x.ncols());
    let massless = is_massless(m);
    orthonormalize(&mut x);
    for _ in 0..steps {
        let mut y = if massless { x.clone() } else { apply(m, &x) };
        pencil.solve_in_place(factor, y.as_mut(), ws);
        x = y;
        orthonormalize(&mut x);
    }
    let kx = apply(pencil.k, &x);
    let mx = apply(m, &x);
    let small = |a: &Mat<f64>| {
        DMatrix::<f64>::from_fn(b, b, |i, j| {
            (0..n).map(|r| x[(r, i)] * a[(r, j)]).sum::<f64>()
        })
    };
    let mut ks = small(&kx);
    let mut ms = small(&mx);
    ks = (&ks + ks.transpose()) * 0.5;
    ms = (&ms + ms.transpose()) * 0.5;
    // Generalized b × b problem through B = L Lᵀ; plain K eigenvectors if B is singular.
    let coefficients: DMatrix<f64> = match ms.clone().cholesky() {
        Some(ch) if !massless => {
            let l = ch.l();
            let l_inv = l
                .clone()
                .try_inverse()
                .unwrap_or_else(|| DMatrix::identity(b, b));
            let c = &l_inv * &ks * l_inv.transpose();
            let c = (&c + c.transpose()) * 0.5;
            let eig = c.symmetric_eigen();
            let order = ascending(eig.eigenvalues.as_slice());
            let y = l_inv.transpose() * eig.eigenvectors;
            DMatrix::from_fn(b, b, |i, j| y[(i, order[j])])
        }
        _ => {
            let eig = ks.symmetric_eigen();
            let order = ascending(eig.eigenvalues.as_slice());
            DMatrix::from_fn(b, b, |i, j| eig.eigenvectors[(i, order[j])])
        }
    };
    (0..b)
        .map(|j| {
            (0..n)
                .map(|r| (0..b).map(|i| x[(r, i)] * coefficients[(i, j)]).sum())
                .collect()
        })
        .collect()
}

fn ascending(values: &[f64]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&a, &b| values[a].total_cmp(&values[b]).then(a.cmp(&b)));
    order
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::sparse::{SparseColMat, Triplet};

    /// Stiffness and unit mass of a chain of `k.len()` springs in series, fixed at the left,
    /// both triangles stored.
    fn spring_chain(k: &[f64]) -> (SparseColMat<usize, f64>, SparseColMat<usize, f64>) {
        let n = k.len();
        let mut t = Vec::new();
        for (e, &ke) in k.iter().enumerate() {
            // Spring e joins node e (the support when e = 0) and node e + 1; unknowns are
            // nodes 1..=n, so spring e couples unknowns e − 1 and e.
            t.push(Triplet::new(e, e, ke));
            if e > 0 {
                t.push(Triplet::new(e - 1, e - 1, ke));
                t.push(Triplet::new(e - 1, e, -ke));
                t.push(Triplet::new(e, e - 1, -ke));
            }
        }
        let stiffness = SparseColMat::try_new_from_triplets(n, n, &t).unwrap();
        let unit: Vec<_> = (0..n).map(|i| Triplet::new(i, i, 1.0)).collect();
        (
            stiffness,
            SparseColMat::try_new_from_triplets(n, n, &unit).unwrap(),
        )
    }

    /// A chain alternating stiff (10¹² N/m) and soft (1 N/m) springs under a tip force P: the
    /// exact displacement of node i is P Σ_{e≤i} 1/k_e (springs in series). Twelve decades
    /// between neighbouring stiffnesses, yet the solution matches to round-off and the
    /// componentwise backward error is at its floor (Cholesky is backward stable; refinement
    /// takes no step).
    #[test]
    fn stiff_soft_spring_chain_matches_the_series_formula() {
        let springs: Vec<f64> = (0..40)
            .map(|e| if e % 2 == 0 { 1e12 } else { 1.0 })
            .collect();
        let (k, m) = spring_chain(&springs);
        let p = 3.0;
        let mut f = vec![0.0; springs.len()];
        f[springs.len() - 1] = p;
        let StaticSolution::Solved { q, .. } =
            solve_static(k.as_ref(), m.as_ref(), &f, &|_| false).unwrap()
        else {
            panic!("a chain fixed at one end is held");
        };
        let mut exact = 0.0;
        for (i, &ke) in springs.iter().enumerate() {
            exact += p / ke;
            assert!(
                (q[i] - exact).abs() <= 1e-13 * exact,
                "node {}: {} against {exact}",
                i + 1,
                q[i]
            );
        }
        let (_, omega) = residual_and_backward_error(k.as_ref(), &f, &q);
        // The floor γ_{c+1} ≈ 4u = 2ε with c = 3 nonzeros per column (tridiagonal).
        assert!(omega <= 2.0 * f64::EPSILON, "backward error {omega:e}");
    }

    /// A free chain (no spring to the support) is reported free, not solved.
    #[test]
    fn a_loose_chain_is_free() {
        let springs = [0.0, 5.0, 5.0];
        let (k, m) = spring_chain(&springs);
        let is_free = |v: &[f64]| {
            let spread = v.iter().fold(0.0f64, |a, x| a.max((x - v[0]).abs()));
            spread <= 1e-8 * v[0].abs()
        };
        let out = solve_static(k.as_ref(), m.as_ref(), &[0.0, 0.0, 1.0], &is_free).unwrap();
        assert!(matches!(out, StaticSolution::Free { motions } if !motions.is_empty()));
    }
}
