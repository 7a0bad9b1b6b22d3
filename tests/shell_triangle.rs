//! Tests of the 3-node flat shell element (`flapmodal::element::shell_triangle`: Allman
//! membrane with drilling rotations + DKT bending) and of triangle patches in the pipeline.
//!
//! Order: identities of single elements (symmetry, exactly six rigid-body modes, mass,
//! invariance, errors, quality), membrane and bending patch tests, the geometric stiffness,
//! then plates through the whole pipeline (design JSON with `"triangles": true` → mesh →
//! assembly → modes or statics) against closed forms, published values and the MITC4 quad on
//! the same geometry (docs/references.md).

mod common;

use common::Builder;
use flapmodal::element::geometric::triangle_geometric_stiffness;
use flapmodal::element::shell_triangle::TriangleShellElement;
use flapmodal::element::{ElementError, Mat18};
use flapmodal::material::Isotropic;
use flapmodal::modal::{self, AnalysisOptions};
use flapmodal::solve::SolverChoice;
use nalgebra::{DMatrix, DVector, Rotation3, SVector, SymmetricEigen, Vector3};
use serde_json::json;
use std::f64::consts::PI;

// ───────────────────────────── single-element helpers ─────────────────────────────

fn steel() -> Isotropic {
    Isotropic::new(200e9, 0.3, 8000.0)
}

/// A scalene triangle in an arbitrary plane (in-plane corners, rotated and shifted).
fn skewed_nodes() -> [Vector3<f64>; 3] {
    let plane = [
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(1.3, 0.2, 0.0),
        Vector3::new(0.45, 0.9, 0.0),
    ];
    let r = Rotation3::from_euler_angles(0.7, -0.4, 1.9);
    let shift = Vector3::new(0.3, -1.2, 2.0);
    plane.map(|p| r * p + shift)
}

fn sorted_eigenvalues(a: &Mat18) -> Vec<f64> {
    let mut e: Vec<f64> = SymmetricEigen::new(*a)
        .eigenvalues
        .iter()
        .copied()
        .collect();
    e.sort_by(f64::total_cmp);
    e
}

fn max_abs(a: &Mat18) -> f64 {
    a.iter().fold(0.0_f64, |m, v| m.max(v.abs()))
}

/// The six rigid-body motions of an element with nodes `x` (about the origin), 18-vectors.
fn rigid_body_modes(x: &[Vector3<f64>; 3]) -> Vec<SVector<f64, 18>> {
    let mut modes = Vec::new();
    for axis in 0..3 {
        let mut t = SVector::<f64, 18>::zeros();
        for node in 0..3 {
            t[6 * node + axis] = 1.0;
        }
        modes.push(t);
        let mut omega = Vector3::zeros();
        omega[axis] = 1.0;
        let mut r = SVector::<f64, 18>::zeros();
        for (node, p) in x.iter().enumerate() {
            let u = omega.cross(p);
            for c in 0..3 {
                r[6 * node + c] = u[c];
                r[6 * node + 3 + c] = omega[c];
            }
        }
        modes.push(r);
    }
    modes
}

// ───────────────────────────── single-element identities ─────────────────────────────

#[test]
fn stiffness_and_mass_are_symmetric() {
    let m = steel();
    let el = TriangleShellElement::new(skewed_nodes(), 0.01, &m);
    let k = el.stiffness().unwrap();
    let mm = el.consistent_mass().unwrap();
    assert!((k - k.transpose()).abs().max() <= 1e-14 * max_abs(&k));
    assert!((mm - mm.transpose()).abs().max() <= 1e-14 * max_abs(&mm));
}

#[test]
fn stiffness_has_exactly_six_zero_energy_modes() {
    // Allman's membrane alone has a seventh (equal corner drilling rotations, no
    // displacement); the mean drilling penalty must remove it and nothing else. Checked at
    // a/h = 100 (thin, the bending eigenvalues far below the membrane ones) and 10.
    let m = steel();
    for h in [0.01, 0.1] {
        let el = TriangleShellElement::new(skewed_nodes(), h, &m);
        let k = el.stiffness().unwrap();
        let e = sorted_eigenvalues(&k);
        let max = e.last().copied().unwrap();
        let zeros = e.iter().filter(|v| v.abs() < 1e-10 * max).count();
        assert_eq!(zeros, 6, "h = {h}: eigenvalues {e:?}");
        assert!(e[6] > 1e-8 * max, "h = {h}: seventh eigenvalue {}", e[6]);
        for (i, r) in rigid_body_modes(&el.x).iter().enumerate() {
            let f = k * r;
            assert!(
                f.abs().max() <= 1e-9 * max * r.abs().max(),
                "rigid mode {i}: residual {}",
                f.abs().max()
            );
        }
    }
}

