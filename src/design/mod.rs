//! The design JSON: a structure described by geometry, which flapmodal meshes itself.
//!
//! Units are SI throughout (m, kg, s, N, Pa); angles in the file are in degrees. A design lists
//! named materials and beam sections, a table of points, and the features built on them:
//! beam lines (meshed into 2-node frame elements), quadrilateral shell patches (meshed into a grid
//! of 4-node shells), point masses, springs, rigid links, revolute joints and supports. Every list
//! may be absent or empty.
//!
//! Loading is strict, in the spirit of CalculiX's input checks: unknown keys, missing references,
//! non-physical properties and degenerate geometry are errors that name the file and the key path
//! (`shells[2].thickness`), never silently repaired. [`Design::from_json_str`] parses,
//! [`Design::validate`] checks everything that can be checked before meshing.

pub mod actuator;
pub mod damping;
pub mod harmonic;
pub mod loads;
pub mod mesh_files;
pub mod prestress;
mod validate;

pub use damping::{Damper, Damping, DampingAnchor, PartLossFactor, RayleighSpec};

pub use validate::{COINCIDENCE_TOLERANCE, MAX_ELEMENTS, MAX_FLAPPING_FREQUENCY_HZ, MAX_MODES};

use std::collections::BTreeMap;
use std::path::Path;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::error::Error;
use crate::material::Isotropic;

/// Default number of modes computed when the design and the command line are silent.
pub const DEFAULT_MODES: usize = 6;

/// A structure to analyse.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Design {
    /// Name of the design; reports are written to `<out>/<name>/`.
    pub name: String,
    /// Unit system; only `"SI"` (m, kg, s, N, Pa) is accepted.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub units: Option<String>,
    /// Named isotropic materials.
    #[serde(default, deserialize_with = "unique_keys")]
    pub materials: BTreeMap<String, Isotropic>,
    /// Named beam cross-sections.
    #[serde(default, deserialize_with = "unique_keys")]
    pub sections: BTreeMap<String, SectionSpec>,
    /// Point coordinates `[x, y, z]` in m, referred to by index.
    #[serde(default)]
    pub points: Vec<[f64; 3]>,
    /// Beam lines, each meshed into `elements` 2-node frame elements. After loading, the
    /// `beams` entries of `mesh_files` follow as beam lines with explicit elements
    /// ([`mesh_files`]; not written back when the design is serialised).
    #[serde(default, serialize_with = "authored_beams")]
    pub beams: Vec<BeamLine>,
    /// Planar quadrilateral shell patches, each meshed into an `[n, m]` grid of 4-node shells.
    /// After loading, the `shells` entries of `mesh_files` follow as patches with explicit
    /// elements ([`mesh_files`]; not written back when the design is serialised).
    #[serde(default, serialize_with = "authored_shells")]
    pub shells: Vec<ShellPatch>,
    /// Shells and beams imported from Gmsh MSH files ([`mesh_files`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub mesh_files: Vec<mesh_files::MeshFile>,
    /// Concentrated masses at points.
    #[serde(default)]
    pub point_masses: Vec<PointMass>,
    /// Linear springs between two points or from a point to ground.
    #[serde(default)]
    pub springs: Vec<Spring>,
    /// Rigid links: the second point follows the first as a rigid body.
    #[serde(default)]
    pub rigid_links: Vec<RigidLink>,
    /// Joints between two coincident points.
    #[serde(default)]
    pub joints: Vec<Joint>,
    /// Fixed degrees of freedom.
    #[serde(default)]
    pub supports: Vec<Support>,
    /// Damping: Rayleigh (or two anchor ratios) and per-part loss factors ([`damping`]);
    /// absent means undamped unless materials, dampers or joints carry damping.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<Damping>,
    /// Viscous dashpots between two points or from a point to ground ([`Damper`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub dampers: Vec<Damper>,
    /// Number of modes to compute (default 6).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub modes: Option<usize>,
    /// Parts that are the joints of a compliant mechanism (a pseudo-rigid-body spring, a
    /// flexure): a mode storing most of its strain energy in them is reported as a mechanism
    /// mode. An actuator names its compliant segment here itself.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub compliant_joints: Vec<String>,
    /// A flapping-wing actuator described by its dimensions; flapmodal generates the points,
    /// beams, shells, joints, springs and supports from it ([`actuator`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actuator: Option<actuator::ActuatorSpec>,
    /// Prestress for prestressed modes and buckling: absent (none), `"loads"`, or explicit
    /// membrane tensions and axial forces ([`prestress`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub prestress: Option<prestress::Prestress>,
    /// Static loads: gravity, point loads, line loads and pressures ([`loads`]); what
    /// `flapmodal static` solves for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub loads: Option<loads::Loads>,
    /// Harmonic response: frequency range, excitation and responses ([`harmonic`]); what
    /// `flapmodal frf` computes the frequency response for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub harmonic: Option<harmonic::Harmonic>,
}

