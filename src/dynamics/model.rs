//! The actuator's FE model at one crank angle, seen as a moving mechanism: which link each
//! mesh node rides on, where it sits in that link's frame, and the rigid-motion velocity and
//! acceleration fields on the nodal DOFs.
//!
//! The actuator is expanded ([`crate::design::actuator`]) at the crank angle, meshed and
//! assembled exactly as `analyze` does; its topology (nodes, elements, joints, supports) does
//! not change with the angle, so node `i` is the same material point at every crank angle and
//! the constraint elimination `u = T q` has the same columns. Each node belongs to one link —
//! joints tie distinct nodes and no element spans two links — so the rows of the full mass
//! matrix on a link's nodes are that link's mass alone.

use crate::assembly::damping::{assemble_damping, DampingMatrices};
use crate::assembly::{self, System};
use crate::design::actuator::{part, ActuatorPoints, DriveKeyword, DriveStiffness, SegmentModel};
use crate::design::Design;
use crate::element::DOFS_PER_NODE;
use crate::error::Error;
use crate::mechanism::{Circuit, FourBar, LinkMotion, LinkageMotion, Planar};
use crate::mesh::Mesh;

/// The link a mesh node rides on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum LinkId {
    /// The fuselage (supported nodes).
    Ground,
    Crank,
    Coupler,
    /// The rocker with the wing on it.
    Rocker,
}

impl LinkId {
    /// The motion of this link in `m`.
    pub fn motion<'a>(&self, m: &'a LinkageMotion, ground: &'a LinkMotion) -> &'a LinkMotion {
        match self {
            LinkId::Ground => ground,
            LinkId::Crank => &m.crank,
            LinkId::Coupler => &m.coupler,
            LinkId::Rocker => &m.rocker,
        }
    }
}

/// The FE model at one crank angle.
#[derive(Debug, Clone)]
pub struct AngleModel {
    /// Crank angle θ₂ (rad).
    pub crank_angle: f64,
    /// The expanded structure at this angle.
    pub design: Design,
    pub mesh: Mesh,
    pub system: System,
    pub damping: DampingMatrices,
    pub points: ActuatorPoints,
}

/// Mechanism-plane coordinates (mechanism x = global y, mechanism y = global z) of a node.
pub fn plane(p: &nalgebra::Vector3<f64>) -> Planar {
    [p.y, p.z]
}

/// Assembles the actuator of `design` at crank angle `crank_angle` (rad).
pub fn model_at(design: &Design, file: &str, crank_angle: f64) -> Result<AngleModel, Error> {
    let mut d = design.clone();
    if let Some(a) = d.actuator.as_mut() {
        a.crank_angle_deg = crank_angle.to_degrees();
    }
    let expanded = d
        .expand_actuator(file)?
        .ok_or_else(|| Error::invalid(file, "actuator", "the design has no actuator section"))?;
    let mesh = Mesh::generate(&expanded.design, file)?;
    let system = assembly::assemble(&expanded.design, &mesh, file)?;
    let damping = assemble_damping(&expanded.design, &mesh, &system, file)?;
    Ok(AngleModel {
        crank_angle,
        design: expanded.design,
        mesh,
        system,
        damping,
        points: expanded.points,
    })
}

/// Refuses actuators the cycle analysis cannot drive: a free drive (nothing turns the crank at
/// constant speed) and the `"beam"` flexure (its large bending over the stroke is not a small
/// deformation about the rigid motion).
pub fn check_cycle_actuator(design: &Design, file: &str) -> Result<(), Error> {
    let Some(act) = &design.actuator else {
        return Err(Error::invalid(
            file,
            "actuator",
            "the flapping-cycle analysis needs an actuator design (an `actuator` section)",
        ));
    };
    if act.drive.stiffness == DriveStiffness::Keyword(DriveKeyword::Free) {
        return Err(Error::invalid(
            file,
            "actuator.drive.stiffness",
            "a \"free\" drive cannot turn the crank at constant speed: give the gear train's torsional stiffness or \"locked\"",
        ));
    }
    if let Some(seg) = &act.compliant_segment_spec() {
        if seg.model == SegmentModel::Beam {
            return Err(Error::invalid(
                file,
                "actuator.compliant_segment.model",
                "the cycle analysis needs \"prbm\" or \"pin\": the \"beam\" flexure bends through the whole rocker swing, far outside small deformation about the rigid motion (its stiffness over the cycle is the PRBM spring's)",
            ));
        }
    }
    Ok(())
}

