//! The optimiser's fast modal evaluation (`flapmodal::modal::fast`) against the full `analyze`
//! path (an independent computation: its own assembly with zero dropping and sprs products,
//! the shift-invert block Lanczos solver with a Sturm check): same frequencies to 1e-9
//! relative on designs across the search box and at several crank angles.

use flapmodal::design::Design;
use flapmodal::modal::fast::{FastModal, FastModalError};
use flapmodal::modal::{self, AnalysisOptions};
use flapmodal::optimize::actuator::Requirements;

const MODES: usize = 3;

fn requirements() -> Requirements {
    Requirements::load("cases/requirements.json".as_ref()).expect("shipped requirements")
}

fn expanded(design: &Design) -> Design {
    design
        .expand_actuator("test")
        .expect("expands")
        .expect("actuator")
        .design
}

fn analyze_frequencies(design: &Design) -> Vec<f64> {
    let options = AnalysisOptions {
        modes: Some(MODES),
        ..Default::default()
    };
    modal::analyze_design(design, "test", &options)
        .expect("analysis")
        .result
        .modes
        .iter()
        .map(|m| m.frequency_hz)
        .collect()
}

/// Designs across the box: the shipped baseline and optimized cases, the exact K = 1.1,
/// ψ = 50° fixture, and requirements designs at the box's corners of c/d and L.
fn designs() -> Vec<Design> {
    let r = requirements();
    let mut out: Vec<Design> = ["cases/baseline.json", "cases/optimized.json"]
        .iter()
        .map(|p| Design::load(p.as_ref()).expect("shipped case"))
        .collect();
    for (i, x) in [
        [0.27, 0.9, 0.72, 0.02],
        [0.3, 0.8, 0.7, 0.024],
        [0.25, 0.95, 0.6, 0.015],
        [0.31, 0.81, 0.77, 0.027],
    ]
    .iter()
    .enumerate()
    {
        out.push(r.design_for(*x, &format!("box-{i}")));
    }
    for angle in [90.0, 200.0, 300.0] {
        let mut d = out[0].clone();
        d.actuator.as_mut().unwrap().crank_angle_deg = angle;
        d.name = format!("baseline-{angle}");
        out.push(d);
    }
    out
}

/// Evaluates every design of [`designs`] on the first one's structure — the search's
/// evaluation (`search`: the wing's Craig–Bampton reduction, residual `SEARCH_TOLERANCE`) or
/// the final front's (unreduced, `FAST_TOLERANCE`) — against `analyze`: frequencies within
/// `max_relative`, MAC at least `min_mac`, residuals at most the tolerance, the reduction used
/// exactly in the search, and the wing reused on every design (each of its shell elements is
/// the reference's turned with the rocker, so the rotation shortcut is what was checked).
/// Returns the largest frequency difference.
fn against_analyze(search: bool, max_relative: f64, min_mac: f64) -> f64 {
    use flapmodal::modal::fast::{FAST_TOLERANCE, SEARCH_TOLERANCE};
    let designs = designs();
    let fast = FastModal::new(&expanded(&designs[0]), "test", MODES).expect("reference");
    let mut worst = 0.0f64;
    for d in &designs {
        let options = AnalysisOptions {
            modes: Some(MODES),
            ..Default::default()
        };
        let analysis = modal::analyze_design(d, "test", &options).expect("analysis");
        let (got, tolerance) = if search {
            let got = fast.evaluate_search(&expanded(d), "test", None);
            (got.expect("search evaluation"), SEARCH_TOLERANCE)
        } else {
            let got = fast.evaluate_to(&expanded(d), "test", None, FAST_TOLERANCE);
            (got.expect("fast evaluation"), FAST_TOLERANCE)
        };
        assert_eq!(got.frequencies_hz.len(), MODES);
        assert!(got.residuals.iter().all(|r| *r <= tolerance));
        let reduced = fast.part_reduction().map(|(modes, _)| modes);
        assert!(reduced.is_some(), "the wing has a Craig–Bampton reduction");
        assert_eq!(
            got.component_modes,
            if search { reduced.unwrap() } else { 0 },
            "{}: reduced in the search only",
            d.name
        );
        for (k, (f, mode)) in got
            .frequencies_hz
            .iter()
            .zip(&analysis.result.modes)
            .enumerate()
        {
            let e = mode.frequency_hz;
            let rel = ((f - e) / e).abs();
            worst = worst.max(rel);
            assert!(
                rel <= max_relative,
                "{} mode {}: fast {f} Hz, analyze {e} Hz (rel {rel:e})",
                d.name,
                k + 1
            );
            let shape = got.full_shape(fast.reduction(), k);
            let mac = flapmodal::modal::mac::mac(&shape, &analysis.shapes[k]);
            assert!(mac >= min_mac, "{} mode {}: MAC {mac}", d.name, k + 1);
        }
        assert_eq!(
            got.reused_shells,
            analysis.mesh.shells.len(),
            "{}: shells rotated from the reference",
            d.name
        );
    }
    worst
}

