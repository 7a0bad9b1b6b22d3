//! The planning phase of a CalculiX deck: everything the writer needs, decided before a line
//! is written ([`DeckPlan`]). The kind and direction 1 of each beam line; the deck's nodes (the
//! mesh's, the generated midside nodes of quadratic beams and shells, the helper nodes of
//! rotational springs and rotary inertia); the nodes and fixed DOFs of each support; the
//! constraint equations in reduced echelon form, with the rotations of slaves that have none in
//! ccx moved to their masters (planned in `plan/equations.rs`); the knots and the elements
//! doubled at them; the materials and their halved variants. Errors of the design or of a mesh
//! that does not belong to it surface here, naming the key.

use std::collections::{BTreeMap, BTreeSet};

use nalgebra::Vector3;

use super::{sanitized, unit};
use crate::design::{Design, NodeSelector, PointMass, SectionSpec};
use crate::element::beam::beam_local_frame;
use crate::error::Error;
use crate::mesh::Mesh;

mod equations;

use equations::constraints_and_helpers;

/// How a beam line is written.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum BeamKind {
    /// `B31`, `SECTION=RECT`: width along direction 1, height along direction 2.
    Rect { width: f64, height: f64 },
    /// `B32R`, `SECTION=CIRC`.
    Circ { diameter: f64 },
    /// `B32R`, `SECTION=PIPE`: outer radius, wall thickness.
    Pipe {
        outer_radius: f64,
        wall_thickness: f64,
    },
}

impl BeamKind {
    pub(super) fn element_type(self) -> &'static str {
        match self {
            BeamKind::Rect { .. } => "B31",
            BeamKind::Circ { .. } | BeamKind::Pipe { .. } => "B32R",
        }
    }

    fn quadratic(self) -> bool {
        !matches!(self, BeamKind::Rect { .. })
    }
}

/// A DOF of a deck node: (0-based node, component 0..5 = ux, uy, uz, rx, ry, rz).
pub(super) type NodeDof = (usize, usize);

/// An `*EQUATION` `Σ c u = 0`, dependent term first, with the design key it comes from.
pub(super) struct Equation {
    pub path: String,
    pub terms: Vec<(NodeDof, f64)>,
}

/// A helper node carrying a rotational spring or a rotary inertia on its DOF 1.
pub(super) struct Helper {
    pub node: usize,
    /// Stiffness (N·m/rad) of a SPRING1, or mass (kg·m²) of a MASS element, on DOF 1.
    pub spring: Option<f64>,
    pub mass: Option<f64>,
    pub what: String,
}

/// A translational spring: (index in `springs`, unit axis, deck nodes of its one or two ends).
pub(super) type TranslationalSpring = (usize, Vector3<f64>, Vec<usize>);

/// What the writer needs of a design and its mesh (0-based deck nodes: node `i` is written as
/// `i + 1`).
pub(super) struct DeckPlan<'a> {
    /// How each design beam line is written.
    pub kinds: Vec<BeamKind>,
    /// Direction 1 of each beam line's section (flapmodal's local y axis).
    pub directions: Vec<Vector3<f64>>,
    /// Every deck node's position, m: the mesh's nodes, then the midside nodes, then the
    /// helper nodes.
    pub nodes: Vec<Vector3<f64>>,
    /// Mesh nodes (the first deck nodes).
    pub n_mesh: usize,
    /// Mesh and midside nodes (the deck nodes before the helpers).
    pub n_structure: usize,
    /// Midside node of each mesh beam element written as `B32R`.
    pub beam_midside: Vec<Option<usize>>,
    /// Midside nodes of each triangle's edges 1–2, 2–3, 3–1 (`S6`).
    pub triangle_midside: Vec<[usize; 3]>,
    /// Midside nodes of each quadrangle's edges (`S8R`, with triangles in the mesh).
    pub quad_midside: Vec<Option<[usize; 4]>>,
    /// Nodes with rotational DOFs in ccx: those of beams and shells.
    pub structural: Vec<bool>,
    /// Deck nodes selected by each support.
    pub support_nodes: Vec<Vec<usize>>,
    /// The `*EQUATION`s, in design order.
    pub equations: Vec<Equation>,
    /// Helper nodes of rotational springs and rotary inertia.
    pub helpers: Vec<Helper>,
    pub translational_springs: Vec<TranslationalSpring>,
    /// Point masses of non-zero mass: (index in `point_masses`, the mass).
    pub masses: Vec<(usize, &'a PointMass)>,
    /// Nodes whose rotations enter an equation.
    pub knots: BTreeSet<usize>,
    /// Beam, quadrangle and triangle elements written twice so that ccx makes knots.
    pub twin_beams: BTreeSet<usize>,
    pub twin_shells: BTreeSet<usize>,
    pub twin_triangles: BTreeSet<usize>,
    /// ccx name of each material the beams and shells use.
    pub material_names: BTreeMap<&'a str, String>,
    /// Materials with a half-E, half-density variant for the knot copies.
    pub halved_materials: BTreeSet<&'a str>,
}