/// A beam cross-section, by shape. Width lies along the beam's local y axis, height along its
/// local z axis (the `orientation` direction).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum SectionSpec {
    /// Solid rectangle, m.
    Rectangle { width: f64, height: f64 },
    /// Solid circle, m.
    Circle { diameter: f64 },
    /// Circular tube, m.
    Tube {
        outer_diameter: f64,
        inner_diameter: f64,
    },
    /// Explicit properties: area (m²), second moments about local y and z (m⁴), torsion constant
    /// (m⁴), optional Timoshenko shear factor (absent: Euler–Bernoulli, rigid in shear).
    General {
        area: f64,
        iy: f64,
        iz: f64,
        j: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        shear_factor: Option<f64>,
        /// Optional extreme-fibre distances from the centroid along local y and z (m), for the
        /// bending stress of a static analysis; without them only forces and moments are
        /// reported.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        c_y: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        c_z: Option<f64>,
    },
}

/// A straight beam between two points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BeamLine {
    /// Start and end point indices.
    pub points: [usize; 2],
    /// Name of a section in `sections`.
    pub section: String,
    /// Name of a material in `materials`.
    pub material: String,
    /// Number of 2-node elements along the line (default 1).
    #[serde(default = "one")]
    pub elements: usize,
    /// Reference direction of the local z axis (the section's height direction). Default:
    /// global z, or global y for a beam parallel to z.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orientation: Option<[f64; 3]>,
    /// Name of the part this feature belongs to (e.g. "spar"); modes report the share of
    /// their strain energy stored in each part. Default: "beams", "shells" or "springs".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub part: Option<String>,
}

/// A planar quadrilateral shell patch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ShellPatch {
    /// Corner point indices, in order around the patch.
    pub points: [usize; 4],
    /// Thickness in m.
    pub thickness: f64,
    /// Name of a material in `materials`.
    pub material: String,
    /// Divisions `[n, m]`: n along corner 0→1, m along corner 1→2 (default `[1, 1]`).
    #[serde(default = "one_by_one")]
    pub elements: [usize; 2],
    /// Mesh the patch into 3-node shells instead of 4-node ones (default false): each grid
    /// cell `(i, j)` with corners `a = (i, j)`, `b = (i+1, j)`, `c = (i+1, j+1)`,
    /// `d = (i, j+1)` (i along corner 0→1) is split along its diagonal a–c into the triangles
    /// `[a, b, c]` and `[a, c, d]`, both counter-clockwise like the quadrilateral; with
    /// `"diagonals": "alternating"` the cells with odd `i + j` are split along b–d instead
    /// (`[a, b, d]`, `[b, c, d]`), a pattern without a preferred direction.
    #[serde(default, skip_serializing_if = "is_false")]
    pub triangles: bool,
    /// Diagonal pattern of a `triangles` patch: `"uniform"` (default) or `"alternating"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub diagonals: Option<Diagonals>,
    /// Name of the part this feature belongs to (e.g. "spar"); modes report the share of
    /// their strain energy stored in each part. Default: "beams", "shells" or "springs".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub part: Option<String>,
}

