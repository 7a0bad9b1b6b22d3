//! The `*STATIC` step of an exported deck: the design's `loads` in CalculiX keywords.
//!
//! - gravity → `*DLOAD`, `GRAV` on every beam and shell element set (the knot copies of an
//!   element carry half its density each, so their weights add up to the element's); the point
//!   masses' weight → `*CLOAD` `m g` on their nodes (the rotary-inertia helper masses sit on
//!   helper DOFs and get none);
//! - point loads → `*CLOAD` on DOFs 1–3 (force) and 4–6 (moment; only on beam and shell nodes,
//!   which have rotations in ccx);
//! - line loads → equivalent nodal forces `*CLOAD`, the consistent loads of ccx's own element:
//!   `qL/2` at both nodes of a `B31` or of a shell edge, `qL/6, 2qL/3, qL/6` at the end, midside
//!   and end nodes of a `B32R`. ccx 2.20's distributed beam loads (`P1`, `P2`) act on the
//!   expanded brick faces in the section's directions only and have no axial form, so nodal
//!   forces are the faithful transfer. flapmodal's Hermitian end moments `±qL²/12` are not
//!   written: between neighbouring elements of a line they cancel, and at a line's ends they
//!   are the O(h²) difference between the two elements' consistent loads;
//! - pressure → `*DLOAD`, `P` on each patch's element sets (the knot twin excluded, so the
//!   load is applied once) with the same value: on an `S4` or `S6` ccx's positive `P` pushes along the
//!   element normal of its node order, which the deck keeps from flapmodal (checked: the same
//!   deflection, sign included, in `tests/statics.rs`; for solid faces ccx's sign is the
//!   opposite, pushing into the face).
//!
//! Output requests: `*NODE PRINT` of U and RF on all nodes (the `.dat` file), `*NODE FILE` U
//! and `*EL FILE` S (the `.frd` file).

use std::collections::BTreeMap;
use std::fmt::Write as _;

use nalgebra::Vector3;

use super::num;
use crate::design::Design;
use crate::error::Error;
use crate::mesh::Mesh;
use crate::statics::load_vector::line_load_targets;

