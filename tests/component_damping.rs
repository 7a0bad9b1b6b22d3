//! Component modal damping (`damping.component_modes`) and per-part kinetic energy shares,
//! against closed forms and an independent scipy computation
//! (tests/reference/component_damping_reference.py, whose printout the numbers below repeat).

mod common;

use common::*;
use flapmodal::design::Design;
use flapmodal::modal::complex::{ComplexMethod, DampingChoice};
use flapmodal::modal::{self, AnalysisOptions, ModalAnalysis, Mode, ModeKind};
use flapmodal::solve::SolverChoice;
use serde_json::{json, Value};

const FILE: &str = "component.json";

fn options(damping: DampingChoice, method: ComplexMethod) -> AnalysisOptions {
    AnalysisOptions {
        solver: SolverChoice::Dense,
        damping,
        complex_method: method,
        ..Default::default()
    }
}

fn run(v: &Value, opts: &AnalysisOptions) -> ModalAnalysis {
    let design = Design::from_json_str(&v.to_string(), FILE).unwrap_or_else(|e| panic!("{e}"));
    modal::analyze_design(&design, FILE, opts).unwrap_or_else(|e| panic!("{e}"))
}

fn oscillating(a: &ModalAnalysis) -> Vec<&Mode> {
    a.result
        .modes
        .iter()
        .filter(|m| m.kind == ModeKind::Elastic || m.kind == ModeKind::Mechanism)
        .collect()
}

/// A steel bar 4 × 2 mm, 1 m, of `elements` beams (part "beams"), clamped at x = 0 or free.
fn bar(elements: usize, clamped: bool, modes: usize) -> Value {
    let mut b = Builder::new("bar");
    b.rectangle("bar", 0.004, 0.002);
    let p0 = b.point([0.0, 0.0, 0.0]);
    let p1 = b.point([1.0, 0.0, 0.0]);
    b.beam(p0, p1, "bar", elements, None);
    if clamped {
        b.support_point(p0, &["ux", "uy", "uz", "rx", "ry", "rz"]);
    }
    b.modes(modes);
    b.v
}

#[test]
fn one_body_that_is_the_whole_model_gives_every_mode_its_ratio() {
    // The body's modes are the model's own (same stiffness, mass and supports), so
    // C = MΦ diag(2ζωᵢ)ΦᵀM is classical modal damping: Φᵀ C Φ = diag(2ζωᵢ), and each mode keeps
    // its shape with λ = −ζω ± iω√(1 − ζ²) (Chopra, Dynamics of Structures, §11.1–11.4), so
    // the complex damping ratio is ζ and |λ| = ω exactly, for any basis that holds the mode.
    let plain = run(&bar(10, true, 6), &AnalysisOptions::default());
    let mut v = bar(10, true, 6);
    v["damping"] = json!({"component_modes": [{"part": "beams", "ratio": 0.05}]});
    for method in [ComplexMethod::Full, ComplexMethod::Projection] {
        let a = run(&v, &options(DampingChoice::Auto, method));
        let modes = oscillating(&a);
        assert_eq!(modes.len(), 6, "{method:?}");
        for (m, r) in modes.iter().zip(&plain.result.modes) {
            let zeta = m.damping_ratio.unwrap();
            assert!((zeta - 0.05).abs() < 1e-9, "{method:?}: ζ {zeta}");
            assert!(
                (m.angular_frequency - r.angular_frequency).abs() < 1e-9 * r.angular_frequency,
                "{method:?}"
            );
            // The modal estimate φᵀCφ/2ω is exact here too.
            assert!((m.mse_damping_ratio.unwrap() - 0.05).abs() < 1e-9);
        }
    }
    // Frequency bands: the band of each mode's own frequency (the body's modes are the
    // model's), split between modes 3 and 4 of the undamped bar.
    let f = |i: usize| plain.result.modes[i].frequency_hz;
    let split = 0.5 * (f(2) + f(3));
    v["damping"] = json!({"component_modes": [{"part": "beams", "bands": [
        {"below_hz": split, "ratio": 0.01}, {"ratio": 0.2}]}]});
    let a = run(&v, &options(DampingChoice::Auto, ComplexMethod::Full));
    for (i, m) in oscillating(&a).iter().enumerate() {
        let expected = if i < 3 { 0.01 } else { 0.2 };
        assert!(
            (m.damping_ratio.unwrap() - expected).abs() < 1e-9,
            "mode {i}"
        );
    }
}

