//! Structural evaluation of one candidate actuator inside the search: the terms of the
//! requirements' `structural` section ([`super::structural`]) on the design's finite-element
//! model, through the fast modal evaluation ([`crate::modal::fast`]: topology, constraint
//! reduction, sparsity pattern and symbolic factorization shared by every design, built once
//! from the nominal K, ψ crank-rocker of the requirements).
//!
//! Over the stroke the crank angles are solved one after the other, each started from the
//! previous angle's converged subspace (a deterministic warm start: the result does not depend
//! on which thread evaluates which design, so a run is reproducible from its seed for any
//! thread count). Warm starts from a design's parent are not used for that reason. Modes are
//! tracked between neighbouring angles by the greedy MAC matching `sweep` uses, in each
//! angle's wing frame ([`crate::modal::wing_frame`]).

use std::sync::Arc;

use super::structural::{Over, Quantity, StructuralPlan, Term};
use super::Requirements;
use crate::error::Error;
use crate::mechanism::synthesize_crank_rocker;
use crate::modal::fast::{FastModal, FastModalError};
use crate::modal::mac::mac_matrix;
use crate::modal::resonance::nearest_harmonic;
use crate::modal::wing_frame::WingFrame;
use crate::modal::RayleighCoefficients;

/// Modes 1…3 enter a `resonance_margin` without `mode`.
pub const RESONANCE_MODES: usize = 3;

/// Frequencies (Hz) of each tracked mode at each crank angle, `[track][angle]`, and the MAC
/// of each track with its partner at the previous angle.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackedModes {
    pub crank_angles_deg: Vec<f64>,
    pub frequency_hz: Vec<Vec<f64>>,
    pub mac: Vec<Vec<f64>>,
    /// Mode number (1-based, ascending frequency) of each track at each angle.
    pub mode: Vec<Vec<usize>>,
}

/// The structural side of the actuator problem.
pub struct StructuralEvaluator {
    requirements: Requirements,
    file: String,
    plan: StructuralPlan,
    fast: FastModal,
    rayleigh: Option<RayleighCoefficients>,
}

impl std::fmt::Debug for StructuralEvaluator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StructuralEvaluator")
            .field("plan", &self.plan)
            .field("dofs", &self.fast.dofs())
            .finish()
    }
}

/// A shared evaluator (the problem is cloned for the baseline pass).
#[derive(Debug, Clone)]
pub struct StructuralHandle(pub Arc<StructuralEvaluator>);

impl PartialEq for StructuralHandle {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

impl StructuralEvaluator {
    /// The evaluator of validated `requirements` with a resolved `plan`.
    pub fn new(
        requirements: &Requirements,
        file: &str,
        plan: StructuralPlan,
    ) -> Result<Self, Error> {
        let d = requirements.ground;
        let s = synthesize_crank_rocker(
            requirements.time_ratio,
            requirements.flapping_amplitude_deg.to_radians(),
            d,
        )
        .map_err(|source| Error::Mechanism {
            file: file.to_string(),
            path: "time_ratio".into(),
            source,
        })?;
        let l = s.linkage;
        let gamma = requirements.template.compliant_segment.gamma;
        let [l_lo, l_hi] = requirements.bounds.segment_length;
        let length = (l.rocker / gamma * (1.0 - 1e-9)).min(l_hi).max(l_lo);
        let x = [l.crank / d, l.coupler / d, l.rocker / d, length];
        let reference = requirements.design_for(x, &format!("{}-reference", requirements.name));
        let expanded = reference
            .expand_actuator(file)?
            .expect("requirements designs are actuators");
        let fast = FastModal::new(&expanded.design, file, plan.modes)?;
        let rayleigh = crate::modal::rayleigh_coefficients(reference.damping.as_ref());
        Ok(Self {
            requirements: requirements.clone(),
            file: file.to_string(),
            plan,
            fast,
            rayleigh,
        })
    }

