//! CalculiX input deck (`.inp`, Abaqus keyword syntax) of a meshed design: the same nodes,
//! elements, sections, masses, springs, constraints and supports, and a `*FREQUENCY` step for
//! the requested number of modes. The deck targets CalculiX 2.20 (`ccx -i NAME`; CalculiX
//! CrunchiX User's Manual 2.20 by G. Dhondt: §6.2 element types, §6.4 boundary conditions and
//! knots, §7 input deck format); every mapping below was checked by running ccx 2.20 on small
//! models against flapmodal (`tests/export_calculix.rs`).
//!
//! What maps to what (SI units are kept; CalculiX has none of its own):
//! - mesh node `i` → `*NODE` `i + 1`; numbers are written in at most 20 characters (the field
//!   width ccx reads) with 13 significant digits or more, always with a decimal point;
//! - beam line with a rectangle → `B31` (ccx expands it into `C3D8I` bricks),
//!   `*BEAM SECTION, SECTION=RECT`: thickness in the 1-direction = `width`, in the 2-direction
//!   = `height`, and direction 1 = flapmodal's local y axis. CalculiX's 2-direction is then
//!   t × n₁ = local z, the height direction, so `iy = w h³/12` governs the same plane in both
//!   codes (checked with a cantilever carrying a spring that stiffens one plane only);
//! - circle and tube → `B32R` with one generated midside node per element (ccx 2.20 accepts
//!   `SECTION=CIRC` and `SECTION=PIPE` only on quadratic beams; expanded into `C3D20R`); the
//!   pipe is given by outer radius and wall thickness;
//! - general section → refused: ccx 2.20 has no beam element taking A, I, J directly in a
//!   frequency step (`SECTION=GENERAL` needs the user element `U1`, which refuses dynamics);
//! - shell patch → `S4` (ccx expands it into `C3D8I`), `*SHELL SECTION` with the thickness; the
//!   nodes keep flapmodal's counter-clockwise order, so the normals of a patch agree;
//! - material → `*MATERIAL` with `*ELASTIC` (E, ν) and `*DENSITY`;
//! - point mass → a `MASS` element with `*MASS`; translational spring `½ k (n·(u₂ − u₁))²` →
//!   `SPRING2` (two points) or `SPRING1` (to ground) on DOF 1 of an `*ORIENTATION` whose first
//!   axis is n;
//! - revolute joint and rigid link → `*EQUATION`s, the same linear equations flapmodal eliminates
//!   ([`crate::assembly::constraints`]), brought to reduced echelon form over the slave node's
//!   DOFs so that each has its own dependent (first) term; terms on DOFs fixed by supports are
//!   dropped (they are zero) and an equation left empty is redundant. A rigid-link slave that
//!   belongs to no beam or shell has no rotations in ccx; its rotations equal its master's, so
//!   they are replaced by the master's wherever they occur;
//! - rotational spring `½ k (n·(θ₂ − θ₁))²` and rotary inertia `½ I_c θ̇_c²` → a helper node h
//!   whose DOF 1 is tied by an `*EQUATION` to `n·(θ₂ − θ₁)` (or θ_c), DOFs 2 and 3 fixed, with a
//!   `SPRING1` of stiffness k (or a `MASS` element of mass I_c) on it: the same energy;
//! - support → an `*NSET` of the selected nodes and `*BOUNDARY` on the fixed DOFs. Midside
//!   nodes on a supported line are selected as mesh nodes are. Rotations of nodes that belong to
//!   no beam or shell do not exist in ccx, so fixing them is left out;
//! - Rayleigh damping is not exported: a `*FREQUENCY` step computes undamped modes, as flapmodal
//!   does before it assigns damping ratios (a comment says so).
//!
//! **Knots.** ccx gives a beam or shell node rotational DOFs only where it expands the node into
//! a "knot", a rigid connection of the expanded nodes to a reference node and a rotation node;
//! it does so where element groups of different direction, section, thickness or offset meet.
//! Elsewhere an `*EQUATION` on a rotation is ignored without a message (checked: six equations
//! tying two collinear beams acted as a ball joint). Every node whose rotations enter an equation
//! is therefore made a knot: one element at that node is written twice, each copy with half the
//! density and Young's modulus (so their sum is the element), the second copy offset by 1e-9 of
//! its thickness, which puts it in an element group of its own. The model changes by that
//! offset only, ~1e-9 relative; the knot makes the cross-section rigid at the node, as ccx's
//! knots at frame corners do.
//!
//! The expansion into bricks makes ccx's frequencies differ from flapmodal's Timoshenko frame and
//! MITC4 shell by the two discretisation errors: a fraction of a percent for slender beams in
//! bending, up to ~8 % in torsion-dominated modes (one brick across a section cannot warp, so
//! ccx's GJ is high), a few percent for a coarse plate mesh (the single-layer C3D8I expansion of
//! S4 is stiffer than MITC4 and converges to the same limit).

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;

use nalgebra::Vector3;

use crate::assembly::constraints::{self, ConstraintEquation};
use crate::design::{Design, Dof, NodeSelector, SectionSpec, MAX_MODES};
use crate::element::beam::beam_local_frame;
use crate::element::DOFS_PER_NODE;
use crate::error::Error;
use crate::mesh::Mesh;

pub mod harmonic;
pub mod loads;

/// Widest numeric field ccx reads (`f20.0` in its keyword readers).
const FIELD_WIDTH: usize = 20;

/// Data entries per line in sets (ccx accepts 16; 8 keeps lines short).
const SET_ENTRIES_PER_LINE: usize = 8;

/// Terms per data line of an `*EQUATION` (four, as in Abaqus).
const EQUATION_TERMS_PER_LINE: usize = 4;

/// Offset, in thicknesses, of the second copy of a knot element: above ccx's 1e-10 threshold
/// for "same offset", far below anything physical.
const KNOT_OFFSET: f64 = 1e-9;

/// Element edge over thickness above which ccx's S4 expansion (one layer of C3D8I bricks) is
/// far too stiff: measured on a cantilevered 0.3 m × 0.12 m PET strip meshed 24 × 6, +9 % on
/// mode 1 and a factor three on mode 3 at 250 (50 µm), +1.5 … +10 % at 12.5 (1 mm).
const THIN_SHELL_ASPECT: f64 = 50.0;