#[test]
fn mass_is_semi_definite_with_total_mass_rho_h_area() {
    // Rigid translation: uᵀ M u = ρ h A (the linear interpolation sums to one).
    let m = steel();
    let h = 0.01;
    let el = TriangleShellElement::new(skewed_nodes(), h, &m);
    let mm = el.consistent_mass().unwrap();
    let modes = rigid_body_modes(&el.x);
    let expected = m.density * h * el.area();
    for d in 0..3 {
        let u = modes[2 * d];
        let mass = (u.transpose() * mm * u)[0];
        assert!((mass - expected).abs() < 1e-12 * expected, "direction {d}");
    }
    let e = sorted_eigenvalues(&mm);
    assert!(e[0] > -1e-14 * e[17], "{e:?}");
    // Only the three drilling rotations are massless.
    assert_eq!(e.iter().filter(|v| v.abs() < 1e-12 * e[17]).count(), 3);
}

#[test]
fn element_eigenvalues_are_invariant_under_rigid_motion_and_renumbering() {
    let m = steel();
    let x = skewed_nodes();
    let base = TriangleShellElement::new(x, 0.02, &m);
    let e0 = sorted_eigenvalues(&base.stiffness().unwrap());
    let r = Rotation3::from_euler_angles(-1.1, 0.3, 0.8);
    let moved =
        TriangleShellElement::new(x.map(|p| r * p + Vector3::new(5.0, 1.0, -2.0)), 0.02, &m);
    let renumbered = TriangleShellElement::new([x[1], x[2], x[0]], 0.02, &m);
    for el in [moved, renumbered] {
        let e = sorted_eigenvalues(&el.stiffness().unwrap());
        for (a, b) in e0.iter().zip(&e) {
            assert!((a - b).abs() <= 1e-10 * e0[17], "{a} vs {b}");
        }
    }
}

#[test]
fn degenerate_geometry_and_bad_properties_are_errors() {
    let m = steel();
    let ok = skewed_nodes();
    let collinear = [
        Vector3::zeros(),
        Vector3::new(1.0, 1.0, 1.0),
        Vector3::new(2.0, 2.0, 2.0),
    ];
    let coincident = [ok[0], ok[0], ok[2]];
    let nan = [ok[0], Vector3::new(f64::NAN, 0.0, 0.0), ok[2]];
    for x in [collinear, coincident, nan] {
        let el = TriangleShellElement::new(x, 0.01, &m);
        assert!(matches!(el.stiffness(), Err(ElementError::Degenerate(_))));
        assert!(matches!(
            el.consistent_mass(),
            Err(ElementError::Degenerate(_))
        ));
        assert!(el.pressure_load(1.0).is_err());
        assert!(el.stress_resultants(&[0.0; 18]).is_err());
    }
    for h in [0.0, -1.0, f64::NAN] {
        let el = TriangleShellElement::new(ok, h, &m);
        assert!(matches!(
            el.stiffness(),
            Err(ElementError::NonPositive { .. })
        ));
    }
    let bad_nu = Isotropic::new(200e9, 0.5, 8000.0);
    assert!(TriangleShellElement::new(ok, 0.01, &bad_nu)
        .stiffness()
        .is_err());
    let el = TriangleShellElement::new(ok, 0.01, &m);
    assert!(el.stiffness_with_drilling_factor(0.0).is_err());
    // Inversion is relative to an intended normal: swapping two nodes flips the normal.
    let flipped = TriangleShellElement::new([ok[0], ok[2], ok[1]], 0.01, &m);
    assert!(el.normal().unwrap().dot(&flipped.normal().unwrap()) < -0.999_999);
}

