//! Crank-rocker synthesis from time ratio K, rocker swing ψ and ground length d: the
//! one-parameter family of crank-rockers in the extended crank angle t₂ (closed form,
//! [`crank_rocker_from_extended_crank_angle`]), the member with the best transmission angle
//! ([`synthesize_crank_rocker`]) and the member with a prescribed crank length
//! ([`crank_rocker_with_crank_length`]). References: Hartenberg & Denavit, *Kinematic Synthesis
//! of Linkages* (1964) §11; Brodell & Soni (1970).

use serde::Serialize;
use std::f64::consts::PI;

use super::{limit_crank_angle_from_time_ratio, FourBar, Grashof, TransmissionExtremes};
use crate::mechanism::{Link, MechanismError};

/// Result of the crank-rocker synthesis from (K, ψ, d).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CrankRockerSynthesis {
    /// The sized linkage (m).
    pub linkage: FourBar,
    /// The free parameter: crank angle t₂ (rad) of the line A C at the extended dead centre.
    pub extended_crank_angle: f64,
    /// Transmission angle extremes of the sized linkage.
    pub transmission: TransmissionExtremes,
}

fn invalid_synthesis(time_ratio: f64, rocker_swing: f64, reason: &'static str) -> MechanismError {
    MechanismError::SynthesisInfeasible {
        time_ratio,
        rocker_swing_deg: rocker_swing.to_degrees(),
        reason,
    }
}

fn check_synthesis_inputs(
    time_ratio: f64,
    rocker_swing: f64,
    ground: f64,
) -> Result<f64, MechanismError> {
    let theta = limit_crank_angle_from_time_ratio(time_ratio)?;
    if !(rocker_swing.is_finite() && rocker_swing > 0.0 && rocker_swing < PI) {
        return Err(MechanismError::InvalidParameter {
            name: "rocker swing",
            value: rocker_swing,
            expected: "in (0, pi) rad",
        });
    }
    if !(ground.is_finite() && ground > 0.0) {
        return Err(MechanismError::InvalidLength {
            link: Link::Ground,
            value: ground,
        });
    }
    Ok(theta)
}

/// Admissible open interval of the extended crank angle t₂ for a limit crank angle θ:
/// both t₂ and t₁ = t₂ + θ must lie in (0, π).
fn extended_angle_interval(theta: f64) -> (f64, f64) {
    ((-theta).max(0.0), PI - theta.max(0.0))
}

/// Admissible open interval of the extended crank angle t₂ (rad), the free parameter of
/// [`crank_rocker_from_extended_crank_angle`], for time ratio K: both t₂ and t₂ + θ must lie in
/// (0, π), θ the crank angle between the limit positions.
pub fn extended_crank_angle_interval(time_ratio: f64) -> Result<(f64, f64), MechanismError> {
    Ok(extended_angle_interval(limit_crank_angle_from_time_ratio(
        time_ratio,
    )?))
}