/// Coefficients below this fraction of a constraint's largest are round-off.
const COEFFICIENT_TOLERANCE: f64 = 1e-12;

/// How a beam line is written.
#[derive(Debug, Clone, Copy, PartialEq)]
enum BeamKind {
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
    fn element_type(self) -> &'static str {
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
type NodeDof = (usize, usize);

/// An `*EQUATION` `Σ c u = 0`, dependent term first, with the design key it comes from.
struct Equation {
    path: String,
    terms: Vec<(NodeDof, f64)>,
}

const DOF_NAMES: [&str; 6] = ["ux", "uy", "uz", "rx", "ry", "rz"];

/// A number in at most [`FIELD_WIDTH`] characters: the shortest representation that reads back
/// exactly when it fits, else 13 significant digits (relative rounding ≤ 5e-14). The mantissa
/// always has a decimal point: ccx's `*SPRING` reader takes a first entry without one for a
/// DOF number, not a stiffness.
fn num(x: f64) -> String {
    let with_point = |s: String| match s.find('e') {
        Some(e) if !s[..e].contains('.') => format!("{}.0{}", &s[..e], &s[e..]),
        _ => s,
    };
    let exact = with_point(format!("{x:e}"));
    if exact.len() <= FIELD_WIDTH {
        return exact;
    }
    let rounded = format!("{x:.12e}");
    match rounded.find('e') {
        // Trailing zeros of the mantissa carry nothing: 2.500000000000e-2 → 2.5e-2.
        Some(e) => {
            let mantissa = rounded[..e].trim_end_matches('0');
            let mantissa = if mantissa.ends_with('.') {
                format!("{mantissa}0")
            } else {
                mantissa.to_string()
            };
            format!("{mantissa}{}", &rounded[e..])
        }
        None => rounded,
    }
}

/// Writes 1-based ids, [`SET_ENTRIES_PER_LINE`] to a line.
fn write_id_lines(out: &mut String, ids: &[usize]) {
    for chunk in ids.chunks(SET_ENTRIES_PER_LINE) {
        let line: Vec<String> = chunk.iter().map(|i| i.to_string()).collect();
        let _ = writeln!(out, "{}", line.join(", "));
    }
}

/// A material or set name that ccx accepts (letters, digits, `_`; ccx upper-cases names).
fn sanitized(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_uppercase()
            } else {
                '_'
            }
        })
        .take(40)
        .collect();
    if s.is_empty() {
        "UNNAMED".to_string()
    } else {
        s
    }
}

/// Unit vector of a direction, or an error naming the key.
fn unit(v: &[f64; 3], file: &str, path: &str) -> Result<Vector3<f64>, Error> {
    let d = Vector3::new(v[0], v[1], v[2]);
    let n = d.norm();
    if !(n.is_finite() && n > 0.0) {
        return Err(Error::invalid(
            file,
            path,
            format!("must be a non-zero finite direction vector, found {v:?}"),
        ));
    }
    Ok(d / n)
}

/// The mesh node of a design point, or an error if the point has none.
fn point_node(mesh: &Mesh, point: usize, file: &str, path: &str) -> Result<usize, Error> {
    mesh.point_nodes
        .get(point)
        .copied()
        .flatten()
        .ok_or_else(|| {
            Error::invalid(
                file,
                path,
                format!(
                "point {point} has no node in the mesh (was the mesh generated from this design?)"
            ),
            )
        })
}

/// Brings the equations of one joint, link or helper to reduced echelon form: each gets a
/// pivot (coefficient 1, written first) that no other equation of the deck uses as its
/// dependent and that is absent from the group's other equations; the slave node's DOFs are
/// preferred, as flapmodal's elimination does. Equations left empty are redundant and dropped.
fn echelon(
    mut group: Vec<BTreeMap<NodeDof, f64>>,
    slave: Option<usize>,
    used: &mut BTreeSet<NodeDof>,
) -> Result<Vec<Vec<(NodeDof, f64)>>, String> {
    let scale = group
        .iter()
        .flat_map(|e| e.values())
        .fold(0.0_f64, |m, c| m.max(c.abs()));
    let tiny = COEFFICIENT_TOLERANCE * scale;
    let mut pivots: Vec<Option<NodeDof>> = vec![None; group.len()];
    for i in 0..group.len() {
        group[i].retain(|_, c| c.abs() > tiny);
        if group[i].is_empty() {
            continue;
        }
        let free: Vec<(NodeDof, f64)> = group[i]
            .iter()
            .filter(|(k, _)| !used.contains(k))
            .map(|(k, c)| (*k, *c))
            .collect();
        let largest = free.iter().fold(0.0_f64, |m, (_, c)| m.max(c.abs()));
        let best = |prefer: bool| {
            free.iter()
                .filter(|(k, c)| (!prefer || Some(k.0) == slave) && c.abs() >= 0.5 * largest)
                .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()).then(b.0.cmp(&a.0)))
                .copied()
        };
        let Some((pivot, cp)) = best(true).or_else(|| best(false)) else {
            return Err(
                "every DOF of one of its equations is already the dependent DOF of another constraint, which a ccx *EQUATION cannot express"
                    .to_string(),
            );
        };
        for c in group[i].values_mut() {
            *c /= cp;
        }
        let row = group[i].clone();
        for (j, other) in group.iter_mut().enumerate() {
            if j == i {
                continue;
            }
            if let Some(f) = other.get(&pivot).copied() {
                for (k, c) in &row {
                    *other.entry(*k).or_insert(0.0) -= f * c;
                }
                other.remove(&pivot);
                other.retain(|_, c| c.abs() > tiny);
            }
        }
        used.insert(pivot);
        pivots[i] = Some(pivot);
    }
    Ok(group
        .into_iter()
        .zip(pivots)
        .filter_map(|(eq, pivot)| {
            let pivot = pivot?;
            let mut terms = vec![(pivot, eq[&pivot])];
            terms.extend(
                eq.iter()
                    .filter(|(k, _)| **k != pivot)
                    .map(|(k, c)| (*k, *c)),
            );
            Some(terms)
        })
        .collect())
}

