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

use nalgebra::Vector3;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::{BeamLine, Design, Dof, Joint, NodeSelector, PointMass, ShellPatch, Spring, Support};
use crate::error::Error;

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
use crate::mechanism::{
    Circuit, FourBar, MechanismError, MechanismOptions, MechanismReport, PrbmSegment,
};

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

/// The link a payload rides on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum PayloadLink {
    Crank,
    Coupler,
    Rocker,
}

/// A point mass on a link, at `distance` from the link's first joint along the line between
/// its joints: A for the crank (toward B), B for the coupler (toward C), D for the rocker
/// (toward C). A negative distance (the rocker's extension beyond D, where the wing is) is
/// refused: a mass there belongs on the wing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Payload {
    pub link: PayloadLink,
    /// Distance from the link's first joint, m, in [0, link length].
    pub distance: f64,
    /// Mass, kg.
    pub mass: f64,
    /// Rotary inertia about the joint axis (global x) through the mass, kg·m² (default 0).
    #[serde(default)]
    pub inertia: f64,
}

/// Most payloads per actuator.
pub const MAX_PAYLOADS: usize = 100;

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

/// How the FE model represents the compliant segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "lowercase")]
pub enum SegmentModel {
    /// Revolute joint at D plus Howell's torsional spring.
    #[default]
    Prbm,
    /// Revolute joint at D plus the flexible segment as a beam, clamped to the fuselage and
    /// pinned to the rocker at its free end.
    Beam,
    /// An ideal pin at D without compliance (a rigid rocker): with a free drive the
    /// mechanism mode is then a true zero-frequency mode.
    Pin,
}

/// The rocker's flexible segment (Howell's fixed–pinned PRBM).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CompliantSegment {
    /// Length L, m.
    pub length: f64,
    /// Name of a section in `sections` (bending in the mechanism plane uses its `iz`).
    pub section: String,
    /// Name of a material in `materials`; its `allowable_stress`, if given, is checked.
    pub material: String,
    /// Characteristic radius factor γ (default 0.85).
    #[serde(default = "crate::mechanism::prbm::default_gamma")]
    pub gamma: f64,
    /// Stiffness coefficient K_Θ (default 2.65).
    #[serde(default = "crate::mechanism::prbm::default_stiffness_coefficient")]
    pub stiffness_coefficient: f64,
    /// FE representation (default "prbm"): "prbm", "beam" or "pin" (module docs).
    #[serde(default)]
    pub model: SegmentModel,
    /// Beam elements of the flexible segment when `model` is "beam" (default 8).
    #[serde(default = "default_segment_elements")]
    pub elements: usize,
    /// Hysteretic loss factor of the segment (its PRBM spring or its beams), replacing its
    /// material's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub loss_factor: Option<f64>,
}

