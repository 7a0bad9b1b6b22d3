//! Global assembly: element matrices scattered into sparse K and M, then constrained.
//!
//! Element matrices are formed in parallel (rayon) and scattered in element order into a
//! node-block sparsity pattern ([`scatter`]), so the assembled matrices do not depend on the
//! thread count. Both triangles are stored, exact zeros dropped. Point masses add
//! translational mass and optional rotary inertia; springs add `k n nᵀ` blocks on translations
//! or rotations. Supports, joints and rigid links are then eliminated exactly ([`constraints`])
//! to give the reduced `Tᵀ K T`, `Tᵀ M T`. A static analysis without gravity needs no mass
//! matrix: [`assemble_stiffness`] forms K alone and sums the total mass from the element
//! masses.

pub mod component_modes;
pub mod constraints;
pub mod damping;
pub mod geometric;
pub mod scatter;

use nalgebra::{SMatrix, Vector3};
use rayon::prelude::*;
use sprs::CsMat;

use crate::design::{Design, Joint, SectionSpec};
use crate::element::beam::BeamElement;
use crate::element::section::BeamSection;
use crate::element::shell::ShellElement;
use crate::element::shell_triangle::TriangleShellElement;
use crate::element::{ElementError, DOFS_PER_NODE};
use crate::error::Error;
use crate::mesh::Mesh;

use constraints::{ConstraintEquation, Reduction};
use scatter::{congruence, NodeBlockMatrix};

/// Global matrices of a meshed design, before and after constraints.
#[derive(Debug, Clone)]
pub struct System {
    /// Stiffness on all nodal DOFs (N/m, N·m/rad, …), CSC, both triangles.
    pub k_full: CsMat<f64>,
    /// Mass on all nodal DOFs (kg, kg·m²), CSC, both triangles.
    pub m_full: CsMat<f64>,
    /// `u = T q`.
    pub reduction: Reduction,
    /// `Tᵀ K T`, CSC.
    pub k: CsMat<f64>,
    /// `Tᵀ M T`, CSC.
    pub m: CsMat<f64>,
}

impl SectionSpec {
    /// Cross-section properties for a material of Poisson's ratio `poisson_ratio` (the
    /// Timoshenko shear factors depend on it).
    pub fn properties(&self, poisson_ratio: f64) -> Result<BeamSection, ElementError> {
        match *self {
            SectionSpec::Rectangle { width, height } => {
                BeamSection::rectangle(width, height, poisson_ratio)
            }
            SectionSpec::Circle { diameter } => BeamSection::circle(diameter, poisson_ratio),
            SectionSpec::Tube {
                outer_diameter,
                inner_diameter,
            } => BeamSection::tube(outer_diameter, inner_diameter, poisson_ratio),
            SectionSpec::General {
                area,
                iy,
                iz,
                j,
                shear_factor,
                ..
            } => BeamSection::general(area, iy, iz, j, shear_factor),
        }
    }
}

/// Elements formed in parallel per batch, then scattered in element order: bounds the memory
/// held in element matrices (one buffer of this many element pairs, reused by every batch:
/// 9.4 MB for 24-DOF shells) while keeping the sum independent of the thread count.
const ELEMENT_BATCH: usize = 1024;

/// Forms the stiffness and mass of elements `0..count` (`form`) in parallel batches and adds
/// them to `kb` and `mb` on the element's nodes (`nodes`), in element order. Without `mb` the
/// element masses are not scattered: their translational mass `eₓᵀ Mₑ eₓ` is summed instead
/// (in element order) and returned (0 with `mb`).
fn scatter_elements<'m, const N: usize>(
    kb: &mut NodeBlockMatrix,
    mut mb: Option<&mut NodeBlockMatrix>,
    count: usize,
    nodes: impl Fn(usize) -> &'m [usize] + Sync,
    form: impl Fn(usize) -> Result<(SMatrix<f64, N, N>, SMatrix<f64, N, N>), Error> + Sync,
) -> Result<f64, Error> {
    let mut translational_mass = 0.0;
    let mut buffer = vec![(SMatrix::zeros(), SMatrix::zeros()); ELEMENT_BATCH.min(count)];
    for first in (0..count).step_by(ELEMENT_BATCH) {
        let batch = first..(first + ELEMENT_BATCH).min(count);
        let mats = &mut buffer[..batch.len()];
        mats.par_iter_mut()
            .enumerate()
            .try_for_each(|(offset, slot)| -> Result<(), Error> {
                *slot = form(first + offset)?;
                Ok(())
            })?;
        let mats = &*mats;
        let scatter_k = |kb: &mut NodeBlockMatrix| {
            for (i, (k, _)) in batch.clone().zip(mats) {
                kb.add_element(nodes(i), k.as_slice());
            }
        };
        match mb.as_deref_mut() {
            // K and M are scattered side by side, each in element order.
            Some(mb) => {
                rayon::join(
                    || scatter_k(kb),
                    || {
                        for (i, (_, m)) in batch.clone().zip(mats) {
                            mb.add_element(nodes(i), m.as_slice());
                        }
                    },
                );
            }
            None => {
                scatter_k(kb);
                for (_, m) in mats {
                    translational_mass += x_translational_mass(m);
                }
            }
        }
    }
    Ok(translational_mass)
}

