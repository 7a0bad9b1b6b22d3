//! Tests of the actuator design optimisation (`flapmodal::optimize::actuator`).
//!
//! Order: identities (objectives against independent closed forms, consistency with the
//! mechanism report, the knee rule on hand-made fronts), then reference numbers
//! (`docs/references.md` crank-rockers, the closed-form synthesis as the geometry-only
//! optimum), then the optimisation run (feasible, non-dominated, deterministic, baseline and
//! compromise as documented), generated designs, the shipped cases, and errors.

use approx::assert_relative_eq;
use flapmodal::design::Design;
use flapmodal::mechanism::synthesize_crank_rocker;
use flapmodal::modal::{self, AnalysisOptions};
use flapmodal::optimize::actuator::{
    best_transmission_band, infeasibility_report, knee_index, optimize_actuator, progress_steps,
    ActuatorOptimization, ActuatorProblem, Requirements, CONSTRAINT_NAMES,
    UNDEFINED_KINEMATICS_VIOLATION,
};
use flapmodal::optimize::nsga2::pareto_dominates;
use flapmodal::optimize::{Nsga2Settings, Problem};
use flapmodal::Error;
use std::f64::consts::PI;
use std::sync::Mutex;

const REQUIREMENTS: &str = "cases/requirements.json";

fn requirements() -> Requirements {
    Requirements::load(REQUIREMENTS.as_ref()).expect("shipped requirements load")
}

fn problem(r: &Requirements) -> ActuatorProblem {
    ActuatorProblem::new(r, REQUIREMENTS).expect("problem from the shipped requirements")
}

/// The study's settings (pop 100, 100 generations), the CLI's default seed.
fn study_settings() -> Nsga2Settings {
    Nsga2Settings {
        population: 100,
        generations: 100,
        seed: 1,
        ..Default::default()
    }
}

fn run() -> ActuatorOptimization {
    optimize_actuator(&requirements(), REQUIREMENTS, &study_settings(), None)
        .expect("optimisation runs")
}

fn index(name: &str) -> usize {
    CONSTRAINT_NAMES
        .iter()
        .position(|n| *n == name)
        .expect("known constraint")
}

/// Independent closed forms (Norton; references.md) for lengths a, b, c, d:
/// μ_min, μ_max (deg) from cos μ = (b² + c² − (d ∓ a)²)/(2bc); rocker swing ψ (deg) from the
/// rocker angles at D with AC = b ± a; time ratio K from the crank-line angles at A.
fn closed_form(a: f64, b: f64, c: f64, d: f64) -> (f64, f64, f64, f64) {
    let mu = |e: f64| {
        ((b * b + c * c - e * e) / (2.0 * b * c))
            .acos()
            .to_degrees()
    };
    let at_d = |r: f64| ((d * d + c * c - r * r) / (2.0 * d * c)).acos();
    let at_a = |r: f64| ((d * d + r * r - c * c) / (2.0 * d * r)).acos();
    let psi = (at_d(b + a) - at_d(b - a)).to_degrees();
    let theta = at_a(b - a) - at_a(b + a);
    (mu(d - a), mu(d + a), psi, (PI + theta) / (PI - theta))
}

/// Template flexure: rectangle 0.15 mm (in plane) × 6 mm, spring steel E = 206 GPa, σ_y 1160 MPa
/// (references.md), γ = 0.85, K_Θ = 2.65: I_z = h w³/12, extreme fibre w/2.
const E_STEEL: f64 = 206.0e9;
const SIGMA_ALLOW: f64 = 1160.0e6;
const FLEX_IZ: f64 = 0.006 * 1.5e-4 * 1.5e-4 * 1.5e-4 / 12.0;
const FLEX_FIBRE: f64 = 0.75e-4;
const GAMMA: f64 = 0.85;
const K_THETA: f64 = 2.65;

// ---------------------------------------------------------------------------------------------
// Identities: objectives and constraints against closed forms
// ---------------------------------------------------------------------------------------------

