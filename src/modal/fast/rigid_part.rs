//! The wing as a rigid part of a design family: its stiffness and mass are the reference's,
//! written once into the reduced pattern, and every other design is solved in the part's own
//! frame instead of forming and rotating the part's element matrices again.
//!
//! Model. The part is the mesh's 4-node shells and the beams whose two nodes are both shell
//! nodes (an actuator's wing membrane with its spar and battens, which only turn with the
//! rocker). When a design's part nodes are a rigid motion of the reference's,
//! `x_n − x_a = Q (x⁰_n − x⁰_a)`, with the same thickness and material on every shell, the
//! same section and material on every beam, and each beam's orientation vector turned by `Q`
//! too (its part normal to the beam axis, which alone sets the section's axes), each
//! element's matrices are `Q_b K⁰_e Q_bᵀ` (`Q_b`: `Q` on each translation and rotation
//! triple; a flat-shell element builds its local axes from its node positions, a beam from its
//! axis and orientation vector, so both are frame-indifferent: Cook et al., *Concepts and
//! Applications of FEA*, §6.3). With `Λ` the
//! block-diagonal matrix carrying `Q` on the part nodes' triples and the identity elsewhere,
//! the part's assembled matrices are `Λ K⁰_part Λᵀ`.
//!
//! Nodal DOFs expressed in the part's frame, `u = Λ u'`, change neither the eigenvalues nor the
//! mass-normalised shapes (an orthogonal change of coordinates). When the constraint
//! reduction `u = T q` commutes with it, `Λ T = T Λ_r` for a block-orthogonal `Λ_r` on the
//! reduced DOFs (the part nodes' master DOFs, turned by `Q` restricted to them — a revolute
//! joint about the rotation's own axis, as at the rocker pivot, keeps that axis' rotation as
//! the master and commutes), then
//!
//! `Λ_rᵀ (Tᵀ K T) Λ_r = Tᵀ K⁰_part T + Tᵀ (Λᵀ K_rest Λ) T`,
//!
//! and the same for `M`. The first term is the reference's, fixed for the family; the second
//! is every other element (links, spar, point masses, springs) formed for the design and,
//! where it touches a part node, turned into the part's frame. The pencil's modes `φ'` give
//! the design's modes `φ = Λ_r φ'`.
//!
//! Every condition is checked for each design: the rigid motion of every part node (within
//! [`RIGID_MOTION_TOLERANCE`] of the part's shortest element edge), the elements' patches,
//! thicknesses and materials, the commutation `Λ T = T Λ_r` row by row and the orthogonality
//! of each block of `Λ_r`. A design that fails any of them is assembled in full.

use faer::MatMut;
use nalgebra::{Matrix3, Vector3};

use crate::design::{Design, SectionSpec};
use crate::element::DOFS_PER_NODE;
use crate::mesh::Mesh;

/// Relative tolerance of the rigid-motion test: part nodes whose position relative to the
/// anchor differs from the rotated reference's by more than this fraction of the part's
/// shortest element edge make the design be assembled in full. Coordinates carry round-off of
/// about 1e-16 of the model size (0.3 m) against edges of about 1e-2 m, 1e-14 of an edge; a
/// geometry difference at the tolerance (each edge vector then within twice of it) changes the
/// element matrices by about as much, far below the 1e-9 frequency agreement with `analyze`
/// the tests check.
pub const RIGID_MOTION_TOLERANCE: f64 = 1e-11;

/// Tolerance of the commutation and orthogonality checks, relative to the entries of `T` and
/// of `Q` (both of order one): they hold to round-off, about 1e-16, when the structure
/// commutes, and fail by order one when it does not.
const COMMUTATION_TOLERANCE: f64 = 1e-12;

/// One translation or rotation triple of a part node, on the reduced DOFs.
#[derive(Debug, Clone, Copy)]
struct Triple {
    /// Full DOF of the triple's first component.
    first: usize,
    /// The reduced DOF each component is the master of, if any.
    reduced: [Option<usize>; 3],
}

/// A beam of the part: its mesh index, beam line, the line's section and material
/// `[E, ν, ρ]`, and the unit part of its orientation normal to its axis in the reference.
struct PartBeam {
    index: usize,
    line: usize,
    section: SectionSpec,
    material: [f64; 3],
    normal: Vector3<f64>,
}

/// The mesh beams whose two nodes are both nodes of 4-node shells: the beams of the rigid
/// part (the wing's spar and battens), by mesh index.
pub(super) fn part_beams(mesh: &Mesh) -> Vec<usize> {
    let mut on_shell = vec![false; mesh.node_count()];
    for s in &mesh.shells {
        for &node in &s.nodes {
            on_shell[node] = true;
        }
    }
    (0..mesh.beams.len())
        .filter(|&b| mesh.beams[b].nodes.iter().all(|&n| on_shell[n]))
        .collect()
}