/// What the step needs to know of the deck written before it.
pub(super) struct Deck<'a> {
    /// Deck midside node (0-based) of each mesh beam element written as `B32R`.
    pub beam_midside: &'a [Option<usize>],
    /// Nodes with rotational DOFs in ccx.
    pub structural: &'a [bool],
    /// Element sets of beam lines: (name, beam line).
    pub beam_sets: Vec<(&'a str, usize)>,
    /// Element sets of shell patches: (name, patch, knot twin).
    pub shell_sets: Vec<(&'a str, usize, bool)>,
}

/// Appends the `*STEP … *END STEP` block of a linear static analysis under `design.loads`.
pub(super) fn static_step(
    w: &mut String,
    design: &Design,
    mesh: &Mesh,
    deck: &Deck<'_>,
    file: &str,
) -> Result<(), Error> {
    let loads = design.loads.clone().unwrap_or_default();
    let mut cload: BTreeMap<(usize, usize), f64> = BTreeMap::new();
    let mut add = |node: usize, dof: usize, v: f64| {
        if v != 0.0 {
            *cload.entry((node, dof)).or_insert(0.0) += v;
        }
    };
    let gravity = loads.gravity.map(Vector3::from).filter(|g| g.norm() > 0.0);
    if let Some(g) = gravity {
        for (i, pm) in design.point_masses.iter().enumerate() {
            let node =
                super::point_node(mesh, pm.point, file, &format!("point_masses[{i}].point"))?;
            for (c, gc) in g.iter().enumerate() {
                add(node, c, pm.mass * gc);
            }
        }
    }
    for (i, pl) in loads.point_loads.iter().enumerate() {
        let path = format!("loads.point_loads[{i}]");
        let node = super::point_node(mesh, pl.point, file, &format!("{path}.point"))?;
        if let Some(f) = pl.force {
            for (c, v) in f.iter().enumerate() {
                add(node, c, *v);
            }
        }
        if let Some(m) = pl.moment {
            if m.iter().any(|&v| v != 0.0) && !deck.structural.get(node).copied().unwrap_or(false) {
                return Err(Error::invalid(
                    file,
                    format!("{path}.moment"),
                    "acts on a point that belongs to no beam or shell, which has no rotational DOFs in ccx",
                ));
            }
            for (c, v) in m.iter().enumerate() {
                add(node, 3 + c, *v);
            }
        }
    }
    for (i, ll) in loads.line_loads.iter().enumerate() {
        let path = format!("loads.line_loads[{i}]");
        let target = ll.target().ok_or_else(|| {
            Error::invalid(file, path.as_str(), "give exactly one of `beam` and `line`")
        })?;
        let q = Vector3::from(ll.per_length);
        let (elements, edges) = line_load_targets(design, mesh, target, &path, file)?;
        for e in elements {
            let [a, b] = mesh.beams[e].nodes;
            let length = (mesh.nodes[b] - mesh.nodes[a]).norm();
            let shares: Vec<(usize, f64)> = match deck.beam_midside.get(e).copied().flatten() {
                Some(mid) => vec![(a, 1.0 / 6.0), (mid, 2.0 / 3.0), (b, 1.0 / 6.0)],
                None => vec![(a, 0.5), (b, 0.5)],
            };
            for (node, share) in shares {
                for (c, qc) in q.iter().enumerate() {
                    add(node, c, qc * length * share);
                }
            }
        }
        for [a, b] in edges {
            let length = (mesh.nodes[b] - mesh.nodes[a]).norm();
            for node in [a, b] {
                for (c, qc) in q.iter().enumerate() {
                    add(node, c, qc * length / 2.0);
                }
            }
        }
    }

    let _ = writeln!(w, "*STEP");
    let _ = writeln!(w, "*STATIC");
    if !cload.is_empty() {
        let _ = writeln!(
            w,
            "** point loads, point-mass weights and line loads as nodal forces and moments"
        );
        let _ = writeln!(w, "*CLOAD");
        for ((node, dof), v) in &cload {
            let _ = writeln!(w, "{}, {}, {}", node + 1, dof + 1, num(*v));
        }
    }
    let mut dload = String::new();
    if let Some(g) = gravity {
        let d = g / g.norm();
        for (name, _) in &deck.beam_sets {
            let _ = writeln!(
                dload,
                "{name}, GRAV, {}, {}, {}, {}",
                num(g.norm()),
                num(d.x),
                num(d.y),
                num(d.z)
            );
        }
        for (name, _, _) in &deck.shell_sets {
            let _ = writeln!(
                dload,
                "{name}, GRAV, {}, {}, {}, {}",
                num(g.norm()),
                num(d.x),
                num(d.y),
                num(d.z)
            );
        }
    }
    for pr in &loads.pressures {
        if pr.pressure == 0.0 {
            continue;
        }
        for (name, patch, twin) in &deck.shell_sets {
            if *patch == pr.shell && !twin {
                let _ = writeln!(dload, "{name}, P, {}", num(pr.pressure));
            }
        }
    }
    if !dload.is_empty() {
        let _ = writeln!(
            w,
            "** gravity on the element sets; pressures (a positive P on S4 pushes along the element normal)"
        );
        let _ = writeln!(w, "*DLOAD");
        w.push_str(&dload);
    }
    let _ = writeln!(w, "*NODE PRINT, NSET=NALL");
    let _ = writeln!(w, "U");
    let _ = writeln!(w, "*NODE PRINT, NSET=NALL, TOTALS=ONLY");
    let _ = writeln!(w, "RF");
    let _ = writeln!(w, "*NODE FILE");
    let _ = writeln!(w, "U");
    let _ = writeln!(w, "*EL FILE");
    let _ = writeln!(w, "S");
    let _ = writeln!(w, "*END STEP");
    Ok(())
}
