//! The `structural` section of the actuator requirements: constraints and objectives over what
//! the structural analyses compute for every design of the search (modal frequencies, their
//! margin to the flapping harmonics, damping ratios, the compliant segment's stress), parsed,
//! validated with key paths, and evaluated on the design's finite-element model with the fast
//! modal evaluation of [`crate::modal::fast`].
//!
//! Quantities (closed set, [`Quantity`]):
//! - `frequency_hz` of tracked mode `mode` (1-based), Hz;
//! - `damping_ratio` of tracked mode `mode`: the Rayleigh ratio ζ = α/(2ω) + βω/2 of the
//!   template's damping (fraction of critical);
//! - `resonance_margin`: min over the tracked modes 1…3 ([`super::evaluate::RESONANCE_MODES`];
//!   only `mode` when given) and the harmonics n = 1…`harmonics` of |f − n·f_flap| / (n·f_flap),
//!   relative to the harmonic — the definition of [`crate::modal::resonance`]; over the
//!   stroke also 0 when a tracked frequency passes through n·f_flap between two neighbouring
//!   crank angles (as `sweep` reports it);
//! - `max_stress` of part `part`: the compliant segment's bending stress bound over the cycle,
//!   σ = M_max c / I at the peak PRBM deflection Θ_max = ψ/2 (Howell 2001, the bound the
//!   geometric `bending_stress` constraint uses), in Pa, bounded by
//!   `max_fraction_of_allowable` × the part material's `allowable_stress`. Other parts would
//!   need a static load case the requirements do not carry: an error names the key;
//! - `max_deformation` (m), `peak_drive_torque` (N·m), `angular_velocity_std` (°/s, the unit
//!   of `cycle`'s `output_angular_velocity_std_deg_s`): the flexible response of the
//!   flapping-cycle analysis ([`crate::dynamics::cycle`], the `cycle` command) — the largest
//!   elastic displacement of any node over the steady period, the peak of the drive torque
//!   and the standard deviation of the output angular velocity. They cover the whole cycle
//!   by definition (`over` does not apply to them; `mode`, `harmonics` and `part` are
//!   refused). Inside the search they come from a coarse cycle analysis
//!   ([`CycleSearchSettings`]); the final front is re-analysed at the `cycle` command's full
//!   resolution and carries those values (see [`super::evaluate`]).
//!
//! `over`: `"design"` (default) evaluates at the template's crank angle; `"stroke"` at
//! [`StructuralRequirements::stroke_angles`] crank angles evenly spread over one turn starting
//! at the template's crank angle (default [`DEFAULT_STROKE_ANGLES`]), the modes tracked from
//! one angle to the next by MAC in the wing frame (as `sweep` does), so "mode 1" is the mode
//! that is mode 1 at the template's angle wherever it moves in the spectrum. Over the stroke a
//! quantity takes its worst value: for a `min` bound or a `max` sense its minimum over the
//! angles, for a `max` bound or a `min` sense its maximum.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::error::Error;

/// Crank angles of `"over": "stroke"` by default: 45° steps over one turn.
pub const DEFAULT_STROKE_ANGLES: usize = 8;

/// Largest `stroke_angles` accepted (each angle is one modal evaluation per design).
pub const MAX_STROKE_ANGLES: usize = 72;

/// Largest mode number a quantity may ask for (each mode costs subspace work per design).
pub const MAX_MODE: usize = 12;

/// What a structural constraint or objective measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// Frequency of tracked mode `mode`, Hz.
    FrequencyHz,
    /// Smallest relative distance of the tracked modes from the flapping harmonics.
    ResonanceMargin,
    /// Rayleigh damping ratio of tracked mode `mode`.
    DampingRatio,
    /// Largest stress in part `part`, Pa.
    MaxStress,
    /// Largest elastic displacement of any node over the flapping cycle, m.
    MaxDeformation,
    /// Peak drive torque over the flapping cycle, N·m.
    PeakDriveTorque,
    /// Standard deviation of the output angular velocity over the flapping cycle, °/s.
    AngularVelocityStd,
}