/// Flexure beam elements by default (also the optimiser template's).
pub(crate) fn default_segment_elements() -> usize {
    8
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

fn mech_err(file: &str, path: &str, source: MechanismError) -> Error {
    Error::Mechanism {
        file: file.to_string(),
        path: path.to_string(),
        source,
    }
}

impl Design {
    /// A design with an `actuator` section expanded into points, beams, shells, joints,
    /// springs and supports (the original must have none of its own).
    pub fn expand_actuator(&self, file: &str) -> Result<Option<ExpandedActuator>, Error> {
        let Some(act) = &self.actuator else {
            return Ok(None);
        };
        // Imported mesh files are not generated: they stay, in global axes.
        let has_features = !(self.points.is_empty()
            && self
                .beams
                .iter()
                .all(|b| b.points[0] == super::mesh_files::IMPORTED)
            && self
                .shells
                .iter()
                .all(|s| s.points[0] == super::mesh_files::IMPORTED)
            && self.point_masses.is_empty()
            && self.springs.is_empty()
            && self.rigid_links.is_empty()
            && self.joints.is_empty()
            && self.supports.is_empty()
            && self.compliant_joints.is_empty());
        if has_features {
            return Err(Error::invalid(
                file,
                "actuator",
                "a design with an `actuator` section is generated from it: remove points, beams, shells, point_masses, springs, rigid_links, joints, supports and compliant_joints",
            ));
        }
        let c = |path: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::invalid(
                    file,
                    format!("actuator.{path}"),
                    format!("must be a positive finite number, found {v}"),
                ))
            }
        };
        c("crank", act.crank)?;
        c("coupler", act.coupler)?;
        c("rocker", act.rocker)?;
        c("ground", act.ground)?;
        c("flapping_frequency_hz", act.flapping_frequency_hz)?;
        if act.flapping_frequency_hz > super::MAX_FLAPPING_FREQUENCY_HZ {
            return Err(Error::invalid(
                file,
                "actuator.flapping_frequency_hz",
                format!(
                    "must be at most {:e} Hz, found {}",
                    super::MAX_FLAPPING_FREQUENCY_HZ,
                    act.flapping_frequency_hz
                ),
            ));
        }
        if let Some(cd) = act.drive.damping {
            c("drive.damping", cd)?;
        }
        if let Some(seg) = &act.compliant_segment {
            if let Some(eta) = seg.loss_factor {
                super::damping::check_loss_factor(
                    file,
                    "actuator.compliant_segment.loss_factor",
                    eta,
                )?;
            }
            c("compliant_segment.length", seg.length)?;
            c("compliant_segment.gamma", seg.gamma)?;
            c(
                "compliant_segment.stiffness_coefficient",
                seg.stiffness_coefficient,
            )?;
            if seg.gamma > 1.0 {
                return Err(Error::invalid(
                    file,
                    "actuator.compliant_segment.gamma",
                    format!(
                        "the characteristic radius factor must lie in (0, 1], found {}",
                        seg.gamma
                    ),
                ));
            }
        }
        if act.compliant_segment.is_none() && act.unstressed_rocker_angle_deg.is_some() {
            return Err(Error::invalid(
                file,
                "actuator.unstressed_rocker_angle_deg",
                "is the compliant segment's unstressed angle, and this actuator has none (`actuator.compliant_segment` is absent: a plain pin at D): remove it or add the segment",
            ));
        }
        if let Some(wing) = &act.wing {
            c("wing.semi_span", wing.semi_span)?;
            c("wing.root_chord", wing.root_chord)?;
            c("wing.tip_chord", wing.tip_chord)?;
            c("wing.thickness", wing.thickness)?;
        }
        if !act.crank_angle_deg.is_finite() {
            return Err(Error::invalid(
                file,
                "actuator.crank_angle_deg",
                "must be finite",
            ));
        }
        for (path, v) in [
            ("drive.gear_mass", act.drive.gear_mass),
            ("drive.gear_inertia", act.drive.gear_inertia),
            ("drive.motor_rotor_inertia", act.drive.motor_rotor_inertia),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid(
                    file,
                    format!("actuator.{path}"),
                    format!("must be a non-negative finite number, found {v}"),
                ));
            }
        }
        c("drive.gear_ratio", act.drive.gear_ratio)?;
        if let Some(d) = act.drive.direction {
            if d != 1 && d != -1 {
                return Err(Error::invalid(
                    file,
                    "actuator.drive.direction",
                    format!("must be 1 or -1 (the crank's sense of rotation about +x), found {d}"),
                ));
            }
        }
        if let Some(a) = &act.aerodynamics {
            if act.wing.is_none() {
                return Err(Error::invalid(
                    file,
                    "actuator.aerodynamics",
                    "the aerodynamic load acts on the wing, and this actuator has none (`actuator.wing` is absent): remove `aerodynamics` or add a wing",
                ));
            }
            for (path, v) in [
                ("aerodynamics.air_density", a.air_density),
                (
                    "aerodynamics.normal_force_coefficient",
                    a.normal_force_coefficient,
                ),
                ("aerodynamics.forward_speed", a.forward_speed),
            ] {
                if !(v.is_finite() && v >= 0.0) {
                    return Err(Error::invalid(
                        file,
                        format!("actuator.{path}"),
                        format!("must be a non-negative finite number, found {v}"),
                    ));
                }
            }
            if a.air_density > 1e4 || a.normal_force_coefficient > 100.0 || a.forward_speed > 1e3 {
                return Err(Error::invalid(
                    file,
                    "actuator.aerodynamics",
                    "air density above 1e4 kg/m³, coefficient above 100 or forward speed above 1e3 m/s is not an aerodynamic load this model covers",
                ));
            }
        }
        if let DriveStiffness::Torsional(k) = act.drive.stiffness {
            c("drive.stiffness", k)?;
        }
        let section = |path: &str, name: &str| {
            self.sections.get(name).ok_or_else(|| {
                Error::invalid(
                    file,
                    format!("actuator.{path}"),
                    format!("no section named {name:?}"),
                )
            })
        };
        let material = |path: &str, name: &str| {
            self.materials.get(name).ok_or_else(|| {
                Error::invalid(
                    file,
                    format!("actuator.{path}"),
                    format!("no material named {name:?}"),
                )
            })
        };
        for (path, l) in [
            ("links.crank", &act.links.crank),
            ("links.coupler", &act.links.coupler),
            ("links.rocker", &act.links.rocker),
        ] {
            section(&format!("{path}.section"), &l.section)?;
            material(&format!("{path}.material"), &l.material)?;
        }
        let seg = act.compliant_segment.as_ref();
        let seg_model = act.segment_model();
        // The segment's closed-form model (absent without a segment).
        let mut segment = None;
        let mut warnings = Vec::new();
        if let Some(seg) = seg {
            let seg_material = material("compliant_segment.material", &seg.material)?;
            let seg_section = section("compliant_segment.section", &seg.section)?
                .properties(seg_material.poisson_ratio)
                .map_err(|source| Error::Element {
                    file: file.to_string(),
                    path: format!("sections.{}", seg.section),
                    source,
                })?;
            let mut prbm = PrbmSegment::from_material(
                seg.length,
                seg_material,
                seg_section.iz,
                seg_section.extreme_fibre_y,
            )
            .map_err(|e| mech_err(file, "actuator.compliant_segment", e))?;
            prbm.gamma = seg.gamma;
            prbm.stiffness_coefficient = seg.stiffness_coefficient;
            segment = Some(prbm);
            warnings = segment_warnings(
                act,
                seg,
                &SegmentGeometry::of(act.rocker, seg),
                2.0 * seg_section.extreme_fibre_y,
            );
        }
        if let Some(wing) = &act.wing {
            material("wing.material", &wing.material)?;
            material("wing.spar_material", &wing.spar_material)?;
            section("wing.spar_section", &wing.spar_section)?;
        }

        // Mechanism: closed forms first, so a linkage that cannot work is reported as such.
        let linkage = act.linkage().map_err(|e| mech_err(file, "actuator", e))?;
        let options = MechanismOptions {
            flapping_frequency_hz: act.flapping_frequency_hz,
            unstressed_rocker_angle_rad: act.unstressed_rocker_angle_deg.map(f64::to_radians),
            ..MechanismOptions::default()
        };
        let mechanism = MechanismReport::build_with(&linkage, segment.as_ref(), &options)
            .map_err(|e| mech_err(file, "actuator", e))?;
        let theta2 = act.crank_angle_deg.to_radians();
        let pos = linkage
            .position(theta2, Circuit::Open)
            .map_err(|e| mech_err(file, "actuator.crank_angle_deg", e))?;

        // Points in the mechanism plane (global y–z).
        let plane = |x: f64, y: f64| [0.0, x, y];
        let a = plane(0.0, 0.0);
        let b = plane(act.crank * theta2.cos(), act.crank * theta2.sin());
        let d = plane(act.ground, 0.0);
        let (c4, s4) = (pos.rocker_angle.cos(), pos.rocker_angle.sin());
        let cpt = plane(act.ground + act.rocker * c4, act.rocker * s4);
        let toward_c = Vector3::new(0.0, c4, s4);
        let outward = -toward_c;
        let dv = Vector3::from(d);
        let x_aft = Vector3::new(-1.0, 0.0, 0.0);

        let mut points: Vec<[f64; 3]> = Vec::new();
        let mut add = |p: [f64; 3]| {
            points.push(p);
            points.len() - 1
        };
        let ground_a = add(a);
        let crank_a = add(a);
        let crank_b = add(b);
        let coupler_b = add(b);
        let coupler_c = add(cpt);
        let rocker_c = add(cpt);
        let rocker_d = add(d);
        // The wing's corners: spar tip (leading edge), tip and root trailing edges.
        let wing_corners = act.wing.as_ref().map(|wing| {
            let tip_le = dv + outward * wing.semi_span;
            let tip_te = tip_le + x_aft * wing.tip_chord;
            let root_te = dv + x_aft * wing.root_chord;
            [add(tip_le.into()), add(tip_te.into()), add(root_te.into())]
        });

        let hinge = [1.0, 0.0, 0.0];
        let link = |points: [usize; 2], spec: &LinkSpec, part: &str| BeamLine {
            points,
            section: spec.section.clone(),
            material: spec.material.clone(),
            elements: spec.elements,
            orientation: Some(hinge),
            part: Some(part.to_string()),
        };
        let mut beams = vec![
            link([crank_a, crank_b], &act.links.crank, part::CRANK),
            link([coupler_b, coupler_c], &act.links.coupler, part::COUPLER),
        ];
        let mut joints = vec![
            Joint::Revolute {
                points: [coupler_b, crank_b],
                axis: hinge,
                damping: None,
            },
            Joint::Revolute {
                points: [coupler_c, rocker_c],
                axis: hinge,
                damping: None,
            },
        ];
        let mut springs = Vec::new();
        let mut rigid_links = Vec::new();
        let mut supports = Vec::new();
        let ground_support = |p: usize| Support {
            at: NodeSelector::Point(p),
            fixed: Dof::ALL.to_vec(),
        };
        match act.drive.stiffness {
            DriveStiffness::DefaultLocked | DriveStiffness::Keyword(DriveKeyword::Locked) => {
                if act.drive.damping.is_some() {
                    return Err(Error::invalid(
                        file,
                        "actuator.drive.damping",
                        "a locked drive does not turn, so a damper at the crank does nothing: give the drive a torsional stiffness or \"free\"",
                    ));
                }
                supports.push(Support {
                    at: NodeSelector::Point(crank_a),
                    fixed: Dof::ALL.to_vec(),
                });
            }
            DriveStiffness::Keyword(DriveKeyword::Free) => {
                supports.push(ground_support(ground_a));
                joints.push(Joint::Revolute {
                    points: [ground_a, crank_a],
                    axis: hinge,
                    damping: act.drive.damping,
                });
            }
            DriveStiffness::Torsional(k) => {
                supports.push(ground_support(ground_a));
                joints.push(Joint::Revolute {
                    points: [ground_a, crank_a],
                    axis: hinge,
                    damping: act.drive.damping,
                });
                springs.push(Spring {
                    points: vec![ground_a, crank_a],
                    stiffness: k,
                    translation_axis: None,
                    rotation_axis: Some(hinge),
                    part: Some(part::DRIVE.to_string()),
                });
            }
        }

        let rocker_spec = &act.links.rocker;
        match seg_model {
            SegmentModel::Pin => {
                let ground_d = add(d);
                beams.push(link([rocker_c, rocker_d], rocker_spec, part::ROCKER));
                joints.push(Joint::Revolute {
                    points: [ground_d, rocker_d],
                    axis: hinge,
                    damping: None,
                });
                supports.push(ground_support(ground_d));
            }
            SegmentModel::Prbm => {
                let ground_d = add(d);
                beams.push(link([rocker_c, rocker_d], rocker_spec, part::ROCKER));
                joints.push(Joint::Revolute {
                    points: [ground_d, rocker_d],
                    axis: hinge,
                    damping: None,
                });
                springs.push(Spring {
                    points: vec![ground_d, rocker_d],
                    stiffness: mechanism.prbm_stiffness,
                    translation_axis: None,
                    rotation_axis: Some(hinge),
                    part: Some(part::COMPLIANT_SEGMENT.to_string()),
                });
                supports.push(ground_support(ground_d));
            }
            SegmentModel::Beam => {
                let seg = seg.expect("the beam model belongs to a compliant segment");
                // The rocker turns about its pivot at D as in the PRBM; the flexible segment is
                // a real beam beside it (offset along x by the rocker's section height, so the
                // two share no node): clamped to the fuselage (1 − γ)L behind D, its free end
                // pinned to the rocker at the junction γL from D (at C itself when γL = c) —
                // Howell's fixed–pinned segment, loaded at its free end by a force only.
                let ground_d = add(d);
                joints.push(Joint::Revolute {
                    points: [ground_d, rocker_d],
                    axis: hinge,
                    damping: None,
                });
                supports.push(ground_support(ground_d));
                let offset =
                    Vector3::new(rocker_offset(self, &rocker_spec.section, file)?, 0.0, 0.0);
                let geometry = SegmentGeometry::of(act.rocker, seg);
                let junction = if geometry.junction_at_c {
                    Vector3::from(cpt)
                } else {
                    dv + toward_c * geometry.pseudo_rigid_link
                };
                let rocker_junction = if geometry.junction_at_c {
                    beams.push(link([rocker_c, rocker_d], rocker_spec, part::ROCKER));
                    rocker_c
                } else {
                    let p = add(junction.into());
                    let [near_c, near_d] = split_elements(
                        rocker_spec.elements,
                        (act.rocker - geometry.pseudo_rigid_link) / act.rocker,
                    );
                    beams.push(BeamLine {
                        elements: near_c,
                        ..link([rocker_c, p], rocker_spec, part::ROCKER)
                    });
                    beams.push(BeamLine {
                        elements: near_d,
                        ..link([p, rocker_d], rocker_spec, part::ROCKER)
                    });
                    p
                };
                // The rocker's eye for the segment's pin, rigid with the rocker.
                let eye = add((junction + offset).into());
                rigid_links.push(super::RigidLink {
                    points: [rocker_junction, eye],
                });
                let flex_tip = add((junction + offset).into());
                joints.push(Joint::Revolute {
                    points: [eye, flex_tip],
                    axis: hinge,
                    damping: None,
                });
                let flex_clamp = add((dv - toward_c * geometry.pivot_offset + offset).into());
                beams.push(BeamLine {
                    points: [flex_clamp, flex_tip],
                    section: seg.section.clone(),
                    material: seg.material.clone(),
                    elements: seg.elements,
                    orientation: Some(hinge),
                    part: Some(part::COMPLIANT_SEGMENT.to_string()),
                });
                supports.push(ground_support(flex_clamp));
            }
        }

        let mut shells = Vec::new();
        let mut mesh_files = self.mesh_files.clone();
        if let (Some(wing), Some([wing_tip, wing_tip_te, wing_root_te])) = (&act.wing, wing_corners)
        {
            let [span_divs, chord_divs] = wing.elements;
            // A meshed wing brings its own membrane, spar and battens (placed below).
            let beams_before_wing = beams.len();
            beams.push(BeamLine {
                points: [rocker_d, wing_tip],
                section: wing.spar_section.clone(),
                material: wing.spar_material.clone(),
                elements: span_divs,
                orientation: Some(hinge),
                part: Some(part::WING_SPAR.to_string()),
            });
            if let Some(bat) = &wing.battens {
                section("wing.battens.section", &bat.section)?;
                material("wing.battens.material", &bat.material)?;
                if span_divs == 0 {
                    // Without this, 0 % count == 0 passed and step_by(0) panicked (fuzz finding).
                    return Err(Error::invalid(
                        file,
                        "actuator.wing.elements",
                        "the spanwise divisions must be at least 1, found 0",
                    ));
                }
                if bat.count == 0 || span_divs % bat.count != 0 {
                    return Err(Error::invalid(
                        file,
                        "actuator.wing.battens.count",
                        format!(
                            "must be at least 1 and divide the spanwise divisions ({span_divs}), found {}",
                            bat.count
                        ),
                    ));
                }
                let step = span_divs / bat.count;
                for station in (0..=span_divs).step_by(step) {
                    let t = station as f64 / span_divs as f64;
                    let (le, te) = if station == 0 {
                        (rocker_d, wing_root_te)
                    } else if station == span_divs {
                        (wing_tip, wing_tip_te)
                    } else {
                        let le = dv + outward * (wing.semi_span * t);
                        let chord = wing.root_chord + (wing.tip_chord - wing.root_chord) * t;
                        let te = le + x_aft * chord;
                        (add(le.into()), add(te.into()))
                    };
                    beams.push(BeamLine {
                        points: [le, te],
                        section: bat.section.clone(),
                        material: bat.material.clone(),
                        elements: chord_divs,
                        // Height out of the wing plane.
                        orientation: Some(outward.cross(&x_aft).into()),
                        part: Some(part::BATTENS.to_string()),
                    });
                }
            }
            shells.push(ShellPatch {
                points: [rocker_d, wing_tip, wing_tip_te, wing_root_te],
                thickness: wing.thickness,
                material: wing.material.clone(),
                elements: [span_divs, chord_divs],
                triangles: false,
                diagonals: None,
                part: Some(part::WING_MEMBRANE.to_string()),
            });
            if let Some(wing_mesh) = &wing.mesh {
                beams.truncate(beams_before_wing);
                shells.clear();
                mesh_files.push(super::mesh_files::place_in_wing_frame(
                    wing_mesh, rocker_d, dv, outward, x_aft, file,
                )?);
            }
        }

        // After the wing (its beams may be truncated by index above).
        let point_masses_payload = place_payloads(
            act,
            [(a, b), (b, cpt), (d, cpt)],
            &mut points,
            &mut beams,
            file,
        )?;

        let reflected = act.drive.motor_rotor_inertia * act.drive.gear_ratio.powi(2);
        let crank_inertia = act.drive.gear_inertia + reflected;
        let mut point_masses = point_masses_payload;
        if act.drive.gear_mass > 0.0 || crank_inertia > 0.0 {
            point_masses.push(PointMass {
                point: crank_a,
                mass: act.drive.gear_mass,
                // A disc about x: Iyy = Izz = Ixx / 2.
                inertia: Some([crank_inertia, 0.5 * crank_inertia, 0.5 * crank_inertia]),
                part: Some(part::DRIVE.to_string()),
            });
        }

        // Orientation: the shell patch corners must be counter-clockwise about their normal;
        // the patch is convex by construction, so either order is valid for the element.
        let mut design = Design {
            name: self.name.clone(),
            units: self.units.clone(),
            materials: self.materials.clone(),
            sections: self.sections.clone(),
            points,
            beams,
            shells,
            point_masses,
            springs,
            rigid_links,
            joints,
            supports,
            damping: match seg {
                Some(seg) => segment_damping(self.damping.as_ref(), seg),
                None => self.damping.clone(),
            },
            dampers: Vec::new(),
            modes: self.modes,
            compliant_joints: match seg_model {
                SegmentModel::Pin => Vec::new(),
                SegmentModel::Prbm | SegmentModel::Beam => vec![part::COMPLIANT_SEGMENT.into()],
            },
            actuator: None,
            prestress: self.prestress.clone(),
            // Gravity is a direction only, so it applies to the generated structure as given
            // (the actuator's frame is the design's global frame); validation refuses point,
            // line and pressure loads on an actuator, whose points are generated.
            loads: self.loads.clone(),
            harmonic: None,
            mesh_files,
        };
        design.attach_imported();
        design.validate(file)?;
        Ok(Some(ExpandedActuator {
            design,
            mechanism,
            linkage,
            points: ActuatorPoints {
                ground_a,
                crank_a,
                crank_b,
                coupler_b,
                coupler_c,
                rocker_c,
                rocker_d,
                wing_tip: wing_corners.map(|[tip, _, _]| tip),
            },
            warnings,
        }))
    }
}

