//! Global geometric (stress) stiffness `K_σ` from per-element prestress resultants.
//!
//! The element matrices of [`crate::element::geometric`] are scattered into the same
//! node-block pattern as K (element order, so the sum does not depend on the thread count) and
//! reduced by the same master–slave transformation, `K_σ,red = Tᵀ K_σ T`; supports, joints
//! and rigid links therefore act on `K + K_σ` exactly as on K.
//!
//! [`ElementPrestress`] is the plain data interface between a prestress source (an explicit
//! `prestress` section, or the static solution of `loads`) and this assembly.

use rayon::prelude::*;
use sprs::CsMat;

use super::scatter::{congruence, NodeBlockMatrix};
use super::{with_beam_element, with_shell_element, with_triangle_element, System};
use crate::design::Design;
use crate::element::geometric::{
    beam_geometric_stiffness, shell_geometric_stiffness, triangle_geometric_stiffness,
};
use crate::error::Error;
use crate::mesh::Mesh;

/// Prestress resultants per mesh element (the order of `Mesh::beams`, and of the shell
/// elements: `Mesh::shells` then `Mesh::triangles`, as [`Mesh::shell_element`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ElementPrestress {
    /// Axial force of each beam element, N, tension positive.
    pub beams: Vec<f64>,
    /// Membrane forces `[N₁₁, N₂₂, N₁₂]` of each shell element (quads, then triangles), N/m,
    /// tension positive, in the element frame: for a quad that of
    /// [`crate::element::shell::ShellElement::local_frame`] (e₁ bisecting the diagonals,
    /// e₂ = e₃ × e₁, e₃ the normal along the diagonals' cross product), for a triangle that
    /// of [`crate::element::shell_triangle::TriangleShellElement::local_frame`] (e₁ along
    /// edge 1→2).
    pub shells: Vec<[f64; 3]>,
}

impl ElementPrestress {
    /// No prestress on any element of `mesh`.
    pub fn zero(mesh: &Mesh) -> Self {
        Self {
            beams: vec![0.0; mesh.beams.len()],
            shells: vec![[0.0; 3]; mesh.shell_element_count()],
        }
    }

    /// The same state scaled by `factor` (a load factor).
    pub fn scaled(&self, factor: f64) -> Self {
        Self {
            beams: self.beams.iter().map(|n| n * factor).collect(),
            shells: self.shells.iter().map(|s| s.map(|v| v * factor)).collect(),
        }
    }

    /// The sum of two states on the same mesh.
    pub fn plus(&self, other: &Self) -> Self {
        Self {
            beams: self
                .beams
                .iter()
                .zip(&other.beams)
                .map(|(a, b)| a + b)
                .collect(),
            shells: self
                .shells
                .iter()
                .zip(&other.shells)
                .map(|(a, b)| [a[0] + b[0], a[1] + b[1], a[2] + b[2]])
                .collect(),
        }
    }

    /// True when some element is in compression: a beam with `N < 0`, or a shell whose
    /// smaller principal membrane force is negative (relative to the largest magnitude, so
    /// round-off does not count).
    pub fn has_compression(&self) -> bool {
        let scale = self
            .beams
            .iter()
            .map(|n| n.abs())
            .chain(self.shells.iter().flat_map(|s| s.map(f64::abs)))
            .fold(0.0, f64::max);
        let tiny = 1e-12 * scale;
        self.beams.iter().any(|&n| n < -tiny)
            || self.shells.iter().any(|&[a, b, c]| {
                let mean = 0.5 * (a + b);
                let radius = (0.25 * (a - b).powi(2) + c * c).sqrt();
                mean - radius < -tiny
            })
    }
}

/// Geometric stiffness on all nodal DOFs and reduced by the system's constraints.
#[derive(Debug, Clone)]
pub struct GeometricStiffness {
    /// `K_σ` on all nodal DOFs, CSC, both triangles.
    pub k_full: CsMat<f64>,
    /// `Tᵀ K_σ T`, CSC.
    pub k: CsMat<f64>,
}