impl Quantity {
    /// The JSON name.
    pub fn name(self) -> &'static str {
        match self {
            Quantity::FrequencyHz => "frequency_hz",
            Quantity::ResonanceMargin => "resonance_margin",
            Quantity::DampingRatio => "damping_ratio",
            Quantity::MaxStress => "max_stress",
            Quantity::MaxDeformation => "max_deformation",
            Quantity::PeakDriveTorque => "peak_drive_torque",
            Quantity::AngularVelocityStd => "angular_velocity_std",
        }
    }

    /// Computed from the modes (frequency, damping ratio, resonance margin).
    pub fn is_modal(self) -> bool {
        matches!(
            self,
            Quantity::FrequencyHz | Quantity::ResonanceMargin | Quantity::DampingRatio
        )
    }

    /// Computed by the flapping-cycle analysis.
    pub fn is_cycle(self) -> bool {
        matches!(
            self,
            Quantity::MaxDeformation | Quantity::PeakDriveTorque | Quantity::AngularVelocityStd
        )
    }
}

/// Where a quantity is evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Over {
    /// At the template's crank angle.
    #[default]
    Design,
    /// At `stroke_angles` crank angles over one turn (worst value).
    Stroke,
}

/// Direction of an objective.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Sense {
    Min,
    Max,
}

/// A bound on a structural quantity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StructuralConstraint {
    pub quantity: Quantity,
    /// Tracked mode, 1-based (`frequency_hz`, `damping_ratio`; optional for
    /// `resonance_margin`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mode: Option<usize>,
    /// Flapping harmonics n = 1…N checked (`resonance_margin`, required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub harmonics: Option<usize>,
    /// Part name (`max_stress`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub part: Option<String>,
    /// `"design"` (default) or `"stroke"`.
    #[serde(default)]
    pub over: Over,
    /// Lower bound.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min: Option<f64>,
    /// Upper bound.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max: Option<f64>,
    /// Upper bound as a fraction of the part material's `allowable_stress` (`max_stress`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_fraction_of_allowable: Option<f64>,
}

/// A structural quantity to minimise or maximise, added to the two geometric objectives.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StructuralObjective {
    pub quantity: Quantity,
    pub sense: Sense,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mode: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub harmonics: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub part: Option<String>,
    #[serde(default)]
    pub over: Over,
}

fn default_stroke_angles() -> usize {
    DEFAULT_STROKE_ANGLES
}

/// The documented relative error of the default search resolution against the full one, for
/// `max_deformation` and `peak_drive_torque`: measured ≤ 1.8 % on five family designs and up
/// to 2.04 % (mean 1.2 %) on the 15 front designs of `tests/actuator_cycle.rs`, stated as 3 %;
/// the angular-velocity std is within 1e-4.
pub const SEARCH_ERROR: f64 = 0.03;

/// Default time steps per period of the cycle analysis inside the search.
pub const DEFAULT_SEARCH_STEPS_PER_PERIOD: usize = 72;
/// Default crank-angle models of the cycle analysis inside the search.
pub const DEFAULT_SEARCH_MODEL_ANGLES: usize = 36;
/// Default quasi-static Ritz angles of the cycle analysis inside the search.
pub const DEFAULT_SEARCH_BASIS_ANGLES: usize = 12;
/// Default mode angles of the cycle analysis inside the search.
pub const DEFAULT_SEARCH_MODE_ANGLES: usize = 4;
/// Default modes per mode angle of the cycle analysis inside the search.
pub const DEFAULT_SEARCH_MODES_PER_ANGLE: usize = 8;

fn default_search_steps() -> usize {
    DEFAULT_SEARCH_STEPS_PER_PERIOD
}
fn default_search_model_angles() -> usize {
    DEFAULT_SEARCH_MODEL_ANGLES
}
fn default_search_basis_angles() -> usize {
    DEFAULT_SEARCH_BASIS_ANGLES
}
fn default_search_mode_angles() -> usize {
    DEFAULT_SEARCH_MODE_ANGLES
}
fn default_search_modes_per_angle() -> usize {
    DEFAULT_SEARCH_MODES_PER_ANGLE
}