/// The design's damping with the compliant segment's loss factor added as a part entry.
fn segment_damping(
    damping: Option<&super::Damping>,
    seg: &CompliantSegment,
) -> Option<super::Damping> {
    match (seg.loss_factor, seg.model) {
        (Some(eta), SegmentModel::Prbm | SegmentModel::Beam) => {
            let mut d = damping.cloned().unwrap_or_default();
            d.parts.retain(|p| p.part != part::COMPLIANT_SEGMENT);
            d.parts.push(super::PartLossFactor {
                part: part::COMPLIANT_SEGMENT.to_string(),
                loss_factor: eta,
            });
            Some(d)
        }
        _ => damping.cloned(),
    }
}

/// Where the flexible segment sits on the rocker: Howell's fixed–pinned segment with its
/// characteristic pivot at D, clamped (1 − γ)L behind D and pinned to the rocker γL from D.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentGeometry {
    /// γL, m: from the characteristic pivot D to the segment's pinned end.
    pub pseudo_rigid_link: f64,
    /// (1 − γ)L, m: from the clamp to the characteristic pivot D.
    pub pivot_offset: f64,
    /// c − γL, m: from the pinned end to the coupler joint C.
    pub junction_to_c: f64,
    /// True when the pinned end is at C (c − γL ≤ 1e-6 c): the whole rocker is the segment's
    /// pseudo-rigid link, the coupler pin also pins the segment.
    pub junction_at_c: bool,
}

