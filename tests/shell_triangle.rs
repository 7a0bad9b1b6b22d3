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

// ───────────────────────────── geometric stiffness ─────────────────────────────

#[test]
fn geometric_stiffness_is_translation_free_and_exact_on_linear_fields() {
    // A linear transverse field w = g·x has ∇w = g: energy ∫ gᵀ N g dA = A gᵀ N g (exact:
    // the linear interpolation contains it). Rigid translations carry no energy.
    let m = steel();
    let el = TriangleShellElement::new(skewed_nodes(), 0.01, &m);
    let n = [30.0, -10.0, 5.0];
    let k = triangle_geometric_stiffness(&el, n).unwrap();
    let scale = max_abs(&k);
    assert!((k - k.transpose()).abs().max() <= 1e-13 * scale);
    for d in 0..3 {
        let f = k * rigid_body_modes(&el.x)[2 * d];
        assert!(f.abs().max() <= 1e-12 * scale, "translation {d}");
    }
    let frame = el.local_frame().unwrap();
    let g_local = nalgebra::Vector2::new(0.3, -0.2);
    let g_global = frame.row(0).transpose() * g_local.x + frame.row(1).transpose() * g_local.y;
    let normal = frame.row(2).transpose();
    let mut u = SVector::<f64, 18>::zeros();
    for (i, x) in el.x.iter().enumerate() {
        let w = g_global.dot(x);
        for c in 0..3 {
            u[6 * i + c] = w * normal[c];
        }
    }
    let stress = nalgebra::Matrix2::new(n[0], n[2], n[2], n[1]);
    let expected = el.area() * g_local.dot(&(stress * g_local));
    let energy = (u.transpose() * k * u)[0];
    assert!(
        (energy - expected).abs() < 1e-12 * expected.abs(),
        "{energy} vs {expected}"
    );
    assert!(triangle_geometric_stiffness(&el, [f64::NAN, 0.0, 0.0]).is_err());
}

// ───────────────────────────── plates through the pipeline ─────────────────────────────

/// Held in bending only: in-plane translations and drilling rotations fixed everywhere.
const PLATE_BENDING_ONLY: [&str; 3] = ["ux", "uy", "rz"];

/// Adds a shell patch meshed into triangles (`"triangles": true`, uniform or alternating
/// diagonals).
fn triangle_shell(
    b: &mut Builder,
    corners: [usize; 4],
    thickness: f64,
    material: &str,
    divisions: [usize; 2],
    alternating: bool,
) {
    let mut patch = json!({"points": corners, "thickness": thickness, "material": material,
                           "elements": divisions, "triangles": true});
    if alternating {
        patch["diagonals"] = json!("alternating");
    }
    b.v["shells"].as_array_mut().unwrap().push(patch);
}

/// Flexural rigidity `D = Eh³/(12(1−ν²))`.
fn flexural_rigidity(e: f64, nu: f64, h: f64) -> f64 {
    e * h.powi(3) / (12.0 * (1.0 - nu * nu))
}

