//! Verification of the mode-by-mode comparison of two designs and of the modal sweep over the
//! crank angle (issue 3).
//!
//! Order: identities (a design compared with itself pairs every mode with itself at MAC 1 and
//! 0 % change; a sweep at one angle is a plain analysis at that angle; the mechanism closes
//! after a full crank turn), then the `compare --json` contract and the order-pairing fallback,
//! then the sweep's continuity and tracking, then `--crank-angles` parsing.
//!
//! All cases use the baseline actuator with a coarse 6 × 2 wing (≈ 250 DOF, tens of ms each).

use approx::assert_relative_eq;
use flapmodal::design::Design;
use flapmodal::modal::compare::{compare, Pairing};
use flapmodal::modal::sweep::{parse_crank_angles, sweep, HARMONICS};
use flapmodal::modal::{analyze_design, AnalysisOptions, ModalAnalysis};
use flapmodal::Error;
use serde_json::{json, Value};

/// The K = 1.1, ψ = 50° crank-rocker of the closed-form synthesis (a 8.9084, b 27.0163,
/// c 21.5561 mm on d = 30 mm, `examples/size_crank_rocker.rs`) with the battened 300 mm wing:
/// a fixed fixture, independent of the optimiser that writes `cases/baseline.json`.
const BASELINE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/fixtures/actuator-k1.1.json"
);

fn coarse_json(spanwise: usize) -> Value {
    let text = std::fs::read_to_string(BASELINE).expect("the actuator fixture is readable");
    let mut v: Value = serde_json::from_str(&text).expect("JSON");
    // Battens every spanwise/3 divisions (count 3 must divide the spanwise divisions).
    v["actuator"]["wing"]["elements"] = json!([spanwise, 2]);
    v
}

fn design(v: &Value) -> Design {
    Design::from_json_str(&v.to_string(), "coarse.json").expect("valid design")
}

fn analysis(v: &Value) -> ModalAnalysis {
    analyze_design(&design(v), "coarse.json", &AnalysisOptions::default()).expect("analyses")
}

fn with_crank_angle(v: &Value, deg: f64) -> Value {
    let mut w = v.clone();
    w["actuator"]["crank_angle_deg"] = json!(deg);
    w
}

fn cli(args: &[&std::ffi::OsStr]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_flapmodal"))
        .args(args)
        .output()
        .expect("the CLI runs")
}

// ---------------------------------------------------------------------------------------------
// compare: identities
// ---------------------------------------------------------------------------------------------

/// A design against itself: MAC pairing, the identity pairing, diagonal MAC 1, 0 % changes.
/// (Off-diagonal MACs need not vanish: the MAC uses translations only and is not M-weighted, so
/// distinct M-orthogonal modes can share translation patterns. The matrix is symmetric.)
#[test]
fn a_design_compared_with_itself_pairs_each_mode_with_itself() {
    let v = coarse_json(6);
    let a = analysis(&v);
    let n = a.result.modes.len();
    assert!(n >= 6);
    // The same analysis twice, and an independent second analysis (the pipeline is
    // deterministic, so it must give the same shapes).
    let b = analysis(&v);
    for other in [&a, &b] {
        let c = compare(&a, other);
        assert_eq!(c.pairing, Pairing::Mac);
        assert!(c.meshes_correspond);
        assert!(c.warnings.is_empty(), "{:?}", c.warnings);
        assert_eq!(c.pairs.len(), n);
        assert_eq!(c.mac_matrix.len(), n);
        for (i, p) in c.pairs.iter().enumerate() {
            assert_eq!((p.mode_a, p.mode_b), (i + 1, i + 1));
            let mac = p.mac.expect("MAC pairing reports the MAC");
            assert!((mac - 1.0).abs() <= 1e-9, "mode {}: MAC {mac}", i + 1);
            assert!((c.mac_matrix[i][i] - 1.0).abs() <= 1e-9);
            assert!(p.frequency_change_pct.expect("non-zero frequency").abs() <= 1e-9);
            assert!(p.damping_ratio_change_pct.expect("damped").abs() <= 1e-9);
            assert_eq!(p.frequency_hz[0], a.result.modes[i].frequency_hz);
            for j in 0..n {
                let m = c.mac_matrix[i][j];
                assert!((0.0..=1.0).contains(&m));
                assert!((m - c.mac_matrix[j][i]).abs() <= 1e-9);
            }
        }
        let mech = c.mechanism.expect("both designs are actuators");
        for pair in [
            &mech.time_ratio,
            &mech.prbm_stiffness,
            &mech.rocker_swing_deg,
            &mech.transmission_angle_min_deg,
            &mech.potential_energy_max,
        ] {
            assert_eq!(pair.a, pair.b);
            assert_eq!(pair.change_pct, Some(0.0));
        }
        // V_min = 0 (the segment is unstressed mid-swing): no percentage of zero.
        assert_eq!(mech.potential_energy_min.a, 0.0);
        assert_eq!(mech.potential_energy_min.change_pct, None);
    }
}