impl SegmentGeometry {
    /// The placement of `seg` on a rocker of length `rocker` (m; no validation: γL ≤ c is
    /// checked by the mechanism report).
    pub fn of(rocker: f64, seg: &CompliantSegment) -> Self {
        let pseudo_rigid_link = seg.gamma * seg.length;
        let junction_to_c = rocker - pseudo_rigid_link;
        Self {
            pseudo_rigid_link,
            pivot_offset: (1.0 - seg.gamma) * seg.length,
            junction_to_c,
            junction_at_c: junction_to_c <= JUNCTION_AT_C_TOLERANCE * rocker,
        }
    }
}

/// Relative distance c − γL below which the segment's pinned end is taken to be at C (the
/// optimiser's longest segments sit 1e-9 c short of C).
pub const JUNCTION_AT_C_TOLERANCE: f64 = 1e-6;

/// Smallest slenderness L/h (h the segment's depth in the mechanism plane) for which the
/// PRBM's Euler–Bernoulli constants are taken to hold: below 10 shear deformation and the
/// clamp's local flexibility are no longer small (Timoshenko's correction to the tip deflection
/// is ≈ 3 (E/κG)(h/L)² / 12 ≈ 2.5 % at L/h = 10 for steel).
pub const MIN_SEGMENT_SLENDERNESS: f64 = 10.0;