    /// The resolved plan.
    pub fn plan(&self) -> &StructuralPlan {
        &self.plan
    }

    /// Degrees of freedom of the family's model.
    pub fn dofs(&self) -> usize {
        self.fast.dofs()
    }

    /// Crank angles evaluated: the template's, then (with a stroke term) the others of the
    /// turn.
    pub fn crank_angles_deg(&self) -> Vec<f64> {
        let start = self.requirements.template.crank_angle_deg;
        let stroke = self
            .plan
            .terms
            .iter()
            .any(|t| t.over == Over::Stroke && t.quantity.is_modal());
        let n = if stroke { self.plan.stroke_angles } else { 1 };
        (0..n)
            .map(|k| start + 360.0 * k as f64 / n as f64)
            .collect()
    }

    /// The tracked modes of design `x = [a/d, b/d, c/d, L]` over [`Self::crank_angles_deg`].
    pub fn tracked_modes(&self, x: [f64; 4]) -> Result<TrackedModes, String> {
        let angles = self.crank_angles_deg();
        let mut frames: Vec<Vec<Vec<f64>>> = Vec::with_capacity(angles.len());
        let mut freqs: Vec<Vec<f64>> = Vec::with_capacity(angles.len());
        let mut block = None;
        for &angle in &angles {
            let mut design = self.requirements.design_for(x, &self.requirements.name);
            if let Some(a) = design.actuator.as_mut() {
                a.crank_angle_deg = angle;
            }
            let expanded = design
                .expand_actuator(&self.file)
                .map_err(|e| e.to_string())?
                .ok_or("not an actuator")?;
            let frame = WingFrame::of_actuator(&design, &expanded);
            let modes = self
                .fast
                .evaluate_from(&expanded.design, &self.file, block.as_ref())
                .map_err(|e| match e {
                    FastModalError::Topology(s) => format!("topology differs: {s}"),
                    FastModalError::Failed(e) => e.to_string(),
                })?;
            let shapes: Vec<Vec<f64>> = (0..modes.frequencies_hz.len())
                .map(|i| frame.local_shape(&modes.full_shape(self.fast.reduction(), i)))
                .collect();
            frames.push(shapes);
            freqs.push(modes.frequencies_hz.clone());
            block = Some(modes.block);
        }
        let n_modes = self.plan.modes;
        let mut order: Vec<Vec<usize>> = vec![(0..n_modes).collect()];
        let mut macs: Vec<Vec<f64>> = vec![vec![1.0; n_modes]];
        for k in 1..angles.len() {
            let prev: Vec<Vec<f64>> = order[k - 1]
                .iter()
                .map(|&i| frames[k - 1][i].clone())
                .collect();
            let mac = mac_matrix(&prev, &frames[k]);
            let (next, next_mac) = greedy_match(&mac);
            order.push(next);
            macs.push(next_mac);
        }
        let tracks = 0..n_modes;
        Ok(TrackedModes {
            crank_angles_deg: angles.clone(),
            frequency_hz: tracks
                .clone()
                .map(|t| (0..angles.len()).map(|k| freqs[k][order[k][t]]).collect())
                .collect(),
            mac: tracks
                .clone()
                .map(|t| (0..angles.len()).map(|k| macs[k][t]).collect())
                .collect(),
            mode: tracks
                .map(|t| (0..angles.len()).map(|k| order[k][t] + 1).collect())
                .collect(),
        })
    }