/// Crank-rocker with time ratio K, rocker swing ψ (rad) and ground d (m), for a chosen extended
/// crank angle t₂ (rad, the free parameter: the direction of A C at the extended dead centre).
///
/// Closed form (Hartenberg & Denavit's construction written with the sine rule): in triangles
/// A D C₂ and A D C₁ with angles t at A, g at D, ε at C, t₁ = t₂ + θ, g₁ = g₂ − ψ and
/// ε₁ = ε₂ + ψ − θ; equal `d/c = sin ε/sin t` in both gives
/// `tan ε₂ = sin(ψ − θ) / (sin(t₂ + θ)/sin t₂ − cos(ψ − θ))`, then `c = d sin t₂/sin ε₂`,
/// `AC = d sin g/sin ε`, `a = (AC₂ − AC₁)/2`, `b = (AC₂ + AC₁)/2`.
pub fn crank_rocker_from_extended_crank_angle(
    time_ratio: f64,
    rocker_swing: f64,
    ground: f64,
    extended_crank_angle: f64,
) -> Result<FourBar, MechanismError> {
    let theta = check_synthesis_inputs(time_ratio, rocker_swing, ground)?;
    let (lo, hi) = extended_angle_interval(theta);
    let t2 = extended_crank_angle;
    if !(t2.is_finite() && t2 > lo && t2 < hi) {
        return Err(MechanismError::InvalidParameter {
            name: "extended crank angle",
            value: t2,
            expected: "inside (max(0, -theta), pi - max(0, theta)) rad",
        });
    }
    let (psi, d) = (rocker_swing, ground);
    let num = (psi - theta).sin();
    let den = (t2 + theta).sin() / t2.sin() - (psi - theta).cos();
    // tan ε₂ fixes ε₂ modulo π; c > 0 requires sin ε₂ > 0, i.e. ε₂ ∈ (0, π).
    let mut e2 = num.atan2(den);
    if e2 <= 0.0 {
        e2 += PI;
    }
    let e1 = e2 + psi - theta;
    let g2 = PI - t2 - e2;
    let g1 = g2 - psi;
    let in_open = |x: f64| x > 0.0 && x < PI;
    if !(in_open(e2) && in_open(e1) && in_open(g2) && in_open(g1)) {
        return Err(invalid_synthesis(
            time_ratio,
            rocker_swing,
            "no triangle A-D-C closes for this extended crank angle",
        ));
    }
    let rocker = d * t2.sin() / e2.sin();
    let ac_ext = d * g2.sin() / e2.sin();
    let ac_fold = d * g1.sin() / e1.sin();
    let crank = 0.5 * (ac_ext - ac_fold);
    let coupler = 0.5 * (ac_ext + ac_fold);
    if !(crank > 0.0 && ac_fold > 0.0 && rocker > 0.0) {
        return Err(invalid_synthesis(
            time_ratio,
            rocker_swing,
            "the construction gives a non-positive link length",
        ));
    }
    let linkage = FourBar::new(crank, coupler, rocker, d)?;
    if linkage.grashof() != Grashof::CrankRocker {
        return Err(invalid_synthesis(
            time_ratio,
            rocker_swing,
            "the construction is not a Grashof crank-rocker",
        ));
    }
    Ok(linkage)
}

/// Number of scan points over the free parameter before local refinement.
const SYNTHESIS_SCAN: usize = 720;

/// Scan the admissible extended crank angles and return the samples (t₂, linkage) that give a
/// valid crank-rocker.
fn synthesis_scan(
    time_ratio: f64,
    rocker_swing: f64,
    ground: f64,
) -> Result<Vec<(f64, FourBar)>, MechanismError> {
    let theta = check_synthesis_inputs(time_ratio, rocker_swing, ground)?;
    let (lo, hi) = extended_angle_interval(theta);
    let valid: Vec<(f64, FourBar)> = (1..SYNTHESIS_SCAN)
        .filter_map(|k| {
            let t2 = lo + (hi - lo) * k as f64 / SYNTHESIS_SCAN as f64;
            crank_rocker_from_extended_crank_angle(time_ratio, rocker_swing, ground, t2)
                .ok()
                .map(|l| (t2, l))
        })
        .collect();
    if valid.is_empty() {
        return Err(invalid_synthesis(
            time_ratio,
            rocker_swing,
            "no crank-rocker exists for this time ratio and swing",
        ));
    }
    Ok(valid)
}

fn quality_at(time_ratio: f64, rocker_swing: f64, ground: f64, t2: f64) -> f64 {
    crank_rocker_from_extended_crank_angle(time_ratio, rocker_swing, ground, t2)
        .and_then(|l| l.transmission_angle_extremes())
        .map(|x| x.quality())
        .unwrap_or(f64::NEG_INFINITY)
}