/// Refuses what ccx 2.20 cannot represent, naming the design key.
fn check_representable(design: &Design, file: &str) -> Result<(), Error> {
    for line in &design.beams {
        if let Some(SectionSpec::General { .. }) = design.sections.get(&line.section) {
            return Err(Error::invalid(
                file,
                format!("sections.{}.general", line.section),
                "cannot be exported to CalculiX 2.20: its beam sections are RECT, CIRC, PIPE and BOX, and SECTION=GENERAL needs the user element U1, which ccx refuses in a frequency step; give the section as a rectangle, circle or tube",
            ));
        }
    }
    for (i, s) in design.springs.iter().enumerate() {
        if s.translation_axis.is_some() == s.rotation_axis.is_some() {
            return Err(Error::invalid(
                file,
                format!("springs[{i}]"),
                "give exactly one of translation_axis or rotation_axis",
            ));
        }
        if s.points.is_empty() || s.points.len() > 2 {
            return Err(Error::invalid(
                file,
                format!("springs[{i}].points"),
                format!(
                    "needs one point (spring to ground) or two, found {}",
                    s.points.len()
                ),
            ));
        }
    }
    Ok(())
}

/// Writes the meshed `design` as a CalculiX 2.20 input deck with a `*FREQUENCY` step for the
/// lowest `modes` modes and returns its text. `mesh` must be `Mesh::generate(design, file)` (an
/// actuator design must be expanded first, `Design::expand_actuator`); `file` names the design
/// in errors and in the deck's header.
///
/// One `*ELSET` per design beam line (`BEAM_<i>`) and shell patch (`SHELL_<i>`), with
/// `_KNOT`/`_KNOT_TWIN` sets for the elements doubled at knots, one section per set, an `*NSET`
/// per support (`SUPPORT_<i>`). What ccx cannot represent (general beam sections) is an
/// [`Error::Invalid`] naming the design key; see the module docs for the mapping.
pub fn write_inp(design: &Design, mesh: &Mesh, modes: usize, file: &str) -> Result<String, Error> {
    write_inp_step(design, mesh, &Step::Frequency { modes }, file)
}

/// The analysis step of an exported deck (`flapmodal export --step`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Step {
    /// `*FREQUENCY` for the lowest `modes` modes (the default).
    Frequency { modes: usize },
    /// `*STATIC` with the design's `loads` ([`loads`]).
    Static,
    /// `*BUCKLE` for the lowest `modes` load factors of the design's `loads` (the load cards
    /// of [`Step::Static`] inside the buckling step, which ccx scales).
    Buckle { modes: usize },
    /// `*FREQUENCY` for `modes` modes, then `*STEADY STATE DYNAMICS` under the design's
    /// `harmonic` excitation with its Rayleigh damping ([`harmonic`]).
    SteadyState { modes: usize },
}

