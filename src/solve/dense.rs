//! Dense shift-invert reduction of `K φ = λ M φ`.
//!
//! With `K − σM = L Lᵀ`, the pencil becomes the standard symmetric problem `C y = μ y`,
//! `C = L⁻¹ M L⁻ᵀ`, with `λ = σ + 1/μ` and `φ = L⁻ᵀ y`. The lowest λ are the largest μ; DOFs without mass give `μ = 0` (λ = ∞) and are
//! never returned. Reducing with the stiffness-side factor rather than M's keeps the low modes
//! accurate to ~1e-8 where M's factor loses digits (faer-notes), and does not need M definite.
//!
//! The shift: σ = 0 whenever K itself factors with no pivot below [`UNSHIFTED_PIVOT_RATIO`] of
//! its diagonal entry, i.e. the model has no rigid-body or mechanism freedom. Unshifted, the
//! eigen solver's absolute error ε‖C‖ = ε/λ₁ is relative to the lowest mode itself, and the
//! Cholesky factor's error acts element by element (Demmel & Veselić 1992, on the accuracy of
//! Cholesky-based eigenvalues relative to the scaled condition number), so a part 10¹² times
//! stiffer than the rest does not spoil the soft part's low modes. A negative shift, needed
//! for singular K, measures every μ against 1/|σ| instead; any |σ| small enough to keep the low
//! modes of such a model while K − σM stays definite may not exist.
//!
//! Cost is O(n³) time and O(n²) memory: use it below a few thousand DOFs
//! ([`super::sparse`] beyond).

use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::sparse::SparseColMatRef;
use faer::{Mat, Side};

use super::{
    backward_errors, default_shift, finite_entries, normalize_sign, residuals, EigenOptions,
    EigenSolution, SolveError, SturmCheck,
};

/// The lowest `options.modes` eigenpairs (or those nearest `options.shift`) by dense reduction.
pub fn solve_dense(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
    options: &EigenOptions,
) -> Result<EigenSolution, SolveError> {
    let n = k.nrows();
    if n == 0 {
        return Err(SolveError::Empty);
    }
    if !finite_entries(k) || !finite_entries(m) {
        return Err(SolveError::NonFinite);
    }
    let par = faer::get_global_parallelism();

    let mut stiffness = Mat::<f64>::zeros(n, n);
    let mut mass = Mat::<f64>::zeros(n, n);
    scatter(k, &mut stiffness, 1.0);
    scatter(m, &mut mass, 1.0);
    if let Some(llt) = unshifted_factor(&stiffness) {
        let (eigenvalues, vectors) = reduce(m, &mass, &llt, 0.0, options, par)?;
        return Ok(finish(k, m, eigenvalues, vectors, 0.0));
    }
    // Singular K: shift-invert about σ < 0. The absolute error of λ is about
    // ε (λ + |σ|)²/|σ|: a tiny |σ| keeps the low modes but can cost the highest requested ones
    // their last digits (e.g. a single free element asked for half its spectrum), so pairs that
    // miss the backward-error tolerance are recomputed about σ = −λ_max of the request, where
    // the error is at most 4ελ_max.
    let sigma = default_shift(k, m)?;
    let (mut eigenvalues, mut vectors) = shifted(m, &stiffness, &mass, sigma, options, par)?;
    let backward = backward_errors(k, m, &eigenvalues, vectors.as_ref());
    let lambda_top = eigenvalues.iter().copied().fold(0.0, f64::max);
    if backward.iter().any(|&b| b > RETRY_BACKWARD_ERROR) && -lambda_top < sigma {
        let sigma2 = -lambda_top;
        if let Ok((values2, vectors2)) = shifted(m, &stiffness, &mass, sigma2, options, par) {
            // Take the second pass's pairs from the first failing one on, starting at the
            // head of its cluster: mixing two passes' bases of one multiple eigenvalue would
            // not be M-orthogonal, while eigenvectors of distinct eigenvalues are.
            let backward2 = backward_errors(k, m, &values2, vectors2.as_ref());
            let first_bad = backward.iter().position(|&b| b > RETRY_BACKWARD_ERROR);
            if let (true, Some(mut from)) = (values2.len() == eigenvalues.len(), first_bad) {
                while from > 0
                    && (eigenvalues[from] - eigenvalues[from - 1]).abs()
                        <= 1e-8 * eigenvalues[from].abs()
                {
                    from -= 1;
                }
                let worst = |b: &[f64]| b[from..].iter().copied().fold(0.0, f64::max);
                if worst(&backward2) < worst(&backward) {
                    for c in from..eigenvalues.len() {
                        eigenvalues[c] = values2[c];
                        for r in 0..n {
                            vectors[(r, c)] = vectors2[(r, c)];
                        }
                    }
                }
            }
        }
    }
    Ok(finish(k, m, eigenvalues, vectors, sigma))
}

