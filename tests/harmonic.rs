//! Harmonic response (`flapmodal frf`, [`flapmodal::harmonic`]) against closed forms, between
//! its two methods, and against CalculiX's `*STEADY STATE DYNAMICS` on the exported deck.
//!
//! The SDOF-like structure: a light cantilever (E = 210 GPa, 10 mm × 10 mm, L = 1 m, density
//! 785 kg/m³, beam mass m_b = 0.0785 kg) with a heavy tip mass M = 10 kg. Its first mode is the
//! tip mass on the beam's tip stiffness k = 3EI/L³ = 525 N/m (f₁ ≈ 1.15 Hz); the next is the
//! beam's own, ≈ 116 Hz. Closed form (Chopra §3.2): H = 1/(k − m ω² + i c ω),
//! c = α m + β k for Rayleigh damping. The beam's own mass enters the one-DOF Rayleigh–Ritz model
//! on the static deflection shape ψ(ξ) = (3ξ² − ξ³)/2 as m = M + (33/140) m_b (Rayleigh's
//! effective mass) and, for base acceleration, as the generalised load −(M + (3/8) m_b) a
//! (∫ψ dξ = 3/8); for base rotation about the clamp, (M + (11/40) m_b) L θ̈ (∫ξψ dξ = 11/40).

mod common;

use common::ccx;
use common::Builder;
use flapmodal::design::Design;
use flapmodal::harmonic::{self, FrfOptions, FrfResult, Method};
use serde_json::{json, Value};

const E: f64 = 210e9;
const RHO_LIGHT: f64 = 785.0;
const SIDE: f64 = 0.01;
const LENGTH: f64 = 1.0;
const TIP_MASS: f64 = 10.0;
const ALPHA: f64 = 0.2;
const BETA: f64 = 1e-3;

fn tip_mass_cantilever(excitation: Value, elements: usize) -> Design {
    let mut b = Builder::new("tip-mass-cantilever");
    b.material("light", E, 0.3, RHO_LIGHT);
    b.rectangle("sq", SIDE, SIDE);
    let root = b.point([0.0; 3]);
    let tip = b.point([LENGTH, 0.0, 0.0]);
    b.beam_of(root, tip, "sq", "light", elements, Some([0.0, 0.0, 1.0]));
    b.support_point(root, &["ux", "uy", "uz", "rx", "ry", "rz"]);
    b.point_mass(tip, TIP_MASS);
    b.damping(json!({"rayleigh": {"alpha": ALPHA, "beta": BETA}}));
    b.v["harmonic"] = json!({
        "from_hz": 0.2, "to_hz": 4.0, "points": 60,
        "excitation": excitation,
        "responses": [ { "point": 1, "dof": "uz" } ]
    });
    b.design().expect("valid design")
}

fn stiffness() -> f64 {
    3.0 * E * (SIDE.powi(4) / 12.0) / LENGTH.powi(3)
}

fn beam_mass() -> f64 {
    RHO_LIGHT * SIDE * SIDE * LENGTH
}

/// 1/(k − mω² + icω) · load, as (re, im).
fn sdof(m: f64, load: f64, f_hz: f64) -> (f64, f64) {
    let k = stiffness();
    let c = ALPHA * m + BETA * k;
    let w = 2.0 * std::f64::consts::PI * f_hz;
    let (re, im) = (k - m * w * w, c * w);
    let d = re * re + im * im;
    (load * re / d, -load * im / d)
}

/// Largest |U − U_ref| / max|U_ref| over the curve of response 0.
fn curve_error(r: &FrfResult, reference: impl Fn(f64) -> (f64, f64)) -> f64 {
    let c = &r.responses[0];
    let mut max_ref: f64 = 0.0;
    let mut max_diff: f64 = 0.0;
    for (k, &f) in r.frequencies_hz.iter().enumerate() {
        let (re, im) = reference(f);
        max_ref = max_ref.max(re.hypot(im));
        max_diff = max_diff.max((c.real[k] - re).hypot(c.imag[k] - im));
    }
    max_diff / max_ref
}

fn run(design: &Design, method: Method) -> FrfResult {
    harmonic::analyze_design(design, "test.json", &FrfOptions { method })
        .expect("frf")
        .result
}

