//! Geometry → mesh: beam lines into 2-node elements, shell patches into grids of 4-node quads
//! (or, with `"triangles": true`, of 3-node triangles, two per grid cell).
//!
//! Every design point used by a feature becomes one mesh node. Nodes generated inside beam lines
//! and on or inside shell patches are merged with any node within the coincidence tolerance
//! (1e-9 of the model's bounding-box diagonal), so beams and shells sharing a point, an edge or a
//! line with matching divisions are connected. Two design points are never merged with each
//! other: the two points of a joint must stay distinct nodes (a hinge between merged nodes would
//! be welded shut), and any other pair of distinct points at the same place is an error, since
//! silently welding them or leaving them apart would both surprise someone.
//!
//! A shell patch is mapped bilinearly from its corners, so skewed and tapered planar
//! quadrilaterals give straight-sided grids with matching edge nodes. A triangle patch uses the
//! same grid nodes and splits each cell along a diagonal ([`crate::design::ShellPatch`]
//! documents the pattern), so a quad patch and a triangle patch with matching divisions along
//! a shared edge are connected.
//!
//! Imported meshes ([`crate::design::mesh_files`]) come last: each node of an imported element
//! merges with the node already within the tolerance (a design point, a generated node, a node
//! of an earlier mesh file) or becomes a new one, and the elements are taken as they are. The
//! physical groups of the files become named node sets ([`Mesh::groups`]).

pub mod gmsh;

use rustc_hash::FxHashMap;
use std::collections::BTreeMap;

use nalgebra::Vector3;

use crate::design::mesh_files::IMPORTED;
use crate::design::{Design, Diagonals, Joint, NodeSelector};
use crate::error::Error;

/// A 2-node beam element of the mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct BeamRecord {
    /// Mesh node indices.
    pub nodes: [usize; 2],
    /// Index of the design's beam line it was generated from.
    pub line: usize,
    /// Reference direction of the section's local z axis.
    pub orientation: Vector3<f64>,
}

/// A 4-node shell element of the mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct ShellRecord {
    /// Mesh node indices, counter-clockwise about the patch normal.
    pub nodes: [usize; 4],
    /// Index of the design's shell patch it was generated from.
    pub patch: usize,
}

/// A 3-node shell element of the mesh (a [`crate::element::shell_triangle`] element).
#[derive(Debug, Clone, PartialEq)]
pub struct TriangleRecord {
    /// Mesh node indices, counter-clockwise about the shell normal.
    pub nodes: [usize; 3],
    /// Index of the design's shell patch that carries its thickness, material and part.
    pub patch: usize,
}

/// The meshed geometry of a design.
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    /// Node coordinates in m.
    pub nodes: Vec<Vector3<f64>>,
    /// Node of each design point, `None` for points no feature uses.
    pub point_nodes: Vec<Option<usize>>,
    /// Beam elements.
    pub beams: Vec<BeamRecord>,
    /// 4-node shell elements.
    pub shells: Vec<ShellRecord>,
    /// 3-node shell elements.
    pub triangles: Vec<TriangleRecord>,
    /// Coincidence tolerance used for merging, m.
    pub tolerance: f64,
    /// The physical groups of imported meshes: name → mesh nodes (ascending). Nodes of a group
    /// that no element uses are not part of the structure and are left out.
    pub groups: BTreeMap<String, Vec<usize>>,
}

/// Default local z reference of a beam: global z, or global y for a beam along z.
pub fn default_orientation(axis: &Vector3<f64>) -> Vector3<f64> {
    let a = axis.normalize();
    if a.z.abs() > 0.999 {
        Vector3::y()
    } else {
        Vector3::z()
    }
}

/// Spatial hash of nodes for merging within a tolerance.
struct NodeTable {
    nodes: Vec<Vector3<f64>>,
    /// Node indices per grid cell; looked up only, never iterated, so output order stays
    /// deterministic (Fx hashing: each query looks up 27 cells, and SipHash's resistance to
    /// chosen keys buys nothing for coordinates).
    cells: FxHashMap<[i64; 3], Vec<usize>>,
    cell: f64,
    tolerance: f64,
}

impl NodeTable {
    fn new(tolerance: f64) -> Self {
        Self {
            nodes: Vec::new(),
            cells: FxHashMap::default(),
            cell: tolerance * 4.0,
            tolerance,
        }
    }