/// [`write_inp`] with a chosen analysis step. A `*STATIC` step needs the design's `loads`
/// (error at key `loads` otherwise); see [`loads`] for how each load is written.
pub fn write_inp_step(
    design: &Design,
    mesh: &Mesh,
    step: &Step,
    file: &str,
) -> Result<String, Error> {
    let modes = match *step {
        Step::Frequency { modes } | Step::Buckle { modes } | Step::SteadyState { modes } => modes,
        Step::Static => 1,
    };
    let preloaded = matches!(step, Step::Frequency { .. })
        && matches!(
            design.prestress,
            Some(crate::design::prestress::Prestress::Keyword(_))
        );
    if modes == 0 || modes > MAX_MODES {
        return Err(Error::invalid(
            file,
            "modes",
            format!("must be between 1 and {MAX_MODES}, found {modes}"),
        ));
    }
    if (matches!(step, Step::Static | Step::Buckle { .. }) || preloaded)
        && !design.loads.as_ref().is_some_and(|l| !l.is_empty())
    {
        return Err(Error::invalid(
            file,
            "loads",
            "a *STATIC step needs loads: add a `loads` section",
        ));
    }
    check_representable(design, file)?;
    let n_mesh = mesh.nodes.len();
    let mesh_error = |what: String| {
        Error::invalid(
            file,
            "mesh",
            format!("{what}: the mesh does not belong to this design"),
        )
    };

    // ── beam lines: kind and direction 1 ───────────────────────────────────────────────────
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
        let (xa, xb) = (p(0)?, p(1)?);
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

    // ── nodes: the mesh's, one midside node per quadratic beam element, helpers later ──────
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
    for s in &mesh.shells {
        for &n in &s.nodes {
            structural[n] = true;
        }
    }

    // ── supports: selected nodes and fixed DOFs ────────────────────────────────────────────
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
            NodeSelector::Point(_) => {}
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

    // ── constraints: rotation aliases of slaves without rotations ──────────────────────────
    let node_of = |p: usize, path: String| point_node(mesh, p, file, &path);
    let mut rotation_alias: BTreeMap<usize, (usize, String)> = BTreeMap::new();
    for (i, l) in design.rigid_links.iter().enumerate() {
        let path = format!("rigid_links[{i}]");
        let a = node_of(l.points[0], format!("{path}.points[0]"))?;
        let b = node_of(l.points[1], format!("{path}.points[1]"))?;
        if !structural[b] && rotation_alias.insert(b, (a, path.clone())).is_some() {
            return Err(Error::invalid(
                file,
                path,
                format!("point {} is the slave of two rigid links", l.points[1]),
            ));
        }
    }
    // The node carrying the rotation of `node` in ccx (a rigid-link master for slaves that
    // belong to no beam or shell), or an error if there is none.
    let rotation_node = |node: usize, path: &str| -> Result<usize, Error> {
        let mut n = node;
        for _ in 0..=rotation_alias.len() {
            if structural.get(n).copied().unwrap_or(false) {
                return Ok(n);
            }
            match rotation_alias.get(&n) {
                Some((master, _)) => n = *master,
                None => break,
            }
        }
        let at = mesh
            .nodes
            .get(node)
            .map(|x| [x.x, x.y, x.z])
            .unwrap_or_default();
        Err(Error::invalid(
            file,
            path,
            format!(
                "acts on the rotations of the node at {at:?}, which belongs to no beam or shell and has no rotational DOFs in ccx (nor a rigid-link master that has)"
            ),
        ))
    };
    for (&b, (_, path)) in &rotation_alias {
        for c in 3..6 {
            if fixed.contains(&(b, c)) {
                return Err(Error::invalid(
                    file,
                    path.as_str(),
                    "a support fixes a rotation of this link's slave, which has no rotational DOFs in ccx: fix the master's rotation instead",
                ));
            }
        }
    }
    // A flapmodal constraint equation on full DOFs as deck terms: rotations moved to the node
    // that carries them, fixed DOFs dropped.
    let convert = |eq: &ConstraintEquation, path: &str| -> Result<BTreeMap<NodeDof, f64>, Error> {
        let mut terms = BTreeMap::new();
        for &(full, c) in &eq.terms {
            let (mut node, comp) = (full / DOFS_PER_NODE, full % DOFS_PER_NODE);
            if fixed.contains(&(node, comp)) {
                continue; // a supported DOF is zero, whether or not ccx has it
            }
            if comp >= 3 {
                node = rotation_node(node, path)?;
            }
            if !fixed.contains(&(node, comp)) {
                *terms.entry((node, comp)).or_insert(0.0) += c;
            }
        }
        Ok(terms)
    };

    let mut equations: Vec<Equation> = Vec::new();
    let mut dependents: BTreeSet<NodeDof> = BTreeSet::new();
    let mut add_group = |path: String,
                         group: Vec<BTreeMap<NodeDof, f64>>,
                         slave: Option<usize>,
                         equations: &mut Vec<Equation>|
     -> Result<(), Error> {
        let reduced = echelon(group, slave, &mut dependents)
            .map_err(|m| Error::invalid(file, path.as_str(), m))?;
        equations.extend(reduced.into_iter().map(|terms| Equation {
            path: path.clone(),
            terms,
        }));
        Ok(())
    };
    for (i, j) in design.joints.iter().enumerate() {
        match j {
            crate::design::Joint::Revolute { points, axis, .. } => {
                let path = format!("joints[{i}].revolute");
                let a = node_of(points[0], format!("{path}.points[0]"))?;
                let b = node_of(points[1], format!("{path}.points[1]"))?;
                let n = unit(axis, file, &format!("{path}.axis"))?;
                let group = constraints::revolute_joint(a, b, &n)
                    .iter()
                    .map(|eq| convert(eq, &path))
                    .collect::<Result<Vec<_>, _>>()?;
                add_group(path, group, Some(b), &mut equations)?;
            }
        }
    }
    for (i, l) in design.rigid_links.iter().enumerate() {
        let path = format!("rigid_links[{i}]");
        let a = node_of(l.points[0], format!("{path}.points[0]"))?;
        let b = node_of(l.points[1], format!("{path}.points[1]"))?;
        let d = mesh.nodes[b] - mesh.nodes[a];
        let group = constraints::rigid_link(a, b, &d)
            .iter()
            .filter(|eq| {
                // θ_b − θ_a = 0 of a slave without rotations: its rotations are the master's.
                !(rotation_alias.contains_key(&b)
                    && eq.terms.iter().all(|&(f, _)| f % DOFS_PER_NODE >= 3))
            })
            .map(|eq| convert(eq, &path))
            .collect::<Result<Vec<_>, _>>()?;
        add_group(path, group, Some(b), &mut equations)?;
    }

    // ── helper nodes: rotational springs and rotary inertia ────────────────────────────────
    struct Helper {
        node: usize,
        /// Stiffness (N·m/rad) of a SPRING1, or mass (kg·m²) of a MASS element, on DOF 1.
        spring: Option<f64>,
        mass: Option<f64>,
        what: String,
    }
    let mut helpers: Vec<Helper> = Vec::new();
    let mut translational_springs = Vec::new();
    for (i, s) in design.springs.iter().enumerate() {
        let path = format!("springs[{i}]");
        let mut ends = Vec::with_capacity(2);
        for (k, &p) in s.points.iter().enumerate() {
            ends.push(node_of(p, format!("{path}.points[{k}]"))?);
        }
        match (&s.translation_axis, &s.rotation_axis) {
            (Some(a), None) => {
                let axis = unit(a, file, &format!("{path}.translation_axis"))?;
                translational_springs.push((i, axis, ends));
            }
            (None, Some(a)) => {
                let axis = unit(a, file, &format!("{path}.rotation_axis"))?;
                // u_h = n·(θ₂ − θ₁), θ₂ = 0 for a spring to ground.
                let h = nodes.len() + helpers.len();
                let mut converted = BTreeMap::new();
                converted.insert((h, 0), 1.0);
                let signs: &[f64] = if ends.len() == 1 {
                    &[1.0]
                } else {
                    &[1.0, -1.0]
                };
                for ((&end, &sign), k) in ends.iter().zip(signs).zip(0..) {
                    if (0..3).all(|c| axis[c] == 0.0 || fixed.contains(&(end, 3 + c))) {
                        continue; // the spring's rotation at this end is supported
                    }
                    let node = rotation_node(end, &format!("{path}.points[{k}]"))?;
                    for c in 0..3 {
                        if axis[c] != 0.0 && !fixed.contains(&(node, 3 + c)) {
                            *converted.entry((node, 3 + c)).or_insert(0.0) -= sign * axis[c];
                        }
                    }
                }
                converted.retain(|_, c: &mut f64| *c != 0.0);
                if converted.len() == 1 {
                    continue; // both ends fixed: the spring is never strained
                }
                helpers.push(Helper {
                    node: h,
                    spring: Some(s.stiffness),
                    mass: None,
                    what: format!(
                        "rotational spring {path}: k = {} N*m/rad about {:?}",
                        num(s.stiffness),
                        [axis.x, axis.y, axis.z]
                    ),
                });
                add_group(path, vec![converted], Some(h), &mut equations)?;
            }
            _ => unreachable!("refused by check_representable"),
        }
    }
    for (i, pm) in design.point_masses.iter().enumerate() {
        let Some(inertia) = pm.inertia else { continue };
        let path = format!("point_masses[{i}].inertia");
        let node = node_of(pm.point, format!("point_masses[{i}].point"))?;
        for (c, &value) in inertia.iter().enumerate() {
            if value == 0.0 {
                continue;
            }
            if fixed.contains(&(node, 3 + c)) {
                continue; // the rotation is supported: the inertia never moves
            }
            let carrier = rotation_node(node, &path)?;
            if fixed.contains(&(carrier, 3 + c)) {
                continue; // the rotation is fixed: the inertia never moves
            }
            let h = nodes.len() + helpers.len();
            let mut eq = BTreeMap::new();
            eq.insert((h, 0), 1.0);
            eq.insert((carrier, 3 + c), -1.0);
            helpers.push(Helper {
                node: h,
                spring: None,
                mass: Some(value),
                what: format!(
                    "rotary inertia {path}[{c}]: {} kg*m^2 about {}",
                    num(value),
                    ["x", "y", "z"][c]
                ),
            });
            add_group(format!("{path}[{c}]"), vec![eq], Some(h), &mut equations)?;
        }
    }
    for h in &helpers {
        // Any point of the model will do; the helper's DOFs 2 and 3 are fixed.
        nodes.push(mesh.nodes.first().copied().unwrap_or_else(Vector3::zeros));
        debug_assert_eq!(nodes.len(), h.node + 1);
    }

    // ── knots: every node whose rotations enter an equation ────────────────────────────────
    let mut knots = BTreeSet::new();
    for eq in &equations {
        for &((node, comp), _) in &eq.terms {
            if comp >= 3 && node < n_structure {
                knots.insert(node);
            }
        }
    }
    let mut twin_beams = BTreeSet::new();
    let mut twin_shells = BTreeSet::new();
    let mut covered = BTreeSet::new();
    for &k in &knots {
        if covered.contains(&k) {
            continue;
        }
        if let Some(e) = mesh.beams.iter().position(|b| b.nodes.contains(&k)) {
            twin_beams.insert(e);
            covered.extend(mesh.beams[e].nodes);
        } else if let Some(e) = mesh.shells.iter().position(|s| s.nodes.contains(&k)) {
            twin_shells.insert(e);
            covered.extend(mesh.shells[e].nodes);
        } else if let Some(m) = beam_midside.iter().position(|m| *m == Some(k)) {
            twin_beams.insert(m);
        }
    }

    // ── materials ──────────────────────────────────────────────────────────────────────────
    let mut used_materials = BTreeSet::new();
    let mut halved_materials = BTreeSet::new();
    for b in &design.beams {
        used_materials.insert(b.material.as_str());
    }
    for s in &design.shells {
        used_materials.insert(s.material.as_str());
    }
    for &e in &twin_beams {
        halved_materials.insert(design.beams[mesh.beams[e].line].material.as_str());
    }
    for &e in &twin_shells {
        halved_materials.insert(design.shells[mesh.shells[e].patch].material.as_str());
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
    let material_name = |name: &str, half: bool, path: String| -> Result<String, Error> {
        let base = material_names
            .get(name)
            .ok_or_else(|| Error::invalid(file, path, format!("no material named {name:?}")))?;
        Ok(if half {
            format!("{base}_HALF")
        } else {
            base.clone()
        })
    };

    // ── header ─────────────────────────────────────────────────────────────────────────────
    let mut out = String::new();
    let masses: Vec<(usize, &crate::design::PointMass)> = design
        .point_masses
        .iter()
        .enumerate()
        .filter(|(_, pm)| pm.mass > 0.0)
        .collect();
    let w = &mut out;
    let _ = writeln!(
        w,
        "** CalculiX 2.20 input deck written by flapmodal {} (flapmodal export --inp)",
        env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(w, "** design: {} (file: {file})", design.name);
    let _ = match step {
        Step::Frequency { .. } => writeln!(
            w,
            "** analysis: *FREQUENCY, the lowest {modes} modes (undamped); units SI: m, kg, s, N, Pa"
        ),
        Step::Static => writeln!(
            w,
            "** analysis: *STATIC under the design's loads (linear); units SI: m, kg, s, N, Pa"
        ),
        Step::SteadyState { .. } => writeln!(
            w,
            "** analysis: *FREQUENCY ({modes} modes), then *STEADY STATE DYNAMICS under the design's harmonic excitation; units SI: m, kg, s, N, Pa"
        ),
        Step::Buckle { .. } => writeln!(
            w,
            "** analysis: *BUCKLE, the lowest {modes} load factors of the design's loads; units SI: m, kg, s, N, Pa"
        ),
    };
    if preloaded {
        let _ = writeln!(
            w,
            "** prestress \"loads\": a *STATIC step under the loads, then *FREQUENCY as a PERTURBATION step (stress stiffness of the static state)"
        );
    }
    if let Some(crate::design::prestress::Prestress::Given(_)) = &design.prestress {
        let _ = writeln!(
            w,
            "** not exported: the design's explicit prestress (ccx takes *INITIAL CONDITIONS, TYPE=STRESS per integration point of its expanded beam and shell elements, which this deck does not write); the deck's modes and load factors are those without it"
        );
    }
    let _ = writeln!(
        w,
        "** model: {n_mesh} mesh nodes, {} midside nodes of B32R beams, {} helper nodes",
        n_structure - n_mesh,
        helpers.len()
    );
    let _ = writeln!(
        w,
        "**   {} beam elements in {} lines (ELSET BEAM_i), {} S4 shells in {} patches (ELSET SHELL_i)",
        mesh.beams.len(),
        design.beams.len(),
        mesh.shells.len(),
        design.shells.len()
    );
    let _ = writeln!(
        w,
        "**   {} point masses, {} springs, {} joints, {} rigid links, {} supports (NSET SUPPORT_i)",
        masses.len(),
        design.springs.len(),
        design.joints.len(),
        design.rigid_links.len(),
        design.supports.len()
    );
    let _ = writeln!(
        w,
        "** mapping: rectangle -> B31, SECTION=RECT, width along direction 1 = local y, height along local z;"
    );
    let _ = writeln!(
        w,
        "**   circle, tube -> B32R, SECTION=CIRC, PIPE; shell -> S4; point mass -> MASS;"
    );
    let _ = writeln!(
        w,
        "**   translational spring -> SPRING1/SPRING2 on DOF 1 of an *ORIENTATION along its axis;"
    );
    let _ = writeln!(
        w,
        "**   joints, rigid links -> *EQUATION; rotational springs, rotary inertia -> *EQUATION to DOF 1"
    );
    let _ = writeln!(
        w,
        "**   of a helper node carrying a SPRING1 or MASS element (DOFs 2, 3 of helpers are fixed)"
    );
    if !knots.is_empty() {
        let _ = writeln!(
            w,
            "** knots: {} nodes whose rotations enter equations; one element at each is written twice,",
            knots.len()
        );
        let _ = writeln!(
            w,
            "**   each copy with half E and half density, the second offset by {KNOT_OFFSET:e} of its thickness,"
        );
        let _ = writeln!(
            w,
            "**   so that ccx makes the node a knot with rotational DOFs (ELSETs *_KNOT, *_KNOT_TWIN)"
        );
    }
    let _ = writeln!(
        w,
        "** ccx expands beams and shells into bricks (C3D8I, C3D20R): its frequencies differ from"
    );
    let _ = writeln!(
        w,
        "**   flapmodal's by the two discretisation errors (torsion of one brick across a section is stiff)"
    );
    if design.damping.is_some() && !matches!(step, Step::SteadyState { .. }) {
        let _ = writeln!(
            w,
            "** not exported: the design's Rayleigh damping (a *FREQUENCY step computes undamped modes,"
        );
        let _ = writeln!(
            w,
            "**   as flapmodal does before it assigns damping ratios)"
        );
    }
    for (pi, patch) in design.shells.iter().enumerate() {
        let edge = mesh
            .shells
            .iter()
            .filter(|e| e.patch == pi)
            .flat_map(|e| {
                (0..4).map(move |k| {
                    (mesh.nodes[e.nodes[(k + 1) % 4]] - mesh.nodes[e.nodes[k]]).norm()
                })
            })
            .fold(0.0_f64, f64::max);
        let aspect = edge / patch.thickness;
        if aspect > THIN_SHELL_ASPECT {
            let _ = writeln!(
                w,
                "** warning: shells[{pi}] has elements {aspect:.0} times wider than thick; ccx's S4 (one layer of"
            );
            let _ = writeln!(
                w,
                "**   C3D8I bricks) locks at such aspect ratios and its shell frequencies come out far too high"
            );
        }
    }
    let zero_masses = design.point_masses.len() - masses.len();
    if zero_masses > 0 {
        let _ = writeln!(
            w,
            "** not exported: {zero_masses} point masses of zero mass (no effect)"
        );
    }
    let _ = writeln!(w, "*HEADING");
    let _ = writeln!(w, "flapmodal design {}", design.name);

    // ── nodes ──────────────────────────────────────────────────────────────────────────────
    let _ = writeln!(w, "*NODE, NSET=NALL");
    for (i, x) in nodes.iter().enumerate() {
        let _ = writeln!(w, "{}, {}, {}, {}", i + 1, num(x.x), num(x.y), num(x.z));
    }

    // ── elements ───────────────────────────────────────────────────────────────────────────
    let mut next_element = 1usize;
    let mut beam_sets: Vec<(String, usize, bool, bool)> = Vec::new(); // name, line, half, offset
    let mut line_elements: Vec<Vec<usize>> = vec![Vec::new(); design.beams.len()];
    for (e, b) in mesh.beams.iter().enumerate() {
        line_elements[b.line].push(e);
    }
    for (li, elements) in line_elements.iter().enumerate() {
        if elements.is_empty() {
            continue;
        }
        let kind = kinds[li];
        let _ = writeln!(
            w,
            "** beam line beams[{li}]: section {:?}, material {:?}",
            design.beams[li].section, design.beams[li].material
        );
        let regular: Vec<usize> = elements
            .iter()
            .copied()
            .filter(|e| !twin_beams.contains(e))
            .collect();
        let doubled: Vec<usize> = elements
            .iter()
            .copied()
            .filter(|e| twin_beams.contains(e))
            .collect();
        let mut block = |name: String, list: &[usize], half: bool, offset: bool, w: &mut String| {
            if list.is_empty() {
                return;
            }
            let _ = writeln!(w, "*ELEMENT, TYPE={}, ELSET={name}", kind.element_type());
            for &e in list {
                let b = &mesh.beams[e];
                let _ = match beam_midside[e] {
                    Some(m) => writeln!(
                        w,
                        "{next_element}, {}, {}, {}",
                        b.nodes[0] + 1,
                        m + 1,
                        b.nodes[1] + 1
                    ),
                    None => writeln!(w, "{next_element}, {}, {}", b.nodes[0] + 1, b.nodes[1] + 1),
                };
                next_element += 1;
            }
            beam_sets.push((name, li, half, offset));
        };
        block(format!("BEAM_{li}"), &regular, false, false, w);
        block(format!("BEAM_{li}_KNOT"), &doubled, true, false, w);
        block(format!("BEAM_{li}_KNOT_TWIN"), &doubled, true, true, w);
    }
    let mut shell_sets: Vec<(String, usize, bool, bool)> = Vec::new();
    let mut patch_elements: Vec<Vec<usize>> = vec![Vec::new(); design.shells.len()];
    for (e, s) in mesh.shells.iter().enumerate() {
        patch_elements[s.patch].push(e);
    }
    for (pi, elements) in patch_elements.iter().enumerate() {
        if elements.is_empty() {
            continue;
        }
        let _ = writeln!(
            w,
            "** shell patch shells[{pi}]: thickness {} m, material {:?}",
            num(design.shells[pi].thickness),
            design.shells[pi].material
        );
        let regular: Vec<usize> = elements
            .iter()
            .copied()
            .filter(|e| !twin_shells.contains(e))
            .collect();
        let doubled: Vec<usize> = elements
            .iter()
            .copied()
            .filter(|e| twin_shells.contains(e))
            .collect();
        let mut block = |name: String, list: &[usize], half: bool, offset: bool, w: &mut String| {
            if list.is_empty() {
                return;
            }
            let _ = writeln!(w, "*ELEMENT, TYPE=S4, ELSET={name}");
            for &e in list {
                let n = mesh.shells[e].nodes;
                let _ = writeln!(
                    w,
                    "{next_element}, {}, {}, {}, {}",
                    n[0] + 1,
                    n[1] + 1,
                    n[2] + 1,
                    n[3] + 1
                );
                next_element += 1;
            }
            shell_sets.push((name, pi, half, offset));
        };
        block(format!("SHELL_{pi}"), &regular, false, false, w);
        block(format!("SHELL_{pi}_KNOT"), &doubled, true, false, w);
        block(format!("SHELL_{pi}_KNOT_TWIN"), &doubled, true, true, w);
    }
    for &(i, pm) in &masses {
        let node = point_node(mesh, pm.point, file, &format!("point_masses[{i}].point"))?;
        let _ = writeln!(w, "** point mass point_masses[{i}] at point {}", pm.point);
        let _ = writeln!(w, "*ELEMENT, TYPE=MASS, ELSET=PMASS_{i}");
        let _ = writeln!(w, "{next_element}, {}", node + 1);
        next_element += 1;
    }
    for (i, axis, ends) in &translational_springs {
        let _ = writeln!(
            w,
            "** spring springs[{i}]: k = {} N/m along {:?}",
            num(design.springs[*i].stiffness),
            [axis.x, axis.y, axis.z]
        );
        let (kind, ids) = match ends.as_slice() {
            [a] => ("SPRING1", (a + 1).to_string()),
            [a, b] => ("SPRING2", format!("{}, {}", a + 1, b + 1)),
            _ => unreachable!("refused by check_representable"),
        };
        let _ = writeln!(w, "*ELEMENT, TYPE={kind}, ELSET=SPRING_{i}");
        let _ = writeln!(w, "{next_element}, {ids}");
        next_element += 1;
    }
    for (k, h) in helpers.iter().enumerate() {
        let _ = writeln!(w, "** helper node {} for the {}", h.node + 1, h.what);
        let kind = if h.spring.is_some() {
            "SPRING1"
        } else {
            "MASS"
        };
        let _ = writeln!(w, "*ELEMENT, TYPE={kind}, ELSET=HELPER_{k}");
        let _ = writeln!(w, "{next_element}, {}", h.node + 1);
        next_element += 1;
    }

    // ── supports: node sets ────────────────────────────────────────────────────────────────
    let mut boundary = String::new();
    for (i, (support, selected)) in design.supports.iter().zip(&support_nodes).enumerate() {
        let ids: Vec<usize> = selected.iter().map(|n| n + 1).collect();
        let dofs: BTreeSet<Dof> = support.fixed.iter().copied().collect();
        let names: Vec<&str> = dofs.iter().map(|d| DOF_NAMES[d.index()]).collect();
        let _ = writeln!(
            w,
            "** support supports[{i}]: {} nodes, fixed {}",
            ids.len(),
            names.join(" ")
        );
        let _ = writeln!(w, "*NSET, NSET=SUPPORT_{i}");
        write_id_lines(w, &ids);
        for d in dofs.iter().filter(|d| d.index() < 3) {
            let _ = writeln!(boundary, "SUPPORT_{i}, {0}, {0}", d.index() + 1);
        }
        let rotations: Vec<&Dof> = dofs.iter().filter(|d| d.index() >= 3).collect();
        if rotations.is_empty() {
            continue;
        }
        let rotating: Vec<usize> = selected
            .iter()
            .filter(|&&n| structural[n])
            .map(|n| n + 1)
            .collect();
        if rotating.is_empty() {
            continue;
        }
        let set = if rotating.len() == ids.len() {
            format!("SUPPORT_{i}")
        } else {
            let _ = writeln!(
                w,
                "** rotations of supports[{i}]: only its beam and shell nodes have rotational DOFs in ccx"
            );
            let _ = writeln!(w, "*NSET, NSET=SUPPORT_{i}_ROT");
            write_id_lines(w, &rotating);
            format!("SUPPORT_{i}_ROT")
        };
        for d in rotations {
            let _ = writeln!(boundary, "{set}, {0}, {0}", d.index() + 1);
        }
    }

    // ── materials and sections ─────────────────────────────────────────────────────────────
    for (name, ccx_name) in &material_names {
        let m = &design.materials[*name];
        let mut variants = vec![(ccx_name.clone(), 1.0)];
        if halved_materials.contains(name) {
            variants.push((format!("{ccx_name}_HALF"), 0.5));
        }
        for (variant, factor) in variants {
            let _ = writeln!(
                w,
                "** material {name:?}{}",
                if factor < 1.0 {
                    ", half E and density (knot element copies)"
                } else {
                    ""
                }
            );
            let _ = writeln!(w, "*MATERIAL, NAME={variant}");
            let _ = writeln!(w, "*ELASTIC");
            let _ = writeln!(
                w,
                "{}, {}",
                num(factor * m.youngs_modulus),
                num(m.poisson_ratio)
            );
            let _ = writeln!(w, "*DENSITY");
            let _ = writeln!(w, "{}", num(factor * m.density));
        }
    }
    for (set, li, half, offset) in &beam_sets {
        let line = &design.beams[*li];
        let material = material_name(&line.material, *half, format!("beams[{li}].material"))?;
        let (section, dims) = match kinds[*li] {
            BeamKind::Rect { width, height } => {
                ("RECT", format!("{}, {}", num(width), num(height)))
            }
            BeamKind::Circ { diameter } => {
                ("CIRC", format!("{}, {}", num(diameter), num(diameter)))
            }
            BeamKind::Pipe {
                outer_radius,
                wall_thickness,
            } => (
                "PIPE",
                format!("{}, {}", num(outer_radius), num(wall_thickness)),
            ),
        };
        let offset = if *offset {
            format!(", OFFSET1={}", num(KNOT_OFFSET))
        } else {
            String::new()
        };
        let n1 = directions[*li];
        let _ = writeln!(
            w,
            "*BEAM SECTION, ELSET={set}, MATERIAL={material}, SECTION={section}{offset}"
        );
        let _ = writeln!(w, "{dims}");
        let _ = writeln!(w, "{}, {}, {}", num(n1.x), num(n1.y), num(n1.z));
    }
    for (set, pi, half, offset) in &shell_sets {
        let patch = &design.shells[*pi];
        let material = material_name(&patch.material, *half, format!("shells[{pi}].material"))?;
        let offset = if *offset {
            format!(", OFFSET={}", num(KNOT_OFFSET))
        } else {
            String::new()
        };
        let _ = writeln!(
            w,
            "*SHELL SECTION, ELSET={set}, MATERIAL={material}{offset}"
        );
        let _ = writeln!(w, "{}", num(patch.thickness));
    }
    for &(i, pm) in &masses {
        let _ = writeln!(w, "*MASS, ELSET=PMASS_{i}");
        let _ = writeln!(w, "{}", num(pm.mass));
    }
    for (i, axis, ends) in &translational_springs {
        // Local x along the spring axis; any vector off that axis fixes the local x–y plane.
        let helper = if axis.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let b = axis.cross(&helper).cross(axis).normalize();
        let _ = writeln!(w, "*ORIENTATION, NAME=OR_SPRING_{i}");
        let _ = writeln!(
            w,
            "{}, {}, {}, {}, {}, {}",
            num(axis.x),
            num(axis.y),
            num(axis.z),
            num(b.x),
            num(b.y),
            num(b.z)
        );
        let _ = writeln!(w, "*SPRING, ELSET=SPRING_{i}, ORIENTATION=OR_SPRING_{i}");
        let _ = writeln!(w, "{}", if ends.len() == 1 { "1" } else { "1, 1" });
        let _ = writeln!(w, "{}", num(design.springs[*i].stiffness));
    }
    for (k, h) in helpers.iter().enumerate() {
        if let Some(stiffness) = h.spring {
            let _ = writeln!(w, "*SPRING, ELSET=HELPER_{k}");
            let _ = writeln!(w, "1");
            let _ = writeln!(w, "{}", num(stiffness));
        }
        if let Some(mass) = h.mass {
            let _ = writeln!(w, "*MASS, ELSET=HELPER_{k}");
            let _ = writeln!(w, "{}", num(mass));
        }
        let _ = writeln!(boundary, "{}, 2, 3", h.node + 1);
    }

    // ── constraints ────────────────────────────────────────────────────────────────────────
    if !equations.is_empty() {
        let _ = writeln!(w, "*EQUATION");
        let mut last_path = "";
        for eq in &equations {
            if eq.path != last_path {
                let _ = writeln!(w, "** {}", eq.path);
                last_path = &eq.path;
            }
            let _ = writeln!(w, "{}", eq.terms.len());
            for chunk in eq.terms.chunks(EQUATION_TERMS_PER_LINE) {
                let line: Vec<String> = chunk
                    .iter()
                    .map(|((node, comp), c)| format!("{}, {}, {}", node + 1, comp + 1, num(*c)))
                    .collect();
                let _ = writeln!(w, "{}", line.join(", "));
            }
        }
    }
    if !boundary.is_empty() {
        let _ = writeln!(w, "*BOUNDARY");
        w.push_str(&boundary);
    }

    // ── step ───────────────────────────────────────────────────────────────────────────────
    let deck = || loads::Deck {
        beam_midside: &beam_midside,
        structural: &structural,
        beam_sets: beam_sets
            .iter()
            .map(|(name, line, _, _)| (name.as_str(), *line))
            .collect(),
        shell_sets: shell_sets
            .iter()
            .map(|(name, patch, _, twin)| (name.as_str(), *patch, *twin))
            .collect(),
    };
    match step {
        Step::Frequency { .. } if preloaded => {
            loads::static_step(w, design, mesh, &deck(), file)?;
            let _ = writeln!(w, "*STEP, PERTURBATION");
            let _ = writeln!(w, "*FREQUENCY");
            let _ = writeln!(w, "{modes}");
            let _ = writeln!(w, "*NODE FILE");
            let _ = writeln!(w, "U");
            let _ = writeln!(w, "*END STEP");
        }
        Step::Buckle { .. } => {
            // The load cards of the static step, inside a *BUCKLE step.
            let mut body = String::new();
            loads::static_step(&mut body, design, mesh, &deck(), file)?;
            let body = body
                .replacen("*STEP\n*STATIC\n", &format!("*STEP\n*BUCKLE\n{modes}\n"), 1)
                .replace("*NODE PRINT, NSET=NALL, TOTALS=ONLY\nRF\n", "")
                .replace("*EL FILE\nS\n", "");
            w.push_str(&body);
        }
        Step::Frequency { .. } => {
            let _ = writeln!(w, "*STEP");
            let _ = writeln!(w, "*FREQUENCY");
            let _ = writeln!(w, "{modes}");
            let _ = writeln!(w, "*NODE FILE");
            let _ = writeln!(w, "U");
            let _ = writeln!(w, "*END STEP");
        }
        Step::Static => {
            loads::static_step(w, design, mesh, &deck(), file)?;
        }
        Step::SteadyState { modes } => {
            harmonic::steady_state_steps(w, design, mesh, &deck(), *modes, file)?;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_fit_the_field_and_read_back() {
        for x in [
            0.0,
            -0.0,
            1.0,
            2e11,
            -1.234_567_890_123_456_7e-300,
            std::f64::consts::PI,
            1.0 / 3.0,
            -1e100 / 3.0,
        ] {
            let s = num(x);
            assert!(s.len() <= FIELD_WIDTH, "{s}");
            let back: f64 = s.parse().unwrap();
            assert!((back - x).abs() <= 5e-13 * x.abs(), "{x} -> {s}");
        }
        // Short numbers stay exact.
        assert_eq!(num(2e11), "2.0e11");
        assert_eq!(num(0.05), "5.0e-2");
        assert_eq!(num(0.3), "3.0e-1");
        // 0.3 / 12 is not the double nearest 0.025: 13 digits of it, without trailing zeros.
        assert_eq!(num(0.3 / 12.0), "2.5e-2");
        // The shortest exact form when it fits in 20 characters.
        assert_eq!(num(1.0 / 3.0), "3.333333333333333e-1");
    }

    #[test]
    fn names_are_safe() {
        assert_eq!(sanitized("steel 304, annealed"), "STEEL_304__ANNEALED");
        assert_eq!(sanitized(""), "UNNAMED");
    }
}
