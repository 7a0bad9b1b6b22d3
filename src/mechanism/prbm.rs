//! Pseudo-rigid-body model (PRBM) of the compliant rocker: a fixed–pinned flexible segment.
//!
//! Model (Howell, *Compliant Mechanisms*, Wiley 2001, ch. 5; Howell & Midha, ASME J. Mech.
//! Des. 117, 1995): an initially straight cantilever of length L, fixed at one end and loaded at
//! the other end, behaves like a rigid link of length γL hinged at the *characteristic pivot*,
//! (1 − γ)L from the fixed end, with a torsional spring `k = γ K_Θ E I / L` (N·m/rad). The tip
//! lies at `x/L = 1 − γ(1 − cos Θ)`, `y/L = γ sin Θ` for the pseudo-rigid angle Θ, and the beam
//! end slope is `c_θ Θ`. With γ = 0.85 and K_Θ = 2.65 (Howell's averages over load directions;
//! 0.8517 / 2.676 / c_θ = 1.2385 for a purely transverse end force) the tip position is within
//! 0.5 % of the elastica for |Θ| ≲ 64°; beyond that the model is flagged, not refused.
//!
//! In the flapping mechanism the segment sits along the rocker at its ground end: its fixed end
//! is clamped to the fuselage (1 − γ)L behind D along the rocker direction, so the
//! characteristic pivot coincides with D and the rigid four-bar kinematics still hold, and its
//! free end is pinned to the rocker γL from D — at C when γL = c — so that it carries an end
//! force only, the load case of the constants above (a free end clamped to a body that loads it
//! by a moment would need Howell's end-moment constants, γ = 0.7346, K_Θ = 1.5164). γL ≤ c is
//! required: the pinned end must lie on the rocker. The rocker, carrying the wing, turns about
//! D (see [`crate::design::actuator`] for why the wing's inertia needs that pivot). The segment is straight and unstressed at the rocker angle
//! θ₄,₀ (default: the middle of the swing); the pseudo-rigid angle is
//! `Θ(θ₂) = θ₄(θ₂) − θ₄,₀` (Θ₀ = 0 for an initially straight segment; a pre-curved or preloaded
//! segment is modelled by shifting θ₄,₀) and the stored energy `V = ½ k (Θ − Θ₀)²`.
//!
//! Stress model (documented bound, not an elastica solution): the spring moment `T = k |Θ|` is
//! carried at the characteristic pivot by a tip force normal to the pseudo-rigid link,
//! `F = T/(γL)`; its moment about the fixed end is at most `F L` because the tip is never
//! farther than L from the fixed end. So `M = k |Θ| / γ` bounds the fixed-end moment and the
//! bending stress is taken as `σ = M c / I` (c the extreme-fibre distance). For small
//! deflections it exceeds the Euler–Bernoulli value `3 E I δ c/(L² I)` by `K_Θ/(3γ) ≈ 3.9 %`.
//! Loads along the pseudo-rigid link (which the spring does not see) are not included.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::{CycleAnalysis, MechanismError};
use crate::material::Isotropic;

/// Default characteristic radius factor γ (Howell's average over end-load directions).
pub const DEFAULT_CHARACTERISTIC_RADIUS_FACTOR: f64 = 0.85;
/// Default stiffness coefficient K_Θ (Howell's average over end-load directions).
pub const DEFAULT_STIFFNESS_COEFFICIENT: f64 = 2.65;
/// γ for a purely transverse end force (n = 0), Howell & Midha 1995.
pub const TRANSVERSE_LOAD_CHARACTERISTIC_RADIUS_FACTOR: f64 = 0.8517;
/// K_Θ for a purely transverse end force (n = 0), Howell 2001.
pub const TRANSVERSE_LOAD_STIFFNESS_COEFFICIENT: f64 = 2.676;
/// Parametric angle coefficient c_θ: beam end slope θ₀ = c_θ Θ (transverse end force).
pub const PARAMETRIC_ANGLE_COEFFICIENT: f64 = 1.2385;
/// Pseudo-rigid angle up to which the PRBM tip position stays within 0.5 % of the elastica
/// (transverse end force): 64° in rad.
pub const VALIDITY_LIMIT_RAD: f64 = 64.0 * std::f64::consts::PI / 180.0;

pub(crate) fn default_gamma() -> f64 {
    DEFAULT_CHARACTERISTIC_RADIUS_FACTOR
}

pub(crate) fn default_stiffness_coefficient() -> f64 {
    DEFAULT_STIFFNESS_COEFFICIENT
}

