//! Crank-rocker four-bar linkage: Grashof class, position, velocity and acceleration closed
//! forms, transmission angle, limit (dead-centre) positions, time ratio and a cycle analysis at
//! constant crank speed; the synthesis from (K, ψ, d) is [`synthesis`].
//!
//! Model: four rigid links with ideal revolute joints, planar loop closure
//! `a e^{iθ₂} + b e^{iθ₃} − c e^{iθ₄} − d = 0` (A at the origin, D at (d, 0)). Position by
//! intersecting the circle of radius `b` about B with the circle of radius `c` about D
//! (equivalent to Freudenstein's equation); velocity and acceleration from the first and second
//! time derivatives of the loop equation, a 2 × 2 linear system with determinant
//! `b c sin(θ₄ − θ₃)` that vanishes only at a toggle (μ = 0° or 180°).
//! References: R. L. Norton, *Design of Machinery*, ch. 2, 4, 6, 7 (Grashof, position, velocity,
//! acceleration); Hartenberg & Denavit, *Kinematic Synthesis of Linkages* (1964) §11 and
//! Brodell & Soni (1970) for the crank-rocker synthesis with a prescribed time ratio.
//!
//! Circuits: the *open* circuit has C on the left of the directed line B → D (C above the ground
//! line when the crank lies along AD, as in the reference test vectors); the *crossed* circuit is
//! its mirror image about BD. All angles are in radians, counter-clockwise positive; the crank
//! turns counter-clockwise for ω₂ > 0.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};

use super::{Link, MechanismError};

pub mod synthesis;

pub use synthesis::{
    crank_rocker_from_extended_crank_angle, crank_rocker_with_crank_length,
    extended_crank_angle_interval, synthesize_crank_rocker, CrankRockerSynthesis,
};

/// Relative tolerance for the Grashof equality `s + l = p + q` (change point).
const GRASHOF_TOLERANCE: f64 = 1e-9;
/// Relative tolerance when deciding whether the linkage closes at a crank angle, so that exact
/// toggle positions (`e = b + c` or `e = |b − c|` up to round-off) still assemble.
const ASSEMBLY_TOLERANCE: f64 = 1e-12;
/// `|sin(θ₄ − θ₃)|` below which the velocity system is treated as singular (toggle).
const TOGGLE_TOLERANCE: f64 = 1e-10;

/// Four-bar linkage lengths in metres. Naming: crank AB (`a`), coupler BC (`b`), rocker CD
/// (`c`, the output link carrying the wing), ground AD (`d`, the fuselage between the pivots).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FourBar {
    /// Crank AB length `a` in m (driven input, pivot A).
    pub crank: f64,
    /// Coupler BC length `b` in m.
    pub coupler: f64,
    /// Rocker CD length `c` in m (output link, pivot D).
    pub rocker: f64,
    /// Ground AD length `d` in m (distance between the fuselage pivots).
    pub ground: f64,
}

/// Grashof class of a four-bar, from `s + l` versus `p + q` and which link is the shortest.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Grashof {
    /// `s + l < p + q` and the crank is the shortest link: the crank turns fully, the rocker
    /// oscillates between two limit positions (the flapping drive).
    CrankRocker,
    /// `s + l < p + q` and the rocker is the shortest link: the output turns fully while the
    /// input only rocks (unusable with a driven crank).
    RockerCrank,
    /// `s + l < p + q` and the ground is the shortest link: both crank and rocker turn fully.
    DoubleCrank,
    /// `s + l < p + q` and the coupler is the shortest link: neither grounded link turns fully.
    DoubleRocker,
    /// `s + l = p + q`: full rotation possible but through a change point (all links collinear),
    /// where the motion is indeterminate.
    ChangePoint,
    /// `s + l > p + q`: no link turns fully relative to another (triple rocker).
    NonGrashof,
}

impl std::fmt::Display for Grashof {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let name = match self {
            Grashof::CrankRocker => "crank-rocker",
            Grashof::RockerCrank => "rocker-crank",
            Grashof::DoubleCrank => "double-crank",
            Grashof::DoubleRocker => "double-rocker",
            Grashof::ChangePoint => "change-point",
            Grashof::NonGrashof => "non-Grashof (triple rocker)",
        };
        f.write_str(name)
    }
}

