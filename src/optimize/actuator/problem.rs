//! The actuator design problem handed to NSGA-II: decision variables, the closed-form
//! objectives and constraints of one candidate (see the parent module's docs for the
//! formulation and its references).

use std::f64::consts::PI;

use serde::Serialize;

use super::{Requirements, CONSTRAINT_NAMES, UNDEFINED_KINEMATICS_VIOLATION, VARIABLE_NAMES};
use crate::error::Error;
use crate::mechanism::{
    crank_rocker_with_crank_length, FourBar, Grashof, PrbmSegment, TransmissionBand,
    VALIDITY_LIMIT_RAD,
};
use crate::optimize::{Evaluation, Problem};

use super::evaluate::{Resolution, StructuralEvaluator, StructuralHandle};
use super::structural::BoundTerm;
use std::sync::Arc;

// ---------------------------------------------------------------------------------------------
// The problem
// ---------------------------------------------------------------------------------------------

/// Which objectives the problem returns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ObjectiveSet {
    /// Transmission-angle deviation and peak PRBM energy (the Pareto study).
    TransmissionAndEnergy,
    /// Transmission-angle deviation only (the geometry-only baseline).
    TransmissionOnly,
}

/// Closed-form mechanism quantities of one candidate design.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CandidateMetrics {
    /// Time ratio K.
    pub time_ratio: f64,
    /// Rocker swing ψ, degrees.
    pub rocker_swing_deg: f64,
    /// μ_min (θ₂ = 0), degrees.
    pub transmission_angle_min_deg: f64,
    /// μ_max (θ₂ = 180°), degrees.
    pub transmission_angle_max_deg: f64,
    /// Objective 1: max |90° − μ| over the turn, degrees.
    pub transmission_deviation_deg: f64,
    /// PRBM spring constant k, N·m/rad.
    pub prbm_stiffness: f64,
    /// Θ_max = ψ/2, degrees.
    pub prbm_deflection_max_deg: f64,
    /// Objective 2: ½ k Θ_max², J.
    pub peak_potential_energy: f64,
    /// Bending stress bound at Θ_max, Pa.
    pub bending_stress_max: f64,
}

/// The actuator design problem for [`nsga2`] (see the module docs for the formulation).
#[derive(Debug, Clone, PartialEq)]
pub struct ActuatorProblem {
    pub(super) name: String,
    pub(super) ground: f64,
    pub(super) time_ratio: f64,
    pub(super) time_ratio_tolerance: f64,
    pub(super) rocker_swing_rad: f64,
    pub(super) rocker_swing_tolerance_rad: f64,
    pub(super) band: TransmissionBand,
    pub(super) bounds: [(f64, f64); 4],
    /// The template's segment (its length is replaced by x[3]).
    pub(super) segment: PrbmSegment,
    pub(super) allowable_stress: f64,
    pub(super) objectives: ObjectiveSet,
    /// Search only the crank-rockers with exactly the nominal K and ψ (variables [a/d, L]).
    pub(super) hold_nominal: bool,
    /// The structural constraints and objectives, when the requirements have them.
    pub(super) structural: Option<StructuralHandle>,
}

impl ActuatorProblem {
    /// The two-objective problem of validated `requirements`; `file` names them in errors.
    pub fn new(requirements: &Requirements, file: &str) -> Result<Self, Error> {
        requirements.validate(file)?;
        let b = &requirements.bounds;
        let pair = |v: [f64; 2]| (v[0], v[1]);
        let segment = requirements.segment(b.segment_length[0], file)?;
        let allowable_stress = segment.allowable_stress.ok_or_else(|| {
            Error::invalid(
                file,
                "template.compliant_segment.material",
                "needs an allowable stress",
            )
        })?;
        let [lo, hi] = requirements.transmission_angle_band_deg;
        Ok(Self {
            name: requirements.name.clone(),
            ground: requirements.ground,
            time_ratio: requirements.time_ratio,
            time_ratio_tolerance: requirements.time_ratio_tolerance,
            rocker_swing_rad: requirements.flapping_amplitude_deg.to_radians(),
            rocker_swing_tolerance_rad: requirements.flapping_amplitude_tolerance_deg.to_radians(),
            band: TransmissionBand {
                min_rad: lo.to_radians(),
                max_rad: hi.to_radians(),
            },
            bounds: [
                pair(b.crank_ratio),
                pair(b.coupler_ratio),
                pair(b.rocker_ratio),
                pair(b.segment_length),
            ],
            segment,
            allowable_stress,
            objectives: ObjectiveSet::TransmissionAndEnergy,
            hold_nominal: requirements.hold_nominal,
            structural: match requirements.structural_plan(file)? {
                Some(plan) => Some(StructuralHandle(Arc::new(StructuralEvaluator::new(
                    requirements,
                    file,
                    plan,
                )?))),
                None => None,
            },
        })
    }