#[test]
fn objective_1_of_the_reference_crank_rocker_is_its_worst_deviation_from_90_degrees() {
    // references.md: (K = 1.1, ψ = 40°, d = 30 mm) → a 7.900, b 25.433, c 23.694 mm with
    // μ 53.3°–100.9°, so max(90 − 53.3, 100.9 − 90) = 36.7°. The closed form on these
    // (3-decimal) lengths gives 53.326°–100.913°, i.e. 36.674°.
    let r = requirements();
    let p = problem(&r);
    let d = r.ground;
    let x = [7.900e-3 / d, 25.433e-3 / d, 23.694e-3 / d, 0.02];
    let m = p.metrics(&x).expect("a crank-rocker");
    let (mu_min, mu_max, psi, k) = closed_form(x[0] * d, x[1] * d, x[2] * d, d);
    assert_relative_eq!(m.transmission_angle_min_deg, mu_min, max_relative = 1e-12);
    assert_relative_eq!(m.transmission_angle_max_deg, mu_max, max_relative = 1e-12);
    assert_relative_eq!(
        m.transmission_deviation_deg,
        (90.0 - mu_min).max(mu_max - 90.0),
        max_relative = 1e-12
    );
    // The published (rounded) numbers.
    assert!((m.transmission_angle_min_deg - 53.3).abs() < 0.05);
    assert!((m.transmission_angle_max_deg - 100.9).abs() < 0.05);
    assert!((m.transmission_deviation_deg - 36.7).abs() < 0.05);
    assert!(
        (m.rocker_swing_deg - 40.0).abs() < 0.01,
        "{}",
        m.rocker_swing_deg
    );
    assert!((m.time_ratio - 1.1).abs() < 1e-4, "{}", m.time_ratio);
    assert_relative_eq!(m.rocker_swing_deg, psi, max_relative = 1e-10);
    assert_relative_eq!(m.time_ratio, k, max_relative = 1e-10);
    // Same objective through Problem::evaluate.
    let e = p.evaluate(&x);
    assert_relative_eq!(
        e.objectives[0],
        m.transmission_deviation_deg,
        max_relative = 1e-15
    );
}

#[test]
fn objective_1_is_the_complement_of_the_synthesis_transmission_quality() {
    // f1 = max(90° − μ_min, μ_max − 90°) = 90° − min(μ_min, 180° − μ_max) (module docs), the
    // quantity synthesize_crank_rocker maximises; checked on its ψ = 60° solution
    // (references.md: μ 46.3°–111.2°, so f1 ≈ 43.7°).
    let r = requirements();
    let p = problem(&r);
    let s = synthesize_crank_rocker(1.1, 60f64.to_radians(), r.ground).expect("synthesis");
    let d = r.ground;
    let x = [
        s.linkage.crank / d,
        s.linkage.coupler / d,
        s.linkage.rocker / d,
        0.02,
    ];
    let m = p.metrics(&x).expect("a crank-rocker");
    assert_relative_eq!(
        m.transmission_deviation_deg,
        90.0 - s.transmission.quality().to_degrees(),
        max_relative = 1e-9
    );
    assert!((m.transmission_deviation_deg - 43.7).abs() < 0.1);
}

#[test]
fn objective_2_is_the_closed_form_prbm_energy_at_half_the_swing() {
    // V_max = ½ k (ψ/2)², k = γ K_Θ E I / L (Howell; segment unstressed mid-swing), and the
    // stress bound σ = K_Θ E c (ψ/2) / L (prbm.rs: σ = k Θ c /(γ I)).
    let r = requirements();
    let p = problem(&r);
    let s = synthesize_crank_rocker(1.1, 50f64.to_radians(), r.ground).expect("synthesis");
    let d = r.ground;
    for length in [0.012, 0.02, 0.025] {
        let x = [
            s.linkage.crank / d,
            s.linkage.coupler / d,
            s.linkage.rocker / d,
            length,
        ];
        let m = p.metrics(&x).expect("a crank-rocker");
        let (_, _, psi_deg, _) =
            closed_form(s.linkage.crank, s.linkage.coupler, s.linkage.rocker, d);
        let half = 0.5 * psi_deg.to_radians();
        let k = GAMMA * K_THETA * E_STEEL * FLEX_IZ / length;
        assert_relative_eq!(m.prbm_stiffness, k, max_relative = 1e-12);
        assert_relative_eq!(
            m.peak_potential_energy,
            0.5 * k * half * half,
            max_relative = 1e-9
        );
        assert_relative_eq!(
            m.bending_stress_max,
            K_THETA * E_STEEL * FLEX_FIBRE * half / length,
            max_relative = 1e-9
        );
        assert_relative_eq!(p.evaluate(&x).objectives[1], m.peak_potential_energy);
    }
}

