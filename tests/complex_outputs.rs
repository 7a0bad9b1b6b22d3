//! Complex mode shapes in the reports (modal.json, complex_shapes.csv, VTU, figures) and the
//! comparison of complex modes (complex MAC, Δζ relative and in percentage points, strain
//! energy shares).
//!
//! Sources: the 2-DOF dashpot chain's closed form — its quartic roots (issue 13;
//! tests/reference/damping_reference.py) and the second equation of motion,
//! `m₂λ²ψ₂ + k₂(ψ₂ − ψ₁) = 0`, which fixes `ψ₂/ψ₁ = k₂/(m₂λ² + k₂)`; the complex MAC's
//! definition (Allemang 2003) and its invariance under complex scaling.

use flapmodal::design::Design;
use flapmodal::modal::complex::{ComplexMethod, DampingChoice};
use flapmodal::modal::mac::{complex_mac, mac};
use flapmodal::modal::{self, AnalysisOptions, ModalAnalysis, ModeKind};
use flapmodal::report;
use serde_json::{json, Value};

const DASHPOT_ROOTS: [(f64, f64); 2] = [
    (-2.948_026_100, 24.933_597_742),
    (-2.051_973_900, 79.631_759_734),
];

fn analyse(v: &Value, damping: DampingChoice) -> ModalAnalysis {
    let text = serde_json::to_string_pretty(v).unwrap();
    let design = Design::from_json_str(&text, "chain.json").unwrap();
    let options = AnalysisOptions {
        damping,
        complex_method: ComplexMethod::Auto,
        ..Default::default()
    };
    modal::analyze_design(&design, "chain.json", &options).unwrap()
}

/// m₁ = 1, m₂ = 0.5 kg, k₁ = 1000 (ground–m₁), k₂ = 2000 N/m (m₁–m₂), dashpot `c` on m₁.
fn chain(c: Option<f64>) -> Value {
    let mut v = json!({
        "name": "chain",
        "points": [[0.1, 0.0, 0.0], [0.2, 0.0, 0.0]],
        "point_masses": [{"point": 0, "mass": 1.0}, {"point": 1, "mass": 0.5}],
        "springs": [{"points": [0], "stiffness": 1000.0, "translation_axis": [1, 0, 0], "part": "ground spring"},
                    {"points": [0, 1], "stiffness": 2000.0, "translation_axis": [1, 0, 0], "part": "coupling spring"}],
        "supports": [{"at": {"point": 0}, "fixed": ["uy", "uz", "rx", "ry", "rz"]},
                     {"at": {"point": 1}, "fixed": ["uy", "uz", "rx", "ry", "rz"]}],
        "modes": 2
    });
    if let Some(c) = c {
        v["dampers"] = json!([{"points": [0], "coefficient": c, "translation_axis": [1, 0, 0]}]);
    }
    v
}

#[test]
fn complex_shape_of_the_dashpot_chain_matches_the_equation_of_motion() {
    let a = analyse(&chain(Some(10.0)), DampingChoice::Auto);
    assert_eq!(a.complex_shapes.len(), a.result.modes.len());
    for ((mode, psi), (re, im)) in a
        .result
        .modes
        .iter()
        .zip(&a.complex_shapes)
        .zip(DASHPOT_ROOTS)
    {
        let psi = psi.as_ref().expect("complex mode");
        // ux of the two points (6 DOFs per node).
        let (p1, p2) = ((psi.re[0], psi.im[0]), (psi.re[6], psi.im[6]));
        // ψᴴMψ = m₁|ψ₁|² + m₂|ψ₂|² = 1.
        let mass = (p1.0 * p1.0 + p1.1 * p1.1) + 0.5 * (p2.0 * p2.0 + p2.1 * p2.1);
        assert!((mass - 1.0).abs() < 1e-12, "{mass}");
        // ψ₂/ψ₁ = k₂/(m₂λ² + k₂) with λ from the quartic.
        let l2 = (re * re - im * im, 2.0 * re * im);
        let d = (0.5 * l2.0 + 2000.0, 0.5 * l2.1);
        let dd = d.0 * d.0 + d.1 * d.1;
        let expected = (2000.0 * d.0 / dd, -2000.0 * d.1 / dd);
        let n1 = p1.0 * p1.0 + p1.1 * p1.1;
        // ψ₂/ψ₁ = ψ₂ conj(ψ₁)/|ψ₁|²
        let ratio = (
            (p2.0 * p1.0 + p2.1 * p1.1) / n1,
            (p2.1 * p1.0 - p2.0 * p1.1) / n1,
        );
        assert!(
            (ratio.0 - expected.0).abs() < 1e-7 && (ratio.1 - expected.1).abs() < 1e-7,
            "mode {}: {ratio:?} vs {expected:?}",
            mode.mode
        );
        // The largest translation component is real and positive, and the report states it.
        let report = mode.complex_shape.as_ref().expect("modal.json shape");
        let (node, dir) = (report.reference_node, report.reference_direction.as_str());
        assert_eq!(dir, "ux");
        assert_eq!(report.phase_deg[node][0], 0.0);
        assert!(psi.re[node * 6] > 0.0 && psi.im[node * 6] == 0.0);
        let other = 1 - node;
        assert!(report.magnitude[node][0] >= report.magnitude[other][0]);
        // Magnitude and phase are those of ψ.
        let z = (psi.re[other * 6], psi.im[other * 6]);
        assert!((report.magnitude[other][0] - (z.0 * z.0 + z.1 * z.1).sqrt()).abs() < 1e-15);
        assert!((report.phase_deg[other][0] - z.1.atan2(z.0).to_degrees()).abs() < 1e-12);
    }
}

