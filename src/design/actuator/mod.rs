//! The flapping-wing actuator: a crank-rocker four-bar with a compliant rocker and a wing,
//! described by its dimensions and turned into an ordinary frame-and-shell [`Design`].
//!
//! Geometry (see [`crate::mechanism`] for the link names): the fuselage axis is global x, the
//! four-bar moves in the global y–z plane with every joint axis along x. Mechanism coordinates
//! (X, Y) map to global (0, X, Y): crank pivot A at the origin, rocker pivot D at (0, d, 0). The
//! structure is meshed at one crank angle θ₂ (`crank_angle_deg`, default 0°).
//!
//! - Links are beams with their section's height along x (the joint axis) and width in the
//!   mechanism plane, so in-plane bending uses `iz`. Revolute joints (about x) tie crank–ground
//!   at A, crank–coupler at B, coupler–rocker at C.
//! - The wing's leading-edge spar continues the rocker beyond D (direction D − C); the membrane
//!   is a planar trapezoid with the root chord at D and the tip chord at the spar tip, chords
//!   pointing aft (−x). Spar and membrane share their leading-edge nodes.
//! - The compliant segment is Howell's fixed–pinned segment (length L): clamped to the fuselage
//!   (1 − γ)L behind D along the rocker line, its characteristic pivot at D, its free end pinned
//!   to the rocker γL from D — at C itself when γL = c, the coupler's pin pinning the segment
//!   too — so it loads the rocker by a force only, the end load its constants γ and K_Θ are
//!   fitted to. The rocker with the wing turns about D, which is where the wing's inertia is
//!   reacted (with the four-bar at C). Two representations:
//!   - `"prbm"` (default): Howell's pseudo-rigid-body model — a revolute joint at D plus a
//!     torsional spring `k = γ K_Θ E I / L` about x;
//!   - `"beam"`: the same revolute joint at D without the spring, and the segment as a real
//!     beam (`elements` elements), offset along x by the rocker section's height (a flexure
//!     beside the rocker hub, sharing no node with it), clamped at its fixed end and pinned at
//!     its free end (a revolute joint about x) to an eye rigidly linked to the rocker's node at
//!     the junction. The rocker is meshed with nodes at D, at the junction and at C. The two
//!     representations differ only in the segment's stiffness (3γ²EI/L for the beam in small
//!     deflection vs γ K_Θ EI/L: 3.8 % with the defaults) and mass, so they agree to 2 % in
//!     frequency with a free drive and to 1e-4 with the shipped drive stiffness.
//!
//!   A third choice, an ideal pin at D (`"pin"`), drops the compliance altogether. Without a
//!   `compliant_segment` section the rocker is pinned at D exactly so (a bench-top linkage):
//!   no spring, no flexure, no compliant joint; the mechanism report's PRBM quantities are
//!   zero (`compliant_segment: false`), and nothing reports a segment energy share or stress.
//!   Not modelled: a rocker hung on the flexure alone, without the pivot at D. Such a wing
//!   rides on the thin strip: fixed to the strip at D it turns by the strip's slope there,
//!   0.35 Θ for an end-force-loaded cantilever (w′((1 − γ)L)/(Θ) = 3γξ(2 − ξ)/2, ξ = 1 − γ),
//!   so it would flap 18° instead of ψ = 50°, and its lowest mode falls to 3.4 Hz on the
//!   shipped baseline (below the 4.5 Hz flapping frequency), the strip's bending its only
//!   stiffness; a rigid rocker fixed to the strip's tip at C swings about C at 1.9 Hz.
//! - The wing may be absent (the rocker alone, its load given as `payloads`): no spar, membrane
//!   or battens; shapes are scaled at the rocker's far end C instead of the wing tip, and the
//!   flapping-cycle output angle is the rocker's own angle at D. `aerodynamics` then is an
//!   error (it loads the wing).
//! - The drive holds the crank about A: a torsional spring of the gear train's stiffness, or
//!   locked (crank clamped), or free. With a free drive the linkage's motion is resisted only
//!   by the compliant segment: the linkage swings on its kinematic degree of freedom at about
//!   √(k/J), straining nothing but the segment, and that mode is reported as
//!   `"kind": "mechanism"` (see [`crate::modal`]); with `"pin"` it has no stiffness at all and
//!   is a zero-frequency `"rigid"` mode. A drive stiffness or a locked crank removes it.
//! - Every feature carries a part name ([`part`]), so each mode reports where its strain
//!   energy sits (links, compliant segment, drive, wing).
//!   Gear mass and rotary inertia sit on the crank at A; a motor's rotor inertia J is reflected
//!   to the crank as N²J for a gear ratio N.
//!
//! Assumptions: linear modal analysis about the meshed configuration — no stress stiffening
//! from the flexure's pre-deflection, no aerodynamic mass or damping; the wing membrane is an
//! untensioned shell.

mod expand;
mod payloads;
mod segment;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

