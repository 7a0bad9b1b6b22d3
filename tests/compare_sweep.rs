//! Verification of the mode-by-mode comparison of two designs and of the modal sweep over the
//! crank angle (issue 3).
//!
//! Order: identities (a design compared with itself pairs every mode with itself at MAC 1 and
//! 0 % change; a rigidly rotated model compared in the wing frame gives MAC 1; a sweep at one
//! angle is a plain analysis at that angle; the mechanism closes after a full crank turn), then
//! the pairing of different wing meshes against an independent nested-node MAC, the
//! `compare --json` contract, the sweep's continuity, tracking and resonance margins, the
//! flapping-harmonic check of `analyze`, `--around-hz` numbering, then `--crank-angles` parsing.
//!
//! Most cases use the baseline actuator with a coarse 6 × 2 wing (≈ 250 DOF, tens of ms each).

use approx::assert_relative_eq;
use flapmodal::design::Design;
use flapmodal::modal::compare::{compare, greedy_pairs, Pairing, ShapeFrame};
use flapmodal::modal::mac::mac_matrix;
use flapmodal::modal::resonance::{default_harmonics, RESONANCE_BAND, RESPONSE_THRESHOLD};
use flapmodal::modal::sweep::{parse_crank_angles, sweep, DEFAULT_CRANK_ANGLES};
use flapmodal::modal::wing_frame::WingFrame;
use flapmodal::modal::{analyze, analyze_design, AnalysisOptions, ModalAnalysis};
use flapmodal::solve::SolverChoice;
use flapmodal::Error;
use nalgebra::{Rotation3, Vector3};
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
        assert_eq!(c.shape_frame, ShapeFrame::Wing);
        assert!(c.meshes_correspond);
        assert!(c.warnings.is_empty(), "{:?}", c.warnings);
        assert_eq!(c.pairs.len(), n);
        assert_eq!(c.mac_matrix.len(), n);
        for (i, p) in c.pairs.iter().enumerate() {
            assert_eq!((p.mode_a, p.mode_b), (i + 1, i + 1));
            let mac = p.mac.expect("MAC pairing reports the MAC");
            assert!((mac - 1.0).abs() <= 1e-9, "mode {}: MAC {mac}", i + 1);
            assert!((c.mac_matrix[i][i] - 1.0).abs() <= 1e-9);
            // Identical energy shares: Σ min(e, e) = Σ e = 1 (rigid pairs count 1 too).
            assert!((p.energy_similarity - 1.0).abs() <= 1e-9);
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

/// The expanded actuator as a plain design, every beam's orientation made explicit (its
/// default depends on the global axes), rotated rigidly about the joint axis x by `angle_rad`,
/// with the wing frame of the same rotation.
fn rotated_plain(v: &Value, angle_rad: f64) -> (flapmodal::design::Design, WingFrame) {
    let d = design(v);
    let mut ex = d.expand_actuator("coarse.json").unwrap().unwrap();
    let rot = Rotation3::from_axis_angle(&Vector3::x_axis(), angle_rad);
    let turn = |p: [f64; 3]| -> [f64; 3] { (rot * Vector3::from(p)).into() };
    let plain = &mut ex.design;
    let points = plain.points.clone();
    for b in &mut plain.beams {
        let axis = Vector3::from(points[b.points[1]]) - Vector3::from(points[b.points[0]]);
        let o = b
            .orientation
            .unwrap_or_else(|| flapmodal::mesh::default_orientation(&axis).into());
        b.orientation = Some(turn(o));
    }
    for p in &mut plain.points {
        *p = turn(*p);
    }
    for j in &mut plain.joints {
        let flapmodal::design::Joint::Revolute { axis, .. } = j;
        *axis = turn(*axis);
    }
    for s in &mut plain.springs {
        s.translation_axis = s.translation_axis.map(turn);
        s.rotation_axis = s.rotation_axis.map(turn);
    }
    let frame = WingFrame::of_actuator(&d, &ex);
    (ex.design, frame)
}

fn plain_analysis(d: &flapmodal::design::Design, frame: WingFrame) -> ModalAnalysis {
    let options = AnalysisOptions {
        solver: SolverChoice::Dense,
        ..Default::default()
    };
    let mut a = analyze(d, "rotated.json", &options).expect("analyses");
    a.wing_frame = Some(frame);
    a
}

/// The same model turned rigidly by 11.8° (the difference of the two shipped designs' wing
/// angles at θ₂ = 0) has the same modes, turned: in the wing frame every mode pairs with
/// itself at MAC 1 (identity: a common rotation of both shapes leaves the frame components
/// unchanged; 1e-6 covers the eigenvectors' round-off), while the global-coordinate MAC of the
/// modes moving in the turning plane falls to about cos²(11.8°) = 0.958.
#[test]
fn a_rigidly_rotated_model_pairs_at_mac_one_in_the_wing_frame() {
    let v = coarse_json(6);
    let (d0, f0) = rotated_plain(&v, 0.0);
    let (d1, f1) = rotated_plain(&v, 11.8f64.to_radians());
    let (a, b) = (plain_analysis(&d0, f0), plain_analysis(&d1, f1));
    let c = compare(&a, &b);
    assert_eq!(c.pairing, Pairing::Mac);
    assert_eq!(c.shape_frame, ShapeFrame::Wing);
    for (i, p) in c.pairs.iter().enumerate() {
        assert_eq!((p.mode_a, p.mode_b), (i + 1, i + 1));
        let mac = p.mac.unwrap();
        assert!((mac - 1.0).abs() <= 1e-6, "mode {}: MAC {mac}", i + 1);
        // Same structure: the same frequencies (round-off of the rotated matrices).
        assert_relative_eq!(p.frequency_hz[0], p.frequency_hz[1], max_relative = 1e-8);
    }
    // Without the frames: the global MAC of some mode drops by the rotation.
    let global = mac_matrix(&a.shapes, &b.shapes);
    let worst = (0..global.len()).map(|i| global[i][i]).fold(1.0, f64::min);
    let cos2 = 11.8f64.to_radians().cos().powi(2);
    assert!(worst < 0.99, "global MAC {worst}");
    assert!(worst > cos2 - 0.05, "global MAC {worst} vs cos² {cos2}");
}

/// A thick (0.5 mm) PET wing, plate-like so that its modes converge under refinement, meshed
/// `spanwise × chordwise`.
fn thick_wing_json(elements: [usize; 2]) -> Value {
    let mut v = coarse_json(6);
    v["actuator"]["wing"]["thickness"] = json!(5e-4);
    v["actuator"]["wing"]["elements"] = json!(elements);
    v["modes"] = json!(8);
    v
}

/// Two meshes of one wing, 6 × 2 and 24 × 6: every node of the coarse mesh is a node of the
/// fine one, so an independent pairing exists — the MAC on the coarse mesh's nodes, found in
/// the fine mesh by position (construction: nested meshes at the same crank angle). The
/// wing-grid pairing must reproduce it. It is not the order: the spar-bending mode is mode 5
/// of the coarse mesh and mode 6 of the fine one.
#[test]
fn different_wing_meshes_pair_the_physically_corresponding_modes() {
    let a = analysis(&thick_wing_json([6, 2]));
    let b = analysis(&thick_wing_json([24, 6]));
    let c = compare(&a, &b);
    assert_eq!(c.pairing, Pairing::WingGrid);
    assert!(!c.meshes_correspond);
    assert!(
        c.pairing_method.contains("wing grid"),
        "{}",
        c.pairing_method
    );
    assert!(
        !c.warnings.iter().any(|w| w.contains("do not correspond")),
        "{:?}",
        c.warnings
    );
    // The independent pairing: coarse nodes matched to fine nodes by position.
    let tol = 1e-9;
    let fine_of: Vec<usize> = a
        .mesh
        .nodes
        .iter()
        .map(|p| {
            b.mesh
                .nodes
                .iter()
                .position(|q| (p - q).norm() <= tol)
                .expect("nested meshes: every coarse node is a fine node")
        })
        .collect();
    let restrict = |shapes: &[Vec<f64>], map: Option<&[usize]>| -> Vec<Vec<f64>> {
        shapes
            .iter()
            .map(|s| {
                (0..fine_of.len())
                    .flat_map(|n| {
                        let node = map.map_or(n, |m| m[n]);
                        s[6 * node..6 * node + 6].to_vec()
                    })
                    .collect()
            })
            .collect()
    };
    let nested = mac_matrix(
        &restrict(&a.shapes, None),
        &restrict(&b.shapes, Some(&fine_of)),
    );
    let truth = greedy_pairs(&nested);
    let found: Vec<(usize, usize)> = c
        .pairs
        .iter()
        .map(|p| (p.mode_a - 1, p.mode_b - 1))
        .collect();
    assert_eq!(found, truth, "nested-node MAC {nested:?}");
    assert!(
        found.iter().any(|&(i, j)| i != j),
        "the case must swap modes, or order pairing would pass: {found:?}"
    );
    for p in &c.pairs {
        let mac = p.mac.expect("the wing-grid MAC is reported");
        assert!((0.0..=1.0).contains(&mac));
        assert_eq!(mac, c.mac_matrix[p.mode_a - 1][p.mode_b - 1]);
    }
}

/// A one-part plain model meshed twice (the 16 × 16 plate and a 4 × 4 one): no wing, one part, so the
/// modes are paired by order, with a warning saying so.
#[test]
fn a_single_part_model_with_different_meshes_falls_back_to_order() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/cases/cantilever-plate.json"
    ))
    .unwrap();
    let mut v: Value = serde_json::from_str(&text).unwrap();
    let d1 = Design::from_json_str(&v.to_string(), "plate.json").unwrap();
    v["shells"][0]["elements"] = json!([4, 4]);
    let d2 = Design::from_json_str(&v.to_string(), "plate.json").unwrap();
    let o = AnalysisOptions::default();
    let (a, b) = (
        analyze_design(&d1, "plate.json", &o).unwrap(),
        analyze_design(&d2, "plate.json", &o).unwrap(),
    );
    let c = compare(&a, &b);
    assert_eq!(c.pairing, Pairing::Order);
    assert_eq!(c.shape_frame, ShapeFrame::Global);
    assert!(c.mac_matrix.is_empty());
    for (i, p) in c.pairs.iter().enumerate() {
        assert_eq!((p.mode_a, p.mode_b), (i + 1, i + 1));
        assert_eq!(p.mac, None);
    }
    assert!(
        c.warnings.iter().any(|w| w.contains("paired by order")),
        "{:?}",
        c.warnings
    );
}