/// The resolution of the flapping-cycle analysis inside the search (`structural.cycle`): every
/// key optional. The default is the `cycle` command's model (36 crank-angle models, the same
/// Ritz basis, the template's wing) with 72 instead of 360 steps per period and one period
/// after the shooting solve: measured on five designs of the K = 1.1, ψ = 50° family
/// (benches/README.md), it changes the largest deformation and the peak drive torque by
/// ≤ 1.8 % (up to 2.04 % on a front of 15 designs) and the angular-velocity std by ≤ 0.01 %
/// ([`SEARCH_ERROR`], stated as 3 %). Coarser models were
/// measured and are not defaults: 12 or 18 model angles, a basis of 6 quasi-static angles and
/// 2 × 6 modes, or a 16 × 4 wing change the deformation by 20 % to orders of magnitude (the
/// interpolated coefficients or the basis no longer carry the response). The final front is always
/// re-analysed at the `cycle` command's own resolution (360 steps per period, 36 model
/// angles, 12 basis and 4 mode angles of 8 modes, the template's wing mesh).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CycleSearchSettings {
    /// Time steps per period (default 72; 8…3600).
    #[serde(default = "default_search_steps")]
    pub steps_per_period: usize,
    /// Crank angles at which the FE model is assembled (default 36; 4…72).
    #[serde(default = "default_search_model_angles")]
    pub model_angles: usize,
    /// Model angles whose quasi-static responses join the Ritz basis (default 12).
    #[serde(default = "default_search_basis_angles")]
    pub basis_angles: usize,
    /// Model angles whose modes join the Ritz basis (default 4).
    #[serde(default = "default_search_mode_angles")]
    pub mode_angles: usize,
    /// Modes per mode angle (default 8; 1…24).
    #[serde(default = "default_search_modes_per_angle")]
    pub modes_per_angle: usize,
    /// Wing mesh divisions `[spanwise, chordwise]` inside the search (default: the template's);
    /// the spanwise count must be a multiple of the battens' `count`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wing_elements: Option<[usize; 2]>,
}

impl Default for CycleSearchSettings {
    fn default() -> Self {
        Self {
            steps_per_period: DEFAULT_SEARCH_STEPS_PER_PERIOD,
            model_angles: DEFAULT_SEARCH_MODEL_ANGLES,
            basis_angles: DEFAULT_SEARCH_BASIS_ANGLES,
            mode_angles: DEFAULT_SEARCH_MODE_ANGLES,
            modes_per_angle: DEFAULT_SEARCH_MODES_PER_ANGLE,
            wing_elements: None,
        }
    }
}

impl CycleSearchSettings {
    /// Checks the ranges; errors name `structural.cycle.<key>`.
    pub fn validate(&self, file: &str) -> Result<(), Error> {
        let check = |key: &str, v: usize, lo: usize, hi: usize| {
            if (lo..=hi).contains(&v) {
                Ok(())
            } else {
                Err(Error::invalid(
                    file,
                    format!("structural.cycle.{key}"),
                    format!("must lie in {lo}…{hi}, found {v}"),
                ))
            }
        };
        check("steps_per_period", self.steps_per_period, 8, 3600)?;
        check("model_angles", self.model_angles, 4, 72)?;
        check("basis_angles", self.basis_angles, 1, self.model_angles)?;
        check("mode_angles", self.mode_angles, 1, self.model_angles)?;
        check("modes_per_angle", self.modes_per_angle, 1, 24)?;
        if let Some([span, chord]) = self.wing_elements {
            check("wing_elements[0]", span, 1, 200)?;
            check("wing_elements[1]", chord, 1, 100)?;
        }
        Ok(())
    }

    /// Warnings for a search resolution coarser than the default crank-angle models or Ritz
    /// basis: those were measured to change the largest deformation by 20 % to orders of
    /// magnitude (benches/README.md), so the search would rank designs on wrong values (the
    /// final front's full re-analysis shows the error, but too late to steer the search).
    pub fn warnings(&self) -> Vec<String> {
        let coarser = [
            (
                "model_angles",
                self.model_angles,
                DEFAULT_SEARCH_MODEL_ANGLES,
            ),
            (
                "basis_angles",
                self.basis_angles,
                DEFAULT_SEARCH_BASIS_ANGLES,
            ),
            ("mode_angles", self.mode_angles, DEFAULT_SEARCH_MODE_ANGLES),
            (
                "modes_per_angle",
                self.modes_per_angle,
                DEFAULT_SEARCH_MODES_PER_ANGLE,
            ),
        ];
        coarser
            .iter()
            .filter(|(_, value, default)| value < default)
            .map(|(key, value, default)| {
                format!(
                    "structural.cycle.{key}: {value} is below the default {default}; coarser cycle models were measured to change the largest deformation by 20 % to orders of magnitude, so the search may rank designs on wrong values (the final front is re-analysed at full resolution)"
                )
            })
            .collect()
    }