/// `eₓᵀ Mₑ eₓ` of an element mass matrix on 6-DOF nodes: the sum of its x–x entries.
fn x_translational_mass<const N: usize>(m: &SMatrix<f64, N, N>) -> f64 {
    let mut sum = 0.0;
    for b in (0..N).step_by(DOFS_PER_NODE) {
        for a in (0..N).step_by(DOFS_PER_NODE) {
            sum += m[(a, b)];
        }
    }
    sum
}

/// Assembles and constrains a meshed design.
pub fn assemble(design: &Design, mesh: &Mesh, file: &str) -> Result<System, Error> {
    let (system, _) = assemble_matrices(design, mesh, file, true)?;
    check_null_dofs(&system, mesh, design, file)?;
    Ok(system)
}

/// The stiffness alone, for a static analysis without gravity: K and `Tᵀ K T` as in
/// [`assemble`], the mass matrices left empty (no entries, the right shapes), and the total
/// translational mass `eₓᵀ M eₓ` (kg) summed from the element masses and point masses instead.
/// `None` when some reduced DOF has no stiffness: whether a mass holds it, and so which error
/// applies, takes the assembled mass ([`assemble`]).
pub fn assemble_stiffness(
    design: &Design,
    mesh: &Mesh,
    file: &str,
) -> Result<Option<(System, f64)>, Error> {
    let (system, mass) = assemble_matrices(design, mesh, file, false)?;
    let kd = diagonal(&system.k);
    let kmax = kd.iter().cloned().fold(0.0, f64::max);
    if kd.iter().any(|&kq| kq <= 1e-14 * kmax) {
        return Ok(None);
    }
    Ok(Some((system, mass)))
}