pub use payloads::{Payload, PayloadLink, MAX_PAYLOADS};
pub(crate) use segment::default_segment_elements;
pub use segment::{
    CompliantSegment, SegmentGeometry, SegmentModel, JUNCTION_AT_C_TOLERANCE,
    MIN_SEGMENT_SLENDERNESS,
};

/// Part names of the features an actuator expands into.
pub mod part {
    pub const CRANK: &str = "crank";
    pub const COUPLER: &str = "coupler";
    pub const ROCKER: &str = "rocker";
    /// The PRBM spring, or the flexure beam with the `"beam"` model.
    pub const COMPLIANT_SEGMENT: &str = "compliant segment";
    /// The gear train's torsional spring at A.
    pub const DRIVE: &str = "drive";
    pub const WING_SPAR: &str = "wing spar";
    pub const BATTENS: &str = "battens";
    pub const WING_MEMBRANE: &str = "wing membrane";
}
use super::Design;
use crate::mechanism::{FourBar, MechanismError, MechanismReport};

/// The actuator section of a design file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ActuatorSpec {
    /// Crank AB length a, m.
    pub crank: f64,
    /// Coupler BC length b, m.
    pub coupler: f64,
    /// Rocker CD length c, m.
    pub rocker: f64,
    /// Ground AD length d, m.
    pub ground: f64,
    /// Crank angle θ₂ at which the structure is meshed and analysed, degrees (default 0).
    #[serde(default)]
    pub crank_angle_deg: f64,
    /// Flapping frequency, Hz (default 4.5): the crank turns once per wing beat.
    #[serde(default = "default_flapping_frequency")]
    pub flapping_frequency_hz: f64,
    /// Rocker angle at which the compliant segment is unstressed, degrees; default the middle of
    /// the rocker swing.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unstressed_rocker_angle_deg: Option<f64>,
    /// Sections, materials and element counts of the three moving links.
    pub links: ActuatorLinks,
    /// The flexible segment at the rocker's D end; absent: a plain pin at D (the rocker hinged
    /// to the fuselage by a revolute joint, no spring, no flexure — the `"pin"` model).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub compliant_segment: Option<CompliantSegment>,
    /// The wing; absent: the rocker alone (a bench-top linkage, its load given as `payloads`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wing: Option<Wing>,
    /// The gear train holding the crank.
    #[serde(default)]
    pub drive: Drive,
    /// Quasi-steady aerodynamic load on the wing for the flapping-cycle analysis (absent: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub aerodynamics: Option<Aerodynamics>,
    /// Point masses carried by the links (bench-top payloads, sensors, counterweights).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub payloads: Vec<Payload>,
}

/// The wing's quasi-steady blade-element normal-force model ([`crate::dynamics::aerodynamics`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Aerodynamics {
    /// Air density ρ, kg/m³ (default 1.225, sea level).
    #[serde(default = "default_air_density")]
    pub air_density: f64,
    /// Normal-force coefficient at 90° angle of attack, C_N,max (default 3.4: revolving plates,
    /// Dickinson, Lehmann & Sane 1999); C_N(α) = C_N,max sin α.
    #[serde(default = "default_normal_force_coefficient")]
    pub normal_force_coefficient: f64,
    /// Forward flight speed along the fuselage axis, m/s (default 0, hovering).
    #[serde(default)]
    pub forward_speed: f64,
}

fn default_air_density() -> f64 {
    1.225
}

fn default_normal_force_coefficient() -> f64 {
    3.4
}

fn default_flapping_frequency() -> f64 {
    4.5
}

/// Section, material and mesh of one link.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LinkSpec {
    /// Name of a section in `sections`.
    pub section: String,
    /// Name of a material in `materials`.
    pub material: String,
    /// Beam elements along the link (default 4).
    #[serde(default = "default_link_elements")]
    pub elements: usize,
}

fn default_link_elements() -> usize {
    4
}

/// The three moving links.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ActuatorLinks {
    pub crank: LinkSpec,
    pub coupler: LinkSpec,
    pub rocker: LinkSpec,
}

/// The wing: a trapezoidal membrane on a leading-edge spar.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Wing {
    /// Semi-span along the spar from D, m.
    pub semi_span: f64,
    /// Root chord at D, m.
    pub root_chord: f64,
    /// Tip chord, m.
    pub tip_chord: f64,
    /// Membrane thickness, m.
    pub thickness: f64,
    /// Membrane material.
    pub material: String,
    /// Leading-edge spar section.
    pub spar_section: String,
    /// Leading-edge spar material.
    pub spar_material: String,
    /// Divisions `[spanwise, chordwise]` (default `[12, 4]`).
    #[serde(default = "default_wing_elements")]
    pub elements: [usize; 2],
    /// Optional chordwise battens (beams from leading to trailing edge) at the root and at
    /// `count` equally spaced stations out to the tip; `count` must divide the spanwise
    /// divisions so each batten lies on a line of shell nodes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub battens: Option<Battens>,
    /// A Gmsh mesh of the wing ([`super::mesh_files`]) drawn in the wing frame — x spanwise
    /// outward (along D − C) from D, y chordwise aft (−x global), z = x × y, origin at D —
    /// that replaces the generated membrane, spar and battens; the trapezoid above stays the
    /// nominal planform of the plausibility checks. The mesh attaches to the rocker at D
    /// through a node at its origin ([`super::mesh_files::place_in_wing_frame`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mesh: Option<super::mesh_files::MeshFile>,
}

