//! Where a mode stores its energy: the share of its strain energy `½ φᵀKφ` and of its kinetic
//! energy `½ ω² φᵀMφ` held by each part of the model.
//!
//! Kinetic energy by part: the element kinetic energy of Nastran (`EKE`), Tₑ ∝ ½ φₑᵀMₑφₑ with
//! the element's consistent mass, and ½ (m|φ_u|² + Σ Iₖφ_θₖ²) for a point mass, summed over the
//! parts (`"part"` on beams, shells and point masses; unnamed point masses are
//! [`UNNAMED_POINT_MASSES`]). Every mass of the model is an element's or a point mass's, so the
//! shares add up to 1. Strain shares say which part a mode deforms, kinetic shares which part
//! moves: a flapping mode swings the wing (kinetic) against the drive spring (strain), and a
//! damping source acting on motion (component modal damping, dashpots) or on strain (loss
//! factors) weighs the one or the other.
//!
//! This is the element strain energy of Nastran (`ESE`) and Abaqus (`ELSE`) summed over the
//! parts a design names (`"part"` on beams, shells and springs; an actuator names its links,
//! compliant segment, drive and wing): for element e with global stiffness Kₑ and nodal motion
//! φₑ, Eₑ = ½ φₑᵀKₑφₑ; for a spring, E = ½ k (n·(φ₂ − φ₁))². The parts' energies add up to
//! ½ φᵀKφ = ½ω² of the mass-normalised mode, since supports, joints and rigid links store none.
//! Fractions tell a designer which component a mode exercises, and decide which modes are
//! mechanism modes (see [`super::MECHANISM_ENERGY_SHARE`]).
//!
//! Energies are summed in element order after a parallel map, so the fractions do not depend
//! on the thread count.

use std::collections::BTreeMap;

use nalgebra::{DVector, Vector3};
use rayon::prelude::*;

use crate::assembly::{with_beam_element, with_shell_element, with_triangle_element};
use crate::design::Design;
use crate::element::DOFS_PER_NODE;
use crate::error::Error;
use crate::mesh::Mesh;

/// Part name of the beams, shells and springs a design leaves unnamed.
pub const UNNAMED_BEAMS: &str = "beams";
/// See [`UNNAMED_BEAMS`].
pub const UNNAMED_SHELLS: &str = "shells";
/// See [`UNNAMED_BEAMS`].
pub const UNNAMED_SPRINGS: &str = "springs";
/// Part name of the point masses a design leaves unnamed.
pub const UNNAMED_POINT_MASSES: &str = "point masses";

/// Kinetic energy per unit ω² (½ φᵀM_pφ, J·s²/rad² for φᵀMφ = 1 kg) of every part, per mode;
/// `m_full` is the assembled mass on all nodal DOFs (used when one part holds all the mass).
pub fn kinetic_energy_by_part(
    design: &Design,
    mesh: &Mesh,
    m_full: &sprs::CsMat<f64>,
    shapes: &[Vec<f64>],
    file: &str,
) -> Result<Vec<BTreeMap<String, f64>>, Error> {
    let quadratic = |shape: &[f64]| {
        let mu = crate::modal::sp_mul(m_full, shape);
        0.5 * shape.iter().zip(&mu).map(|(a, b)| a * b).sum::<f64>()
    };
    if let Some(part) = only_mass_part(design) {
        return Ok(shapes
            .iter()
            .map(|shape| BTreeMap::from([(part.to_string(), quadratic(shape))]))
            .collect());
    }
    let mut by_part = element_energies_by_part(design, mesh, shapes, file, ElementMatrix::Mass)?;
    let mut add = |part: &str, e: &[f64]| add_energies(&mut by_part, part, e);
    for pm in &design.point_masses {
        let Some(node) = mesh.point_nodes[pm.point] else {
            continue;
        };
        let d = node * DOFS_PER_NODE;
        let e: Vec<f64> = shapes
            .iter()
            .map(|shape| {
                let translation: f64 = (0..3).map(|c| shape[d + c].powi(2)).sum();
                let rotation: f64 = pm.inertia.map_or(0.0, |i| {
                    (0..3).map(|c| i[c] * shape[d + 3 + c].powi(2)).sum()
                });
                0.5 * (pm.mass * translation + rotation)
            })
            .collect();
        add(pm.part.as_deref().unwrap_or(UNNAMED_POINT_MASSES), &e);
    }
    Ok(by_part)
}

