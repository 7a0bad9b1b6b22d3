//! Stress recovery from a static displacement field.
//!
//! - Beams: section forces (N, Vy, Vz, T, My, Mz) at both ends of every element, in the element
//!   frame, from `k_e u_e` minus the element's consistent loads of the distributed loads along
//!   it (its weight `M_e g̃` and its line loads), which makes them the exact end forces of the
//!   Timoshenko element. Extreme-fibre axial stress `|σ_xx|` from axial force and biaxial
//!   bending: rectangle `|N|/A + |My| (h/2)/Iy + |Mz| (w/2)/Iz` (the corner, exact); circle and
//!   tube `|N|/A + √(My² + Mz²) R/I` (exact: the extreme fibre lies along the resultant
//!   moment); general section with `c_y`, `c_z`: the rectangle formula (exact for sections
//!   with a corner at both extremes, an upper bound otherwise); without them, none.
//! - Shells: membrane forces and bending moments at each element's centroid
//!   ([`ShellElement::stress_resultants`](crate::element::shell::ShellElement::stress_resultants),
//!   [`TriangleShellElement::stress_resultants`](crate::element::shell_triangle::TriangleShellElement::stress_resultants)
//!   for the 3-node shell),
//!   surface stresses `σ = N/h ± 6M/h²` on the top (`+e3`) and bottom faces and their von Mises
//!   stress `√(σ₁₁² − σ₁₁σ₂₂ + σ₂₂² + 3σ₁₂²)` (plane stress).
//!
//! [`element_resultants`] gives the per-element prestress state for the geometric stiffness.

use nalgebra::Vector3;
use rayon::prelude::*;

use crate::assembly::{with_beam_element, with_shell_element, with_triangle_element};
use crate::design::{Design, SectionSpec};
use crate::element::beam::SectionForces;
use crate::element::shell::ShellResultants;
use crate::element::DOFS_PER_NODE;
use crate::error::Error;
use crate::mesh::Mesh;

use super::load_vector::LoadVector;

/// Recovered state of one beam element.
#[derive(Debug, Clone, PartialEq)]
pub struct BeamElementState {
    /// Section forces at node 1 and node 2 (element frame).
    pub ends: [SectionForces; 2],
    /// Largest extreme-fibre |σ_xx| at either end (Pa), if the section's fibre distances are
    /// known.
    pub max_stress: Option<f64>,
    /// End (0 or 1) of `max_stress`, else of the larger bending moment.
    pub critical_end: usize,
}

/// Recovered state of one shell element (element frame, centroid).
#[derive(Debug, Clone, PartialEq)]
pub struct ShellElementState {
    /// `[N11, N22, N12]`, N/m.
    pub membrane: [f64; 3],
    /// `[M11, M22, M12]`, N·m/m.
    pub bending: [f64; 3],
    /// Von Mises stress on the top (`+e3`) and bottom faces, Pa.
    pub von_mises: [f64; 2],
    /// Centroid of the element's nodes, m.
    pub centroid: Vector3<f64>,
}

/// Resultant bending moment `√(My² + Mz²)`.
pub fn bending_resultant(f: &SectionForces) -> f64 {
    f.my.hypot(f.mz)
}

/// Largest absolute principal value of a symmetric 2 × 2 tensor `[a11, a22, a12]`.
pub fn principal_magnitude(t: &[f64; 3]) -> f64 {
    let mean = 0.5 * (t[0] + t[1]);
    let radius = (0.5 * (t[0] - t[1])).hypot(t[2]);
    mean.abs() + radius
}

fn von_mises(s: [f64; 3]) -> f64 {
    (s[0] * s[0] - s[0] * s[1] + s[1] * s[1] + 3.0 * s[2] * s[2])
        .max(0.0)
        .sqrt()
}

/// Extreme-fibre stress of a section under `f`, if its fibre distances are known.
fn fibre_stress(spec: &SectionSpec, area: f64, iy: f64, iz: f64, f: &SectionForces) -> Option<f64> {
    let axial = f.n.abs() / area;
    let rect = |cy: f64, cz: f64| axial + f.my.abs() * cz / iy + f.mz.abs() * cy / iz;
    match *spec {
        SectionSpec::Rectangle { width, height } => Some(rect(width / 2.0, height / 2.0)),
        SectionSpec::Circle { diameter } => {
            Some(axial + bending_resultant(f) * diameter / 2.0 / iy)
        }
        SectionSpec::Tube { outer_diameter, .. } => {
            Some(axial + bending_resultant(f) * outer_diameter / 2.0 / iy)
        }
        SectionSpec::General { c_y, c_z, .. } => match (c_y, c_z) {
            (Some(cy), Some(cz)) => Some(rect(cy, cz)),
            _ => None,
        },
    }
}

/// Element displacement vector from the full field.
fn gather<const N: usize>(nodes: &[usize], u: &[f64]) -> [f64; N] {
    let mut out = [0.0; N];
    for (k, &node) in nodes.iter().enumerate() {
        out[DOFS_PER_NODE * k..DOFS_PER_NODE * (k + 1)]
            .copy_from_slice(&u[node * DOFS_PER_NODE..(node + 1) * DOFS_PER_NODE]);
    }
    out
}