/// [`assemble`] without its null-DOF check; without `with_mass`, [`assemble_stiffness`]'s
/// empty mass matrices and the summed translational mass (0 with the mass).
fn assemble_matrices(
    design: &Design,
    mesh: &Mesh,
    file: &str,
    with_mass: bool,
) -> Result<(System, f64), Error> {
    let n = mesh.node_count() * DOFS_PER_NODE;
    let spring_nodes: Vec<Vec<usize>> = design
        .springs
        .iter()
        .map(|s| {
            s.points
                .iter()
                .map(|&p| mesh.point_nodes[p].expect("used point"))
                .collect()
        })
        .collect();
    // K and M on this pattern, and their compressed copies (at most as large again).
    let mut kb = NodeBlockMatrix::new(
        mesh.node_count(),
        mesh.beams
            .iter()
            .map(|b| b.nodes.as_slice())
            .chain(mesh.shells.iter().map(|s| s.nodes.as_slice()))
            .chain(mesh.triangles.iter().map(|t| t.nodes.as_slice()))
            .chain(spring_nodes.iter().map(|v| v.as_slice())),
        if with_mass { 4 } else { 2 },
    )
    .map_err(|(needed, available)| {
        Error::invalid(
            file,
            if mesh.shells.is_empty() && mesh.triangles.is_empty() {
                "beams"
            } else {
                "shells"
            },
            format!(
                "the mesh of {} nodes needs about {} for its stiffness and mass matrices, but only {} of memory is available: use fewer elements",
                mesh.node_count(),
                crate::memory::format_bytes(needed),
                crate::memory::format_bytes(available)
            ),
        )
    })?;
    let mut mb = with_mass.then(|| kb.zeros_like());

    let mut translational_mass = scatter_elements(
        &mut kb,
        mb.as_mut(),
        mesh.beams.len(),
        |i| &mesh.beams[i].nodes,
        |i| {
            with_beam_element(design, mesh, i, file, |el| {
                Ok((el.stiffness()?, el.consistent_mass()?))
            })
        },
    )?;
    translational_mass += scatter_elements(
        &mut kb,
        mb.as_mut(),
        mesh.shells.len(),
        |i| &mesh.shells[i].nodes,
        |i| {
            with_shell_element(design, mesh, i, file, |el| {
                Ok((el.stiffness()?, el.consistent_mass()?))
            })
        },
    )?;

    translational_mass += scatter_elements(
        &mut kb,
        mb.as_mut(),
        mesh.triangles.len(),
        |i| &mesh.triangles[i].nodes,
        |i| {
            with_triangle_element(design, mesh, i, file, |el| {
                Ok((el.stiffness()?, el.consistent_mass()?))
            })
        },
    )?;

    for pm in &design.point_masses {
        let node = mesh.point_nodes[pm.point].expect("used point");
        let Some(mb) = mb.as_mut() else {
            translational_mass += pm.mass;
            continue;
        };
        for c in 0..3 {
            let d = node * DOFS_PER_NODE + c;
            mb.add(d, d, pm.mass);
        }
        if let Some(inertia) = pm.inertia {
            for (c, &i) in inertia.iter().enumerate() {
                let d = node * DOFS_PER_NODE + 3 + c;
                mb.add(d, d, i);
            }
        }
    }
    for (s, nodes) in design.springs.iter().zip(&spring_nodes) {
        let Some((axis, offset)) = s.axis_and_offset() else {
            unreachable!("validated: a spring has an axis")
        };
        let signs = [1.0, -1.0];
        for (a, &na) in nodes.iter().enumerate() {
            for (b, &nb) in nodes.iter().enumerate() {
                for r in 0..3 {
                    for c in 0..3 {
                        let v = signs[a] * signs[b] * s.stiffness * axis[r] * axis[c];
                        kb.add(
                            na * DOFS_PER_NODE + offset + r,
                            nb * DOFS_PER_NODE + offset + c,
                            v,
                        );
                    }
                }
            }
        }
    }
    let (k_full, m_full) = match mb {
        Some(mb) => rayon::join(|| kb.into_csc(), || mb.into_csc()),
        None => (kb.into_csc(), empty_csc(n)),
    };

    let equations = constraint_equations(design, mesh, file)?;
    let reduction = constraints::eliminate(n, &equations);
    if reduction.reduced_dofs() == 0 {
        return Err(Error::invalid(
            file,
            "supports",
            "every degree of freedom is fixed: there is nothing left to vibrate",
        ));
    }
    let (k, m) = if with_mass {
        rayon::join(
            || congruence(&k_full, &reduction.t),
            || congruence(&m_full, &reduction.t),
        )
    } else {
        (
            congruence(&k_full, &reduction.t),
            empty_csc(reduction.reduced_dofs()),
        )
    };
    let system = System {
        k_full,
        m_full,
        reduction,
        k,
        m,
    };
    Ok((system, if with_mass { 0.0 } else { translational_mass }))
}

/// An `n × n` CSC matrix without entries.
fn empty_csc(n: usize) -> CsMat<f64> {
    CsMat::new_csc((n, n), vec![0; n + 1], Vec::new(), Vec::new())
}

/// Runs `f` on the element of mesh beam `index`; element errors name the design's beam line.
pub(crate) fn with_beam_element<R>(
    design: &Design,
    mesh: &Mesh,
    index: usize,
    file: &str,
    f: impl FnOnce(&BeamElement) -> Result<R, ElementError>,
) -> Result<R, Error> {
    let b = &mesh.beams[index];
    let line = &design.beams[b.line];
    let material = &design.materials[&line.material];
    let section = design.sections[&line.section]
        .properties(material.poisson_ratio)
        .map_err(|source| Error::Element {
            file: file.to_string(),
            path: format!("sections.{}", line.section),
            source,
        })?;
    let el = BeamElement {
        x1: mesh.nodes[b.nodes[0]],
        x2: mesh.nodes[b.nodes[1]],
        orientation: b.orientation,
        section: &section,
        material,
    };
    f(&el).map_err(|source| Error::Element {
        file: file.to_string(),
        path: format!("beams[{}]", b.line),
        source,
    })
}

