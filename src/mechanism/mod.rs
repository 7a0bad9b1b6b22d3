//! Closed-form mechanism model of the flapping actuator (no finite elements): crank-rocker
//! four-bar kinematics ([`fourbar`]) and the pseudo-rigid-body model of the compliant rocker
//! ([`prbm`]).
//!
//! Naming. The source study calls the coupler "rocker" and the output link "linkage"; flapmodal
//! uses the textbook names instead: crank AB (length `a`), coupler BC (`b`), rocker CD (`c`,
//! the output link carrying the wing), ground AD (`d`). A and D pivot on the fuselage, A at the
//! origin and D at (d, 0). The crank angle θ₂ is measured from AD, the coupler angle θ₃ is the
//! direction of B → C and the rocker angle θ₄ the direction of D → C, all from the +x axis,
//! counter-clockwise positive, in radians. The crank is driven through a gear train at constant
//! speed ω₂ = 2π f_flap, one crank turn per wing beat.
//!
//! Assumptions: rigid links and ideal joints (four-bar), the flexible segment at D modelled by
//! Howell's fixed–pinned PRBM whose characteristic pivot is placed at D, quasi-static elastic
//! energy (no inertia or aerodynamic loads). SI units throughout (m, rad, s, Pa, J); report
//! fields ending in `_deg` are converted for printing.
//!
//! References: R. L. Norton, *Design of Machinery* (Grashof, kinematics, transmission angle,
//! time ratio); Hartenberg & Denavit, *Kinematic Synthesis of Linkages* (1964) (crank-rocker
//! synthesis); L. L. Howell, *Compliant Mechanisms* (2001) and Howell & Midha (1995) (PRBM).

pub mod fourbar;
pub mod kinematics;
pub mod prbm;

pub use fourbar::{
    crank_rocker_from_extended_crank_angle, crank_rocker_with_crank_length,
    extended_crank_angle_interval, limit_crank_angle_from_time_ratio, synthesize_crank_rocker,
    time_ratio_from_limit_crank_angle, AngularAccelerations, AngularVelocities, Circuit,
    CrankRockerSynthesis, CycleAnalysis, FourBar, Grashof, KinematicState, LimitPositions,
    Position, TransmissionBand, TransmissionExtremes,
};
pub use kinematics::{LinkMotion, LinkageMotion, Planar};
pub use prbm::{PrbmCycle, PrbmSegment, VALIDITY_LIMIT_RAD};

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// The four links of the linkage, for error messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Link {
    /// Crank AB.
    Crank,
    /// Coupler BC.
    Coupler,
    /// Rocker CD.
    Rocker,
    /// Ground AD.
    Ground,
}

impl std::fmt::Display for Link {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Link::Crank => "crank AB",
            Link::Coupler => "coupler BC",
            Link::Rocker => "rocker CD",
            Link::Ground => "ground AD",
        })
    }
}

/// Errors of the mechanism model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MechanismError {
    /// A link length is zero, negative or not finite.
    #[error("{link} length must be positive and finite, got {value} m")]
    InvalidLength {
        /// The offending link.
        link: Link,
        /// The value given, m.
        value: f64,
    },
    /// A scalar parameter is out of range.
    #[error("{name} must be {expected}, got {value}")]
    InvalidParameter {
        /// What the parameter is.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// The loop does not close at this crank angle.
    #[error(
        "the linkage cannot be assembled at crank angle {crank_angle_deg:.4} deg: diagonal BD = \
         {diagonal} m lies outside [|b - c|, b + c] for coupler b = {coupler} m and rocker \
         c = {rocker} m"
    )]
    CannotAssemble {
        /// Crank angle θ₂ in degrees.
        crank_angle_deg: f64,
        /// Diagonal BD length, m.
        diagonal: f64,
        /// Coupler length b, m.
        coupler: f64,
        /// Rocker length c, m.
        rocker: f64,
    },
    /// Coupler and rocker are collinear: velocities are indeterminate.
    #[error(
        "coupler and rocker are collinear (toggle, transmission angle 0 or 180 deg) at crank \
         angle {crank_angle_deg:.4} deg: velocities are indeterminate"
    )]
    Toggle {
        /// Crank angle θ₂ in degrees.
        crank_angle_deg: f64,
    },
    /// The operation needs a Grashof crank-rocker (crank shortest, s + l < p + q).
    #[error(
        "the linkage is {class}, not a crank-rocker (needs s + l < p + q with the crank AB \
         the shortest link)"
    )]
    NotCrankRocker {
        /// The actual Grashof class.
        class: Grashof,
    },
    /// The crank cannot turn a full revolution (or passes a change point).
    #[error(
        "the crank AB cannot turn a full revolution without a change point: the linkage is {class}"
    )]
    CrankCannotRotate {
        /// The actual Grashof class.
        class: Grashof,
    },
    /// No crank-rocker meets the synthesis specification.
    #[error("crank-rocker synthesis failed for time ratio K = {time_ratio}, rocker swing {rocker_swing_deg} deg: {reason}")]
    SynthesisInfeasible {
        /// Requested time ratio K.
        time_ratio: f64,
        /// Requested rocker swing ψ, degrees.
        rocker_swing_deg: f64,
        /// Why.
        reason: &'static str,
    },
    /// The flexible segment's pseudo-rigid link is longer than the rocker it belongs to.
    #[error(
        "the flexible segment's pseudo-rigid link gamma*L = {pseudo_rigid_link} m is longer than \
         the rocker CD = {rocker} m it is part of"
    )]
    FlexureLongerThanRocker {
        /// γL, m.
        pseudo_rigid_link: f64,
        /// Rocker length c, m.
        rocker: f64,
    },
}