#[test]
fn quality_measures_of_known_shapes() {
    let m = steel();
    let s3 = 3f64.sqrt();
    let equilateral = TriangleShellElement::new(
        [
            Vector3::zeros(),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.5, 0.5 * s3, 0.0),
        ],
        0.01,
        &m,
    )
    .quality();
    assert!((equilateral.aspect_ratio - 1.0).abs() < 1e-12);
    assert!((equilateral.shape_factor - 1.0).abs() < 1e-12);
    assert!((equilateral.min_angle_deg - 60.0).abs() < 1e-9);
    assert!((equilateral.max_angle_deg - 60.0).abs() < 1e-9);
    // Right isosceles: legs 1, hypotenuse √2; shape factor 4√3 (½) / (1 + 1 + 2) = √3/2.
    let right = TriangleShellElement::new(
        [
            Vector3::zeros(),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.0, 1.0, 0.0),
        ],
        0.01,
        &m,
    )
    .quality();
    assert!((right.aspect_ratio - 2f64.sqrt()).abs() < 1e-12);
    assert!((right.shape_factor - 0.5 * s3).abs() < 1e-12);
    assert!((right.min_angle_deg - 45.0).abs() < 1e-9);
    assert!((right.max_angle_deg - 90.0).abs() < 1e-9);
    let degenerate = TriangleShellElement::new(
        [
            Vector3::zeros(),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(2.0, 0.0, 0.0),
        ],
        0.01,
        &m,
    )
    .quality();
    assert!(degenerate.shape_factor.is_nan() && degenerate.min_angle_deg.is_nan());
}

// ───────────────────────────── patch tests ─────────────────────────────

/// MacNeal & Harder's (1985) patch, 0.24 × 0.12 with four interior nodes, each quadrilateral
/// split along its first diagonal: 10 irregular triangles.
fn triangle_patch() -> (Vec<Vector3<f64>>, Vec<[usize; 3]>) {
    let nodes = vec![
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(0.24, 0.0, 0.0),
        Vector3::new(0.24, 0.12, 0.0),
        Vector3::new(0.0, 0.12, 0.0),
        Vector3::new(0.04, 0.02, 0.0),
        Vector3::new(0.18, 0.03, 0.0),
        Vector3::new(0.16, 0.08, 0.0),
        Vector3::new(0.08, 0.08, 0.0),
    ];
    let quads = [
        [0, 1, 5, 4],
        [1, 2, 6, 5],
        [2, 3, 7, 6],
        [3, 0, 4, 7],
        [4, 5, 6, 7],
    ];
    let tris = quads
        .iter()
        .flat_map(|&[a, b, c, d]| [[a, b, c], [a, c, d]])
        .collect();
    (nodes, tris)
}

/// Dense assembled stiffness of triangles on `nodes` (6 DOF per node).
fn dense_stiffness(
    nodes: &[Vector3<f64>],
    tris: &[[usize; 3]],
    h: f64,
    m: &Isotropic,
) -> DMatrix<f64> {
    let n = 6 * nodes.len();
    let mut k = DMatrix::zeros(n, n);
    for t in tris {
        let el = TriangleShellElement::new(t.map(|i| nodes[i]), h, m);
        let ke = el.stiffness().unwrap();
        for a in 0..3 {
            for b in 0..3 {
                for r in 0..6 {
                    for c in 0..6 {
                        k[(6 * t[a] + r, 6 * t[b] + c)] += ke[(6 * a + r, 6 * b + c)];
                    }
                }
            }
        }
    }
    k
}

/// Solves `K u = 0` with the DOFs of `prescribed` nodes given by `field` (all six per node).
fn solve_with_boundary(
    k: &DMatrix<f64>,
    nodes: &[Vector3<f64>],
    prescribed: &[usize],
    field: &dyn Fn(&Vector3<f64>) -> [f64; 6],
) -> DVector<f64> {
    let n = k.nrows();
    let fixed: Vec<bool> = (0..n).map(|d| prescribed.contains(&(d / 6))).collect();
    let mut u = DVector::zeros(n);
    for (i, p) in nodes.iter().enumerate() {
        if prescribed.contains(&i) {
            let f = field(p);
            for c in 0..6 {
                u[6 * i + c] = f[c];
            }
        }
    }
    let free: Vec<usize> = (0..n).filter(|&d| !fixed[d]).collect();
    let known: Vec<usize> = (0..n).filter(|&d| fixed[d]).collect();
    let kff = DMatrix::from_fn(free.len(), free.len(), |i, j| k[(free[i], free[j])]);
    let rhs = DVector::from_fn(free.len(), |i, _| {
        -known.iter().map(|&d| k[(free[i], d)] * u[d]).sum::<f64>()
    });
    let x = kff.lu().solve(&rhs).expect("regular");
    for (i, &d) in free.iter().enumerate() {
        u[d] = x[i];
    }
    u
}