/// Assembly branch of the linkage at a given crank angle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Circuit {
    /// C on the left of the directed line B → D.
    #[default]
    Open,
    /// C on the right of B → D (mirror image of the open circuit about BD).
    Crossed,
}

/// Link angles at one crank angle, radians in (−π, π], measured from the +x axis (A → D).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Position {
    /// Coupler angle θ₃ of B → C.
    pub coupler_angle: f64,
    /// Rocker angle θ₄ of D → C.
    pub rocker_angle: f64,
}

/// Angular velocities of coupler and rocker, rad/s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AngularVelocities {
    /// ω₃ = dθ₃/dt.
    pub coupler: f64,
    /// ω₄ = dθ₄/dt.
    pub rocker: f64,
}

/// Angular accelerations of coupler and rocker, rad/s².
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AngularAccelerations {
    /// α₃ = dω₃/dt.
    pub coupler: f64,
    /// α₄ = dω₄/dt.
    pub rocker: f64,
}

/// Complete kinematic state at one crank angle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct KinematicState {
    /// Crank angle θ₂ in rad.
    pub crank_angle: f64,
    /// θ₃, θ₄ in rad.
    pub position: Position,
    /// ω₃, ω₄ in rad/s.
    pub velocity: AngularVelocities,
    /// α₃, α₄ in rad/s².
    pub acceleration: AngularAccelerations,
    /// Transmission angle μ in rad, in [0, π].
    pub transmission_angle: f64,
}

/// Admissible band for the transmission angle, radians. The usual design rule keeps μ within
/// 45°–135° so that the coupler force has a useful component normal to the rocker.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TransmissionBand {
    /// Lowest admissible μ in rad (default 45°).
    pub min_rad: f64,
    /// Highest admissible μ in rad (default 135°).
    pub max_rad: f64,
}

impl Default for TransmissionBand {
    fn default() -> Self {
        Self {
            min_rad: 45f64.to_radians(),
            max_rad: 135f64.to_radians(),
        }
    }
}

/// Extremes of the transmission angle over a full crank turn.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TransmissionExtremes {
    /// Minimum μ in rad.
    pub min: f64,
    /// Crank angle (rad) of the minimum: 0, crank along AD towards D.
    pub min_crank_angle: f64,
    /// Maximum μ in rad.
    pub max: f64,
    /// Crank angle (rad) of the maximum: π, crank pointing away from D.
    pub max_crank_angle: f64,
}

impl TransmissionExtremes {
    /// True when both extremes lie inside the band.
    pub fn is_within(&self, band: &TransmissionBand) -> bool {
        self.min >= band.min_rad && self.max <= band.max_rad
    }

    /// Worst-case transmission quality `min(μ_min, π − μ_max)` in rad: the smallest angle
    /// between the coupler and the rocker's normal complement; larger is better.
    pub fn quality(&self) -> f64 {
        self.min.min(PI - self.max)
    }
}

/// Limit (dead-centre) positions of the rocker of a crank-rocker, open circuit.
///
/// At the *extended* dead centre the crank and the coupler are collinear with B between A and C
/// (`AC = b + a`); at the *folded* one they overlap (`AC = b − a`). The rocker velocity is zero
/// at both.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LimitPositions {
    /// Crank angle θ₂ (rad, in [0, 2π)) at the extended dead centre.
    pub extended_crank_angle: f64,
    /// Crank angle θ₂ (rad, in [0, 2π)) at the folded dead centre.
    pub folded_crank_angle: f64,
    /// Rocker angle θ₄ (rad) at the extended dead centre (the smaller θ₄ of the swing).
    pub extended_rocker_angle: f64,
    /// Rocker angle θ₄ (rad) at the folded dead centre (the larger θ₄ of the swing).
    pub folded_rocker_angle: f64,
    /// Crank angle between the limit positions θ (rad, signed): the angle between the lines
    /// A C_extended and A C_folded. With the crank turning counter-clockwise the stroke from the
    /// extended to the folded dead centre takes a crank rotation π + θ, the return π − θ.
    pub limit_crank_angle: f64,
    /// Rocker swing ψ (rad): the flapping amplitude, peak to peak.
    pub rocker_swing: f64,
    /// Time ratio K = (π + θ)/(π − θ).
    pub time_ratio: f64,
}

