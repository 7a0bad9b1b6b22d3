//! The `mesh_files` section of a design: shells and beams imported from Gmsh MSH files.
//!
//! ```json
//! "mesh_files": [
//!   { "file": "../meshes/bird-wing.msh", "scale": 0.001,
//!     "shells": [ { "group": "membrane", "thickness": 5e-5, "material": "pet", "part": "wing membrane" } ],
//!     "beams":  [ { "group": "spar", "section": "spar_tube", "material": "carbon", "orientation": [0, 0, 1] } ],
//!     "transform": { "rotate_deg": [0, 0, 90], "translate": [0, 0.01, 0] } }
//! ]
//! ```
//!
//! - `file` is relative to the design file's directory. The reader is [`crate::mesh::gmsh`]
//!   (MSH 4.1 ASCII and binary, MSH 2.2 ASCII).
//! - Coordinates become `x' = R_z R_y R_x (scale · x) + translate`: `scale` (> 0, default 1)
//!   multiplies coordinates only (thicknesses and sections stay SI), then the rotations about the
//!   global x, y and z axes (degrees, in that order), then the translation (m).
//! - Each `shells` entry maps a Gmsh physical surface group to a shell property (thickness,
//!   material, part). It becomes one entry of the design's shell patches, numbered after the
//!   patches the design lists itself, in the order of `mesh_files` and their `shells`; that index
//!   is what `loads.pressures[].shell` and `prestress.shells[].shell` name. Its 4-node
//!   quadrangles become MITC4 shells and its 3-node triangles DKT shells
//!   ([`crate::element::shell_triangle`]), each with its own normal (from the node order Gmsh
//!   gives it): pressures act along each element's normal, explicit membrane prestress in axes
//!   with e₁ the global x axis projected on each element ([`super::prestress::imported_axes`]).
//! - Each `beams` entry maps a physical curve group of 2-node lines to a beam property (section,
//!   material, part, orientation of the section's local z; default as for beam lines, per
//!   element). It becomes one beam line, numbered after the design's own.
//! - Any physical group, of any dimension, selects the nodes of all its elements where the
//!   design takes a node set: `"at": { "group": "root" }` in `supports` (Gmsh point groups are
//!   1-node elements, type 15; line groups not listed under `beams` are node sets, not beams).
//!   Group names are global across the design's mesh files: a name defined in two files is an
//!   error. Groups the design does not mention are allowed.
//! - Coincident nodes (within [`super::COINCIDENCE_TOLERANCE`] of the model's size) merge: the
//!   duplicates inside one file (with a warning), the nodes of two files, and a mesh node with a
//!   design point or a node generated on a beam line or shell patch. So joints, springs, point
//!   masses and the design's beams attach to an imported mesh through a design point placed at
//!   one of its nodes. A mesh node that falls on both points of a joint is an error (which side
//!   it belongs to is ambiguous).
//!
//! Checks (errors name the design file and the key, and the mesh file and element tag): the
//! scale and transform, an entry with neither shells nor beams, unknown groups, a surface group
//! under `beams` or a shells group without surface elements, higher-order or volume elements
//! (by Gmsh type), degenerate or inverted (non-convex, self-crossing) elements, duplicate element
//! tags; warnings: duplicate nodes merged, shells whose orientation flips across an edge, edges
//! shared by more than two shells (non-manifold), a mesh in several disconnected pieces, warped
//! quadrangles (the worst warp), and a mesh whose size suggests a unit slip (a mesh drawn in
//! millimetres without `scale`).

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

use nalgebra::{Rotation3, Vector3};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::{BeamLine, Design, ShellPatch};
use crate::error::Error;
use crate::mesh::gmsh;

mod import;

use import::import;

/// Point index marking a shell patch or beam line imported from a mesh file (its elements are
/// explicit; it has no corner or end points).
pub const IMPORTED: usize = usize::MAX;

/// Quadrangle warping (distance from the mean plane over the mean edge length) above which the
/// import warns; the element itself refuses [`crate::element::shell::WARPING_LIMIT`].
pub const WARP_WARNING: f64 = 0.01;