#[test]
fn tip_mass_cantilever_matches_the_sdof_frf() {
    let d = tip_mass_cantilever(json!({"point": 1, "force": [0.0, 0.0, 1.0]}), 8);
    let r = run(&d, Method::Modal);
    let m_eff = TIP_MASS + 33.0 / 140.0 * beam_mass();
    // Against the Rayleigh–Ritz SDOF with the beam's effective mass: what is left is the
    // second-order mass error O((m_b/M)²) ≈ 6e-5, the Timoshenko shear flexibility
    // E h²/(4κG L²) ≈ 8e-5 of k, and the higher modes (≥ 100 times f₁, quasi-static). Near the
    // peak a relative frequency error δ becomes δ/ζ in H (ζ ≈ 0.017): ≲ 1e-2 in all.
    let ritz = curve_error(&r, |f| sdof(m_eff, 1.0, f));
    // With the tip mass alone (the beam's own mass ignored): the frequency is high by
    // ½ (33/140) m_b/M ≈ 9.3e-4, ≈ 5 % of the peak over ζ.
    let plain = curve_error(&r, |f| sdof(TIP_MASS, 1.0, f));
    println!(
        "SDOF: curve error vs m = M + 33/140 m_b: {ritz:.3e}; vs m = M: {plain:.3e}; peak {:?}",
        r.peaks.first().map(|p| (p.frequency_hz, p.magnitude))
    );
    assert!(ritz < 1e-2, "{ritz}");
    assert!(plain > ritz && plain < 0.1, "{plain}");
    // The peak against the SDOF's: |H|max = 1/(c ω_d) at ω = ω_n √(1 − 2ζ²) (Chopra §3.2).
    let k = stiffness();
    let wn = (k / m_eff).sqrt();
    let zeta = (ALPHA * m_eff + BETA * k) / (2.0 * (k * m_eff).sqrt());
    let peak_hz = wn * (1.0 - 2.0 * zeta * zeta).sqrt() / (2.0 * std::f64::consts::PI);
    let peak_mag = 1.0 / (2.0 * zeta * k * (1.0 - zeta * zeta).sqrt());
    let p = &r.peaks[0];
    println!(
        "peak {:.6} Hz {:.6e} m vs closed form {peak_hz:.6} Hz {peak_mag:.6e} m",
        p.frequency_hz, p.magnitude
    );
    // The grid's band spacing ζf/4 bounds the sampled peak to 0.8 % below the continuous one
    // (flapmodal::harmonic::grid), plus the model error above.
    assert!((p.frequency_hz / peak_hz - 1.0).abs() < zeta / 4.0);
    assert!((p.magnitude / peak_mag - 1.0).abs() < 0.02);
}

#[test]
fn base_acceleration_and_rotation_match_their_closed_forms() {
    let m_eff = TIP_MASS + 33.0 / 140.0 * beam_mass();
    let a = 9.81;
    let d = tip_mass_cantilever(json!({"base_acceleration": [0.0, 0.0, a]}), 8);
    let r = run(&d, Method::Modal);
    assert!(r.response_quantity.contains("relative to the moving base"));
    // Relative tip displacement u = −(M + 3/8 m_b) a / (k − m ω² + i c ω).
    let load = -(TIP_MASS + 3.0 / 8.0 * beam_mass()) * a;
    let e = curve_error(&r, |f| sdof(m_eff, load, f));
    println!("base acceleration: curve error {e:.3e}");
    assert!(e < 1e-2, "{e}");

    // Rotation about y through the clamp: the tip's rigid translation is e_y × (L, 0, 0) = −L e_z
    // per unit θ, so the load is +(M + 11/40 m_b) L θ̈ along z.
    let theta = 2.0;
    let d = tip_mass_cantilever(
        json!({"base_rotation": {"point": 0, "axis": [0.0, 1.0, 0.0], "amplitude_rad_s2": theta}}),
        8,
    );
    let r = run(&d, Method::Direct);
    let load = (TIP_MASS + 11.0 / 40.0 * beam_mass()) * LENGTH * theta;
    let e = curve_error(&r, |f| sdof(m_eff, load, f));
    println!("base rotation: curve error {e:.3e}");
    assert!(e < 1e-2, "{e}");
}