impl<'a> DeckPlan<'a> {
    /// Plans the deck of `design` meshed as `mesh`; `file` names the design in errors.
    pub fn new(design: &'a Design, mesh: &Mesh, file: &str) -> Result<Self, Error> {
        let (kinds, directions) = beam_sections(design, mesh, file)?;
        let StructureNodes {
            mut nodes,
            beam_midside,
            triangle_midside,
            quad_midside,
            structural,
        } = structure_nodes(design, mesh, &kinds, file)?;
        let n_structure = nodes.len();
        let (support_nodes, fixed) = supports(design, mesh, &nodes, file)?;
        let (equations, helpers, translational_springs) =
            constraints_and_helpers(design, mesh, &structural, &fixed, &mut nodes, file)?;
        let (knots, twin_beams, twin_shells, twin_triangles) = knots(
            mesh,
            &equations,
            n_structure,
            &beam_midside,
            &quad_midside,
            &triangle_midside,
        );
        let (material_names, halved_materials) =
            materials(design, mesh, &twin_beams, &twin_shells, &twin_triangles);
        let masses = design
            .point_masses
            .iter()
            .enumerate()
            .filter(|(_, pm)| pm.mass > 0.0)
            .collect();
        Ok(Self {
            kinds,
            directions,
            nodes,
            n_mesh: mesh.nodes.len(),
            n_structure,
            beam_midside,
            triangle_midside,
            quad_midside,
            structural,
            support_nodes,
            equations,
            helpers,
            translational_springs,
            masses,
            knots,
            twin_beams,
            twin_shells,
            twin_triangles,
            material_names,
            halved_materials,
        })
    }

    /// The ccx name of material `name` (its `_HALF` variant for a knot copy), or an error at
    /// `path` of `file`.
    pub fn material_name(
        &self,
        name: &str,
        half: bool,
        path: String,
        file: &str,
    ) -> Result<String, Error> {
        let base = self
            .material_names
            .get(name)
            .ok_or_else(|| Error::invalid(file, path, format!("no material named {name:?}")))?;
        Ok(if half {
            format!("{base}_HALF")
        } else {
            base.clone()
        })
    }
}

/// The error of a mesh that does not belong to the design.
fn mesh_mismatch(file: &str, what: String) -> Error {
    Error::invalid(
        file,
        "mesh",
        format!("{what}: the mesh does not belong to this design"),
    )
}

