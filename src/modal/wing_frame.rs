//! The wing's own frame, in which the mode shapes of two actuators are compared, and a common
//! normalised wing grid on which shapes of differently meshed wings are sampled.
//!
//! An actuator is meshed at one crank angle, so its rocker — and the wing fixed to it — sits
//! at the rocker angle of that crank angle; two designs (or one design at two crank angles)
//! present their wings at different angles. The MAC of global translations then compares
//! rotated shapes: identical wing modes at wing angles 11.8° apart give about cos²(11.8°) =
//! 0.958 instead of 1. Rotating every nodal translation and rotation into a frame attached to
//! the wing removes the rocker angle from the comparison (the MAC is invariant under one
//! rotation of both shapes, not under a different rotation of each).
//!
//! Frame: origin at the wing root D (the rocker pivot), axis 1 along the leading-edge spar
//! (root to tip), axis 2 along the chord (aft), axis 3 = axis 1 × axis 2, the membrane normal.
//! The spar direction comes from the meshed geometry (root and tip points), the chord
//! direction from the actuator's layout (chords point aft, −x; see
//! [`crate::design::actuator`]), made orthogonal to the spar.
//!
//! Common wing grid: stations at the centres of a [`SPANWISE_STATIONS`] ×
//! [`CHORDWISE_STATIONS`] grid in normalised coordinates, ξ = s / semi-span along the spar and
//! η = c / chord(ξ) across the chord (chord(ξ) linear from root to tip chord, the trapezoid of
//! the actuator's wing). Each station's displacement is interpolated bilinearly inside the
//! membrane element that contains it, in the wing frame. Two wings of different meshes (or
//! different sizes) thus give shape vectors of the same length whose entries belong to the
//! same place on the wing, and their MAC tells corresponding modes apart (as test–analysis
//! correlation does on a measurement grid; Allemang, *Sound and Vibration* 37, 2003).

use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

use crate::design::actuator::ExpandedActuator;
use crate::design::Design;
use crate::element::DOFS_PER_NODE;
use crate::mesh::Mesh;

/// Spanwise stations of the common wing grid.
pub const SPANWISE_STATIONS: usize = 10;
/// Chordwise stations of the common wing grid.
pub const CHORDWISE_STATIONS: usize = 4;

/// A wing's frame and planform.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WingFrame {
    /// The wing root D, m (global).
    pub origin: [f64; 3],
    /// Unit spar direction, root to tip (global components).
    pub spar: [f64; 3],
    /// Unit chord direction, leading to trailing edge.
    pub chord: [f64; 3],
    /// Unit normal, spar × chord.
    pub normal: [f64; 3],
    /// Semi-span along the spar, m.
    pub semi_span: f64,
    /// Root chord, m.
    pub root_chord: f64,
    /// Tip chord, m.
    pub tip_chord: f64,
}

impl WingFrame {
    /// The frame of an actuator's wing as meshed: root and tip from the expanded geometry,
    /// planform from the actuator section of `design`. Without a wing, the rocker's frame:
    /// axis 1 along C → D continued (where a spar would run), "semi-span" the rocker length,
    /// no planform (chords 0, so no common grid: shapes are compared node by node in this
    /// frame), which still removes the rocker angle from the comparison.
    pub fn of_actuator(design: &Design, expanded: &ExpandedActuator) -> Self {
        let points = &expanded.design.points;
        let root = Vector3::from(points[expanded.points.rocker_d]);
        let tip = match expanded.points.wing_tip {
            Some(t) => Vector3::from(points[t]),
            None => 2.0 * root - Vector3::from(points[expanded.points.rocker_c]),
        };
        let wing = design.actuator.as_ref().and_then(|a| a.wing.as_ref());
        let aft = Vector3::new(-1.0, 0.0, 0.0);
        Self::from_geometry(
            root,
            tip,
            aft,
            wing.map_or(0.0, |w| w.root_chord),
            wing.map_or(0.0, |w| w.tip_chord),
        )
    }

    /// A frame from the wing root, the spar tip and a chordwise direction (made orthogonal
    /// to the spar).
    pub fn from_geometry(
        root: Vector3<f64>,
        tip: Vector3<f64>,
        chordwise: Vector3<f64>,
        root_chord: f64,
        tip_chord: f64,
    ) -> Self {
        let span = tip - root;
        let semi_span = span.norm();
        let e1 = span / semi_span;
        let e2 = (chordwise - e1 * e1.dot(&chordwise)).normalize();
        let e3 = e1.cross(&e2);
        Self {
            origin: root.into(),
            spar: e1.into(),
            chord: e2.into(),
            normal: e3.into(),
            semi_span,
            root_chord,
            tip_chord,
        }
    }