/// Crank angle between the limit positions θ = π (K − 1)/(K + 1), radians, from the time ratio K.
pub fn limit_crank_angle_from_time_ratio(time_ratio: f64) -> Result<f64, MechanismError> {
    if !(time_ratio.is_finite() && time_ratio > 0.0) {
        return Err(MechanismError::InvalidParameter {
            name: "time ratio K",
            value: time_ratio,
            expected: "positive and finite",
        });
    }
    Ok(PI * (time_ratio - 1.0) / (time_ratio + 1.0))
}

/// Time ratio K = (π + θ)/(π − θ) from the crank angle θ (rad) between the limit positions.
pub fn time_ratio_from_limit_crank_angle(limit_crank_angle: f64) -> Result<f64, MechanismError> {
    if !(limit_crank_angle.is_finite() && limit_crank_angle.abs() < PI) {
        return Err(MechanismError::InvalidParameter {
            name: "crank angle between the limit positions",
            value: limit_crank_angle,
            expected: "finite and in (-pi, pi) rad",
        });
    }
    Ok((PI + limit_crank_angle) / (PI - limit_crank_angle))
}

/// Wrap an angle into (−π, π].
fn wrap_pi(angle: f64) -> f64 {
    angle.sin().atan2(angle.cos())
}

/// Wrap an angle into [0, 2π).
fn wrap_tau(angle: f64) -> f64 {
    let w = angle.rem_euclid(TAU);
    if w >= TAU {
        0.0
    } else {
        w
    }
}

/// Cosine from the law of cosines, clamped to [−1, 1] to absorb round-off at toggles.
fn law_of_cosines(adjacent1: f64, adjacent2: f64, opposite: f64) -> f64 {
    ((adjacent1 * adjacent1 + adjacent2 * adjacent2 - opposite * opposite)
        / (2.0 * adjacent1 * adjacent2))
        .clamp(-1.0, 1.0)
}

impl FourBar {
    /// A validated linkage; every length must be positive and finite (metres).
    pub fn new(crank: f64, coupler: f64, rocker: f64, ground: f64) -> Result<Self, MechanismError> {
        let linkage = Self {
            crank,
            coupler,
            rocker,
            ground,
        };
        linkage.validate()?;
        Ok(linkage)
    }

