//! Time integration of the reduced kineto-elastodynamic equations ([`super::flexible`]) to the
//! periodic steady state.
//!
//! - **Time integration**: the HHT-α method (Hilber, Hughes & Taylor 1977; Hughes, *The Finite
//!   Element Method*, §9.3) with α = −0.05, γ = ½ − α, β = (1 − α)²/4: second order, with a
//!   little algorithmic damping of the highest Ritz frequencies. The average-acceleration rule
//!   (α = 0) conserves energy for constant coefficients, but with the coefficients changing
//!   every step the stiff Ritz vectors (ωΔt ≫ 1, amplification ≈ −1) are pumped into a slowly
//!   growing period-2 oscillation (a Floquet multiplier just above 1 on the shipped baseline);
//!   α = −0.05 removes it and changes the baseline's largest deformation by 0.1 % and its
//!   dissipation by 0.4 %. The effective matrix of each step of the period is factorized once.
//! - **Periodic steady state** by shooting: the Newmark map over one period is affine,
//!   `x(T) = Φ x(0) + g` for the state x = (q, q̇), so the periodic state solves
//!   `(I − Φ) x₀ = g` (Φ from 2r unit initial states integrated through one period — the
//!   reduced system is small). Lightly damped actuators need many periods to forget their
//!   start; shooting is exact for any damping. The response is then integrated through
//!   `periods` periods from x₀, and the reported periodicity error is the largest change of q
//!   between the last two periods relative to the largest |q|. [`SteadyState::Transient`]
//!   integrates from the quasi-static state instead.

use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;

use super::flexible::{FlexibleModel, FlexibleOptions, ReducedModel, SteadyState};
use crate::error::Error;

/// One time step of the response.
#[derive(Debug, Clone)]
pub struct ResponseStep {
    pub q: DVector<f64>,
    pub v: DVector<f64>,
    pub a: DVector<f64>,
}

/// The periodic response over one period.
#[derive(Debug, Clone)]
pub struct PeriodicResponse {
    /// Steps 0…M−1 of the last period.
    pub steps: Vec<ResponseStep>,
    /// The per-step interpolated models (value, derivative in phase).
    pub models: Vec<(ReducedModel, ReducedModel)>,
    pub periodicity_error: f64,
    /// Time step, s.
    pub dt: f64,
    /// |ω₂|, rad/s.
    pub crank_speed: f64,
    /// Largest |μ| of the period map's Floquet multipliers (NaN without shooting): above 1 the
    /// periodic state is unstable (parametric resonance or negative damping).
    pub floquet_radius: f64,
}