/// Which element matrix an energy is formed with.
#[derive(Clone, Copy)]
enum ElementMatrix {
    /// Consistent mass: ½ φₑᵀMₑφₑ (kinetic energy per unit ω²).
    Mass,
    /// Stiffness: ½ φₑᵀKₑφₑ (strain energy).
    Stiffness,
}

/// ½ φₑᵀAₑφₑ of every beam, shell and triangle element (Aₑ its mass or stiffness), summed by
/// part per mode. Elements are mapped in parallel and summed in element order, so the sums do
/// not depend on the thread count.
fn element_energies_by_part(
    design: &Design,
    mesh: &Mesh,
    shapes: &[Vec<f64>],
    file: &str,
    matrix: ElementMatrix,
) -> Result<Vec<BTreeMap<String, f64>>, Error> {
    let energies = |nodes: &[usize], a: &[f64], size: usize| -> Vec<f64> {
        let a = nalgebra::DMatrixView::from_slice(a, size, size);
        shapes
            .iter()
            .map(|shape| {
                let u = DVector::from_iterator(
                    size,
                    nodes.iter().flat_map(|&n| {
                        shape[n * DOFS_PER_NODE..(n + 1) * DOFS_PER_NODE]
                            .iter()
                            .copied()
                    }),
                );
                0.5 * u.dot(&(a * &u))
            })
            .collect()
    };
    let beams: Vec<Result<Vec<f64>, Error>> = (0..mesh.beams.len())
        .into_par_iter()
        .map(|i| {
            with_beam_element(design, mesh, i, file, |el| {
                let a = match matrix {
                    ElementMatrix::Mass => el.consistent_mass()?,
                    ElementMatrix::Stiffness => el.stiffness()?,
                };
                Ok(energies(&mesh.beams[i].nodes, a.as_slice(), 12))
            })
        })
        .collect();
    let shells: Vec<Result<Vec<f64>, Error>> = (0..mesh.shells.len())
        .into_par_iter()
        .map(|i| {
            with_shell_element(design, mesh, i, file, |el| {
                let a = match matrix {
                    ElementMatrix::Mass => el.consistent_mass()?,
                    ElementMatrix::Stiffness => el.stiffness()?,
                };
                Ok(energies(&mesh.shells[i].nodes, a.as_slice(), 24))
            })
        })
        .collect();
    let triangles: Vec<Result<Vec<f64>, Error>> = (0..mesh.triangles.len())
        .into_par_iter()
        .map(|i| {
            with_triangle_element(design, mesh, i, file, |el| {
                let a = match matrix {
                    ElementMatrix::Mass => el.consistent_mass()?,
                    ElementMatrix::Stiffness => el.stiffness()?,
                };
                Ok(energies(&mesh.triangles[i].nodes, a.as_slice(), 18))
            })
        })
        .collect();
    let mut by_part: Vec<BTreeMap<String, f64>> = vec![BTreeMap::new(); shapes.len()];
    for (record, e) in mesh.beams.iter().zip(beams) {
        let part = design.beams[record.line].part.as_deref();
        add_energies(&mut by_part, part.unwrap_or(UNNAMED_BEAMS), &e?);
    }
    for (record, e) in mesh.shells.iter().zip(shells) {
        let part = design.shells[record.patch].part.as_deref();
        add_energies(&mut by_part, part.unwrap_or(UNNAMED_SHELLS), &e?);
    }
    for (record, e) in mesh.triangles.iter().zip(triangles) {
        let part = design.shells[record.patch].part.as_deref();
        add_energies(&mut by_part, part.unwrap_or(UNNAMED_SHELLS), &e?);
    }
    Ok(by_part)
}