/// λ = ω a² √(ρh/D).
fn plate_lambda(f_hz: f64, a: f64, h: f64, e: f64, nu: f64, rho: f64) -> f64 {
    2.0 * PI * f_hz * a * a * (rho * h / flexural_rigidity(e, nu, h)).sqrt()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn elastic_hz(b: &Builder, modes: usize) -> Vec<f64> {
    let options = AnalysisOptions {
        modes: Some(modes),
        solver: SolverChoice::Dense,
        ..Default::default()
    };
    let design = b.design().unwrap_or_else(|e| panic!("{e}"));
    let a = modal::analyze(&design, &format!("{}.json", b.name()), &options)
        .unwrap_or_else(|e| panic!("{e}"));
    a.result
        .modes
        .iter()
        .filter(|m| m.kind == modal::ModeKind::Elastic)
        .map(|m| m.frequency_hz)
        .collect()
}

/// The a × a square as four quadrilateral patches around the interior point
/// (0.45a, 0.55a), with edge points off the mid-sides, each patch meshed `n × n`:
/// every grid cell is a skewed quadrilateral, every triangle scalene. `kind(k)` tells patch
/// `k` how to mesh: `None` quads, `Some(alternating)` triangles.
fn skewed_square(
    name: &str,
    a: f64,
    h: f64,
    n: usize,
    kind: &dyn Fn(usize) -> Option<bool>,
) -> (Builder, [usize; 4]) {
    let mut b = Builder::new(name);
    let p = |b: &mut Builder, x: f64, y: f64| b.point([x * a, y * a, 0.0]);
    let o = p(&mut b, 0.0, 0.0);
    let c1 = p(&mut b, 1.0, 0.0);
    let c2 = p(&mut b, 1.0, 1.0);
    let c3 = p(&mut b, 0.0, 1.0);
    let bottom = p(&mut b, 0.4, 0.0);
    let right = p(&mut b, 1.0, 0.6);
    let top = p(&mut b, 0.55, 1.0);
    let left = p(&mut b, 0.0, 0.35);
    let centre = p(&mut b, 0.45, 0.55);
    let patches = [
        [o, bottom, centre, left],
        [bottom, c1, right, centre],
        [centre, right, c2, top],
        [left, centre, top, c3],
    ];
    for (k, corners) in patches.into_iter().enumerate() {
        match kind(k) {
            None => {
                b.shell(corners, h, "steel", [n, n]);
            }
            Some(alternating) => triangle_shell(&mut b, corners, h, "steel", [n, n], alternating),
        }
    }
    (b, [o, c1, c2, c3])
}

/// Simply supported edges in the Kirchhoff sense: w and the rotation about the edge normal
/// (the slope along the edge) fixed; in-plane motion and drilling fixed everywhere.
fn simply_support(b: &mut Builder, c: [usize; 4]) {
    b.support_all(&PLATE_BENDING_ONLY);
    b.support_line(c[0], c[1], &["uz", "ry"]);
    b.support_line(c[1], c[2], &["uz", "rx"]);
    b.support_line(c[2], c[3], &["uz", "ry"]);
    b.support_line(c[3], c[0], &["uz", "rx"]);
}

/// Navier (Kirchhoff, exact; docs/references.md): λ_mn = π²(m² + n²) for the square.
const NAVIER_SS: [f64; 4] = [2.0, 5.0, 5.0, 8.0];

#[test]
fn simply_supported_plate_on_skewed_triangle_meshes_converges_to_navier() {
    // 1 m, 10 mm steel (a/h = 100). Four skewed patches, uniform and alternating diagonals,
    // 8 × 8 and 16 × 16 cells in all (128 and 512 scalene triangles).
    let (a, h) = (1.0, 0.01);
    let navier = NAVIER_SS.map(|s| s * PI * PI);
    for alternating in [false, true] {
        let mut previous: Option<Vec<f64>> = None;
        for n in [4, 8] {
            let (mut b, c) = skewed_square("ss-skew", a, h, n, &|_| Some(alternating));
            simply_support(&mut b, c);
            let hz = elastic_hz(&b, 4);
            let err: Vec<f64> = (0..4)
                .map(|k| {
                    let lam = plate_lambda(
                        hz[k],
                        a,
                        h,
                        common::STEEL_E,
                        common::STEEL_NU,
                        common::STEEL_RHO,
                    );
                    rel(lam, navier[k])
                })
                .collect();
            eprintln!(
                "SS skewed triangles {0}x{0} cells (alternating {alternating}): errors {err:.3?}",
                2 * n
            );
            if let Some(coarse) = &previous {
                // DKT converges at O(h²) in energy (Batoz, Bathe & Ho 1980): halving the
                // element size divides each error by about 4 (3 to 5 allows for the
                // pre-asymptotic range).
                for k in 0..4 {
                    let ratio = coarse[k] / err[k];
                    assert!((3.0..5.0).contains(&ratio), "mode {}: ratio {ratio}", k + 1);
                }
                // An O((kh)²) error grows with k² ∝ m² + n² across the modes: mode 1 within
                // 1 % at 16 × 16, the others within 1 % × (m² + n²)/2.
                for k in 0..4 {
                    assert!(
                        err[k] < 0.01 * NAVIER_SS[k] / 2.0,
                        "mode {}: {err:?}",
                        k + 1
                    );
                }
            }
            previous = Some(err);
        }
    }
}

/// Converged thin-plate values of NAFEMS FV16 (docs/references.md: Code_Aster DKT,
/// CalculiX S4 223×223 and a Ritz solution agree), Hz.
const FV16: [f64; 6] = [0.4179, 1.0242, 2.5627, 3.2749, 3.7271, 6.5241];

/// NAFEMS FV16: 10 m × 10 m × 0.05 m, E 200 GPa, ν 0.3, ρ 8000, clamped along x = 0, as
/// 2 × 2 patches of n/2 × n/2 cells; `kind(k)` meshes patch k (`None` quads, `Some(alt)`
/// triangles). Patches 0, 1 are the row at y < 5, 0 and 2 the column at the clamp.
fn fv16(n: usize, kind: &dyn Fn(usize) -> Option<bool>) -> Builder {
    let mut b = Builder::new("fv16");
    b.material("steel", 200e9, 0.3, 8000.0);
    let mut grid = [[0usize; 3]; 3];
    for (j, row) in grid.iter_mut().enumerate() {
        for (i, p) in row.iter_mut().enumerate() {
            *p = b.point([5.0 * i as f64, 5.0 * j as f64, 0.0]);
        }
    }
    for j in 0..2 {
        for i in 0..2 {
            let c = [
                grid[j][i],
                grid[j][i + 1],
                grid[j + 1][i + 1],
                grid[j + 1][i],
            ];
            match kind(2 * j + i) {
                None => {
                    b.shell(c, 0.05, "steel", [n / 2, n / 2]);
                }
                Some(alt) => triangle_shell(&mut b, c, 0.05, "steel", [n / 2, n / 2], alt),
            }
        }
    }
    b.support_all(&PLATE_BENDING_ONLY);
    b.support_line(
        grid[0][0],
        grid[2][0],
        &["ux", "uy", "uz", "rx", "ry", "rz"],
    );
    b
}

fn errors(hz: &[f64], reference: &[f64]) -> Vec<f64> {
    hz.iter().zip(reference).map(|(f, r)| rel(*f, *r)).collect()
}

#[test]
fn cantilevered_plate_fv16_on_triangles_within_two_percent_and_converging() {
    let mut previous = f64::INFINITY;
    for n in [8, 12, 16] {
        let hz = elastic_hz(&fv16(n, &|_| Some(false)), 6);
        let err = errors(&hz, &FV16);
        let worst = err.iter().copied().fold(0.0, f64::max);
        eprintln!("FV16 triangles {n}x{n}x2: {hz:.4?}, errors {err:.3?}");
        assert!(worst < previous, "error rose at {n}: {err:?}");
        previous = worst;
        if n == 12 {
            assert!(worst < 0.02, "{err:?}");
        }
    }
}

#[test]
fn thin_plate_triangles_do_not_lock() {
    // DKT has no transverse shear strain, so nothing can lock as h → 0: the frequency
    // parameter of the simply supported plate must not depend on a/h beyond the rotary
    // inertia ρh³/12 of the mass, which Rayleigh's plate theory gives in closed form:
    // ω² = D k⁴ / (ρh (1 + h²k²/12)), k² = π²(m² + n²)/a² (Timoshenko & Woinowsky-Krieger
    // §… ; Rayleigh's correction, docs/references.md "Mindlin plate"). The element's mass
    // carries the rotary inertia on θx, θy with the linear interpolation, so the correction
    // is reproduced up to the discretisation error of that small term.
    let a = 1.0;
    let n = 16;
    let mut reference = None;
    for slenderness in [10.0, 100.0, 1000.0, 10000.0] {
        let h = a / slenderness;
        let (mut b, c) = skewed_square("ss-locking", a, h, n / 2, &|_| Some(false));
        simply_support(&mut b, c);
        let f = elastic_hz(&b, 1)[0];
        let k2 = 2.0 * PI * PI / (a * a);
        let rayleigh = (1.0 + h * h * k2 / 12.0).sqrt();
        let lam = plate_lambda(
            f,
            a,
            h,
            common::STEEL_E,
            common::STEEL_NU,
            common::STEEL_RHO,
        ) * rayleigh;
        eprintln!(
            "a/h = {slenderness}: λ₁ √(1 + h²k²/12) = {lam:.6} (Navier 2π² = {:.6})",
            2.0 * PI * PI
        );
        let r = *reference.get_or_insert(lam);
        assert!(
            rel(lam, r) < 1e-3,
            "a/h = {slenderness}: {lam} vs {r} at a/h = 10"
        );
        // 16 × 16 cells: within 1 % as in the convergence test above.
        assert!(rel(lam, 2.0 * PI * PI) < 0.01);
    }
}

#[test]
fn mixed_quad_and_triangle_plate_agrees_with_the_quad_mesh() {
    // FV16 at 16 × 16 cells (element size 0.625 m = 12.5 h): two diagonal patches quads,
    // two triangles, against the pure quad and pure triangle meshes on the same nodes.
    let quads = elastic_hz(&fv16(16, &|_| None), 6);
    let tris = elastic_hz(&fv16(16, &|_| Some(false)), 6);
    let mixed = elastic_hz(&fv16(16, &|k| (k == 1 || k == 2).then_some(true)), 6);
    eprintln!("FV16 16x16 quads {quads:.4?}\n  triangles {tris:.4?}\n  mixed {mixed:.4?}");
    for k in 0..6 {
        eprintln!(
            "mode {}: quad {:+.3} %, triangle {:+.3} %, mixed {:+.3} % of converged",
            k + 1,
            100.0 * (quads[k] / FV16[k] - 1.0),
            100.0 * (tris[k] / FV16[k] - 1.0),
            100.0 * (mixed[k] / FV16[k] - 1.0)
        );
        // The interface between the two element types adds no error of its own: the mixed
        // mesh differs from the quad mesh by less than the quad mesh's own discretisation
        // error (against the converged values), and lies within 1 % of them as both pure
        // meshes do at this size.
        assert!(
            (mixed[k] - quads[k]).abs() < (quads[k] - FV16[k]).abs(),
            "mode {}",
            k + 1
        );
        assert!(rel(mixed[k], FV16[k]) < 0.01, "mode {}", k + 1);
        assert!(rel(tris[k], FV16[k]) < 0.01 && rel(quads[k], FV16[k]) < 0.01);
    }
}

/// Navier's double series for the simply supported square plate under uniform load
/// (Timoshenko & Woinowsky-Krieger §30, Table 8: 0.00406 qa⁴/D and 0.0479 qa²): centre
/// deflection w/(qa⁴/D) and centre moment M_x/(qa²), odd m, n up to 401.
fn navier_pressure(nu: f64) -> (f64, f64) {
    let (mut w, mut m) = (0.0, 0.0);
    for i in (1..=401).step_by(2) {
        for j in (1..=401).step_by(2) {
            let (a, b) = (i as f64, j as f64);
            let sign = if ((i + j) / 2 - 1) % 2 == 0 {
                1.0
            } else {
                -1.0
            };
            let denom = a * b * (a * a + b * b).powi(2);
            w += sign / denom;
            m += sign * (a * a + nu * b * b) / denom;
        }
    }
    (16.0 / PI.powi(6) * w, 16.0 / PI.powi(4) * m)
}

#[test]
fn simply_supported_plate_under_pressure_matches_navier() {
    let (w_series, m_series) = navier_pressure(0.3);
    assert!((w_series - 0.00406).abs() < 5e-6, "{w_series}");
    let (a, h, q) = (1.0, 0.01, 1000.0);
    let d = flexural_rigidity(common::STEEL_E, common::STEEL_NU, h);
    for alternating in [false, true] {
        let mut errors = Vec::new();
        for n in [8, 16, 32] {
            let (mut b, c) = common::square_plate("ss-pressure", a, h, 1);
            b.v["shells"] = json!([]);
            triangle_shell(&mut b, c, h, "steel", [n, n], alternating);
            simply_support(&mut b, c);
            b.v["loads"] = json!({"pressures": [{"shell": 0, "pressure": q}]});
            let design = b.design().unwrap();
            let s = flapmodal::statics::analyze_design(&design, "ss-pressure.json").unwrap();
            let centre = s
                .mesh
                .nodes
                .iter()
                .position(|x| (x.x - 0.5).abs() < 1e-9 && (x.y - 0.5).abs() < 1e-9)
                .unwrap();
            let w = s.displacement[6 * centre + 2] / (q * a.powi(4) / d);
            // M_x at the centre: the mean over the triangles around the centre node of
            // their centroid moments, turned from each element frame (e1 along its first
            // edge) to global x.
            let around: Vec<f64> = s
                .mesh
                .triangles
                .iter()
                .zip(&s.shell_states)
                .filter(|(t, _)| t.nodes.contains(&centre))
                .map(|(t, st)| {
                    let el = TriangleShellElement::new(
                        t.nodes.map(|i| s.mesh.nodes[i]),
                        h,
                        &design.materials["steel"],
                    );
                    let frame = el.local_frame().unwrap();
                    let (c1, c2) = (frame[(0, 0)], frame[(1, 0)]);
                    let [m11, m22, m12] = st.bending;
                    c1 * c1 * m11 + c2 * c2 * m22 + 2.0 * c1 * c2 * m12
                })
                .collect();
            let m = around.iter().sum::<f64>() / around.len() as f64 / (q * a * a);
            let reaction = s.result.reaction.force[2];
            eprintln!(
                "pressure {n}x{n}x2 (alternating {alternating}): w = {w:.6e} ({:+.3} %), M_x = {m:.5e} ({:+.3} %)",
                100.0 * (w / w_series - 1.0),
                100.0 * (m / m_series - 1.0)
            );
            // Equilibrium: the edges carry the whole load.
            assert!(rel(reaction, -q * a * a) < 1e-9);
            errors.push((rel(w, w_series), rel(m, m_series)));
        }
        // DKT is a Kirchhoff element: it converges to Navier's series itself. Within 1 % at
        // 16 × 16 cells (deflection), error falling with refinement.
        assert!(errors[1].0 < 0.01, "{errors:?}");
        assert!(
            errors[2].0 < errors[1].0 && errors[1].0 < errors[0].0,
            "{errors:?}"
        );
        assert!(
            errors[2].1 < errors[1].1 && errors[1].1 < errors[0].1,
            "{errors:?}"
        );
        assert!(errors[2].1 < 0.02, "{errors:?}");
    }
}

// ───────────────────────────── CalculiX export ─────────────────────────────

/// FV16 with all six DOFs free (as `tests/export_calculix.rs` exports it: ccx's shells have
/// no separate in-plane restraint), triangles or a mixture.
fn fv16_full(n: usize, kind: &dyn Fn(usize) -> Option<bool>) -> Builder {
    let mut b = fv16(n, kind);
    b.v["supports"] = json!([]);
    b.support_line(0, 6, &["ux", "uy", "uz", "rx", "ry", "rz"]);
    b
}

fn export(b: &Builder, modes: usize) -> (flapmodal::mesh::Mesh, String) {
    let d = b.design().unwrap();
    let mesh = flapmodal::mesh::Mesh::generate(&d, "fv16.json").unwrap();
    let text = flapmodal::export::calculix::write_inp(&d, &mesh, modes, "fv16.json").unwrap();
    (mesh, text)
}

#[test]
fn triangles_export_as_s6_with_shared_midside_nodes() {
    let (mesh, text) = export(&fv16_full(4, &|k| (k != 0).then_some(false)), 6);
    // 4 × 4 cells: one quad patch (2 × 2), three triangle patches of 8 triangles.
    assert_eq!(mesh.shells.len(), 4);
    assert_eq!(mesh.triangles.len(), 24);
    let s6: Vec<Vec<usize>> = text
        .split("*ELEMENT, TYPE=S6")
        .skip(1)
        .flat_map(|block| {
            block
                .lines()
                .skip(1)
                .take_while(|l| !l.starts_with('*'))
                .map(|l| {
                    l.split(',')
                        .map(|f| f.trim().parse::<usize>().unwrap())
                        .collect::<Vec<_>>()
                })
                .collect::<Vec<_>>()
        })
        .collect();
    assert_eq!(s6.len(), 24);
    // Each triangle edge has one midside node at its midpoint, shared by the triangles on it:
    // edges = (3 × 24 + boundary edges) / 2, counted from the mesh.
    let mut edges = std::collections::BTreeSet::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t.nodes[k], t.nodes[(k + 1) % 3]);
            edges.insert([a.min(b), a.max(b)]);
        }
    }
    let mids: std::collections::BTreeSet<usize> = s6.iter().flat_map(|e| e[4..].to_vec()).collect();
    assert_eq!(mids.len(), edges.len());
    assert!(mids.iter().all(|&m| m > mesh.nodes.len()));
    // The quads become S8R sharing the midside nodes of the edges they have in common with
    // the triangles (2 cells along each of the quad patch's two inner sides).
    assert!(text.contains("*ELEMENT, TYPE=S8R") && !text.contains("TYPE=S4,"));
    let s8: Vec<Vec<usize>> = text
        .split("*ELEMENT, TYPE=S8R")
        .skip(1)
        .flat_map(|block| {
            block
                .lines()
                .skip(1)
                .take_while(|l| !l.starts_with('*'))
                .map(|l| {
                    l.split(',')
                        .map(|f| f.trim().parse::<usize>().unwrap())
                        .collect::<Vec<_>>()
                })
                .collect::<Vec<_>>()
        })
        .collect();
    assert_eq!(s8.len(), 4);
    let quad_mids: std::collections::BTreeSet<usize> =
        s8.iter().flat_map(|e| e[5..].to_vec()).collect();
    assert_eq!(quad_mids.intersection(&mids).count(), 4);
}

