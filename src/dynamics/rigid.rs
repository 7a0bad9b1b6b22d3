//! Rigid-body dynamics of the actuator over one crank turn at constant crank speed: closed-form
//! kinematics of every link ([`crate::mechanism::kinematics`]) and the inverse dynamics of the
//! drive torque.
//!
//! Each moving link is a rigid body in the mechanism plane: mass m, centre of mass G fixed in the
//! link frame, moment of inertia I_G about the joint axis x through G. These are the FE model's
//! own ([`BodyProperties::of_link`]: the full consistent mass matrix on the link's nodes, applied
//! to the link's rigid translations and rotation), so payloads, gears, the wing membrane and the
//! beams' rotary inertia count exactly as in `analyze`, and the flexible analysis sees the same
//! inertia. With the crank turning at constant ω₂ the drive torque follows from the power
//! balance (virtual power with the single mechanism coordinate θ₂; Erdman & Sandor, *Mechanism
//! Design*, §5; Norton, *Design of Machinery*, §11):
//!
//! `τ ω₂ = Σ_links (m v_G·a_G + I_G ω α) + k (θ₄ − θ₄,₀) ω₄ − Σ_links m g·v_G + P_aero`
//!
//! — the rate of the kinetic energy, of the PRBM spring's energy and of the gravitational
//! potential, plus the power the wing loses to the air ([`super::aerodynamics`]). The gear's and
//! the motor rotor's inertia (reflected as N² J) sit on the crank, which turns at constant speed,
//! so they cost no torque here; they matter in the flexible analysis, where the crank's elastic
//! rotation accelerates them. The drive is taken rigid (its compliance is the flexible
//! analysis's).

use std::f64::consts::TAU;

use serde::Serialize;
use sprs::CsMat;

use super::model::{plane, LinkId, Topology};
use crate::element::DOFS_PER_NODE;
use crate::mechanism::{FourBar, LinkMotion, LinkageMotion, Planar};
use crate::mesh::Mesh;

/// Rigid-body properties of one link (or of the wing on the rocker), in the link's frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BodyProperties {
    /// m, kg.
    pub mass: f64,
    /// Centre of mass in the link frame (along the link, normal to it), from the link origin, m.
    pub com_local: Planar,
    /// Moment of inertia about the joint axis through the link origin, kg·m².
    pub inertia_about_origin: f64,
}

impl BodyProperties {
    /// Moment of inertia about the axis through the centre of mass, kg·m².
    pub fn inertia_about_com(&self) -> f64 {
        self.inertia_about_origin
            - self.mass * (self.com_local[0].powi(2) + self.com_local[1].powi(2))
    }

    /// The properties of the nodes `select` of the full mass matrix `m_full`, for a link whose
    /// motion in the mesh's configuration is `link`: `m = e_yᵀ M e_y`, the first moment from
    /// `e_yᵀ M r̂`, `e_zᵀ M r̂` and `J_O = r̂ᵀ M r̂`, with `r̂` the rigid rotation about x
    /// through the link origin (translations `x̂ × (p − O)`, rotation 1 about x).
    pub fn of_nodes(mesh: &Mesh, m_full: &CsMat<f64>, select: &[bool], link: &LinkMotion) -> Self {
        let n = mesh.node_count() * DOFS_PER_NODE;
        let mut ey = vec![0.0; n];
        let mut ez = vec![0.0; n];
        let mut rot = vec![0.0; n];
        for (i, &on) in select.iter().enumerate() {
            if !on {
                continue;
            }
            let p = plane(&mesh.nodes[i]);
            let r = [p[0] - link.origin[0], p[1] - link.origin[1]];
            ey[i * DOFS_PER_NODE + 1] = 1.0;
            ez[i * DOFS_PER_NODE + 2] = 1.0;
            rot[i * DOFS_PER_NODE + 1] = -r[1];
            rot[i * DOFS_PER_NODE + 2] = r[0];
            rot[i * DOFS_PER_NODE + 3] = 1.0;
        }
        let mrot = crate::statics::load_vector::csc_matvec(m_full, &rot);
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let mass = dot(&ey, &crate::statics::load_vector::csc_matvec(m_full, &ey));
        let inertia = dot(&rot, &mrot);
        // e_yᵀ M r̂ = −m (G − O)_z, e_zᵀ M r̂ = m (G − O)_y.
        let (gy, gz) = if mass > 0.0 {
            (dot(&ez, &mrot) / mass, -dot(&ey, &mrot) / mass)
        } else {
            (0.0, 0.0)
        };
        let (s, c) = link.angle.sin_cos();
        Self {
            mass,
            com_local: [c * gy + s * gz, -s * gy + c * gz],
            inertia_about_origin: inertia,
        }
    }
}