    /// The value of every term of the plan for design `x` whose closed-form bending stress
    /// bound is `bending_stress` (Pa). `Err` when the model cannot be analysed.
    pub fn values(&self, x: [f64; 4], bending_stress: f64) -> Result<Vec<f64>, String> {
        let modal = self.plan.terms.iter().any(|t| t.quantity.is_modal());
        let tracked = if modal {
            Some(self.tracked_modes(x)?)
        } else {
            None
        };
        let f_flap = self.requirements.flapping_frequency_hz;
        let values = self
            .plan
            .terms
            .iter()
            .map(|t| match t.quantity {
                Quantity::MaxStress => bending_stress,
                _ => term_value(
                    t,
                    tracked.as_ref().expect("modal terms have modes"),
                    f_flap,
                    self.rayleigh,
                ),
            })
            .collect();
        Ok(values)
    }
}

/// Greedy one-to-one matching on a MAC matrix (largest first, ties by index): for each row
/// (track) its column (mode) and MAC.
pub fn greedy_match(mac: &[Vec<f64>]) -> (Vec<usize>, Vec<f64>) {
    let n = mac.len();
    let mut cand: Vec<(usize, usize, f64)> = mac
        .iter()
        .enumerate()
        .flat_map(|(t, row)| row.iter().enumerate().map(move |(j, &v)| (t, j, v)))
        .collect();
    cand.sort_by(|x, y| y.2.total_cmp(&x.2).then(x.0.cmp(&y.0)).then(x.1.cmp(&y.1)));
    let cols = mac.first().map_or(0, |r| r.len());
    let (mut used_t, mut used_j) = (vec![false; n], vec![false; cols]);
    let (mut next, mut next_mac) = (vec![0; n], vec![0.0; n]);
    for (t, j, v) in cand {
        if !used_t[t] && !used_j[j] {
            used_t[t] = true;
            used_j[j] = true;
            next[t] = j;
            next_mac[t] = v;
        }
    }
    (next, next_mac)
}

fn worst(values: impl Iterator<Item = f64>, min: bool) -> f64 {
    if min {
        values.fold(f64::INFINITY, f64::min)
    } else {
        values.fold(f64::NEG_INFINITY, f64::max)
    }
}

/// The value of a modal term on tracked modes (the first angle is the template's).
fn term_value(
    t: &Term,
    modes: &TrackedModes,
    f_flap: f64,
    rayleigh: Option<RayleighCoefficients>,
) -> f64 {
    let samples = match t.over {
        Over::Design => 1,
        Over::Stroke => modes.crank_angles_deg.len(),
    };
    match t.quantity {
        Quantity::FrequencyHz => {
            let track = &modes.frequency_hz[t.mode.expect("validated") - 1];
            worst(track[..samples].iter().copied(), t.worst_is_min)
        }
        Quantity::DampingRatio => {
            let track = &modes.frequency_hz[t.mode.expect("validated") - 1];
            worst(
                track[..samples].iter().map(|&f| {
                    let omega = 2.0 * std::f64::consts::PI * f;
                    match rayleigh {
                        Some(r) if omega > 0.0 => r.damping_ratio(omega),
                        _ => 0.0,
                    }
                }),
                t.worst_is_min,
            )
        }
        Quantity::ResonanceMargin => {
            let harmonics = t.harmonics.expect("validated");
            let tracks: Vec<usize> = match t.mode {
                Some(m) => vec![m - 1],
                None => (0..RESONANCE_MODES).collect(),
            };
            let mut margin = f64::INFINITY;
            for &k in &tracks {
                let f = &modes.frequency_hz[k][..samples];
                for &v in f {
                    margin = margin.min(nearest_harmonic(v, f_flap, harmonics).1);
                }
                // A track passing through n·f_flap between two angles (and back from the last
                // angle to the first: the stroke is periodic) has margin 0.
                if samples > 1 {
                    for i in 0..samples {
                        let (a, b) = (f[i], f[(i + 1) % samples]);
                        let (lo, hi) = (a.min(b), a.max(b));
                        if lo <= 0.0 {
                            continue;
                        }
                        let first = (lo / f_flap).ceil().max(1.0) as usize;
                        let last = ((hi / f_flap).floor() as usize).min(harmonics);
                        if first <= last {
                            margin = 0.0;
                        }
                    }
                }
            }
            margin
        }
        _ => unreachable!("non-modal terms are evaluated by the caller"),
    }
}