#[test]
fn constraints_of_the_exact_synthesis_sit_at_minus_the_tolerances() {
    // The crank-rocker synthesised for exactly K = 1.1, ψ = 50° has g_K = −tol_K and
    // g_ψ = −tol_ψ; with L = c/γ·(1 − 1e-6) it meets every constraint (μ 49.9°–105.9° in the
    // band; σ = 2.65·206e9·75e-6·(25° in rad)/25.36 mm ≈ 704 MPa < 1160 MPa).
    let r = requirements();
    let p = problem(&r);
    let s = synthesize_crank_rocker(1.1, 50f64.to_radians(), r.ground).expect("synthesis");
    let d = r.ground;
    let l = s.linkage;
    let x = [
        l.crank / d,
        l.coupler / d,
        l.rocker / d,
        l.rocker / GAMMA * (1.0 - 1e-6),
    ];
    let e = p.evaluate(&x);
    assert!((e.constraints[index("time_ratio")] + r.time_ratio_tolerance).abs() < 1e-9);
    assert!(
        (e.constraints[index("rocker_swing")] + r.flapping_amplitude_tolerance_deg).abs() < 1e-7
    );
    for (g, name) in e.constraints.iter().zip(CONSTRAINT_NAMES) {
        assert!(*g <= 0.0, "{name}: {g}");
    }
    // The Grashof margin (s + l − p − q)/d in closed form.
    let mut sorted = [l.crank, l.coupler, l.rocker, d];
    sorted.sort_by(f64::total_cmp);
    assert_relative_eq!(
        e.constraints[index("grashof")],
        (sorted[0] + sorted[3] - sorted[1] - sorted[2]) / d,
        max_relative = 1e-12
    );
}

#[test]
fn infeasible_designs_violate_the_constraint_they_break() {
    let r = requirements();
    let p = problem(&r);
    let d = r.ground;
    // The ψ = 40° reference crank-rocker misses the 50° ± 2° amplitude by 10° − 2° = 8°.
    let x40 = [7.900e-3 / d, 25.433e-3 / d, 23.694e-3 / d, 0.025];
    let e = p.evaluate(&x40);
    assert!((e.constraints[index("rocker_swing")] - 8.0).abs() < 0.01);
    // A 10 mm segment on the ψ = 50° synthesis is overstressed:
    // σ = K_Θ E c (ψ/2)/L = 2.65·206e9·75e-6·0.43633/0.01 ≈ 1.786 GPa.
    let s = synthesize_crank_rocker(1.1, 50f64.to_radians(), d).expect("synthesis");
    let l = s.linkage;
    let short = [l.crank / d, l.coupler / d, l.rocker / d, 0.010];
    let sigma = K_THETA * E_STEEL * FLEX_FIBRE * 25f64.to_radians() / 0.010;
    let e = p.evaluate(&short);
    assert_relative_eq!(
        e.constraints[index("bending_stress")],
        sigma - SIGMA_ALLOW,
        max_relative = 1e-6
    );
    assert!(e.constraints[index("bending_stress")] > 0.0);
    // A 40 mm segment does not fit in a 21.6 mm rocker: γL − c = 34 mm − c.
    let long = [l.crank / d, l.coupler / d, l.rocker / d, 0.040];
    let e = p.evaluate(&long);
    assert_relative_eq!(
        e.constraints[index("segment_within_rocker")],
        GAMMA * 0.040 - l.rocker,
        max_relative = 1e-12
    );
    // Non-Grashof: a 0.4, b 0.6, c 0.45 (× d): s + l − p − q = 0.4 + 1 − 0.6 − 0.45 = 0.35 d.
    let e = p.evaluate(&[0.4, 0.6, 0.45, 0.02]);
    assert_relative_eq!(e.constraints[index("grashof")], 0.35, max_relative = 1e-12);
    let scales = p.constraint_scales();
    for name in ["time_ratio", "rocker_swing", "bending_stress"] {
        let i = index(name);
        assert_eq!(e.constraints[i], UNDEFINED_KINEMATICS_VIOLATION * scales[i]);
    }
    assert!(e.objectives.iter().all(|f| *f == f64::MAX));
    // Double-crank: a 1.2, b 1.3, c 1.25 (× d) make the ground the shortest link (Grashof:
    // 1 + 1.3 < 1.2 + 1.25), so the crank-shortest margin is (a − min(b, c, d))/d = 0.2.
    let e = p.evaluate(&[1.2, 1.3, 1.25, 0.02]);
    assert_relative_eq!(
        e.constraints[index("crank_shortest")],
        0.2,
        max_relative = 1e-12
    );
}