/// What the cycle analysis needs to know of the mesh: link, part and link-frame position of
/// every node. The same at every crank angle.
#[derive(Debug, Clone)]
pub struct Topology {
    pub node_link: Vec<LinkId>,
    /// Part of the first element on each node ("" for element-free nodes).
    pub node_part: Vec<String>,
    /// Node position in its link's frame (m).
    pub node_local: Vec<Planar>,
    /// Nodes of the wing (spar, battens, membrane).
    pub wing_node: Vec<bool>,
    /// Full DOF whose support reaction is the drive torque about x: the ground node of the
    /// drive spring, or the crank's node at A when the drive is locked.
    pub drive_dof: usize,
    /// `[first joint, midspan, second joint]` nodes of crank, coupler and rocker.
    pub link_nodes: [[usize; 3]; 3],
    /// The rocker's node at D.
    pub rocker_d: usize,
}

fn part_link(p: &str) -> Option<LinkId> {
    match p {
        part::CRANK | part::DRIVE => Some(LinkId::Crank),
        part::COUPLER => Some(LinkId::Coupler),
        part::ROCKER | part::WING_SPAR | part::BATTENS | part::WING_MEMBRANE => {
            Some(LinkId::Rocker)
        }
        _ => None,
    }
}

impl Topology {
    /// The topology of `model`, with link frames from the linkage's motion at its angle.
    pub fn of(model: &AngleModel, motion: &LinkageMotion, file: &str) -> Result<Self, Error> {
        let mesh = &model.mesh;
        let d = &model.design;
        let n = mesh.node_count();
        let mut node_part = vec![String::new(); n];
        let set = |node: usize, p: &str, parts: &mut Vec<String>| {
            if parts[node].is_empty() {
                parts[node] = p.to_string();
            }
        };
        for b in &mesh.beams {
            let p = d.beams[b.line].part.clone().unwrap_or_default();
            for &node in &b.nodes {
                set(node, &p, &mut node_part);
            }
        }
        for s in &mesh.shells {
            let p = d.shells[s.patch].part.clone().unwrap_or_default();
            for &node in &s.nodes {
                set(node, &p, &mut node_part);
            }
        }
        for pm in &d.point_masses {
            if let Some(node) = mesh.point_nodes[pm.point] {
                let p = pm.part.clone().unwrap_or_else(|| part::DRIVE.to_string());
                set(node, &p, &mut node_part);
            }
        }
        let mut node_link = Vec::with_capacity(n);
        for (i, p) in node_part.iter().enumerate() {
            match part_link(p) {
                Some(l) => node_link.push(l),
                None if p.is_empty() => node_link.push(LinkId::Ground),
                None => {
                    return Err(Error::invalid(
                        file,
                        "actuator",
                        format!("mesh node {i} belongs to part {p:?}, which rides on no link of the four-bar"),
                    ))
                }
            }
        }
        let ground = LinkMotion::ground([0.0, 0.0]);
        let node_local = (0..n)
            .map(|i| {
                node_link[i]
                    .motion(motion, &ground)
                    .local(plane(&mesh.nodes[i]))
            })
            .collect();
        let wing_node = node_part
            .iter()
            .map(|p| {
                matches!(
                    p.as_str(),
                    part::WING_SPAR | part::BATTENS | part::WING_MEMBRANE
                )
            })
            .collect();
        let pts = &model.points;
        let node = |p: usize| mesh.point_nodes[p].expect("actuator point has a node");
        let drive = match d
            .supports
            .iter()
            .any(|s| s.at == crate::design::NodeSelector::Point(pts.crank_a))
        {
            true => node(pts.crank_a),
            false => node(pts.ground_a),
        };
        let midspan = |a: usize, b: usize, link: LinkId| {
            let mid = 0.5 * (mesh.nodes[a] + mesh.nodes[b]);
            (0..n)
                .filter(|&i| node_link[i] == link && node_part[i] == link_part(link))
                .min_by(|&i, &j| {
                    (mesh.nodes[i] - mid)
                        .norm()
                        .total_cmp(&(mesh.nodes[j] - mid).norm())
                        .then(i.cmp(&j))
                })
                .unwrap_or(a)
        };
        let (ca, cb) = (node(pts.crank_a), node(pts.crank_b));
        let (kb, kc) = (node(pts.coupler_b), node(pts.coupler_c));
        let (rd, rc) = (node(pts.rocker_d), node(pts.rocker_c));
        let link_nodes = [
            [ca, midspan(ca, cb, LinkId::Crank), cb],
            [kb, midspan(kb, kc, LinkId::Coupler), kc],
            [rd, midspan(rd, rc, LinkId::Rocker), rc],
        ];
        Ok(Topology {
            node_link,
            node_part,
            node_local,
            wing_node,
            drive_dof: drive * DOFS_PER_NODE + 3,
            link_nodes,
            rocker_d: rd,
        })
    }