/// Backward error above which the singular-K path recomputes a pair about a second shift: a
/// tenth of the modal analysis' acceptance tolerance ([`crate::modal::BACKWARD_ERROR_TOLERANCE`]).
const RETRY_BACKWARD_ERROR: f64 = 1e-13;

/// Factors `K − σM` and reduces.
fn shifted(
    m: SparseColMatRef<'_, usize, f64>,
    stiffness: &Mat<f64>,
    mass: &Mat<f64>,
    sigma: f64,
    options: &EigenOptions,
    par: faer::Par,
) -> Result<(Vec<f64>, Mat<f64>), SolveError> {
    let mut a = stiffness.clone();
    scatter(m, &mut a, -sigma);
    let llt = a
        .llt(Side::Lower)
        .map_err(|_| SolveError::NotPositiveDefinite { shift: sigma })?;
    reduce(m, mass, &llt, sigma, options, par)
}

fn finish(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
    eigenvalues: Vec<f64>,
    vectors: Mat<f64>,
    sigma: f64,
) -> EigenSolution {
    let residuals = residuals(k, m, &eigenvalues, vectors.as_ref());
    EigenSolution {
        eigenvalues,
        eigenvectors: vectors,
        residuals,
        shift: sigma,
        sturm_check: SturmCheck::NotApplicable,
    }
}

/// The reduction `C = L⁻¹ M L⁻ᵀ` for `K − σM = L Lᵀ`, its eigen-decomposition, and the lowest
/// (or nearest `options.shift`) pairs mapped back, mass-normalised and sign-fixed.
fn reduce(
    m: SparseColMatRef<'_, usize, f64>,
    mass: &Mat<f64>,
    llt: &faer::linalg::solvers::Llt<f64>,
    sigma: f64,
    options: &EigenOptions,
    par: faer::Par,
) -> Result<(Vec<f64>, Mat<f64>), SolveError> {
    let n = mass.nrows();
    let l = llt.L();
    // C = L⁻¹ (L⁻¹ M)ᵀ, using M = Mᵀ.
    let mut x = mass.clone();
    solve_lower_triangular_in_place(l, x.as_mut(), par);
    let mut c = x.transpose().to_owned();
    solve_lower_triangular_in_place(l, c.as_mut(), par);
    for j in 0..n {
        for i in (j + 1)..n {
            let s = 0.5 * (c[(i, j)] + c[(j, i)]);
            c[(i, j)] = s;
            c[(j, i)] = s;
        }
    }
    let evd = c
        .self_adjoint_eigen(Side::Lower)
        .map_err(|e| SolveError::NotConverged(format!("dense symmetric eigen solver: {e:?}")))?;
    let mu = evd.S().column_vector();
    let u = evd.U();

    // μ at round-off level belongs to massless DOFs (λ = ∞).
    let mu_max = (0..n).map(|i| mu[i]).fold(0.0, f64::max);
    if mu_max <= 0.0 {
        return Err(SolveError::TooManyModes {
            requested: options.modes,
            available: 0,
        });
    }
    let mu_floor = mu_max * f64::EPSILON * (n as f64) * 16.0;
    // Ascending μ from faer, so descending index is ascending λ.
    let mut candidates: Vec<(usize, f64)> = (0..n)
        .rev()
        .filter(|&i| mu[i] > mu_floor)
        .map(|i| (i, sigma + 1.0 / mu[i]))
        .collect();
    if candidates.is_empty() {
        return Err(SolveError::TooManyModes {
            requested: options.modes,
            available: 0,
        });
    }
    if let Some(target) = options.shift {
        // Nearest the target first; stable so ties keep ascending order.
        candidates.sort_by(|a, b| (a.1 - target).abs().total_cmp(&(b.1 - target).abs()));
    }
    candidates.truncate(options.modes.max(1));
    candidates.sort_by(|a, b| a.1.total_cmp(&b.1));

    let count = candidates.len();
    let mut vectors = Mat::<f64>::zeros(n, count);
    for (col, &(i, _)) in candidates.iter().enumerate() {
        for r in 0..n {
            vectors[(r, col)] = u[(r, i)];
        }
    }
    solve_upper_triangular_in_place(l.transpose(), vectors.as_mut(), par);
    let eigenvalues: Vec<f64> = candidates.iter().map(|c| c.1).collect();
    mass_normalize(m, &mut vectors)?;
    normalize_sign(&mut vectors);
    Ok((eigenvalues, vectors))
}

