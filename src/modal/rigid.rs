//! Telling rigid-body and mechanism modes from elastic ones, by geometry rather than by the size
//! of ω².
//!
//! A threshold on λ = ω² cannot work for the structures flapmodal is for: an untensioned
//! membrane wing on a carbon spar has genuine modes below 1 Hz while the spar's axial stiffness
//! puts the top of the spectrum near 10¹² rad²/s², so λ₁/λ_max ≈ 10⁻¹³ — the level at which
//! round-off leaves a rigid mode's ω². Instead each element's nodal motion is split into its
//! best-fit rigid motion (translation + rotation, rotations weighted by the element size) and a
//! remainder, and each spring's stretch is compared with its nodes' motion. A mode whose largest
//! relative deformation stays below [`RIGID_DEFORMATION_RATIO`] strains nothing: it is a
//! rigid-body or mechanism mode. For elastic modes the most deformed element deforms by about
//! (element size / wavelength)², far above round-off even on very fine meshes.

use nalgebra::{Matrix6, Vector3, Vector6};

use crate::design::Design;
use crate::element::DOFS_PER_NODE;
use crate::mesh::Mesh;

/// Largest relative element (or spring) deformation of a mode still called rigid. Round-off
/// in a computed rigid mode sits near 1e-12 to 1e-9; the most deformed element of an elastic
/// mode on a mesh with up to ~10³ elements per wavelength exceeds 1e-6.
pub const RIGID_DEFORMATION_RATIO: f64 = 3e-8;

/// Largest prestress energy `qᵀ K_σ q` of a mass-normalised mode, relative to the scale
/// `‖K_σ‖_F / ‖M‖_F`, of a motion still called rigid. A self-equilibrated prestress gives a
/// rigid motion round-off (~1e-15); dead-load-like prestress resists a rotation of a body of
/// n elements across with about 12/n² of the scale (a free tensioned square membrane:
/// ω² = 12 T/(ρ h a²)), far above it.
pub const RIGID_PRESTRESS_RATIO: f64 = 1e-9;

/// `|qᵀ K_σ q| / scale` for a reduced mode `q` (0 when the scale is 0).
pub fn prestress_energy_ratio(k_sigma: &sprs::CsMat<f64>, q: &[f64], scale: f64) -> f64 {
    if scale <= 0.0 {
        return 0.0;
    }
    let energy: f64 = k_sigma.iter().map(|(v, (i, j))| q[i] * v * q[j]).sum();
    energy.abs() / scale
}

/// The largest relative deformation of any element or spring in the full-DOF `shape`.
pub fn deformation_ratio(design: &Design, mesh: &Mesh, shape: &[f64]) -> f64 {
    // Element deformation is measured against the largest element motion of the mode, not
    // each element's own: an element left still by a mechanism mode moves by round-off only,
    // and that noise is no rigid motion of its own (a hinge at a shell corner was reported as
    // an elastic mode at 0 Hz).
    let (mut max_residual, mut max_total): (f64, f64) = (0.0, 0.0);
    let mut nodes_buf: Vec<usize> = Vec::with_capacity(4);
    let elements = mesh
        .beams
        .iter()
        .map(|b| &b.nodes[..])
        .chain(mesh.shell_elements().map(|(_, nodes)| nodes));
    for nodes in elements {
        nodes_buf.clear();
        nodes_buf.extend_from_slice(nodes);
        let (residual, total) = element_ratio(mesh, &nodes_buf, shape);
        max_residual = max_residual.max(residual);
        max_total = max_total.max(total);
    }
    let mut worst: f64 = if max_total > 0.0 {
        (max_residual / max_total).sqrt()
    } else {
        0.0
    };
    for s in &design.springs {
        let Some((n, offset)) = s.axis_and_offset() else {
            continue;
        };
        let part = |p: usize| {
            let node = mesh.point_nodes[p].expect("used point");
            let d = node * DOFS_PER_NODE + offset;
            Vector3::new(shape[d], shape[d + 1], shape[d + 2])
        };
        let ua = part(s.points[0]);
        let ub = if s.points.len() == 2 {
            part(s.points[1])
        } else {
            Vector3::zeros()
        };
        let motion = ua.norm() + ub.norm();
        if motion > 0.0 {
            worst = worst.max((n.dot(&(ub - ua))).abs() / motion);
        }
    }
    worst
}

/// Squared norms of the non-rigid part of one element's nodal motion and of the motion itself.
fn element_ratio(mesh: &Mesh, nodes: &[usize], shape: &[f64]) -> (f64, f64) {
    let centre = nodes.iter().map(|&n| mesh.nodes[n]).sum::<Vector3<f64>>() / nodes.len() as f64;
    let size = nodes
        .iter()
        .map(|&n| (mesh.nodes[n] - centre).norm())
        .fold(0.0, f64::max);
    if size <= 0.0 {
        return (0.0, 0.0);
    }
    // Unknowns p = (t, ω·size); rows: u_i = t + (ω·size) × (r_i/size), size·θ_i = ω·size.
    let mut normal = Matrix6::<f64>::zeros();
    let mut rhs = Vector6::<f64>::zeros();
    let mut total = 0.0;
    let mut rows: Vec<([f64; 6], f64)> = Vec::with_capacity(6 * nodes.len());
    for &n in nodes {
        let r = (mesh.nodes[n] - centre) / size;
        let d = n * DOFS_PER_NODE;
        // u = t + w × r  with w = ω·size:  (w × r)_x = w_y r_z − w_z r_y, …
        rows.push(([1.0, 0.0, 0.0, 0.0, r.z, -r.y], shape[d]));
        rows.push(([0.0, 1.0, 0.0, -r.z, 0.0, r.x], shape[d + 1]));
        rows.push(([0.0, 0.0, 1.0, r.y, -r.x, 0.0], shape[d + 2]));
        for c in 0..3 {
            let mut row = [0.0; 6];
            row[3 + c] = 1.0;
            rows.push((row, size * shape[d + 3 + c]));
        }
    }
    for (row, value) in &rows {
        let a = Vector6::from_column_slice(row);
        normal += a * a.transpose();
        rhs += a * *value;
        total += value * value;
    }
    if total <= 0.0 {
        return (0.0, 0.0);
    }
    let Some(p) = normal.cholesky().map(|c| c.solve(&rhs)) else {
        return (0.0, total);
    };
    let residual: f64 = rows
        .iter()
        .map(|(row, value)| {
            let fit: f64 = row.iter().zip(p.iter()).map(|(a, b)| a * b).sum();
            (value - fit).powi(2)
        })
        .sum();
    (residual.max(0.0), total)
}