/// Frequencies within 1e-9 relative: the fast path stops at a relative residual of
/// `FAST_TOLERANCE` = 1e-5, and a Rayleigh quotient's relative error is about the residual
/// squared (measured, see `FAST_TOLERANCE`), 1e-10; `analyze`'s own Lanczos pairs are converged
/// further. Shapes: the angle between a residual-r Ritz vector and the eigenvector is about
/// r / relative gap (Davis–Kahan; the nearest gap of the 3 wanted modes to the 4th is about
/// 5 %), so 1 − MAC ≈ (1e-5 / 0.05)² = 4e-8; checked at 1e-6.
#[test]
fn fast_frequencies_equal_the_full_analysis_to_1e_9() {
    let worst = against_analyze(false, 1e-9, 1.0 - 1e-6);
    eprintln!("largest relative frequency difference fast vs analyze: {worst:e}");
}

/// Inside the optimiser's search the wing is reduced (Craig–Bampton, fixed-interface modes
/// below 20 × the highest wanted frequency: about 1e-7 in frequency, measured in
/// `modal::fast::craig_bampton`) and each pair converged to `SEARCH_TOLERANCE` = 1e-3 only
/// (relative eigenvalue error about r² = 1e-6, frequency 5e-7): frequencies within 1e-5 of
/// `analyze` (a factor of 15 to spare), shapes with MAC ≥ 0.999 (angle about r / relative gap,
/// 1e-3 / 0.07 for the closest wanted pair: 1 − MAC ≈ 2e-4), on the same designs as above.
#[test]
fn search_evaluations_are_within_1e_5_of_the_full_analysis() {
    let worst = against_analyze(true, 1e-5, 0.999);
    eprintln!("largest relative frequency difference search vs analyze: {worst:e}");
}

/// A wing of another membrane thickness is not a rigid motion of the reference's elements:
/// every shell is computed afresh, and the frequencies still equal `analyze`'s (tolerance as
/// above).
#[test]
fn shells_of_another_section_are_computed_not_rotated() {
    let designs = designs();
    let fast = FastModal::new(&expanded(&designs[0]), "test", MODES).expect("reference");
    let mut other = designs[0].clone();
    other
        .actuator
        .as_mut()
        .unwrap()
        .wing
        .as_mut()
        .unwrap()
        .thickness *= 1.2;
    other.actuator.as_mut().unwrap().crank_angle_deg = 120.0;
    let got = fast.evaluate(&expanded(&other), "test").expect("fast");
    assert_eq!(got.reused_shells, 0);
    for (f, e) in got.frequencies_hz.iter().zip(analyze_frequencies(&other)) {
        assert!(((f - e) / e).abs() <= 1e-9, "fast {f} Hz, analyze {e} Hz");
    }
}

/// The wing's spar and battens belong to the rigid part with the membrane, so a spar whose
/// section is turned about its axis (another orientation vector, the points unchanged) is not
/// a rigid motion of the reference's part: the wing is assembled afresh, the search's
/// evaluation falls back to the unreduced pencil, and the frequencies still equal `analyze`'s
/// of the same design (1e-9 and, at the search's residual, 1e-5, as above).
#[test]
fn a_spar_turned_about_its_axis_is_computed_not_rotated() {
    let designs = designs();
    let fast = FastModal::new(&expanded(&designs[0]), "test", MODES).expect("reference");
    let mut plain = expanded(&designs[0]);
    let spar = plain
        .beams
        .iter_mut()
        .find(|b| b.part.as_deref() == Some("wing spar"))
        .expect("a spar");
    spar.orientation = Some([1.0, 0.0, 0.5]);
    let want = analyze_frequencies(&plain);
    let got = fast.evaluate(&plain, "test").expect("fast");
    assert_eq!(got.reused_shells, 0);
    let search = fast.evaluate_search(&plain, "test", None).expect("search");
    assert_eq!(search.component_modes, 0);
    for ((f, g), e) in got
        .frequencies_hz
        .iter()
        .zip(&search.frequencies_hz)
        .zip(&want)
    {
        assert!(((f - e) / e).abs() <= 1e-9, "fast {f} Hz, analyze {e} Hz");
        assert!(((g - e) / e).abs() <= 1e-5, "search {g} Hz, analyze {e} Hz");
    }
}

