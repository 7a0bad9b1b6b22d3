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
//! - 3-node shell → `S6` (expanded into `C3D15` wedges) with a midside node at the middle of
//!   each straight edge, shared by the triangles on that edge (and with a `B32R` beam lying on
//!   it): ccx 2.20's `S3` (one layer of `C3D6` wedges) is far too stiff in bending to compare
//!   with. In a mesh with triangles the 4-node shells become `S8R` (`C3D20R`) with midside
//!   nodes on their straight edges, so that the quadratic elements share the nodes of common
//!   edges (an `S4` beside an `S6` would leave the midside node hanging);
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

use std::fmt::Write as _;

use nalgebra::Vector3;

use crate::design::{Design, SectionSpec, MAX_MODES};
use crate::error::Error;
use crate::mesh::Mesh;

pub mod harmonic;
pub mod loads;
mod plan;
mod write;

/// Widest numeric field ccx reads (`f20.0` in its keyword readers).
const FIELD_WIDTH: usize = 20;

/// Data entries per line in sets (ccx accepts 16; 8 keeps lines short).
const SET_ENTRIES_PER_LINE: usize = 8;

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
    let plan = plan::DeckPlan::new(design, mesh, file)?;
    write::Writer {
        design,
        mesh,
        plan: &plan,
        step,
        modes,
        preloaded,
        file,
    }
    .deck()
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
