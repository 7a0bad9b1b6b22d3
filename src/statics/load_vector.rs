//! The design's `loads` as consistent nodal loads on all mesh DOFs.
//!
//! - gravity: `f = M g̃`, the full consistent mass (elements and point masses) times the
//!   acceleration on every node's translations; for a beam this is exactly the work-equivalent
//!   load of its weight per length (forces `ρAgL/2`, end moments `±ρAgL²/12`), for a shell
//!   `ρhg ∫N_a dA`; the total equals the total mass times g;
//! - point loads: force and moment on the point's node;
//! - line loads on beam elements: the work-equivalent forces `qL/2` and end moments
//!   `±qL²/12` of [`BeamElement::uniform_load_local`](crate::element::beam::BeamElement::uniform_load_local);
//!   on shell-element edges (the `line` form): `qL/2` on each edge node, the consistent load of
//!   the bilinear edge interpolation (no moments: the shell's rotations are independent
//!   fields). Where a beam element lies on a shell edge the beam takes the load, once;
//! - pressures: [`ShellElement::pressure_load`](crate::element::shell::ShellElement::pressure_load)
//!   per element (`pA/3` per node for a 3-node shell), along each element's own normal.
//!
//! The load then enters the reduced system as `Tᵀ f`, the same master–slave transformation
//! as K, so a load on a rigid-link slave or a joint point reaches its master correctly.

use std::collections::BTreeSet;

use nalgebra::Vector3;
use sprs::CsMat;

use crate::assembly::{with_beam_element, with_shell_element, with_triangle_element};
use crate::design::loads::{LineTarget, Loads};
use crate::design::Design;
use crate::element::DOFS_PER_NODE;
use crate::error::Error;
use crate::mesh::Mesh;

/// The load vector and what stress recovery needs of it.
#[derive(Debug, Clone)]
pub struct LoadVector {
    /// Nodal loads on all mesh DOFs (N, N·m), `6 × nodes`.
    pub full: Vec<f64>,
    /// Uniform line load (N/m, global) acting on each mesh beam element, summed over the
    /// line loads that reach it; gravity is not included (it comes from the mass matrix).
    pub beam_line_load: Vec<Vector3<f64>>,
}

/// `y = A x` for a CSC matrix.
pub(crate) fn csc_matvec(a: &CsMat<f64>, x: &[f64]) -> Vec<f64> {
    let mut y = vec![0.0; a.rows()];
    for (j, col) in a.outer_iterator().enumerate() {
        let xj = x[j];
        if xj != 0.0 {
            for (i, &v) in col.iter() {
                y[i] += v * xj;
            }
        }
    }
    y
}

/// The acceleration `g` on every node's translations.
pub(crate) fn uniform_translation(nodes: usize, g: &[f64; 3]) -> Vec<f64> {
    let mut v = vec![0.0; nodes * DOFS_PER_NODE];
    for node in 0..nodes {
        v[node * DOFS_PER_NODE..node * DOFS_PER_NODE + 3].copy_from_slice(g);
    }
    v
}

/// True when `x` lies on the closed segment a–b within `tolerance` (the rule of supports on a
/// line, [`Mesh::select`]).
fn on_segment(x: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>, tolerance: f64) -> bool {
    let ab = b - a;
    let t = (x - a).dot(&ab) / ab.norm_squared();
    (x - (a + ab * t.clamp(0.0, 1.0))).norm() <= tolerance
}

/// What a line load acts on: the mesh beam elements (all of line `beam`, or those on the
/// segment) and the shell-element edges on the segment that are no beam element (node pairs,
/// ascending). Errors name `path.line`: a segment with no mesh node, or with nodes but no
/// element edge.
pub(crate) fn line_load_targets(
    design: &Design,
    mesh: &Mesh,
    target: LineTarget,
    path: &str,
    file: &str,
) -> Result<(Vec<usize>, Vec<[usize; 2]>), Error> {
    match target {
        LineTarget::Beam(b) => Ok((
            (0..mesh.beams.len())
                .filter(|&e| mesh.beams[e].line == b)
                .collect(),
            Vec::new(),
        )),
        LineTarget::Segment([p, r]) => {
            let a = Vector3::from(design.points[p]);
            let b = Vector3::from(design.points[r]);
            let on: Vec<bool> = mesh
                .nodes
                .iter()
                .map(|x| on_segment(x, &a, &b, mesh.tolerance))
                .collect();
            if !on.iter().any(|&o| o) {
                return Err(Error::invalid(
                    file,
                    format!("{path}.line"),
                    format!("no mesh node lies on the line from point {p} to point {r}"),
                ));
            }
            let mut elements = Vec::new();
            let mut beam_edges = BTreeSet::new();
            for (e, rec) in mesh.beams.iter().enumerate() {
                if on[rec.nodes[0]] && on[rec.nodes[1]] {
                    elements.push(e);
                    let mut k = rec.nodes;
                    k.sort_unstable();
                    beam_edges.insert(k);
                }
            }
            let mut edges: BTreeSet<[usize; 2]> = BTreeSet::new();
            for (_, nodes) in mesh.shell_elements() {
                let n = nodes.len();
                for k in 0..n {
                    let mut edge = [nodes[k], nodes[(k + 1) % n]];
                    if on[edge[0]] && on[edge[1]] {
                        edge.sort_unstable();
                        if !beam_edges.contains(&edge) {
                            edges.insert(edge);
                        }
                    }
                }
            }
            if elements.is_empty() && edges.is_empty() {
                return Err(Error::invalid(
                    file,
                    format!("{path}.line"),
                    format!(
                        "the line from point {p} to point {r} covers mesh nodes but no beam element or shell edge: a load per length has no length to act on"
                    ),
                ));
            }
            Ok((elements, edges.into_iter().collect()))
        }
    }
}

