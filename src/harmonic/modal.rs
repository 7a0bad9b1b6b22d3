//! Modal superposition with the residual static correction (see the module docs of
//! [`super`]): uncoupled modal equations for Rayleigh damping, the projected coupled system for
//! non-proportional damping.

use faer::linalg::solvers::Solve;
use faer::{c64, Mat, Par};

use super::{HarmonicModel, Modes};
use crate::error::Error;
use crate::solve::sparse::{PencilWorkspace, SparsePencil};

/// `Φᵀ A Φ` for a sparse A.
fn project(a: &sprs::CsMat<f64>, phi: &Mat<f64>) -> Mat<f64> {
    let m = phi.ncols();
    let mut a_phi = Mat::<f64>::zeros(phi.nrows(), m);
    for (v, (i, j)) in a.iter() {
        for c in 0..m {
            a_phi[(i, c)] += v * phi[(j, c)];
        }
    }
    phi.transpose() * &a_phi
}

/// The response DOFs at every frequency (Hz), `[frequency][response]`.
pub(super) fn solve(
    model: &HarmonicModel<'_>,
    modes: &Modes,
    frequencies: &[f64],
    file: &str,
) -> Result<Vec<Vec<c64>>, Error> {
    let phi = &modes.vectors;
    let (n, m) = (phi.nrows(), phi.ncols());
    let lambda = &modes.eigenvalues;
    let g: Vec<f64> = (0..m)
        .map(|k| (0..n).map(|r| phi[(r, k)] * model.load[r]).sum())
        .collect();
    // Response rows in modal coordinates.
    let a: Vec<Vec<f64>> = model
        .rows
        .iter()
        .map(|row| {
            (0..m)
                .map(|k| row.iter().map(|&(j, t)| t * phi[(j, k)]).sum())
                .collect()
        })
        .collect();

    // Residual static correction q_r = (K − σM)⁻¹F − Σ φ g/(λ − σ).
    let err = super::solve_error(file);
    let kf = crate::solve::as_faer(&model.system.k).map_err(&err)?;
    let mf = crate::solve::as_faer(&model.system.m).map_err(&err)?;
    let rigid_level = crate::solve::spectrum_scale(kf, mf)
        .map(crate::solve::rigid_scale)
        .unwrap_or(0.0);
    let has_rigid = lambda.first().is_some_and(|&l| l <= rigid_level);
    let sigma = if has_rigid {
        let elastic = lambda.iter().copied().find(|&l| l > rigid_level);
        let top = frequencies.iter().copied().fold(0.0, f64::max);
        -elastic.unwrap_or((2.0 * std::f64::consts::PI * top).powi(2))
    } else {
        0.0
    };
    let pencil = SparsePencil::new(kf, mf, Par::Seq).map_err(&err)?;
    let factor = pencil
        .factor_llt(sigma)
        .ok_or_else(|| err(crate::solve::SolveError::NotPositiveDefinite { shift: sigma }))?;
    let mut rhs = Mat::<f64>::from_fn(n, 1, |i, _| model.load[i]);
    pencil.solve_in_place(&factor, rhs.as_mut(), &mut PencilWorkspace::default());
    let mut q_r: Vec<f64> = (0..n).map(|i| rhs[(i, 0)]).collect();
    for k in 0..m {
        let s = g[k] / (lambda[k] - sigma);
        for (r, q) in q_r.iter_mut().enumerate() {
            *q -= phi[(r, k)] * s;
        }
    }
    let residual: Vec<f64> = model
        .rows
        .iter()
        .map(|row| row.iter().map(|&(j, t)| t * q_r[j]).sum())
        .collect();

    let (alpha, beta) = model.rayleigh.map_or((0.0, 0.0), |r| (r.alpha, r.beta));
    // Viscous non-proportional damping: dashpots and joint dampers, component modal damping.
    let c_d = [&model.damping.c_discrete, &model.damping.c_component]
        .into_iter()
        .flatten()
        .map(|c| project(c, phi))
        .reduce(|a, b| a + b);
    let k_eta = model.damping.k_loss.as_ref().map(|k| project(k, phi));
    let coupled = c_d.is_some() || k_eta.is_some();
    let respond = |y: &[c64]| -> Vec<c64> {
        a.iter()
            .zip(&residual)
            .map(|(ak, &r)| {
                ak.iter()
                    .zip(y)
                    .fold(c64::new(r, 0.0), |acc, (&x, &yk)| acc + yk * x)
            })
            .collect()
    };
    super::per_frequency(frequencies, |hz| {
        let w = 2.0 * std::f64::consts::PI * hz;
        let y: Vec<c64> = if !coupled {
            (0..m)
                .map(|k| {
                    let d = c64::new(lambda[k] - w * w, w * (alpha + beta * lambda[k]));
                    c64::new(g[k], 0.0) / d
                })
                .collect()
        } else {
            let mat = Mat::<c64>::from_fn(m, m, |i, j| {
                let mut v = c64::new(0.0, 0.0);
                if i == j {
                    v += c64::new(lambda[i] - w * w, w * (alpha + beta * lambda[i]));
                }
                if let Some(c) = &c_d {
                    v += c64::new(0.0, w * c[(i, j)]);
                }
                if let Some(k) = &k_eta {
                    v += c64::new(0.0, k[(i, j)]);
                }
                v
            });
            let rhs = Mat::<c64>::from_fn(m, 1, |i, _| c64::new(g[i], 0.0));
            let sol = mat.partial_piv_lu().solve(&rhs);
            (0..m).map(|i| sol[(i, 0)]).collect()
        };
        Ok(respond(&y))
    })
}