    /// Rows: the frame's axes in global components (global → frame).
    pub fn rotation(&self) -> Matrix3<f64> {
        Matrix3::from_rows(&[
            Vector3::from(self.spar).transpose(),
            Vector3::from(self.chord).transpose(),
            Vector3::from(self.normal).transpose(),
        ])
    }

    /// A point's coordinates in the frame (spanwise s, chordwise c, normal n), m.
    pub fn local_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation() * (p - Vector3::from(self.origin))
    }

    /// A full-DOF shape (`6 × nodes`) with every node's translation and rotation expressed in
    /// the frame's axes.
    pub fn local_shape(&self, shape: &[f64]) -> Vec<f64> {
        let r = self.rotation();
        let mut out = shape.to_vec();
        for node in out.chunks_exact_mut(DOFS_PER_NODE) {
            for part in [0usize, 3] {
                let v = r * Vector3::new(node[part], node[part + 1], node[part + 2]);
                node[part..part + 3].copy_from_slice(v.as_slice());
            }
        }
        out
    }

    /// Chord at the normalised spanwise station ξ, m.
    fn chord_at(&self, xi: f64) -> f64 {
        self.root_chord + (self.tip_chord - self.root_chord) * xi
    }

    /// The stations of the common grid in the frame's (s, c) coordinates, spanwise-major.
    pub fn grid_stations(&self) -> Vec<[f64; 2]> {
        let mut st = Vec::with_capacity(SPANWISE_STATIONS * CHORDWISE_STATIONS);
        for i in 0..SPANWISE_STATIONS {
            let xi = (i as f64 + 0.5) / SPANWISE_STATIONS as f64;
            for j in 0..CHORDWISE_STATIONS {
                let eta = (j as f64 + 0.5) / CHORDWISE_STATIONS as f64;
                st.push([xi * self.semi_span, eta * self.chord_at(xi)]);
            }
        }
        st
    }

    /// Where each grid station lies in the mesh: the membrane element containing it and the
    /// four bilinear weights of its nodes. `None` when a station lies in no shell element in
    /// the wing plane (no membrane there, or a planform that does not match the frame).
    pub fn locate_stations(&self, mesh: &Mesh) -> Option<Vec<([usize; 4], [f64; 4])>> {
        if !(self.semi_span > 0.0 && self.root_chord > 0.0 && self.tip_chord > 0.0) {
            return None;
        }
        let tol = 1e-6 * self.semi_span;
        let local: Vec<([usize; 4], [[f64; 2]; 4])> = mesh
            .shells
            .iter()
            .filter_map(|sh| {
                let mut q = [[0.0; 2]; 4];
                for (k, &n) in sh.nodes.iter().enumerate() {
                    let p = self.local_point(&mesh.nodes[n]);
                    if p.z.abs() > tol {
                        return None;
                    }
                    q[k] = [p.x, p.y];
                }
                Some((sh.nodes, q))
            })
            .collect();
        self.grid_stations()
            .iter()
            .map(|&x| {
                local
                    .iter()
                    .find_map(|(nodes, q)| inverse_bilinear(q, x, tol).map(|w| (*nodes, w)))
            })
            .collect()
    }

    /// A full-DOF shape sampled on the common grid: three translations (in the frame) per
    /// station. `None` when the stations cannot be located.
    pub fn sample(&self, mesh: &Mesh, shape: &[f64]) -> Option<Vec<f64>> {
        let located = self.locate_stations(mesh)?;
        Some(sample_located(self, &located, shape))
    }
}

/// Samples a shape at located stations (see [`WingFrame::locate_stations`]).
pub fn sample_located(
    frame: &WingFrame,
    located: &[([usize; 4], [f64; 4])],
    shape: &[f64],
) -> Vec<f64> {
    let r = frame.rotation();
    let mut out = Vec::with_capacity(3 * located.len());
    for (nodes, w) in located {
        let mut u = Vector3::zeros();
        for (&n, &wk) in nodes.iter().zip(w) {
            let d = n * DOFS_PER_NODE;
            u += wk * Vector3::new(shape[d], shape[d + 1], shape[d + 2]);
        }
        out.extend_from_slice((r * u).as_slice());
    }
    out
}

