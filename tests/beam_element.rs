//! Tests of the 3-D Timoshenko frame element: identities of the element matrices first, then
//! natural frequencies of assembled straight beams against closed forms and a published
//! benchmark, then convergence under mesh refinement.
//!
//! The frequency harness is local to this file (dense nalgebra, a straight chain of elements,
//! clamped DOFs removed) so the element is tested independently of the crate's assembly and
//! solvers. The generalized problem `K φ = ω² M φ` is reduced with the Cholesky factor of
//! `K + s M` (faer-notes: reducing with the factor of M loses accuracy), `s > 0` only for free
//! structures.

use approx::assert_relative_eq;
use flapmodal::element::beam::{beam_local_frame, BeamElement};
use flapmodal::element::section::BeamSection;
use flapmodal::element::{ElementError, Mat12};
use flapmodal::material::Isotropic;
use nalgebra::{DMatrix, DVector, Matrix3, SymmetricEigen, Unit, Vector3};
use std::f64::consts::PI;

// ---------------------------------------------------------------------------------------------
// Fixtures
// ---------------------------------------------------------------------------------------------

/// Steel of the references.md cantilever example (E 210 GPa, ρ 7850 kg/m³); ν = 0.3 is not
/// given there and only enters the (small) shear correction.
fn steel() -> Isotropic {
    Isotropic::new(210e9, 0.3, 7850.0)
}

/// Code_Aster SDLL01 material (references.md): E = 2e11 Pa, ν = 0.3, ρ = 7800 kg/m³.
fn sdll01_steel() -> Isotropic {
    Isotropic::new(2e11, 0.3, 7800.0)
}

/// A deterministic rotation (axis-angle), to place elements in arbitrary directions.
fn rotation(axis: [f64; 3], angle: f64) -> Matrix3<f64> {
    let axis = Unit::new_normalize(Vector3::from(axis));
    *nalgebra::Rotation3::from_axis_angle(&axis, angle).matrix()
}

fn block_diagonal(q: &Matrix3<f64>) -> Mat12 {
    let mut b = Mat12::zeros();
    for i in 0..4 {
        b.fixed_view_mut::<3, 3>(3 * i, 3 * i).copy_from(q);
    }
    b
}

fn max_abs(m: &Mat12) -> f64 {
    m.iter().fold(0.0_f64, |a, &x| a.max(x.abs()))
}

/// Rigid-body motion of the element's nodes: translation `v` plus rotation `w` (small angles)
/// about the point `centre`.
fn rigid_motion(
    e: &BeamElement,
    v: Vector3<f64>,
    w: Vector3<f64>,
    centre: Vector3<f64>,
) -> DVector<f64> {
    let mut u = DVector::zeros(12);
    for (node, x) in [e.x1, e.x2].iter().enumerate() {
        let t = v + w.cross(&(x - centre));
        u.rows_mut(6 * node, 3).copy_from(&t);
        u.rows_mut(6 * node + 3, 3).copy_from(&w);
    }
    u
}

fn to_dmatrix(m: &Mat12) -> DMatrix<f64> {
    DMatrix::from_iterator(12, 12, m.iter().copied())
}

// ---------------------------------------------------------------------------------------------
// Element identities
// ---------------------------------------------------------------------------------------------

/// A few elements in arbitrary directions: slender and deep (Φ ≫ 1), rectangle and tube.
fn sample_sections() -> Vec<BeamSection> {
    vec![
        BeamSection::rectangle(0.02, 0.01, 0.3).unwrap(),
        BeamSection::rectangle(0.2, 0.1, 0.3).unwrap(),
        BeamSection::tube(0.012, 0.010, 0.3).unwrap(),
        BeamSection::general(3e-4, 2e-8, 5e-8, 1e-8, None).unwrap(),
    ]
}

fn sample_geometry() -> Vec<(Vector3<f64>, Vector3<f64>, Vector3<f64>)> {
    vec![
        (Vector3::zeros(), Vector3::new(1.0, 0.0, 0.0), Vector3::z()),
        (
            Vector3::new(0.3, -0.2, 0.7),
            Vector3::new(0.45, 0.1, 0.52),
            Vector3::new(0.2, 1.0, -0.4),
        ),
        (
            Vector3::new(-1.0, 2.0, 0.5),
            Vector3::new(-1.0, 2.0, 0.58),
            Vector3::new(1.0, 1.0, 0.3),
        ),
    ]
}

/// Runs `f` on a steel element of every sample section and geometry.
fn each_sample_element(f: impl Fn(&BeamElement)) {
    let mat = steel();
    for s in sample_sections() {
        for (x1, x2, v) in sample_geometry() {
            f(&BeamElement {
                x1,
                x2,
                orientation: v,
                section: &s,
                material: &mat,
            });
        }
    }
}

#[test]
fn stiffness_and_mass_are_symmetric() {
    each_sample_element(|e| {
        for m in [e.stiffness().unwrap(), e.consistent_mass().unwrap()] {
            assert!(max_abs(&(m - m.transpose())) <= 1e-14 * max_abs(&m));
        }
    });
}

/// K annihilates the six rigid-body motions and has exactly six zero eigenvalues: a free
/// element stores no energy in rigid motion, and every deformation mode has stiffness.
#[test]
fn stiffness_has_exactly_six_rigid_body_modes() {
    let mat = steel();
    for s in sample_sections() {
        for (x1, x2, v) in sample_geometry() {
            let e = BeamElement {
                x1,
                x2,
                orientation: v,
                section: &s,
                material: &mat,
            };
            let k = to_dmatrix(&e.stiffness().unwrap());
            let scale = k.norm();
            let centre = Vector3::new(0.1, -0.3, 0.2);
            for i in 0..6 {
                let mut v6 = [0.0; 6];
                v6[i] = 1.0;
                let u = rigid_motion(
                    &e,
                    Vector3::new(v6[0], v6[1], v6[2]),
                    Vector3::new(v6[3], v6[4], v6[5]),
                    centre,
                );
                assert!(
                    (&k * &u).norm() <= 1e-12 * scale * u.norm(),
                    "rigid mode {i}"
                );
            }
            let eig = SymmetricEigen::new(k).eigenvalues;
            let largest = eig.amax();
            let zeros = eig.iter().filter(|l| l.abs() < 1e-10 * largest).count();
            assert_eq!(zeros, 6, "eigenvalues {eig:?}");
            assert!(eig.min() > -1e-10 * largest);
        }
    }
}

