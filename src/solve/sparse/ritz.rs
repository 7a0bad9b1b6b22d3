//! Rayleigh–Ritz refinement of the Lanczos solver's Ritz vectors on the original pencil
//! `(K, M)`, the residual test against its rounding floor, and the dense shift-invert reduction
//! that replaces the Krylov iteration on tiny models (steps 4 and 5 of [`super`]).
//!
//! Rayleigh–Ritz: with a basis `Z`, `λ` and `c` solve `(ZᵀKZ) c = λ (ZᵀMZ) c`, `φ = Z c`,
//! `φᵀMφ = I` (Parlett, *The Symmetric Eigenvalue Problem*, ch. 11). The residual
//! `‖Kφ − λMφ‖` is measured against [`crate::solve::residual_denominator`]; its rounding floor
//! is `64 ε ‖|K||φ| + |λ||M||φ|‖` (Higham, *Accuracy and Stability of Numerical Algorithms*,
//! 2nd ed., §3.5, for the products).

use faer::linalg::matmul::matmul;
use faer::linalg::triangular_solve;
use faer::sparse::SparseColMatRef;
use faer::{Accum, Mat, MatRef, Par, Side};

use super::pencil::{abs_matmul, sym_matmul, Pencil};
use super::sturm::{clear_gap, SturmOutcome};
use super::Search;
use crate::solve::{EigenSolution, SolveError, SturmCheck};

/// Converged eigenpairs of the original pencil, ascending in `λ`.
pub(super) struct Candidates {
    pub(super) lambda: Vec<f64>,
    pub(super) phi: Mat<f64>,
    pub(super) residual: Vec<f64>,
}

/// Every residual above the tolerance is within 4× of its rounding floor
/// `64 ε ‖|K||φ| + |λ||M||φ|‖ / denominator`: no iteration can improve it.
pub(super) fn at_rounding_floor(
    pencil: &Pencil<'_>,
    c: &Candidates,
    selected: &[usize],
    search: &Search,
) -> bool {
    let n = pencil.dim();
    let bad: Vec<usize> = selected
        .iter()
        .copied()
        .filter(|&j| c.residual[j] > search.tolerance)
        .collect();
    let phi = Mat::from_fn(n, bad.len(), |i, j| c.phi[(i, bad[j])]);
    let phi_abs = Mat::from_fn(n, bad.len(), |i, j| phi[(i, j)].abs());
    let mut kabs = Mat::zeros(n, bad.len());
    let mut mabs = Mat::zeros(n, bad.len());
    let mut kphi = Mat::zeros(n, bad.len());
    let mut mphi = Mat::zeros(n, bad.len());
    abs_matmul(pencil.k, phi_abs.as_ref(), kabs.as_mut());
    abs_matmul(pencil.m, phi_abs.as_ref(), mabs.as_mut());
    sym_matmul(pencil.k, phi.as_ref(), kphi.as_mut());
    sym_matmul(pencil.m, phi.as_ref(), mphi.as_mut());
    bad.iter().enumerate().all(|(col, &j)| {
        let lam = c.lambda[j];
        let scale = (0..n)
            .map(|i| (kabs[(i, col)] + lam.abs() * mabs[(i, col)]).powi(2))
            .sum::<f64>()
            .sqrt();
        let denom = residual_denominator(kphi.as_ref(), mphi.as_ref(), col, lam, search.zero_scale);
        c.residual[j] <= 4.0 * 64.0 * f64::EPSILON * scale / denom
    })
}