/// Kind and direction 1 of each beam line.
fn beam_sections(
    design: &Design,
    mesh: &Mesh,
    file: &str,
) -> Result<(Vec<BeamKind>, Vec<Vector3<f64>>), Error> {
    let mesh_error = |what: String| mesh_mismatch(file, what);
    let mut kinds = Vec::with_capacity(design.beams.len());
    let mut directions = Vec::with_capacity(design.beams.len());
    for (li, line) in design.beams.iter().enumerate() {
        let path = format!("beams[{li}]");
        let section = design.sections.get(&line.section).ok_or_else(|| {
            Error::invalid(
                file,
                format!("{path}.section"),
                format!("no section named {:?}", line.section),
            )
        })?;
        let kind = match *section {
            SectionSpec::Rectangle { width, height } => BeamKind::Rect { width, height },
            SectionSpec::Circle { diameter } => BeamKind::Circ { diameter },
            SectionSpec::Tube {
                outer_diameter,
                inner_diameter,
            } => BeamKind::Pipe {
                outer_radius: outer_diameter / 2.0,
                wall_thickness: (outer_diameter - inner_diameter) / 2.0,
            },
            SectionSpec::General { .. } => unreachable!("refused by check_representable"),
        };
        // The frame of the line's end points, as flapmodal's elements use (their nodes lie on
        // the line); direction 1 is the local y axis.
        let p = |k: usize| -> Result<Vector3<f64>, Error> {
            let q = design.points.get(line.points[k]).ok_or_else(|| {
                Error::invalid(
                    file,
                    format!("{path}.points[{k}]"),
                    format!("point index {} is out of range", line.points[k]),
                )
            })?;
            Ok(Vector3::new(q[0], q[1], q[2]))
        };
        // A line imported from a mesh file has no end points: its first element gives the
        // frame (exact for a straight group; ccx re-orthogonalises direction 1 against each
        // element's axis, so a curved group in one plane keeps its height along `orientation`).
        let (xa, xb) = if design.is_imported_line(li) {
            let first = mesh
                .beams
                .iter()
                .find(|b| b.line == li)
                .ok_or_else(|| mesh_error(format!("imported beam line {li} has no element")))?;
            (mesh.nodes[first.nodes[0]], mesh.nodes[first.nodes[1]])
        } else {
            (p(0)?, p(1)?)
        };
        let orientation = match line.orientation {
            Some(o) => unit(&o, file, &format!("{path}.orientation"))?,
            None => crate::mesh::default_orientation(&(xb - xa)),
        };
        let frame = beam_local_frame(&xa, &xb, &orientation).map_err(|source| Error::Element {
            file: file.to_string(),
            path: path.clone(),
            source,
        })?;
        kinds.push(kind);
        directions.push(Vector3::new(frame[(1, 0)], frame[(1, 1)], frame[(1, 2)]));
    }

    Ok((kinds, directions))
}

/// The mesh's nodes with the generated midside nodes, and which of them have rotations.
struct StructureNodes {
    nodes: Vec<Vector3<f64>>,
    beam_midside: Vec<Option<usize>>,
    triangle_midside: Vec<[usize; 3]>,
    quad_midside: Vec<Option<[usize; 4]>>,
    structural: Vec<bool>,
}