    fn key(&self, p: &Vector3<f64>) -> [i64; 3] {
        [
            (p.x / self.cell).floor() as i64,
            (p.y / self.cell).floor() as i64,
            (p.z / self.cell).floor() as i64,
        ]
    }

    /// All nodes within the tolerance of `p`, ascending.
    fn near(&self, p: &Vector3<f64>) -> Vec<usize> {
        let k = self.key(p);
        let mut found = Vec::new();
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(list) = self.cells.get(&[k[0] + dx, k[1] + dy, k[2] + dz]) {
                        for &i in list {
                            if (self.nodes[i] - p).norm() <= self.tolerance {
                                found.push(i);
                            }
                        }
                    }
                }
            }
        }
        found.sort_unstable();
        found.dedup();
        found
    }

    fn insert(&mut self, p: Vector3<f64>) -> usize {
        let i = self.nodes.len();
        let k = self.key(&p);
        self.nodes.push(p);
        self.cells.entry(k).or_default().push(i);
        i
    }
}

impl Mesh {
    /// Meshes a validated design. `file` names the source in error messages.
    pub fn generate(design: &Design, file: &str) -> Result<Mesh, Error> {
        let tolerance = design.coincidence_tolerance();
        let mut table = NodeTable::new(tolerance);
        let npoints = design.points.len();
        let point = |i: usize| {
            let p = design.points[i];
            Vector3::new(p[0], p[1], p[2])
        };

        // Points that may legitimately share a location: the two ends of a joint, a rigid
        // link or a spring.
        let mut joined: Vec<[usize; 2]> = Vec::new();
        for j in &design.joints {
            match j {
                Joint::Revolute { points, .. } => joined.push(*points),
            }
        }
        joined.extend(design.rigid_links.iter().map(|l| l.points));
        joined.extend(
            design
                .springs
                .iter()
                .filter(|s| s.points.len() == 2)
                .map(|s| [s.points[0], s.points[1]]),
        );
        joined.extend(
            design
                .dampers
                .iter()
                .filter(|d| d.points.len() == 2)
                .map(|d| [d.points[0], d.points[1]]),
        );
        let is_joined = |a: usize, b: usize| {
            joined
                .iter()
                .any(|p| (p[0] == a && p[1] == b) || (p[0] == b && p[1] == a))
        };

        let mut used = vec![false; npoints];
        for b in design.beams.iter().filter(|b| b.points[0] != IMPORTED) {
            used[b.points[0]] = true;
            used[b.points[1]] = true;
        }
        for s in design.shells.iter().filter(|s| s.points[0] != IMPORTED) {
            for &p in &s.points {
                used[p] = true;
            }
        }
        for pm in &design.point_masses {
            used[pm.point] = true;
        }
        for s in &design.springs {
            for &p in &s.points {
                used[p] = true;
            }
        }
        for d in &design.dampers {
            for &p in &d.points {
                used[p] = true;
            }
        }
        for l in &design.rigid_links {
            used[l.points[0]] = true;
            used[l.points[1]] = true;
        }
        for j in &design.joints {
            match j {
                Joint::Revolute { points, .. } => {
                    used[points[0]] = true;
                    used[points[1]] = true;
                }
            }
        }

        let mut point_nodes = vec![None; npoints];
        let mut node_point: Vec<Option<usize>> = Vec::new();
        for i in 0..npoints {
            if !used[i] {
                continue;
            }
            let p = point(i);
            for other in table.near(&p) {
                let q = node_point[other].expect("only point nodes exist yet");
                if !is_joined(i, q) {
                    return Err(Error::invalid(
                        file,
                        format!("points[{i}]"),
                        format!(
                            "points {q} and {i} are at the same place {:?} but are not joined: use one point for a rigid connection, or join them with a joint, rigid link or spring",
                            design.points[i]
                        ),
                    ));
                }
            }
            let node = table.insert(p);
            node_point.push(Some(i));
            point_nodes[i] = Some(node);
        }

        // Generated node: merge with the unique node within the tolerance, or create one.
        let generated = |table: &mut NodeTable,
                         node_point: &mut Vec<Option<usize>>,
                         p: Vector3<f64>,
                         path: &str|
         -> Result<usize, Error> {
            let near = table.near(&p);
            match near.as_slice() {
                [] => {
                    node_point.push(None);
                    Ok(table.insert(p))
                }
                [one] => Ok(*one),
                [a, b, ..] => Err(Error::invalid(
                    file,
                    path,
                    format!(
                        "a mesh node at {:?} falls on {} distinct nodes (points {} and {}, e.g. the two sides of a joint): move the joint off this line or patch",
                        [p.x, p.y, p.z],
                        near.len(),
                        describe(node_point[*a]),
                        describe(node_point[*b])
                    ),
                )),
            }
        };

        let mut beams = Vec::new();
        for (li, line) in design.beams.iter().enumerate() {
            if line.points[0] == IMPORTED {
                continue;
            }
            let path = format!("beams[{li}]");
            let (pa, pb) = (line.points[0], line.points[1]);
            let (xa, xb) = (point(pa), point(pb));
            let orientation = match line.orientation {
                Some(o) => Vector3::new(o[0], o[1], o[2]).normalize(),
                None => default_orientation(&(xb - xa)),
            };
            let n = line.elements;
            let mut chain = Vec::with_capacity(n + 1);
            chain.push(point_nodes[pa].expect("used point"));
            for k in 1..n {
                let t = k as f64 / n as f64;
                chain.push(generated(
                    &mut table,
                    &mut node_point,
                    xa + (xb - xa) * t,
                    &path,
                )?);
            }
            chain.push(point_nodes[pb].expect("used point"));
            for w in chain.windows(2) {
                if w[0] == w[1] {
                    return Err(Error::invalid(
                        file,
                        path.clone(),
                        "two consecutive nodes of the beam coincide",
                    ));
                }
                beams.push(BeamRecord {
                    nodes: [w[0], w[1]],
                    line: li,
                    orientation,
                });
            }
        }

        let mut shells = Vec::new();
        let mut triangles = Vec::new();
        for (si, patch) in design.shells.iter().enumerate() {
            if patch.points[0] == IMPORTED {
                continue;
            }
            let path = format!("shells[{si}]");
            let c = patch.points.map(point);
            let [n, m] = patch.elements;
            let mut grid = vec![0usize; (n + 1) * (m + 1)];
            for j in 0..=m {
                for i in 0..=n {
                    let node = match (i, j) {
                        (0, 0) => point_nodes[patch.points[0]].expect("used point"),
                        (i, 0) if i == n => point_nodes[patch.points[1]].expect("used point"),
                        (i, j) if i == n && j == m => {
                            point_nodes[patch.points[2]].expect("used point")
                        }
                        (0, j) if j == m => point_nodes[patch.points[3]].expect("used point"),
                        _ => {
                            let (s, t) = (i as f64 / n as f64, j as f64 / m as f64);
                            let p = c[0] * ((1.0 - s) * (1.0 - t))
                                + c[1] * (s * (1.0 - t))
                                + c[2] * (s * t)
                                + c[3] * ((1.0 - s) * t);
                            generated(&mut table, &mut node_point, p, &path)?
                        }
                    };
                    grid[j * (n + 1) + i] = node;
                }
            }
            for j in 0..m {
                for i in 0..n {
                    let at = |i: usize, j: usize| grid[j * (n + 1) + i];
                    let [a, b, c, d] = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)];
                    if !patch.triangles {
                        shells.push(ShellRecord {
                            nodes: [a, b, c, d],
                            patch: si,
                        });
                        continue;
                    }
                    let flip = patch.diagonals == Some(Diagonals::Alternating) && (i + j) % 2 == 1;
                    let pair = if flip {
                        [[a, b, d], [b, c, d]]
                    } else {
                        [[a, b, c], [a, c, d]]
                    };
                    triangles.extend(pair.map(|nodes| TriangleRecord { nodes, patch: si }));
                }
            }
        }

        // Imported meshes: merge their element nodes, then take their elements.
        let imported_patch: Vec<usize> = (0..design.shells.len())
            .filter(|&p| design.is_imported_patch(p))
            .collect();
        let imported_line: Vec<usize> = (0..design.beams.len())
            .filter(|&l| design.is_imported_line(l))
            .collect();
        let (patch_sources, line_sources) = design.imported_sources();
        let mut groups: BTreeMap<String, Vec<usize>> = BTreeMap::new();
        let mut node_maps: Vec<Vec<Option<usize>>> = Vec::new();
        for (i, m) in design.mesh_files.iter().enumerate() {
            let Some(im) = &m.loaded else {
                node_maps.push(Vec::new());
                continue;
            };
            let path = format!("mesh_files[{i}]");
            let mut map = vec![None; im.nodes.len()];
            let attach = m
                .attach_point
                .and_then(|p| point_nodes.get(p).copied().flatten());
            for k in im.element_nodes() {
                let near = table.near(&im.nodes[k]);
                map[k] = Some(match attach {
                    Some(a) if near.len() > 1 && near.contains(&a) => a,
                    _ => generated(&mut table, &mut node_point, im.nodes[k], &path)?,
                });
            }
            for (name, list) in &im.groups {
                let mut ns: Vec<usize> = list.iter().filter_map(|&k| map[k]).collect();
                ns.sort_unstable();
                ns.dedup();
                groups.insert(name.clone(), ns);
            }
            node_maps.push(map);
        }
        let node = |i: usize, k: usize| node_maps[i][k].expect("element node mapped");
        for (&(i, j), &patch) in patch_sources.iter().zip(&imported_patch) {
            let im = design.mesh_files[i].loaded.as_ref().expect("loaded");
            for q in &im.quads[j] {
                shells.push(ShellRecord {
                    nodes: q.nodes.map(|k| node(i, k)),
                    patch,
                });
            }
            for t in &im.triangles[j] {
                triangles.push(TriangleRecord {
                    nodes: t.nodes.map(|k| node(i, k)),
                    patch,
                });
            }
        }
        for (&(i, j), &line) in line_sources.iter().zip(&imported_line) {
            let im = design.mesh_files[i].loaded.as_ref().expect("loaded");
            let given = design.beams[line]
                .orientation
                .map(|o| Vector3::new(o[0], o[1], o[2]).normalize());
            for l in &im.lines[j] {
                let nodes = l.nodes.map(|k| node(i, k));
                if nodes[0] == nodes[1] {
                    return Err(Error::invalid(
                        file,
                        format!("mesh_files[{i}].beams[{j}]"),
                        format!(
                            "the two nodes of element {} of {} merge into one",
                            l.tag, im.path
                        ),
                    ));
                }
                let axis = table.nodes[nodes[1]] - table.nodes[nodes[0]];
                beams.push(BeamRecord {
                    nodes,
                    line,
                    orientation: given.unwrap_or_else(|| default_orientation(&axis)),
                });
            }
        }

        Ok(Mesh {
            nodes: table.nodes,
            point_nodes,
            beams,
            shells,
            triangles,
            tolerance,
            groups,
        })
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Number of shell elements of both kinds. Per-shell-element results (stress states,
    /// prestress resultants, VTU cells) list the 4-node shells of [`Mesh::shells`] first,
    /// then the 3-node shells of [`Mesh::triangles`]: shell element `k` is quad `k` for
    /// `k < shells.len()`, else triangle `k − shells.len()`.
    pub fn shell_element_count(&self) -> usize {
        self.shells.len() + self.triangles.len()
    }

    /// Design patch and nodes of shell element `k` (quads, then triangles).
    pub fn shell_element(&self, k: usize) -> (usize, &[usize]) {
        match self.shells.get(k) {
            Some(q) => (q.patch, &q.nodes),
            None => {
                let t = &self.triangles[k - self.shells.len()];
                (t.patch, &t.nodes)
            }
        }
    }

    /// Design patch and nodes of every shell element, quads then triangles.
    pub fn shell_elements(&self) -> impl Iterator<Item = (usize, &[usize])> + '_ {
        self.shells
            .iter()
            .map(|q| (q.patch, q.nodes.as_slice()))
            .chain(self.triangles.iter().map(|t| (t.patch, t.nodes.as_slice())))
    }

    /// The nodes a support selector picks, ascending. `path` and `file` name it in errors.
    pub fn select(
        &self,
        design: &Design,
        selector: &NodeSelector,
        file: &str,
        path: &str,
    ) -> Result<Vec<usize>, Error> {
        let node_of = |p: usize, key: &str| {
            self.point_nodes.get(p).copied().flatten().ok_or_else(|| {
                Error::invalid(
                    file,
                    format!("{path}.{key}"),
                    format!("point {p} is not part of the structure (no beam, shell, mass, spring, link or joint uses it)"),
                )
            })
        };
        match selector {
            NodeSelector::Group(name) => match self.groups.get(name) {
                Some(nodes) if !nodes.is_empty() => Ok(nodes.clone()),
                Some(_) => Err(Error::invalid(
                    file,
                    format!("{path}.at.group"),
                    format!("the physical group {name:?} has no node on the structure's elements"),
                )),
                None => Err(Error::invalid(
                    file,
                    format!("{path}.at.group"),
                    format!(
                        "no physical group {name:?} in the design's mesh files (their groups: {:?})",
                        self.groups.keys().collect::<Vec<_>>()
                    ),
                )),
            },
            NodeSelector::Point(p) => Ok(vec![node_of(*p, "at.point")?]),
            NodeSelector::All => Ok((0..self.nodes.len()).collect()),
            NodeSelector::Line([p, q]) => {
                let coords = |i: usize| {
                    let c = design.points[i];
                    Vector3::new(c[0], c[1], c[2])
                };
                let (a, b) = (coords(*p), coords(*q));
                let ab = b - a;
                let len2 = ab.norm_squared();
                let picked: Vec<usize> = self
                    .nodes
                    .iter()
                    .enumerate()
                    .filter(|(_, x)| {
                        let t = (*x - a).dot(&ab) / len2;
                        let closest = a + ab * t.clamp(0.0, 1.0);
                        (*x - closest).norm() <= self.tolerance
                    })
                    .map(|(i, _)| i)
                    .collect();
                if picked.is_empty() {
                    return Err(Error::invalid(
                        file,
                        format!("{path}.at.line"),
                        format!("no mesh node lies on the line from point {p} to point {q}"),
                    ));
                }
                Ok(picked)
            }
        }
    }
}