    /// The same problem with only objective 1 (the geometry-only baseline).
    pub fn transmission_only(mut self) -> Self {
        self.objectives = ObjectiveSet::TransmissionOnly;
        self
    }

    /// Whether K and ψ are held at their nominal values (the decision vector is then
    /// `[a/d, L]`, see [`Requirements::hold_nominal`]).
    pub fn holds_nominal(&self) -> bool {
        self.hold_nominal
    }

    /// Names of the decision variables of [`Problem::evaluate`].
    pub fn variable_names(&self) -> Vec<&'static str> {
        if self.hold_nominal {
            vec![VARIABLE_NAMES[0], VARIABLE_NAMES[3]]
        } else {
            VARIABLE_NAMES.to_vec()
        }
    }

    /// The box `[a/d, b/d, c/d, L]` of the requirements (also with `hold_nominal`).
    pub fn design_box(&self) -> [(f64, f64); 4] {
        self.bounds
    }

    /// The full design `[a/d, b/d, c/d, L]` of a decision vector: `x` itself, or with
    /// `hold_nominal` the crank-rocker of exactly the nominal K and ψ with crank ratio `x[0]`
    /// and segment length `x[1]`. `None` when no such crank-rocker exists, or when its b/d or
    /// c/d leaves the box.
    pub fn full_design(&self, x: &[f64]) -> Option<[f64; 4]> {
        if !self.hold_nominal {
            return <[f64; 4]>::try_from(x).ok();
        }
        let [ratio, length] = <[f64; 2]>::try_from(x).ok()?;
        let d = self.ground;
        let s =
            crank_rocker_with_crank_length(self.time_ratio, self.rocker_swing_rad, d, ratio * d)
                .ok()?;
        let full = [ratio, s.linkage.coupler / d, s.linkage.rocker / d, length];
        let inside = |v: f64, (lo, hi): (f64, f64)| v >= lo && v <= hi;
        (inside(full[1], self.bounds[1]) && inside(full[2], self.bounds[2])).then_some(full)
    }

    /// Evaluation of a full design `[a/d, b/d, c/d, L]` (whatever the decision vector).
    pub fn evaluate_design(&self, x: &[f64]) -> Evaluation {
        self.evaluate_full(x)
    }

    /// Which objectives `evaluate` returns.
    pub fn objective_set(&self) -> ObjectiveSet {
        self.objectives
    }

    /// The linkage (m) of design `x`.
    pub fn linkage(&self, x: &[f64]) -> Result<FourBar, crate::mechanism::MechanismError> {
        let d = self.ground;
        FourBar::new(
            x.first().copied().unwrap_or(f64::NAN) * d,
            x.get(1).copied().unwrap_or(f64::NAN) * d,
            x.get(2).copied().unwrap_or(f64::NAN) * d,
            d,
        )
    }

    /// The closed-form metrics of design `x` = `[a/d, b/d, c/d, L]`; `None` unless it is a
    /// crank-rocker the model can evaluate.
    pub fn metrics(&self, x: &[f64]) -> Option<CandidateMetrics> {
        if x.len() != 4 || x.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let linkage = self.linkage(x).ok()?;
        if linkage.grashof() != Grashof::CrankRocker {
            return None;
        }
        let limits = linkage.limit_positions().ok()?;
        let extremes = linkage.transmission_angle_extremes().ok()?;
        let segment = PrbmSegment {
            length: x[3],
            ..self.segment
        };
        segment.validate().ok()?;
        // Unstressed mid-swing: the deflection peaks at ψ/2 at both dead centres.
        let deflection = 0.5 * limits.rocker_swing;
        let half_pi = 0.5 * PI;
        let deviation = (half_pi - extremes.min).max(extremes.max - half_pi);
        Some(CandidateMetrics {
            time_ratio: limits.time_ratio,
            rocker_swing_deg: limits.rocker_swing.to_degrees(),
            transmission_angle_min_deg: extremes.min.to_degrees(),
            transmission_angle_max_deg: extremes.max.to_degrees(),
            transmission_deviation_deg: deviation.to_degrees(),
            prbm_stiffness: segment.spring_constant(),
            prbm_deflection_max_deg: deflection.to_degrees(),
            peak_potential_energy: segment.potential_energy(deflection),
            bending_stress_max: segment.bending_stress(deflection),
        })
    }

    /// Grashof margin `(s + l − p − q)/d` and crank-shortest margin `(a − min(b, c, d))/d`.
    fn grashof_constraints(&self, x: &[f64]) -> [f64; 2] {
        let d = self.ground;
        let (a, b, c) = (x[0] * d, x[1] * d, x[2] * d);
        let mut lengths = [a, b, c, d];
        lengths.sort_by(f64::total_cmp);
        let [s, p, q, l] = lengths;
        [(s + l - p - q) / d, (a - b.min(c).min(d)) / d]
    }
}