#[test]
fn a_free_body_leaves_its_rigid_modes_undamped() {
    // Free–free bar as one body: its six rigid modes get 2ζω = 0 and stay "rigid" entries;
    // the elastic modes get exactly ζ (classical damping, as above).
    let plain = run(&bar(10, false, 9), &AnalysisOptions::default());
    let mut v = bar(10, false, 9);
    v["damping"] = json!({"component_modes": [{"part": "beams", "ratio": 0.02}]});
    let a = run(&v, &options(DampingChoice::Auto, ComplexMethod::Full));
    assert_eq!(a.result.modes.len(), 9);
    assert!(a.result.modes[..6]
        .iter()
        .all(|m| m.kind == ModeKind::Rigid));
    for (m, r) in a.result.modes[6..].iter().zip(&plain.result.modes[6..]) {
        assert!((m.damping_ratio.unwrap() - 0.02).abs() < 1e-9);
        assert!((m.frequency_hz - r.frequency_hz).abs() < 1e-9 * r.frequency_hz);
    }
}

/// Two-part lumped chain of tests/reference/component_damping_reference.py: masses 1.0, 0.5
/// (part A), 0.8, 0.3 kg (part B) along x; springs ground–0 1000 and 0–1 2000 N/m (A),
/// 1–2 1500 and 2–3 3000 N/m (B); only ux free.
fn two_parts() -> Value {
    let masses = [1.0, 0.5, 0.8, 0.3];
    let parts = ["A", "A", "B", "B"];
    json!({
        "name": "two-parts",
        "points": (0..4).map(|i| [0.1 * (i + 1) as f64, 0.0, 0.0]).collect::<Vec<_>>(),
        "point_masses": (0..4).map(|i| json!({"point": i, "mass": masses[i], "part": parts[i]})).collect::<Vec<_>>(),
        "springs": [
            {"points": [0], "stiffness": 1000.0, "translation_axis": [1, 0, 0], "part": "A"},
            {"points": [0, 1], "stiffness": 2000.0, "translation_axis": [1, 0, 0], "part": "A"},
            {"points": [1, 2], "stiffness": 1500.0, "translation_axis": [1, 0, 0], "part": "B"},
            {"points": [2, 3], "stiffness": 3000.0, "translation_axis": [1, 0, 0], "part": "B"}
        ],
        "supports": (0..4).map(|i| json!({"at": {"point": i}, "fixed": ["uy", "uz", "rx", "ry", "rz"]})).collect::<Vec<_>>(),
        "modes": 4
    })
}

#[test]
fn two_part_lumped_model_matches_the_scipy_reference() {
    // Body A: 1 % below 8 Hz, 5 % above (its modes at 3.988 and 12.705 Hz); body B: 3 %
    // (free at its interface: its massless DOF 1 condensed, a rigid mode and one at 18.663 Hz).
    // Roots from tests/reference/component_damping_reference.py (scipy.linalg.eig of the
    // first-order form with C = C_A + C_B formed there independently).
    let reference: [(f64, f64); 4] = [
        (-0.099_360_341_245, 16.711_753_432_887),
        (-0.572_434_510_411, 46.232_412_901_486),
        (-3.611_193_951_420, 92.698_963_830_594),
        (-3.476_694_676_312, 120.763_869_308_087),
    ];
    let zeta = [
        0.005_945_431_491,
        0.012_380_721_679,
        0.038_926_615_547,
        0.028_777_272_689,
    ];
    let mut v = two_parts();
    v["damping"] = json!({"component_modes": [
        {"part": "A", "bands": [{"below_hz": 8.0, "ratio": 0.01}, {"ratio": 0.05}]},
        {"part": "B", "ratio": 0.03}
    ]});
    for method in [ComplexMethod::Full, ComplexMethod::Projection] {
        let a = run(&v, &options(DampingChoice::Auto, method));
        let modes = oscillating(&a);
        assert_eq!(modes.len(), 4, "{method:?}");
        for ((m, (re, im)), z) in modes.iter().zip(reference).zip(zeta) {
            let l = m.complex_eigenvalue.unwrap();
            assert!(
                (l[0] - re).abs() < 1e-8 && (l[1] - im).abs() < 1e-8,
                "{method:?}: {l:?} vs {re} {im}"
            );
            assert!((m.damping_ratio.unwrap() - z).abs() < 1e-10, "{method:?}");
        }
    }
}

