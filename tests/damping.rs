//! Damping beyond Rayleigh: input, complex modes (full and projected), the modal strain energy
//! estimate, against closed forms (docs/references.md, "Damping beyond Rayleigh") and an
//! independent numpy computation (tests/reference/damping_reference.py, whose printout the numbers below
//! repeat).

mod common;

use std::f64::consts::PI;

use common::*;
use flapmodal::assembly;
use flapmodal::design::Design;
use flapmodal::mesh::Mesh;
use flapmodal::modal::complex::{ComplexMethod, DampingChoice, DampingSource};
use flapmodal::modal::{self, AnalysisOptions, ModalAnalysis, Mode, ModeKind};
use flapmodal::solve::SolverChoice;
use serde_json::{json, Value};

const FILE: &str = "damping.json";

fn options(damping: DampingChoice, method: ComplexMethod) -> AnalysisOptions {
    AnalysisOptions {
        solver: SolverChoice::Dense,
        damping,
        complex_method: method,
        ..Default::default()
    }
}

fn run(v: &Value, opts: &AnalysisOptions) -> ModalAnalysis {
    let text = serde_json::to_string_pretty(v).unwrap();
    let design = Design::from_json_str(&text, FILE).unwrap_or_else(|e| panic!("{e}"));
    modal::analyze_design(&design, FILE, opts).unwrap_or_else(|e| panic!("{e}"))
}

fn oscillating(a: &ModalAnalysis) -> Vec<&Mode> {
    a.result
        .modes
        .iter()
        .filter(|m| m.kind == ModeKind::Elastic || m.kind == ModeKind::Mechanism)
        .collect()
}

fn lambda(m: &Mode) -> (f64, f64) {
    let l = m.complex_eigenvalue.expect("complex mode");
    (l[0], l[1])
}

/// Lumped chain along x: point masses `masses`, a ground spring on the first and springs
/// between neighbours (`stiffness[0]` to ground), only ux free.
fn chain(masses: &[f64], stiffness: &[f64]) -> Value {
    let n = masses.len();
    let points: Vec<[f64; 3]> = (0..n).map(|i| [0.1 * (i + 1) as f64, 0.0, 0.0]).collect();
    let mut springs = vec![json!({"points": [0], "stiffness": stiffness[0],
                                  "translation_axis": [1, 0, 0], "part": "ground spring"})];
    for (i, k) in stiffness.iter().enumerate().take(n).skip(1) {
        springs.push(json!({"points": [i - 1, i], "stiffness": k,
                            "translation_axis": [1, 0, 0], "part": format!("spring {i}")}));
    }
    json!({
        "name": "chain",
        "points": points,
        "point_masses": masses.iter().enumerate().map(|(i, m)| json!({"point": i, "mass": m})).collect::<Vec<_>>(),
        "springs": springs,
        "supports": (0..n).map(|i| json!({"at": {"point": i}, "fixed": ["uy", "uz", "rx", "ry", "rz"]})).collect::<Vec<_>>(),
        "modes": n
    })
}

// ---------------------------------------------------------------------------------------------
// Input
// ---------------------------------------------------------------------------------------------

#[test]
fn a_lumped_chain_is_a_valid_design_with_its_closed_form_frequencies() {
    // m₁ = 1, m₂ = 0.5 kg, k₁ = 1000, k₂ = 2000 N/m: ω² are the roots of
    // m₁m₂ω⁴ − (m₁k₂ + m₂(k₁ + k₂))ω² + k₁k₂ = 0 (the c = 0 quartic of issue 13).
    let a = run(
        &chain(&[1.0, 0.5], &[1000.0, 2000.0]),
        &AnalysisOptions::default(),
    );
    let (p, q): (f64, f64) = (3500.0 / 0.5, 2e6 / 0.5);
    let disc: f64 = (p * p / 4.0 - q).sqrt();
    let expected = [p / 2.0 - disc, p / 2.0 + disc];
    assert_eq!(a.result.dofs, 2);
    for (m, w2) in a.result.modes.iter().zip(expected) {
        assert!(
            (m.eigenvalue - w2).abs() <= 1e-10 * w2,
            "{} vs {w2}",
            m.eigenvalue
        );
        assert!(m.decay_rate.is_none() && m.damping_source.is_none());
    }
}

#[test]
fn the_old_damping_forms_round_trip_unchanged() {
    for d in [
        json!({"rayleigh": {"alpha": 0.5, "beta": 1e-5}}),
        json!({"ratios": [{"frequency_hz": 10.0, "ratio": 0.02}, {"frequency_hz": 100.0, "ratio": 0.03}]}),
    ] {
        let mut v = chain(&[1.0, 0.5], &[1000.0, 2000.0]);
        v["damping"] = d.clone();
        let design = Design::from_json_str(&v.to_string(), FILE).unwrap();
        let back = serde_json::to_value(&design).unwrap();
        assert_eq!(back["damping"], d);
        assert!(back.get("dampers").is_none());
    }
}