#[test]
fn ccx_s6_export_of_a_triangle_plate_agrees_with_flapmodal() {
    if !common::ccx::available("ccx_s6_export_of_a_triangle_plate_agrees_with_flapmodal") {
        return;
    }
    // ccx's S6 at 24 × 24 cells against the converged thin-plate row (docs/references.md).
    let (_, text) = export(&fv16_full(24, &|_| Some(false)), 6);
    let fine = common::ccx::frequencies(&common::ccx::run(&text));
    for k in 0..6 {
        eprintln!(
            "ccx S6 24x24: mode {}: {:.5} vs converged {:.4} ({:+.3} %)",
            k + 1,
            fine[k],
            FV16[k],
            100.0 * (fine[k] / FV16[k] - 1.0)
        );
    }
    let mut largest_difference = [0.0; 2];
    for (case, (label, kind)) in [
        (
            "triangles",
            &(|_| Some(false)) as &dyn Fn(usize) -> Option<bool>,
        ),
        ("mixed", &|k| (k == 1 || k == 2).then_some(false)),
    ]
    .into_iter()
    .enumerate()
    {
        let b = fv16_full(12, kind);
        let (_, text) = export(&b, 6);
        let dat = common::ccx::run(&text);
        let ccx = common::ccx::frequencies(&dat);
        let ours = elastic_hz(&b, 6);
        for k in 0..6 {
            eprintln!(
                "{label} 12x12: mode {}: ccx {:.5} flapmodal {:.5} ({:+.3} %), converged {:.4} (ccx {:+.3} %)",
                k + 1,
                ccx[k],
                ours[k],
                100.0 * (ccx[k] / ours[k] - 1.0),
                FV16[k],
                100.0 * (ccx[k] / FV16[k] - 1.0)
            );
            let d = (ccx[k] - ours[k]) / ours[k];
            // ccx's one-layer C3D15 / C3D20R expansion converges from above (as its S4 does,
            // tests/export_calculix.rs): never more than round-off below flapmodal.
            assert!(d > -0.005, "{label} mode {}: {d}", k + 1);
            largest_difference[case] = f64::max(largest_difference[case], d.abs());
            if case == 0 {
                // ccx's error shrinks from 12 × 12 to 24 × 24 cells, and there it is within
                // 1 % of the converged row: the two codes share the limit.
                assert!(rel(fine[k], FV16[k]) < rel(ccx[k], FV16[k]));
                assert!(rel(fine[k], FV16[k]) < 0.01, "mode {}", k + 1);
            }
        }
    }
    // The S6/S8R interface adds no difference of its own: the mixed deck differs from
    // flapmodal no more than the pure triangle deck does.
    assert!(
        largest_difference[1] <= largest_difference[0],
        "{largest_difference:?}"
    );
}