#[test]
fn a_design_of_another_topology_is_refused_not_misread() {
    let designs = designs();
    let fast = FastModal::new(&expanded(&designs[0]), "test", MODES).expect("reference");
    let mut other = designs[0].clone();
    // More coupler elements: more nodes, so the reference's scatter plan does not apply.
    other.actuator.as_mut().unwrap().links.coupler.elements += 2;
    match fast.evaluate(&expanded(&other), "test") {
        Err(FastModalError::Topology(what)) => assert!(what.contains("nodes"), "{what}"),
        other => panic!("expected a topology refusal, got {other:?}"),
    }
}

/// The optimiser's stroke evaluation tracks modes as `sweep` does (an independent path: full
/// analyses at each angle, tracks by the same MAC rule): the same mode numbers at each of the
/// 8 crank angles, on the shipped baseline geometry, and the same frequencies to 1e-9 at the
/// final front's resolution (residual `FAST_TOLERANCE`, see the first test) and to 1e-5 at the
/// search's (residual `SEARCH_TOLERANCE` = 1e-3: relative eigenvalue error about r² = 1e-6,
/// frequency 5e-7; 1e-5 leaves a factor of 20 for a pair closer to its neighbour).
#[test]
fn stroke_tracking_agrees_with_sweep() {
    use flapmodal::optimize::actuator::evaluate::{Resolution, StructuralEvaluator};
    let text = std::fs::read_to_string("cases/requirements-dynamics.json").expect("case");
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["hold_nominal"] = false.into();
    // The flapping mode over the stroke (the case's own objectives are cycle quantities).
    v["structural"]["objectives"] = serde_json::json!([
        { "quantity": "frequency_hz", "mode": 1, "over": "stroke", "sense": "max" }
    ]);
    v["structural"]["stroke_angles"] = 8.into();
    let r = Requirements::from_json_str(&v.to_string(), "req.json").expect("valid");
    let plan = r
        .structural_plan("req.json")
        .unwrap()
        .expect("structural section");
    let modes = plan.modes;
    let evaluator = StructuralEvaluator::new(&r, "req.json", plan).expect("evaluator");
    let baseline = Design::load("cases/baseline.json".as_ref()).unwrap();
    let x = decision_vector(&baseline);
    let design = r.design_for(x, "baseline-x");
    let options = AnalysisOptions {
        modes: Some(modes),
        ..Default::default()
    };
    let angles = evaluator.crank_angles_deg();
    assert_eq!(angles.len(), 8);
    let sweep = modal::sweep::sweep(&design, "test", &angles, &options).expect("sweep");
    for (resolution, tolerance) in [(Resolution::Full, 1e-9), (Resolution::Search, 1e-5)] {
        let tracked = evaluator.tracked_modes(x, resolution).expect("tracked");
        assert_eq!(tracked.crank_angles_deg, angles);
        for (t, track) in sweep.tracks.iter().enumerate() {
            assert_eq!(
                track.mode, tracked.mode[t],
                "{resolution:?}: track {t} mode numbers"
            );
            for (f, g) in track.frequency_hz.iter().zip(&tracked.frequency_hz[t]) {
                assert!(
                    ((f - g) / f).abs() <= tolerance,
                    "{resolution:?}: track {t}: sweep {f}, optimiser {g}"
                );
            }
        }
    }
}

/// Greedy MAC matching follows the shape when two modes swap order: track 1 (rows) goes to
/// mode 2 (columns) when that is where its shape went.
#[test]
fn tracks_follow_the_shape_through_a_swap() {
    use flapmodal::optimize::actuator::evaluate::greedy_match;
    let mac = vec![
        vec![0.05, 0.97, 0.0],
        vec![0.96, 0.04, 0.01],
        vec![0.0, 0.01, 0.99],
    ];
    let (next, values) = greedy_match(&mac);
    assert_eq!(next, vec![1, 0, 2]);
    assert_eq!(values, vec![0.97, 0.96, 0.99]);
}