/// A fixed–pinned flexible segment, SI units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PrbmSegment {
    /// Segment length L in m.
    pub length: f64,
    /// Young's modulus E in Pa.
    pub youngs_modulus: f64,
    /// Second moment of area I about the bending axis, m⁴.
    pub second_moment: f64,
    /// Extreme-fibre distance c from the neutral axis, m (σ = M c / I).
    pub extreme_fibre: f64,
    /// Characteristic radius factor γ, in (0, 1] (default 0.85).
    #[serde(default = "default_gamma")]
    pub gamma: f64,
    /// Stiffness coefficient K_Θ (default 2.65).
    #[serde(default = "default_stiffness_coefficient")]
    pub stiffness_coefficient: f64,
    /// Allowable bending stress in Pa, if checked.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub allowable_stress: Option<f64>,
}

fn positive(name: &'static str, value: f64) -> Result<(), MechanismError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(MechanismError::InvalidParameter {
            name,
            value,
            expected: "positive and finite",
        })
    }
}

impl PrbmSegment {
    /// A segment with Howell's average constants (γ = 0.85, K_Θ = 2.65) and no stress check.
    pub fn new(
        length: f64,
        youngs_modulus: f64,
        second_moment: f64,
        extreme_fibre: f64,
    ) -> Result<Self, MechanismError> {
        let segment = Self {
            length,
            youngs_modulus,
            second_moment,
            extreme_fibre,
            gamma: DEFAULT_CHARACTERISTIC_RADIUS_FACTOR,
            stiffness_coefficient: DEFAULT_STIFFNESS_COEFFICIENT,
            allowable_stress: None,
        };
        segment.validate()?;
        Ok(segment)
    }

    /// A segment of `material` (E and allowable stress taken from it), second moment I (m⁴)
    /// and extreme-fibre distance c (m).
    pub fn from_material(
        length: f64,
        material: &Isotropic,
        second_moment: f64,
        extreme_fibre: f64,
    ) -> Result<Self, MechanismError> {
        let mut segment = Self::new(
            length,
            material.youngs_modulus,
            second_moment,
            extreme_fibre,
        )?;
        segment.allowable_stress = material.allowable_stress;
        segment.validate()?;
        Ok(segment)
    }

    /// Check every field, naming the first bad one.
    pub fn validate(&self) -> Result<(), MechanismError> {
        positive("flexible segment length", self.length)?;
        positive("flexible segment Young's modulus", self.youngs_modulus)?;
        positive("flexible segment second moment of area", self.second_moment)?;
        positive(
            "flexible segment extreme-fibre distance",
            self.extreme_fibre,
        )?;
        if !(self.gamma.is_finite() && self.gamma > 0.0 && self.gamma <= 1.0) {
            return Err(MechanismError::InvalidParameter {
                name: "characteristic radius factor gamma",
                value: self.gamma,
                expected: "in (0, 1]",
            });
        }
        positive("stiffness coefficient K_Theta", self.stiffness_coefficient)?;
        if let Some(s) = self.allowable_stress {
            positive("flexible segment allowable stress", s)?;
        }
        Ok(())
    }

    /// Torsional spring constant k = γ K_Θ E I / L in N·m/rad.
    pub fn spring_constant(&self) -> f64 {
        self.gamma * self.stiffness_coefficient * self.youngs_modulus * self.second_moment
            / self.length
    }

    /// Length of the pseudo-rigid link γL in m.
    pub fn pseudo_rigid_link_length(&self) -> f64 {
        self.gamma * self.length
    }

    /// Distance (1 − γ)L of the characteristic pivot from the fixed end, m.
    pub fn characteristic_pivot_offset(&self) -> f64 {
        (1.0 - self.gamma) * self.length
    }

    /// Tip position (x, y) in m, in the segment's frame (fixed end at the origin, x along the
    /// undeflected segment): x = L(1 − γ(1 − cos Θ)), y = γL sin Θ.
    pub fn tip_position(&self, pseudo_rigid_angle: f64) -> (f64, f64) {
        let l = self.length;
        let g = self.gamma;
        (
            l * (1.0 - g * (1.0 - pseudo_rigid_angle.cos())),
            l * g * pseudo_rigid_angle.sin(),
        )
    }

    /// Beam end slope θ₀ = c_θ Θ in rad (transverse end force).
    pub fn tip_slope(&self, pseudo_rigid_angle: f64) -> f64 {
        PARAMETRIC_ANGLE_COEFFICIENT * pseudo_rigid_angle
    }

    /// Small-deflection transverse tip stiffness of the PRBM, k/(γL)² = K_Θ E I/(γ L³), in N/m
    /// (≈ 3.12 E I/L³ with the defaults, vs 3 E I/L³ for an Euler–Bernoulli cantilever).
    pub fn small_deflection_tip_stiffness(&self) -> f64 {
        let r = self.pseudo_rigid_link_length();
        self.spring_constant() / (r * r)
    }

    /// Stored energy V = ½ k Θ² in J for a deflection Θ (rad) from the unstressed state.
    pub fn potential_energy(&self, deflection: f64) -> f64 {
        0.5 * self.spring_constant() * deflection * deflection
    }