/// The consistent nodal loads of `loads` on `mesh` of `design`; `m_full` is the assembled
/// full mass (for gravity). Errors name the key: a point without a node, a `line` that covers
/// no mesh node or no element edge.
pub fn load_vector(
    design: &Design,
    loads: &Loads,
    mesh: &Mesh,
    m_full: &CsMat<f64>,
    file: &str,
) -> Result<LoadVector, Error> {
    let n = mesh.node_count();
    let mut f = vec![0.0; n * DOFS_PER_NODE];
    if let Some(g) = &loads.gravity {
        if g.iter().any(|&c| c != 0.0) {
            f = csc_matvec(m_full, &uniform_translation(n, g));
        }
    }
    for (i, pl) in loads.point_loads.iter().enumerate() {
        let path = format!("loads.point_loads[{i}].point");
        let node = mesh
            .point_nodes
            .get(pl.point)
            .copied()
            .flatten()
            .ok_or_else(|| {
                Error::invalid(
                    file,
                    path,
                    format!(
                        "point {} is not part of the structure (no beam, shell, mass, spring, link or joint uses it), so it has no node to load",
                        pl.point
                    ),
                )
            })?;
        let d = node * DOFS_PER_NODE;
        for c in 0..3 {
            f[d + c] += pl.force.map_or(0.0, |v| v[c]);
            f[d + 3 + c] += pl.moment.map_or(0.0, |v| v[c]);
        }
    }
    let mut beam_line_load = vec![Vector3::zeros(); mesh.beams.len()];
    for (i, ll) in loads.line_loads.iter().enumerate() {
        let path = format!("loads.line_loads[{i}]");
        let q = Vector3::from(ll.per_length);
        let target = ll.target().ok_or_else(|| {
            Error::invalid(file, path.as_str(), "give exactly one of `beam` and `line`")
        })?;
        let (elements, edges) = line_load_targets(design, mesh, target, &path, file)?;
        for e in elements {
            beam_line_load[e] += q;
        }
        for edge in edges {
            let length = (mesh.nodes[edge[1]] - mesh.nodes[edge[0]]).norm();
            for node in edge {
                for (c, qc) in q.iter().enumerate() {
                    f[node * DOFS_PER_NODE + c] += qc * length / 2.0;
                }
            }
        }
    }
    for (e, q) in beam_line_load.iter().enumerate() {
        if q.iter().all(|&c| c == 0.0) {
            continue;
        }
        let global = with_beam_element(design, mesh, e, file, |el| {
            let local = nalgebra::SVector::<f64, 12>::from(el.uniform_load_local(q)?);
            Ok(el.transformation()?.transpose() * local)
        })?;
        for (k, &node) in mesh.beams[e].nodes.iter().enumerate() {
            for c in 0..DOFS_PER_NODE {
                f[node * DOFS_PER_NODE + c] += global[DOFS_PER_NODE * k + c];
            }
        }
    }
    for pr in &loads.pressures {
        if pr.pressure == 0.0 {
            continue;
        }
        for (e, rec) in mesh.shells.iter().enumerate() {
            if rec.patch != pr.shell {
                continue;
            }
            let nodal =
                with_shell_element(design, mesh, e, file, |el| el.pressure_load(pr.pressure))?;
            for (k, &node) in rec.nodes.iter().enumerate() {
                for c in 0..DOFS_PER_NODE {
                    f[node * DOFS_PER_NODE + c] += nodal[DOFS_PER_NODE * k + c];
                }
            }
        }
        for (e, rec) in mesh.triangles.iter().enumerate() {
            if rec.patch != pr.shell {
                continue;
            }
            let nodal =
                with_triangle_element(design, mesh, e, file, |el| el.pressure_load(pr.pressure))?;
            for (k, &node) in rec.nodes.iter().enumerate() {
                for c in 0..DOFS_PER_NODE {
                    f[node * DOFS_PER_NODE + c] += nodal[DOFS_PER_NODE * k + c];
                }
            }
        }
    }
    Ok(LoadVector {
        full: f,
        beam_line_load,
    })
}