/// M is positive definite, and for a rigid motion (translation v, rotation ω about the
/// midpoint) the kinetic-energy form is exact:
/// uᵀMu = ρ A L |v|² + ρ L [A L²/12 (ω_y² + ω_z²) + I_p ω_x² + I_y ω_y² + I_z ω_z²]
/// (ω in local axes; ∫ ρ A |v + ω × s e_x|² ds plus the sections' rotary inertia). Both the
/// Euler–Bernoulli and the Timoshenko interpolations contain rigid motion exactly.
#[test]
fn mass_is_positive_definite_and_exact_for_rigid_motion() {
    let mat = steel();
    let rho = mat.density;
    for s in sample_sections() {
        for (x1, x2, orientation) in sample_geometry() {
            let e = BeamElement {
                x1,
                x2,
                orientation,
                section: &s,
                material: &mat,
            };
            let m = to_dmatrix(&e.consistent_mass().unwrap());
            let eig = SymmetricEigen::new(m.clone()).eigenvalues;
            assert!(eig.min() > 0.0, "eigenvalues {eig:?}");
            assert!(m.clone().cholesky().is_some());
            let l = e.length();
            let r = beam_local_frame(&x1, &x2, &orientation).unwrap();
            // Pure translation: the element's mass ρ A L.
            let v = Vector3::new(0.3, -0.8, 0.5);
            let u = rigid_motion(&e, v, Vector3::zeros(), x1);
            assert_relative_eq!(
                u.dot(&(&m * &u)),
                rho * s.area * l * v.norm_squared(),
                max_relative = 1e-12
            );
            // Translation plus rotation about the midpoint.
            let w = Vector3::new(0.7, 0.2, -0.4);
            let wl = r * w;
            let centre = (x1 + x2) / 2.0;
            let u = rigid_motion(&e, v, w, centre);
            let expected = rho * s.area * l * v.norm_squared()
                + rho
                    * l
                    * (s.area * l * l / 12.0 * (wl.y * wl.y + wl.z * wl.z)
                        + s.polar_moment * wl.x * wl.x
                        + s.iy * wl.y * wl.y
                        + s.iz * wl.z * wl.z);
            assert_relative_eq!(u.dot(&(&m * &u)), expected, max_relative = 1e-12);
        }
    }
}

/// Rotating the whole element (nodes and orientation) by Q gives K' = Q̂ K Q̂ᵀ with
/// Q̂ = diag(Q, Q, Q, Q); global matrices are Tᵀ K_local T, with the same eigenvalues.
#[test]
fn matrices_transform_with_rigid_rotation() {
    let mat = steel();
    let s = BeamSection::rectangle(0.02, 0.01, 0.3).unwrap();
    let x1 = Vector3::new(0.1, 0.2, 0.3);
    let x2 = Vector3::new(0.6, -0.1, 0.4);
    let v = Vector3::new(0.0, 0.3, 1.0);
    let e = BeamElement {
        x1,
        x2,
        orientation: v,
        section: &s,
        material: &mat,
    };
    let q = rotation([1.0, -2.0, 0.7], 1.234);
    let er = BeamElement {
        x1: q * x1,
        x2: q * x2,
        orientation: q * v,
        section: &s,
        material: &mat,
    };
    let qb = block_diagonal(&q);
    let t = e.transformation().unwrap();
    for (a, b, local) in [
        (
            e.stiffness().unwrap(),
            er.stiffness().unwrap(),
            e.local_stiffness().unwrap(),
        ),
        (
            e.consistent_mass().unwrap(),
            er.consistent_mass().unwrap(),
            e.local_consistent_mass().unwrap(),
        ),
    ] {
        let scale = max_abs(&a);
        assert!(max_abs(&(qb * a * qb.transpose() - b)) <= 1e-12 * scale);
        assert!(max_abs(&(t.transpose() * local * t - a)) <= 1e-12 * scale);
        // T is orthogonal, so the spectrum is frame-independent.
        let mut ea: Vec<f64> = SymmetricEigen::new(to_dmatrix(&b))
            .eigenvalues
            .iter()
            .copied()
            .collect();
        let mut el: Vec<f64> = SymmetricEigen::new(to_dmatrix(&local))
            .eigenvalues
            .iter()
            .copied()
            .collect();
        ea.sort_by(f64::total_cmp);
        el.sort_by(f64::total_cmp);
        for (x, y) in ea.iter().zip(&el) {
            assert!((x - y).abs() <= 1e-11 * scale);
        }
    }
    assert!(max_abs(&(t * t.transpose() - Mat12::identity())) < 1e-14);
}

/// The local frame follows the documented convention: x along the beam, z the orientation's
/// perpendicular part, y = z × x; the tolerance for "parallel" is relative (~1e-6 rad).
#[test]
fn local_frame_convention_and_errors() {
    let x1 = Vector3::new(1.0, 1.0, 1.0);
    let x2 = Vector3::new(1.0, 3.0, 1.0);
    let r = beam_local_frame(&x1, &x2, &Vector3::new(0.0, 5.0, 2.0)).unwrap();
    assert_relative_eq!(
        r,
        Matrix3::new(0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 1.0),
        epsilon = 1e-15
    );
    assert_relative_eq!(r.determinant(), 1.0, epsilon = 1e-14);
    // 1e-5 rad off the axis is accepted, 1e-7 rad is not, whatever the magnitudes.
    assert!(beam_local_frame(&x1, &x2, &Vector3::new(1e-5, 1.0, 0.0)).is_ok());
    let near = Vector3::new(1e-7, 1.0, 0.0) * 1e6;
    assert!(matches!(
        beam_local_frame(&x1, &x2, &near),
        Err(ElementError::BadOrientation { .. })
    ));
    assert!(matches!(
        beam_local_frame(&x1, &x2, &Vector3::zeros()),
        Err(ElementError::BadOrientation { .. })
    ));
    assert!(matches!(
        beam_local_frame(&x1, &x1, &Vector3::z()),
        Err(ElementError::Degenerate(_))
    ));
    let nan = Vector3::new(f64::NAN, 0.0, 0.0);
    assert!(beam_local_frame(&x1, &nan, &Vector3::z()).is_err());
    assert!(beam_local_frame(&x1, &x2, &nan).is_err());
}

