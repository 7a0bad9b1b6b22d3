//! Planar rigid-body kinematics of every link of the four-bar: joint positions, the angular
//! velocity and acceleration of each link and the velocity and acceleration of any point fixed
//! on a link, at one crank angle and crank speed (constant or not).
//!
//! Each moving link is a rigid body in the mechanism plane with an origin on its first joint —
//! the crank at A, the coupler at B, the rocker at D — and a direction angle (θ₂ of A → B, θ₃ of
//! B → C, θ₄ of D → C). A point fixed on the link at `r = p − O` (relative to the origin, in the
//! current configuration) moves with
//!
//! `v = v_O + ω k × r`, `a = a_O + α k × r − ω² r` (k × r = (−r_y, r_x)),
//!
//! with `v_A = a_A = 0`, `v_D = a_D = 0` and B on the crank (Erdman & Sandor, *Mechanism
//! Design*, §3; Norton, *Design of Machinery*, §6–7). The link angular velocities and
//! accelerations are those of [`FourBar::velocities`] and [`FourBar::accelerations`].

use super::fourbar::{Circuit, FourBar};
use super::MechanismError;

/// A 2-vector in the mechanism plane (x along A → D, y normal to it).
pub type Planar = [f64; 2];

/// The rigid motion of one link at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkMotion {
    /// Direction angle of the link (rad), from +x, counter-clockwise positive.
    pub angle: f64,
    /// Angular velocity ω (rad/s).
    pub angular_velocity: f64,
    /// Angular acceleration α (rad/s²).
    pub angular_acceleration: f64,
    /// Position of the link's origin (m).
    pub origin: Planar,
    /// Velocity of the origin (m/s).
    pub origin_velocity: Planar,
    /// Acceleration of the origin (m/s²).
    pub origin_acceleration: Planar,
}

impl LinkMotion {
    /// A link at rest.
    pub fn ground(origin: Planar) -> Self {
        Self {
            angle: 0.0,
            angular_velocity: 0.0,
            angular_acceleration: 0.0,
            origin,
            origin_velocity: [0.0; 2],
            origin_acceleration: [0.0; 2],
        }
    }

    /// Velocity of the link's material point now at `p` (m/s).
    pub fn velocity_at(&self, p: Planar) -> Planar {
        let r = [p[0] - self.origin[0], p[1] - self.origin[1]];
        let w = self.angular_velocity;
        [
            self.origin_velocity[0] - w * r[1],
            self.origin_velocity[1] + w * r[0],
        ]
    }

    /// Acceleration of the link's material point now at `p` (m/s²).
    pub fn acceleration_at(&self, p: Planar) -> Planar {
        let r = [p[0] - self.origin[0], p[1] - self.origin[1]];
        let (w, al) = (self.angular_velocity, self.angular_acceleration);
        [
            self.origin_acceleration[0] - al * r[1] - w * w * r[0],
            self.origin_acceleration[1] + al * r[0] - w * w * r[1],
        ]
    }

    /// Where a point given in the link's own frame (`local[0]` along the link direction,
    /// `local[1]` normal to it, from the origin) is now (m).
    pub fn point(&self, local: Planar) -> Planar {
        let (s, c) = self.angle.sin_cos();
        [
            self.origin[0] + c * local[0] - s * local[1],
            self.origin[1] + s * local[0] + c * local[1],
        ]
    }

    /// The link-frame coordinates of the point now at `p` (the inverse of [`Self::point`]).
    pub fn local(&self, p: Planar) -> Planar {
        let (s, c) = self.angle.sin_cos();
        let r = [p[0] - self.origin[0], p[1] - self.origin[1]];
        [c * r[0] + s * r[1], -s * r[0] + c * r[1]]
    }
}

/// The motion of the three moving links at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkageMotion {
    /// Crank angle θ₂ (rad).
    pub crank_angle: f64,
    /// Crank AB, origin A.
    pub crank: LinkMotion,
    /// Coupler BC, origin B.
    pub coupler: LinkMotion,
    /// Rocker CD, origin D.
    pub rocker: LinkMotion,
}

impl FourBar {
    /// Rigid motion of crank, coupler and rocker at crank angle θ₂ (rad), crank speed ω₂
    /// (rad/s) and crank acceleration α₂ (rad/s²) on the given circuit.
    pub fn link_motions(
        &self,
        crank_angle: f64,
        crank_speed: f64,
        crank_acceleration: f64,
        circuit: Circuit,
    ) -> Result<LinkageMotion, MechanismError> {
        let state = self.kinematics(crank_angle, crank_speed, crank_acceleration, circuit)?;
        let crank = LinkMotion {
            angle: crank_angle,
            angular_velocity: crank_speed,
            angular_acceleration: crank_acceleration,
            origin: [0.0, 0.0],
            origin_velocity: [0.0, 0.0],
            origin_acceleration: [0.0, 0.0],
        };
        let (s2, c2) = crank_angle.sin_cos();
        let b = [self.crank * c2, self.crank * s2];
        let coupler = LinkMotion {
            angle: state.position.coupler_angle,
            angular_velocity: state.velocity.coupler,
            angular_acceleration: state.acceleration.coupler,
            origin: b,
            origin_velocity: crank.velocity_at(b),
            origin_acceleration: crank.acceleration_at(b),
        };
        let rocker = LinkMotion {
            angle: state.position.rocker_angle,
            angular_velocity: state.velocity.rocker,
            angular_acceleration: state.acceleration.rocker,
            origin: [self.ground, 0.0],
            origin_velocity: [0.0, 0.0],
            origin_acceleration: [0.0, 0.0],
        };
        Ok(LinkageMotion {
            crank_angle,
            crank,
            coupler,
            rocker,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// C reached through the coupler equals C reached through the rocker, and so do their
    /// velocities and accelerations (the loop closes at every derivative order).
    #[test]
    fn loop_closes_in_position_velocity_and_acceleration() {
        let fb = FourBar::new(0.008, 0.027, 0.0205, 0.03).unwrap();
        for k in 0..36 {
            let t2 = k as f64 * 10f64.to_radians();
            let m = fb.link_motions(t2, 28.3, 150.0, Circuit::Open).unwrap();
            let c_coupler = m.coupler.point([fb.coupler, 0.0]);
            let c_rocker = m.rocker.point([fb.rocker, 0.0]);
            for i in 0..2 {
                assert!((c_coupler[i] - c_rocker[i]).abs() < 1e-12);
                let v = m.coupler.velocity_at(c_coupler)[i] - m.rocker.velocity_at(c_rocker)[i];
                let a =
                    m.coupler.acceleration_at(c_coupler)[i] - m.rocker.acceleration_at(c_rocker)[i];
                assert!(v.abs() < 1e-9, "velocity mismatch {v}");
                assert!(a.abs() < 1e-6, "acceleration mismatch {a}");
            }
            let local = m.coupler.local(c_coupler);
            assert!((local[0] - fb.coupler).abs() < 1e-12 && local[1].abs() < 1e-12);
        }
    }
}