/// Chordwise wing battens.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Battens {
    /// Battens outboard of the root batten (the last one at the tip).
    pub count: usize,
    /// Section name.
    pub section: String,
    /// Material name.
    pub material: String,
}

fn default_wing_elements() -> [usize; 2] {
    [12, 4]
}

/// How the gear train holds the crank.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(deny_unknown_fields)]
pub struct Drive {
    /// Torsional stiffness of the gear train at the crank, N·m/rad; or "locked"; or "free".
    #[serde(default)]
    pub stiffness: DriveStiffness,
    /// Gear mass on the crank axis, kg.
    #[serde(default)]
    pub gear_mass: f64,
    /// Gear rotary inertia about the crank axis, kg·m².
    #[serde(default)]
    pub gear_inertia: f64,
    /// Motor rotor inertia, kg·m² (reflected to the crank as N² J).
    #[serde(default)]
    pub motor_rotor_inertia: f64,
    /// Gear ratio N = motor speed / crank speed (default 1).
    #[serde(default = "one")]
    pub gear_ratio: f64,
    /// Rotational viscous damping of the drive at the crank, N·m·s/rad (a damper on the
    /// crank's revolute joint; needs a drive that turns).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<f64>,
    /// Sense of the crank's rotation in the flapping cycle: +1 (default, counter-clockwise
    /// about the joint axis +x) or −1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub direction: Option<i32>,
}

impl Drive {
    /// The crank's sense of rotation, ±1.
    pub fn direction_sign(&self) -> f64 {
        match self.direction {
            Some(d) if d < 0 => -1.0,
            _ => 1.0,
        }
    }
}

fn one() -> f64 {
    1.0
}

/// Drive stiffness: a number (N·m/rad) or a keyword.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(untagged)]
pub enum DriveStiffness {
    /// Torsional spring, N·m/rad.
    Torsional(f64),
    /// "locked" (rigid gear train) or "free" (no drive: a mechanism mode).
    Keyword(DriveKeyword),
    #[default]
    #[serde(skip)]
    DefaultLocked,
}

/// Keyword drive conditions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum DriveKeyword {
    Locked,
    Free,
}

/// Named points of the generated design, for reports and tests.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorPoints {
    pub ground_a: usize,
    pub crank_a: usize,
    pub crank_b: usize,
    pub coupler_b: usize,
    pub coupler_c: usize,
    pub rocker_c: usize,
    pub rocker_d: usize,
    /// The wing spar's tip (leading edge); `None` without a wing.
    pub wing_tip: Option<usize>,
}

/// The actuator turned into a plain design, with its mechanism report.
#[derive(Debug, Clone)]
pub struct ExpandedActuator {
    pub design: Design,
    pub mechanism: MechanismReport,
    pub linkage: FourBar,
    pub points: ActuatorPoints,
    /// Warnings about the actuator's geometry (each starts with the key it concerns); the
    /// modal analysis carries them into its report.
    pub warnings: Vec<String>,
}

impl ActuatorSpec {
    /// The aerodynamic model of the wing, if enabled (and there is a wing: expansion refuses
    /// `aerodynamics` without one).
    pub fn aerodynamics_model(&self) -> Option<crate::dynamics::aerodynamics::WingAerodynamics> {
        let a = self.aerodynamics.as_ref()?;
        let w = self.wing.as_ref()?;
        Some(crate::dynamics::aerodynamics::WingAerodynamics {
            air_density: a.air_density,
            normal_force_coefficient: a.normal_force_coefficient,
            forward_speed: a.forward_speed,
            semi_span: w.semi_span,
            root_chord: w.root_chord,
            tip_chord: w.tip_chord,
        })
    }

    /// The compliant segment at D, if the actuator has one.
    pub fn compliant_segment_spec(&self) -> Option<&CompliantSegment> {
        self.compliant_segment.as_ref()
    }

    /// How the FE model represents the rocker's joint at D: the segment's `model`, or
    /// `"pin"` without a compliant segment.
    pub fn segment_model(&self) -> SegmentModel {
        self.compliant_segment
            .as_ref()
            .map_or(SegmentModel::Pin, |s| s.model)
    }

    /// The four-bar of the actuator.
    pub fn linkage(&self) -> Result<FourBar, MechanismError> {
        FourBar::new(self.crank, self.coupler, self.rocker, self.ground)
    }
}
