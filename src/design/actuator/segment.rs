//! The rocker's compliant segment at D: its format, its placement on the rocker (Howell's
//! fixed–pinned segment), its damping entry and the warnings about its geometry.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::{part, ActuatorSpec};
use crate::design::Design;
use crate::error::Error;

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

/// The design's damping with the compliant segment's loss factor added as a part entry.
pub(super) fn segment_damping(
    damping: Option<&crate::design::Damping>,
    seg: &CompliantSegment,
) -> Option<crate::design::Damping> {
    match (seg.loss_factor, seg.model) {
        (Some(eta), SegmentModel::Prbm | SegmentModel::Beam) => {
            let mut d = damping.cloned().unwrap_or_default();
            d.parts.retain(|p| p.part != part::COMPLIANT_SEGMENT);
            d.parts.push(crate::design::PartLossFactor {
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

/// Warnings about the segment's placement that the PRBM cannot represent faithfully.
pub(super) fn segment_warnings(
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
    if seg.model == SegmentModel::Pin && seg.loss_factor.is_some() {
        out.push(
            "actuator.compliant_segment.loss_factor: has no effect with \"model\": \"pin\" (a plain pin at D stores no strain energy, so nothing dissipates there): use \"prbm\" or \"beam\", or remove it".to_string(),
        );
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
pub(super) fn rocker_offset(design: &Design, section: &str, file: &str) -> Result<f64, Error> {
    use crate::design::SectionSpec;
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