#[test]
fn reports_carry_complex_shapes_and_real_modes_keep_their_output() {
    let dir =
        std::env::temp_dir().join(format!("flapmodal-complex-outputs-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    // Damped: complex_shapes.csv, Re/Im point fields, Re ψ and Im ψ figures.
    let damped = analyse(&chain(Some(10.0)), DampingChoice::Auto);
    let out = report::write_modal_report(&dir.join("damped"), &damped).unwrap();
    let csv = std::fs::read_to_string(out.join("complex_shapes.csv")).unwrap();
    assert!(csv.starts_with("mode,node,x,y,z,ux_magnitude"));
    assert_eq!(csv.lines().count(), 1 + 2 * 2);
    let vtu = std::fs::read_to_string(out.join("mode_1.vtu")).unwrap();
    for field in [
        "\"displacement\"",
        "\"displacement_imag\"",
        "\"rotation_imag\"",
        "\"displacement_phase_deg\"",
    ] {
        assert!(vtu.contains(field), "{field}");
    }
    let all = std::fs::read_to_string(out.join("modes.vtu")).unwrap();
    assert!(all.contains("\"mode_2_imag\""));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("mode_1_imag.png") && out.join("mode_1_imag.png").exists());
    let json: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("modal.json")).unwrap()).unwrap();
    assert!(json["modes"][0]["complex_shape"]["magnitude"].is_array());
    // Undamped: no complex shapes anywhere.
    let plain = analyse(&chain(None), DampingChoice::Auto);
    assert!(plain.complex_shapes.iter().all(Option::is_none));
    let out = report::write_modal_report(&dir.join("plain"), &plain).unwrap();
    assert!(!out.join("complex_shapes.csv").exists());
    assert!(!out.join("mode_1_imag.png").exists());
    let vtu = std::fs::read_to_string(out.join("mode_1.vtu")).unwrap();
    assert!(!vtu.contains("_imag"));
    let json: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("modal.json")).unwrap()).unwrap();
    assert!(json["modes"][0].get("complex_shape").is_none());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn complex_mac_is_scale_invariant_and_reduces_to_the_mac() {
    // |ψₐᴴψ_b|²/((ψₐᴴψₐ)(ψ_bᴴψ_b)): unchanged by ψ → (a + ib)ψ; for real shapes the MAC.
    let re = [1.0, 0.2, -0.3, 0.0, 0.0, 0.0, 0.5, -1.0, 0.1, 0.0, 0.0, 0.0];
    let im = [0.1, 0.0, 0.4, 0.0, 0.0, 0.0, -0.2, 0.3, 0.0, 0.0, 0.0, 0.0];
    let (a, b) = (0.6, -1.7);
    let re2: Vec<f64> = re.iter().zip(&im).map(|(r, i)| a * r - b * i).collect();
    let im2: Vec<f64> = re.iter().zip(&im).map(|(r, i)| a * i + b * r).collect();
    assert!((complex_mac((&re, &im), (&re2, &im2)) - 1.0).abs() < 1e-14);
    let other = [0.3, 1.0, 0.0, 0.0, 0.0, 0.0, 0.2, 0.2, -0.5, 0.0, 0.0, 0.0];
    let zero = [0.0; 12];
    assert!((complex_mac((&re, &zero), (&other, &zero)) - mac(&re, &other)).abs() < 1e-15);
    // Orthogonal in the Hermitian sense: 0.
    let e1 = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let e2 = [0.0, 1.0, 0.0, 0.0, 0.0, 0.0];
    assert_eq!(complex_mac((&e1, &zero[..6]), (&zero[..6], &e2)), 0.0);
}

#[test]
fn compare_pairs_complex_modes_and_reports_the_damping_change_both_ways() {
    // Two dashpot chains, c = 10 and 20 N·s/m: modes pair one to one (complex MAC ≈ 1), Δζ is
    // given relative and in percentage points, beside each mode's strain energy shares.
    let a = analyse(&chain(Some(10.0)), DampingChoice::Auto);
    let b = analyse(&chain(Some(20.0)), DampingChoice::Auto);
    let c = modal::compare::compare(&a, &b);
    assert!(c.complex_mac);
    assert_eq!(c.pairs.len(), 2);
    for (i, p) in c.pairs.iter().enumerate() {
        assert_eq!((p.mode_a, p.mode_b), (i + 1, i + 1));
        assert!(p.mac.unwrap() > 0.9, "{p:?}");
        let (za, zb) = (p.damping_ratio[0].unwrap(), p.damping_ratio[1].unwrap());
        assert!((p.damping_ratio_change_pp.unwrap() - 100.0 * (zb - za)).abs() < 1e-12);
        assert!((p.damping_ratio_change_pct.unwrap() - 100.0 * (zb - za) / za).abs() < 1e-9);
        assert_eq!(
            p.strain_energy_fraction[0],
            a.result.modes[i].strain_energy_fraction
        );
        assert_eq!(
            p.strain_energy_fraction[1],
            b.result.modes[i].strain_energy_fraction
        );
        assert!(p.kind.iter().all(|k| *k == ModeKind::Elastic));
    }
    // A design against itself: complex MAC 1 on the diagonal, no change.
    let same = modal::compare::compare(&a, &a);
    for p in &same.pairs {
        assert!((p.mac.unwrap() - 1.0).abs() < 1e-12);
        assert_eq!(p.damping_ratio_change_pp, Some(0.0));
    }
    let md = report::comparison_markdown(&c);
    assert!(md.contains("complex MAC") && md.contains("Δζ [pp]"));
    assert!(md.contains("strain energy share A → B") && md.contains("kinetic energy share A → B"));
    // Real modes keep the real MAC.
    let plain = analyse(&chain(None), DampingChoice::Auto);
    assert!(!modal::compare::compare(&plain, &plain).complex_mac);
}