#[test]
fn bad_properties_are_errors_not_panics() {
    let s = BeamSection::rectangle(0.02, 0.01, 0.3).unwrap();
    let good = steel();
    let x2 = Vector3::new(1.0, 0.0, 0.0);
    let element = |section: &BeamSection, material: &Isotropic| -> Result<Mat12, ElementError> {
        let e = BeamElement {
            x1: Vector3::zeros(),
            x2,
            orientation: Vector3::z(),
            section,
            material,
        };
        e.stiffness().and_then(|_| e.consistent_mass())
    };
    assert!(element(&s, &good).is_ok());
    for bad in [
        Isotropic::new(0.0, 0.3, 7850.0),
        Isotropic::new(f64::NAN, 0.3, 7850.0),
        Isotropic::new(210e9, -1.0, 7850.0),
        Isotropic::new(210e9, 0.3, -1.0),
    ] {
        assert!(
            matches!(element(&s, &bad), Err(ElementError::NonPositive { .. })),
            "{bad:?}"
        );
    }
    for bad in [
        BeamSection { area: 0.0, ..s },
        BeamSection { iy: -1.0, ..s },
        BeamSection {
            torsion_constant: f64::INFINITY,
            ..s
        },
        BeamSection {
            shear_factor_z: Some(0.0),
            ..s
        },
    ] {
        assert!(matches!(
            element(&bad, &good),
            Err(ElementError::NonPositive { .. })
        ));
    }
}

/// Static check of the shear parameter: a one-element cantilever under a tip force P has the
/// exact Timoshenko deflection δ = P L³/(3 E I) + P L/(k G A) and rotation P L²/(2 E I)
/// (Timoshenko & Gere, *Mechanics of Materials*; the element's interpolation is exact in
/// statics), axial P L/(E A) and twist T L/(G J). Deep section: shear is ~30 % of δ.
#[test]
fn one_element_cantilever_is_exact_in_statics() {
    let mat = sdll01_steel();
    let s = BeamSection::rectangle(0.2, 0.1, 0.3).unwrap();
    let l = 0.5;
    let r = rotation([0.3, 0.4, -1.0], 0.8);
    let e = BeamElement {
        x1: Vector3::zeros(),
        x2: r * Vector3::new(l, 0.0, 0.0),
        orientation: r * Vector3::z(),
        section: &s,
        material: &mat,
    };
    let k = e.local_stiffness().unwrap();
    let k_free = k.fixed_view::<6, 6>(6, 6).into_owned();
    let lu = k_free.lu();
    let (ee, g) = (mat.youngs_modulus, mat.shear_modulus());
    let p = 1000.0;
    let solve = |dof: usize| {
        let mut f = nalgebra::Vector6::zeros();
        f[dof] = p;
        lu.solve(&f).unwrap()
    };
    let k_y = s.shear_factor_y.unwrap();
    let k_z = s.shear_factor_z.unwrap();
    let a = s.area;
    // Local DOFs of node 2: [ux, uy, uz, rx, ry, rz].
    let u = solve(1);
    assert_relative_eq!(
        u[1],
        p * l.powi(3) / (3.0 * ee * s.iz) + p * l / (k_y * g * a),
        max_relative = 1e-10
    );
    assert_relative_eq!(u[5], p * l * l / (2.0 * ee * s.iz), max_relative = 1e-10);
    let u = solve(2);
    assert_relative_eq!(
        u[2],
        p * l.powi(3) / (3.0 * ee * s.iy) + p * l / (k_z * g * a),
        max_relative = 1e-10
    );
    assert_relative_eq!(u[4], -p * l * l / (2.0 * ee * s.iy), max_relative = 1e-10);
    assert_relative_eq!(solve(0)[0], p * l / (ee * a), max_relative = 1e-12);
    assert_relative_eq!(
        solve(3)[3],
        p * l / (g * s.torsion_constant),
        max_relative = 1e-12
    );
    let (phi_y, phi_z) = e.shear_parameters();
    assert_relative_eq!(
        phi_z,
        12.0 * ee * s.iy / (k_z * g * a * l * l),
        max_relative = 1e-14
    );
    assert_relative_eq!(
        phi_y,
        12.0 * ee * s.iz / (k_y * g * a * l * l),
        max_relative = 1e-14
    );
}

/// Without shear factors the element is the textbook Euler–Bernoulli frame element with
/// rotary inertia (Przemieniecki 1968; e.g. McGuire, Gallagher & Ziemian, *Matrix Structural
/// Analysis*, eq. 4.34 for K; consistent mass ρAL/420 [156, 22L, 54, −13L; …] plus rotary
/// ρI/(30L) [36, 3L, −36, 3L; …]).
#[test]
fn euler_bernoulli_limit_is_the_textbook_element() {
    let mat = steel();
    let s = BeamSection::general(3e-4, 2e-8, 5e-8, 1e-8, None).unwrap();
    let l = 0.4;
    let e = BeamElement {
        x1: Vector3::zeros(),
        x2: Vector3::new(l, 0.0, 0.0),
        orientation: Vector3::z(),
        section: &s,
        material: &mat,
    };
    assert_eq!(e.shear_parameters(), (0.0, 0.0));
    let k = e.local_stiffness().unwrap();
    let m = e.local_consistent_mass().unwrap();
    let (ee, rho, a) = (mat.youngs_modulus, mat.density, s.area);
    let eiz = ee * s.iz;
    let eiy = ee * s.iy;
    let checks_k = [
        ((0, 0), ee * a / l),
        ((3, 9), -mat.shear_modulus() * s.torsion_constant / l),
        ((1, 1), 12.0 * eiz / l.powi(3)),
        ((1, 5), 6.0 * eiz / (l * l)),
        ((5, 11), 2.0 * eiz / l),
        ((2, 2), 12.0 * eiy / l.powi(3)),
        ((2, 4), -6.0 * eiy / (l * l)),
        ((4, 8), 6.0 * eiy / (l * l)),
        ((4, 10), 2.0 * eiy / l),
        ((10, 10), 4.0 * eiy / l),
    ];
    for ((i, j), v) in checks_k {
        assert_relative_eq!(k[(i, j)], v, max_relative = 1e-13);
    }
    let t = rho * a * l / 420.0;
    let rz = rho * s.iz / (30.0 * l);
    let ry = rho * s.iy / (30.0 * l);
    let checks_m = [
        ((0, 6), rho * a * l / 6.0),
        ((3, 3), rho * s.polar_moment * l / 3.0),
        ((1, 1), 156.0 * t + 36.0 * rz),
        ((1, 5), 22.0 * l * t + 3.0 * l * rz),
        ((1, 11), -13.0 * l * t + 3.0 * l * rz),
        ((5, 11), -3.0 * l * l * t - l * l * rz),
        ((2, 4), -22.0 * l * t - 3.0 * l * ry),
        ((2, 8), 54.0 * t - 36.0 * ry),
        ((4, 8), -13.0 * l * t + 3.0 * l * ry),
        ((10, 10), 4.0 * l * l * t + 4.0 * l * l * ry),
    ];
    for ((i, j), v) in checks_m {
        assert_relative_eq!(m[(i, j)], v, max_relative = 1e-13);
    }
    // A very large shear factor approaches the same matrices continuously.
    let stiff_shear = BeamSection {
        shear_factor_y: Some(1e9),
        shear_factor_z: Some(1e9),
        ..s
    };
    let e2 = BeamElement {
        section: &stiff_shear,
        ..e
    };
    assert!(max_abs(&(e2.local_stiffness().unwrap() - k)) < 1e-7 * max_abs(&k));
    assert!(max_abs(&(e2.local_consistent_mass().unwrap() - m)) < 1e-7 * max_abs(&m));
}