/// Bilinear weights of the point `x` in the planar quadrilateral `q` (counter-clockwise or
/// clockwise corners), by Newton's method on the isoparametric map; `None` when `x` lies
/// outside (beyond `tol`) or the map does not converge.
fn inverse_bilinear(q: &[[f64; 2]; 4], x: [f64; 2], tol: f64) -> Option<[f64; 4]> {
    let (lo, hi) = q.iter().fold(
        ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]),
        |(lo, hi), p| {
            (
                [lo[0].min(p[0]), lo[1].min(p[1])],
                [hi[0].max(p[0]), hi[1].max(p[1])],
            )
        },
    );
    if x[0] < lo[0] - tol || x[0] > hi[0] + tol || x[1] < lo[1] - tol || x[1] > hi[1] + tol {
        return None;
    }
    let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
    let weights = |r: f64, t: f64| corners.map(|(a, b)| 0.25 * (1.0 + a * r) * (1.0 + b * t));
    let (mut r, mut t) = (0.0, 0.0);
    for _ in 0..30 {
        let w = weights(r, t);
        let (mut f, mut jr, mut jt) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        for (k, &(a, b)) in corners.iter().enumerate() {
            let dr = 0.25 * a * (1.0 + b * t);
            let dt = 0.25 * b * (1.0 + a * r);
            for c in 0..2 {
                f[c] += w[k] * q[k][c];
                jr[c] += dr * q[k][c];
                jt[c] += dt * q[k][c];
            }
        }
        let res = [f[0] - x[0], f[1] - x[1]];
        let det = jr[0] * jt[1] - jr[1] * jt[0];
        if det.abs() <= f64::MIN_POSITIVE {
            return None;
        }
        let dr = (res[0] * jt[1] - res[1] * jt[0]) / det;
        let dt = (jr[0] * res[1] - jr[1] * res[0]) / det;
        r -= dr;
        t -= dt;
        if dr.abs() < 1e-13 && dt.abs() < 1e-13 {
            break;
        }
    }
    let slack = 1.0 + 1e-9;
    (r.abs() <= slack && t.abs() <= slack && r.is_finite() && t.is_finite()).then(|| weights(r, t))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bilinear map of a skewed quadrilateral inverted at its own image points.
    #[test]
    fn inverse_bilinear_inverts_the_map() {
        let q = [[0.0, 0.0], [2.0, 0.1], [2.3, 1.5], [-0.2, 1.0]];
        let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
        for &(r, t) in &[(0.0, 0.0), (0.3, -0.7), (-0.9, 0.95), (1.0, 1.0)] {
            let w: Vec<f64> = corners
                .iter()
                .map(|&(a, b)| 0.25 * (1.0 + a * r) * (1.0 + b * t))
                .collect();
            let x = [0, 1].map(|c| (0..4).map(|k| w[k] * q[k][c]).sum::<f64>());
            let found = inverse_bilinear(&q, x, 1e-9).expect("inside");
            for k in 0..4 {
                assert!((found[k] - w[k]).abs() < 1e-10, "{found:?} vs {w:?}");
            }
        }
        assert!(inverse_bilinear(&q, [5.0, 5.0], 1e-9).is_none());
        assert!(inverse_bilinear(&q, [1.0, -0.5], 1e-9).is_none());
    }

    /// A rotation of the frame and of the shape together leaves the local shape unchanged.
    #[test]
    fn local_shape_is_invariant_under_a_common_rotation() {
        let f = WingFrame::from_geometry(
            Vector3::new(0.0, 0.03, 0.0),
            Vector3::new(0.0, 0.1, 0.28),
            -Vector3::x(),
            0.1,
            0.05,
        );
        let rot = nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), 0.3);
        let g = WingFrame::from_geometry(
            rot * Vector3::new(0.0, 0.03, 0.0),
            rot * Vector3::new(0.0, 0.1, 0.28),
            rot * -Vector3::x(),
            0.1,
            0.05,
        );
        let shape = [0.1, -0.2, 0.3, 0.4, 0.5, -0.6];
        let mut rotated = shape;
        for p in [0usize, 3] {
            let v = rot * Vector3::new(shape[p], shape[p + 1], shape[p + 2]);
            rotated[p..p + 3].copy_from_slice(v.as_slice());
        }
        let (a, b) = (f.local_shape(&shape), g.local_shape(&rotated));
        for k in 0..6 {
            assert!((a[k] - b[k]).abs() < 1e-15, "{a:?} vs {b:?}");
        }
    }
}