#[test]
fn unevaluable_designs_get_a_failed_evaluation_not_a_panic() {
    let r = requirements();
    let p = problem(&r);
    for x in [
        vec![f64::NAN, 0.9, 0.7, 0.02],
        vec![0.3, 0.9, 0.7],
        vec![0.3, 0.9, 0.7, 0.02, 1.0],
        vec![-0.3, 0.9, 0.7, 0.02],
        vec![0.3, 0.9, 0.7, f64::INFINITY],
    ] {
        let e = p.evaluate(&x);
        assert_eq!(e.objectives.len(), 2);
        assert_eq!(e.constraints.len(), CONSTRAINT_NAMES.len());
        assert!(
            e.objectives
                .iter()
                .chain(&e.constraints)
                .all(|v| v.is_nan()),
            "{x:?}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// The knee rule
// ---------------------------------------------------------------------------------------------

#[test]
fn knee_of_a_hand_made_front_is_the_point_farthest_from_the_extremes_line() {
    // Normalised already: distances from x + y = 1 are (1 − x − y)/√2 = 0, 0.5/√2, 0.35/√2, 0.
    let front = [[0.0, 1.0], [0.2, 0.3], [0.5, 0.15], [1.0, 0.0]];
    assert_eq!(knee_index(&front), Some(1));
    // Invariant under affine rescaling of each objective (normalisation) and reordering.
    let scaled: Vec<[f64; 2]> = front
        .iter()
        .map(|p| [37.0 + 5.0 * p[0], 2.3e-3 + 4.0e-4 * p[1]])
        .collect();
    assert_eq!(knee_index(&scaled), Some(1));
    let reordered = [front[3], front[2], front[0], front[1]];
    assert_eq!(knee_index(&reordered), Some(3));
    // A concave front has no knee: every interior point lies behind the line, an extreme wins
    // (the first one in the given order on a tie).
    assert_eq!(knee_index(&[[0.0, 1.0], [0.8, 0.8], [1.0, 0.0]]), Some(0));
    // Degenerate inputs.
    assert_eq!(knee_index(&[]), None);
    assert_eq!(knee_index(&[[1.0, 2.0]]), Some(0));
    assert_eq!(knee_index(&[[0.0, 1.0], [f64::NAN, 0.5]]), None);
    assert_eq!(knee_index(&[[0.0, 1.0], [1.0, 0.0]]), Some(0));
}

// ---------------------------------------------------------------------------------------------
// The optimisation
// ---------------------------------------------------------------------------------------------

#[test]
fn the_front_is_feasible_non_dominated_sorted_and_deterministic() {
    let r = requirements();
    let p = problem(&r);
    let steps = Mutex::new(Vec::new());
    let record = |g: usize| steps.lock().expect("lock").push(g);
    let settings = study_settings();
    let a = optimize_actuator(&r, REQUIREMENTS, &settings, Some(&record)).expect("run");
    let b = run();
    assert_eq!(
        a, b,
        "same seed, same result (with or without a progress callback)"
    );
    let steps = steps.into_inner().expect("lock");
    assert_eq!(steps, (1..=progress_steps(&settings)).collect::<Vec<_>>());
    assert_eq!(a.evaluations, 2 * 100 * 101);
    // The report states the mutation probability used: Deb's default 1/n for the 4 link
    // ratios, not a `null` (fuzz finding, fuzz/regressions/crash-a4b4746b…).
    assert_eq!(a.settings.mutation_probability, Some(0.25));
    assert!(a.front.len() >= 5, "front of {} designs", a.front.len());
    let f = a.front_objectives();
    for (i, d) in a.front.iter().enumerate() {
        let e = p.evaluate(&d.x());
        assert_eq!(e.constraints, d.constraints);
        for (g, name) in e.constraints.iter().zip(CONSTRAINT_NAMES) {
            assert!(*g <= 0.0, "front[{i}] breaks {name}: {g}");
        }
        assert_eq!(e.objectives, vec![f[i][0], f[i][1]]);
        for (j, other) in f.iter().enumerate() {
            assert!(
                !pareto_dominates(other, &f[i]),
                "front[{j}] dominates front[{i}]"
            );
        }
        // The mechanism report (360-sample cycle) agrees with the closed-form objectives.
        let m = &d.mechanism;
        assert_relative_eq!(
            m.potential_energy_max,
            d.peak_potential_energy,
            max_relative = 1e-12
        );
        assert_relative_eq!(
            d.transmission_deviation_deg,
            (90.0 - m.transmission_angle_min_deg).max(m.transmission_angle_max_deg - 90.0),
            max_relative = 1e-12
        );
        assert!(m.transmission_angle_feasible && !m.prbm_exceeds_validity_range);
        assert_eq!(m.exceeds_allowable_stress, Some(false));
    }
    assert!(f.windows(2).all(|w| w[0][0] < w[1][0] && w[0][1] > w[1][1]));
}

#[test]
fn the_baseline_is_the_geometry_only_optimum_and_the_compromise_the_knee() {
    let r = requirements();
    let a = run();
    let f = a.front_objectives();
    // Baseline: smallest objective 1 of the front, with the longest segment that fits.
    assert_eq!(a.baseline_index, 0);
    let base = a.baseline();
    assert!(f.iter().all(|p| base.transmission_deviation_deg <= p[0]));
    let fit = base.rocker / GAMMA;
    let l_max = r.bounds.segment_length[1];
    assert!(GAMMA * base.segment_length <= base.rocker);
    assert!(base.segment_length >= fit.min(l_max) * (1.0 - 1e-8));
    // The geometry-only optimum of the tolerance box, independently of the implementation's
    // 5 × 5 grid: the closed-form synthesis (golden section on the one free parameter) on a
    // 9 × 9 grid of (K, ψ); its best lies at the corner K = 1.08, ψ = 48° (f1 grows with K and
    // ψ here), and the baseline reaches it. (The single-objective NSGA-II pass alone, seed 1,
    // stops 0.156° above it: 37.730° vs 37.574°.)
    let mut best = f64::INFINITY;
    for i in 0..=8 {
        for j in 0..=8 {
            let k = r.time_ratio + r.time_ratio_tolerance * (i as f64 / 4.0 - 1.0);
            let psi = r.flapping_amplitude_deg
                + r.flapping_amplitude_tolerance_deg * (j as f64 / 4.0 - 1.0);
            let s = synthesize_crank_rocker(k, psi.to_radians(), r.ground).expect("synthesis");
            best = best.min(90.0 - s.transmission.quality().to_degrees());
        }
    }
    let corner = synthesize_crank_rocker(1.08, 48f64.to_radians(), r.ground).expect("synthesis");
    assert_relative_eq!(
        best,
        90.0 - corner.transmission.quality().to_degrees(),
        max_relative = 1e-9
    );
    let gap = base.transmission_deviation_deg - best;
    assert!(
        gap.abs() < 1e-9,
        "baseline {} vs synthesis {best}",
        base.transmission_deviation_deg
    );
    // Compromise: the knee of the front's objectives.
    assert_eq!(Some(a.compromise_index), knee_index(&f));
    assert!(a.compromise().peak_potential_energy < base.peak_potential_energy);
}

#[test]
fn generated_designs_load_and_analyse_with_the_front_mechanism() {
    let r = requirements();
    let a = run();
    for (role, f) in [("baseline", a.baseline()), ("compromise", a.compromise())] {
        let design = f.to_design(&r, role);
        let text = serde_json::to_string_pretty(&design).expect("serialise");
        let loaded = Design::from_json_str(&text, role).expect("the design file loads");
        let analysis = modal::analyze_design(&loaded, role, &AnalysisOptions::default())
            .expect("the design analyses");
        let m = analysis
            .result
            .mechanism
            .expect("actuator designs carry a mechanism report");
        assert_relative_eq!(
            m.potential_energy_max,
            f.peak_potential_energy,
            max_relative = 1e-9
        );
        assert_relative_eq!(m.time_ratio, f.mechanism.time_ratio, max_relative = 1e-9);
        assert_relative_eq!(
            m.rocker_swing_deg,
            f.mechanism.rocker_swing_deg,
            max_relative = 1e-9
        );
        // Nothing suspicious: no plausibility, geometry or resonance warning (the modes sit
        // near high flapping harmonics, but those carry < 1e-3 of the excitation).
        assert!(
            analysis.result.warnings.is_empty(),
            "{:?}",
            analysis.result.warnings
        );
        assert!(analysis.result.modes.iter().all(|m| m.converged));
        assert_eq!(analysis.result.modes.len(), r.template.modes.unwrap_or(6));
    }
}

#[test]
fn modal_analysis_along_the_front_matches_single_analyses() {
    let r = requirements();
    let mut a = run();
    // Two designs keep the test short; the CLI runs all of them.
    let keep = [a.baseline_index, a.compromise_index];
    a.front = keep.iter().map(|&i| a.front[i].clone()).collect();
    a.compromise_index = 1;
    let modal = a.analyze_front(&r, &AnalysisOptions::default(), None);
    let summary = a.front_modal_summary(&modal);
    assert_eq!(summary.len(), 2);
    for (i, s) in summary.iter().enumerate() {
        assert_eq!(s.index, i);
        assert!(s.error.is_none());
        assert_eq!(s.frequencies_hz.len(), 3);
        let single = modal::analyze_design(
            &a.front[i].to_design(&r, &s.name),
            &s.name,
            &AnalysisOptions::default(),
        )
        .expect("analysis");
        for k in 0..3 {
            assert_eq!(s.frequencies_hz[k], single.result.modes[k].frequency_hz);
            assert_eq!(s.damping_ratios[k], single.result.modes[k].damping_ratio);
        }
    }
}

#[test]
fn the_shipped_cases_are_what_the_shipped_requirements_produce() {
    // cases/baseline.json and cases/optimized.json are the `flapmodal optimize
    // cases/requirements.json` (pop 100, 100 generations, seed 1) baseline.json and
    // compromise.json with their names set to "baseline" and "optimized". If the optimiser
    // changes, regenerate them that way.
    let r = requirements();
    let a = run();
    for (file, f, name) in [
        ("cases/baseline.json", a.baseline(), "baseline"),
        ("cases/optimized.json", a.compromise(), "optimized"),
    ] {
        let shipped = Design::load(file.as_ref()).expect("shipped case loads");
        let generated = f.to_design(&r, name);
        let (s, g) = (
            shipped.actuator.clone().expect("actuator"),
            generated.actuator.clone().expect("actuator"),
        );
        for (x, y) in [
            (s.crank, g.crank),
            (s.coupler, g.coupler),
            (s.rocker, g.rocker),
            (s.ground, g.ground),
            (
                s.compliant_segment.as_ref().unwrap().length,
                g.compliant_segment.as_ref().unwrap().length,
            ),
        ] {
            assert_relative_eq!(x, y, max_relative = 1e-12);
        }
        let mut shipped_rest = shipped.clone();
        let mut generated_rest = generated.clone();
        for d in [&mut shipped_rest, &mut generated_rest] {
            if let Some(act) = &mut d.actuator {
                act.crank = 0.0;
                act.coupler = 0.0;
                act.rocker = 0.0;
                act.compliant_segment.as_mut().unwrap().length = 0.0;
            }
        }
        assert_eq!(
            shipped_rest, generated_rest,
            "{file}: structure differs from the template"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------------------------

fn with(edit: impl FnOnce(&mut serde_json::Value)) -> Result<Requirements, Error> {
    let text = std::fs::read_to_string(REQUIREMENTS).expect("read");
    let mut v: serde_json::Value = serde_json::from_str(&text).expect("json");
    edit(&mut v);
    Requirements::from_json_str(&v.to_string(), "edited.json")
}

fn bad_path(result: Result<Requirements, Error>) -> String {
    match result {
        Err(Error::Invalid { path, .. }) | Err(Error::Json { path, .. }) => path,
        Err(other) => panic!("unexpected error kind: {other}"),
        Ok(_) => panic!("accepted"),
    }
}

#[test]
fn requirement_errors_name_the_bad_key() {
    assert!(with(|_| {}).is_ok());
    // Unknown keys are refused (deny_unknown_fields), the path naming the key.
    assert_eq!(bad_path(with(|v| v["colour"] = "red".into())), "colour");
    assert_eq!(
        bad_path(with(
            |v| v["bounds"]["crank_ratio"] = serde_json::json!([0.4, 0.2])
        )),
        "bounds.crank_ratio"
    );
    assert_eq!(
        bad_path(with(
            |v| v["bounds"]["segment_length"] = serde_json::json!([0.0, 0.02])
        )),
        "bounds.segment_length"
    );
    assert_eq!(
        bad_path(with(|v| v["time_ratio_tolerance"] = 0.0.into())),
        "time_ratio_tolerance"
    );
    assert_eq!(
        bad_path(with(|v| v["flapping_amplitude_deg"] = 190.0.into())),
        "flapping_amplitude_deg"
    );
    assert_eq!(
        bad_path(with(
            |v| v["transmission_angle_band_deg"] = serde_json::json!([95.0, 135.0])
        )),
        "transmission_angle_band_deg"
    );
    assert_eq!(bad_path(with(|v| v["name"] = "a/b".into())), "name");
    // Fuzz reproducer (fuzz/regressions/crash-807c4318…): 7.5e168 Hz squared past double
    // range in the rocker-velocity statistics (a NaN in the report); at most 1e5 Hz.
    assert_eq!(
        bad_path(with(
            |v| v["flapping_frequency_hz"] = 7.547_924_849_807_02e168.into()
        )),
        "flapping_frequency_hz"
    );
    assert_eq!(
        bad_path(with(
            |v| v["template"]["links"]["crank"]["section"] = "nope".into()
        )),
        "template.links.crank.section"
    );
    assert_eq!(
        bad_path(with(|v| {
            v["template"]["materials"]["spring_steel"]
                .as_object_mut()
                .expect("object")
                .remove("allowable_stress");
        })),
        "template.materials.spring_steel.allowable_stress"
    );
    assert_eq!(
        bad_path(with(
            |v| v["template"]["materials"]["pet"]["density"] = (-1.0).into()
        )),
        "template.materials.pet.density"
    );
    assert_eq!(
        bad_path(with(
            |v| v["template"]["compliant_segment"]["lenght"] = 0.02.into()
        )),
        "template.compliant_segment.lenght"
    );
    // The JSON Schema describes the format.
    let schema = serde_json::to_string(&schemars::schema_for!(Requirements)).expect("schema");
    for key in [
        "time_ratio_tolerance",
        "segment_length",
        "compliant_segment",
        "wing",
    ] {
        assert!(schema.contains(key), "{key}");
    }
}

#[test]
fn a_box_without_feasible_designs_is_an_error_naming_the_constraints() {
    // Cranks longer than the ground: no crank-rocker exists in the box.
    let r = with(|v| v["bounds"]["crank_ratio"] = serde_json::json!([1.1, 1.3])).expect("valid");
    let settings = Nsga2Settings {
        generations: 5,
        ..study_settings()
    };
    match optimize_actuator(&r, REQUIREMENTS, &settings, None) {
        Err(Error::Invalid {
            file,
            path,
            message,
        }) => {
            assert_eq!(file, REQUIREMENTS, "the error names the requirements file");
            assert_eq!(path, "bounds");
            assert!(message.contains("crank_shortest"), "{message}");
        }
        other => panic!("expected an error, got {other:?}"),
    }
    // Bad settings are reported, not panicked on.
    let odd = Nsga2Settings {
        population: 7,
        ..study_settings()
    };
    assert!(matches!(
        optimize_actuator(&requirements(), REQUIREMENTS, &odd, None),
        Err(Error::Optimize { .. })
    ));
}

// ---------------------------------------------------------------------------------------------
// Distance from the nominal K and ψ, holding them, infeasible requirements, plausibility
// ---------------------------------------------------------------------------------------------

/// Every front design reports its distance from the nominal K and ψ (pareto.json and two
/// pareto.csv columns), equal to its mechanism's K − K_req and ψ − ψ_req. With tolerances the
/// geometry-only optimum sits on the lower edge of both (f1 grows with K and ψ here, see the
/// baseline test): −0.02 and −2°. Every front design carries the longest segment that fits
/// (γL = c, or L = L_max), the geometry Howell's fixed–pinned PRBM describes with the segment
/// pinned at C; the shipped requirements give no plausibility warning.
#[test]
fn front_designs_report_their_distance_from_the_nominal_k_and_psi() {
    let r = requirements();
    let a = run();
    assert!(a.warnings.is_empty(), "{:?}", a.warnings);
    assert!(!a.hold_nominal);
    for f in &a.front {
        assert_eq!(f.time_ratio_offset, f.mechanism.time_ratio - r.time_ratio);
        assert_eq!(
            f.rocker_swing_offset_deg,
            f.mechanism.rocker_swing_deg - r.flapping_amplitude_deg
        );
        assert!(f.time_ratio_offset.abs() <= r.time_ratio_tolerance);
        assert!(f.rocker_swing_offset_deg.abs() <= r.flapping_amplitude_tolerance_deg);
        let fit = (f.rocker / GAMMA).min(r.bounds.segment_length[1]);
        assert_relative_eq!(f.segment_length, fit, max_relative = 1e-8);
    }
    let base = a.baseline();
    assert_relative_eq!(base.time_ratio_offset, -0.02, epsilon = 1e-6);
    assert_relative_eq!(base.rocker_swing_offset_deg, -2.0, epsilon = 1e-4);
    let csv = a.pareto_csv();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let k_col = header
        .iter()
        .position(|h| *h == "time_ratio_offset")
        .unwrap();
    let psi_col = header
        .iter()
        .position(|h| *h == "rocker_swing_offset_deg")
        .unwrap();
    let row: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    assert_relative_eq!(
        row[k_col].parse::<f64>().unwrap(),
        base.time_ratio_offset,
        max_relative = 1e-6
    );
    assert_relative_eq!(
        row[psi_col].parse::<f64>().unwrap(),
        base.rocker_swing_offset_deg,
        max_relative = 1e-6
    );
}

/// `"hold_nominal": true` searches only the crank-rockers with exactly K = 1.1 and ψ = 50°, so
/// the study's comparison at those values can be made: every front design has them to
/// round-off, and the baseline is the closed-form synthesis of best transmission quality at
/// exactly (1.1, 50°) (Hartenberg & Denavit; `synthesize_crank_rocker`, golden section over
/// the family's free parameter): f1 = 90° − its quality.
#[test]
fn hold_nominal_keeps_k_and_psi_exactly() {
    let r = with(|v| v["hold_nominal"] = true.into()).expect("valid");
    let a = optimize_actuator(&r, REQUIREMENTS, &study_settings(), None).expect("runs");
    assert!(a.hold_nominal);
    assert_eq!(a.variable_names, ["crank_ratio", "segment_length_m"]);
    assert!(a.front.len() > 1);
    for f in &a.front {
        assert!(f.time_ratio_offset.abs() < 1e-9, "{}", f.time_ratio_offset);
        assert!(
            f.rocker_swing_offset_deg.abs() < 1e-7,
            "{}",
            f.rocker_swing_offset_deg
        );
        assert!(f.constraints.iter().all(|g| *g <= 0.0));
    }
    let s = synthesize_crank_rocker(1.1, 50f64.to_radians(), r.ground).expect("synthesis");
    assert_relative_eq!(
        a.baseline().transmission_deviation_deg,
        90.0 - s.transmission.quality().to_degrees(),
        max_relative = 1e-9
    );
    assert!(a.compromise().peak_potential_energy < a.baseline().peak_potential_energy);
    // A design of the exact family evaluates like the same lengths given directly.
    let p = problem(&r);
    assert!(p.holds_nominal());
    let x = [0.3, 0.025];
    let full = p.full_design(&x).expect("a crank-rocker of the family");
    assert_eq!(
        p.evaluate(&x).objectives,
        p.evaluate_design(&full).objectives
    );
}

/// The example: K 1.2 ± 0.02 and ψ 60 ± 2° cannot keep μ ≥ 45°. The error names the
/// constraint, the variables and the best achievable μ_min, which matches an independent brute
/// force over the (a/d, b/d, c/d) box at a 0.001 step
/// (`tests/reference/transmission_band_brute_force.py 1.2 60 0.02 2`: μ_min 41.948° at K 1.1801,
/// ψ 58.05°). The brute force's grid gives a lower bound of the true best; the library's
/// search lies above it by less than 0.05°. On the shipped requirements the same search finds
/// the feasible margin 7.41° (μ_min 52.41°, brute force 52.413°), which the baseline reaches.
#[test]
fn infeasible_requirements_name_the_constraint_and_the_best_achievable_value() {
    let r = with(|v| {
        v["time_ratio"] = 1.2.into();
        v["flapping_amplitude_deg"] = 60.0.into();
    })
    .expect("valid");
    let best = best_transmission_band(&r).expect("crank-rockers exist in the box");
    assert!(best.margin_deg < 0.0);
    let brute = 41.948;
    assert!(
        best.transmission_angle_min_deg >= brute - 1e-3
            && best.transmission_angle_min_deg < brute + 0.05,
        "{}",
        best.transmission_angle_min_deg
    );
    let settings = Nsga2Settings {
        generations: 5,
        ..study_settings()
    };
    match optimize_actuator(&r, REQUIREMENTS, &settings, None) {
        Err(Error::Invalid { path, message, .. }) => {
            assert_eq!(path, "transmission_angle_band_deg");
            assert!(
                message.contains("transmission_angle_min: μ_min cannot exceed 42.0°"),
                "{message}"
            );
            assert!(message.contains("K 1.2 ± 0.02 and ψ 60 ± 2°"), "{message}");
            assert!(message.contains("crank_ratio, coupler_ratio and rocker_ratio"));
        }
        other => panic!("expected an error, got {other:?}"),
    }
    let shipped = best_transmission_band(&requirements()).expect("feasible box");
    assert!((shipped.margin_deg - 7.413).abs() < 0.05, "{shipped:?}");
    let a = run();
    assert!(
        (90.0 - a.baseline().mechanism.transmission_angle_min_deg) - (90.0 - 52.413) < 0.05,
        "the baseline reaches the box's best μ_min"
    );
    // Bending stress: a 1 mm-thick flexure cannot bend through ±25° within the allowable at
    // any length of the box; the lower bound names the longest segment. σ = K_Θ E c Θ / L with
    // c = 0.5 mm, Θ = 24° at L = min(40 mm, c_max/γ = 35.29 mm): 2.65·206e9·5e-4·0.4189/0.03529
    // = 3.24 GPa > 1.16 GPa.
    let thick = with(|v| v["template"]["sections"]["flexure"]["rectangle"]["width"] = 0.001.into())
        .expect("valid");
    let report = infeasibility_report(&thick);
    assert_eq!(report.len(), 1, "{report:?}");
    assert!(report[0].starts_with("bending_stress: "), "{report:?}");
    assert!(
        report[0].contains("cannot fall below 3.2394e9 Pa"),
        "{report:?}"
    );
}

/// Unit slips in requirements: `"ground": 30` meant in mm (with the segment bounds meant in
/// m) is valid but gives a 30 m ground and an 8.2 m crank; it is warned about, naming the key.
/// So are a segment bound of 40 (mm meant) and a flapping frequency of 4500.
#[test]
fn implausible_requirements_are_warned_about_naming_the_key() {
    assert!(requirements().warnings().is_empty());
    let r = with(|v| v["ground"] = 30.0.into()).expect("valid");
    let w = r.warnings();
    assert!(w.iter().any(|s| s.starts_with("ground: 30 m")), "{w:?}");
    assert!(
        w.iter().any(|s| s.starts_with("bounds.segment_length: ")),
        "the segment bounds are 1000× shorter than the ground: {w:?}"
    );
    let r =
        with(|v| v["bounds"]["segment_length"] = serde_json::json!([0.01, 40.0])).expect("valid");
    let w = r.warnings();
    assert!(
        w.iter()
            .any(|s| s.starts_with("bounds.segment_length[1]: 40 m")),
        "{w:?}"
    );
    let r = with(|v| v["flapping_frequency_hz"] = 4500.0.into()).expect("valid");
    assert!(r.warnings()[0].starts_with("flapping_frequency_hz: 4500 Hz"));
}
