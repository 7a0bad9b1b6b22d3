//! Quasi-steady blade-element aerodynamics of the flapping wing: the normal force on spanwise
//! strips of the wing plate, from the rigid flapping velocity.
//!
//! Model. The wing turns about the flapping axis x through D at the rocker's angular velocity ω;
//! a spanwise strip at distance r from D (chord c(r), linear from the root chord to the tip
//! chord) moves normal to the wing plane at `v_n = ω r` and meets the forward flight speed U
//! along its chord, so it sees `|V| = √(U² + v_n²)` at the angle of attack α with
//! `sin α = |v_n| / |V|`. Its normal force per unit span, opposing `v_n`, is
//!
//! `dF_n/dr = −½ ρ C_N(α) |V|² c sign(v_n) = −½ ρ C_N,max |V| v_n c`
//!
//! with `C_N(α) = C_N,max sin α`, the flat-plate normal-force law that the revolving-wing
//! measurements of Dickinson, Lehmann & Sane (1999) and Sane & Dickinson (2001) follow
//! (`C_N,max ≈ 3.4` at α = 90° for a revolving plate at Re ~ 10²–10⁴; docs/references.md). The
//! moment about D is `τ = −½ ρ C_N,max ∫ |V| ω r² c dr`, and the power lost to the air is
//! `−τ ω ≥ 0`: for a rectangular plate (c constant) rotating at constant ω from its root edge
//! with U = 0, `|τ| = ½ ρ C_N c ω² R⁴ / 4`.
//!
//! Left out: added mass, rotational circulation and wake capture (unsteady terms), spanwise
//! flow, and the elastic velocities (the load follows the rigid motion only; no aerodynamic
//! damping of the deformation).

use serde::Serialize;

use super::model::{plane, Topology};
use crate::design::actuator::part;
use crate::element::DOFS_PER_NODE;
use crate::mechanism::{LinkMotion, Planar};
use crate::mesh::Mesh;

/// Gauss–Legendre points on [−1, 1], 3 per strip: exact for the polynomial integrands of
/// hovering (degree 4 in r).
const GAUSS: [(f64, f64); 3] = [
    (-0.774_596_669_241_483_4, 5.0 / 9.0),
    (0.0, 8.0 / 9.0),
    (0.774_596_669_241_483_4, 5.0 / 9.0),
];

/// Spanwise strips of the blade-element integral.
pub const STRIPS: usize = 40;

/// The wing's blade-element model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WingAerodynamics {
    /// ρ, kg/m³.
    pub air_density: f64,
    /// C_N,max (the normal-force coefficient at α = 90°).
    pub normal_force_coefficient: f64,
    /// U, m/s.
    pub forward_speed: f64,
    /// Span R from D, m.
    pub semi_span: f64,
    pub root_chord: f64,
    pub tip_chord: f64,
}

impl WingAerodynamics {
    fn chord(&self, r: f64) -> f64 {
        self.root_chord + (self.tip_chord - self.root_chord) * r / self.semi_span
    }

    /// Normal force per unit area at distance r for flapping rate ω (Pa, positive along the
    /// direction the strip moves in when ω > 0).
    pub fn pressure(&self, r: f64, omega: f64) -> f64 {
        let vn = omega * r;
        let v = vn.hypot(self.forward_speed);
        -0.5 * self.air_density * self.normal_force_coefficient * v * vn
    }

    /// Aerodynamic moment about the flapping axis at D for flapping rate ω, N·m.
    pub fn moment(&self, omega: f64) -> f64 {
        let h = self.semi_span / STRIPS as f64;
        let mut sum = 0.0;
        for s in 0..STRIPS {
            let mid = (s as f64 + 0.5) * h;
            for (x, w) in GAUSS {
                let r = mid + 0.5 * h * x;
                sum += 0.5 * h * w * self.pressure(r, omega) * self.chord(r) * r;
            }
        }
        sum
    }

    /// Power the wing loses to the air with the rocker's motion, W (≥ 0).
    pub fn power(&self, rocker: &LinkMotion) -> f64 {
        -self.moment(rocker.angular_velocity) * rocker.angular_velocity
    }

    /// The pressure as nodal forces on the wing membrane's mesh (`mesh` in its configuration
    /// at the rocker motion `rocker`): each shell element's force, pressure at its centroid
    /// times its area along the wing normal of the mechanism plane, shared equally by its four
    /// nodes.
    pub fn nodal_loads(
        &self,
        mesh: &Mesh,
        design: &crate::design::Design,
        topology: &Topology,
        rocker: &LinkMotion,
    ) -> Vec<f64> {
        let _ = topology;
        let mut f = vec![0.0; mesh.node_count() * DOFS_PER_NODE];
        let d: Planar = rocker.origin;
        for s in &mesh.shells {
            if design.shells[s.patch].part.as_deref() != Some(part::WING_MEMBRANE) {
                continue;
            }
            let x = s.nodes.map(|i| mesh.nodes[i]);
            let centroid = (x[0] + x[1] + x[2] + x[3]) / 4.0;
            let area = 0.5 * (x[2] - x[0]).cross(&(x[3] - x[1])).norm();
            let p = plane(&centroid);
            let rv = [p[0] - d[0], p[1] - d[1]];
            let r = rv[0].hypot(rv[1]);
            if r <= 0.0 {
                continue;
            }
            // The strip moves along x̂ × e_r (e_r outward from D) for ω > 0.
            let n = [-rv[1] / r, rv[0] / r];
            let force = self.pressure(r, rocker.angular_velocity) * area;
            for &i in &s.nodes {
                f[i * DOFS_PER_NODE + 1] += 0.25 * force * n[0];
                f[i * DOFS_PER_NODE + 2] += 0.25 * force * n[1];
            }
        }
        f
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A rigid rectangular plate rotating at constant ω about its root edge, in still air:
    /// |τ| = ½ ρ C_N c ω² R⁴ / 4 (the integral of ½ ρ C_N c (ω r)² r over 0…R).
    #[test]
    fn rectangular_plate_torque_is_the_closed_form() {
        let a = WingAerodynamics {
            air_density: 1.225,
            normal_force_coefficient: 3.4,
            forward_speed: 0.0,
            semi_span: 0.3,
            root_chord: 0.1,
            tip_chord: 0.1,
        };
        for omega in [5.0, -12.0, 40.0] {
            let exact = 0.5 * 1.225 * 3.4 * 0.1 * omega * omega * 0.3f64.powi(4) / 4.0;
            let t = a.moment(omega);
            assert!((t.abs() - exact).abs() <= 1e-12 * exact, "{t} vs {exact}");
            assert!(t * omega < 0.0, "the air resists the motion");
        }
    }
}