pub(super) fn col_norm(x: MatRef<'_, f64>, j: usize) -> f64 {
    x.col(j).iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// [`crate::solve::residual_denominator`] for column `j` of `Kφ`, `Mφ`.
pub(super) fn residual_denominator(
    kphi: MatRef<'_, f64>,
    mphi: MatRef<'_, f64>,
    j: usize,
    lambda: f64,
    zero_scale: f64,
) -> f64 {
    crate::solve::residual_denominator(col_norm(kphi, j), col_norm(mphi, j), lambda, zero_scale)
}

/// Rayleigh–Ritz on `(K, M)` with the basis `z`: `λ`, `φ = z c` with `φᵀMφ = I`, residuals.
pub(super) fn rayleigh_ritz(
    pencil: &Pencil<'_>,
    mut z: Mat<f64>,
    zero_scale: f64,
    sigma: f64,
) -> Result<Candidates, SolveError> {
    let n = pencil.dim();
    let p = z.ncols();
    let mut mz = Mat::zeros(n, p);
    sym_matmul(pencil.m, z.as_ref(), mz.as_mut());
    // Unit M-norm columns keep the projected mass matrix near I. A column without mass is a
    // direction with neither mass nor stiffness (OP amplified it without bound).
    for j in 0..p {
        let s: f64 = z
            .col(j)
            .iter()
            .zip(mz.col(j).iter())
            .map(|(a, b)| a * b)
            .sum();
        if !(s > 0.0 && s.is_finite()) {
            return Err(SolveError::NotPositiveDefinite { shift: sigma });
        }
        let inv = 1.0 / s.sqrt();
        for i in 0..n {
            z[(i, j)] *= inv;
            mz[(i, j)] *= inv;
        }
    }
    let mut kz = Mat::zeros(n, p);
    sym_matmul(pencil.k, z.as_ref(), kz.as_mut());
    let mut kr = Mat::<f64>::zeros(p, p);
    let mut mr = Mat::<f64>::zeros(p, p);
    matmul(
        kr.as_mut(),
        Accum::Replace,
        z.transpose(),
        kz.as_ref(),
        1.0,
        Par::Seq,
    );
    matmul(
        mr.as_mut(),
        Accum::Replace,
        z.transpose(),
        mz.as_ref(),
        1.0,
        Par::Seq,
    );
    let kr = Mat::from_fn(p, p, |i, j| 0.5 * (kr[(i, j)] + kr[(j, i)]));
    let mr = Mat::from_fn(p, p, |i, j| 0.5 * (mr[(i, j)] + mr[(j, i)]));
    let llt = mr
        .llt(Side::Lower)
        .map_err(|_| SolveError::NotPositiveDefinite { shift: sigma })?;
    let l = llt.L();
    // C = L⁻¹ Kr L⁻ᵀ.
    let mut c = kr;
    triangular_solve::solve_lower_triangular_in_place(l, c.as_mut(), Par::Seq);
    let mut ct = c.transpose().to_owned();
    triangular_solve::solve_lower_triangular_in_place(l, ct.as_mut(), Par::Seq);
    let ct = Mat::from_fn(p, p, |i, j| 0.5 * (ct[(i, j)] + ct[(j, i)]));
    let evd = ct
        .self_adjoint_eigen(Side::Lower)
        .map_err(|e| SolveError::NotConverged(format!("Rayleigh–Ritz: {e:?}")))?;
    let lambda: Vec<f64> = (0..p).map(|i| evd.S()[i]).collect();
    // φ = Z L⁻ᵀ U, and Kφ, Mφ from KZ, MZ without further products with K, M.
    let mut coef = evd.U().to_owned();
    triangular_solve::solve_upper_triangular_in_place(l.transpose(), coef.as_mut(), Par::Seq);
    // Each input is freed as soon as its combination exists (peak memory: four n × p blocks).
    let combine = |x: Mat<f64>| {
        let mut out = Mat::zeros(n, p);
        matmul(
            out.as_mut(),
            Accum::Replace,
            x.as_ref(),
            coef.as_ref(),
            1.0,
            Par::Seq,
        );
        out
    };
    let phi = combine(z);
    let kphi = combine(kz);
    let mphi = combine(mz);
    let residual = (0..p)
        .map(|j| {
            let r = (0..n)
                .map(|i| (kphi[(i, j)] - lambda[j] * mphi[(i, j)]).powi(2))
                .sum::<f64>()
                .sqrt();
            r / residual_denominator(kphi.as_ref(), mphi.as_ref(), j, lambda[j], zero_scale)
        })
        .collect();
    Ok(Candidates {
        lambda,
        phi,
        residual,
    })
}

/// Small models: all finite eigenpairs from a dense shift-invert reduction
/// `C = L⁻¹ M L⁻ᵀ`, `K − σM = L Lᵀ`, `λ = σ + 1/μ`; `μ ≈ 0` is a massless direction (`λ = ∞`).
pub(super) fn dense_candidates(
    pencil: &Pencil<'_>,
    default_shift: f64,
    search: &Search,
) -> Result<Candidates, SolveError> {
    let n = pencil.dim();
    let dense = |a: SparseColMatRef<'_, usize, f64>| {
        let mut d = Mat::<f64>::zeros(n, n);
        for j in 0..n {
            let range = a.symbolic().col_range(j);
            for (&i, &v) in a.symbolic().row_idx()[range.clone()]
                .iter()
                .zip(&a.val()[range])
            {
                d[(i, j)] += v;
            }
        }
        d
    };
    let kd = dense(pencil.k);
    let md = dense(pencil.m);
    let mut sigma = default_shift;
    let mut chol = None;
    for _ in 0..4 {
        let a = Mat::from_fn(n, n, |i, j| kd[(i, j)] - sigma * md[(i, j)]);
        if let Ok(l) = a.llt(Side::Lower) {
            chol = Some(l);
            break;
        }
        sigma *= 1e3;
    }
    let Some(chol) = chol else {
        return Err(SolveError::NotPositiveDefinite {
            shift: default_shift,
        });
    };
    let l = chol.L();
    let mut c = md;
    triangular_solve::solve_lower_triangular_in_place(l, c.as_mut(), Par::Seq);
    let mut ct = c.transpose().to_owned();
    triangular_solve::solve_lower_triangular_in_place(l, ct.as_mut(), Par::Seq);
    let ct = Mat::from_fn(n, n, |i, j| 0.5 * (ct[(i, j)] + ct[(j, i)]));
    let evd = ct
        .self_adjoint_eigen(Side::Lower)
        .map_err(|e| SolveError::NotConverged(format!("dense eigen decomposition: {e:?}")))?;
    let mu_max = (0..n).map(|i| evd.S()[i]).fold(0.0f64, f64::max);
    let mut finite: Vec<(f64, usize)> = (0..n)
        .filter(|&i| evd.S()[i] > 1e3 * n as f64 * f64::EPSILON * mu_max)
        .map(|i| (sigma + 1.0 / evd.S()[i], i))
        .collect();
    finite.sort_by(|a, b| a.0.total_cmp(&b.0));
    // The wanted pairs and two neighbours on each side (for the Sturm fences).
    let lam: Vec<f64> = finite.iter().map(|x| x.0).collect();
    let sel = select_modes(&lam, search.modes.min(lam.len()), search.user_shift);
    let (Some(&first), Some(&last)) = (sel.first(), sel.last()) else {
        return Err(SolveError::TooManyModes {
            requested: search.modes,
            available: 0,
        });
    };
    // Extend past any cluster so that one eigenvalue beyond a clear gap is kept on each side.
    let mut lo = first;
    while lo > 0 && !clear_gap(lam[lo - 1], lam[lo], search.scale) {
        lo -= 1;
    }
    lo = lo.saturating_sub(1);
    let mut hi = last + 1;
    while hi < lam.len() && !clear_gap(lam[hi - 1], lam[hi], search.scale) {
        hi += 1;
    }
    hi = (hi + 1).min(lam.len());
    let keep: Vec<usize> = (lo..hi).map(|q| finite[q].1).collect();
    let mut y = Mat::from_fn(n, keep.len(), |i, j| evd.U()[(i, keep[j])]);
    triangular_solve::solve_upper_triangular_in_place(l.transpose(), y.as_mut(), Par::Seq);
    rayleigh_ritz(pencil, y, search.zero_scale, sigma)
}