#[test]
fn patch_test_reproduces_constant_membrane_strain_and_curvature() {
    // Exact fields (MacNeal & Harder 1985; Batoz, Bathe & Ho 1980 for the DKT's constant
    // curvature test): membrane u = εx x + ½γ y − ω y, v = εy y + ½γ x + ω x with the drilling
    // rotation θz = ω (the continuum rotation), and bending w = −½(κx x² + κy y² + κxy x y)
    // with θx = w,y, θy = −w,x. The boundary nodes take the exact values; the interior nodes
    // must come out exact and every element must give N = h D ε, M = h³/12 D κ.
    let m = steel();
    let h = 0.001;
    let (nodes, tris) = triangle_patch();
    let k = dense_stiffness(&nodes, &tris, h, &m);
    let (ex, ey, gxy, omega) = (1e-3, -4e-4, 6e-4, 2e-3);
    let (kx, ky, kxy) = (0.8, -0.3, 0.5);
    let field = |p: &Vector3<f64>| {
        let (x, y) = (p.x, p.y);
        let w = -0.5 * (kx * x * x + ky * y * y + kxy * x * y);
        let wx = -(kx * x + 0.5 * kxy * y);
        let wy = -(ky * y + 0.5 * kxy * x);
        [
            ex * x + 0.5 * gxy * y - omega * y,
            ey * y + 0.5 * gxy * x + omega * x,
            w,
            wy,
            -wx,
            omega,
        ]
    };
    let u = solve_with_boundary(&k, &nodes, &[0, 1, 2, 3], &field);
    for i in 4..8 {
        let exact = field(&nodes[i]);
        for c in 0..6 {
            let scale = exact.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
            assert!(
                (u[6 * i + c] - exact[c]).abs() < 1e-9 * scale,
                "node {i} dof {c}: {} vs {}",
                u[6 * i + c],
                exact[c]
            );
        }
    }
    let e = m.youngs_modulus / (1.0 - m.poisson_ratio.powi(2));
    let nu = m.poisson_ratio;
    let d = |a: f64, b: f64, c: f64| [e * (a + nu * b), e * (nu * a + b), e * (1.0 - nu) / 2.0 * c];
    let n_exact = d(ex, ey, gxy).map(|v| v * h);
    let m_exact = d(kx, ky, kxy).map(|v| v * h.powi(3) / 12.0);
    for t in &tris {
        let el = TriangleShellElement::new(t.map(|i| nodes[i]), h, &m);
        let mut ue = [0.0; 18];
        for (a, &node) in t.iter().enumerate() {
            for c in 0..6 {
                ue[6 * a + c] = u[6 * node + c];
            }
        }
        let r = el.stress_resultants(&ue).unwrap();
        // Element frame: e1 along its first edge; rotate the exact tensors into it.
        let e1 = r.frame.row(0).transpose();
        let e2 = r.frame.row(1).transpose();
        let rot = |v: [f64; 3]| {
            let t = nalgebra::Matrix2::new(v[0], v[2], v[2], v[1]);
            let a = nalgebra::Vector2::new(e1.x, e1.y);
            let b = nalgebra::Vector2::new(e2.x, e2.y);
            [a.dot(&(t * a)), b.dot(&(t * b)), a.dot(&(t * b))]
        };
        let (nr, mr) = (rot(n_exact), rot(m_exact));
        for c in 0..3 {
            assert!(
                (r.membrane[c] - nr[c]).abs() < 1e-8 * n_exact[0].abs(),
                "N {c}"
            );
            assert!(
                (r.bending[c] - mr[c]).abs() < 1e-8 * m_exact[0].abs(),
                "M {c}"
            );
        }
    }
}