/// The unit part of a beam's orientation vector normal to its axis, if any.
fn beam_normal(mesh: &Mesh, index: usize) -> Option<Vector3<f64>> {
    let b = &mesh.beams[index];
    let axis = (mesh.nodes[b.nodes[1]] - mesh.nodes[b.nodes[0]]).try_normalize(0.0)?;
    (b.orientation - axis * axis.dot(&b.orientation)).try_normalize(0.0)
}

fn beam_key(design: &Design, line: usize) -> Option<(SectionSpec, [f64; 3])> {
    let l = design.beams.get(line)?;
    let section = design.sections.get(&l.section)?.clone();
    let m = design.materials.get(&l.material)?;
    Some((section, [m.youngs_modulus, m.poisson_ratio, m.density]))
}

/// The shells of the reference design, with the beams on them, taken as one rigid part.
pub(super) struct RigidPart {
    /// Mesh nodes of the part; the first is the anchor.
    nodes: Vec<usize>,
    /// `x⁰_n − x⁰_anchor` for each part node, m.
    offsets: Vec<Vector3<f64>>,
    /// Indices into `nodes` of the two nodes that, with the anchor, define the part's frame.
    basis: [usize; 2],
    /// The reference's frame (rows: global → frame).
    frame: Matrix3<f64>,
    /// Largest allowed departure of a node from the rigid motion, m.
    tolerance: f64,
    /// Patch of each shell element.
    element_patches: Vec<usize>,
    /// Each patch the part uses: thickness (m) and material `[E, ν, ρ]`.
    patches: Vec<(usize, f64, [f64; 3])>,
    /// The part's beams ([`part_beams`]).
    beams: Vec<PartBeam>,
    /// Per mesh node: part of the rigid part.
    in_part: Vec<bool>,
    triples: Vec<Triple>,
    /// For each reduced DOF, its triple and component, if it is the master of a part DOF.
    block_of: Vec<Option<(u32, u8)>>,
    /// Rows of `T` (full DOF → `(reduced DOF, coefficient)`).
    t_rows: Vec<Vec<(usize, f64)>>,
    /// Full DOFs whose rows of `Λ T` and `T Λ_r` can differ.
    check_rows: Vec<usize>,
    /// The reference part's `Tᵀ K⁰ T` and `Tᵀ M⁰ T` on the reduced pattern.
    pub(super) k: Vec<f64>,
    pub(super) m: Vec<f64>,
}

/// Orthonormal frame (rows) of two vectors: e₁ along `a`, e₃ normal to `a` and `b`.
fn frame(a: &Vector3<f64>, b: &Vector3<f64>) -> Option<Matrix3<f64>> {
    let e1 = a.try_normalize(0.0)?;
    let e3 = e1.cross(b).try_normalize(0.0)?;
    let e2 = e3.cross(&e1);
    Some(Matrix3::from_rows(&[
        e1.transpose(),
        e2.transpose(),
        e3.transpose(),
    ]))
}

fn material_key(design: &Design, patch: usize) -> Option<(f64, [f64; 3])> {
    let p = design.shells.get(patch)?;
    let m = design.materials.get(&p.material)?;
    Some((p.thickness, [m.youngs_modulus, m.poisson_ratio, m.density]))
}