/// Runs `f` on the element of mesh shell `index`; element errors name the design's patch.
pub(crate) fn with_shell_element<R>(
    design: &Design,
    mesh: &Mesh,
    index: usize,
    file: &str,
    f: impl FnOnce(&ShellElement) -> Result<R, ElementError>,
) -> Result<R, Error> {
    let s = &mesh.shells[index];
    let patch = &design.shells[s.patch];
    let el = ShellElement {
        x: s.nodes.map(|i| mesh.nodes[i]),
        thickness: patch.thickness,
        material: &design.materials[&patch.material],
    };
    f(&el).map_err(|source| Error::Element {
        file: file.to_string(),
        path: format!("shells[{}]", s.patch),
        source,
    })
}

/// Runs `f` on the element of mesh triangle `index`; element errors name the design's patch.
pub(crate) fn with_triangle_element<R>(
    design: &Design,
    mesh: &Mesh,
    index: usize,
    file: &str,
    f: impl FnOnce(&TriangleShellElement) -> Result<R, ElementError>,
) -> Result<R, Error> {
    let t = &mesh.triangles[index];
    let patch = &design.shells[t.patch];
    let el = TriangleShellElement {
        x: t.nodes.map(|i| mesh.nodes[i]),
        thickness: patch.thickness,
        material: &design.materials[&patch.material],
    };
    f(&el).map_err(|source| Error::Element {
        file: file.to_string(),
        path: format!("shells[{}]", t.patch),
        source,
    })
}

/// Joints and rigid links first, then supports (so a support on a slave DOF lands on its
/// master).
pub(crate) fn constraint_equations(
    design: &Design,
    mesh: &Mesh,
    file: &str,
) -> Result<Vec<ConstraintEquation>, Error> {
    let node = |p: usize| mesh.point_nodes[p].expect("used point");
    let mut eqs = Vec::new();
    for j in &design.joints {
        match j {
            Joint::Revolute { points, axis, .. } => eqs.extend(constraints::revolute_joint(
                node(points[0]),
                node(points[1]),
                &Vector3::new(axis[0], axis[1], axis[2]),
            )),
        }
    }
    for l in &design.rigid_links {
        let (a, b) = (node(l.points[0]), node(l.points[1]));
        eqs.extend(constraints::rigid_link(
            a,
            b,
            &(mesh.nodes[b] - mesh.nodes[a]),
        ));
    }
    for (i, s) in design.supports.iter().enumerate() {
        let nodes = mesh.select(design, &s.at, file, &format!("supports[{i}]"))?;
        for n in nodes {
            for d in &s.fixed {
                eqs.push(constraints::support(n * DOFS_PER_NODE + d.index()));
            }
        }
    }
    Ok(eqs)
}

/// A reduced DOF with neither stiffness nor mass makes `K − σM` singular for every σ: name it.
fn check_null_dofs(system: &System, mesh: &Mesh, design: &Design, file: &str) -> Result<(), Error> {
    let kd = diagonal(&system.k);
    let md = diagonal(&system.m);
    let kmax = kd.iter().cloned().fold(0.0, f64::max);
    let mmax = md.iter().cloned().fold(0.0, f64::max);
    for (q, (&kq, &mq)) in kd.iter().zip(&md).enumerate() {
        if kq <= 1e-14 * kmax && mq <= 1e-14 * mmax {
            let full = system.reduction.master_dofs[q];
            let node = full / DOFS_PER_NODE;
            let dof = ["ux", "uy", "uz", "rx", "ry", "rz"][full % DOFS_PER_NODE];
            let at = mesh.point_nodes.iter().position(|&p| p == Some(node));
            let p = mesh.nodes[node];
            let whom = match at {
                Some(pt) => format!("point {pt}"),
                None => format!("the mesh node at [{}, {}, {}]", p.x, p.y, p.z),
            };
            let _ = design;
            return Err(Error::invalid(
                file,
                "supports",
                format!(
                    "DOF {dof} of {whom} has neither stiffness nor mass (e.g. a point held only by a spring, or a rotation no element resists): support it, or give it an element or rotary inertia"
                ),
            ));
        }
    }
    Ok(())
}

/// Diagonal of a square sprs matrix.
pub fn diagonal(a: &CsMat<f64>) -> Vec<f64> {
    let mut d = vec![0.0; a.rows()];
    for (j, col) in a.outer_iterator().enumerate() {
        for (i, v) in col.iter() {
            if i == j {
                d[i] += *v;
            }
        }
    }
    d
}