/// A cantilever with a dashpot and a loss factor on top of Rayleigh damping: all damping
/// kinds, non-proportional.
fn damped_cantilever(modes: Option<usize>, non_proportional: bool) -> Design {
    let mut b = Builder::new("damped-cantilever");
    b.rectangle("bar", 0.02, 0.01);
    let root = b.point([0.0; 3]);
    let tip = b.point([0.6, 0.0, 0.0]);
    let mid = b.point([0.3, 0.0, 0.0]);
    b.beam(root, mid, "bar", 3, Some([0.0, 0.0, 1.0]));
    b.beam(mid, tip, "bar", 3, Some([0.0, 0.0, 1.0]));
    b.support_point(root, &["ux", "uy", "uz", "rx", "ry", "rz"]);
    b.damping(json!({"rayleigh": {"alpha": 1.0, "beta": 2e-5}}));
    if non_proportional {
        b.v["materials"]["steel"]["loss_factor"] = json!(0.02);
        b.v["dampers"] =
            json!([{"points": [1], "coefficient": 3.0, "translation_axis": [0, 0, 1]}]);
    }
    b.v["harmonic"] = json!({
        "from_hz": 1.0, "to_hz": 400.0, "points": 200,
        "excitation": {"point": 2, "force": [0.0, 0.3, 1.0], "moment": [0.0, 0.1, 0.0]},
        "responses": [ { "point": 1, "dof": "uz" }, { "point": 1, "dof": "uy" }, { "point": 2, "dof": "ry" } ]
    });
    if let Some(m) = modes {
        b.v["harmonic"]["modes"] = json!(m);
    }
    b.design().expect("valid design")
}

fn max_curve_difference(a: &FrfResult, b: &FrfResult) -> f64 {
    assert_eq!(a.frequencies_hz, b.frequencies_hz);
    a.responses
        .iter()
        .zip(&b.responses)
        .map(|(x, y)| {
            let scale = y.magnitude.iter().copied().fold(0.0, f64::max);
            (0..x.real.len())
                .map(|k| (x.real[k] - y.real[k]).hypot(x.imag[k] - y.imag[k]))
                .fold(0.0, f64::max)
                / scale
        })
        .fold(0.0, f64::max)
}

#[test]
fn modal_superposition_with_all_modes_equals_the_direct_solve() {
    // 6 elements, 36 reduced DOFs: every mode kept, the residual correction is then zero and
    // the projection exact, so the two methods agree to round-off of the eigen solve (the
    // issue's 1e-6, on the largest difference over each curve relative to its peak).
    for non_proportional in [false, true] {
        let all = damped_cantilever(Some(36), non_proportional);
        let modal = run(&all, Method::Modal);
        let direct = run(&all, Method::Direct);
        let diff = max_curve_difference(&modal, &direct);
        println!("non-proportional {non_proportional}: modal (36 modes) vs direct {diff:.3e}");
        assert!(diff < 1e-6, "{diff}");
        // With the default modes (up to 2 × to_hz) and the residual correction: close, and
        // much closer than without the correction (its size is shown, not asserted tight).
        let default = run(&damped_cantilever(None, non_proportional), Method::Modal);
        let diff = max_curve_difference(&default, &direct);
        println!(
            "non-proportional {non_proportional}: modal ({} modes + residual) vs direct {diff:.3e}",
            default.modes_used
        );
        assert!(diff < 1e-2, "{diff}");
        assert_eq!(
            non_proportional,
            default.warnings.iter().any(|w| w.contains("projected")),
            "{:?}",
            default.warnings
        );
    }
}