    /// Spring moment T = k |Θ| at the characteristic pivot, N·m.
    pub fn spring_moment(&self, deflection: f64) -> f64 {
        self.spring_constant() * deflection.abs()
    }

    /// Fixed-end bending-moment bound M = k |Θ| / γ, N·m (see the module doc).
    pub fn bending_moment_bound(&self, deflection: f64) -> f64 {
        self.spring_moment(deflection) / self.gamma
    }

    /// Bending stress bound σ = M c / I in Pa with M from [`Self::bending_moment_bound`].
    pub fn bending_stress(&self, deflection: f64) -> f64 {
        self.bending_moment_bound(deflection) * self.extreme_fibre / self.second_moment
    }

    /// PRBM quantities over a mechanism cycle, for a segment unstressed at rocker angle
    /// `unstressed_rocker_angle` θ₄,₀ (rad). Extremes use the cycle's exact rocker extremes
    /// (the dead centres), the mean energy the time samples.
    pub fn over_cycle(
        &self,
        cycle: &CycleAnalysis,
        unstressed_rocker_angle: f64,
    ) -> Result<PrbmCycle, MechanismError> {
        self.validate()?;
        if !unstressed_rocker_angle.is_finite() {
            return Err(MechanismError::InvalidParameter {
                name: "unstressed rocker angle",
                value: unstressed_rocker_angle,
                expected: "finite (rad)",
            });
        }
        let deflection: Vec<f64> = cycle
            .rocker_angle_rad
            .iter()
            .map(|t4| t4 - unstressed_rocker_angle)
            .collect();
        let energy: Vec<f64> = deflection
            .iter()
            .map(|&x| self.potential_energy(x))
            .collect();
        let lo = cycle.rocker_angle_min_rad - unstressed_rocker_angle;
        let hi = cycle.rocker_angle_max_rad - unstressed_rocker_angle;
        let deflection_max_abs = lo.abs().max(hi.abs());
        // Θ is continuous over [lo, hi], so |Θ| reaches 0 if the interval straddles zero.
        let deflection_min_abs = if lo <= 0.0 && hi >= 0.0 {
            0.0
        } else {
            lo.abs().min(hi.abs())
        };
        let mean = if energy.is_empty() {
            0.0
        } else {
            energy.iter().sum::<f64>() / energy.len() as f64
        };
        let stress_max = self.bending_stress(deflection_max_abs);
        Ok(PrbmCycle {
            unstressed_rocker_angle_rad: unstressed_rocker_angle,
            spring_constant_n_m_per_rad: self.spring_constant(),
            deflection_rad: deflection,
            potential_energy_j: energy,
            deflection_max_abs_rad: deflection_max_abs,
            potential_energy_min_j: self.potential_energy(deflection_min_abs),
            potential_energy_max_j: self.potential_energy(deflection_max_abs),
            potential_energy_mean_j: mean,
            bending_moment_max_n_m: self.bending_moment_bound(deflection_max_abs),
            bending_stress_max_pa: stress_max,
            allowable_stress_pa: self.allowable_stress,
            exceeds_validity_range: deflection_max_abs > VALIDITY_LIMIT_RAD,
            exceeds_allowable_stress: self.allowable_stress.map(|s| stress_max > s),
        })
    }
}

/// PRBM results over one crank turn (samples aligned with the [`CycleAnalysis`] samples).
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct PrbmCycle {
    /// θ₄,₀: rocker angle at which the segment is straight and unstressed, rad.
    pub unstressed_rocker_angle_rad: f64,
    /// k in N·m/rad.
    pub spring_constant_n_m_per_rad: f64,
    /// Θ − Θ₀ = θ₄(θ₂) − θ₄,₀ per sample.
    pub deflection_rad: Vec<f64>,
    /// V = ½ k (Θ − Θ₀)² per sample.
    pub potential_energy_j: Vec<f64>,
    /// max |Θ − Θ₀| over the cycle (at a dead centre).
    pub deflection_max_abs_rad: f64,
    /// min V over the cycle (0 when θ₄,₀ lies within the swing).
    pub potential_energy_min_j: f64,
    /// max V over the cycle.
    pub potential_energy_max_j: f64,
    /// Time-average V.
    pub potential_energy_mean_j: f64,
    /// Fixed-end bending-moment bound k max|Θ|/γ, N·m.
    pub bending_moment_max_n_m: f64,
    /// Bending stress bound at max |Θ|, Pa.
    pub bending_stress_max_pa: f64,
    /// Allowable stress, Pa, if one was given.
    pub allowable_stress_pa: Option<f64>,
    /// True when max |Θ − Θ₀| exceeds the 64° validity range of the PRBM.
    pub exceeds_validity_range: bool,
    /// True when the stress bound exceeds the allowable (None without an allowable).
    pub exceeds_allowable_stress: Option<bool>,
}