/// Diagonal pattern of a shell patch meshed into triangles ([`ShellPatch::triangles`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Diagonals {
    /// Every cell split along the diagonal from its corner (i, j) to (i+1, j+1).
    #[default]
    Uniform,
    /// Alternate cells split along the other diagonal (a checkerboard of diagonals).
    Alternating,
}

fn is_false(b: &bool) -> bool {
    !*b
}

/// A concentrated mass.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PointMass {
    /// Point index.
    pub point: usize,
    /// Mass in kg (translational, all three directions).
    pub mass: f64,
    /// Optional rotary inertia `[Ixx, Iyy, Izz]` about the global axes through the point, kg·m².
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia: Option<[f64; 3]>,
    /// Name of the part the mass belongs to (kinetic energy shares); default "point masses".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub part: Option<String>,
}

/// A linear spring: `E = ½ k (n·(u₂ − u₁))²` on translations or rotations, with `u₂ = 0` when
/// only one point is given (a spring to ground).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Spring {
    /// One point (grounded spring) or two points.
    pub points: Vec<usize>,
    /// Stiffness: N/m for a translational spring, N·m/rad for a rotational one.
    pub stiffness: f64,
    /// Direction of a translational spring.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub translation_axis: Option<[f64; 3]>,
    /// Axis of a rotational (torsional) spring.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotation_axis: Option<[f64; 3]>,
    /// Name of the part this feature belongs to (e.g. "spar"); modes report the share of
    /// their strain energy stored in each part. Default: "beams", "shells" or "springs".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub part: Option<String>,
}

impl Spring {
    /// The spring's unit direction and the offset of the DOFs it acts on within a node (0:
    /// translations, 3: rotations); `None` when it has no axis (refused by validation).
    pub fn axis_and_offset(&self) -> Option<(nalgebra::Vector3<f64>, usize)> {
        let (axis, offset) = match (&self.translation_axis, &self.rotation_axis) {
            (Some(a), _) => (a, 0),
            (_, Some(a)) => (a, 3),
            _ => return None,
        };
        Some((
            nalgebra::Vector3::new(axis[0], axis[1], axis[2]).normalize(),
            offset,
        ))
    }
}

/// The second point moves with the first as a rigid body (master first).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RigidLink {
    /// `[master, slave]` point indices.
    pub points: [usize; 2],
}

/// A joint between two coincident points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Joint {
    /// Ties the points in all DOFs except the rotation about `axis`; `damping` (N·m·s/rad) is
    /// a rotational dashpot on that relative rotation.
    Revolute {
        points: [usize; 2],
        axis: [f64; 3],
        #[serde(default, skip_serializing_if = "Option::is_none")]
        damping: Option<f64>,
    },
}

/// Fixed DOFs on a selection of mesh nodes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Support {
    /// Which nodes.
    pub at: NodeSelector,
    /// Which DOFs of each selected node are fixed.
    pub fixed: Vec<Dof>,
}

/// A set of mesh nodes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum NodeSelector {
    /// The node at one point.
    Point(usize),
    /// Every mesh node on the straight segment between two points (ends included).
    Line([usize; 2]),
    /// Every node of the mesh.
    All,
    /// Every node of the elements of a physical group of the design's mesh files, of any
    /// dimension ([`mesh_files`]).
    Group(String),
}

/// A nodal degree of freedom.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize, JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum Dof {
    Ux,
    Uy,
    Uz,
    Rx,
    Ry,
    Rz,
}

impl Dof {
    /// Position in the node's `[ux, uy, uz, rx, ry, rz]` block.
    pub fn index(self) -> usize {
        self as usize
    }