/// Size a crank-rocker from time ratio K, rocker swing ψ (rad) and ground length d (m),
/// choosing the one remaining free parameter (the extended crank angle t₂) to maximise the
/// worst transmission angle `min(μ_min, π − μ_max)`.
///
/// A scan of 720 values of t₂ brackets the optimum, then a golden-section search refines it
/// to ~1e-12 rad. (The `references.md` proportions were obtained with the same criterion on a
/// 0.1 mm grid of crank lengths; see [`crank_rocker_with_crank_length`].)
pub fn synthesize_crank_rocker(
    time_ratio: f64,
    rocker_swing: f64,
    ground: f64,
) -> Result<CrankRockerSynthesis, MechanismError> {
    let scan = synthesis_scan(time_ratio, rocker_swing, ground)?;
    let theta = limit_crank_angle_from_time_ratio(time_ratio)?;
    let (lo, hi) = extended_angle_interval(theta);
    let step = (hi - lo) / SYNTHESIS_SCAN as f64;
    let q = |t: f64| quality_at(time_ratio, rocker_swing, ground, t);
    let mut best_t = scan[0].0;
    let mut best_q = f64::NEG_INFINITY;
    for (t, _) in &scan {
        let qt = q(*t);
        if qt > best_q {
            best_q = qt;
            best_t = *t;
        }
    }
    // Golden-section search on [t* − step, t* + step]; invalid points score −∞.
    let inv_phi = (5f64.sqrt() - 1.0) / 2.0;
    let (mut x0, mut x3) = ((best_t - step).max(lo), (best_t + step).min(hi));
    let mut x1 = x3 - inv_phi * (x3 - x0);
    let mut x2 = x0 + inv_phi * (x3 - x0);
    let (mut q1, mut q2) = (q(x1), q(x2));
    for _ in 0..200 {
        if (x3 - x0).abs() < 1e-13 {
            break;
        }
        if q1 >= q2 {
            x3 = x2;
            x2 = x1;
            q2 = q1;
            x1 = x3 - inv_phi * (x3 - x0);
            q1 = q(x1);
        } else {
            x0 = x1;
            x1 = x2;
            q1 = q2;
            x2 = x0 + inv_phi * (x3 - x0);
            q2 = q(x2);
        }
    }
    let t_mid = 0.5 * (x0 + x3);
    let t_opt = if q(t_mid) >= best_q { t_mid } else { best_t };
    let linkage = crank_rocker_from_extended_crank_angle(time_ratio, rocker_swing, ground, t_opt)?;
    Ok(CrankRockerSynthesis {
        linkage,
        extended_crank_angle: t_opt,
        transmission: linkage.transmission_angle_extremes()?,
    })
}

/// Crank-rocker with time ratio K, rocker swing ψ (rad), ground d and a prescribed crank
/// length a (m): the member of the one-parameter family of [`crank_rocker_from_extended_crank_angle`]
/// whose crank is `crank`. The crank length grows monotonically with t₂ over the admissible
/// range, so the root is bracketed by the scan and found by bisection.
pub fn crank_rocker_with_crank_length(
    time_ratio: f64,
    rocker_swing: f64,
    ground: f64,
    crank: f64,
) -> Result<CrankRockerSynthesis, MechanismError> {
    if !(crank.is_finite() && crank > 0.0) {
        return Err(MechanismError::InvalidLength {
            link: Link::Crank,
            value: crank,
        });
    }
    let scan = synthesis_scan(time_ratio, rocker_swing, ground)?;
    let bracket = scan.windows(2).find(|w| {
        let (f0, f1) = (w[0].1.crank - crank, w[1].1.crank - crank);
        f0 == 0.0 || f0 * f1 < 0.0
    });
    let Some(w) = bracket else {
        return Err(invalid_synthesis(
            time_ratio,
            rocker_swing,
            "the prescribed crank length is outside the range of crank-rockers",
        ));
    };
    let (mut lo, mut hi) = (w[0].0, w[1].0);
    let f = |t: f64| {
        crank_rocker_from_extended_crank_angle(time_ratio, rocker_swing, ground, t)
            .map(|l| l.crank - crank)
    };
    let mut f_lo = f(lo)?;
    for _ in 0..200 {
        if hi - lo < 1e-14 {
            break;
        }
        let mid = 0.5 * (lo + hi);
        let f_mid = f(mid)?;
        if f_mid == 0.0 {
            lo = mid;
            hi = mid;
            break;
        }
        if f_lo * f_mid < 0.0 {
            hi = mid;
        } else {
            lo = mid;
            f_lo = f_mid;
        }
    }
    let t = 0.5 * (lo + hi);
    let linkage = crank_rocker_from_extended_crank_angle(time_ratio, rocker_swing, ground, t)?;
    Ok(CrankRockerSynthesis {
        linkage,
        extended_crank_angle: t,
        transmission: linkage.transmission_angle_extremes()?,
    })
}