impl Problem for ActuatorProblem {
    fn name(&self) -> &str {
        &self.name
    }

    fn bounds(&self) -> Vec<(f64, f64)> {
        if self.hold_nominal {
            vec![self.bounds[0], self.bounds[3]]
        } else {
            self.bounds.to_vec()
        }
    }

    fn n_objectives(&self) -> usize {
        match self.objectives {
            ObjectiveSet::TransmissionAndEnergy => 2 + self.structural_objectives(),
            ObjectiveSet::TransmissionOnly => 1,
        }
    }

    fn n_constraints(&self) -> usize {
        CONSTRAINT_NAMES.len() + self.structural_bounds().len()
    }

    fn constraint_scales(&self) -> Vec<f64> {
        vec![
            self.time_ratio_tolerance,
            self.rocker_swing_tolerance_rad.to_degrees(),
            self.band.min_rad.to_degrees(),
            self.band.max_rad.to_degrees(),
            1.0,
            1.0,
            VALIDITY_LIMIT_RAD.to_degrees(),
            self.allowable_stress,
            self.ground,
        ]
        .into_iter()
        .chain(self.structural_bounds().iter().map(|b| {
            if b.bound != 0.0 {
                b.bound.abs()
            } else {
                1.0
            }
        }))
        .collect()
    }

    fn evaluate(&self, x: &[f64]) -> Evaluation {
        if !self.hold_nominal {
            return self.evaluate_full(x);
        }
        match self.full_design(x) {
            Some(full) => self.evaluate_full(&full),
            None => Evaluation::failed(self.n_objectives(), self.n_constraints()),
        }
    }
}

impl ActuatorProblem {
    /// Number of structural objectives of the two-objective problem.
    pub fn structural_objectives(&self) -> usize {
        self.structural
            .as_ref()
            .map_or(0, |h| h.0.plan().objectives.len())
    }

    /// The structural constraint bounds, in the order they follow [`CONSTRAINT_NAMES`].
    pub fn structural_bounds(&self) -> &[BoundTerm] {
        match &self.structural {
            Some(h) => h.0.plan().bounds.as_slice(),
            None => &[],
        }
    }

    /// The structural evaluator, when the requirements have a `structural` section.
    pub fn structural(&self) -> Option<&StructuralEvaluator> {
        self.structural.as_ref().map(|h| h.0.as_ref())
    }