/// Mesh extents (bounding-box diagonal, m, after scale) outside which the import suspects a
/// unit slip: flapping-wing structures span centimetres to a metre or two.
pub const PLAUSIBLE_SIZE_M: [f64; 2] = [1e-3, 20.0];

/// One imported mesh file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MeshFile {
    /// Path of the `.msh` file, relative to the design file.
    pub file: String,
    /// Factor on the file's coordinates (0.001 for a mesh drawn in mm); default 1.
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub scale: f64,
    /// Rigid placement after scaling.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transform: Option<Transform>,
    /// Surface groups that become shells.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub shells: Vec<ShellGroup>,
    /// Curve groups that become beams.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub beams: Vec<BeamGroup>,
    /// The file as read and placed (set when the design is loaded).
    #[serde(skip)]
    #[schemars(skip)]
    pub loaded: Option<Arc<ImportedMesh>>,
    /// A design point whose node takes a mesh node that falls on several coincident nodes
    /// (an actuator's wing at D, where the rocker and the ground pivot meet).
    #[serde(skip)]
    #[schemars(skip)]
    pub attach_point: Option<usize>,
}

fn one() -> f64 {
    1.0
}

fn is_one(v: &f64) -> bool {
    *v == 1.0
}

/// Rotation (degrees about global x, then y, then z) and translation (m).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Transform {
    #[serde(default)]
    pub translate: [f64; 3],
    #[serde(default)]
    pub rotate_deg: [f64; 3],
}

impl Transform {
    /// `x ↦ R_z R_y R_x x + t`.
    pub fn apply(&self, x: Vector3<f64>) -> Vector3<f64> {
        let [a, b, c] = self.rotate_deg.map(f64::to_radians);
        let r = Rotation3::from_axis_angle(&Vector3::z_axis(), c)
            * Rotation3::from_axis_angle(&Vector3::y_axis(), b)
            * Rotation3::from_axis_angle(&Vector3::x_axis(), a);
        r * x + Vector3::from(self.translate)
    }
}

/// A physical surface group meshed into shells.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ShellGroup {
    /// Gmsh physical group name.
    pub group: String,
    /// Thickness in m.
    pub thickness: f64,
    /// Name of a material in `materials`.
    pub material: String,
    /// Part name (strain and kinetic energy shares); default "shells".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub part: Option<String>,
}

/// A physical curve group of 2-node lines meshed into beams.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BeamGroup {
    /// Gmsh physical group name.
    pub group: String,
    /// Name of a section in `sections`.
    pub section: String,
    /// Name of a material in `materials`.
    pub material: String,
    /// Part name; default "beams".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub part: Option<String>,
    /// Reference direction of the section's local z axis (as for beam lines).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orientation: Option<[f64; 3]>,
}

/// (mesh file, entry) of an imported shell patch or beam line.
pub(crate) type Source = (usize, usize);

/// An element of an imported mesh: its nodes (indices into [`ImportedMesh::nodes`]) and Gmsh tag.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Imported<const N: usize> {
    pub nodes: [usize; N],
    pub tag: u64,
}

/// A mesh file read, placed and checked.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ImportedMesh {
    /// The file as named in errors (the path opened).
    pub path: String,
    /// Format read ("4.1 binary", …).
    pub format: String,
    /// Distinct node positions in m, global axes (duplicates within the file merged).
    pub nodes: Vec<Vector3<f64>>,
    /// Per `shells` entry: its quadrangles.
    pub quads: Vec<Vec<Imported<4>>>,
    /// Per `shells` entry: its triangles.
    pub triangles: Vec<Vec<Imported<3>>>,
    /// Per `beams` entry: its 2-node lines.
    pub lines: Vec<Vec<Imported<2>>>,
    /// Per `beams` entry: its `orientation` turned with the mesh (global axes).
    pub beam_orientations: Vec<Option<[f64; 3]>>,
    /// Every physical group: name → its nodes (ascending, indices into `nodes`).
    pub groups: BTreeMap<String, Vec<usize>>,
    /// Plausible-but-suspicious findings.
    pub warnings: Vec<String>,
}

