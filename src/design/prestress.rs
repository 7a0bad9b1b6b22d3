//! The design's `prestress` section: the stress state that stiffens (tension) or softens
//! (compression) the structure for prestressed modes and buckling.
//!
//! ```json
//! "prestress": { "shells": [ { "shell": 0, "tension": 120.0 } ],
//!                "beams":  [ { "beam": 2, "axial_force": 50.0 } ] }
//! "prestress": "loads"
//! ```
//! - absent: no prestress;
//! - `"loads"`: the membrane forces and axial forces of the static solution of the design's
//!   `loads` (which must be present);
//! - explicit ("given"): a uniform membrane force on a whole shell patch (`tension` in N/m:
//!   one number for an isotropic tension `N₁₁ = N₂₂ = T, N₁₂ = 0`, or `[n11, n22, n12]` in the
//!   patch axes e₁ = corner 0 → corner 1, e₂ = n × e₁ with n = (p1 − p0) × (p3 − p0)/|…|),
//!   and a uniform axial force on a whole beam line (`axial_force` in N); tension positive.
//!   A patch or line named twice adds up. An explicit prestress is taken as given: nothing
//!   checks that it is in equilibrium (a membrane tension normally reacts on its frame, whose
//!   compression would have to be listed under `beams` too).
//!
//! Magnitudes are bounded by [`MAX_MEMBRANE_FORCE`] and [`MAX_AXIAL_FORCE`], so no product
//! with a stiffness or displacement leaves double range.

use nalgebra::Vector3;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::Design;
use crate::assembly::geometric::ElementPrestress;
use crate::element::shell::ShellElement;
use crate::element::shell_triangle::TriangleShellElement;
use crate::error::Error;
use crate::mesh::Mesh;

/// Largest accepted membrane force magnitude, N/m (a 1 m thick steel plate at yield carries
/// about 1e9 N/m).
pub const MAX_MEMBRANE_FORCE: f64 = 1e12;
/// Largest accepted beam axial force magnitude, N.
pub const MAX_AXIAL_FORCE: f64 = 1e12;

/// The `prestress` section.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[serde(untagged)]
pub enum Prestress {
    /// `"loads"`: from the static solution of the design's `loads`.
    Keyword(PrestressKeyword),
    /// Explicit membrane tensions and axial forces.
    Given(GivenPrestress),
}

/// The keyword form of [`Prestress`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum PrestressKeyword {
    /// The static solution of the design's `loads`.
    Loads,
}

/// Where the prestress of an analysis came from (the modal JSON's `"prestress"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum PrestressSource {
    None,
    Given,
    Loads,
}

impl Prestress {
    /// Where this prestress comes from.
    pub fn source(&self) -> PrestressSource {
        match self {
            Prestress::Keyword(PrestressKeyword::Loads) => PrestressSource::Loads,
            Prestress::Given(_) => PrestressSource::Given,
        }
    }
}

impl<'de> Deserialize<'de> for Prestress {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = Prestress;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("\"loads\" or an object with \"shells\" and/or \"beams\"")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Prestress, E> {
                match v {
                    "loads" => Ok(Prestress::Keyword(PrestressKeyword::Loads)),
                    other => Err(E::invalid_value(serde::de::Unexpected::Str(other), &self)),
                }
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                map: A,
            ) -> Result<Prestress, A::Error> {
                GivenPrestress::deserialize(serde::de::value::MapAccessDeserializer::new(map))
                    .map(Prestress::Given)
            }
        }
        deserializer.deserialize_any(Visitor)
    }
}

/// Explicit prestress: uniform membrane forces on shell patches, axial forces on beam lines.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GivenPrestress {
    #[serde(default)]
    pub shells: Vec<ShellPrestress>,
    #[serde(default)]
    pub beams: Vec<BeamPrestress>,
}

/// A uniform membrane force on a shell patch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ShellPrestress {
    /// Index into `shells`.
    pub shell: usize,
    /// N/m, tension positive.
    pub tension: Tension,
}

/// A membrane force: isotropic, or components in the patch axes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(
    untagged,
    expecting = "a tension in N/m (one number) or [n11, n22, n12] in the patch axes"
)]
pub enum Tension {
    /// `N₁₁ = N₂₂ = T`, `N₁₂ = 0`, N/m.
    Isotropic(f64),
    /// `[N₁₁, N₂₂, N₁₂]` in the patch axes, N/m.
    Components([f64; 3]),
}

impl Tension {
    /// `[N₁₁, N₂₂, N₁₂]` in the patch axes, N/m.
    pub fn components(&self) -> [f64; 3] {
        match *self {
            Tension::Isotropic(t) => [t, t, 0.0],
            Tension::Components(c) => c,
        }
    }
}

/// A uniform axial force on a beam line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BeamPrestress {
    /// Index into `beams`.
    pub beam: usize,
    /// N, tension positive.
    pub axial_force: f64,
}