    fn evaluate_full(&self, x: &[f64]) -> Evaluation {
        let (n_obj, n_con) = (self.n_objectives(), self.n_constraints());
        if x.len() != 4 || x.iter().any(|v| !v.is_finite()) || self.linkage(x).is_err() {
            return Evaluation::failed(n_obj, n_con);
        }
        let [grashof, crank_shortest] = self.grashof_constraints(x);
        let gamma_l_minus_c = self.segment.gamma * x[3] - x[2] * self.ground;
        let Some(m) = self.metrics(x) else {
            let is_crank_rocker = self
                .linkage(x)
                .map(|l| l.grashof() == Grashof::CrankRocker)
                .unwrap_or(false);
            if is_crank_rocker {
                // A crank-rocker whose kinematics failed: the model cannot judge it.
                return Evaluation::failed(n_obj, n_con);
            }
            let scales = self.constraint_scales();
            let undefined = |i: usize| UNDEFINED_KINEMATICS_VIOLATION * scales[i];
            return Evaluation::new(
                vec![f64::MAX; n_obj],
                vec![
                    undefined(0),
                    undefined(1),
                    undefined(2),
                    undefined(3),
                    grashof,
                    crank_shortest,
                    undefined(6),
                    undefined(7),
                    gamma_l_minus_c,
                ]
                .into_iter()
                .chain(vec![0.0; self.structural_bounds().len()])
                .collect(),
            );
        };
        let mut constraints = vec![
            (m.time_ratio - self.time_ratio).abs() - self.time_ratio_tolerance,
            (m.rocker_swing_deg - self.rocker_swing_rad.to_degrees()).abs()
                - self.rocker_swing_tolerance_rad.to_degrees(),
            self.band.min_rad.to_degrees() - m.transmission_angle_min_deg,
            m.transmission_angle_max_deg - self.band.max_rad.to_degrees(),
            grashof,
            crank_shortest,
            m.prbm_deflection_max_deg - VALIDITY_LIMIT_RAD.to_degrees(),
            m.bending_stress_max - self.allowable_stress,
            gamma_l_minus_c,
        ];
        let mut objectives = match self.objectives {
            ObjectiveSet::TransmissionAndEnergy => {
                vec![m.transmission_deviation_deg, m.peak_potential_energy]
            }
            ObjectiveSet::TransmissionOnly => vec![m.transmission_deviation_deg],
        };
        if let Some(handle) = &self.structural {
            let plan = handle.0.plan();
            let with_structural = self.objectives == ObjectiveSet::TransmissionAndEnergy;
            // The finite-element model is analysed only for designs meeting every geometric
            // constraint: the others rank by their geometric violation alone.
            if constraints.iter().all(|g| *g <= 0.0) {
                let full = [x[0], x[1], x[2], x[3]];
                // Only the terms this pass uses: the geometry-only baseline pass needs the
                // bounds, not the structural objectives (nor their cycle analysis).
                let mut needed = vec![false; plan.terms.len()];
                for b in &plan.bounds {
                    needed[b.term] = true;
                }
                if with_structural {
                    for &(t, _) in &plan.objectives {
                        needed[t] = true;
                    }
                }
                let Ok(values) =
                    handle
                        .0
                        .values_of(full, m.bending_stress_max, Resolution::Search, &needed)
                else {
                    return Evaluation::failed(n_obj, n_con);
                };
                constraints.extend(
                    plan.bounds
                        .iter()
                        .map(|b| b.sign * (values[b.term] - b.bound)),
                );
                if with_structural {
                    objectives.extend(plan.objectives.iter().map(|&(t, s)| s * values[t]));
                }
            } else {
                constraints.resize(constraints.len() + plan.bounds.len(), 0.0);
                if with_structural {
                    objectives.resize(objectives.len() + plan.objectives.len(), f64::MAX);
                }
            }
        }
        Evaluation::new(objectives, constraints)
    }
}