// ---------------------------------------------------------------------------------------------
// compare: the --json contract
// ---------------------------------------------------------------------------------------------

/// `compare --json A B` prints `{ a, b, pairing, pairing_method, shape_frame, pairs: [{mode_a,
/// mode_b, mac, energy_similarity, frequency_hz, frequency_change_pct, damping_ratio,
/// damping_ratio_change_pct, kind, dominant_part}], mechanism, … }`; compare.md names the
/// pairing; with different divisions the modes are paired on the common wing grid.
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
    assert_eq!(c["shape_frame"], "wing");
    assert!(c["pairing_method"].as_str().unwrap().contains("MAC"));
    assert!(c["mechanism"].is_object());
    let pairs = c["pairs"].as_array().expect("pairs is an array");
    assert!(!pairs.is_empty());
    let keys = [
        "mode_a",
        "mode_b",
        "mac",
        "energy_similarity",
        "frequency_hz",
        "frequency_change_pct",
        "damping_ratio",
        "damping_ratio_change_pct",
        // Issue 13: Δζ in percentage points and the energy shares that explain it.
        "damping_ratio_change_pp",
        "strain_energy_fraction",
        "kinetic_energy_fraction",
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
    let md = std::fs::read_to_string(out.join("compare-coarse-a-coarse-b").join("compare.md"))
        .expect("compare.md");
    assert!(
        md.contains("Pairing: MAC of the full mode shapes") && md.contains("(`mac`)"),
        "{md}"
    );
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
    assert_eq!(c["pairing"], "wing_grid");
    assert_eq!(c["meshes_correspond"], false);
    assert!(c["pairs"]
        .as_array()
        .unwrap()
        .iter()
        .all(|p| p["mac"].is_number() && p["energy_similarity"].is_number()));
    let md = std::fs::read_to_string(out.join("compare-coarse-a-coarse-12").join("compare.md"))
        .expect("compare.md");
    assert!(
        md.contains("common 10 × 4 normalised") && md.contains("(`wing_grid`)"),
        "{md}"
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
    // No track changes shape; the only warnings are the resonance checks (tested below).
    assert!(
        sw.warnings
            .iter()
            .all(|w| w.contains("resonance band") || w.contains(" crosses harmonic")),
        "{:?}",
        sw.warnings
    );
    let f_flap = 4.5; // the baseline's flapping_frequency_hz
    assert_eq!(sw.flapping_frequency_hz, f_flap);
    assert_eq!(sw.design_crank_angle_deg, 0.0);
    // Default harmonics: up to the highest frequency of the sweep (resonance module doc).
    let highest = sw
        .tracks
        .iter()
        .flat_map(|t| t.frequency_hz.iter().copied())
        .fold(0.0, f64::max);
    assert_eq!(sw.harmonics_hz.len(), default_harmonics(f_flap, highest));
    assert!(*sw.harmonics_hz.last().unwrap() >= highest);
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
        check_margin(t, &sw.harmonics_hz);
    }
}