/// The moving bodies of the actuator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Bodies {
    pub crank: BodyProperties,
    pub coupler: BodyProperties,
    /// The rocker with everything on it (wing included).
    pub rocker: BodyProperties,
    /// The wing alone (part of the rocker), for its centre of mass; `None` without a wing.
    pub wing: Option<BodyProperties>,
}

impl Bodies {
    /// The bodies of a mesh in the configuration `motion`, from its full mass matrix.
    pub fn of(
        mesh: &Mesh,
        m_full: &CsMat<f64>,
        topology: &Topology,
        motion: &LinkageMotion,
    ) -> Self {
        let on = |l: LinkId| -> Vec<bool> { topology.node_link.iter().map(|&x| x == l).collect() };
        let wing =
            topology.wing_node.iter().any(|&w| w).then(|| {
                BodyProperties::of_nodes(mesh, m_full, &topology.wing_node, &motion.rocker)
            });
        Self {
            crank: BodyProperties::of_nodes(mesh, m_full, &on(LinkId::Crank), &motion.crank),
            coupler: BodyProperties::of_nodes(mesh, m_full, &on(LinkId::Coupler), &motion.coupler),
            rocker: BodyProperties::of_nodes(mesh, m_full, &on(LinkId::Rocker), &motion.rocker),
            wing,
        }
    }
}

/// The PRBM spring at D: `V = ½ k (θ₄ − θ₄,₀)²`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RockerSpring {
    /// k, N·m/rad.
    pub stiffness: f64,
    /// θ₄,₀, rad.
    pub unstressed_angle: f64,
}

/// What the rigid inverse dynamics needs besides the kinematics.
#[derive(Debug, Clone, Copy)]
pub struct RigidModel<'a> {
    pub linkage: &'a FourBar,
    pub bodies: Bodies,
    pub spring: Option<RockerSpring>,
    /// Gravity in the mechanism plane (global y, z), m/s².
    pub gravity: Option<Planar>,
    pub aerodynamics: Option<&'a super::aerodynamics::WingAerodynamics>,
}

/// The rigid state at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidState {
    pub motion: LinkageMotion,
    /// Drive torque about +x on the crank, N·m.
    pub drive_torque: f64,
    /// Kinetic energy, J.
    pub kinetic_energy: f64,
    /// Spring + gravitational potential energy, J.
    pub potential_energy: f64,
    /// Power lost to the air, W.
    pub aerodynamic_power: f64,
    /// Wing centre of mass (mechanism plane), m; the rocker's at C-side without a wing.
    pub wing_com: Option<Planar>,
    /// Output angle (rad): of the line from D to the wing's centre of mass, or θ₄ without a wing.
    pub output_angle: f64,
    /// Its rate, rad/s (ω₄: the line turns with the rocker).
    pub output_angular_velocity: f64,
}

fn dot(a: Planar, b: Planar) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