    /// Check that every length is positive and finite, naming the first bad link.
    pub fn validate(&self) -> Result<(), MechanismError> {
        for (link, value) in [
            (Link::Crank, self.crank),
            (Link::Coupler, self.coupler),
            (Link::Rocker, self.rocker),
            (Link::Ground, self.ground),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(MechanismError::InvalidLength { link, value });
            }
        }
        Ok(())
    }

    /// Grashof class (see [`Grashof`]). Ties `s + l = p + q` within a relative 1e-9 count as a
    /// change point. With `s + l < p + q` the shortest link is necessarily unique.
    pub fn grashof(&self) -> Grashof {
        let lengths = [self.crank, self.coupler, self.rocker, self.ground];
        let total: f64 = lengths.iter().sum();
        let shortest = lengths.iter().copied().fold(f64::INFINITY, f64::min);
        let longest = lengths.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        // p + q is what remains after removing s and l.
        let s_plus_l = shortest + longest;
        let p_plus_q = total - s_plus_l;
        let margin = p_plus_q - s_plus_l;
        if margin.abs() <= GRASHOF_TOLERANCE * total {
            return Grashof::ChangePoint;
        }
        if margin < 0.0 {
            return Grashof::NonGrashof;
        }
        if self.crank == shortest {
            Grashof::CrankRocker
        } else if self.ground == shortest {
            Grashof::DoubleCrank
        } else if self.rocker == shortest {
            Grashof::RockerCrank
        } else {
            Grashof::DoubleRocker
        }
    }

    /// Error unless the linkage is a Grashof crank-rocker.
    pub fn require_crank_rocker(&self) -> Result<(), MechanismError> {
        self.validate()?;
        match self.grashof() {
            Grashof::CrankRocker => Ok(()),
            class => Err(MechanismError::NotCrankRocker { class }),
        }
    }

    /// Diagonal BD length `e` at crank angle θ₂: e² = a² + d² − 2 a d cos θ₂.
    pub fn diagonal(&self, crank_angle: f64) -> f64 {
        let (a, d) = (self.crank, self.ground);
        (a * a + d * d - 2.0 * a * d * crank_angle.cos())
            .max(0.0)
            .sqrt()
    }

    fn check_assembly(&self, crank_angle: f64) -> Result<f64, MechanismError> {
        self.validate()?;
        if !crank_angle.is_finite() {
            return Err(MechanismError::InvalidParameter {
                name: "crank angle",
                value: crank_angle,
                expected: "finite (rad)",
            });
        }
        let e = self.diagonal(crank_angle);
        let (b, c) = (self.coupler, self.rocker);
        let scale = b + c;
        if e > (b + c) + ASSEMBLY_TOLERANCE * scale
            || e < (b - c).abs() - ASSEMBLY_TOLERANCE * scale
            || e <= 0.0
        {
            return Err(MechanismError::CannotAssemble {
                crank_angle_deg: crank_angle.to_degrees(),
                diagonal: e,
                coupler: b,
                rocker: c,
            });
        }
        Ok(e)
    }

    /// Position analysis: θ₃ and θ₄ at crank angle θ₂ (rad) on the given circuit.
    ///
    /// With B = a(cos θ₂, sin θ₂) and φ the direction of B → D, the rocker is at
    /// θ₄ = φ + π ∓ δ with cos δ = (c² + e² − b²)/(2ce) and the coupler at θ₃ = φ ± β with
    /// cos β = (b² + e² − c²)/(2be) (upper signs: open circuit). Errors when
    /// `e ∉ [|b − c|, b + c]`, i.e. the links cannot be assembled at this crank angle.
    pub fn position(&self, crank_angle: f64, circuit: Circuit) -> Result<Position, MechanismError> {
        let e = self.check_assembly(crank_angle)?;
        let (a, b, c, d) = (self.crank, self.coupler, self.rocker, self.ground);
        let phi = (-a * crank_angle.sin()).atan2(d - a * crank_angle.cos());
        let beta = law_of_cosines(b, e, c).acos();
        let delta = law_of_cosines(c, e, b).acos();
        let sign = match circuit {
            Circuit::Open => 1.0,
            Circuit::Crossed => -1.0,
        };
        Ok(Position {
            coupler_angle: wrap_pi(phi + sign * beta),
            rocker_angle: wrap_pi(phi + PI - sign * delta),
        })
    }

    /// Solve `[b sinθ₃, −c sinθ₄; b cosθ₃, −c cosθ₄] [x₃; x₄] = [r₁; r₂]`, the matrix shared by
    /// the velocity and acceleration equations (determinant `b c sin(θ₄ − θ₃)`).
    fn solve_loop_derivative(
        &self,
        crank_angle: f64,
        position: &Position,
        r1: f64,
        r2: f64,
    ) -> Result<(f64, f64), MechanismError> {
        let (b, c) = (self.coupler, self.rocker);
        let (t3, t4) = (position.coupler_angle, position.rocker_angle);
        let sin_mu = (t4 - t3).sin();
        if sin_mu.abs() < TOGGLE_TOLERANCE {
            return Err(MechanismError::Toggle {
                crank_angle_deg: crank_angle.to_degrees(),
            });
        }
        let x3 = (t4.sin() * r2 - t4.cos() * r1) / (b * sin_mu);
        let x4 = (t3.sin() * r2 - t3.cos() * r1) / (c * sin_mu);
        Ok((x3, x4))
    }

    /// Velocity analysis: ω₃ = a ω₂ sin(θ₂ − θ₄)/(b sin(θ₄ − θ₃)),
    /// ω₄ = a ω₂ sin(θ₂ − θ₃)/(c sin(θ₄ − θ₃)) for crank speed ω₂ (rad/s).
    pub fn velocities(
        &self,
        crank_angle: f64,
        position: &Position,
        crank_speed: f64,
    ) -> Result<AngularVelocities, MechanismError> {
        let a = self.crank;
        // First derivative of the loop equation: x = (ω₃, ω₄).
        let r1 = -a * crank_speed * crank_angle.sin();
        let r2 = -a * crank_speed * crank_angle.cos();
        let (coupler, rocker) = self.solve_loop_derivative(crank_angle, position, r1, r2)?;
        Ok(AngularVelocities { coupler, rocker })
    }

    /// Acceleration analysis for crank speed ω₂ (rad/s) and crank acceleration α₂ (rad/s²),
    /// from the second derivative of the loop equation (Norton, *Design of Machinery*, §7.2).
    pub fn accelerations(
        &self,
        crank_angle: f64,
        position: &Position,
        crank_speed: f64,
        crank_acceleration: f64,
        velocity: &AngularVelocities,
    ) -> Result<AngularAccelerations, MechanismError> {
        let (a, b, c) = (self.crank, self.coupler, self.rocker);
        let (t2, t3, t4) = (crank_angle, position.coupler_angle, position.rocker_angle);
        let (w2, w3, w4) = (crank_speed, velocity.coupler, velocity.rocker);
        let r1 =
            -a * crank_acceleration * t2.sin() - a * w2 * w2 * t2.cos() - b * w3 * w3 * t3.cos()
                + c * w4 * w4 * t4.cos();
        let r2 =
            -a * crank_acceleration * t2.cos() + a * w2 * w2 * t2.sin() + b * w3 * w3 * t3.sin()
                - c * w4 * w4 * t4.sin();
        let (coupler, rocker) = self.solve_loop_derivative(crank_angle, position, r1, r2)?;
        Ok(AngularAccelerations { coupler, rocker })
    }

    /// Position, velocity, acceleration and transmission angle at one crank angle.
    pub fn kinematics(
        &self,
        crank_angle: f64,
        crank_speed: f64,
        crank_acceleration: f64,
        circuit: Circuit,
    ) -> Result<KinematicState, MechanismError> {
        for (name, value) in [
            ("crank speed", crank_speed),
            ("crank angular acceleration", crank_acceleration),
        ] {
            if !value.is_finite() {
                return Err(MechanismError::InvalidParameter {
                    name,
                    value,
                    expected: "finite",
                });
            }
        }
        let position = self.position(crank_angle, circuit)?;
        let velocity = self.velocities(crank_angle, &position, crank_speed)?;
        let acceleration = self.accelerations(
            crank_angle,
            &position,
            crank_speed,
            crank_acceleration,
            &velocity,
        )?;
        let transmission_angle = self.transmission_angle(crank_angle)?;
        Ok(KinematicState {
            crank_angle,
            position,
            velocity,
            acceleration,
            transmission_angle,
        })
    }

    /// Transmission angle μ ∈ [0, π] between coupler and rocker (the interior angle at C):
    /// cos μ = (b² + c² − a² − d² + 2 a d cos θ₂)/(2 b c). It is the same on both circuits.
    pub fn transmission_angle(&self, crank_angle: f64) -> Result<f64, MechanismError> {
        let e = self.check_assembly(crank_angle)?;
        Ok(law_of_cosines(self.coupler, self.rocker, e).acos())
    }

    /// True when the crank can turn a full revolution: the diagonal range [|d − a|, d + a]
    /// lies inside the assembly range [|b − c|, b + c].
    pub fn crank_fully_rotates(&self) -> bool {
        let (a, b, c, d) = (self.crank, self.coupler, self.rocker, self.ground);
        let tol = ASSEMBLY_TOLERANCE * (b + c);
        d + a <= b + c + tol && (d - a).abs() >= (b - c).abs() - tol
    }

    /// Transmission angle extremes over a full crank turn. Since cos μ grows with cos θ₂,
    /// μ_min is at θ₂ = 0 and μ_max at θ₂ = π. Errors if the crank cannot turn fully.
    pub fn transmission_angle_extremes(&self) -> Result<TransmissionExtremes, MechanismError> {
        self.validate()?;
        if !self.crank_fully_rotates() {
            return Err(MechanismError::CrankCannotRotate {
                class: self.grashof(),
            });
        }
        Ok(TransmissionExtremes {
            min: self.transmission_angle(0.0)?,
            min_crank_angle: 0.0,
            max: self.transmission_angle(PI)?,
            max_crank_angle: PI,
        })
    }

    /// Limit positions of the rocker, open circuit (crossed: mirror θ₂ → −θ₂, θ₄ → −θ₄).
    ///
    /// With `r₂ = b + a` (extended) and `r₁ = b − a` (folded), the triangles A D C give the
    /// crank-line angles `t = acos((d² + r² − c²)/(2 d r))` and the rocker angles at D
    /// `g = acos((d² + c² − r²)/(2 d c))`; then θ = t₁ − t₂, ψ = g₂ − g₁, θ₄ = π − g.
    /// Errors unless the linkage is a crank-rocker.
    pub fn limit_positions(&self) -> Result<LimitPositions, MechanismError> {
        self.require_crank_rocker()?;
        let (a, b, c, d) = (self.crank, self.coupler, self.rocker, self.ground);
        let r_ext = b + a;
        let r_fold = b - a;
        let t_ext = law_of_cosines(d, r_ext, c).acos();
        let t_fold = law_of_cosines(d, r_fold, c).acos();
        let g_ext = law_of_cosines(d, c, r_ext).acos();
        let g_fold = law_of_cosines(d, c, r_fold).acos();
        let limit_crank_angle = t_fold - t_ext;
        Ok(LimitPositions {
            extended_crank_angle: wrap_tau(t_ext),
            folded_crank_angle: wrap_tau(t_fold + PI),
            extended_rocker_angle: PI - g_ext,
            folded_rocker_angle: PI - g_fold,
            limit_crank_angle,
            rocker_swing: g_ext - g_fold,
            time_ratio: time_ratio_from_limit_crank_angle(limit_crank_angle)?,
        })
    }

    /// Kinematics sampled over one crank turn at flapping frequency `flapping_frequency_hz`
    /// (constant crank speed ω₂ = 2π f, one crank turn per wing beat, α₂ = 0), open circuit,
    /// at `samples` equally spaced crank angles θ₂ = 2π k / N, k = 0 … N − 1.
    ///
    /// Equal spacing in θ₂ is equal spacing in time, so the statistics are time averages.
    /// Errors unless the crank turns fully without a change point (crank-rocker or
    /// double-crank), for a non-positive frequency, or for fewer than 4 samples.
    pub fn cycle_analysis(
        &self,
        flapping_frequency_hz: f64,
        samples: usize,
    ) -> Result<CycleAnalysis, MechanismError> {
        self.validate()?;
        if !(flapping_frequency_hz.is_finite() && flapping_frequency_hz > 0.0) {
            return Err(MechanismError::InvalidParameter {
                name: "flapping frequency (Hz)",
                value: flapping_frequency_hz,
                expected: "positive and finite",
            });
        }
        if samples < 4 {
            return Err(MechanismError::InvalidParameter {
                name: "number of cycle samples",
                value: samples as f64,
                expected: "at least 4",
            });
        }
        let class = self.grashof();
        if !matches!(class, Grashof::CrankRocker | Grashof::DoubleCrank)
            || !self.crank_fully_rotates()
        {
            return Err(MechanismError::CrankCannotRotate { class });
        }
        let crank_speed = TAU * flapping_frequency_hz;
        let mut out = CycleAnalysis {
            flapping_frequency_hz,
            crank_speed_rad_s: crank_speed,
            samples,
            crank_angle_rad: Vec::with_capacity(samples),
            coupler_angle_rad: Vec::with_capacity(samples),
            rocker_angle_rad: Vec::with_capacity(samples),
            rocker_angular_velocity_rad_s: Vec::with_capacity(samples),
            rocker_angular_acceleration_rad_s2: Vec::with_capacity(samples),
            transmission_angle_rad: Vec::with_capacity(samples),
            rocker_angle_min_rad: f64::INFINITY,
            rocker_angle_max_rad: f64::NEG_INFINITY,
            rocker_angular_velocity_min_rad_s: f64::INFINITY,
            rocker_angular_velocity_max_rad_s: f64::NEG_INFINITY,
            rocker_angular_velocity_mean_rad_s: 0.0,
            rocker_angular_velocity_std_rad_s: 0.0,
            rocker_angular_acceleration_max_abs_rad_s2: 0.0,
            transmission_angle_min_rad: f64::INFINITY,
            transmission_angle_max_rad: f64::NEG_INFINITY,
            limits: None,
        };
        for k in 0..samples {
            let t2 = TAU * k as f64 / samples as f64;
            let state = self.kinematics(t2, crank_speed, 0.0, Circuit::Open)?;
            out.crank_angle_rad.push(t2);
            out.coupler_angle_rad.push(state.position.coupler_angle);
            out.rocker_angle_rad.push(state.position.rocker_angle);
            out.rocker_angular_velocity_rad_s
                .push(state.velocity.rocker);
            out.rocker_angular_acceleration_rad_s2
                .push(state.acceleration.rocker);
            out.transmission_angle_rad.push(state.transmission_angle);
        }
        let n = samples as f64;
        let w = &out.rocker_angular_velocity_rad_s;
        let mean = w.iter().sum::<f64>() / n;
        // Population standard deviation: the time-RMS of the fluctuation about the mean.
        let var = w.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n;
        out.rocker_angular_velocity_mean_rad_s = mean;
        out.rocker_angular_velocity_std_rad_s = var.sqrt();
        for &x in w {
            out.rocker_angular_velocity_min_rad_s = out.rocker_angular_velocity_min_rad_s.min(x);
            out.rocker_angular_velocity_max_rad_s = out.rocker_angular_velocity_max_rad_s.max(x);
        }
        out.rocker_angular_acceleration_max_abs_rad_s2 = out
            .rocker_angular_acceleration_rad_s2
            .iter()
            .fold(0.0, |m: f64, x| m.max(x.abs()));
        let extremes = self.transmission_angle_extremes()?;
        out.transmission_angle_min_rad = extremes.min;
        out.transmission_angle_max_rad = extremes.max;
        if class == Grashof::CrankRocker {
            // Exact rocker extremes from the dead centres rather than the sampled maximum.
            let limits = self.limit_positions()?;
            out.rocker_angle_min_rad = limits.extended_rocker_angle;
            out.rocker_angle_max_rad = limits.folded_rocker_angle;
            out.limits = Some(limits);
        } else {
            for &x in &out.rocker_angle_rad {
                out.rocker_angle_min_rad = out.rocker_angle_min_rad.min(x);
                out.rocker_angle_max_rad = out.rocker_angle_max_rad.max(x);
            }
        }
        Ok(out)
    }
}