/// The resonance margin by its definition (brute force over every harmonic): the smallest
/// |f − n f_flap|/(n f_flap) over the analysed angles, or 0 with the lowest crossed harmonic
/// when the track passes through n f_flap between two neighbouring angles.
fn check_margin(t: &flapmodal::modal::sweep::ModeTrack, harmonics_hz: &[f64]) {
    let (mut margin, mut nearest) = (f64::INFINITY, 0);
    for &f in &t.frequency_hz {
        for (n, h) in harmonics_hz.iter().enumerate() {
            if (f - h).abs() / h < margin {
                margin = (f - h).abs() / h;
                nearest = n + 1;
            }
        }
    }
    let mut crossed = Vec::new();
    for (n, &h) in harmonics_hz.iter().enumerate() {
        if t.frequency_hz
            .windows(2)
            .any(|w| w[0] > 0.0 && w[1] > 0.0 && w[0].min(w[1]) <= h && h <= w[0].max(w[1]))
        {
            crossed.push(n + 1);
        }
    }
    if let Some(&n) = crossed.first() {
        margin = 0.0;
        nearest = n;
    }
    assert_eq!(t.crossed_harmonics, crossed, "track {}", t.track);
    assert_eq!(t.resonance_margin, margin, "track {}", t.track);
    assert_eq!(t.nearest_harmonic, nearest, "track {}", t.track);
}