impl RigidPart {
    /// The 4-node shells of the reference `mesh` and the beams on them ([`part_beams`]) as a
    /// rigid part, with their reduced matrices `k`, `m` on the pattern; `t_rows` are the rows
    /// of `T`, `master_dofs` the full DOF each reduced DOF stands for. `None` when the mesh
    /// has no 4-node shells or their geometry gives no frame.
    pub(super) fn new(
        reference: &Design,
        mesh: &Mesh,
        t_rows: Vec<Vec<(usize, f64)>>,
        master_dofs: &[usize],
        k: Vec<f64>,
        m: Vec<f64>,
    ) -> Option<Self> {
        let mut in_part = vec![false; mesh.node_count()];
        let mut shortest = f64::INFINITY;
        for s in &mesh.shells {
            for (a, &node) in s.nodes.iter().enumerate() {
                in_part[node] = true;
                let next = s.nodes[(a + 1) % 4];
                shortest = shortest.min((mesh.nodes[next] - mesh.nodes[node]).norm());
            }
        }
        let nodes: Vec<usize> = (0..in_part.len()).filter(|&n| in_part[n]).collect();
        let x0 = mesh.nodes[*nodes.first()?];
        let offsets: Vec<Vector3<f64>> = nodes.iter().map(|&n| mesh.nodes[n] - x0).collect();
        // The frame from the node farthest from the anchor and the node farthest from that
        // line: the best-conditioned pair.
        let far = |score: &dyn Fn(&Vector3<f64>) -> f64| {
            (0..offsets.len())
                .max_by(|&i, &j| score(&offsets[i]).total_cmp(&score(&offsets[j])))
                .expect("the part has nodes")
        };
        let b1 = far(&|o| o.norm());
        let axis = offsets[b1].try_normalize(0.0)?;
        let b2 = far(&|o| o.cross(&axis).norm());
        let frame = frame(&offsets[b1], &offsets[b2])?;
        let element_patches: Vec<usize> = mesh.shells.iter().map(|s| s.patch).collect();
        let mut used: Vec<usize> = element_patches.clone();
        used.sort_unstable();
        used.dedup();
        let patches = used
            .into_iter()
            .map(|p| material_key(reference, p).map(|(t, mat)| (p, t, mat)))
            .collect::<Option<Vec<_>>>()?;
        let beams = part_beams(mesh)
            .into_iter()
            .map(|index| {
                let line = mesh.beams[index].line;
                let (section, material) = beam_key(reference, line)?;
                Some(PartBeam {
                    index,
                    line,
                    section,
                    material,
                    normal: beam_normal(mesh, index)?,
                })
            })
            .collect::<Option<Vec<_>>>()?;
        let mut reduced_of = vec![None; t_rows.len()];
        for (j, &f) in master_dofs.iter().enumerate() {
            reduced_of[f] = Some(j);
        }
        let mut triples = Vec::new();
        let mut block_of = vec![None; master_dofs.len()];
        for &node in &nodes {
            for first in [node * DOFS_PER_NODE, node * DOFS_PER_NODE + 3] {
                let reduced = [0, 1, 2].map(|c| reduced_of[first + c]);
                for (c, r) in reduced.iter().enumerate() {
                    if let Some(r) = r {
                        block_of[*r] = Some((triples.len() as u32, c as u8));
                    }
                }
                triples.push(Triple { first, reduced });
            }
        }
        // Rows that Λ turns (the part's) and rows that reference a turned column.
        let mut check = vec![false; t_rows.len()];
        for t in &triples {
            for c in 0..3 {
                check[t.first + c] = true;
            }
        }
        for (row, terms) in t_rows.iter().enumerate() {
            if terms.iter().any(|&(j, _)| block_of[j].is_some()) {
                check[row] = true;
            }
        }
        let check_rows = (0..check.len()).filter(|&r| check[r]).collect();
        Some(Self {
            nodes,
            offsets,
            basis: [b1, b2],
            frame,
            tolerance: RIGID_MOTION_TOLERANCE * shortest,
            element_patches,
            patches,
            beams,
            in_part,
            triples,
            block_of,
            t_rows,
            check_rows,
            k,
            m,
        })
    }

    /// Number of shell elements of the part.
    pub(super) fn shells(&self) -> usize {
        self.element_patches.len()
    }

    /// Whether mesh node `node` belongs to the part.
    pub(super) fn contains(&self, node: usize) -> bool {
        self.in_part.get(node).copied().unwrap_or(false)
    }

    /// The rotation `Q` taking the reference's part onto `design`'s (same topology), when its
    /// elements have the reference's patches, thicknesses, sections and materials, its nodes
    /// are a rigid motion of the reference's, its beams' orientation vectors turn with them,
    /// and the constraint reduction commutes with the rotation.
    pub(super) fn rotation(&self, design: &Design, mesh: &Mesh) -> Option<Matrix3<f64>> {
        if mesh.shells.len() != self.element_patches.len()
            || mesh
                .shells
                .iter()
                .zip(&self.element_patches)
                .any(|(s, &p)| s.patch != p)
        {
            return None;
        }
        for &(p, thickness, material) in &self.patches {
            if material_key(design, p) != Some((thickness, material)) {
                return None;
            }
        }
        let x = |i: usize| mesh.nodes[self.nodes[i]];
        let x0 = x(0);
        let [b1, b2] = self.basis;
        let q = frame(&(x(b1) - x0), &(x(b2) - x0))?.transpose() * self.frame;
        let rigid = (0..self.nodes.len())
            .all(|i| ((x(i) - x0) - q * self.offsets[i]).norm() <= self.tolerance);
        // A unit vector turned within the same relative tolerance as the positions.
        let beams = self.beams.iter().all(|b| {
            mesh.beams.get(b.index).is_some_and(|r| r.line == b.line)
                && beam_key(design, b.line).is_some_and(|(s, m)| s == b.section && m == b.material)
                && beam_normal(mesh, b.index)
                    .is_some_and(|n| (n - q * b.normal).norm() <= RIGID_MOTION_TOLERANCE)
        });
        (rigid && beams && self.commutes(&q)).then_some(q)
    }