/// Checks the payloads, places a point on its link for each (splitting the link's beam line
/// there, its elements shared in proportion) and returns their point masses. `joints` are the
/// crank's (A, B), the coupler's (B, C) and the rocker's (D, C) joint positions.
fn place_payloads(
    act: &ActuatorSpec,
    joints: [([f64; 3], [f64; 3]); 3],
    points: &mut Vec<[f64; 3]>,
    beams: &mut Vec<BeamLine>,
    file: &str,
) -> Result<Vec<PointMass>, Error> {
    if act.payloads.len() > MAX_PAYLOADS {
        return Err(Error::invalid(
            file,
            "actuator.payloads",
            format!(
                "at most {MAX_PAYLOADS} payloads, found {}",
                act.payloads.len()
            ),
        ));
    }
    let mut out = Vec::with_capacity(act.payloads.len());
    for (i, pl) in act.payloads.iter().enumerate() {
        let key = |k: &str| format!("actuator.payloads[{i}].{k}");
        for (k, v) in [("mass", pl.mass), ("inertia", pl.inertia)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid(
                    file,
                    key(k),
                    format!("must be a non-negative finite number, found {v}"),
                ));
            }
        }
        let (length, first, part_name, joint) = match pl.link {
            PayloadLink::Crank => (act.crank, 0usize, part::CRANK, "A"),
            PayloadLink::Coupler => (act.coupler, 1, part::COUPLER, "B"),
            PayloadLink::Rocker => (act.rocker, 2, part::ROCKER, "D"),
        };
        if !pl.distance.is_finite() || pl.distance < 0.0 || pl.distance > length {
            let beyond = if pl.link == PayloadLink::Rocker && pl.distance < 0.0 {
                " (a negative distance would put it beyond D, on the wing's side: put such a mass on the wing)"
            } else {
                ""
            };
            return Err(Error::invalid(
                file,
                key("distance"),
                format!(
                    "must lie on the link, 0 … {length} m from its first joint {joint}, found {}{beyond}",
                    pl.distance
                ),
            ));
        }
        let (from, to) = (
            Vector3::from(joints[first].0),
            Vector3::from(joints[first].1),
        );
        let target = from + (to - from) * (pl.distance / length);
        let tol = 1e-9 * length;
        let mut at = None;
        for b in 0..beams.len() {
            if beams[b].part.as_deref() != Some(part_name) {
                continue;
            }
            let p0 = Vector3::from(points[beams[b].points[0]]);
            let p1 = Vector3::from(points[beams[b].points[1]]);
            let line = (p1 - p0).norm();
            let axis = (p1 - p0) / line;
            let along = (target - p0).dot(&axis);
            if (target - p0 - axis * along).norm() > tol || along < -tol || along > line + tol {
                continue;
            }
            at = Some(if along <= tol {
                beams[b].points[0]
            } else if along >= line - tol {
                beams[b].points[1]
            } else {
                points.push(target.into());
                let p = points.len() - 1;
                let [n0, n1] = split_elements(beams[b].elements, along / line);
                let mut second = beams[b].clone();
                second.points = [p, beams[b].points[1]];
                second.elements = n1;
                beams[b].points[1] = p;
                beams[b].elements = n0;
                beams.insert(b + 1, second);
                p
            });
            break;
        }
        let point = at.expect("the payload's point lies on its link's beam lines");
        out.push(PointMass {
            point,
            mass: pl.mass,
            inertia: Some([pl.inertia, 0.0, 0.0]),
            part: Some(part_name.to_string()),
        });
    }
    Ok(out)
}