#[test]
fn ccx_steady_state_dynamics_matches_on_the_exported_deck() {
    if !ccx::available("ccx_steady_state_dynamics_matches_on_the_exported_deck") {
        return;
    }
    let text = std::fs::read_to_string("cases/cantilever-frf.json").expect("case");
    let design = Design::from_json_str(&text, "cases/cantilever-frf.json").expect("design");
    let mesh = flapmodal::mesh::Mesh::generate(&design, "case").expect("mesh");
    let modes = 12;
    let deck = flapmodal::export::calculix::write_inp_step(
        &design,
        &mesh,
        &flapmodal::export::calculix::Step::SteadyState { modes },
        "cases/cantilever-frf.json",
    )
    .expect("deck");
    assert!(deck.contains("*STEADY STATE DYNAMICS") && deck.contains("*MODAL DAMPING, RAYLEIGH"));
    let dat = ccx::run(&deck);
    let ccx_hz = ccx::frequencies(&dat);
    // Tip (points[1]) and midspan (points[2]) uz.
    for (point, response) in [(1usize, 0usize), (2, 1)] {
        let node = mesh.point_nodes[point].expect("node") + 1;
        let table = ccx::steady_state_displacements(&dat, node);
        assert!(table.len() > 50, "ccx printed {} frequencies", table.len());
        let freqs: Vec<f64> = table.iter().map(|t| t.0).collect();
        let ours = harmonic::analyze_at(
            &design,
            "cases/cantilever-frf.json",
            &FrfOptions::default(),
            &freqs,
        )
        .expect("frf")
        .result;
        // ccx expands each B31 beam into C3D8I bricks, so its natural frequencies differ from
        // flapmodal's Timoshenko frame by a relative δᵢ (tests/export_calculix.rs). At a
        // resonance a frequency shift δ changes H by about δ/ζ of the peak (H ∝ 1/(δ + iζ)):
        // the pointwise bound is that, measured here, plus 1 % for ccx's modal truncation
        // (no residual correction) off resonance.
        // The modes that respond (a peak of this response within 1 % of their frequency),
        // each weighted by its peak's share of the largest one.
        let full = harmonic::analyze_design(&design, "case", &FrfOptions::default())
            .expect("frf")
            .result;
        let largest = full.responses[response]
            .magnitude
            .iter()
            .copied()
            .fold(0.0, f64::max);
        let shift_over_zeta = full
            .natural_frequencies
            .iter()
            .zip(&ccx_hz)
            .filter_map(|(m, f)| {
                let peak = full.peaks.iter().find(|p| {
                    p.point == point && (p.frequency_hz / m.frequency_hz - 1.0).abs() < 0.01
                })?;
                Some((f / m.frequency_hz - 1.0).abs() / m.damping_ratio * peak.magnitude / largest)
            })
            .fold(0.0, f64::max);
        let c = &ours.responses[response];
        let scale = c.magnitude.iter().copied().fold(0.0, f64::max);
        let ccx_peak = table
            .iter()
            .map(|(_, re, im)| re[2].hypot(im[2]))
            .fold(0.0, f64::max);
        let mut worst: f64 = 0.0;
        let mut worst_at = 0.0;
        for (k, (f, re, im)) in table.iter().enumerate() {
            let d = (c.real[k] - re[2]).hypot(c.imag[k] - im[2]) / scale;
            if d > worst {
                worst = d;
                worst_at = *f;
            }
        }
        // Each code's peak at its own resonance (ccx samples exactly at its eigenfrequencies,
        // flapmodal's grid at its own): the same to the modal truncation and the ~ζ²
        // difference between |H(ωₙ)| and the continuous maximum.
        let our_peak = largest;
        println!(
            "ccx vs flapmodal, points[{point}] uz at {} ccx frequencies: largest difference {worst:.3e} of the peak at {worst_at:.3} Hz (bound from the frequency shifts: max δ/ζ × peak share = {shift_over_zeta:.3e}); peaks {ccx_peak:.6e} (ccx) vs {our_peak:.6e} m",
            table.len()
        );
        assert!(worst < 1.2 * shift_over_zeta + 0.01, "{worst}");
        assert!((our_peak / ccx_peak - 1.0).abs() < 0.01);
    }
}

#[test]
fn bad_harmonic_sections_name_the_key() {
    let base = {
        let d = tip_mass_cantilever(json!({"point": 1, "force": [0.0, 0.0, 1.0]}), 2);
        serde_json::to_value(&d).expect("json")
    };
    let cases: Vec<(Value, &str)> = vec![
        (json!({"from_hz": 5.0, "to_hz": 5.0}), "harmonic.to_hz"),
        (json!({"from_hz": 0.0}), "harmonic.from_hz"),
        (json!({"points": 1}), "harmonic.points"),
        (json!({"points": 100_001}), "harmonic.points"),
        (json!({"excitation": {}}), "harmonic.excitation"),
        (
            json!({"excitation": {"point": 1, "force": [0, 0, 1], "base_acceleration": [0, 0, 1]}}),
            "harmonic.excitation",
        ),
        (json!({"responses": []}), "harmonic.responses"),
        (
            json!({"responses": [{"point": 1, "dof": "uw"}]}),
            "harmonic.responses[0].dof",
        ),
        (
            json!({"responses": [{"point": 9, "dof": "ux"}]}),
            "harmonic.responses[0].point",
        ),
        (
            json!({"excitation": {"base_rotation": {"point": 0, "axis": [0, 0, 0], "amplitude_rad_s2": 1.0}}}),
            "harmonic.excitation.base_rotation.axis",
        ),
        (
            json!({"excitation": {"force": [0, 0, 1]}}),
            "harmonic.excitation.point",
        ),
    ];
    for (patch, key) in cases {
        let mut v = base.clone();
        for (k, x) in patch.as_object().expect("object") {
            v["harmonic"][k] = x.clone();
        }
        let e = Design::from_json_str(&v.to_string(), "bad.json").expect_err(key);
        let message = e.to_string();
        assert!(
            message.contains("bad.json") && message.contains(key) && e.is_input_error(),
            "{key}: {message}"
        );
    }
    // `frf` on a design without the section.
    let mut v = base.clone();
    v.as_object_mut().expect("object").remove("harmonic");
    let d = Design::from_json_str(&v.to_string(), "bare.json").expect("valid");
    let e =
        harmonic::analyze_design(&d, "bare.json", &FrfOptions::default()).expect_err("no section");
    assert!(e.to_string().contains("harmonic"), "{e}");
}