/// Default flapping frequency, Hz (a wing of a few hundred mm; references.md).
pub const DEFAULT_FLAPPING_FREQUENCY_HZ: f64 = 4.5;
/// Default number of crank angles sampled over one turn.
pub const DEFAULT_CYCLE_SAMPLES: usize = 360;

fn default_frequency() -> f64 {
    DEFAULT_FLAPPING_FREQUENCY_HZ
}

fn default_samples() -> usize {
    DEFAULT_CYCLE_SAMPLES
}

/// Options of the mechanism analysis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MechanismOptions {
    /// Flapping frequency in Hz (default 4.5); crank speed ω₂ = 2π f.
    #[serde(default = "default_frequency")]
    pub flapping_frequency_hz: f64,
    /// Crank angles sampled over one turn (default 360).
    #[serde(default = "default_samples")]
    pub samples: usize,
    /// θ₄,₀ in rad, the rocker angle at which the flexible segment is unstressed; default
    /// (None): the middle of the rocker swing.
    #[serde(default)]
    pub unstressed_rocker_angle_rad: Option<f64>,
    /// Admissible transmission-angle band (default 45°–135°).
    #[serde(default)]
    pub transmission_band: TransmissionBand,
}

impl Default for MechanismOptions {
    fn default() -> Self {
        Self {
            flapping_frequency_hz: default_frequency(),
            samples: default_samples(),
            unstressed_rocker_angle_rad: None,
            transmission_band: TransmissionBand::default(),
        }
    }
}

/// Summary of the mechanism model for the CLI and the design reports. Angles in degrees where
/// the field name says `_deg`; everything else SI.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MechanismReport {
    /// Crank AB length a, m.
    pub crank: f64,
    /// Coupler BC length b, m.
    pub coupler: f64,
    /// Rocker CD length c, m.
    pub rocker: f64,
    /// Ground AD length d, m.
    pub ground: f64,
    /// Grashof class ("crank-rocker", ...).
    pub grashof: Grashof,
    /// Flapping frequency, Hz.
    pub flapping_frequency_hz: f64,
    /// Time ratio K.
    pub time_ratio: f64,
    /// Crank angle θ between the limit positions, degrees.
    pub limit_crank_angle_deg: f64,
    /// Rocker swing ψ (flapping amplitude, peak to peak), degrees.
    pub rocker_swing_deg: f64,
    /// Rocker angle at the extended dead centre, degrees.
    pub rocker_angle_min_deg: f64,
    /// Rocker angle at the folded dead centre, degrees.
    pub rocker_angle_max_deg: f64,
    /// μ_min (at θ₂ = 0), degrees.
    pub transmission_angle_min_deg: f64,
    /// μ_max (at θ₂ = 180°), degrees.
    pub transmission_angle_max_deg: f64,
    /// Whether μ stays inside the transmission band.
    pub transmission_angle_feasible: bool,
    /// Standard deviation of ω₄ over the cycle, deg/s.
    pub rocker_angular_velocity_std_deg_s: f64,
    /// Largest |ω₄| over the cycle, deg/s.
    pub rocker_angular_velocity_max_abs_deg_s: f64,
    /// Largest |α₄| over the cycle, deg/s².
    pub rocker_angular_acceleration_max_abs_deg_s2: f64,
    /// Whether the rocker has a compliant segment at D. Without one (a plain pin) the PRBM
    /// quantities below — stiffness, deflection, potential energy, bending stress — are zero
    /// and `exceeds_allowable_stress` is absent.
    pub compliant_segment: bool,
    /// PRBM torsional spring constant k, N·m/rad.
    pub prbm_stiffness: f64,
    /// PRBM small-deflection tip stiffness k/(γL)², N/m.
    pub prbm_tip_stiffness: f64,
    /// θ₄,₀ at which the flexible segment is unstressed, degrees.
    pub unstressed_rocker_angle_deg: f64,
    /// max |Θ − Θ₀| over the cycle, degrees.
    pub prbm_deflection_max_deg: f64,
    /// True when the deflection exceeds the PRBM validity range (64°).
    pub prbm_exceeds_validity_range: bool,
    /// min V over the cycle, J.
    pub potential_energy_min: f64,
    /// max V over the cycle, J.
    pub potential_energy_max: f64,
    /// Time-average V, J.
    pub potential_energy_mean: f64,
    /// Bending-stress bound at the largest deflection, Pa.
    pub bending_stress_max: f64,
    /// True when the stress bound exceeds the allowable (absent without an allowable).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub exceeds_allowable_stress: Option<bool>,
}

