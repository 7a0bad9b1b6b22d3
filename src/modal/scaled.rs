//! Mode shapes in the units a designer thinks in: each shape scaled to a 1 mm reference
//! translation.
//!
//! A mass-normalised shape (φᵀMφ = 1) is in m·kg^-½, and its largest entry says nothing a
//! designer can picture. Convention: the shape is multiplied by the modal amplitude
//! q = 1 mm / |u_ref| (kg^½), where u_ref is the translation of
//! - an actuator's wing tip (leading edge): q is the amplitude at which the mode moves the wing
//!   tip by 1 mm; the largest translation at that amplitude says where else the mode moves more
//!   than the tip (a membrane mode moves the film tens of times more), and the rotation of the
//!   wing root about the flapping axis (x at D) what stroke angle 1 mm of tip motion is;
//! - otherwise, and for an actuator mode that leaves the wing tip still (|u_tip| below
//!   [`STILL_REFERENCE`] of the largest translation), the largest nodal translation, so the
//!   largest translation is 1 mm.
//!
//! Nodal rotations are not summarised by their maximum: a shell's drilling rotation carries no
//! mass and no physical meaning, and would dominate it.
//!
//! The location of the largest translation is given as the part holding that node, its
//! coordinates in mm and the nearest named design point (an actuator's joints A–D and wing
//! corners; a plain design's points).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::naming::ModelNames;
use crate::design::Design;
use crate::element::DOFS_PER_NODE;
use crate::mesh::Mesh;

/// Reference translation the shapes are scaled to, m.
pub const REFERENCE_TRANSLATION: f64 = 1e-3;

/// Below this fraction of the largest translation, a reference point counts as still and the
/// shape is scaled to its largest translation instead.
pub const STILL_REFERENCE: f64 = 1e-3;

/// One mode scaled to a 1 mm reference translation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ScaledShape {
    /// What moves by 1 mm: "wing tip (leading edge)" or "largest translation".
    pub reference: String,
    /// Modal amplitude giving that 1 mm, kg^½.
    pub modal_amplitude: f64,
    /// Largest nodal translation at that amplitude, mm.
    pub max_displacement_mm: f64,
    /// For an actuator, the rotation about the flapping axis (x) at the rocker pivot D at that
    /// amplitude, degrees; absent for a plain design.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flapping_rotation_deg: Option<f64>,
    /// The part (or, for an unnamed feature of a plain design, the feature) holding the node of
    /// largest translation.
    pub max_displacement_part: String,
    /// Coordinates of that node, mm.
    pub max_displacement_at_mm: [f64; 3],
    /// The named design point nearest to it.
    pub nearest_point: String,
    /// Its distance from the node, mm.
    pub nearest_point_distance_mm: f64,
}

/// The part name of every mesh node: the first beam line, then shell patch, touching it.
pub fn node_parts(design: &Design, mesh: &Mesh, names: &ModelNames) -> Vec<String> {
    let mut parts: Vec<Option<String>> = vec![None; mesh.node_count()];
    let label = |part: Option<&str>, key: String| match part {
        Some(p) => p.to_string(),
        None if names.actuator => "actuator".to_string(),
        None => key,
    };
    for b in &mesh.beams {
        for &n in &b.nodes {
            if parts[n].is_none() {
                let line = &design.beams[b.line];
                parts[n] = Some(label(line.part.as_deref(), format!("beams[{}]", b.line)));
            }
        }
    }
    for (patch_index, nodes) in mesh.shell_elements() {
        for &n in nodes {
            if parts[n].is_none() {
                let patch = &design.shells[patch_index];
                parts[n] = Some(label(
                    patch.part.as_deref(),
                    format!("shells[{patch_index}]"),
                ));
            }
        }
    }
    parts
        .into_iter()
        .map(|p| p.unwrap_or_else(|| "point".to_string()))
        .collect()
}

fn translation(shape: &[f64], node: usize) -> f64 {
    let d = node * DOFS_PER_NODE;
    (shape[d].powi(2) + shape[d + 1].powi(2) + shape[d + 2].powi(2)).sqrt()
}

/// The mode `shape` (full DOFs) scaled to the 1 mm reference; `None` when it has no nodal
/// translation at all (a pure rotation field).
pub fn scale_shape(
    design: &Design,
    mesh: &Mesh,
    names: &ModelNames,
    parts: &[String],
    shape: &[f64],
) -> Option<ScaledShape> {
    let n = mesh.node_count();
    let (max_node, max_u) = (0..n)
        .map(|i| (i, translation(shape, i)))
        .fold((0, 0.0), |b, c| if c.1 > b.1 { c } else { b });
    if max_u <= 0.0 || !max_u.is_finite() {
        return None;
    }
    let reference = names
        .reference_point
        .and_then(|p| {
            mesh.point_nodes
                .get(p)
                .copied()
                .flatten()
                .map(|node| (p, node))
        })
        .map(|(p, node)| (names.point(p), translation(shape, node)))
        .filter(|(_, u)| *u > STILL_REFERENCE * max_u);
    let (reference, u_ref) = reference.unwrap_or_else(|| ("largest translation".into(), max_u));
    let q = REFERENCE_TRANSLATION / u_ref;
    let at = mesh.nodes[max_node];
    // Named points first (an actuator's joints and corners), else every point in use.
    let candidates: Vec<(String, usize)> = if names.points.is_empty() {
        (0..design.points.len())
            .filter(|&p| mesh.point_nodes.get(p).copied().flatten().is_some())
            .map(|p| (names.point(p), p))
            .collect()
    } else {
        names.points.clone()
    };
    let (nearest_point, distance) = candidates
        .iter()
        .filter_map(|(name, p)| {
            let node = mesh.point_nodes.get(*p).copied().flatten()?;
            Some((name.clone(), (mesh.nodes[node] - at).norm()))
        })
        .fold(None, |best: Option<(String, f64)>, c| match best {
            Some(b) if b.1 <= c.1 => Some(b),
            _ => Some(c),
        })
        .unwrap_or_else(|| ("none".into(), 0.0));
    Some(ScaledShape {
        reference,
        modal_amplitude: q,
        max_displacement_mm: 1e3 * q * max_u,
        flapping_rotation_deg: names
            .actuator
            .then_some(names.rotation_origin)
            .flatten()
            .and_then(|p| mesh.point_nodes.get(p).copied().flatten())
            .map(|node| (q * shape[node * DOFS_PER_NODE + 3]).to_degrees()),
        max_displacement_part: parts[max_node].clone(),
        max_displacement_at_mm: [1e3 * at.x, 1e3 * at.y, 1e3 * at.z],
        nearest_point,
        nearest_point_distance_mm: 1e3 * distance,
    })
}