fn describe(point: Option<usize>) -> String {
    match point {
        Some(p) => p.to_string(),
        None => "(generated)".to_string(),
    }
}

/// The discrete features of a design on mesh nodes, for drawing: springs, rigid links, point
/// masses, and the nodes of a detail worth a view of its own (an actuator's linkage, which is
/// ten times smaller than its wing).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MeshSymbols {
    /// Springs: first node, second node (`None` for a spring to ground), rotational.
    pub springs: Vec<(usize, Option<usize>, bool)>,
    /// Rigid links, master and slave node.
    pub rigid_links: Vec<[usize; 2]>,
    /// Nodes carrying a point mass.
    pub point_masses: Vec<usize>,
    /// A named set of nodes drawn again in a view zoomed on them.
    pub detail: Option<(String, Vec<usize>)>,
}

impl MeshSymbols {
    /// The discrete features of `design` on `mesh`; `detail_parts` names the parts whose beam
    /// nodes form the detail view (none: no detail).
    pub fn of(design: &Design, mesh: &Mesh, detail: Option<(&str, &[&str])>) -> Self {
        let node = |p: usize| mesh.point_nodes.get(p).copied().flatten();
        let springs = design
            .springs
            .iter()
            .filter_map(|s| {
                let a = node(*s.points.first()?)?;
                let b = s.points.get(1).and_then(|&p| node(p));
                Some((a, b, s.rotation_axis.is_some()))
            })
            .collect();
        let rigid_links = design
            .rigid_links
            .iter()
            .filter_map(|l| Some([node(l.points[0])?, node(l.points[1])?]))
            .collect();
        let point_masses = design
            .point_masses
            .iter()
            .filter(|m| m.mass > 0.0)
            .filter_map(|m| node(m.point))
            .collect();
        let detail = detail.and_then(|(name, parts)| {
            let mut nodes: Vec<usize> = mesh
                .beams
                .iter()
                .filter(|b| {
                    design.beams[b.line]
                        .part
                        .as_deref()
                        .is_some_and(|p| parts.contains(&p))
                })
                .flat_map(|b| b.nodes)
                .collect();
            nodes.sort_unstable();
            nodes.dedup();
            (!nodes.is_empty()).then(|| (name.to_string(), nodes))
        });
        Self {
            springs,
            rigid_links,
            point_masses,
            detail,
        }
    }
}