    /// All six, in nodal order.
    pub const ALL: [Dof; 6] = [Dof::Ux, Dof::Uy, Dof::Uz, Dof::Rx, Dof::Ry, Dof::Rz];
}

/// Parses JSON into `T`, reporting the key path, line and column of the first error.
pub(crate) fn parse_json<T: serde::de::DeserializeOwned>(
    text: &str,
    file: &str,
) -> Result<T, Error> {
    let deserializer = &mut serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(deserializer).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        Error::Json {
            file: file.to_string(),
            path: if path == "." { String::new() } else { path },
            line: inner.line(),
            column: inner.column(),
            message: strip_position(&inner.to_string()),
        }
    })
}

/// Reads a whole input file, naming it in the error.
pub(crate) fn read_text(path: &Path) -> Result<String, Error> {
    std::fs::read_to_string(path).map_err(|source| Error::Read {
        file: path.display().to_string(),
        source,
    })
}

/// serde_json appends " at line L column C"; the error already says where.
fn strip_position(message: &str) -> String {
    match message.rfind(" at line ") {
        Some(i) if message[i..].contains(" column ") => message[..i].to_string(),
        _ => message.to_string(),
    }
}

/// A name → value map that rejects a name given twice (serde_json would keep the last one
/// silently, and a typo-duplicated material would quietly replace the first).
fn unique_keys<'de, D, V>(deserializer: D) -> Result<BTreeMap<String, V>, D::Error>
where
    D: serde::Deserializer<'de>,
    V: Deserialize<'de>,
{
    struct Unique<V>(std::marker::PhantomData<V>);
    impl<'de, V: Deserialize<'de>> serde::de::Visitor<'de> for Unique<V> {
        type Value = BTreeMap<String, V>;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("an object of uniquely named entries")
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(
            self,
            mut map: A,
        ) -> Result<Self::Value, A::Error> {
            let mut out = BTreeMap::new();
            while let Some(key) = map.next_key::<String>()? {
                if out.contains_key(&key) {
                    return Err(serde::de::Error::custom(format!(
                        "the name {key:?} is defined twice"
                    )));
                }
                let value = map.next_value()?;
                out.insert(key, value);
            }
            Ok(out)
        }
    }
    deserializer.deserialize_map(Unique(std::marker::PhantomData))
}

fn authored_beams<S: serde::Serializer>(beams: &[BeamLine], s: S) -> Result<S::Ok, S::Error> {
    s.collect_seq(beams.iter().filter(|b| b.points[0] != mesh_files::IMPORTED))
}

fn authored_shells<S: serde::Serializer>(shells: &[ShellPatch], s: S) -> Result<S::Ok, S::Error> {
    s.collect_seq(
        shells
            .iter()
            .filter(|p| p.points[0] != mesh_files::IMPORTED),
    )
}

fn one() -> usize {
    1
}

fn one_by_one() -> [usize; 2] {
    [1, 1]
}

impl Design {
    /// Parses a design from JSON text. `file` names the source in error messages, and its
    /// directory is where the paths of `mesh_files` start.
    pub fn from_json_str(text: &str, file: &str) -> Result<Self, Error> {
        let mut design: Design = parse_json(text, file)?;
        let wing_mesh = design
            .actuator
            .as_ref()
            .is_some_and(|a| a.wing.as_ref().is_some_and(|w| w.mesh.is_some()));
        if !design.mesh_files.is_empty() || wing_mesh {
            let base = Path::new(file).parent().unwrap_or(Path::new(""));
            design.import_mesh_files(base, file)?;
        }
        design.validate(file)?;
        Ok(design)
    }

    /// Reads, parses and validates a design file.
    pub fn load(path: &Path) -> Result<Self, Error> {
        let file = path.display().to_string();
        Self::from_json_str(&read_text(path)?, &file)
    }

    /// Number of modes requested by the design, or the default.
    pub fn requested_modes(&self) -> usize {
        self.modes.unwrap_or(DEFAULT_MODES)
    }
}