impl ImportedMesh {
    /// Nodes used by the structure's elements (shells and beams), ascending.
    pub fn element_nodes(&self) -> Vec<usize> {
        let mut used: Vec<usize> = self
            .quads
            .iter()
            .flatten()
            .flat_map(|e| e.nodes)
            .chain(self.triangles.iter().flatten().flat_map(|e| e.nodes))
            .chain(self.lines.iter().flatten().flat_map(|e| e.nodes))
            .collect();
        used.sort_unstable();
        used.dedup();
        used
    }
}

impl Design {
    /// True when shell patch `p` comes from a mesh file.
    pub fn is_imported_patch(&self, p: usize) -> bool {
        self.shells.get(p).is_some_and(|s| s.points[0] == IMPORTED)
    }

    /// True when beam line `l` comes from a mesh file.
    pub fn is_imported_line(&self, l: usize) -> bool {
        self.beams.get(l).is_some_and(|b| b.points[0] == IMPORTED)
    }

    /// Warnings gathered while importing the mesh files (an actuator's wing mesh included).
    pub fn import_warnings(&self) -> Vec<String> {
        self.mesh_files
            .iter()
            .filter_map(|m| m.loaded.as_ref())
            .flat_map(|m| m.warnings.iter().cloned())
            .collect()
    }

    /// Reads every mesh file (relative to `base`), places and checks it, and appends one shell
    /// patch per `shells` entry and one beam line per `beams` entry. `file` names the design.
    pub fn import_mesh_files(&mut self, base: &Path, file: &str) -> Result<(), Error> {
        for (i, s) in self.shells.iter().enumerate() {
            if s.points.contains(&IMPORTED) {
                return Err(Error::invalid(
                    file,
                    format!("shells[{i}].points"),
                    "point index out of range",
                ));
            }
        }
        for (i, b) in self.beams.iter().enumerate() {
            if b.points.contains(&IMPORTED) {
                return Err(Error::invalid(
                    file,
                    format!("beams[{i}].points"),
                    "point index out of range",
                ));
            }
        }
        let mut owner: BTreeMap<String, String> = BTreeMap::new();
        let wing = self
            .actuator
            .as_ref()
            .and_then(|a| a.wing.as_ref()?.mesh.clone())
            .map(|m| ("actuator.wing.mesh".to_string(), m));
        let entries: Vec<(String, MeshFile)> = self
            .mesh_files
            .iter()
            .enumerate()
            .map(|(i, m)| (format!("mesh_files[{i}]"), m.clone()))
            .chain(wing)
            .collect();
        let mut loaded = Vec::with_capacity(entries.len());
        for (key, spec) in &entries {
            let path = base.join(&spec.file);
            let shown = path.display().to_string();
            if spec.file.trim().is_empty() {
                return Err(Error::invalid(file, format!("{key}.file"), "is empty"));
            }
            let bytes = std::fs::read(&path).map_err(|e| {
                Error::invalid(
                    file,
                    format!("{key}.file"),
                    format!("cannot read {shown}: {e}"),
                )
            })?;
            let msh = gmsh::parse(&bytes, &shown)?;
            let imported = import(self, spec, &msh, &shown, file, key)?;
            for name in imported.groups.keys() {
                if let Some(other) = owner.get(name) {
                    return Err(Error::invalid(
                        file,
                        key.clone(),
                        format!(
                            "{shown} defines the physical group {name:?}, which {other} defines too: group names are global across the design's mesh files"
                        ),
                    ));
                }
                owner.insert(name.clone(), key.clone());
            }
            loaded.push(Arc::new(imported));
        }
        let n = self.mesh_files.len();
        for (i, m) in loaded.into_iter().enumerate() {
            if i < n {
                self.mesh_files[i].loaded = Some(m);
            } else if let Some(w) = self
                .actuator
                .as_mut()
                .and_then(|a| a.wing.as_mut()?.mesh.as_mut())
            {
                w.loaded = Some(m);
            }
        }
        self.attach_imported();
        Ok(())
    }