/// Independent derivation of one bending plane: the element's interpolation is the static
/// solution of the Timoshenko equations without load (Friedman & Kosmatka, Comput. Struct. 47,
/// 1993): (E I θ′)′ + k G A (v′ − θ) = 0 and (k G A (v′ − θ))′ = 0 give
/// θ = d₁ + 2d₂x + 3d₃x², v = d₀ + (d₁ − 6 g d₃)x + d₂x² + d₃x³ with g = E I/(k G A).
/// Mapping (d₀…d₃) to the nodal values and integrating K = ∫ E I κᵢκⱼ + k G A γᵢγⱼ and
/// M = ∫ ρ A vᵢvⱼ + ρ I θᵢθⱼ by 5-point Gauss quadrature (exact for these polynomials) must
/// give the element's plane blocks, for slender to very deep elements (Φ from 1e-4 to 300).
fn plane_matrices_by_quadrature(
    ei: f64,
    kga: f64,
    rho_a: f64,
    rho_i: f64,
    l: f64,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let g = ei / kga;
    // Rows: v(0), θ(0), v(L), θ(L); columns: d₀, d₁, d₂, d₃.
    let a = DMatrix::from_row_slice(
        4,
        4,
        &[
            1.0,
            0.0,
            0.0,
            0.0, //
            0.0,
            1.0,
            0.0,
            0.0, //
            1.0,
            l,
            l * l,
            l.powi(3) - 6.0 * g * l, //
            0.0,
            1.0,
            2.0 * l,
            3.0 * l * l,
        ],
    );
    let coefficients = a.try_inverse().unwrap();
    let gauss = [
        (0.0, 0.568_888_888_888_888_9),
        (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
        (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
        (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
        (0.906_179_845_938_664, 0.236_926_885_056_189_1),
    ];
    let mut k = DMatrix::zeros(4, 4);
    let mut m = DMatrix::zeros(4, 4);
    for (xi, w) in gauss {
        let x = l * (xi + 1.0) / 2.0;
        let w = w * l / 2.0;
        let fields = |j: usize| {
            let d = coefficients.column(j);
            let v = d[0] + (d[1] - 6.0 * g * d[3]) * x + d[2] * x * x + d[3] * x.powi(3);
            let theta = d[1] + 2.0 * d[2] * x + 3.0 * d[3] * x * x;
            let curvature = 2.0 * d[2] + 6.0 * d[3] * x;
            let shear = -6.0 * g * d[3];
            (v, theta, curvature, shear)
        };
        for i in 0..4 {
            let (vi, ti, ci, si) = fields(i);
            for j in 0..4 {
                let (vj, tj, cj, sj) = fields(j);
                k[(i, j)] += w * (ei * ci * cj + kga * si * sj);
                m[(i, j)] += w * (rho_a * vi * vj + rho_i * ti * tj);
            }
        }
    }
    (k, m)
}

#[test]
fn bending_blocks_match_the_exact_interpolation_integrated_numerically() {
    let mat = sdll01_steel();
    let s = BeamSection::rectangle(0.1, 0.2, 0.3).unwrap();
    let (ee, g, rho) = (mat.youngs_modulus, mat.shear_modulus(), mat.density);
    for l in [0.02, 0.2, 2.0, 20.0] {
        let e = BeamElement {
            x1: Vector3::zeros(),
            x2: Vector3::new(l, 0.0, 0.0),
            orientation: Vector3::z(),
            section: &s,
            material: &mat,
        };
        let k = e.local_stiffness().unwrap();
        let m = e.local_consistent_mass().unwrap();
        // x–y plane: [uy, rz] with rz = duy/dx; x–z plane: [uz, −ry].
        for (dofs, sign, i, kf) in [
            (
                [1, 5, 7, 11],
                [1.0, 1.0, 1.0, 1.0],
                s.iz,
                s.shear_factor_y.unwrap(),
            ),
            (
                [2, 4, 8, 10],
                [1.0, -1.0, 1.0, -1.0],
                s.iy,
                s.shear_factor_z.unwrap(),
            ),
        ] {
            let (kq, mq) =
                plane_matrices_by_quadrature(ee * i, kf * g * s.area, rho * s.area, rho * i, l);
            for a in 0..4 {
                for b in 0..4 {
                    let f = sign[a] * sign[b];
                    assert_relative_eq!(
                        f * k[(dofs[a], dofs[b])],
                        kq[(a, b)],
                        epsilon = 1e-9 * kq.amax(),
                        max_relative = 1e-9
                    );
                    assert_relative_eq!(
                        f * m[(dofs[a], dofs[b])],
                        mq[(a, b)],
                        epsilon = 1e-9 * mq.amax(),
                        max_relative = 1e-9
                    );
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Frequency harness
// ---------------------------------------------------------------------------------------------

/// A straight beam of `n` equal elements from `start` along `axis` (unit) of length `length`.
struct Line {
    nodes: Vec<Vector3<f64>>,
    orientation: Vector3<f64>,
    frame: Matrix3<f64>,
    length: f64,
}

impl Line {
    fn new(
        start: Vector3<f64>,
        axis: Vector3<f64>,
        orientation: Vector3<f64>,
        length: f64,
        n: usize,
    ) -> Self {
        let axis = axis.normalize();
        let nodes = (0..=n)
            .map(|i| start + axis * (length * i as f64 / n as f64))
            .collect();
        let frame = beam_local_frame(&start, &(start + axis), &orientation).unwrap();
        Self {
            nodes,
            orientation,
            frame,
            length,
        }
    }

    fn along_x(length: f64, n: usize) -> Self {
        Self::new(Vector3::zeros(), Vector3::x(), Vector3::z(), length, n)
    }

    fn dofs(&self) -> usize {
        6 * self.nodes.len()
    }

    fn assemble(
        &self,
        section: &BeamSection,
        material: &Isotropic,
    ) -> (DMatrix<f64>, DMatrix<f64>) {
        let n = self.dofs();
        let mut k = DMatrix::zeros(n, n);
        let mut m = DMatrix::zeros(n, n);
        for (i, pair) in self.nodes.windows(2).enumerate() {
            let e = BeamElement {
                x1: pair[0],
                x2: pair[1],
                orientation: self.orientation,
                section,
                material,
            };
            let ke = e.stiffness().unwrap();
            let me = e.consistent_mass().unwrap();
            let mut kv = k.view_mut((6 * i, 6 * i), (12, 12));
            kv += ke;
            let mut mv = m.view_mut((6 * i, 6 * i), (12, 12));
            mv += me;
        }
        (k, m)
    }

    /// DOF index of `component` (0..6 = ux, uy, uz, rx, ry, rz) at `node`.
    fn dof(node: usize, component: usize) -> usize {
        6 * node + component
    }

    fn last(&self) -> usize {
        self.nodes.len() - 1
    }
}

/// Vibration family of a mode of a straight beam, from its local components.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Family {
    Axial,
    Torsion,
    /// Bending in the local x–y plane (uy, rz; stiffness E I_z).
    BendingXy,
    /// Bending in the local x–z plane (uz, ry; stiffness E I_y).
    BendingXz,
}

struct Mode {
    frequency_hz: f64,
    family: Family,
    /// Share of the mode in its family (1 for a pure mode; rigid modes may mix).
    purity: f64,
}

/// Natural frequencies (Hz, ascending) and families of `K φ = ω² M φ` with `fixed` DOFs
/// removed; `shift` s > 0 for structures with rigid-body modes (factor K + s M).
fn modes(
    line: &Line,
    k: &DMatrix<f64>,
    m: &DMatrix<f64>,
    fixed: &[usize],
    shift: f64,
) -> Vec<Mode> {
    let free: Vec<usize> = (0..line.dofs()).filter(|d| !fixed.contains(d)).collect();
    let kf = k.select_rows(&free).select_columns(&free);
    let mf = m.select_rows(&free).select_columns(&free);
    let a = &kf + &mf * shift;
    let l = a.cholesky().expect("K + sM positive definite").l();
    // C = L⁻¹ M L⁻ᵀ; its eigenvalues μ = 1/(ω² + s).
    let x = l.solve_lower_triangular(&mf).unwrap();
    let c = l.solve_lower_triangular(&x.transpose()).unwrap();
    let c = (&c + c.transpose()) * 0.5;
    let eig = SymmetricEigen::new(c);
    let vectors = l
        .transpose()
        .solve_upper_triangular(&eig.eigenvectors)
        .unwrap();
    let mut out: Vec<Mode> = (0..free.len())
        .map(|j| {
            let omega2 = 1.0 / eig.eigenvalues[j] - shift;
            let mut phi = DVector::zeros(line.dofs());
            for (r, &d) in free.iter().enumerate() {
                phi[d] = vectors[(r, j)];
            }
            let (family, purity) = classify(line, &phi);
            Mode {
                frequency_hz: omega2.signum() * omega2.abs().sqrt() / (2.0 * PI),
                family,
                purity,
            }
        })
        .collect();
    out.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    out
}

/// Family with the largest share of the mode's squared local amplitudes (rotations scaled by
/// the beam length); in a straight beam the families decouple, so the share must be ~1.
fn classify(line: &Line, phi: &DVector<f64>) -> (Family, f64) {
    let mut share = [0.0; 4];
    for node in 0..line.nodes.len() {
        let t = line.frame * phi.fixed_rows::<3>(6 * node);
        let r = line.frame * phi.fixed_rows::<3>(6 * node + 3) * line.length;
        share[0] += t.x * t.x;
        share[1] += r.x * r.x;
        share[2] += t.y * t.y + r.z * r.z;
        share[3] += t.z * t.z + r.y * r.y;
    }
    let total: f64 = share.iter().sum();
    let (best, &value) = share
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .unwrap();
    let families = [
        Family::Axial,
        Family::Torsion,
        Family::BendingXy,
        Family::BendingXz,
    ];
    (families[best], value / total)
}

/// Frequencies (Hz) of the modes of one family. In a straight beam the families decouple, so
/// each mode lies in one family up to round-off; two families can mix only where their
/// frequencies (nearly) coincide, which the purity bound tolerates without misassigning.
fn family(modes: &[Mode], f: Family) -> Vec<f64> {
    modes
        .iter()
        .filter(|m| m.family == f)
        .map(|m| {
            assert!(
                m.purity > 0.9,
                "mixed mode at {} Hz: purity {}",
                m.frequency_hz,
                m.purity
            );
            m.frequency_hz
        })
        .collect()
}

/// Clamp all six DOFs of node 0.
fn clamped_root() -> Vec<usize> {
    (0..6).collect()
}

/// Euler–Bernoulli f = (βL)²/(2π L²) √(E I/(ρ A)) (references.md, Blevins Table 8-1).
fn euler_bernoulli_hz(beta_l: f64, length: f64, material: &Isotropic, i: f64, area: f64) -> f64 {
    beta_l * beta_l / (2.0 * PI * length * length)
        * (material.youngs_modulus * i / (material.density * area)).sqrt()
}

fn relative_error(value: f64, reference: f64) -> f64 {
    (value - reference).abs() / reference
}

/// Clamped–free roots of cos βL cosh βL = −1 (references.md, Blevins Table 8-1).
const CANTILEVER_BETA_L: [f64; 3] = [1.875_104_07, 4.694_091_13, 7.854_757_44];
/// Free–free (= clamped–clamped) roots of cos βL cosh βL = 1 (references.md).
const FREE_FREE_BETA_L: [f64; 2] = [4.730_040_74, 7.853_204_62];

// ---------------------------------------------------------------------------------------------
// Frequencies against closed forms and benchmarks
// ---------------------------------------------------------------------------------------------

/// references.md example: steel cantilever 1 m, 20 mm (local y) × 10 mm (local z), 20
/// elements: 8.3552 (weak, x–z plane), 16.7103 (strong), 52.3609 Hz. Shear and rotary inertia
/// lower these by about ½(βr)²(1 + E/(kG)) ≤ 0.04 % (r² = I/A), so the Timoshenko element
/// must match within 0.1 %.
#[test]
fn cantilever_reference_example_first_three_modes() {
    let mat = steel();
    let s = BeamSection::rectangle(0.02, 0.01, 0.3).unwrap();
    let line = Line::along_x(1.0, 20);
    let (k, m) = line.assemble(&s, &mat);
    let all = modes(&line, &k, &m, &clamped_root(), 0.0);
    let reference = [8.3552, 16.7103, 52.3609];
    let families = [Family::BendingXz, Family::BendingXy, Family::BendingXz];
    for ((mode, r), f) in all.iter().zip(reference).zip(families) {
        let err = relative_error(mode.frequency_hz, r);
        println!(
            "example: {:.4} Hz vs {r} Hz, error {:.4} %",
            mode.frequency_hz,
            100.0 * err
        );
        assert!(err < 1e-3);
        assert_eq!(mode.family, f);
    }
    // Modes 4 and 5 (104.7219 strong, 146.6121 weak Hz in references.md) are Euler–Bernoulli
    // values; there the Timoshenko corrections ½(βr)²(1 + E/(kG)) reach 0.15 % and 0.10 %, so
    // only a looser band and the direction of the shift (downwards) are checked.
    for (mode, r) in all[3..5].iter().zip([104.7219, 146.6121]) {
        println!("example: {:.4} Hz vs E-B {r} Hz", mode.frequency_hz);
        assert!(mode.frequency_hz < r && relative_error(mode.frequency_hz, r) < 3e-3);
    }
}

/// Slender cantilever (1 m, 5 mm × 2.5 mm, slenderness L/r ≈ 690–1390): modes 1–3 in both
/// bending planes within 0.1 % of Euler–Bernoulli with 20 elements.
#[test]
fn cantilever_slender_both_planes_three_modes() {
    let mat = steel();
    let s = BeamSection::rectangle(0.005, 0.0025, 0.3).unwrap();
    let line = Line::along_x(1.0, 20);
    let (k, m) = line.assemble(&s, &mat);
    let all = modes(&line, &k, &m, &clamped_root(), 0.0);
    for (plane, i) in [(Family::BendingXy, s.iz), (Family::BendingXz, s.iy)] {
        let fe = family(&all, plane);
        for (n, beta_l) in CANTILEVER_BETA_L.iter().enumerate() {
            let exact = euler_bernoulli_hz(*beta_l, 1.0, &mat, i, s.area);
            let err = relative_error(fe[n], exact);
            println!(
                "{plane:?} mode {}: {:.5} vs {:.5} Hz, error {:.5} %",
                n + 1,
                fe[n],
                exact,
                100.0 * err
            );
            assert!(err < 1e-3);
        }
    }
}

/// Fixed–free axial f_n = (2n−1)/(4L) √(E/ρ) and torsion with √(G J/(ρ I_p)), using the
/// rectangle's Saint-Venant J (references.md). Linear interpolation with consistent mass
/// overestimates by ≈ (k h)²/24 (k = (2n−1)π/(2L)): 0.026 % for mode 1 and 0.23 % for mode 2
/// at 20 elements, so mode 1 is held to 0.1 % and mode 2 to 0.3 %.
#[test]
fn cantilever_axial_and_torsion() {
    let mat = steel();
    let s = BeamSection::rectangle(0.02, 0.01, 0.3).unwrap();
    let l = 1.0;
    let line = Line::along_x(l, 20);
    let (k, m) = line.assemble(&s, &mat);
    let all = modes(&line, &k, &m, &clamped_root(), 0.0);
    let axial_speed = (mat.youngs_modulus / mat.density).sqrt();
    let torsion_speed =
        (mat.shear_modulus() * s.torsion_constant / (mat.density * s.polar_moment)).sqrt();
    for (fam, speed) in [
        (Family::Axial, axial_speed),
        (Family::Torsion, torsion_speed),
    ] {
        let fe = family(&all, fam);
        for (n, tol) in [(1, 1e-3), (2, 3e-3)] {
            let exact = (2 * n - 1) as f64 / (4.0 * l) * speed;
            let err = relative_error(fe[n - 1], exact);
            println!(
                "{fam:?} mode {n}: {:.3} vs {:.3} Hz, error {:.4} %",
                fe[n - 1],
                exact,
                100.0 * err
            );
            assert!(err < tol);
        }
    }
}

/// The same cantilever along a skew direction (nodes and orientation rotated rigidly) has the
/// same spectrum and the same mode families.
#[test]
fn skew_cantilever_has_the_same_frequencies() {
    let mat = steel();
    let s = BeamSection::rectangle(0.02, 0.01, 0.3).unwrap();
    let aligned = Line::along_x(1.0, 20);
    let q = rotation([1.0, 2.0, 3.0], 0.9);
    let skew = Line::new(
        Vector3::new(0.3, -0.1, 0.2),
        q * Vector3::x(),
        q * Vector3::z(),
        1.0,
        20,
    );
    let (k0, m0) = aligned.assemble(&s, &mat);
    let (k1, m1) = skew.assemble(&s, &mat);
    let a = modes(&aligned, &k0, &m0, &clamped_root(), 0.0);
    let b = modes(&skew, &k1, &m1, &clamped_root(), 0.0);
    for (x, y) in a.iter().zip(&b).take(30) {
        assert!(relative_error(y.frequency_hz, x.frequency_hz) < 1e-9);
        assert_eq!(x.family, y.family);
    }
    // A different orientation vector with the same perpendicular part gives the same frame.
    let skew2 = Line::new(
        skew.nodes[0],
        q * Vector3::x(),
        q * Vector3::new(3.0, 0.0, 1.0),
        1.0,
        20,
    );
    assert_relative_eq!(skew2.frame, skew.frame, epsilon = 1e-14);
}

/// Free–free slender beam: six rigid-body modes (|ω²| tiny against the first elastic one), then
/// βL = 4.73004074, 7.85320462 in both planes within 0.1 % (references.md).
#[test]
fn free_free_has_six_rigid_modes_then_bending() {
    let mat = steel();
    let s = BeamSection::rectangle(0.005, 0.0025, 0.3).unwrap();
    let q = rotation([-0.4, 1.0, 0.25], 2.1);
    let line = Line::new(
        Vector3::new(1.0, 0.5, -0.2),
        q * Vector3::x(),
        q * Vector3::y(),
        1.0,
        20,
    );
    let (k, m) = line.assemble(&s, &mat);
    // Shift ≈ (2π·10 Hz)², of the order of the first elastic eigenvalue.
    let all = modes(&line, &k, &m, &[], 4000.0);
    let first_elastic = all[6].frequency_hz;
    for mode in &all[..6] {
        assert!(
            mode.frequency_hz.abs() < 1e-4 * first_elastic,
            "{}",
            mode.frequency_hz
        );
    }
    let elastic = &all[6..];
    for (plane, i) in [(Family::BendingXy, s.iz), (Family::BendingXz, s.iy)] {
        let fe = family(elastic, plane);
        for (n, beta_l) in FREE_FREE_BETA_L.iter().enumerate() {
            let exact = euler_bernoulli_hz(*beta_l, 1.0, &mat, i, s.area);
            let err = relative_error(fe[n], exact);
            println!(
                "free-free {plane:?} {}: {:.5} vs {:.5} Hz, error {:.5} %",
                n + 1,
                fe[n],
                exact,
                100.0 * err
            );
            assert!(err < 1e-3);
        }
    }
}

/// Simply supported in 3-D: uy, uz fixed at both ends, ux and rx fixed at node 0 (removes
/// the six rigid motions; ry, rz free at both ends).
fn simply_supported(line: &Line) -> Vec<usize> {
    let n = line.last();
    vec![
        Line::dof(0, 0),
        Line::dof(0, 1),
        Line::dof(0, 2),
        Line::dof(0, 3),
        Line::dof(n, 1),
        Line::dof(n, 2),
    ]
}

/// Timoshenko simply-supported closed form (references.md, Code_Aster V2.04.302):
/// Ω = [(g+j)λ² + 1 − √((g−j)²λ⁴ + 2(g+j)λ² + 1)]/(2gj), Ω = ρAL⁴ω²/(EI), j = I/(AL²),
/// g = EI/(k′AGL²), λ = nπ.
fn timoshenko_simply_supported_hz(
    n: usize,
    l: f64,
    mat: &Isotropic,
    i: f64,
    area: f64,
    k: f64,
) -> f64 {
    let lam2 = (n as f64 * PI).powi(2);
    let j = i / (area * l * l);
    let g = mat.youngs_modulus * i / (k * area * mat.shear_modulus() * l * l);
    let omega_bar = ((g + j) * lam2 + 1.0
        - ((g - j).powi(2) * lam2 * lam2 + 2.0 * (g + j) * lam2 + 1.0).sqrt())
        / (2.0 * g * j);
    let omega2 = omega_bar * mat.youngs_modulus * i / (mat.density * area * l.powi(4));
    omega2.sqrt() / (2.0 * PI)
}

/// Code_Aster SDLL01 values (references.md): 431.555, 1498.295, 2870.661, 4377.837 Hz.
/// Note: the closed form above (from Code_Aster V2.04.302, quoted in references.md) evaluated
/// for these data with Cowper's k′ gives 431.882, 1500.367, 2870.796, 4361.249 Hz, i.e.
/// +0.08 %, +0.14 %, +0.005 %, −0.38 % from this table; SDLL01 cites Timoshenko, Young &
/// Weaver (1974) p. 415 instead. The element converges to the closed form (it solves the same
/// equations), so it is held tightly to the closed form and to 0.5 % of the table.
const SDLL01_HZ: [f64; 4] = [431.555, 1498.295, 2870.661, 4377.837];

/// SDLL01 deep beam (L = 1 m, 0.1 m along y × 0.2 m along z, bending in the stiff x–z plane,
/// simply supported as in [`simply_supported`]), 40 equal elements (Φ_z ≈ 196 per element:
/// the deep-beam regime converges as h², see the convergence test; 20 elements leave mode 4
/// 0.88 % above the closed form). An Euler–Bernoulli model (no shear factor) of the same mesh
/// is more than 5 % high in mode 1 and 20 % in mode 2.
#[test]
fn sdll01_deep_simply_supported_beam() {
    let mat = sdll01_steel();
    let s = BeamSection::rectangle(0.1, 0.2, 0.3).unwrap();
    let l = 1.0;
    let line = Line::along_x(l, 40);
    let (k, m) = line.assemble(&s, &mat);
    let all = modes(&line, &k, &m, &simply_supported(&line), 0.0);
    let fe = family(&all, Family::BendingXz);
    for (n, r) in SDLL01_HZ.iter().enumerate() {
        let closed =
            timoshenko_simply_supported_hz(n + 1, l, &mat, s.iy, s.area, s.shear_factor_z.unwrap());
        let err_table = relative_error(fe[n], *r);
        let err_closed = relative_error(fe[n], closed);
        println!(
            "SDLL01 mode {}: {:.3} Hz; table {r} ({:.4} %), closed form {closed:.3} ({:.4} %)",
            n + 1,
            fe[n],
            100.0 * err_table,
            100.0 * err_closed
        );
        assert!(err_table < 5e-3);
        assert!(err_closed < 5e-3);
    }
    // Axial (fixed–free with ux held at one end): 1265.924, 3797.773 Hz (references.md);
    // linear elements: (k h)²/24 ≈ 0.006 % and 0.058 % dispersion at 40 elements.
    let axial = family(&all, Family::Axial);
    println!("SDLL01 axial {:.3}, {:.3} Hz", axial[0], axial[1]);
    assert!(relative_error(axial[0], 1265.924) < 1e-3);
    assert!(relative_error(axial[1], 3797.773) < 1e-3);

    // Without shear deformation the same mesh is a Rayleigh beam (rotary inertia only), with
    // the closed form Ω = λ⁴/(1 + jλ²) (the g → 0 root of the formula above; Han, Benaroya &
    // Wei, J. Sound Vib. 225 (1999)): it is reproduced, and lies far above SDLL01, as does the
    // plain Euler–Bernoulli 459.23, 1836.9 Hz of references.md (+6.4 %, +22.6 %).
    let eb_section = BeamSection {
        shear_factor_y: None,
        shear_factor_z: None,
        ..s
    };
    let (k, m) = line.assemble(&eb_section, &mat);
    let eb = family(
        &modes(&line, &k, &m, &simply_supported(&line), 0.0),
        Family::BendingXz,
    );
    for n in 0..2 {
        let lam2 = ((n + 1) as f64 * PI).powi(2);
        let j = s.iy / (s.area * l * l);
        let omega2 = lam2 * lam2 / (1.0 + j * lam2) * mat.youngs_modulus * s.iy
            / (mat.density * s.area * l.powi(4));
        let rayleigh = omega2.sqrt() / (2.0 * PI);
        let off = relative_error(eb[n], SDLL01_HZ[n]);
        println!(
            "without shear: mode {}: {:.2} Hz, Rayleigh beam {rayleigh:.2} Hz, {:.1} % above SDLL01",
            n + 1,
            eb[n],
            100.0 * off
        );
        assert!(relative_error(eb[n], rayleigh) < 1e-3);
        assert!(off > [0.04, 0.15][n]);
    }
    assert!(
        relative_error(459.23, SDLL01_HZ[0]) > 0.06 && relative_error(1836.9, SDLL01_HZ[1]) > 0.2
    );
}

fn sci(values: &[f64]) -> String {
    values
        .iter()
        .map(|v| format!("{v:.3e}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Observed convergence rate of the frequency error under halving of the element size.
fn rates(errors: &[f64]) -> Vec<f64> {
    errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

/// Convergence under refinement.
/// - Slender cantilever (mode 3, Φ ≈ 1e-5): the element is the Hermite cubic, whose
///   consistent-mass eigenvalue error is O(h^{2(p+1−m)}) = O(h⁴) (p = 3, m = 2; Strang & Fix,
///   *An Analysis of the Finite Element Method*, ch. 6). Reference: Euler–Bernoulli closed form
///   for an Euler–Bernoulli section whose rotary inertia is negligible (I/A = 1e-8 m²: a 3e-7 relative shift in mode 3, 4 % of
///   the finest-mesh error). Meshes 6, 12, 24 (the 3 → 6 step is pre-asymptotic, rate 2.8).
/// - SDLL01 deep beam (modes 1–2 against the Timoshenko closed form, 2 → 32 elements): once
///   the elements are shorter than the shear length √(12 E I/(k G A)) ≈ 0.35 m, Φ ≫ 1 and the
///   interpolation tends to linear deflection and rotation (a locking-free linear Timoshenko
///   element), whose eigenvalue error is O(h²); the observed rate falls from ≈ 2.3 to 2.
#[test]
fn frequency_error_converges_under_refinement() {
    let steel = steel();
    let area = 1e-4;
    let thin = BeamSection::general(area, 1e-12, 4e-12, 1e-12, None).unwrap();
    let exact = euler_bernoulli_hz(CANTILEVER_BETA_L[2], 1.0, &steel, thin.iy, area);
    let errors: Vec<f64> = [6, 12, 24]
        .iter()
        .map(|&n| {
            let line = Line::along_x(1.0, n);
            let (k, m) = line.assemble(&thin, &steel);
            let fe = family(
                &modes(&line, &k, &m, &clamped_root(), 0.0),
                Family::BendingXz,
            );
            relative_error(fe[2], exact)
        })
        .collect();
    let r = rates(&errors);
    println!("cantilever mode 3 errors {} rates {r:.2?}", sci(&errors));
    assert!(errors.windows(2).all(|w| w[1] < w[0]));
    assert!(r.iter().all(|&x| x > 3.8), "rates {r:?}");

    let mat = sdll01_steel();
    let s = BeamSection::rectangle(0.1, 0.2, 0.3).unwrap();
    let meshes = [2, 4, 8, 16, 32];
    for mode in 1..=2 {
        let reference = timoshenko_simply_supported_hz(
            mode,
            1.0,
            &mat,
            s.iy,
            s.area,
            s.shear_factor_z.unwrap(),
        );
        let errors: Vec<f64> = meshes
            .iter()
            .map(|&n| {
                let line = Line::along_x(1.0, n);
                let (k, m) = line.assemble(&s, &mat);
                let fe = family(
                    &modes(&line, &k, &m, &simply_supported(&line), 0.0),
                    Family::BendingXz,
                );
                relative_error(fe[mode - 1], reference)
            })
            .collect();
        let r = rates(&errors);
        println!("SDLL01 mode {mode} errors {} rates {r:.2?}", sci(&errors));
        assert!(errors.windows(2).all(|w| w[1] < w[0]));
        assert!(r.iter().all(|&x| x > 1.9), "rates {r:?}");
    }
}

/// The global matrices are `Tᵀ A T` with `T` the element's transformation: the blockwise
/// congruence the element forms agrees with the dense 12 × 12 products (an independent
/// computation of the same expression) to round-off, on skewed geometries.
#[test]
fn global_matrices_are_the_transformed_local_ones() {
    each_sample_element(|e| {
        let t = e.transformation().unwrap();
        for (global, local) in [
            (e.stiffness().unwrap(), e.local_stiffness().unwrap()),
            (
                e.consistent_mass().unwrap(),
                e.local_consistent_mass().unwrap(),
            ),
        ] {
            let dense = t.transpose() * local * t;
            assert!(max_abs(&(global - dense)) <= 1e-14 * max_abs(&dense));
        }
    });
}
