//! How reports and warnings name the features and points of a model: in the words of the file
//! the user wrote, not those of the expanded model.
//!
//! A plain design is named by its own key paths (`beams[2]`, `shells[0]`), with the part name
//! when the feature has one. An actuator is written as dimensions and expanded into beams,
//! shells and springs the user never wrote, so its features are named by their part
//! ("compliant segment") and the `actuator.…` key that describes them
//! (`actuator.compliant_segment`), and its points by the joints of the four-bar (A, B, C, D) and
//! the wing's corners.
//!
//! The same context carries the point through which the rotational participation axes pass
//! ([`super::participation`]) and the point a mode shape is scaled at ([`super::scaled`]).

use crate::design::actuator::{part, ExpandedActuator};
use crate::design::Design;

/// The parts of an actuator's linkage (drawn again, zoomed, in the mode-shape figures).
pub const LINKAGE_PARTS: [&str; 4] = [
    part::CRANK,
    part::COUPLER,
    part::ROCKER,
    part::COMPLIANT_SEGMENT,
];

/// Where the features of the analysed design came from, and the points reports name.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModelNames {
    /// The design was expanded from an `actuator` section.
    pub actuator: bool,
    /// Named design points (name, point index), in report order.
    pub points: Vec<(String, usize)>,
    /// Point index through which the rotation axes pass; `None`: the global origin.
    pub rotation_origin: Option<usize>,
    /// Point index whose translation a mode is scaled to ([`super::scaled`]); `None`: the
    /// largest nodal translation.
    pub reference_point: Option<usize>,
}

impl ModelNames {
    /// Names for a plain design: key paths, rotation axes through the origin, shapes scaled to
    /// their largest translation.
    pub fn plain() -> Self {
        Self::default()
    }

    /// Names for an expanded actuator: the four-bar's joints and the wing's corners, rotation
    /// axes through the rocker pivot D (the flapping axis is x through D), shapes scaled to the
    /// wing tip — or, without a wing, to the rocker's far end C.
    pub fn actuator(expanded: &ExpandedActuator) -> Self {
        let p = &expanded.points;
        let mut points = vec![
            ("A (crank pivot)".to_string(), p.crank_a),
            ("B (crank–coupler joint)".to_string(), p.crank_b),
            ("C (coupler–rocker joint)".to_string(), p.rocker_c),
            ("D (rocker pivot)".to_string(), p.rocker_d),
        ];
        if let Some(tip) = p.wing_tip {
            points.push(("wing tip (leading edge)".to_string(), tip));
            // The membrane's corners run D, tip leading edge, tip trailing edge, root trailing
            // edge.
            if let Some(m) = expanded.design.shells.iter().find(|s| {
                s.part.as_deref() == Some(part::WING_MEMBRANE)
                    && s.points[0] == p.rocker_d
                    && s.points[1] == tip
            }) {
                points.push(("wing tip (trailing edge)".to_string(), m.points[2]));
                points.push(("wing root (trailing edge)".to_string(), m.points[3]));
            }
        }
        Self {
            actuator: true,
            points,
            rotation_origin: Some(p.rocker_d),
            reference_point: Some(p.wing_tip.unwrap_or(p.rocker_c)),
        }
    }

    /// The `actuator.…` key that describes the features of an actuator's part.
    pub fn actuator_key(part_name: &str) -> &'static str {
        match part_name {
            part::CRANK => "actuator.links.crank",
            part::COUPLER => "actuator.links.coupler",
            part::ROCKER => "actuator.links.rocker",
            part::COMPLIANT_SEGMENT => "actuator.compliant_segment",
            part::DRIVE => "actuator.drive",
            part::WING_SPAR => "actuator.wing.spar_section",
            part::BATTENS => "actuator.wing.battens",
            part::WING_MEMBRANE => "actuator.wing",
            _ => "actuator",
        }
    }

    fn feature(&self, key: String, part_name: Option<&str>) -> String {
        match (self.actuator, part_name) {
            (true, Some(p)) => format!("the {p} ({})", Self::actuator_key(p)),
            (true, None) => "a feature of the actuator".to_string(),
            (false, Some(p)) => format!("{key} (part \"{p}\")"),
            (false, None) => key,
        }
    }

    /// "beams[2]", "beams[2] (part "spar")", or "the compliant segment (actuator.compliant_segment)".
    pub fn beam_line(&self, design: &Design, line: usize) -> String {
        let part_name = design.beams.get(line).and_then(|b| b.part.as_deref());
        self.feature(format!("beams[{line}]"), part_name)
    }

    /// As [`Self::beam_line`] for a shell patch.
    pub fn shell_patch(&self, design: &Design, patch: usize) -> String {
        let part_name = design.shells.get(patch).and_then(|s| s.part.as_deref());
        self.feature(format!("shells[{patch}]"), part_name)
    }

    /// The key path of a section as the user wrote it (`sections.flexure`): sections keep their
    /// names through the actuator's expansion.
    pub fn section(&self, name: &str) -> String {
        format!("sections.{name}")
    }

    /// The name of a design point: the actuator's joint or corner, or `points[i]`.
    pub fn point(&self, index: usize) -> String {
        self.points
            .iter()
            .find(|(_, i)| *i == index)
            .map(|(n, _)| n.clone())
            .unwrap_or_else(|| format!("points[{index}]"))
    }
}