/// Smallest Cholesky pivot of K, relative to its diagonal entry (`L_ii² / K_ii`), for which K is
/// factored unshifted. A rigid-body or mechanism freedom leaves a pivot at round-off level
/// (~1e-16 of its diagonal); the softest genuine pivots of the models flapmodal meets (a 50 µm
/// film on carbon links, a 10¹² stiffness contrast) stay far above it.
pub const UNSHIFTED_PIVOT_RATIO: f64 = 1e-10;

/// The Cholesky factor of K when K is positive definite with every pivot above
/// [`UNSHIFTED_PIVOT_RATIO`] of its diagonal entry.
fn unshifted_factor(stiffness: &Mat<f64>) -> Option<faer::linalg::solvers::Llt<f64>> {
    let llt = stiffness.llt(Side::Lower).ok()?;
    let l = llt.L();
    let well_posed = (0..stiffness.nrows()).all(|i| {
        let pivot = l[(i, i)] * l[(i, i)];
        pivot.is_finite() && pivot >= UNSHIFTED_PIVOT_RATIO * stiffness[(i, i)]
    });
    well_posed.then_some(llt)
}

fn scatter(s: SparseColMatRef<'_, usize, f64>, dst: &mut Mat<f64>, scale: f64) {
    let sym = s.symbolic();
    let (ptr, idx, val) = (sym.col_ptr(), sym.row_idx(), s.val());
    for j in 0..s.ncols() {
        for p in ptr[j]..ptr[j + 1] {
            dst[(idx[p], j)] += scale * val[p];
        }
    }
}

/// Scales each column to `φᵀ M φ = 1`.
pub(crate) fn mass_normalize(
    m: SparseColMatRef<'_, usize, f64>,
    vectors: &mut Mat<f64>,
) -> Result<(), SolveError> {
    for c in 0..vectors.ncols() {
        let phi = vectors.col_as_slice(c);
        let mphi = super::spmv(m, phi);
        let q: f64 = phi.iter().zip(&mphi).map(|(a, b)| a * b).sum();
        if !(q.is_finite() && q > 0.0) {
            return Err(SolveError::NotConverged(format!(
                "mode {} has non-positive modal mass {q:e}",
                c + 1
            )));
        }
        let s = 1.0 / q.sqrt();
        for v in vectors.col_as_slice_mut(c) {
            *v *= s;
        }
    }
    Ok(())
}