/// Tracking through a real crossing: on `tests/fixtures/actuator-mode-crossing.json` (the
/// baseline geometry with a stiffer drive, spar and rocker, so that the flapping mode sweeps
/// from 46 to 91 Hz over the stroke, through the wing's 87 Hz membrane mode) the raw order of
/// modes 1 and 2 swaps over the stroke (`flapmodal sweep tests/fixtures/actuator-mode-crossing.json
/// --crank-angles 0:360:15` shows it). The optimiser's tracked "mode 1" over 24 crank angles
/// must be the flapping mode at every angle, identified independently of any MAC tracking: the
/// mode of `analyze` with the largest effective rotary inertia about the flapping axis
/// (rx through the rocker pivot; 0.94–0.99 for the flapping mode away from the crossing, and
/// still the largest, 0.27–0.46, where it mixes with the membrane mode), with `analyze`'s
/// frequency of that mode (1e-9 at the final front's resolution, as above; the search's
/// tracking gives the same mode numbers, frequencies to 1e-5). The stroke objective then
/// takes the flapping mode's peak, not raw mode 1's.
#[test]
fn tracked_mode_1_is_the_flapping_mode_where_modes_1_and_2_swap() {
    use flapmodal::optimize::actuator::evaluate::{Resolution, StructuralEvaluator};
    let file = "tests/fixtures/requirements-mode-crossing.json";
    let r = Requirements::load(file.as_ref()).expect("fixture");
    let plan = r
        .structural_plan(file)
        .unwrap()
        .expect("structural section");
    assert_eq!(plan.stroke_angles, 24);
    let modes = plan.modes;
    let evaluator = StructuralEvaluator::new(&r, file, plan).expect("evaluator");
    let design = Design::load("tests/fixtures/actuator-mode-crossing.json".as_ref()).unwrap();
    let x = decision_vector(&design);
    // The requirements' template is the fixture design's: same model at its crank angle.
    let from_requirements = r.design_for(x, "crossing");
    for (f, g) in analyze_frequencies(&design)
        .iter()
        .zip(analyze_frequencies(&from_requirements))
    {
        assert!(
            ((f - g) / f).abs() <= 1e-12,
            "fixture {f} Hz, template {g} Hz"
        );
    }
    let tracked = evaluator
        .tracked_modes(x, Resolution::Full)
        .expect("tracked");
    assert_eq!(tracked.crank_angles_deg.len(), 24);
    let search = evaluator
        .tracked_modes(x, Resolution::Search)
        .expect("tracked in the search");
    assert_eq!(
        search.mode, tracked.mode,
        "the search tracks the same modes"
    );
    for (a, b) in search.frequency_hz.iter().zip(&tracked.frequency_hz) {
        for (f, g) in a.iter().zip(b) {
            assert!(((f - g) / g).abs() <= 1e-5, "search {f} Hz, full {g} Hz");
        }
    }
    let options = AnalysisOptions {
        modes: Some(modes),
        ..Default::default()
    };
    let mut flapping_peak = 0.0f64;
    let mut raw_mode_1_peak = 0.0f64;
    for (k, &angle) in tracked.crank_angles_deg.iter().enumerate() {
        let mut at = from_requirements.clone();
        at.actuator.as_mut().unwrap().crank_angle_deg = angle;
        let analysis = modal::analyze_design(&at, "test", &options).expect("analysis");
        let rx: Vec<f64> = analysis
            .result
            .modes
            .iter()
            .map(|m| m.effective_inertia_fraction.rx)
            .collect();
        let flapping = (0..rx.len())
            .max_by(|&i, &j| rx[i].total_cmp(&rx[j]))
            .expect("modes");
        assert_eq!(
            tracked.mode[0][k],
            flapping + 1,
            "{angle}°: tracked mode 1 is mode {}, the flapping mode (largest I_rx, {rx:?}) is mode {}",
            tracked.mode[0][k],
            flapping + 1
        );
        let f = analysis.result.modes[flapping].frequency_hz;
        let g = tracked.frequency_hz[0][k];
        assert!(
            ((f - g) / f).abs() <= 1e-9,
            "{angle}°: analyze {f} Hz, tracked {g} Hz"
        );
        flapping_peak = flapping_peak.max(f);
        raw_mode_1_peak = raw_mode_1_peak.max(analysis.result.modes[0].frequency_hz);
    }
    let swapped = tracked.mode[0].iter().filter(|&&m| m == 2).count();
    assert!(
        swapped >= 2 && tracked.mode[0].contains(&1),
        "the raw order must swap over the stroke: {:?}",
        tracked.mode[0]
    );
    // `frequency_hz` of mode 1 over the stroke, sense min: its worst value is the peak.
    let values = evaluator.values(x, 0.0, Resolution::Full).expect("values");
    let tracked_peak = tracked.frequency_hz[0].iter().copied().fold(0.0, f64::max);
    assert_eq!(values[0], tracked_peak);
    let in_search = evaluator
        .values(x, 0.0, Resolution::Search)
        .expect("values");
    assert!(((in_search[0] - tracked_peak) / tracked_peak).abs() <= 1e-5);
    assert!(((tracked_peak - flapping_peak) / flapping_peak).abs() <= 1e-9);
    assert!(
        flapping_peak > raw_mode_1_peak + 1.0,
        "{flapping_peak} vs {raw_mode_1_peak}"
    );
}