    /// The options of [`crate::dynamics::cycle`] at this resolution (one period after the
    /// shooting solve: the periodic state is exact, more periods only re-integrate it).
    pub fn cycle_options(&self) -> crate::dynamics::CycleOptions {
        let mut o = crate::dynamics::CycleOptions {
            periods: 1,
            steps_per_period: self.steps_per_period,
            ..Default::default()
        };
        o.flexible.model_angles = self.model_angles;
        o.flexible.basis_angles = self.basis_angles;
        o.flexible.mode_angles = self.mode_angles;
        o.flexible.modes_per_angle = self.modes_per_angle;
        o
    }
}

/// The optional `structural` section of the requirements.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StructuralRequirements {
    /// Bounds every design of the front must meet.
    #[serde(default)]
    pub constraints: Vec<StructuralConstraint>,
    /// Objectives added to the two geometric ones (at most 3: NSGA-II with up to 5).
    #[serde(default)]
    pub objectives: Vec<StructuralObjective>,
    /// Crank angles of `"over": "stroke"` (default 8, 45° apart; 2…72).
    #[serde(default = "default_stroke_angles")]
    pub stroke_angles: usize,
    /// Resolution of the flapping-cycle analysis inside the search (cycle quantities only).
    #[serde(default)]
    pub cycle: CycleSearchSettings,
}

/// Largest number of structural objectives (NSGA-II's crowding distance degrades beyond
/// about five objectives).
pub const MAX_STRUCTURAL_OBJECTIVES: usize = 3;

/// One evaluated term: a quantity with its options, as a constraint or objective refers to it.
#[derive(Debug, Clone, PartialEq)]
pub struct Term {
    pub quantity: Quantity,
    pub mode: Option<usize>,
    pub harmonics: Option<usize>,
    pub part: Option<String>,
    pub over: Over,
    /// Take the minimum over the stroke (else the maximum).
    pub worst_is_min: bool,
}

impl Term {
    /// A short label: `frequency_hz[mode 1, stroke, min]`.
    pub fn label(&self) -> String {
        let mut parts = Vec::new();
        if let Some(m) = self.mode {
            parts.push(format!("mode {m}"));
        }
        if let Some(h) = self.harmonics {
            parts.push(format!("{h} harmonics"));
        }
        if let Some(p) = &self.part {
            parts.push(p.clone());
        }
        if self.over == Over::Stroke {
            parts.push(format!(
                "stroke {}",
                if self.worst_is_min { "min" } else { "max" }
            ));
        }
        if parts.is_empty() {
            self.quantity.name().to_string()
        } else {
            format!("{}[{}]", self.quantity.name(), parts.join("; "))
        }
    }
}

/// A structural constraint in the `g ≤ 0` form: `g = sign·(value − bound)`, scale `|bound|`
/// (or 1 for a zero bound).
#[derive(Debug, Clone, PartialEq)]
pub struct BoundTerm {
    pub term: usize,
    pub bound: f64,
    /// +1 for an upper bound (`value ≤ bound`), −1 for a lower one.
    pub sign: f64,
    /// Name: `structural.constraints[i].min` …
    pub name: String,
}

/// The section resolved into evaluated terms, constraint bounds and objectives.
#[derive(Debug, Clone, PartialEq)]
pub struct StructuralPlan {
    pub terms: Vec<Term>,
    pub bounds: Vec<BoundTerm>,
    /// For each objective: (term, +1 to minimise the value, −1 to maximise it).
    pub objectives: Vec<(usize, f64)>,
    /// Modes to compute per evaluation: the highest mode asked for plus one (tracking needs a
    /// neighbour), at least 3.
    pub modes: usize,
    pub stroke_angles: usize,
    /// The cycle analysis's resolution inside the search.
    pub cycle: CycleSearchSettings,
}

