//! Point masses carried by the actuator's links (bench-top payloads, sensors,
//! counterweights): their format and their placement on the links' beam lines.

use nalgebra::Vector3;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::{part, ActuatorSpec};
use crate::design::{BeamLine, PointMass};
use crate::error::Error;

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

/// Checks the payloads, places a point on its link for each (splitting the link's beam line
/// there, its elements shared in proportion) and returns their point masses. `joints` are the
/// crank's (A, B), the coupler's (B, C) and the rocker's (D, C) joint positions.
pub(super) fn place_payloads(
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
pub(super) fn split_elements(total: usize, fraction: f64) -> [usize; 2] {
    let total = total.max(2);
    let first = ((fraction * total as f64).round() as usize).clamp(1, total - 1);
    [first, total - first]
}