/// 3-node shells enter the fast evaluation as the full assembly has them: a cantilever plate
/// meshed into triangles, and the same plate 20 % thicker evaluated on the first one's
/// pattern, against `analyze` (frequencies to 1e-9).
#[test]
fn triangle_shells_agree_with_analyze() {
    let mut v: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string("cases/cantilever-plate.json").expect("case"),
    )
    .expect("json");
    v["shells"][0]["triangles"] = true.into();
    let reference: Design = serde_json::from_value(v.clone()).expect("design");
    reference.validate("plate.json").expect("valid");
    let thickness = v["shells"][0]["thickness"].as_f64().expect("thickness");
    v["shells"][0]["thickness"] = (1.2 * thickness).into();
    let thicker: Design = serde_json::from_value(v).expect("design");
    let fast = FastModal::new(&reference, "plate.json", MODES).expect("fast set-up");
    for design in [&reference, &thicker] {
        let got = fast.evaluate(design, "plate.json").expect("fast modes");
        let want = analyze_frequencies(design);
        for (g, w) in got.frequencies_hz.iter().zip(&want) {
            assert!(((g - w) / w).abs() <= 1e-9, "fast {g} Hz, analyze {w} Hz");
        }
    }
}

/// The optimiser's decision vector of an actuator design: crank, coupler and rocker over the
/// ground link, and the compliant segment's length (m).
fn decision_vector(design: &Design) -> [f64; 4] {
    let a = design.actuator.as_ref().expect("an actuator design");
    [
        a.crank / a.ground,
        a.coupler / a.ground,
        a.rocker / a.ground,
        a.compliant_segment
            .as_ref()
            .expect("a compliant segment")
            .length,
    ]
}

/// The simply supported plate (`cases/ss-plate.json`: u_x, u_y and r_z fixed everywhere, u_z on
/// the edges) with its corners turned by `angle_deg` about the global `axis` through the
/// origin.
fn turned_plate(axis: [f64; 3], angle_deg: f64) -> Design {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string("cases/ss-plate.json").expect("case"))
            .expect("json");
    v["shells"][0]["elements"] = serde_json::json!([8, 8]);
    let axis = nalgebra::Unit::new_normalize(nalgebra::Vector3::from(axis));
    let q = nalgebra::Rotation3::from_axis_angle(&axis, angle_deg.to_radians());
    for p in v["points"].as_array_mut().expect("points") {
        let x: Vec<f64> = serde_json::from_value(p.clone()).expect("point");
        let y = q * nalgebra::Vector3::new(x[0], x[1], x[2]);
        *p = serde_json::json!([y.x, y.y, y.z]);
    }
    let design: Design = serde_json::from_value(v).expect("design");
    design.validate("plate.json").expect("valid");
    design
}

/// The wing-as-rigid-part shortcut is taken exactly when it is exact. The plate turned in its
/// own plane (about z) keeps its supports' meaning — u_x, u_y and r_z fixed are a set a
/// rotation about z maps onto itself — so its shells are the reference's, solved in the
/// plate's frame. Turned about x, the global u_z support no longer acts along the plate's
/// normal: the reduction does not commute with the rotation, and every shell is formed
/// afresh. Both against `analyze` of the same turned design (frequencies to 1e-9, as above);
/// the in-plane turn also leaves the frequencies of the untouched plate (to 1e-9).
#[test]
fn a_rigid_part_is_reused_only_where_the_constraints_turn_with_it() {
    let reference = turned_plate([0.0, 0.0, 1.0], 0.0);
    let fast = FastModal::new(&reference, "plate.json", MODES).expect("fast set-up");
    let untouched = analyze_frequencies(&reference);
    for (axis, angle, reused) in [([0.0, 0.0, 1.0], 35.0, 64), ([1.0, 0.0, 0.0], 30.0, 0)] {
        let design = turned_plate(axis, angle);
        let got = fast.evaluate(&design, "plate.json").expect("fast modes");
        assert_eq!(got.reused_shells, reused, "turned {angle}° about {axis:?}");
        let want = analyze_frequencies(&design);
        for (g, w) in got.frequencies_hz.iter().zip(&want) {
            assert!(((g - w) / w).abs() <= 1e-9, "fast {g} Hz, analyze {w} Hz");
        }
        if reused > 0 {
            for (g, w) in got.frequencies_hz.iter().zip(&untouched) {
                assert!(
                    ((g - w) / w).abs() <= 1e-9,
                    "turned {g} Hz, untouched {w} Hz"
                );
            }
        }
    }
}