impl StructuralRequirements {
    /// Checks the section against the template's materials; `modes_available` is unused
    /// beyond [`MAX_MODE`]. Errors name `structural.constraints[i].<key>`.
    pub fn plan(
        &self,
        file: &str,
        segment_material_allowable: Option<f64>,
        segment_material: &str,
        non_proportional: &[String],
    ) -> Result<StructuralPlan, Error> {
        let err = |path: String, msg: String| Error::invalid(file, path, msg);
        if !(2..=MAX_STROKE_ANGLES).contains(&self.stroke_angles) {
            return Err(err(
                "structural.stroke_angles".into(),
                format!(
                    "must lie in 2…{MAX_STROKE_ANGLES}, found {}",
                    self.stroke_angles
                ),
            ));
        }
        if self.objectives.len() > MAX_STRUCTURAL_OBJECTIVES {
            return Err(err(
                "structural.objectives".into(),
                format!(
                    "at most {MAX_STRUCTURAL_OBJECTIVES} structural objectives (NSGA-II with up to 5 objectives), found {}",
                    self.objectives.len()
                ),
            ));
        }
        let mut plan = StructuralPlan {
            terms: Vec::new(),
            bounds: Vec::new(),
            objectives: Vec::new(),
            modes: 3,
            stroke_angles: self.stroke_angles,
            cycle: self.cycle.clone(),
        };
        self.cycle.validate(file)?;
        let check_term = |path: &str,
                          quantity: Quantity,
                          mode: Option<usize>,
                          harmonics: Option<usize>,
                          part: &Option<String>|
         -> Result<(), Error> {
            match quantity {
                Quantity::MaxDeformation
                | Quantity::PeakDriveTorque
                | Quantity::AngularVelocityStd => {
                    for (key, given) in [
                        ("mode", mode.is_some()),
                        ("harmonics", harmonics.is_some()),
                        ("part", part.is_some()),
                    ] {
                        if given {
                            return Err(err(
                                format!("{path}.{key}"),
                                format!(
                                    "{} is a whole-cycle quantity of the flapping-cycle analysis: it takes no {key}",
                                    quantity.name()
                                ),
                            ));
                        }
                    }
                }
                Quantity::FrequencyHz | Quantity::DampingRatio => {
                    let Some(m) = mode else {
                        return Err(err(
                            format!("{path}.mode"),
                            format!(
                                "{} needs the tracked mode number (1-based)",
                                quantity.name()
                            ),
                        ));
                    };
                    if m == 0 || m > MAX_MODE {
                        return Err(err(
                            format!("{path}.mode"),
                            format!("must lie in 1…{MAX_MODE} (1 is the lowest mode), found {m}"),
                        ));
                    }
                }
                Quantity::ResonanceMargin => {
                    if let Some(m) = mode {
                        if m == 0 || m > MAX_MODE {
                            return Err(err(
                                format!("{path}.mode"),
                                format!("must lie in 1…{MAX_MODE}, found {m}"),
                            ));
                        }
                    }
                    match harmonics {
                        None => {
                            return Err(err(
                                format!("{path}.harmonics"),
                                "resonance_margin needs the number of flapping harmonics N (n = 1…N are checked)".into(),
                            ))
                        }
                        Some(0) => {
                            return Err(err(
                                format!("{path}.harmonics"),
                                "must be at least 1".into(),
                            ))
                        }
                        Some(h) if h > crate::modal::resonance::MAX_HARMONICS => {
                            return Err(err(
                                format!("{path}.harmonics"),
                                format!(
                                    "at most {}, found {h}",
                                    crate::modal::resonance::MAX_HARMONICS
                                ),
                            ))
                        }
                        _ => {}
                    }
                }
                Quantity::MaxStress => {
                    let Some(p) = part else {
                        return Err(err(
                            format!("{path}.part"),
                            "max_stress needs the part name (\"compliant segment\")".into(),
                        ));
                    };
                    if p != crate::design::actuator::part::COMPLIANT_SEGMENT {
                        return Err(err(
                            format!("{path}.part"),
                            format!(
                                "unknown part {p:?} for max_stress: the optimiser knows the stress of \"compliant segment\" (its PRBM bending stress over the cycle); other parts need a static load case the requirements do not carry"
                            ),
                        ));
                    }
                    if segment_material_allowable.is_none() {
                        return Err(err(
                            format!("template.materials.{segment_material}.allowable_stress"),
                            "max_stress needs the part material's allowable stress".into(),
                        ));
                    }
                }
            }
            if quantity == Quantity::DampingRatio && !non_proportional.is_empty() {
                return Err(err(
                    format!("{path}.quantity"),
                    format!(
                        "damping_ratio in the optimiser is the Rayleigh ratio, but the template has non-proportional damping: {}",
                        non_proportional.join(", ")
                    ),
                ));
            }
            Ok(())
        };
        let add_term = |plan: &mut StructuralPlan, t: Term| -> usize {
            if let Some(m) = t.mode {
                plan.modes = plan.modes.max(m + 1);
            } else if t.quantity == Quantity::ResonanceMargin {
                plan.modes = plan.modes.max(super::evaluate::RESONANCE_MODES + 1);
            }
            if let Some(i) = plan.terms.iter().position(|u| *u == t) {
                return i;
            }
            plan.terms.push(t);
            plan.terms.len() - 1
        };
        for (i, c) in self.constraints.iter().enumerate() {
            let path = format!("structural.constraints[{i}]");
            check_term(&path, c.quantity, c.mode, c.harmonics, &c.part)?;
            let finite = |key: &str, v: Option<f64>| -> Result<Option<f64>, Error> {
                match v {
                    Some(x) if !x.is_finite() => Err(err(
                        format!("{path}.{key}"),
                        format!("must be finite, found {x}"),
                    )),
                    other => Ok(other),
                }
            };
            let (min, max) = (finite("min", c.min)?, finite("max", c.max)?);
            let fraction = finite("max_fraction_of_allowable", c.max_fraction_of_allowable)?;
            if c.quantity == Quantity::MaxStress {
                if min.is_some() || max.is_some() {
                    return Err(err(
                        format!("{path}.max_fraction_of_allowable"),
                        "a max_stress constraint is given as max_fraction_of_allowable (of the material's allowable stress), not min/max".into(),
                    ));
                }
                let Some(f) = fraction else {
                    return Err(err(
                        format!("{path}.max_fraction_of_allowable"),
                        "a max_stress constraint needs max_fraction_of_allowable".into(),
                    ));
                };
                if f <= 0.0 {
                    return Err(err(
                        format!("{path}.max_fraction_of_allowable"),
                        format!("must be positive, found {f}"),
                    ));
                }
                let allowable = segment_material_allowable.expect("checked above");
                let t = add_term(
                    &mut plan,
                    Term {
                        quantity: c.quantity,
                        mode: None,
                        harmonics: None,
                        part: c.part.clone(),
                        over: Over::Design,
                        worst_is_min: false,
                    },
                );
                plan.bounds.push(BoundTerm {
                    term: t,
                    bound: f * allowable,
                    sign: 1.0,
                    name: format!("{path}.max_fraction_of_allowable"),
                });
                continue;
            }
            if fraction.is_some() {
                return Err(err(
                    format!("{path}.max_fraction_of_allowable"),
                    "only a max_stress constraint takes max_fraction_of_allowable".into(),
                ));
            }
            if min.is_none() && max.is_none() {
                return Err(err(
                    path.clone(),
                    "a constraint needs min or max (or both)".into(),
                ));
            }
            if let (Some(lo), Some(hi)) = (min, max) {
                if lo > hi {
                    return Err(err(
                        format!("{path}.min"),
                        format!("min {lo} exceeds max {hi}"),
                    ));
                }
            }
            for (key, bound, sign) in [("min", min, -1.0), ("max", max, 1.0)] {
                let Some(b) = bound else { continue };
                let t = add_term(
                    &mut plan,
                    Term {
                        quantity: c.quantity,
                        mode: c.mode,
                        harmonics: c.harmonics,
                        part: c.part.clone(),
                        over: if c.quantity.is_cycle() {
                            Over::Design
                        } else {
                            c.over
                        },
                        worst_is_min: sign < 0.0 && !c.quantity.is_cycle(),
                    },
                );
                plan.bounds.push(BoundTerm {
                    term: t,
                    bound: b,
                    sign,
                    name: format!("{path}.{key}"),
                });
            }
        }
        for (i, o) in self.objectives.iter().enumerate() {
            let path = format!("structural.objectives[{i}]");
            check_term(&path, o.quantity, o.mode, o.harmonics, &o.part)?;
            let over = if o.quantity == Quantity::MaxStress || o.quantity.is_cycle() {
                Over::Design
            } else {
                o.over
            };
            let t = add_term(
                &mut plan,
                Term {
                    quantity: o.quantity,
                    mode: o.mode,
                    harmonics: o.harmonics,
                    part: o.part.clone(),
                    over,
                    worst_is_min: o.sense == Sense::Max && !o.quantity.is_cycle(),
                },
            );
            let sign = match o.sense {
                Sense::Min => 1.0,
                Sense::Max => -1.0,
            };
            plan.objectives.push((t, sign));
        }
        Ok(plan)
    }
}