/// Over a whole crank turn the baseline's flapping mode (track 1, most of its energy in the
/// drive) sweeps through a band of harmonics: by continuity it crosses every n·f_flap strictly
/// between its lowest and highest frequency, so its margin is 0 (the harmonics-1–6 check
/// reported a margin to harmonic 6 instead). `--harmonics 6` restricts the check to those.
#[test]
fn sweep_reports_the_harmonics_a_track_crosses() {
    let d = design(&coarse_json(6));
    let angles = parse_crank_angles("0:360:30").unwrap();
    let sw = sweep(&d, "coarse.json", &angles, &AnalysisOptions::default()).unwrap();
    let f_flap = sw.flapping_frequency_hz;
    let t = &sw.tracks[0];
    let (lo, hi) = t
        .frequency_hz
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &f| (a.min(f), b.max(f)));
    let between: Vec<usize> = (1..=sw.harmonics_hz.len())
        .filter(|&n| lo < n as f64 * f_flap && (n as f64) * f_flap < hi)
        .collect();
    assert!(between.len() >= 3, "track 1 spans {lo}–{hi} Hz");
    for n in &between {
        assert!(t.crossed_harmonics.contains(n), "{:?}", t.crossed_harmonics);
    }
    assert_eq!(t.resonance_margin, 0.0);
    assert!(
        sw.warnings
            .iter()
            .any(|w| w.starts_with("track 1 crosses harmonics")),
        "{:?}",
        sw.warnings
    );
    for t in &sw.tracks {
        check_margin(t, &sw.harmonics_hz);
    }

    let six = AnalysisOptions {
        harmonics: Some(6),
        ..Default::default()
    };
    let sw6 = sweep(&d, "coarse.json", &angles, &six).unwrap();
    assert_eq!(sw6.harmonics_hz.len(), 6);
    for t in &sw6.tracks {
        check_margin(t, &sw6.harmonics_hz);
    }

    // The figure: one series per track, labelled "track N", and the analysed crank angle.
    let chart = flapmodal::report::sweep_chart(&sw);
    let labels: Vec<&str> = chart.series.iter().map(|s| s.label.as_str()).collect();
    let expected: Vec<String> = (1..=sw.tracks.len())
        .map(|n| format!("track {n}"))
        .collect();
    assert_eq!(labels, expected);
    assert_eq!(chart.vertical_lines.len(), 1);
    assert_eq!(chart.vertical_lines[0].0, 0.0);
    assert_eq!(chart.horizontal_lines.len(), sw.harmonics_hz.len());
}