/// Checks the `prestress` section of `design` (indices, finite and bounded values). An
/// actuator design's shells and beams exist only once it is expanded, so its indices are
/// checked on the expanded design.
pub(crate) fn validate(design: &Design, file: &str) -> Result<(), Error> {
    let given = match &design.prestress {
        None => return Ok(()),
        Some(Prestress::Keyword(PrestressKeyword::Loads)) => {
            if !design.loads.as_ref().is_some_and(|l| !l.is_empty()) {
                return Err(Error::invalid(
                    file,
                    "prestress",
                    "\"loads\" takes the prestress from the static solution of the design's `loads`, but the design has none: add a `loads` section or give the prestress explicitly",
                ));
            }
            return Ok(());
        }
        Some(Prestress::Given(given)) => given,
    };
    let expanded_later = design.actuator.is_some();
    for (i, s) in given.shells.iter().enumerate() {
        let path = format!("prestress.shells[{i}]");
        if !expanded_later && s.shell >= design.shells.len() {
            return Err(Error::invalid(
                file,
                format!("{path}.shell"),
                format!(
                    "shell patch {} does not exist (the design has {} shells)",
                    s.shell,
                    design.shells.len()
                ),
            ));
        }
        for (k, v) in s.tension.components().iter().enumerate() {
            if !(v.is_finite() && v.abs() <= MAX_MEMBRANE_FORCE) {
                let key = match s.tension {
                    Tension::Isotropic(_) => format!("{path}.tension"),
                    Tension::Components(_) => format!("{path}.tension[{k}]"),
                };
                return Err(Error::invalid(
                    file,
                    key,
                    format!(
                        "a membrane force must be finite and within ±{MAX_MEMBRANE_FORCE:e} N/m, found {v:e}"
                    ),
                ));
            }
        }
    }
    for (i, b) in given.beams.iter().enumerate() {
        let path = format!("prestress.beams[{i}]");
        if !expanded_later && b.beam >= design.beams.len() {
            return Err(Error::invalid(
                file,
                format!("{path}.beam"),
                format!(
                    "beam {} does not exist (the design has {} beams)",
                    b.beam,
                    design.beams.len()
                ),
            ));
        }
        let v = b.axial_force;
        if !(v.is_finite() && v.abs() <= MAX_AXIAL_FORCE) {
            return Err(Error::invalid(
                file,
                format!("{path}.axial_force"),
                format!(
                    "an axial force must be finite and within ±{MAX_AXIAL_FORCE:e} N, found {v:e}"
                ),
            ));
        }
    }
    Ok(())
}

/// Patch axes e₁ = (p1 − p0)/|…|, e₂ = n × e₁ with n = (p1 − p0) × (p3 − p0)/|…|. An imported
/// patch (from a mesh file) has no corners: its axes are taken per element from the element's
/// normal n, with e₁ the global x axis projected on the element's plane (global y where the
/// element is normal to x), [`imported_axes`]; this returns the axes of a patch normal to z.
pub fn patch_axes(design: &Design, patch: usize) -> (Vector3<f64>, Vector3<f64>) {
    if design.is_imported_patch(patch) {
        return imported_axes(&Vector3::z());
    }
    let p = design.shells[patch].points.map(|i| {
        let c = design.points[i];
        Vector3::new(c[0], c[1], c[2])
    });
    let e1 = (p[1] - p[0]).normalize();
    let n = (p[1] - p[0]).cross(&(p[3] - p[0])).normalize();
    (e1, n.cross(&e1))
}

/// Axes of an imported shell element with unit normal `n`: e₁ the global x axis projected on
/// its plane (global y when x is within 1° of the normal), e₂ = n × e₁.
pub fn imported_axes(n: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let pick = if n.x.abs() < 0.9998 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let e1 = (pick - n * n.dot(&pick)).normalize();
    (e1, n.cross(&e1))
}

/// The per-element resultants of an explicit prestress on the mesh of `design`: every element
/// of a named beam line gets its axial force, every element of a named patch its membrane
/// forces, turned from the patch axes into the element frame.
pub fn element_prestress(
    design: &Design,
    mesh: &Mesh,
    given: &GivenPrestress,
    file: &str,
) -> Result<ElementPrestress, Error> {
    let mut line_force = vec![0.0; design.beams.len()];
    for (i, b) in given.beams.iter().enumerate() {
        let slot = line_force.get_mut(b.beam).ok_or_else(|| {
            Error::invalid(
                file,
                format!("prestress.beams[{i}].beam"),
                format!("beam {} does not exist", b.beam),
            )
        })?;
        *slot += b.axial_force;
    }
    let mut patch_force = vec![[0.0; 3]; design.shells.len()];
    for (i, s) in given.shells.iter().enumerate() {
        let slot = patch_force.get_mut(s.shell).ok_or_else(|| {
            Error::invalid(
                file,
                format!("prestress.shells[{i}].shell"),
                format!("shell patch {} does not exist", s.shell),
            )
        })?;
        for (acc, v) in slot.iter_mut().zip(s.tension.components()) {
            *acc += v;
        }
    }
    let axes: Vec<_> = (0..design.shells.len())
        .map(|p| patch_axes(design, p))
        .collect();
    let beams = mesh.beams.iter().map(|b| line_force[b.line]).collect();
    let shells = mesh
        .shell_elements()
        .map(|(patch_index, nodes)| {
            let force = patch_force[patch_index];
            if force == [0.0; 3] {
                return Ok(force);
            }
            let patch = &design.shells[patch_index];
            let material = &design.materials[&patch.material];
            let frame = match *nodes {
                [a, b, c, d] => ShellElement::new(
                    [a, b, c, d].map(|n| mesh.nodes[n]),
                    patch.thickness,
                    material,
                )
                .local_frame(),
                [a, b, c] => TriangleShellElement::new(
                    [a, b, c].map(|n| mesh.nodes[n]),
                    patch.thickness,
                    material,
                )
                .local_frame(),
                _ => unreachable!("shell elements have 3 or 4 nodes"),
            }
            .map_err(|source| Error::Element {
                file: file.to_string(),
                path: format!("shells[{patch_index}]"),
                source,
            })?;
            let (e1, e2) = if design.is_imported_patch(patch_index) {
                imported_axes(&frame.row(2).transpose())
            } else {
                axes[patch_index]
            };
            Ok(crate::element::geometric::membrane_force_in_frame(
                force,
                (&e1, &e2),
                &frame,
            ))
        })
        .collect::<Result<_, Error>>()?;
    Ok(ElementPrestress { beams, shells })
}