impl MechanismReport {
    /// Report for `linkage` with the flexible `segment` at D, at `flapping_frequency_hz`, with
    /// the default options otherwise (360 samples, unstressed mid-swing, 45°–135° band).
    pub fn build(
        linkage: &FourBar,
        segment: &PrbmSegment,
        flapping_frequency_hz: f64,
    ) -> Result<Self, MechanismError> {
        Self::build_with(
            linkage,
            Some(segment),
            &MechanismOptions {
                flapping_frequency_hz,
                ..MechanismOptions::default()
            },
        )
    }

    /// Report with explicit options, for a rocker with the flexible `segment` at D or, with
    /// `None`, a plain pin there (the PRBM fields zero). Errors unless the linkage is a
    /// crank-rocker and γL ≤ c.
    pub fn build_with(
        linkage: &FourBar,
        segment: Option<&PrbmSegment>,
        options: &MechanismOptions,
    ) -> Result<Self, MechanismError> {
        linkage.require_crank_rocker()?;
        if let Some(segment) = segment {
            segment.validate()?;
            let prl = segment.pseudo_rigid_link_length();
            // Relative slack so that a segment sized exactly as γL = c is accepted.
            if prl > linkage.rocker * (1.0 + 1e-12) {
                return Err(MechanismError::FlexureLongerThanRocker {
                    pseudo_rigid_link: prl,
                    rocker: linkage.rocker,
                });
            }
        }
        let limits = linkage.limit_positions()?;
        let cycle = linkage.cycle_analysis(options.flapping_frequency_hz, options.samples)?;
        let extremes = linkage.transmission_angle_extremes()?;
        let unstressed = options
            .unstressed_rocker_angle_rad
            .unwrap_or(0.5 * (limits.extended_rocker_angle + limits.folded_rocker_angle));
        let prbm = match segment {
            Some(segment) => segment.over_cycle(&cycle, unstressed)?,
            None => PrbmCycle::default(),
        };
        let max_abs_w = cycle
            .rocker_angular_velocity_min_rad_s
            .abs()
            .max(cycle.rocker_angular_velocity_max_rad_s.abs());
        Ok(Self {
            crank: linkage.crank,
            coupler: linkage.coupler,
            rocker: linkage.rocker,
            ground: linkage.ground,
            grashof: linkage.grashof(),
            flapping_frequency_hz: options.flapping_frequency_hz,
            time_ratio: limits.time_ratio,
            limit_crank_angle_deg: limits.limit_crank_angle.to_degrees(),
            rocker_swing_deg: limits.rocker_swing.to_degrees(),
            rocker_angle_min_deg: limits.extended_rocker_angle.to_degrees(),
            rocker_angle_max_deg: limits.folded_rocker_angle.to_degrees(),
            transmission_angle_min_deg: extremes.min.to_degrees(),
            transmission_angle_max_deg: extremes.max.to_degrees(),
            transmission_angle_feasible: extremes.is_within(&options.transmission_band),
            rocker_angular_velocity_std_deg_s: cycle.rocker_angular_velocity_std_rad_s.to_degrees(),
            rocker_angular_velocity_max_abs_deg_s: max_abs_w.to_degrees(),
            rocker_angular_acceleration_max_abs_deg_s2: cycle
                .rocker_angular_acceleration_max_abs_rad_s2
                .to_degrees(),
            compliant_segment: segment.is_some(),
            prbm_stiffness: segment.map_or(0.0, PrbmSegment::spring_constant),
            prbm_tip_stiffness: segment.map_or(0.0, PrbmSegment::small_deflection_tip_stiffness),
            unstressed_rocker_angle_deg: unstressed.to_degrees(),
            prbm_deflection_max_deg: prbm.deflection_max_abs_rad.to_degrees(),
            prbm_exceeds_validity_range: prbm.exceeds_validity_range,
            potential_energy_min: prbm.potential_energy_min_j,
            potential_energy_max: prbm.potential_energy_max_j,
            potential_energy_mean: prbm.potential_energy_mean_j,
            bending_stress_max: prbm.bending_stress_max_pa,
            exceeds_allowable_stress: prbm.exceeds_allowable_stress,
        })
    }
}