/// `analyze` checks an actuator's modes against the flapping harmonics. Construction: the
/// flapping frequency does not enter the structure (only the mechanism report's velocities),
/// so setting f_flap = f₁/ratio puts mode 1 at `ratio` × harmonic 1 with the frequencies
/// unchanged. Harmonic 1 carries the largest excitation (content 1), so the response factor is
/// the dynamic amplification D = 1/√((1 − r²)² + (2ζr)²), r = 1/ratio (Chopra §3.2): ratio 1.05
/// gives D ≈ 10 and ratio 1.28 (the 5.77 Hz mode at 1.28 × 4.5 Hz) D ≈ 2.55, both at or above
/// the threshold 2 (flagged); ratio 1.5 gives D ≈ 1.8 (not flagged).
#[test]
fn analyze_flags_a_mode_near_a_flapping_harmonic() {
    let v = coarse_json(6);
    let base = analysis(&v);
    let check = base
        .result
        .resonance
        .as_ref()
        .expect("actuators are checked");
    assert_eq!(check.flapping_frequency_hz, 4.5);
    assert_eq!(check.band, RESONANCE_BAND);
    let highest = base
        .result
        .modes
        .iter()
        .map(|m| m.frequency_hz)
        .fold(0.0, f64::max);
    assert_eq!(check.harmonics, default_harmonics(4.5, highest));
    for r in &check.modes {
        // Brute force over the harmonics (the definition).
        let best = (1..=check.harmonics)
            .map(|n| {
                (
                    (r.frequency_hz - n as f64 * 4.5).abs() / (n as f64 * 4.5),
                    n,
                )
            })
            .fold((f64::INFINITY, 0), |a, b| if b.0 < a.0 { b } else { a });
        assert_eq!((r.margin, r.harmonic), best);
        assert_eq!(r.within_band, r.margin <= RESONANCE_BAND);
        let warned = base.result.warnings.iter().any(|w| {
            w.starts_with(&format!("mode {} (", r.mode)) && w.contains("driven near resonance")
        });
        assert_eq!(warned, r.flagged, "mode {}", r.mode);
        assert_eq!(r.flagged, r.response_factor >= RESPONSE_THRESHOLD);
    }

    let f1 = base.result.modes[0].frequency_hz;
    for (ratio, flagged) in [(1.05, true), (1.28, true), (1.5, false)] {
        let mut w = v.clone();
        w["actuator"]["flapping_frequency_hz"] = json!(f1 / ratio);
        let options = AnalysisOptions {
            harmonics: Some(1),
            ..Default::default()
        };
        let a = analyze_design(&design(&w), "coarse.json", &options).unwrap();
        assert_eq!(a.result.modes[0].frequency_hz, f1);
        let r = &a.result.resonance.as_ref().unwrap().modes[0];
        assert_eq!(r.harmonic, 1);
        assert_relative_eq!(r.margin, ratio - 1.0, max_relative = 1e-12);
        let warning = a
            .result
            .warnings
            .iter()
            .find(|w| w.starts_with("mode 1 (") && w.contains("harmonic 1 "));
        assert_eq!(warning.is_some(), flagged, "{:?}", a.result.warnings);
    }

    let zero = AnalysisOptions {
        harmonics: Some(0),
        ..Default::default()
    };
    let err = analyze_design(&design(&v), "coarse.json", &zero).unwrap_err();
    assert!(
        matches!(&err, Error::Invalid { path, .. } if path == "--harmonics"),
        "{err}"
    );
}