/// Assembles `K_σ` of `prestress` on `mesh` and reduces it with `system`'s constraints.
pub fn assemble_geometric_stiffness(
    design: &Design,
    mesh: &Mesh,
    system: &System,
    prestress: &ElementPrestress,
    file: &str,
) -> Result<GeometricStiffness, Error> {
    assert_eq!(
        prestress.beams.len(),
        mesh.beams.len(),
        "one axial force per beam element"
    );
    assert_eq!(
        prestress.shells.len(),
        mesh.shell_element_count(),
        "one membrane force per shell element"
    );
    let mut kb = NodeBlockMatrix::new(
        mesh.node_count(),
        mesh.beams
            .iter()
            .map(|b| b.nodes.as_slice())
            .chain(mesh.shell_elements().map(|(_, nodes)| nodes)),
        1,
    )
    .map_err(|(needed, available)| {
        Error::invalid(
            file,
            "prestress",
            format!(
                "the geometric stiffness needs about {}, but only {} of memory is available: use fewer elements",
                crate::memory::format_bytes(needed),
                crate::memory::format_bytes(available)
            ),
        )
    })?;
    // Formed in parallel per batch (bounded memory), scattered in element order.
    for first in (0..mesh.beams.len()).step_by(super::ELEMENT_BATCH) {
        let batch = first..(first + super::ELEMENT_BATCH).min(mesh.beams.len());
        let mats: Vec<_> = batch
            .clone()
            .into_par_iter()
            .map(|i| match prestress.beams[i] {
                0.0 => Ok(None),
                n => with_beam_element(design, mesh, i, file, |el| beam_geometric_stiffness(el, n))
                    .map(Some),
            })
            .collect::<Result<_, Error>>()?;
        for (i, k) in batch.zip(&mats) {
            if let Some(k) = k {
                kb.add_element(&mesh.beams[i].nodes, k.as_slice());
            }
        }
    }
    for first in (0..mesh.shells.len()).step_by(super::ELEMENT_BATCH) {
        let batch = first..(first + super::ELEMENT_BATCH).min(mesh.shells.len());
        let mats: Vec<_> = batch
            .clone()
            .into_par_iter()
            .map(|i| {
                let n = prestress.shells[i];
                if n == [0.0; 3] {
                    return Ok(None);
                }
                with_shell_element(design, mesh, i, file, |el| shell_geometric_stiffness(el, n))
                    .map(Some)
            })
            .collect::<Result<_, Error>>()?;
        for (i, k) in batch.zip(&mats) {
            if let Some(k) = k {
                kb.add_element(&mesh.shells[i].nodes, k.as_slice());
            }
        }
    }
    let nq = mesh.shells.len();
    for first in (0..mesh.triangles.len()).step_by(super::ELEMENT_BATCH) {
        let batch = first..(first + super::ELEMENT_BATCH).min(mesh.triangles.len());
        let mats: Vec<_> = batch
            .clone()
            .into_par_iter()
            .map(|i| {
                let n = prestress.shells[nq + i];
                if n == [0.0; 3] {
                    return Ok(None);
                }
                with_triangle_element(design, mesh, i, file, |el| {
                    triangle_geometric_stiffness(el, n)
                })
                .map(Some)
            })
            .collect::<Result<_, Error>>()?;
        for (i, k) in batch.zip(&mats) {
            if let Some(k) = k {
                kb.add_element(&mesh.triangles[i].nodes, k.as_slice());
            }
        }
    }
    let k_full = kb.into_csc();
    let k = congruence(&k_full, &system.reduction.t);
    Ok(GeometricStiffness { k_full, k })
}

/// `a + b` for two CSC matrices of the same shape (both triangles stored).
pub fn sum(a: &CsMat<f64>, b: &CsMat<f64>) -> CsMat<f64> {
    let s = a + b;
    if s.is_csc() {
        s
    } else {
        s.to_csc()
    }
}