/// Different wing divisions: the meshes do not correspond, so modes are paired by order, the
/// MAC is not reported and a warning says why.
#[test]
fn different_divisions_fall_back_to_order_pairing_with_a_warning() {
    let a = analysis(&coarse_json(6));
    let b = analysis(&coarse_json(12));
    let c = compare(&a, &b);
    assert_eq!(c.pairing, Pairing::Order);
    assert!(!c.meshes_correspond);
    assert!(c.mac_matrix.is_empty());
    assert_eq!(
        c.pairs.len(),
        a.result.modes.len().min(b.result.modes.len())
    );
    for (i, p) in c.pairs.iter().enumerate() {
        assert_eq!((p.mode_a, p.mode_b), (i + 1, i + 1));
        assert_eq!(p.mac, None);
        let (fa, fb) = (
            a.result.modes[i].frequency_hz,
            b.result.modes[i].frequency_hz,
        );
        assert_relative_eq!(
            p.frequency_change_pct.unwrap(),
            (fb - fa) / fa * 100.0,
            max_relative = 1e-12
        );
    }
    assert!(
        c.warnings.iter().any(|w| w.contains("do not correspond")),
        "{:?}",
        c.warnings
    );
}

// ---------------------------------------------------------------------------------------------
// compare: the --json contract
// ---------------------------------------------------------------------------------------------