#[test]
fn ccx_base_acceleration_matches_on_the_exported_deck() {
    if !ccx::available("ccx_base_acceleration_matches_on_the_exported_deck") {
        return;
    }
    // The shipped cantilever on a shaker table: base acceleration 9.81 m/s² along z, the tip
    // response relative to the base. ccx gets it as gravity −a (the relative formulation's
    // inertial load −M r a), so both codes report the relative displacement.
    let text = std::fs::read_to_string("cases/cantilever-frf.json").expect("case");
    let mut v: Value = serde_json::from_str(&text).expect("json");
    v["harmonic"]["excitation"] = json!({"base_acceleration": [0.0, 0.0, 9.81]});
    let design = Design::from_json_str(&v.to_string(), "shaker.json").expect("design");
    let mesh = flapmodal::mesh::Mesh::generate(&design, "shaker.json").expect("mesh");
    let deck = flapmodal::export::calculix::write_inp_step(
        &design,
        &mesh,
        &flapmodal::export::calculix::Step::SteadyState { modes: 12 },
        "shaker.json",
    )
    .expect("deck");
    assert!(deck.contains("GRAV"));
    let dat = ccx::run(&deck);
    let node = mesh.point_nodes[1].expect("node") + 1;
    let table = ccx::steady_state_displacements(&dat, node);
    let ccx_peak = table
        .iter()
        .map(|(_, re, im)| re[2].hypot(im[2]))
        .fold(0.0, f64::max);
    let ours = run(&design, Method::Modal);
    let our_peak = ours.responses[0]
        .magnitude
        .iter()
        .copied()
        .fold(0.0, f64::max);
    // Low-frequency limit, both codes: the static relative deflection under the inertial
    // load −ρA a, u = −q L⁴/(8EI) with q = ρ A a (Roark, cantilever under uniform load).
    let q = 7850.0 * 0.02 * 0.01 * 9.81;
    let static_tip = -q / (8.0 * 210e9 * (0.02 * 0.01f64.powi(3) / 12.0));
    let (f0, re0, _) = table[0];
    println!(
        "ccx vs flapmodal, base acceleration, tip uz: peaks {ccx_peak:.6e} (ccx) vs {our_peak:.6e} m; at {f0} Hz ccx {:.6e}, flapmodal {:.6e}, static closed form {static_tip:.6e} m",
        re0[2], ours.responses[0].real[0]
    );
    // The peak: as for the force case, within 1 % (modal truncation, f₁ shift ~6e-4).
    assert!((our_peak / ccx_peak - 1.0).abs() < 0.01);
    // At 1 Hz (f/f₁ = 0.12): the static value amplified by 1/(1 − (f/f₁)²) = 1.0145 and
    // ~1 % from the higher modes' share; sign negative (the tip lags the base).
    assert!(re0[2] < 0.0 && ours.responses[0].real[0] < 0.0);
    assert!((ours.responses[0].real[0] / static_tip - 1.0).abs() < 0.03);
}

#[test]
fn frf_command_writes_its_report_folder_and_refuses_bad_input() {
    let out = tempfile::tempdir().expect("temp dir");
    let exe = env!("CARGO_BIN_EXE_flapmodal");
    let run = std::process::Command::new(exe)
        .args(["frf", "cases/cantilever-frf.json", "--json", "--out"])
        .arg(out.path())
        .output()
        .expect("run");
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let v: Value = serde_json::from_slice(&run.stdout).expect("json");
    assert_eq!(v["method"], "modal");
    assert!(v["peaks"].as_array().is_some_and(|p| !p.is_empty()));
    let dir = out.path().join("frf-cantilever-frf");
    for f in [
        "frf.json",
        "frf.csv",
        "report.md",
        "bode_magnitude.png",
        "bode_magnitude.svg",
        "bode_phase.png",
        "bode_phase.svg",
    ] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    let csv = std::fs::read_to_string(dir.join("frf.csv")).expect("csv");
    assert!(csv.starts_with("frequency_hz,p1_uz_magnitude_m,p1_uz_phase_deg"));
    assert_eq!(
        csv.lines().count(),
        1 + v["frequencies_hz"].as_array().expect("array").len()
    );
    // A design without a harmonic section: exit 2, naming the key.
    let bare = std::process::Command::new(exe)
        .args(["frf", "cases/cantilever-beam.json", "--out"])
        .arg(out.path())
        .output()
        .expect("run");
    assert_eq!(bare.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bare.stderr).contains("harmonic"));
}