/// The mesh's nodes, one midside node per quadratic beam element and per edge of a quadratic
/// shell (helper nodes come later).
fn structure_nodes(
    design: &Design,
    mesh: &Mesh,
    kinds: &[BeamKind],
    file: &str,
) -> Result<StructureNodes, Error> {
    let n_mesh = mesh.nodes.len();
    let mesh_error = |what: String| mesh_mismatch(file, what);
    let mut nodes: Vec<Vector3<f64>> = mesh.nodes.clone();
    let mut beam_midside: Vec<Option<usize>> = Vec::with_capacity(mesh.beams.len());
    for (e, b) in mesh.beams.iter().enumerate() {
        let kind = kinds.get(b.line).ok_or_else(|| {
            mesh_error(format!("beam element {e} refers to beam line {}", b.line))
        })?;
        if b.nodes.iter().any(|&n| n >= n_mesh) {
            return Err(mesh_error(format!(
                "beam element {e} refers to a missing node"
            )));
        }
        if kind.quadratic() {
            beam_midside.push(Some(nodes.len()));
            nodes.push((mesh.nodes[b.nodes[0]] + mesh.nodes[b.nodes[1]]) / 2.0);
        } else {
            beam_midside.push(None);
        }
    }
    for (e, s) in mesh.shells.iter().enumerate() {
        if s.patch >= design.shells.len() || s.nodes.iter().any(|&n| n >= n_mesh) {
            return Err(mesh_error(format!(
                "shell element {e} refers to a missing patch or node"
            )));
        }
    }
    // S6 midside nodes: one per triangle edge, shared by the triangles on it and with a B32R
    // beam lying on that edge; on the straight edge's midpoint.
    let mut edge_midside: BTreeMap<[usize; 2], usize> = BTreeMap::new();
    for (b, mid) in mesh.beams.iter().zip(&beam_midside) {
        if let Some(m) = mid {
            let [a, c] = b.nodes;
            edge_midside.insert([a.min(c), a.max(c)], *m);
        }
    }
    let mut triangle_midside: Vec<[usize; 3]> = Vec::with_capacity(mesh.triangles.len());
    for (e, t) in mesh.triangles.iter().enumerate() {
        if t.patch >= design.shells.len() || t.nodes.iter().any(|&n| n >= n_mesh) {
            return Err(mesh_error(format!(
                "triangle element {e} refers to a missing patch or node"
            )));
        }
        let mut mid = [0usize; 3];
        for (k, m) in mid.iter_mut().enumerate() {
            let (a, b) = (t.nodes[k], t.nodes[(k + 1) % 3]);
            *m = *edge_midside.entry([a.min(b), a.max(b)]).or_insert_with(|| {
                nodes.push((mesh.nodes[a] + mesh.nodes[b]) / 2.0);
                nodes.len() - 1
            });
        }
        triangle_midside.push(mid);
    }
    // With triangles in the mesh the quads become S8R (midside nodes on their straight edges,
    // shared with the S6 on a common edge), so the quadratic elements conform: an S4 next to
    // an S6 would leave the S6's midside node hanging on the S4's edge (measured +39 % on
    // FV16's first mode with the hanging nodes tied by equations).
    let quad_midside: Vec<Option<[usize; 4]>> = mesh
        .shells
        .iter()
        .map(|q| {
            (!mesh.triangles.is_empty()).then(|| {
                std::array::from_fn(|k| {
                    let (a, b) = (q.nodes[k], q.nodes[(k + 1) % 4]);
                    *edge_midside.entry([a.min(b), a.max(b)]).or_insert_with(|| {
                        nodes.push((mesh.nodes[a] + mesh.nodes[b]) / 2.0);
                        nodes.len() - 1
                    })
                })
            })
        })
        .collect();
    let n_structure = nodes.len();
    // Nodes with rotational DOFs in ccx: those of beams and shells.
    let mut structural = vec![false; n_structure];
    for (b, mid) in mesh.beams.iter().zip(&beam_midside) {
        for &n in &b.nodes {
            structural[n] = true;
        }
        if let Some(m) = mid {
            structural[*m] = true;
        }
    }
    for (s, mid) in mesh.shells.iter().zip(&quad_midside) {
        for &n in s.nodes.iter().chain(mid.iter().flatten()) {
            structural[n] = true;
        }
    }
    for (t, mid) in mesh.triangles.iter().zip(&triangle_midside) {
        for &n in t.nodes.iter().chain(mid) {
            structural[n] = true;
        }
    }

    Ok(StructureNodes {
        nodes,
        beam_midside,
        triangle_midside,
        quad_midside,
        structural,
    })
}

/// The deck nodes each support selects (midside nodes included), and every fixed DOF.
#[allow(clippy::type_complexity)]
fn supports(
    design: &Design,
    mesh: &Mesh,
    nodes: &[Vector3<f64>],
    file: &str,
) -> Result<(Vec<Vec<usize>>, BTreeSet<NodeDof>), Error> {
    let n_mesh = mesh.nodes.len();
    let n_structure = nodes.len();
    let mut support_nodes: Vec<Vec<usize>> = Vec::with_capacity(design.supports.len());
    let mut fixed: BTreeSet<NodeDof> = BTreeSet::new();
    for (i, support) in design.supports.iter().enumerate() {
        let path = format!("supports[{i}]");
        let mut selected = mesh.select(design, &support.at, file, &path)?;
        match &support.at {
            NodeSelector::All => selected.extend(n_mesh..n_structure),
            NodeSelector::Line([p, q]) => {
                // Midside nodes on the segment belong to it as mesh nodes do (Mesh::select's
                // rule: within the mesh tolerance of the closed segment).
                let c = |k: usize| design.points.get(k).map(|v| Vector3::new(v[0], v[1], v[2]));
                if let (Some(a), Some(b)) = (c(*p), c(*q)) {
                    let ab = b - a;
                    let len2 = ab.norm_squared();
                    for (k, x) in nodes.iter().enumerate().skip(n_mesh) {
                        let t = (x - a).dot(&ab) / len2;
                        let closest = a + ab * t.clamp(0.0, 1.0);
                        if (x - closest).norm() <= mesh.tolerance {
                            selected.push(k);
                        }
                    }
                }
            }
            NodeSelector::Point(_) | NodeSelector::Group(_) => {}
        }
        selected.sort_unstable();
        selected.dedup();
        for &n in &selected {
            for d in &support.fixed {
                fixed.insert((n, d.index()));
            }
        }
        support_nodes.push(selected);
    }

    Ok((support_nodes, fixed))
}