#[test]
fn kinetic_energy_shares_sum_to_one_and_follow_the_masses() {
    // Shares T_A/T = Σ_{i∈A} mᵢφᵢ² / φᵀMφ of the undamped modes (scipy.linalg.eigh in
    // tests/reference/component_damping_reference.py: 0.369610208255, 0.679844379770,
    // 0.907462660986, 0.043082750989); point masses count under their `part`.
    let a = run(&two_parts(), &AnalysisOptions::default());
    let expected = [
        0.369_610_208_255,
        0.679_844_379_770,
        0.907_462_660_986,
        0.043_082_750_989,
    ];
    for (m, share) in a.result.modes.iter().zip(expected) {
        let t = &m.kinetic_energy_fraction;
        assert!((t["A"] - share).abs() < 1e-10, "{t:?}");
        let sum: f64 = t.values().sum();
        assert!((sum - 1.0).abs() < 1e-12, "{sum}");
    }
    // The shipped actuator: beams, shells and the drive's gear point mass; both kinds of share
    // add up to 1 in every mode, and the gear (part "drive") moves in the flapping mode.
    let root = env!("CARGO_MANIFEST_DIR");
    let file = format!("{root}/cases/baseline.json");
    let design = Design::load(std::path::Path::new(&file)).unwrap();
    let a = modal::analyze_design(&design, &file, &Default::default()).unwrap();
    for m in &a.result.modes {
        let kinetic: f64 = m.kinetic_energy_fraction.values().sum();
        let strain: f64 = m.strain_energy_fraction.values().sum();
        assert!((kinetic - 1.0).abs() < 1e-12, "mode {}: {kinetic}", m.mode);
        assert!((strain - 1.0).abs() < 1e-12, "mode {}: {strain}", m.mode);
    }
    assert!(a.result.modes[0].kinetic_energy_fraction["drive"] > 0.0);
}