    /// Node positions (mechanism plane) at the linkage's configuration `motion`.
    pub fn positions(&self, motion: &LinkageMotion, ground_d: Planar) -> Vec<Planar> {
        let ground = LinkMotion::ground([0.0, 0.0]);
        self.node_local
            .iter()
            .zip(&self.node_link)
            .map(|(loc, link)| match link {
                // Ground nodes are at A or D and never move.
                LinkId::Ground => {
                    if loc[0].hypot(loc[1]) < 1e-12 {
                        [0.0, 0.0]
                    } else {
                        ground_d
                    }
                }
                l => l.motion(motion, &ground).point(*loc),
            })
            .collect()
    }

    /// The rigid-motion velocity (`acceleration == false`) or acceleration field on all nodal
    /// DOFs: translations in the mechanism plane (global y, z) and the rotation about x.
    pub fn rigid_field(&self, mesh: &Mesh, motion: &LinkageMotion, acceleration: bool) -> Vec<f64> {
        let ground = LinkMotion::ground([0.0, 0.0]);
        let mut f = vec![0.0; mesh.node_count() * DOFS_PER_NODE];
        for (i, link) in self.node_link.iter().enumerate() {
            if *link == LinkId::Ground {
                continue;
            }
            let m = link.motion(motion, &ground);
            let p = plane(&mesh.nodes[i]);
            let (v, w) = if acceleration {
                (m.acceleration_at(p), m.angular_acceleration)
            } else {
                (m.velocity_at(p), m.angular_velocity)
            };
            f[i * DOFS_PER_NODE + 1] = v[0];
            f[i * DOFS_PER_NODE + 2] = v[1];
            f[i * DOFS_PER_NODE + 3] = w;
        }
        f
    }

    /// The link angular velocity of each node (0 on the ground), rad/s.
    pub fn node_angular_velocity(&self, motion: &LinkageMotion) -> Vec<f64> {
        let ground = LinkMotion::ground([0.0, 0.0]);
        self.node_link
            .iter()
            .map(|l| l.motion(motion, &ground).angular_velocity)
            .collect()
    }
}

fn link_part(link: LinkId) -> &'static str {
    match link {
        LinkId::Crank => part::CRANK,
        LinkId::Coupler => part::COUPLER,
        _ => part::ROCKER,
    }
}

/// The linkage's motion at crank angle θ₂ for crank speed ω₂ (constant).
pub fn motion_at(
    linkage: &FourBar,
    crank_angle: f64,
    crank_speed: f64,
    file: &str,
) -> Result<LinkageMotion, Error> {
    linkage
        .link_motions(crank_angle, crank_speed, 0.0, Circuit::Open)
        .map_err(|source| Error::Mechanism {
            file: file.to_string(),
            path: "actuator".into(),
            source,
        })
}