/// Indices (into ascending `lambda`) of the `modes` eigenvalues nearest `shift`, or the lowest.
pub(super) fn select_modes(lambda: &[f64], modes: usize, shift: Option<f64>) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..lambda.len()).collect();
    if let Some(s) = shift {
        idx.sort_by(|&a, &b| (lambda[a] - s).abs().total_cmp(&(lambda[b] - s).abs()));
    }
    let mut sel: Vec<usize> = idx.into_iter().take(modes).collect();
    sel.sort_unstable();
    sel
}

pub(super) fn assemble_solution(
    c: &Candidates,
    selected: &[usize],
    sigma: f64,
    sturm: SturmOutcome,
) -> EigenSolution {
    let n = c.phi.nrows();
    let mut eigenvectors = Mat::from_fn(n, selected.len(), |i, j| c.phi[(i, selected[j])]);
    // Same sign convention as the dense solver (largest entry positive): reproducible shapes.
    crate::solve::normalize_sign(&mut eigenvectors);
    EigenSolution {
        eigenvalues: selected.iter().map(|&j| c.lambda[j]).collect(),
        eigenvectors,
        residuals: selected.iter().map(|&j| c.residual[j]).collect(),
        shift: sigma,
        sturm_check: match sturm {
            SturmOutcome::Passed => SturmCheck::Passed,
            _ => SturmCheck::Failed,
        },
    }
}