fn refused(edit: impl FnOnce(&mut Value), names: &[&str]) {
    let mut v = chain(&[1.0, 0.5], &[1000.0, 2000.0]);
    edit(&mut v);
    let e = Design::from_json_str(&v.to_string(), FILE)
        .and_then(|d| modal::analyze_design(&d, FILE, &AnalysisOptions::default()).map(|_| d))
        .expect_err("refused");
    let message = e.to_string();
    assert!(e.is_input_error(), "{message}");
    for n in names {
        assert!(message.contains(n), "{n:?} missing from: {message}");
    }
}

#[test]
fn bad_damping_input_names_the_key() {
    refused(
        |v| v["damping"] = json!({"parts": [{"part": "ground spring", "loss_factor": 10.0}]}),
        &["damping.parts[0].loss_factor", "[0, 10)"],
    );
    refused(
        |v| v["damping"] = json!({"parts": [{"part": "wing", "loss_factor": 0.1}]}),
        &["damping.parts[0].part", "\"wing\""],
    );
    refused(
        |v| {
            v["damping"] = json!({"rayleigh": {"alpha": 1.0, "beta": 0.0},
                                  "ratios": [{"frequency_hz": 1.0, "ratio": 0.01}, {"frequency_hz": 2.0, "ratio": 0.01}]})
        },
        &["damping", "not both"],
    );
    refused(
        |v| {
            v["dampers"] =
                json!([{"points": [0, 0], "coefficient": 1.0, "translation_axis": [1, 0, 0]}])
        },
        &["dampers[0].points", "differ"],
    );
    refused(
        |v| {
            v["dampers"] =
                json!([{"points": [0], "coefficient": 0.0, "translation_axis": [1, 0, 0]}])
        },
        &["dampers[0].coefficient", "positive"],
    );
    refused(
        |v| {
            v["dampers"] = json!([{"points": [0], "coefficient": 1.0,
                                   "translation_axis": [1, 0, 0], "rotation_axis": [1, 0, 0]}])
        },
        &["dampers[0]", "exactly one"],
    );
    refused(
        |v| {
            v["dampers"] =
                json!([{"points": [0], "coefficient": 1.0, "translation_axis": [0, 0, 0]}])
        },
        &["dampers[0].translation_axis", "non-zero"],
    );
    refused(
        |v| {
            v["dampers"] =
                json!([{"points": [7], "coefficient": 1.0, "translation_axis": [1, 0, 0]}])
        },
        &["dampers[0].points[0]", "out of range"],
    );
}

#[test]
fn proportional_with_non_proportional_sources_is_an_error_naming_them() {
    let mut v = chain(&[1.0, 0.5], &[1000.0, 2000.0]);
    v["dampers"] = json!([{"points": [0], "coefficient": 10.0, "translation_axis": [1, 0, 0]}]);
    v["damping"] = json!({"parts": [{"part": "ground spring", "loss_factor": 0.1}]});
    let design = Design::from_json_str(&v.to_string(), FILE).unwrap();
    let e = modal::analyze_design(
        &design,
        FILE,
        &options(DampingChoice::Proportional, ComplexMethod::Auto),
    )
    .expect_err("refused");
    let message = e.to_string();
    assert!(e.is_input_error());
    for n in ["--damping", "dampers[0]", "damping.parts[0]"] {
        assert!(message.contains(n), "{n:?} missing from: {message}");
    }
}

// ---------------------------------------------------------------------------------------------
// The 2-DOF chain with a dashpot (issue 13's developers' set)
// ---------------------------------------------------------------------------------------------

/// λ of the quartic m₁m₂λ⁴ + c m₂λ³ + (m₁k₂ + m₂(k₁ + k₂))λ² + c k₂λ + k₁k₂ = 0, c = 10
/// (issue 13; numpy.roots in tests/reference/damping_reference.py: −2.948026099649 + 24.933597742029i,
/// −2.051973900351 + 79.631759734484i).
const DASHPOT_ROOTS: [(f64, f64); 2] = [
    (-2.948_026_099_649, 24.933_597_742_029),
    (-2.051_973_900_351, 79.631_759_734_484),
];
/// ζ = −Re λ/|λ| of those roots (ibid.).
const DASHPOT_ZETA: [f64; 2] = [0.117_417_216_4, 0.025_759_734_4];