/// `--around-hz` keeps the global mode numbers: the modes nearest a frequency between modes 4
/// and 5 of the lowest-8 analysis are modes 3…6, with the same numbers and frequencies
/// (identity: the same eigenpairs, numbered by the Sturm count below the lowest one), on both
/// solvers.
#[test]
fn around_hz_keeps_the_global_mode_numbers() {
    let mut v = coarse_json(6);
    v["modes"] = json!(8);
    let lowest = analysis(&v);
    let f = &lowest.result.modes;
    let target = 0.5 * (f[3].frequency_hz + f[4].frequency_hz);
    for solver in [SolverChoice::Dense, SolverChoice::Sparse] {
        let options = AnalysisOptions {
            modes: Some(4),
            solver,
            around_hz: Some(target),
            ..Default::default()
        };
        let near = analyze_design(&design(&v), "coarse.json", &options).unwrap();
        let numbers: Vec<usize> = near.result.modes.iter().map(|m| m.mode).collect();
        // The 4 nearest of the 8: by construction 4 and 5 straddle the target; which of 3 and
        // 6 (or 2 and 7) complete the set follows from the lowest analysis itself.
        let mut by_distance: Vec<usize> = (0..8).collect();
        by_distance.sort_by(|&i, &j| {
            (f[i].frequency_hz - target)
                .abs()
                .total_cmp(&(f[j].frequency_hz - target).abs())
        });
        let mut expected: Vec<usize> = by_distance[..4].iter().map(|i| i + 1).collect();
        expected.sort_unstable();
        assert_eq!(numbers, expected, "{solver:?}");
        for m in &near.result.modes {
            assert_relative_eq!(
                m.frequency_hz,
                f[m.mode - 1].frequency_hz,
                max_relative = 1e-9
            );
        }
    }
}

/// A full crank turn brings the linkage back: 0° and 360° give the same modes.
#[test]
fn sweep_closes_after_a_full_crank_turn() {
    let d = design(&coarse_json(6));
    // Explicit angles: the parser drops a STOP a full turn from START.
    let angles = [0.0, 360.0];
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
    // The CLI default 0:360:15: one turn, 24 angles, 0°…345° (360° is 0° again and dropped).
    let default = parse_crank_angles(DEFAULT_CRANK_ANGLES).unwrap();
    assert_eq!(DEFAULT_CRANK_ANGLES, "0:360:15");
    assert_eq!(default.len(), 24);
    assert_eq!(default[23], 345.0);
    assert_eq!(parse_crank_angles("0:345:15").unwrap(), default);
    assert_eq!(parse_crank_angles("0:360:360").unwrap(), vec![0.0]);
    assert_eq!(
        parse_crank_angles("-90:270:90").unwrap(),
        vec![-90.0, 0.0, 90.0, 180.0]
    );
    // A STOP short of the full turn is kept.
    assert_eq!(
        parse_crank_angles("0:350:175").unwrap(),
        vec![0.0, 175.0, 350.0]
    );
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