/// Adds one feature's energy per mode to its part.
fn add_energies(by_part: &mut [BTreeMap<String, f64>], part: &str, e: &[f64]) {
    for (mode, &value) in by_part.iter_mut().zip(e) {
        *mode.entry(part.to_string()).or_insert(0.0) += value;
    }
}

/// The part name when every beam, shell and point mass belongs to the same one.
fn only_mass_part(design: &Design) -> Option<&str> {
    single_part(
        design,
        design
            .point_masses
            .iter()
            .map(|p| p.part.as_deref().unwrap_or(UNNAMED_POINT_MASSES)),
    )
}

/// The one part name shared by every beam, shell and `others` (the point masses or the
/// springs), if there is one.
fn single_part<'a>(design: &'a Design, others: impl Iterator<Item = &'a str>) -> Option<&'a str> {
    let mut names = (design
        .beams
        .iter()
        .map(|b| b.part.as_deref().unwrap_or(UNNAMED_BEAMS)))
    .chain(
        design
            .shells
            .iter()
            .map(|s| s.part.as_deref().unwrap_or(UNNAMED_SHELLS)),
    )
    .chain(others);
    let first = names.next()?;
    names.all(|n| n == first).then_some(first)
}

/// Strain energy (J per unit modal amplitude², i.e. for φᵀMφ = 1 kg) of every part, per mode.
/// `shapes` are full-DOF mode shapes (`6 × nodes` each), `k_full` the assembled stiffness on
/// all nodal DOFs.
pub fn strain_energy_by_part(
    design: &Design,
    mesh: &Mesh,
    k_full: &sprs::CsMat<f64>,
    shapes: &[Vec<f64>],
    file: &str,
) -> Result<Vec<BTreeMap<String, f64>>, Error> {
    // One part holds all the energy, ½φᵀKφ = ½λ for a mass-normalised mode: skip the second
    // pass over the elements (their stiffness was formed once already, in the assembly), which
    // would cost a large unlabelled mesh a fraction of its assembly time for a share of 1.
    if let Some(part) = only_part(design) {
        return Ok(shapes
            .iter()
            .map(|shape| {
                let ku = crate::modal::sp_mul(k_full, shape);
                let e: f64 = 0.5 * shape.iter().zip(&ku).map(|(a, b)| a * b).sum::<f64>();
                BTreeMap::from([(part.to_string(), e)])
            })
            .collect());
    }
    let mut by_part =
        element_energies_by_part(design, mesh, shapes, file, ElementMatrix::Stiffness)?;
    let mut add = |part: &str, e: &[f64]| add_energies(&mut by_part, part, e);
    for s in &design.springs {
        let Some((n, offset)) = s.axis_and_offset() else {
            continue;
        };
        let e: Vec<f64> = shapes
            .iter()
            .map(|shape| {
                let part = |p: usize| match mesh.point_nodes[p] {
                    Some(node) => {
                        let d = node * DOFS_PER_NODE + offset;
                        Vector3::new(shape[d], shape[d + 1], shape[d + 2])
                    }
                    None => Vector3::zeros(),
                };
                let stretch = match s.points.as_slice() {
                    [a, b] => n.dot(&(part(*b) - part(*a))),
                    [a] => n.dot(&part(*a)),
                    _ => 0.0,
                };
                0.5 * s.stiffness * stretch * stretch
            })
            .collect();
        add(s.part.as_deref().unwrap_or(UNNAMED_SPRINGS), &e);
    }
    Ok(by_part)
}

/// The part name when every beam, shell and spring belongs to the same one.
fn only_part(design: &Design) -> Option<&str> {
    single_part(
        design,
        design
            .springs
            .iter()
            .map(|s| s.part.as_deref().unwrap_or(UNNAMED_SPRINGS)),
    )
}

/// Each part's share of the total; all zero when the mode strains nothing (a rigid mode).
pub fn fractions(energy: &BTreeMap<String, f64>) -> BTreeMap<String, f64> {
    let total: f64 = energy.values().map(|e| e.max(0.0)).sum();
    energy
        .iter()
        .map(|(part, &e)| {
            let share = if total > 0.0 { e.max(0.0) / total } else { 0.0 };
            (part.clone(), share)
        })
        .collect()
}