fn dashpot_chain() -> Value {
    let mut v = chain(&[1.0, 0.5], &[1000.0, 2000.0]);
    v["dampers"] = json!([{"points": [0], "coefficient": 10.0, "translation_axis": [1, 0, 0]}]);
    v
}

#[test]
fn two_dof_dashpot_full_and_projection_match_the_quartic() {
    for method in [ComplexMethod::Full, ComplexMethod::Projection] {
        let a = run(&dashpot_chain(), &options(DampingChoice::Auto, method));
        let modes = oscillating(&a);
        assert_eq!(modes.len(), 2, "{method:?}");
        for (m, (&(re, im), &zeta)) in modes.iter().zip(DASHPOT_ROOTS.iter().zip(&DASHPOT_ZETA)) {
            let (lr, li) = lambda(m);
            assert!(
                (lr - re).abs() < 1e-8 && (li - im).abs() < 1e-8,
                "{method:?}: {lr} {li}"
            );
            assert!((m.damping_ratio.unwrap() - zeta).abs() < 1e-8);
            assert!((m.decay_rate.unwrap() + re).abs() < 1e-8);
            assert!((m.damped_frequency_hz.unwrap() - im / (2.0 * PI)).abs() < 1e-8);
            let abs = (re * re + im * im).sqrt();
            assert!((m.frequency_hz - abs / (2.0 * PI)).abs() < 1e-8);
            assert_eq!(m.damping_source, Some(DampingSource::Complex));
            // Backward error at round-off: the real modes' limit (BACKWARD_ERROR_TOLERANCE).
            assert!(
                m.complex_residual.unwrap() < 1e-12,
                "{:?}",
                m.complex_residual
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Hysteretic damping
// ---------------------------------------------------------------------------------------------

#[test]
fn two_dof_loss_factor_on_the_ground_spring() {
    // m = 1 kg, k = 1000 N/m both, η = 0.1 on the ground spring. Exact modal loss factors
    // Im μ/Re μ of (K + iK_η)φ = μMφ: 0.07214487, 0.02765561; the MSE estimates η U₁/U:
    // 0.07236068, 0.02763932 (issue 13; tests/reference/damping_reference.py: 0.0721448722,
    // 0.0276556068, 0.0723606798, 0.0276393202). With λ = i√μ, μ = −λ².
    let mut v = chain(&[1.0, 1.0], &[1000.0, 1000.0]);
    v["damping"] = json!({"parts": [{"part": "ground spring", "loss_factor": 0.1}]});
    for method in [ComplexMethod::Full, ComplexMethod::Projection] {
        let a = run(&v, &options(DampingChoice::Auto, method));
        let modes = oscillating(&a);
        assert_eq!(modes.len(), 2);
        for (m, (exact, mse)) in modes.iter().zip([
            (0.072_144_872_2, 0.072_360_679_8),
            (0.027_655_606_8, 0.027_639_320_2),
        ]) {
            let (re, im) = lambda(m);
            // μ = −λ² = −(re² − im²) − 2i re im
            let (mu_re, mu_im) = (im * im - re * re, -2.0 * re * im);
            assert!(im > 0.0 && re < 0.0);
            assert!(
                (mu_im / mu_re - exact).abs() < 1e-9,
                "{method:?}: {}",
                mu_im / mu_re
            );
            assert!((2.0 * m.mse_damping_ratio.unwrap() - mse).abs() < 1e-9);
            assert!(m.complex_residual.unwrap() < 1e-12);
        }
    }
}

/// A clamped steel cantilever (4 × 2 mm, 1 m, 20 elements), bending in both planes.
fn cantilever(elements: usize) -> Value {
    let mut b = Builder::new("cantilever");
    b.rectangle("bar", 0.004, 0.002);
    let p0 = b.point([0.0, 0.0, 0.0]);
    let p1 = b.point([1.0, 0.0, 0.0]);
    b.beam(p0, p1, "bar", elements, None);
    b.support_point(p0, &["ux", "uy", "uz", "rx", "ry", "rz"]);
    b.modes(6);
    b.v
}

#[test]
fn uniform_loss_factor_gives_zeta_from_i_sqrt_one_plus_i_eta() {
    // K_η = ηK: μ = ω²(1 + iη), λ/ω = i√(1 + iη); η = 0.1: ζ = 0.0498137 (references.md;
    // tests/reference/damping_reference.py: 0.0498137019), the same for every mode. The MSE estimate is
    // η/2 exactly.
    let mut v = cantilever(10);
    v["materials"]["steel"]["loss_factor"] = json!(0.1);
    let real = run(&cantilever(10), &AnalysisOptions::default());
    for method in [ComplexMethod::Full, ComplexMethod::Projection] {
        let a = run(&v, &options(DampingChoice::Auto, method));
        let modes = oscillating(&a);
        assert_eq!(modes.len(), 6);
        for (m, r) in modes.iter().zip(&real.result.modes) {
            assert!(
                (m.damping_ratio.unwrap() - 0.049_813_701_9).abs() < 1e-9,
                "{m:?}"
            );
            // |λ| = ω |1 + iη|^½
            let expected = r.angular_frequency * (1.0f64 + 0.01).powf(0.25);
            assert!((m.angular_frequency - expected).abs() < 1e-9 * expected);
            assert!((m.mse_damping_ratio.unwrap() - 0.05).abs() < 1e-12);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Rayleigh damping through the complex path
// ---------------------------------------------------------------------------------------------

#[test]
fn rayleigh_through_the_complex_path_equals_the_real_path() {
    // λ = −ζω ± iω√(1 − ζ²) with ζ = α/2ω + βω/2 (Chopra §11.4): proportional damping keeps
    // the real shapes, so the complex path must reproduce it to round-off.
    let mut v = cantilever(10);
    v["damping"] = json!({"rayleigh": {"alpha": 2.0, "beta": 1e-5}});
    let real = run(&v, &AnalysisOptions::default());
    for method in [ComplexMethod::Full, ComplexMethod::Projection] {
        let a = run(&v, &options(DampingChoice::Complex, method));
        let modes = oscillating(&a);
        assert_eq!(modes.len(), real.result.modes.len());
        for (m, r) in modes.iter().zip(&real.result.modes) {
            assert_eq!(r.damping_source, Some(DampingSource::Rayleigh));
            let (z, w) = (r.damping_ratio.unwrap(), r.angular_frequency);
            let (re, im) = lambda(m);
            assert!((re + z * w).abs() <= 1e-10 * w, "{re} vs {}", -z * w);
            assert!((im - w * (1.0 - z * z).sqrt()).abs() <= 1e-10 * w);
            assert!((r.decay_rate.unwrap() + re).abs() <= 1e-10 * w);
            assert!((r.damped_frequency_hz.unwrap() - im / (2.0 * PI)).abs() <= 1e-10 * w);
            assert!((m.mse_damping_ratio.unwrap() - z).abs() <= 1e-10);
        }
    }
}

#[test]
fn rigid_modes_stay_rigid_under_complex_rayleigh_damping() {
    // A free-free beam: six rigid modes (λ = 0, and λ = −α from the mass-proportional part,
    // which are the rigid modes' own roots, not extra entries), then elastic modes equal to
    // the real path's (ζ = α/2ω + βω/2).
    let mut b = Builder::new("free");
    b.rectangle("bar", 0.004, 0.002);
    let p0 = b.point([0.0, 0.0, 0.0]);
    let p1 = b.point([1.0, 0.0, 0.0]);
    b.beam(p0, p1, "bar", 10, None);
    b.modes(9);
    b.damping(json!({"rayleigh": {"alpha": 3.0, "beta": 0.0}}));
    let real = run(&b.v, &AnalysisOptions::default());
    for method in [ComplexMethod::Full, ComplexMethod::Projection] {
        let a = run(&b.v, &options(DampingChoice::Complex, method));
        let kinds: Vec<ModeKind> = a.result.modes.iter().map(|m| m.kind).collect();
        assert_eq!(a.result.modes.len(), 9, "{kinds:?}");
        assert!(a.result.modes[..6]
            .iter()
            .all(|m| m.kind == ModeKind::Rigid));
        for (m, r) in a.result.modes[6..].iter().zip(&real.result.modes[6..]) {
            assert!(
                (m.damping_ratio.unwrap() - r.damping_ratio.unwrap()).abs() < 1e-10,
                "{method:?}"
            );
            assert!((m.frequency_hz - r.frequency_hz).abs() < 1e-10 * r.frequency_hz);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The axial bar with an end dashpot
// ---------------------------------------------------------------------------------------------

/// E = ρ = A = L = 1 (Pa, kg/m³, m², m), clamped at x = 0, an axial dashpot r√(Eρ)A at
/// x = L; only ux free.
fn damped_bar(elements: usize, r: f64) -> Value {
    json!({
        "name": "bar",
        "materials": {"unit": {"youngs_modulus": 1.0, "poisson_ratio": 0.3, "density": 1.0}},
        "sections": {"unit": {"general": {"area": 1.0, "iy": 1.0, "iz": 1.0, "j": 1.0}}},
        "points": [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]],
        "beams": [{"points": [0, 1], "section": "unit", "material": "unit", "elements": elements}],
        "supports": [{"at": {"point": 0}, "fixed": ["ux"]},
                     {"at": {"line": [0, 1]}, "fixed": ["uy", "uz", "rx", "ry", "rz"]}],
        "dampers": [{"points": [1], "coefficient": r, "translation_axis": [1, 0, 0]}],
        "modes": 2
    })
}

#[test]
fn axial_bar_with_end_dashpot_converges_at_second_order() {
    // Exact λₙ = (c₀/L)(−atanh r + iπ(n + ½)), c₀ = √(E/ρ) = 1 (issue 13; wave reflection at a
    // dashpot of impedance ratio r); r = 0.1: ζ₁ = 0.06374556, ζ₂ = 0.02128700
    // (tests/reference/damping_reference.py: 0.0637455553, 0.0212869975).
    let exact = [0.063_745_555_3, 0.021_286_997_5];
    let mut errors = Vec::new();
    for elements in [40, 80] {
        let a = run(
            &damped_bar(elements, 0.1),
            &options(DampingChoice::Auto, ComplexMethod::Full),
        );
        let modes = oscillating(&a);
        let e: Vec<f64> = modes
            .iter()
            .zip(exact)
            .map(|(m, z)| (m.damping_ratio.unwrap() - z).abs())
            .collect();
        eprintln!("bar, {elements} elements: |Δζ| {e:?}");
        assert!(e.iter().all(|x| *x < 1e-3), "{elements}: {e:?}");
        errors.push(e);
    }
    // Halving h divides the error by about 4 (O(h²)); 3 to 5 allows the next-order term.
    for (n, (coarse, fine)) in errors[0].iter().zip(&errors[1]).enumerate() {
        let ratio = coarse / fine;
        assert!((3.0..5.0).contains(&ratio), "mode {}: ratio {ratio}", n + 1);
    }
}

#[test]
fn projection_converges_to_the_full_solve_with_the_basis_size() {
    // The bar's dashpot is a point load the low modes represent poorly; with its static
    // correction vector the projection on a few modes is already close, and the error falls
    // as modes are added (against the full solve on the same mesh).
    let v = damped_bar(40, 0.1);
    let full = run(&v, &options(DampingChoice::Auto, ComplexMethod::Full));
    let full_l: Vec<(f64, f64)> = oscillating(&full).iter().map(|m| lambda(m)).collect();
    let mut previous = f64::INFINITY;
    for basis in [3, 6, 12, 24] {
        let mut opts = options(DampingChoice::Auto, ComplexMethod::Projection);
        opts.projection_modes = Some(basis);
        let a = run(&v, &opts);
        let err = oscillating(&a)
            .iter()
            .zip(&full_l)
            .map(|(m, (re, im))| {
                let (r, i) = lambda(m);
                ((r - re).powi(2) + (i - im).powi(2)).sqrt() / (re * re + im * im).sqrt()
            })
            .fold(0.0, f64::max);
        eprintln!("projection on {basis} modes + correction: max relative |Δλ| {err:.3e}");
        assert!(
            err < previous || err < 1e-12,
            "{basis}: {err:e} after {previous:e}"
        );
        previous = err;
    }
    assert!(previous < 1e-4, "{previous:e}");
}

// ---------------------------------------------------------------------------------------------
// Invariant
// ---------------------------------------------------------------------------------------------

#[test]
fn sum_of_roots_is_minus_the_trace_of_m_inverse_c() {
    // For real M, C, K the 2n roots of det(λ²M + λC + K) = 0 sum to −tr(M⁻¹C) (the λ^{2n−1}
    // coefficient of det(M)⁻¹ det(λ²M + λC + K)), i.e. Σ over pairs 2 Re λ = −tr(M⁻¹C).
    let mut v = damped_bar(6, 0.3);
    v["damping"] = json!({"rayleigh": {"alpha": 0.2, "beta": 1e-3}});
    let text = v.to_string();
    let design = Design::from_json_str(&text, FILE).unwrap();
    let mesh = Mesh::generate(&design, FILE).unwrap();
    let system = assembly::assemble(&design, &mesh, FILE).unwrap();
    let dm = assembly::damping::assemble_damping(&design, &mesh, &system, FILE).unwrap();
    let rayleigh = modal::rayleigh_coefficients(design.damping.as_ref());
    let c = modal::complex::viscous_damping(&system, rayleigh, &dm);
    let n = system.k.rows();
    let dense = |a: &sprs::CsMat<f64>| {
        let mut d = faer::Mat::<f64>::zeros(n, n);
        for (x, (i, j)) in a.iter() {
            d[(i, j)] += *x;
        }
        d
    };
    let (m, cd, k) = (dense(&system.m), dense(&c), dense(&system.k));
    let kc = faer::Mat::<faer::c64>::from_fn(n, n, |i, j| faer::c64::new(k[(i, j)], 0.0));
    let q = flapmodal::solve::quadratic::quadratic_eigen_dense(&m, &cd, &kc, 0.0).unwrap();
    assert_eq!(q.values.len(), 2 * n);
    let sum: f64 = q.values.iter().map(|z| z.re).sum();
    // tr(M⁻¹C) through the dense LU of M.
    use faer::linalg::solvers::Solve;
    let minv_c = m.partial_piv_lu().solve(&cd);
    let trace: f64 = (0..n).map(|i| minv_c[(i, i)]).sum();
    assert!(
        (sum + trace).abs() <= 1e-9 * trace.abs(),
        "{sum} vs {}",
        -trace
    );
}

#[test]
fn torsional_twin_tests_the_joint_damper() {
    // The bar's torsional twin: G = 1 Pa (E = 2, ν = 0), ρ = 1, J = I_p = 1 m⁴, L = 1 m,
    // clamped at x = 0; at x = L a revolute joint about x to a grounded point carries the
    // rotational damper r·I_p√(Gρ) (the shaft's torsional impedance), r = 0.1. Same closed form
    // as the axial bar with c₀ = √(GJ/(ρI_p)) = 1: ζ₁ = 0.06374556, ζ₂ = 0.02128700.
    let v = json!({
        "name": "shaft",
        "materials": {"unit": {"youngs_modulus": 2.0, "poisson_ratio": 0.0, "density": 1.0}},
        "sections": {"unit": {"general": {"area": 1.0, "iy": 0.5, "iz": 0.5, "j": 1.0}}},
        "points": [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0]],
        "beams": [{"points": [0, 1], "section": "unit", "material": "unit", "elements": 40}],
        "joints": [{"revolute": {"points": [1, 2], "axis": [1, 0, 0], "damping": 0.1}}],
        "supports": [{"at": {"point": 0}, "fixed": ["rx"]},
                     {"at": {"line": [0, 1]}, "fixed": ["ux", "uy", "uz", "ry", "rz"]},
                     {"at": {"point": 2}, "fixed": ["ux", "uy", "uz", "rx", "ry", "rz"]}],
        "modes": 2
    });
    let a = run(&v, &options(DampingChoice::Auto, ComplexMethod::Auto));
    let modes = oscillating(&a);
    assert_eq!(modes.len(), 2);
    for (m, z) in modes.iter().zip([0.063_745_555_3, 0.021_286_997_5]) {
        // 40 elements: the axial bar's error at this mesh, ~1e-5 (O(h²)).
        assert!((m.damping_ratio.unwrap() - z).abs() < 1e-3, "{m:?}");
    }
}

#[test]
fn an_overdamped_root_is_reported_but_not_counted() {
    // The chain m₁ = m₂ = 1 kg, k₁ = k₂ = 1000 N/m with a heavy dashpot c = 200 N·s/m on m₁:
    // the roots of m²λ⁴ + c m λ³ + 3km λ² + c k λ + k² = 0 are −5.27443134, −189.59389846 (real)
    // and −2.5658351 ± 31.51851028i (numpy.roots). Asking for one mode gives the oscillating
    // pair's upper root and the one real root below it in |λ|.
    let mut v = chain(&[1.0, 1.0], &[1000.0, 1000.0]);
    v["dampers"] = json!([{"points": [0], "coefficient": 200.0, "translation_axis": [1, 0, 0]}]);
    v["modes"] = json!(1);
    let a = run(&v, &options(DampingChoice::Auto, ComplexMethod::Full));
    let over: Vec<&Mode> = a
        .result
        .modes
        .iter()
        .filter(|m| m.kind == ModeKind::Overdamped)
        .collect();
    let osc = oscillating(&a);
    assert_eq!(osc.len(), 1, "{:?}", a.result.modes);
    assert_eq!(over.len(), 1, "{:?}", a.result.modes);
    assert!((over[0].decay_rate.unwrap() - 5.274_431_34).abs() < 1e-8);
    let (re, im) = lambda(osc[0]);
    assert!((re + 2.565_835_1).abs() < 1e-7 && (im - 31.518_510_28).abs() < 1e-7);
    for m in &over {
        assert!(m.damping_ratio.is_none() && m.damped_frequency_hz == Some(0.0));
        assert!(m.decay_rate.unwrap() > 0.0);
        assert!(m.frequency_hz <= osc[0].frequency_hz);
    }
    // Ascending |λ| with consecutive numbering.
    for w in a.result.modes.windows(2) {
        assert!(w[0].angular_frequency <= w[1].angular_frequency);
        assert_eq!(w[0].mode + 1, w[1].mode);
    }
    // The roots are those of the quartic m²λ⁴ + c m λ³ + 3km λ² + c k λ + k² = 0 (chain with
    // m₁ = m₂ = m, k₁ = k₂ = k, dashpot on mass 1): each reported λ satisfies it.
    let (m, k, c) = (1.0, 1000.0, 200.0);
    for mode in a.result.modes.iter() {
        let l = mode.complex_eigenvalue.unwrap();
        let z = faer::c64::new(l[0], l[1]);
        let p = z * z * z * z * (m * m)
            + z * z * z * (c * m)
            + z * z * (3.0 * k * m)
            + z * (c * k)
            + faer::c64::new(k * k, 0.0);
        let scale = z.norm().powi(4) * m * m + k * k;
        assert!(p.norm() < 1e-10 * scale, "{mode:?}");
    }
}

// ---------------------------------------------------------------------------------------------
// Command line
// ---------------------------------------------------------------------------------------------

fn flapmodal(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_flapmodal"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run flapmodal")
}

#[test]
fn the_damping_flag_selects_the_model() {
    let tmp = tempfile::tempdir().unwrap();
    let out_dir = tmp.path().to_str().unwrap();
    let json = |args: &[&str]| -> Value {
        let out = flapmodal(args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let case = "cases/cantilever-beam.json";
    let real = json(&["analyze", case, "--json", "--out", out_dir]);
    let complex = json(&[
        "analyze",
        case,
        "--json",
        "--out",
        out_dir,
        "--damping",
        "complex",
    ]);
    assert_eq!(complex["complex_modes"], "full");
    let (rm, cm) = (
        real["modes"].as_array().unwrap(),
        complex["modes"].as_array().unwrap(),
    );
    assert_eq!(rm.len(), cm.len());
    for (r, c) in rm.iter().zip(cm) {
        assert_eq!(r["damping_source"], "rayleigh");
        assert_eq!(c["damping_source"], "complex");
        let (zr, zc) = (
            r["damping_ratio"].as_f64().unwrap(),
            c["damping_ratio"].as_f64().unwrap(),
        );
        assert!((zr - zc).abs() < 1e-10, "{zr} vs {zc}");
    }
    // A dashpot under --damping proportional: exit code 2, the source named.
    let design = tmp.path().join("dashpot.json");
    std::fs::write(&design, dashpot_chain().to_string()).unwrap();
    let out = flapmodal(&[
        "analyze",
        design.to_str().unwrap(),
        "--out",
        out_dir,
        "--damping",
        "proportional",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("dampers[0]") && err.contains("--damping"),
        "{err}"
    );
}

#[test]
fn around_hz_keeps_the_complex_roots_nearest_the_target() {
    // Uniform η = 0.1: |λ| = ω(1 + η²)^¼ mode by mode (see above), so the complex modes nearest
    // a target are the real modes nearest it, scaled.
    let mut lossy = cantilever(10);
    lossy["materials"]["steel"]["loss_factor"] = json!(0.1);
    lossy["modes"] = json!(3);
    let mut plain = cantilever(10);
    plain["modes"] = json!(3);
    let target = run(&cantilever(10), &AnalysisOptions::default())
        .result
        .modes[4]
        .frequency_hz;
    let around = |v: &Value, method| {
        let mut o = options(DampingChoice::Auto, method);
        o.around_hz = Some(target);
        run(v, &o)
    };
    let real = around(&plain, ComplexMethod::Auto);
    for method in [ComplexMethod::Full, ComplexMethod::Projection] {
        let a = around(&lossy, method);
        let modes = oscillating(&a);
        assert_eq!(modes.len(), 3);
        for (m, r) in modes.iter().zip(&real.result.modes) {
            let expected = r.frequency_hz * (1.0f64 + 0.01).powf(0.25);
            assert!(
                (m.frequency_hz - expected).abs() < 1e-9 * expected,
                "{method:?}"
            );
        }
    }
}

/// The shipped damped actuators are the shipped baseline and optimized designs with material
/// loss factors instead of Rayleigh damping (carbon 2e-3, PET 0.02, spring steel 4e-4: the
/// middle of the ranges in docs/references.md, "Damping beyond Rayleigh"), and nothing else
/// changed. Their complex damping ratios follow the modal strain energy estimate (Johnson &
/// Kienholz 1982) ζ ≈ ½ Σₚ ηₚ Uₚ/U formed here by hand from each mode's reported strain-energy
/// shares and the parts' materials (the drive spring is lossless): within 1 % for modes 1–3,
/// the light-damping limit in which the estimate is accurate to O(η²).
#[test]
fn shipped_damped_actuators_follow_the_strain_energy_estimate() {
    let root = env!("CARGO_MANIFEST_DIR");
    let read = |name: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(format!("{root}/cases/{name}.json")).unwrap())
            .unwrap()
    };
    let loss = [("carbon", 0.002), ("pet", 0.02), ("spring_steel", 0.0004)];
    for name in ["baseline", "optimized"] {
        let damped = read(&format!("{name}-damped"));
        let mut plain = read(name);
        plain["name"] = json!(format!("{name}-damped"));
        plain.as_object_mut().unwrap().remove("damping");
        for (material, eta) in loss {
            plain["materials"][material]["loss_factor"] = json!(eta);
        }
        assert_eq!(damped, plain, "cases/{name}-damped.json");

        let file = format!("cases/{name}-damped.json");
        let design =
            flapmodal::design::Design::load(std::path::Path::new(&format!("{root}/{file}")))
                .unwrap();
        let a = flapmodal::modal::analyze_design(&design, &file, &Default::default()).unwrap();
        let eta_of = |part: &str| match part {
            "wing membrane" => 0.02,
            "compliant segment" => 0.0004,
            "drive" => 0.0,
            _ => 0.002, // crank, coupler, rocker, wing spar, battens: carbon
        };
        for m in a.result.modes.iter().take(3) {
            let estimate: f64 = m
                .strain_energy_fraction
                .iter()
                .map(|(part, share)| 0.5 * eta_of(part) * share)
                .sum();
            let zeta = m.damping_ratio.unwrap();
            println!(
                "{name} mode {}: ζ {zeta:.6e}, MSE by hand {estimate:.6e}",
                m.mode
            );
            assert!((zeta - estimate).abs() < 0.01 * estimate, "mode {}", m.mode);
        }
    }
}

/// Negative Rayleigh coefficients (anchors 2 % at 100 Hz and 5 % at 50 Hz give β < 0) drive the
/// high modes of `tests/fixtures/negative-rayleigh-beam.json` (found by the `analyze_small`
/// fuzz target) below ζ = −1. Each mode's ratio is still the Rayleigh closed form
/// ζ = α/2ω + βω/2 with α, β from the two anchors, its decay rate ζω, and its damped frequency
/// ω√(1 − ζ²)/2π while |ζ| < 1 and 0 beyond (real roots −ζω ± ω√(ζ² − 1): no oscillation),
/// never NaN.
#[test]
fn rayleigh_ratios_beyond_minus_one_have_no_damped_frequency_and_no_nan() {
    let design = Design::load("tests/fixtures/negative-rayleigh-beam.json".as_ref()).unwrap();
    let analysis =
        modal::analyze_design(&design, "negative-rayleigh-beam.json", &Default::default())
            .expect("analysis");
    // The anchors' 2 × 2 system: ζᵢ = α/(2ωᵢ) + βωᵢ/2 at ω = 2π·100 and 2π·50.
    let (w1, z1, w2, z2) = (2.0 * PI * 100.0, 0.02, 2.0 * PI * 50.0, 0.05);
    let det = 1.0 / (2.0 * w1) * w2 / 2.0 - 1.0 / (2.0 * w2) * w1 / 2.0;
    let alpha = (z1 * w2 / 2.0 - z2 * w1 / 2.0) / det;
    let beta = (z2 / (2.0 * w1) - z1 / (2.0 * w2)) / det;
    assert!(beta < 0.0, "β = {beta}");
    let mut beyond = 0;
    for m in analysis
        .result
        .modes
        .iter()
        .filter(|m| m.kind == ModeKind::Elastic)
    {
        let w = m.angular_frequency;
        let z = m.damping_ratio.expect("Rayleigh ratio");
        let want = alpha / (2.0 * w) + beta * w / 2.0;
        assert!(
            (z - want).abs() <= 1e-9 * want.abs(),
            "mode {}: ζ {z} vs {want}",
            m.mode
        );
        let decay = m.decay_rate.expect("decay rate");
        assert!((decay - z * w).abs() <= 1e-9 * (z * w).abs());
        let fd = m.damped_frequency_hz.expect("damped frequency");
        assert!(fd.is_finite(), "mode {}: damped frequency {fd}", m.mode);
        if z.abs() < 1.0 {
            let want = w * (1.0 - z * z).sqrt() / (2.0 * PI);
            assert!(
                (fd - want).abs() <= 1e-9 * want,
                "mode {}: {fd} vs {want}",
                m.mode
            );
        } else {
            beyond += 1;
            assert_eq!(fd, 0.0, "mode {}: ζ = {z}", m.mode);
        }
    }
    assert!(beyond >= 1, "the fixture has a mode beyond ζ = −1");
}
