//! The `*EQUATION`s of a deck: the constraint equations of revolute joints and rigid links,
//! and the helper nodes of rotational springs and rotary inertia with the equations that tie
//! them, each group brought to reduced echelon form ([`echelon`]) so that every equation has a
//! dependent DOF of its own. Rotations of rigid-link slaves that belong to no beam or shell
//! (and so have none in ccx) are moved to their masters; DOFs fixed by supports are dropped.

use std::collections::{BTreeMap, BTreeSet};

use nalgebra::Vector3;

use super::{Equation, Helper, NodeDof, TranslationalSpring};
use crate::assembly::constraints::{self, ConstraintEquation};
use crate::design::Design;
use crate::element::DOFS_PER_NODE;
use crate::error::Error;
use crate::export::calculix::{num, point_node, unit};
use crate::mesh::Mesh;

/// Coefficients below this fraction of a constraint's largest are round-off.
const COEFFICIENT_TOLERANCE: f64 = 1e-12;

/// The constraint equations of joints, rigid links, rotational springs and rotary inertia,
/// the helper nodes (appended to `nodes`) and the translational springs.
#[allow(clippy::type_complexity)]
pub(super) fn constraints_and_helpers(
    design: &Design,
    mesh: &Mesh,
    structural: &[bool],
    fixed: &BTreeSet<NodeDof>,
    nodes: &mut Vec<Vector3<f64>>,
    file: &str,
) -> Result<(Vec<Equation>, Vec<Helper>, Vec<TranslationalSpring>), Error> {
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

    Ok((equations, helpers, translational_springs))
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
