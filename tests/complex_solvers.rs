//! The full complex-mode solvers against each other and against closed forms, and the
//! projection's convergence with its basis size against the full solve.
//!
//! Sources: the quartic of the 2-DOF dashpot chain and `λ/ω = i√(1 + iη)` for a uniform loss
//! factor (docs/references.md, "Damping beyond Rayleigh"; tests/reference/damping_reference.py
//! repeats them numerically); the dense linearisation (`--complex-solver dense`, exact to
//! round-off) against the shift-invert Arnoldi (`arnoldi`) on a model above the dense limit;
//! the Arnoldi as the reference for the projection on that model and on the shipped 1,162-DOF
//! damped actuator (cases/baseline-damped.json).

mod common;

use common::*;
use flapmodal::design::Design;
use flapmodal::modal::complex::{
    ComplexMethod, DampingChoice, PROJECTION_FREQUENCY_AGREEMENT, PROJECTION_ZETA_AGREEMENT,
};
use flapmodal::modal::{self, AnalysisOptions, ModalAnalysis, Mode, ModeKind};
use flapmodal::solve::SolverChoice;
use serde_json::{json, Value};

fn options(method: ComplexMethod, basis: Option<usize>) -> AnalysisOptions {
    AnalysisOptions {
        solver: SolverChoice::Auto,
        damping: DampingChoice::Complex,
        complex_method: method,
        projection_modes: basis,
        ..Default::default()
    }
}