/// Kinematics over one crank turn at constant crank speed (open circuit), SI units.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CycleAnalysis {
    /// Flapping frequency f in Hz (one crank turn per wing beat).
    pub flapping_frequency_hz: f64,
    /// Crank speed ω₂ = 2π f in rad/s.
    pub crank_speed_rad_s: f64,
    /// Number N of crank angles sampled.
    pub samples: usize,
    /// θ₂ samples, 2π k / N.
    pub crank_angle_rad: Vec<f64>,
    /// θ₃(θ₂).
    pub coupler_angle_rad: Vec<f64>,
    /// θ₄(θ₂).
    pub rocker_angle_rad: Vec<f64>,
    /// ω₄(θ₂).
    pub rocker_angular_velocity_rad_s: Vec<f64>,
    /// α₄(θ₂) (α₂ = 0).
    pub rocker_angular_acceleration_rad_s2: Vec<f64>,
    /// μ(θ₂).
    pub transmission_angle_rad: Vec<f64>,
    /// Smallest θ₄ over the turn (exact dead centre for a crank-rocker).
    pub rocker_angle_min_rad: f64,
    /// Largest θ₄ over the turn (exact dead centre for a crank-rocker).
    pub rocker_angle_max_rad: f64,
    /// Smallest sampled ω₄.
    pub rocker_angular_velocity_min_rad_s: f64,
    /// Largest sampled ω₄.
    pub rocker_angular_velocity_max_rad_s: f64,
    /// Mean of the sampled ω₄ (≈ 0 for a rocker: the motion is periodic).
    pub rocker_angular_velocity_mean_rad_s: f64,
    /// Population standard deviation of the sampled ω₄ (time RMS about the mean).
    pub rocker_angular_velocity_std_rad_s: f64,
    /// Largest sampled |α₄|.
    pub rocker_angular_acceleration_max_abs_rad_s2: f64,
    /// μ_min (exact, at θ₂ = 0).
    pub transmission_angle_min_rad: f64,
    /// μ_max (exact, at θ₂ = π).
    pub transmission_angle_max_rad: f64,
    /// Limit positions (crank-rocker only).
    pub limits: Option<LimitPositions>,
}