    /// `Λ T = T Λ_r` on every row where they can differ, and each block of `Λ_r` orthogonal.
    fn commutes(&self, q: &Matrix3<f64>) -> bool {
        for t in &self.triples {
            let masters: Vec<usize> = (0..3).filter(|&c| t.reduced[c].is_some()).collect();
            for &a in &masters {
                for &b in &masters {
                    let dot: f64 = masters.iter().map(|&c| q[(c, a)] * q[(c, b)]).sum();
                    let identity = if a == b { 1.0 } else { 0.0 };
                    if (dot - identity).abs() > COMMUTATION_TOLERANCE {
                        return false;
                    }
                }
            }
        }
        let (mut lhs, mut rhs) = (Vec::new(), Vec::new());
        for &row in &self.check_rows {
            lhs.clear();
            rhs.clear();
            let (first, c) = (row - row % 3, row % 3);
            if self.in_part[row / DOFS_PER_NODE] {
                for c2 in 0..3 {
                    let w = q[(c, c2)];
                    lhs.extend(self.t_rows[first + c2].iter().map(|&(j, v)| (j, w * v)));
                }
            } else {
                lhs.extend_from_slice(&self.t_rows[row]);
            }
            for &(i, v) in &self.t_rows[row] {
                match self.block_of[i] {
                    Some((b, ci)) => {
                        let t = &self.triples[b as usize];
                        for (cj, j) in t.reduced.iter().enumerate() {
                            if let Some(j) = j {
                                rhs.push((*j, v * q[(ci as usize, cj)]));
                            }
                        }
                    }
                    None => rhs.push((i, v)),
                }
            }
            if !same_row(&mut lhs, &mut rhs) {
                return false;
            }
        }
        true
    }

    /// `x ← Λ_r x` (`to_global`) or `x ← Λ_rᵀ x` for every column of the reduced block `x`.
    pub(super) fn turn_reduced(&self, q: &Matrix3<f64>, mut x: MatMut<'_, f64>, to_global: bool) {
        for col in 0..x.ncols() {
            for t in &self.triples {
                let v = t.reduced.map(|r| r.map_or(0.0, |r| x[(r, col)]));
                for (a, r) in t.reduced.iter().enumerate() {
                    if let Some(r) = r {
                        x[(*r, col)] = (0..3)
                            .map(|b| {
                                let w = if to_global { q[(a, b)] } else { q[(b, a)] };
                                if t.reduced[b].is_some() {
                                    w * v[b]
                                } else {
                                    0.0
                                }
                            })
                            .sum();
                    }
                }
            }
        }
    }
}

/// Whether two sparse rows (`(column, value)`, any order, repeated columns summed) are equal to
/// [`COMMUTATION_TOLERANCE`] of their largest entry.
fn same_row(a: &mut Vec<(usize, f64)>, b: &mut Vec<(usize, f64)>) -> bool {
    // Sorted by column, repeated columns summed, in place (no allocation per row).
    let merge = |v: &mut Vec<(usize, f64)>| {
        v.sort_unstable_by_key(|e| e.0);
        let mut kept = 0;
        for r in 0..v.len() {
            if kept > 0 && v[kept - 1].0 == v[r].0 {
                v[kept - 1].1 += v[r].1;
            } else {
                v[kept] = v[r];
                kept += 1;
            }
        }
        v.truncate(kept);
    };
    merge(a);
    merge(b);
    let (a, b) = (&*a, &*b);
    let scale = a.iter().chain(b).map(|e| e.1.abs()).fold(1.0, f64::max);
    let (mut i, mut j) = (0, 0);
    while i < a.len() || j < b.len() {
        let (ca, cb) = (
            a.get(i).map_or(usize::MAX, |e| e.0),
            b.get(j).map_or(usize::MAX, |e| e.0),
        );
        let d = if ca == cb {
            i += 1;
            j += 1;
            a[i - 1].1 - b[j - 1].1
        } else if ca < cb {
            i += 1;
            a[i - 1].1
        } else {
            j += 1;
            b[j - 1].1
        };
        if d.abs() > COMMUTATION_TOLERANCE * scale {
            return false;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_compare_after_merging_repeated_columns() {
        let mut a = vec![(3, 1.0), (1, 0.5), (3, 1.0)];
        let mut b = vec![(1, 0.5), (3, 2.0)];
        assert!(same_row(&mut a, &mut b));
        let mut c = vec![(1, 0.5)];
        let mut d = vec![(1, 0.5), (2, 1e-3)];
        assert!(!same_row(&mut c, &mut d));
    }
}