/// Section forces and fibre stresses of every mesh beam element.
pub fn beam_states(
    design: &Design,
    mesh: &Mesh,
    u: &[f64],
    loads: &LoadVector,
    gravity: Option<[f64; 3]>,
    file: &str,
) -> Result<Vec<BeamElementState>, Error> {
    (0..mesh.beams.len())
        .into_par_iter()
        .map(|e| {
            let rec = &mesh.beams[e];
            let line = &design.beams[rec.line];
            let spec = &design.sections[&line.section];
            with_beam_element(design, mesh, e, file, |el| {
                let mut along = el.uniform_load_local(&loads.beam_line_load[e])?;
                if let Some(g) = gravity {
                    // The element's share of M g̃, in local coordinates.
                    let t = el.transformation()?;
                    let mut g12 = nalgebra::SVector::<f64, 12>::zeros();
                    for (k, &gk) in g.iter().enumerate() {
                        g12[k] = gk;
                        g12[6 + k] = gk;
                    }
                    let w = el.local_consistent_mass()? * (t * g12);
                    for (a, wi) in along.iter_mut().zip(w.iter()) {
                        *a += wi;
                    }
                }
                let ends = el.section_forces(&gather::<12>(&rec.nodes, u), &along)?;
                let s = el.section;
                let stresses = ends.map(|f| fibre_stress(spec, s.area, s.iy, s.iz, &f));
                let (max_stress, critical_end) = match stresses {
                    [Some(a), Some(b)] => {
                        if b > a {
                            (Some(b), 1)
                        } else {
                            (Some(a), 0)
                        }
                    }
                    _ => {
                        let end =
                            usize::from(bending_resultant(&ends[1]) > bending_resultant(&ends[0]));
                        (None, end)
                    }
                };
                Ok(BeamElementState {
                    ends,
                    max_stress,
                    critical_end,
                })
            })
        })
        .collect()
}

/// Membrane forces, moments and surface von Mises stresses of every mesh shell element, in
/// the order of [`Mesh::shell_element`] (quads, then triangles).
pub fn shell_states(
    design: &Design,
    mesh: &Mesh,
    u: &[f64],
    file: &str,
) -> Result<Vec<ShellElementState>, Error> {
    let nq = mesh.shells.len();
    (0..mesh.shell_element_count())
        .into_par_iter()
        .map(|e| {
            let (patch, nodes) = mesh.shell_element(e);
            let h = design.shells[patch].thickness;
            let r: ShellResultants = if e < nq {
                with_shell_element(design, mesh, e, file, |el| {
                    el.stress_resultants(&gather::<24>(nodes, u))
                })?
            } else {
                with_triangle_element(design, mesh, e - nq, file, |el| {
                    el.stress_resultants(&gather::<18>(nodes, u))
                })?
            };
            let surface = |sign: f64| -> [f64; 3] {
                std::array::from_fn(|k| r.membrane[k] / h + sign * 6.0 * r.bending[k] / (h * h))
            };
            Ok(ShellElementState {
                membrane: r.membrane,
                bending: r.bending,
                von_mises: [von_mises(surface(1.0)), von_mises(surface(-1.0))],
                centroid: nodes.iter().map(|&n| mesh.nodes[n]).sum::<Vector3<f64>>()
                    / nodes.len() as f64,
            })
        })
        .collect()
}

/// Per-element stress resultants of a static state, the prestress of a geometric stiffness.
#[derive(Debug, Clone, PartialEq)]
pub struct ElementResultants {
    /// Axial force of each mesh beam element (N, tension positive): the mean of its two end
    /// values (they differ only by an axial distributed load).
    pub beam_axial_force: Vec<f64>,
    /// `[N11, N22, N12]` (N/m) of each mesh shell element (quads, then triangles) at its
    /// centroid, in the element frame (see
    /// [`ElementPrestress::shells`](crate::assembly::geometric::ElementPrestress::shells)).
    pub shell_membrane_force: Vec<[f64; 3]>,
}

/// Stress resultants per element from the full displacement field `u` (`6 × nodes`) of the
/// static solution of `design.loads` on `mesh`: the consistent loads of the design's
/// distributed loads on each beam element (weight and line loads) are removed from its end
/// forces, as in [`beam_states`]. Errors: a load key that does not fit the mesh (as for
/// [`super::solve`]), a `u` of the wrong length.
pub fn element_resultants(
    design: &Design,
    mesh: &Mesh,
    u: &[f64],
    file: &str,
) -> Result<ElementResultants, Error> {
    if u.len() != mesh.node_count() * DOFS_PER_NODE {
        return Err(Error::invalid(
            file,
            "loads",
            format!(
                "the displacement field has {} values for a mesh of {} nodes",
                u.len(),
                mesh.node_count()
            ),
        ));
    }
    let loads = design.loads.clone().unwrap_or_default();
    // Only the line loads per beam element are needed here: gravity enters through the
    // element mass below, so the full mass matrix is not assembled.
    let empty = sprs::CsMat::<f64>::zero((u.len(), u.len())).to_csc();
    let no_gravity = crate::design::loads::Loads {
        gravity: None,
        ..loads.clone()
    };
    let lv = super::load_vector::load_vector(design, &no_gravity, mesh, &empty, file)?;
    let beams = beam_states(design, mesh, u, &lv, loads.gravity, file)?;
    let shells = shell_states(design, mesh, u, file)?;
    Ok(ElementResultants {
        beam_axial_force: beams
            .iter()
            .map(|b| 0.5 * (b.ends[0].n + b.ends[1].n))
            .collect(),
        shell_membrane_force: shells.iter().map(|s| s.membrane).collect(),
    })
}