/// The knots (nodes whose rotations enter an equation) and the beam, quadrangle and triangle
/// elements doubled at them.
#[allow(clippy::type_complexity)]
fn knots(
    mesh: &Mesh,
    equations: &[Equation],
    n_structure: usize,
    beam_midside: &[Option<usize>],
    quad_midside: &[Option<[usize; 4]>],
    triangle_midside: &[[usize; 3]],
) -> (
    BTreeSet<usize>,
    BTreeSet<usize>,
    BTreeSet<usize>,
    BTreeSet<usize>,
) {
    let mut knots = BTreeSet::new();
    for eq in equations {
        for &((node, comp), _) in &eq.terms {
            if comp >= 3 && node < n_structure {
                knots.insert(node);
            }
        }
    }
    let mut twin_beams = BTreeSet::new();
    let mut twin_shells = BTreeSet::new();
    let mut twin_triangles = BTreeSet::new();
    let mut covered = BTreeSet::new();
    for &k in &knots {
        if covered.contains(&k) {
            continue;
        }
        if let Some(e) = mesh.beams.iter().position(|b| b.nodes.contains(&k)) {
            twin_beams.insert(e);
            covered.extend(mesh.beams[e].nodes);
        } else if let Some(e) = (0..mesh.shells.len()).find(|&e| {
            mesh.shells[e].nodes.contains(&k) || quad_midside[e].is_some_and(|m| m.contains(&k))
        }) {
            twin_shells.insert(e);
            covered.extend(mesh.shells[e].nodes);
            covered.extend(quad_midside[e].iter().flatten());
        } else if let Some(e) = (0..mesh.triangles.len())
            .find(|&e| mesh.triangles[e].nodes.contains(&k) || triangle_midside[e].contains(&k))
        {
            twin_triangles.insert(e);
            covered.extend(mesh.triangles[e].nodes);
            covered.extend(triangle_midside[e]);
        } else if let Some(m) = beam_midside.iter().position(|m| *m == Some(k)) {
            twin_beams.insert(m);
        }
    }

    (knots, twin_beams, twin_shells, twin_triangles)
}

/// The ccx names of the materials the beams and shells use, and those that need a halved
/// variant for knot copies.
fn materials<'a>(
    design: &'a Design,
    mesh: &Mesh,
    twin_beams: &BTreeSet<usize>,
    twin_shells: &BTreeSet<usize>,
    twin_triangles: &BTreeSet<usize>,
) -> (BTreeMap<&'a str, String>, BTreeSet<&'a str>) {
    let mut used_materials = BTreeSet::new();
    let mut halved_materials = BTreeSet::new();
    for b in &design.beams {
        used_materials.insert(b.material.as_str());
    }
    for s in &design.shells {
        used_materials.insert(s.material.as_str());
    }
    for &e in twin_beams {
        halved_materials.insert(design.beams[mesh.beams[e].line].material.as_str());
    }
    for &e in twin_shells {
        halved_materials.insert(design.shells[mesh.shells[e].patch].material.as_str());
    }
    for &e in twin_triangles {
        halved_materials.insert(design.shells[mesh.triangles[e].patch].material.as_str());
    }
    let mut material_names = BTreeMap::new();
    for (k, name) in design
        .materials
        .keys()
        .filter(|n| used_materials.contains(n.as_str()))
        .enumerate()
    {
        material_names.insert(name.as_str(), format!("M{}_{}", k + 1, sanitized(name)));
    }
    (material_names, halved_materials)
}