/// Integrates the reduced equations to the periodic steady state.
pub fn periodic_response(
    model: &FlexibleModel,
    crank_speed: f64,
    steps_per_period: usize,
    periods: usize,
    options: &FlexibleOptions,
    file: &str,
) -> Result<PeriodicResponse, Error> {
    let ms = steps_per_period;
    let w = crank_speed.abs();
    let dt = std::f64::consts::TAU / w / ms as f64;
    let models: Vec<(ReducedModel, ReducedModel)> = (0..ms)
        .into_par_iter()
        .map(|k| model.at(std::f64::consts::TAU * k as f64 / ms as f64))
        .collect();
    // Effective damping (with the optional Ṁ coupling) and stiffness at each step.
    let c_eff: Vec<DMatrix<f64>> = models
        .iter()
        .map(|(a, d)| {
            if options.coriolis {
                &a.c + &d.m * w
            } else {
                a.c.clone()
            }
        })
        .collect();
    let k_eff: Vec<DMatrix<f64>> = models.iter().map(|(a, _)| &a.k + &a.kw).collect();
    let singular = || {
        Error::invalid(
            file,
            "actuator",
            "the reduced equations of motion are singular at a step of the cycle",
        )
    };
    // HHT-α (Hilber, Hughes & Taylor 1977): γ = ½ − α, β = (1 − α)²/4, α ∈ [−⅓, 0];
    // α = 0 is the average-acceleration rule.
    let al = options.hht_alpha;
    let gamma = 0.5 - al;
    let beta = 0.25 * (1.0 - al) * (1.0 - al);
    let lus: Vec<nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>> = (0..ms)
        .into_par_iter()
        .map(|k| {
            (&models[k].0.m
                + (&c_eff[k] * (gamma * dt) + &k_eff[k] * (beta * dt * dt)) * (1.0 + al))
                .lu()
        })
        .collect();
    let m_lu: Vec<_> = [0usize]
        .iter()
        .map(|&k| models[k].0.m.clone().lu())
        .collect();
    let r = model.basis_size();
    // One step from step index k to k+1 on matrix-valued states (columns).
    let step = |k: usize,
                q: &DMatrix<f64>,
                v: &DMatrix<f64>,
                a: &DMatrix<f64>,
                loaded: bool|
     -> Option<(DMatrix<f64>, DMatrix<f64>, DMatrix<f64>)> {
        let k1 = (k + 1) % ms;
        let qs = q + v * dt + a * ((0.5 - beta) * dt * dt);
        let vs = v + a * ((1.0 - gamma) * dt);
        let mut rhs = (-(&c_eff[k1] * &vs) - &k_eff[k1] * &qs) * (1.0 + al);
        if al != 0.0 {
            rhs += (&c_eff[k] * v + &k_eff[k] * q) * al;
        }
        if loaded {
            let f = &models[k1].0.f * (1.0 + al) - &models[k].0.f * al;
            for mut col in rhs.column_iter_mut() {
                col += &f;
            }
        }
        let a1 = lus[k1].solve(&rhs)?;
        let q1 = qs + &a1 * (beta * dt * dt);
        let v1 = vs + &a1 * (gamma * dt);
        Some((q1, v1, a1))
    };
    let accel0 = |q: &DMatrix<f64>, v: &DMatrix<f64>, loaded: bool| -> Option<DMatrix<f64>> {
        let mut rhs = -(&c_eff[0] * v) - &k_eff[0] * q;
        if loaded {
            for mut col in rhs.column_iter_mut() {
                col += &models[0].0.f;
            }
        }
        m_lu[0].solve(&rhs)
    };
    let mut floquet = f64::NAN;
    let (mut q, mut v) = match options.steady_state {
        SteadyState::Shooting => {
            // Homogeneous period map from 2r unit states, and the loaded response from rest.
            let mut qh = DMatrix::zeros(r, 2 * r);
            let mut vh = DMatrix::zeros(r, 2 * r);
            for i in 0..r {
                qh[(i, i)] = 1.0;
                vh[(i, r + i)] = 1.0;
            }
            let mut ah = accel0(&qh, &vh, false).ok_or_else(singular)?;
            let mut qp = DMatrix::zeros(r, 1);
            let mut vp = DMatrix::zeros(r, 1);
            let mut ap = accel0(&qp, &vp, true).ok_or_else(singular)?;
            for k in 0..ms {
                let (a, b, c) = step(k, &qh, &vh, &ah, false).ok_or_else(singular)?;
                (qh, vh, ah) = (a, b, c);
                let (a, b, c) = step(k, &qp, &vp, &ap, true).ok_or_else(singular)?;
                (qp, vp, ap) = (a, b, c);
            }
            let mut phi = DMatrix::zeros(2 * r, 2 * r);
            phi.view_mut((0, 0), (r, 2 * r)).copy_from(&qh);
            phi.view_mut((r, 0), (r, 2 * r)).copy_from(&vh);
            let mut g = DVector::zeros(2 * r);
            g.rows_mut(0, r).copy_from(&qp.column(0));
            g.rows_mut(r, r).copy_from(&vp.column(0));
            floquet = phi
                .complex_eigenvalues()
                .iter()
                .map(|z| z.norm())
                .fold(0.0, f64::max);
            // Scaled state y = D x, D = diag(√K̄ᵢᵢ, √M̄ᵢᵢ): stiff Ritz vectors have velocities
            // far larger than their displacements, and unscaled I − Φ loses digits to that.
            let k0 = &models[0].0.k;
            let m0 = &models[0].0.m;
            let dscale: Vec<f64> = (0..2 * r)
                .map(|i| {
                    let d = if i < r {
                        k0[(i, i)]
                    } else {
                        m0[(i - r, i - r)]
                    };
                    if d > 0.0 {
                        d.sqrt()
                    } else {
                        1.0
                    }
                })
                .collect();
            let mut lhs = DMatrix::identity(2 * r, 2 * r) - &phi;
            for i in 0..2 * r {
                for j in 0..2 * r {
                    lhs[(i, j)] *= dscale[i] / dscale[j];
                }
            }
            let lu = lhs.lu();
            let no_periodic = || {
                Error::invalid(
                    file,
                    "actuator",
                    "the cycle has no unique periodic response (an undamped resonance of the flapping harmonics)",
                )
            };
            let solve_scaled = |rhs: &DVector<f64>| -> Option<DVector<f64>> {
                let y = DVector::from_iterator(2 * r, (0..2 * r).map(|i| rhs[i] * dscale[i]));
                let x = lu.solve(&y)?;
                Some(DVector::from_iterator(
                    2 * r,
                    (0..2 * r).map(|i| x[i] / dscale[i]),
                ))
            };
            let mut x0 = solve_scaled(&g).ok_or_else(no_periodic)?;
            // Iterative refinement on the period map itself: x ← x + (I − Φ)⁻¹ (x(T) − x).
            for _ in 0..2 {
                let mut q = DMatrix::from_column_slice(r, 1, x0.rows(0, r).as_slice());
                let mut v = DMatrix::from_column_slice(r, 1, x0.rows(r, r).as_slice());
                let mut a = accel0(&q, &v, true).ok_or_else(singular)?;
                for k in 0..ms {
                    let (q1, v1, a1) = step(k, &q, &v, &a, true).ok_or_else(singular)?;
                    (q, v, a) = (q1, v1, a1);
                }
                let mut res = DVector::zeros(2 * r);
                res.rows_mut(0, r).copy_from(&(q.column(0) - x0.rows(0, r)));
                res.rows_mut(r, r).copy_from(&(v.column(0) - x0.rows(r, r)));
                x0 += solve_scaled(&res).ok_or_else(no_periodic)?;
            }
            (
                DMatrix::from_column_slice(r, 1, x0.rows(0, r).as_slice()),
                DMatrix::from_column_slice(r, 1, x0.rows(r, r).as_slice()),
            )
        }
        SteadyState::Transient => {
            let q0 = models[0]
                .0
                .k
                .clone()
                .lu()
                .solve(&models[0].0.f)
                .ok_or_else(singular)?;
            (
                DMatrix::from_column_slice(r, 1, q0.as_slice()),
                DMatrix::zeros(r, 1),
            )
        }
    };
    let mut a = accel0(&q, &v, true).ok_or_else(singular)?;
    let mut previous: Vec<DVector<f64>> = Vec::new();
    let mut current: Vec<ResponseStep> = Vec::new();
    for p in 0..periods.max(1) {
        if p > 0 {
            previous = current.iter().map(|s| s.q.clone()).collect();
        } else {
            previous = vec![q.column(0).into_owned()];
        }
        current = Vec::with_capacity(ms);
        for k in 0..ms {
            current.push(ResponseStep {
                q: q.column(0).into_owned(),
                v: v.column(0).into_owned(),
                a: a.column(0).into_owned(),
            });
            let (q1, v1, a1) = step(k, &q, &v, &a, true).ok_or_else(singular)?;
            (q, v, a) = (q1, v1, a1);
        }
    }
    if current
        .iter()
        .any(|s| !(s.q.iter().chain(&s.v).chain(&s.a).all(|x| x.is_finite())))
    {
        return Err(Error::invalid(
            file,
            "actuator",
            "the flexible cycle's response is not finite (the reduced equations are ill-conditioned at this design): check the warnings on the model angles and the basis",
        ));
    }
    let scale = current.iter().map(|s| s.q.norm()).fold(0.0, f64::max);
    let periodicity_error = if previous.len() == ms {
        current
            .iter()
            .zip(&previous)
            .map(|(s, p)| (&s.q - p).norm())
            .fold(0.0, f64::max)
    } else {
        (q.column(0) - &current[0].q).norm()
    } / scale.max(f64::MIN_POSITIVE);
    Ok(PeriodicResponse {
        steps: current,
        models,
        periodicity_error,
        dt,
        crank_speed: w,
        floquet_radius: floquet,
    })
}