/// Splits `total` elements between two pieces, `fraction` of the length in the first, each
/// piece at least one element.
fn split_elements(total: usize, fraction: f64) -> [usize; 2] {
    let total = total.max(2);
    let first = ((fraction * total as f64).round() as usize).clamp(1, total - 1);
    [first, total - first]
}

/// Warnings about the segment's placement that the PRBM cannot represent faithfully.
fn segment_warnings(
    act: &ActuatorSpec,
    seg: &CompliantSegment,
    geometry: &SegmentGeometry,
    depth: f64,
) -> Vec<String> {
    let mut out = Vec::new();
    let element = act.rocker / act.links.rocker.elements.max(1) as f64;
    if !geometry.junction_at_c && geometry.junction_to_c < element {
        out.push(format!(
            "actuator.compliant_segment.length: the segment's pinned end lies {:.3} mm from the coupler joint C (γL = {:.3} mm, rocker c = {:.3} mm), closer than one rocker element: pin it at C (L = c/γ = {:.6} m) or leave a rocker piece between the two pins",
            geometry.junction_to_c * 1e3,
            geometry.pseudo_rigid_link * 1e3,
            act.rocker * 1e3,
            act.rocker / seg.gamma
        ));
    }
    if depth > 0.0 && seg.length < MIN_SEGMENT_SLENDERNESS * depth {
        out.push(format!(
            "actuator.compliant_segment.length: the segment is only {:.1} times its in-plane depth ({:.3} mm over {:.3} mm): the PRBM constants assume a slender Euler–Bernoulli beam (L/h ≥ {MIN_SEGMENT_SLENDERNESS})",
            seg.length / depth,
            seg.length * 1e3,
            depth * 1e3
        ));
    }
    out
}

/// The rocker section's height (its extent along x), used to offset the flexure beside it.
fn rocker_offset(design: &Design, section: &str, file: &str) -> Result<f64, Error> {
    use super::SectionSpec;
    let h = match design.sections.get(section) {
        Some(SectionSpec::Rectangle { height, .. }) => *height,
        Some(SectionSpec::Circle { diameter }) => *diameter,
        Some(SectionSpec::Tube { outer_diameter, .. }) => *outer_diameter,
        Some(SectionSpec::General { area, .. }) => area.sqrt(),
        None => {
            return Err(Error::invalid(
                file,
                "actuator.links.rocker.section",
                format!("no section named {section:?}"),
            ))
        }
    };
    Ok(h)
}