fn refused(edit: impl FnOnce(&mut Value), names: &[&str]) {
    let mut v = two_parts();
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
fn bad_component_modes_name_the_key() {
    let set = |c: Value| move |v: &mut Value| v["damping"] = json!({"component_modes": [c]});
    refused(
        set(json!({"part": "wing", "ratio": 0.01})),
        &["damping.component_modes[0].part", "\"wing\""],
    );
    refused(
        set(
            json!({"part": "A", "bands": [{"below_hz": 100.0, "ratio": 0.01},
                                           {"below_hz": 50.0, "ratio": 0.1}, {"ratio": 1.0}]}),
        ),
        &["damping.component_modes[0].bands[1].below_hz", "ascend"],
    );
    refused(
        set(json!({"part": "A", "ratio": -0.01})),
        &["damping.component_modes[0].ratio", "[0, 10]"],
    );
    refused(
        set(json!({"part": "A", "bands": [{"below_hz": 100.0, "ratio": 0.01}, {"ratio": 11.0}]})),
        &["damping.component_modes[0].bands[1].ratio", "[0, 10]"],
    );
    refused(
        set(json!({"part": "A", "bands": [{"below_hz": 100.0, "ratio": 0.01}]})),
        &["damping.component_modes[0].bands[0].below_hz", "open-ended"],
    );
    refused(
        set(json!({"part": "A", "bands": [{"ratio": 0.01}, {"ratio": 0.1}]})),
        &[
            "damping.component_modes[0].bands[0].below_hz",
            "only the last",
        ],
    );
    refused(
        set(json!({"part": "A", "ratio": 0.01, "bands": [{"ratio": 0.1}]})),
        &["damping.component_modes[0]", "not both"],
    );
    refused(
        set(json!({"ratio": 0.01})),
        &["damping.component_modes[0]", "part"],
    );
    refused(
        |v| {
            v["damping"] = json!({"component_modes": [{"part": "A", "ratio": 0.01},
                                                      {"parts": ["B", "A"], "ratio": 0.01}]})
        },
        &["damping.component_modes[1].parts[1]", "already"],
    );
    // Non-finite: JSON text cannot carry NaN, and an overflowing literal is refused at its key.
    let mut v = two_parts();
    v["damping"] = json!({"component_modes": [{"part": "A", "ratio": 12345.678}]});
    let text = v.to_string().replace("12345.678", "1e999");
    let e = Design::from_json_str(&text, FILE).expect_err("refused");
    assert!(
        e.to_string().contains("damping.component_modes[0].ratio"),
        "{e}"
    );
    // A library caller's NaN is caught by validation.
    v["damping"] = json!({"component_modes": [{"part": "A", "ratio": 0.01}]});
    let mut design = Design::from_json_str(&v.to_string(), FILE).unwrap();
    design.damping.as_mut().unwrap().component_modes[0].ratio = Some(f64::NAN);
    let e = design.validate(FILE).expect_err("refused");
    assert!(
        e.to_string().contains("damping.component_modes[0].ratio") && e.is_input_error(),
        "{e}"
    );
}

#[test]
fn component_modes_are_a_non_proportional_source() {
    let mut v = two_parts();
    v["damping"] = json!({"component_modes": [{"part": "B", "ratio": 0.03}]});
    let design = Design::from_json_str(&v.to_string(), FILE).unwrap();
    let e = modal::analyze_design(
        &design,
        FILE,
        &options(DampingChoice::Proportional, ComplexMethod::Auto),
    )
    .expect_err("refused");
    assert!(e.to_string().contains("damping.component_modes[0]"), "{e}");
}

/// The shipped ADAMS-like damped actuators (cases/README.md, "ADAMS-like damped cases") are
/// the shipped baseline and optimized designs with the Rayleigh damping replaced by component
/// modal damping on the wing (spar, battens and membrane as one body) and on each link, with
/// ADAMS's default bands (docs/references.md, "Damping beyond Rayleigh": 1 % below 100 Hz, 10 %
/// below 1 kHz, 100 % above), and spring steel's loss factor 4e-4 on the compliant segment
/// (ibid., the middle of 2e-4 – 6e-4); nothing else changed. Their complex damping ratios agree
/// with the modal estimate φᵀCφ/(2ω) on the undamped modes (Johnson & Kienholz 1982) to 1 % for
/// modes 1–3, the light-damping limit in which the estimate is accurate, and the complex roots
/// of the projection meet the real modes' backward-error standard in the full model.
#[test]
fn shipped_adams_damped_actuators() {
    let root = env!("CARGO_MANIFEST_DIR");
    let read = |name: &str| -> Value {
        serde_json::from_str(&std::fs::read_to_string(format!("{root}/cases/{name}.json")).unwrap())
            .unwrap()
    };
    let bands = json!([{"below_hz": 100.0, "ratio": 0.01}, {"below_hz": 1000.0, "ratio": 0.1},
                       {"ratio": 1.0}]);
    let mut first_ratio = Vec::new();
    for name in ["baseline", "optimized"] {
        let damped = read(&format!("{name}-adams"));
        let mut plain = read(name);
        plain["name"] = json!(format!("{name}-adams"));
        plain["damping"] = json!({"component_modes": [
            {"parts": ["wing spar", "battens", "wing membrane"], "bands": bands},
            {"part": "crank", "bands": bands},
            {"part": "coupler", "bands": bands},
            {"part": "rocker", "bands": bands}
        ]});
        plain["actuator"]["compliant_segment"]["loss_factor"] = json!(0.0004);
        assert_eq!(damped, plain, "cases/{name}-adams.json");

        let file = format!("cases/{name}-adams.json");
        let design = Design::load(std::path::Path::new(&format!("{root}/{file}"))).unwrap();
        let a = modal::analyze_design(&design, &file, &Default::default()).unwrap();
        assert!(a.result.warnings.is_empty(), "{:?}", a.result.warnings);
        for m in a.result.modes.iter().take(3) {
            let (zeta, mse) = (m.damping_ratio.unwrap(), m.mse_damping_ratio.unwrap());
            println!(
                "{name} mode {}: ζ {zeta:.6e}, modal estimate {mse:.6e}",
                m.mode
            );
            assert!((zeta - mse).abs() < 0.01 * mse, "mode {}", m.mode);
            assert!(
                m.complex_residual.unwrap() < 1e-10,
                "{:?}",
                m.complex_residual
            );
        }
        first_ratio.push(a.result.modes[0].damping_ratio.unwrap());
    }
    println!(
        "flapping mode ζ: {:.4} % → {:.4} %",
        100.0 * first_ratio[0],
        100.0 * first_ratio[1]
    );
}