impl RigidModel<'_> {
    /// The state at crank angle θ₂ for crank speed ω₂ (signed; constant).
    pub fn state(&self, motion: LinkageMotion) -> RigidState {
        let mut power = 0.0;
        let mut kinetic = 0.0;
        let mut potential = 0.0;
        for (body, m) in [
            (&self.bodies.crank, &motion.crank),
            (&self.bodies.coupler, &motion.coupler),
            (&self.bodies.rocker, &motion.rocker),
        ] {
            let g = m.point(body.com_local);
            let v = m.velocity_at(g);
            let a = m.acceleration_at(g);
            let ig = body.inertia_about_com();
            power += body.mass * dot(v, a) + ig * m.angular_velocity * m.angular_acceleration;
            kinetic += 0.5 * (body.mass * dot(v, v) + ig * m.angular_velocity.powi(2));
            if let Some(gr) = self.gravity {
                power -= body.mass * dot(gr, v);
                potential -= body.mass * dot(gr, g);
            }
        }
        if let Some(s) = self.spring {
            let defl = motion.rocker.angle - s.unstressed_angle;
            power += s.stiffness * defl * motion.rocker.angular_velocity;
            potential += 0.5 * s.stiffness * defl * defl;
        }
        let aerodynamic_power = self
            .aerodynamics
            .map(|a| a.power(&motion.rocker))
            .unwrap_or(0.0);
        power += aerodynamic_power;
        let wing_com = self.bodies.wing.map(|w| motion.rocker.point(w.com_local));
        let output_angle = match wing_com {
            Some(g) => (g[1] - motion.rocker.origin[1]).atan2(g[0] - motion.rocker.origin[0]),
            None => motion.rocker.angle,
        };
        RigidState {
            motion,
            drive_torque: power / motion.crank.angular_velocity,
            kinetic_energy: kinetic,
            potential_energy: potential,
            aerodynamic_power,
            wing_com,
            output_angle,
            output_angular_velocity: motion.rocker.angular_velocity,
        }
    }
}

/// Statistics of a sampled periodic signal.
pub fn std_dev(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt()
}

/// Root mean square of a sampled periodic signal.
pub fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

/// Largest absolute value.
pub fn peak(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m: f64, v| m.max(v.abs()))
}

/// Angles made continuous (no 2π jumps between neighbouring samples).
pub fn unwrap(x: &mut [f64]) {
    for i in 1..x.len() {
        let d = x[i] - x[i - 1];
        x[i] -= TAU * (d / TAU).round();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mechanism::Circuit;

    fn bodies() -> Bodies {
        let b = |m: f64, x: f64, y: f64, i: f64| BodyProperties {
            mass: m,
            com_local: [x, y],
            inertia_about_origin: i,
        };
        Bodies {
            crank: b(0.004, 0.002, 0.0005, 3e-8),
            coupler: b(0.003, 0.012, -0.001, 8e-7),
            rocker: b(0.012, -0.08, 0.004, 4e-4),
            wing: Some(b(0.009, -0.11, 0.005, 3e-4)),
        }
    }

    /// τ ω₂ = d/dt (T + V) at every crank angle, the derivative by a fourth-order central
    /// difference of the energies computed from positions and velocities alone (an independent
    /// path to the accelerations the power uses).
    #[test]
    fn drive_power_is_the_rate_of_kinetic_plus_potential_energy() {
        let fb = FourBar::new(0.0082, 0.027, 0.0205, 0.03).unwrap();
        let model = RigidModel {
            linkage: &fb,
            bodies: bodies(),
            spring: Some(RockerSpring {
                stiffness: 0.02,
                unstressed_angle: 1.2,
            }),
            gravity: Some([0.0, -9.81]),
            aerodynamics: None,
        };
        let w2 = TAU * 4.5;
        let energy = |t: f64| {
            let m = fb
                .link_motions(0.3 + w2 * t, w2, 0.0, Circuit::Open)
                .unwrap();
            let s = model.state(m);
            s.kinetic_energy + s.potential_energy
        };
        for k in 0..72 {
            let t = k as f64 / 72.0 / 4.5;
            let s = model.state(
                fb.link_motions(0.3 + w2 * t, w2, 0.0, Circuit::Open)
                    .unwrap(),
            );
            let h = 1e-5 / 4.5;
            let de = (-energy(t + 2.0 * h) + 8.0 * energy(t + h) - 8.0 * energy(t - h)
                + energy(t - 2.0 * h))
                / (12.0 * h);
            let p = s.drive_torque * w2;
            assert!(
                (p - de).abs() <= 1e-6 * p.abs().max(1e-3 * de.abs()).max(1e-12),
                "step {k}: τω = {p}, dE/dt = {de}"
            );
        }
    }
}