fn run(v: &Value, opts: &AnalysisOptions) -> ModalAnalysis {
    let text = serde_json::to_string_pretty(v).unwrap();
    let design = Design::from_json_str(&text, "complex.json").unwrap_or_else(|e| panic!("{e}"));
    modal::analyze_design(&design, "complex.json", opts).unwrap_or_else(|e| panic!("{e}"))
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

/// Largest relative |Δλ| and largest relative Δζ of `a` against the reference `b`, mode by mode
/// in ascending |λ|.
fn differences(a: &ModalAnalysis, b: &ModalAnalysis) -> (f64, f64) {
    let (ma, mb) = (oscillating(a), oscillating(b));
    assert_eq!(ma.len(), mb.len());
    ma.iter().zip(&mb).fold((0.0, 0.0), |(dl, dz), (x, y)| {
        let ((xr, xi), (yr, yi)) = (lambda(x), lambda(y));
        let l = ((xr - yr).powi(2) + (xi - yi).powi(2)).sqrt() / (yr * yr + yi * yi).sqrt();
        let (zx, zy) = (x.damping_ratio.unwrap(), y.damping_ratio.unwrap());
        (f64::max(dl, l), f64::max(dz, (zx - zy).abs() / zy))
    })
}

/// The 2-DOF chain of tests/damping.rs: m₁ = 1, m₂ = 0.5 kg, k₁ = 1000 (ground–m₁),
/// k₂ = 2000 N/m (m₁–m₂), a dashpot of 10 N·s/m from m₁ to ground; only ux free.
fn dashpot_chain() -> Value {
    json!({
        "name": "chain",
        "points": [[0.1, 0.0, 0.0], [0.2, 0.0, 0.0]],
        "point_masses": [{"point": 0, "mass": 1.0}, {"point": 1, "mass": 0.5}],
        "springs": [{"points": [0], "stiffness": 1000.0, "translation_axis": [1, 0, 0]},
                    {"points": [0, 1], "stiffness": 2000.0, "translation_axis": [1, 0, 0]}],
        "dampers": [{"points": [0], "coefficient": 10.0, "translation_axis": [1, 0, 0]}],
        "supports": [{"at": {"point": 0}, "fixed": ["uy", "uz", "rx", "ry", "rz"]},
                     {"at": {"point": 1}, "fixed": ["uy", "uz", "rx", "ry", "rz"]}],
        "modes": 2
    })
}

#[test]
fn arnoldi_matches_the_quartic_of_the_two_dof_dashpot_chain() {
    // Roots of m₁m₂λ⁴ + c m₂λ³ + (m₁k₂ + m₂(k₁ + k₂))λ² + c k₂λ + k₁k₂ = 0, c = 10 (issue 13;
    // tests/reference/damping_reference.py).
    let exact = [
        (-2.948_026_100, 24.933_597_742),
        (-2.051_973_900, 79.631_759_734),
    ];
    let a = run(&dashpot_chain(), &options(ComplexMethod::Arnoldi, None));
    assert!(a
        .result
        .complex_modes
        .as_deref()
        .unwrap()
        .contains("Arnoldi"));
    let modes = oscillating(&a);
    assert_eq!(modes.len(), 2);
    for (m, (re, im)) in modes.iter().zip(exact) {
        let (lr, li) = lambda(m);
        assert!(
            (lr - re).abs() < 1e-8 && (li - im).abs() < 1e-8,
            "{lr} {li}"
        );
    }
}

/// A clamped steel cantilever, 4 × 2 mm, 1 m.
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
fn arnoldi_gives_the_hysteretic_roots_i_sqrt_mu_not_conjugate_pairs() {
    // Uniform η = 0.1: μ = ω²(1 + iη), λ = i√μ: ζ = 0.0498137019 and |λ| = ω(1 + η²)^¼ for
    // every mode (references.md). The complex pencil's other root −i√μ (Re λ > 0) must not be
    // reported.
    let mut v = cantilever(10);
    v["materials"]["steel"]["loss_factor"] = json!(0.1);
    let real = run(&cantilever(10), &AnalysisOptions::default());
    let a = run(&v, &options(ComplexMethod::Arnoldi, None));
    let modes = oscillating(&a);
    assert_eq!(modes.len(), 6);
    for (m, r) in modes.iter().zip(&real.result.modes) {
        let (re, im) = lambda(m);
        assert!(re < 0.0 && im > 0.0);
        assert!((m.damping_ratio.unwrap() - 0.049_813_701_9).abs() < 1e-9);
        let expected = r.angular_frequency * (1.0f64 + 0.01).powf(0.25);
        assert!((m.angular_frequency - expected).abs() < 1e-9 * expected);
    }
}

#[test]
fn arnoldi_never_shifts_at_zero_and_keeps_rigid_modes_rigid() {
    // A free-free beam under Rayleigh damping (α = 3/s): K is singular; the shifts sit at the
    // elastic frequencies on the imaginary axis, the rigid roots (0 and −α) are the rigid
    // modes' own, and the elastic roots are λ = −ζω + iω√(1 − ζ²), ζ = α/2ω (Chopra §11.4).
    let mut b = Builder::new("free");
    b.rectangle("bar", 0.004, 0.002);
    let p0 = b.point([0.0, 0.0, 0.0]);
    let p1 = b.point([1.0, 0.0, 0.0]);
    b.beam(p0, p1, "bar", 10, None);
    b.modes(9);
    b.damping(json!({"rayleigh": {"alpha": 3.0, "beta": 0.0}}));
    let real = run(&b.v, &AnalysisOptions::default());
    let a = run(&b.v, &options(ComplexMethod::Arnoldi, None));
    assert_eq!(a.result.modes.len(), 9);
    assert!(a.result.modes[..6]
        .iter()
        .all(|m| m.kind == ModeKind::Rigid));
    for (m, r) in a.result.modes[6..].iter().zip(&real.result.modes[6..]) {
        let (z, w) = (r.damping_ratio.unwrap(), r.angular_frequency);
        let (re, im) = lambda(m);
        assert!((re + z * w).abs() <= 1e-9 * w, "{re} vs {}", -z * w);
        assert!((im - w * (1.0 - z * z).sqrt()).abs() <= 1e-9 * w);
    }
}

/// A model above the dense limit (300 reduced DOFs): a clamped steel cantilever of two parts,
/// "root" (0–0.5 m, loss factor 0.05) and "tip" (0.5–1 m), 25 elements each, with a vertical
/// dashpot of 0.02 N·s/m at the tip (about 5 % of critical on the first vertical bending mode)
/// — viscous and hysteretic damping, both non-proportional.
fn two_part_cantilever() -> Value {
    let mut b = Builder::new("two-part");
    b.rectangle("bar", 0.004, 0.002);
    let p0 = b.point([0.0, 0.0, 0.0]);
    let p1 = b.point([0.5, 0.0, 0.0]);
    let p2 = b.point([1.0, 0.0, 0.0]);
    b.beam(p0, p1, "bar", 25, None);
    b.beam(p1, p2, "bar", 25, None);
    b.support_point(p0, &["ux", "uy", "uz", "rx", "ry", "rz"]);
    b.modes(6);
    b.v["beams"][0]["part"] = json!("root");
    b.v["beams"][1]["part"] = json!("tip");
    b.v["damping"] = json!({"parts": [{"part": "root", "loss_factor": 0.05}]});
    b.v["dampers"] = json!([{"points": [p2], "coefficient": 0.02, "translation_axis": [0, 0, 1]}]);
    b.v
}

#[test]
fn arnoldi_agrees_with_the_dense_solve_above_the_dense_limit() {
    let v = two_part_cantilever();
    let dense = run(&v, &options(ComplexMethod::Dense, None));
    assert_eq!(dense.result.dofs, 300);
    let arnoldi = run(&v, &options(ComplexMethod::Arnoldi, None));
    // `full` picks the Arnoldi above FULL_MAX_DOFS.
    let full = run(&v, &options(ComplexMethod::Full, None));
    assert_eq!(full.result.complex_modes, arnoldi.result.complex_modes);
    let (dl, dz) = differences(&arnoldi, &dense);
    eprintln!("Arnoldi vs dense, 300 DOF: max relative |Δλ| {dl:.2e}, Δζ/ζ {dz:.2e}");
    // Both are full solves: they agree to the accuracy of the roots (eigenvalue condition
    // times round-off), far below any modelling tolerance.
    assert!(dl < FULL_SOLVERS_AGREEMENT && dz < 1e-6, "{dl:e} {dz:e}");
    for m in oscillating(&arnoldi) {
        assert!(m.complex_residual.unwrap() < 1e-12, "{m:?}");
    }
}

/// Projection on `basis` undamped modes (plus its static correction vectors) against the
/// Arnoldi reference: (basis, relative |Δλ|, Δζ/ζ) per size.
fn convergence(v: &Design, file: &str, sizes: &[usize]) -> Vec<(usize, f64, f64)> {
    let reference = modal::analyze_design(v, file, &options(ComplexMethod::Arnoldi, None)).unwrap();
    sizes
        .iter()
        .map(|&b| {
            let p = modal::analyze_design(v, file, &options(ComplexMethod::Projection, Some(b)))
                .unwrap();
            let (dl, dz) = differences(&p, &reference);
            eprintln!(
                "{file}: projection on {b} modes ({}): |Δλ|/|λ| {dl:.2e}, Δζ/ζ {dz:.2e}",
                p.result.complex_modes.as_deref().unwrap()
            );
            (b, dl, dz)
        })
        .collect()
}

/// Relative |Δλ| within which the two full solvers agree
/// (`arnoldi_agrees_with_the_dense_solve_above_the_dense_limit`): a projection error below it
/// cannot be resolved against either.
const FULL_SOLVERS_AGREEMENT: f64 = 1e-9;

fn assert_converges(table: &[(usize, f64, f64)], default_basis: usize) {
    // The error falls as modes are added (until it reaches the full solvers' own agreement),
    // and the default basis meets the documented agreement.
    for w in table.windows(2) {
        assert!(
            w[1].1 <= w[0].1 || w[1].1 < FULL_SOLVERS_AGREEMENT,
            "|Δλ| rose from {:e} ({} modes) to {:e} ({} modes)",
            w[0].1,
            w[0].0,
            w[1].1,
            w[1].0
        );
    }
    let (_, dl, dz) = table
        .iter()
        .find(|(b, _, _)| *b == default_basis)
        .copied()
        .expect("default basis in the table");
    assert!(dl < PROJECTION_FREQUENCY_AGREEMENT, "{dl:e}");
    assert!(dz < PROJECTION_ZETA_AGREEMENT, "{dz:e}");
}

#[test]
fn projection_converges_to_the_arnoldi_solve_above_the_dense_limit() {
    let text = serde_json::to_string_pretty(&two_part_cantilever()).unwrap();
    let design = Design::from_json_str(&text, "two-part.json").unwrap();
    let table = convergence(&design, "two-part.json", &[6, 8, 12, 16, 24, 32]);
    assert_converges(&table, modal::complex::projection_modes(6));
}

#[test]
fn projection_converges_to_the_arnoldi_solve_on_the_shipped_damped_actuator() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/cases/baseline-damped.json");
    let design = Design::load(std::path::Path::new(path)).unwrap();
    let table = convergence(&design, "baseline-damped.json", &[6, 8, 12, 16, 24, 32]);
    assert_converges(&table, modal::complex::projection_modes(6));
    // The flapping mode's ζ by the default projection, against the Arnoldi's, in print for the
    // README's table.
    let a = modal::analyze_design(&design, path, &options(ComplexMethod::Arnoldi, None)).unwrap();
    let first = oscillating(&a)[0];
    eprintln!(
        "baseline-damped, Arnoldi: mode 1 f = {:.6} Hz, ζ = {:.9}",
        first.frequency_hz,
        first.damping_ratio.unwrap()
    );
}