    /// Appends the shell patches and beam lines of the loaded mesh files (after removing any
    /// appended before).
    pub fn attach_imported(&mut self) {
        self.shells.retain(|s| s.points[0] != IMPORTED);
        self.beams.retain(|b| b.points[0] != IMPORTED);
        for m in &self.mesh_files {
            if m.loaded.is_none() {
                continue;
            }
            for g in &m.shells {
                self.shells.push(ShellPatch {
                    points: [IMPORTED; 4],
                    thickness: g.thickness,
                    material: g.material.clone(),
                    elements: [1, 1],
                    triangles: false,
                    diagonals: None,
                    part: g.part.clone(),
                });
            }
            let placed = m.loaded.as_ref().expect("loaded");
            for (j, g) in m.beams.iter().enumerate() {
                self.beams.push(BeamLine {
                    points: [IMPORTED; 2],
                    section: g.section.clone(),
                    material: g.material.clone(),
                    elements: 1,
                    orientation: placed.beam_orientations.get(j).copied().flatten(),
                    part: g.part.clone(),
                });
            }
        }
    }

    /// For each imported patch or line, in design order: (mesh file, entry).
    pub(crate) fn imported_sources(&self) -> (Vec<Source>, Vec<Source>) {
        let mut shells = Vec::new();
        let mut beams = Vec::new();
        for (i, m) in self.mesh_files.iter().enumerate() {
            if m.loaded.is_none() {
                continue;
            }
            shells.extend((0..m.shells.len()).map(|j| (i, j)));
            beams.extend((0..m.beams.len()).map(|j| (i, j)));
        }
        (shells, beams)
    }

    /// Imported elements in all (shells and beams), for the element limit.
    pub(crate) fn imported_element_count(&self) -> usize {
        self.mesh_files
            .iter()
            .filter_map(|m| m.loaded.as_ref())
            .map(|m| {
                m.quads.iter().map(Vec::len).sum::<usize>()
                    + m.triangles.iter().map(Vec::len).sum::<usize>()
                    + m.lines.iter().map(Vec::len).sum::<usize>()
            })
            .sum()
    }

    /// The physical group names of all loaded mesh files.
    pub fn mesh_group_names(&self) -> Vec<&str> {
        let mut names: Vec<&str> = self
            .mesh_files
            .iter()
            .filter_map(|m| m.loaded.as_ref())
            .flat_map(|m| m.groups.keys().map(String::as_str))
            .collect();
        names.sort_unstable();
        names
    }
}

/// An actuator's meshed wing ([`super::actuator::Wing::mesh`]) placed in the wing frame: the
/// mesh's x along `span` (unit, outward along the spar), y along `aft` (unit, chordwise), z
/// along `span × aft`, its origin at `root` (the rocker's pivot D). The file must have been
/// loaded with the design. A mesh node at the origin attaches to design point `root_point`
/// (the rocker's node at D) even where other points share the place.
pub fn place_in_wing_frame(
    spec: &MeshFile,
    root_point: usize,
    root: Vector3<f64>,
    span: Vector3<f64>,
    aft: Vector3<f64>,
    file: &str,
) -> Result<MeshFile, Error> {
    let Some(loaded) = &spec.loaded else {
        return Err(Error::invalid(
            file,
            "actuator.wing.mesh",
            "the wing mesh was not read with the design (load the design from its file)",
        ));
    };
    let normal = span.cross(&aft);
    let turn = |x: &Vector3<f64>| span * x.x + aft * x.y + normal * x.z;
    let mut placed = (**loaded).clone();
    for x in placed.nodes.iter_mut() {
        *x = root + turn(x);
    }
    for o in placed.beam_orientations.iter_mut().flatten() {
        let v = turn(&Vector3::from(*o));
        *o = [v.x, v.y, v.z];
    }
    let mut out = spec.clone();
    out.loaded = Some(Arc::new(placed));
    out.attach_point = Some(root_point);
    Ok(out)
}