/// `compare --json A B` prints `{ a, b, pairs: [{mode_a, mode_b, mac, frequency_hz,
/// frequency_change_pct, damping_ratio, damping_ratio_change_pct}], mechanism, … }`; with
/// different divisions it pairs by order and warns on stderr.
#[test]
fn cli_compare_json_has_the_contract_keys() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, v: &Value| {
        let mut v = v.clone();
        v["name"] = json!(name);
        let path = dir.path().join(format!("{name}.json"));
        std::fs::write(&path, v.to_string()).unwrap();
        path
    };
    let a = write("coarse-a", &coarse_json(6));
    let b = write("coarse-b", &coarse_json(6));
    let fine = write("coarse-12", &coarse_json(12));
    let out = dir.path().join("reports");

    let run = cli(&[
        "compare".as_ref(),
        a.as_os_str(),
        b.as_os_str(),
        "--json".as_ref(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let c: Value = serde_json::from_slice(&run.stdout).expect("stdout is JSON");
    assert_eq!(c["a"], "coarse-a");
    assert_eq!(c["b"], "coarse-b");
    assert_eq!(c["pairing"], "mac");
    assert!(c["mechanism"].is_object());
    let pairs = c["pairs"].as_array().expect("pairs is an array");
    assert!(!pairs.is_empty());
    let keys = [
        "mode_a",
        "mode_b",
        "mac",
        "frequency_hz",
        "frequency_change_pct",
        "damping_ratio",
        "damping_ratio_change_pct",
        // Beyond the contract: what each mode is and where its energy sits.
        "kind",
        "dominant_part",
    ];
    for (i, p) in pairs.iter().enumerate() {
        let obj = p.as_object().unwrap();
        let mut found: Vec<&str> = obj.keys().map(String::as_str).collect();
        found.sort_unstable();
        let mut expected = keys.to_vec();
        expected.sort_unstable();
        assert_eq!(found, expected);
        assert_eq!(p["mode_a"], json!(i + 1));
        assert_eq!(p["mode_b"], json!(i + 1));
        assert!((p["mac"].as_f64().unwrap() - 1.0).abs() <= 1e-9);
        assert_eq!(p["frequency_hz"].as_array().unwrap().len(), 2);
        assert_eq!(p["damping_ratio"].as_array().unwrap().len(), 2);
        assert!(p["frequency_change_pct"].as_f64().unwrap().abs() <= 1e-9);
        // A design against itself: the same kind and the same dominant part on both sides.
        assert_eq!(p["kind"][0], p["kind"][1]);
        assert_eq!(p["dominant_part"][0], p["dominant_part"][1]);
    }
    assert!(out
        .join("compare-coarse-a-coarse-b")
        .join("compare.json")
        .is_file());

    let run = cli(&[
        "compare".as_ref(),
        a.as_os_str(),
        fine.as_os_str(),
        "--json".as_ref(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert!(run.status.success());
    let c: Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(c["pairing"], "order");
    assert!(c["pairs"]
        .as_array()
        .unwrap()
        .iter()
        .all(|p| p["mac"].is_null()));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        stderr.contains("warning:") && stderr.contains("do not correspond"),
        "{stderr}"
    );
}

// ---------------------------------------------------------------------------------------------
// sweep
// ---------------------------------------------------------------------------------------------

/// A sweep over 0°…8° in 2° steps: each angle is exactly a direct analysis at that angle; the
/// tracks keep their shapes (MAC to the previous angle ≥ cos² of twice the largest rocker turn
/// per step: the wing, which carries most of each mode's motion, turns with the rocker by at
/// most |ω₄/ω₂|max × 2° ≈ 1°) and vary smoothly (the midpoint of three neighbours deviates from
/// their chord by at most ¼ of the chord's rise, i.e. the 2° step resolves the curvature).
#[test]
fn sweep_tracks_are_continuous_and_match_direct_analyses() {
    let v = coarse_json(6);
    let d = design(&v);
    let angles = parse_crank_angles("0:8:2").unwrap();
    let sw = sweep(&d, "coarse.json", &angles, &AnalysisOptions::default()).unwrap();
    assert_eq!(sw.crank_angles_deg, angles);
    assert!(sw.warnings.is_empty(), "{:?}", sw.warnings);
    let f_flap = 4.5; // the baseline's flapping_frequency_hz
    assert_eq!(sw.flapping_frequency_hz, f_flap);
    assert_eq!(sw.harmonics_hz.len(), HARMONICS);
    for (n, h) in sw.harmonics_hz.iter().enumerate() {
        assert_relative_eq!(*h, (n + 1) as f64 * f_flap, max_relative = 1e-15);
    }

    // Identity: every angle is a plain analysis of the design meshed at that angle.
    for (k, &angle) in angles.iter().enumerate() {
        let direct = analysis(&with_crank_angle(&v, angle));
        for t in &sw.tracks {
            let m = &direct.result.modes[t.mode[k] - 1];
            assert_relative_eq!(t.frequency_hz[k], m.frequency_hz, max_relative = 1e-12);
            assert_eq!(t.damping_ratio[k], m.damping_ratio);
        }
    }

    let ex = d.expand_actuator("coarse.json").unwrap().unwrap();
    let step_deg = 2.0;
    let w4_over_w2 = ex.mechanism.rocker_angular_velocity_max_abs_deg_s / (360.0 * f_flap);
    let rocker_turn = (w4_over_w2 * step_deg).to_radians();
    let mac_min = (2.0 * rocker_turn).cos().powi(2);
    assert!(mac_min > 0.99, "{mac_min}");
    for t in &sw.tracks {
        assert_eq!(t.mac[0], 1.0);
        for (angle, mac) in angles.iter().zip(&t.mac).skip(1) {
            assert!(*mac >= mac_min, "track {} at {angle}°: MAC {mac}", t.track);
        }
        for k in 1..angles.len() - 1 {
            let f = &t.frequency_hz;
            let chord_mid = 0.5 * (f[k - 1] + f[k + 1]);
            let rise = (f[k + 1] - f[k - 1]).abs();
            assert!(
                (f[k] - chord_mid).abs() <= 0.25 * rise + 1e-9 * f[k],
                "track {}: {:?}",
                t.track,
                f
            );
        }
        // The resonance margin is the smallest |f − n f_flap|/(n f_flap) over the stroke.
        let (mut margin, mut nearest) = (f64::INFINITY, 0);
        for &f in &t.frequency_hz {
            for (n, h) in sw.harmonics_hz.iter().enumerate() {
                if (f - h).abs() / h < margin {
                    margin = (f - h).abs() / h;
                    nearest = n + 1;
                }
            }
        }
        assert_eq!(t.resonance_margin, margin);
        assert_eq!(t.nearest_harmonic, nearest);
    }
}

/// A full crank turn brings the linkage back: 0° and 360° give the same modes.
#[test]
fn sweep_closes_after_a_full_crank_turn() {
    let d = design(&coarse_json(6));
    let angles = parse_crank_angles("0:360:360").unwrap();
    assert_eq!(angles, vec![0.0, 360.0]);
    let sw = sweep(&d, "coarse.json", &angles, &AnalysisOptions::default()).unwrap();
    for t in &sw.tracks {
        assert_eq!(t.mode[0], t.mode[1]);
        assert_relative_eq!(t.frequency_hz[0], t.frequency_hz[1], max_relative = 1e-9);
        assert!(
            t.mac[1] >= 1.0 - 1e-9,
            "track {}: MAC {}",
            t.track,
            t.mac[1]
        );
    }
}

#[test]
fn sweep_refuses_a_plain_design_and_no_angles() {
    let plate =
        Design::load(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/cantilever-plate.json").as_ref())
            .unwrap();
    let err = sweep(&plate, "plate.json", &[0.0], &AnalysisOptions::default()).unwrap_err();
    assert!(
        matches!(&err, Error::Invalid { path, .. } if path == "actuator"),
        "{err}"
    );
    assert!(err.is_input_error());
    let d = design(&coarse_json(6));
    let err = sweep(&d, "coarse.json", &[], &AnalysisOptions::default()).unwrap_err();
    assert!(
        matches!(&err, Error::Invalid { path, .. } if path == "--crank-angles"),
        "{err}"
    );
}

#[test]
fn crank_angle_ranges_parse() {
    assert_eq!(
        parse_crank_angles("0:90:30").unwrap(),
        vec![0.0, 30.0, 60.0, 90.0]
    );
    // The CLI default: 24 angles, 0°…345°.
    let default = parse_crank_angles("0:345:15").unwrap();
    assert_eq!(default.len(), 24);
    assert_eq!(default[23], 345.0);
    // STOP is included when reached, also through round-off (0.9/0.3 = 2.9999…).
    assert_eq!(parse_crank_angles("0:0.9:0.3").unwrap().len(), 4);
    // STOP not on the grid: the last angle is the last step below it.
    assert_eq!(parse_crank_angles("10:25:10").unwrap(), vec![10.0, 20.0]);
    assert_eq!(parse_crank_angles("5:5:1").unwrap(), vec![5.0]);
    assert_eq!(
        parse_crank_angles(" -30 : 30 : 30 ").unwrap(),
        vec![-30.0, 0.0, 30.0]
    );
}

#[test]
fn bad_crank_angle_ranges_are_refused() {
    for bad in [
        "",
        "0:90",
        "0:90:10:5",
        "a:90:10",
        "0:90:x",
        "0:inf:10",
        "NaN:90:10",
        "0:90:0",
        "0:90:-10",
        "90:0:10",
        "0:3600:0.5", // 7201 angles, over the 3600 limit
    ] {
        let err = parse_crank_angles(bad);
        assert!(err.is_err(), "{bad:?} parsed as {err:?}");
        assert!(!err.unwrap_err().is_empty());
    }
}
