//! The actuator optimisation run: the two NSGA-II passes, the baseline and the front's
//! clean-up, and the error when no design is feasible.

use super::front::{
    FrontHypervolume, SelectionRules, BASELINE_RULE, COMPROMISE_RULE, COMPROMISE_RULE_MANY,
};
use super::knee::compromise_programming_index;
use super::{
    infeasibility_report, knee_index, ActuatorOptimization, ActuatorProblem, FrontDesign,
    Requirements, CONSTRAINT_NAMES, OBJECTIVE_NAMES, SEGMENT_FIT_MARGIN,
};
use crate::error::Error;
use crate::mechanism::{synthesize_crank_rocker, MechanismOptions, MechanismReport, PrbmSegment};
use crate::optimize::nsga2::{
    nsga2, pareto_dominates, Individual, Nsga2Settings, OptimizationResult,
};
use crate::optimize::{Evaluation, Problem};

/// Number of progress steps [`optimize_actuator`] reports: the generations of both passes.
pub fn progress_steps(settings: &Nsga2Settings) -> usize {
    settings.generations.saturating_mul(2)
}

fn optimize_error(file: &str, source: crate::optimize::OptimizeError) -> Error {
    Error::Optimize {
        context: format!("optimize {file}"),
        source,
    }
}

/// Runs the actuator optimisation: the two-objective NSGA-II pass, the single-objective
/// baseline pass, then the selection of the baseline and the knee (module docs). `progress`, if
/// given, is called with the number of generations done over both passes (up to
/// [`progress_steps`]). Errors for invalid requirements or settings, when no design satisfies
/// every constraint, or when a chosen design cannot be expanded into a structure; they name
/// `file`, the requirements file (or whatever the caller calls its source).
pub fn optimize_actuator(
    requirements: &Requirements,
    file: &str,
    settings: &Nsga2Settings,
    progress: Option<&(dyn Fn(usize) + Sync)>,
) -> Result<ActuatorOptimization, Error> {
    let problem = ActuatorProblem::new(requirements, file)?;
    let generations = settings.generations;

    let front_run = nsga2(&problem, settings, progress).map_err(|e| optimize_error(file, e))?;
    let single = problem.clone().transmission_only();
    let shifted = |g: usize| {
        if let Some(p) = progress {
            p(generations + g)
        }
    };
    let shifted: &(dyn Fn(usize) + Sync) = &shifted;
    let baseline_run =
        nsga2(&single, settings, progress.map(|_| shifted)).map_err(|e| optimize_error(file, e))?;

    let feasible_in_final_population = front_run
        .population
        .iter()
        .filter(|i| i.is_feasible())
        .count();
    // Every front design with the longest segment that fits (module docs): same kinematics,
    // less energy and stress, so the shorter original is dominated.
    // With structural terms a longer segment is no longer better in every objective (its
    // softer spring lowers the frequencies): the original designs stay candidates too.
    let structural = problem.structural();
    let mut candidates: Vec<[f64; 4]> = front_run
        .pareto_front()
        .iter()
        .filter_map(|i| problem.full_design(&i.x))
        .flat_map(|x| {
            let longer = lengthen_segment(x, requirements, &problem);
            if structural.is_some() && longer != x {
                vec![longer, x]
            } else {
                vec![longer]
            }
        })
        .collect();
    if candidates.is_empty() {
        return Err(no_feasible_design(file, requirements, &problem, &front_run));
    }

    // Baseline: the single pass's best geometry with the longest segment that fits, or the
    // front's own f1-extreme if that is better.
    let evaluate2 = |x: &[f64; 4]| problem.evaluate_design(x);
    let is_feasible = |e: &Evaluation| {
        e.objectives.iter().all(|v| v.is_finite()) && e.constraints.iter().all(|g| *g <= 0.0)
    };
    let lexicographic = |a: &Evaluation, b: &Evaluation| {
        a.objectives[0]
            .total_cmp(&b.objectives[0])
            .then(a.objectives[1].total_cmp(&b.objectives[1]))
    };
    let mut baseline: Option<([f64; 4], Evaluation)> = None;
    let bounds = problem.design_box();
    let mut consider = |x: [f64; 4]| {
        if !x
            .iter()
            .zip(&bounds)
            .all(|(v, (lo, hi))| v >= lo && v <= hi)
        {
            return;
        }
        let e = evaluate2(&x);
        let better = match &baseline {
            None => true,
            Some((_, b)) => lexicographic(&e, b).is_lt(),
        };
        if is_feasible(&e) && better {
            baseline = Some((x, e));
        }
    };
    if let Some(best) = best_single_objective(&baseline_run).and_then(|x| problem.full_design(&x)) {
        consider(lengthen_segment(best, requirements, &problem));
        consider(best);
    }
    for x in synthesis_candidates(requirements) {
        consider(lengthen_segment(x, requirements, &problem));
    }
    for &x in &candidates {
        consider(x);
    }
    let Some((baseline_x, _)) = baseline else {
        return Err(no_feasible_design(file, requirements, &problem, &front_run));
    };
    candidates.push(baseline_x);

    // Non-dominated filter of the front plus the baseline, by increasing f1 (ties: f2, then x),
    // identical objective vectors kept once (the first in that order).
    let mut evaluated: Vec<([f64; 4], Evaluation)> = candidates
        .into_iter()
        .map(|x| (x, evaluate2(&x)))
        .filter(|(_, e)| is_feasible(e))
        .collect();
    evaluated.sort_by(|(xa, a), (xb, b)| {
        lexicographic(a, b).then_with(|| {
            xa.iter()
                .zip(xb)
                .map(|(u, v)| u.total_cmp(v))
                .find(|o| o.is_ne())
                .unwrap_or(std::cmp::Ordering::Equal)
        })
    });
    let objectives: Vec<Vec<f64>> = evaluated
        .iter()
        .map(|(_, e)| e.objectives.clone())
        .collect();
    let mut keep: Vec<usize> = (0..evaluated.len())
        .filter(|&i| {
            !objectives
                .iter()
                .any(|other| pareto_dominates(other, &objectives[i]))
        })
        .collect();
    keep.dedup_by(|j, i| objectives[*i] == objectives[*j]);

    let options = MechanismOptions {
        flapping_frequency_hz: requirements.flapping_frequency_hz,
        transmission_band: problem.band,
        ..MechanismOptions::default()
    };
    let mut front = Vec::with_capacity(keep.len());
    for i in keep {
        let (x, e) = &evaluated[i];
        let linkage = problem.linkage(x).map_err(|source| Error::Mechanism {
            file: file.to_string(),
            path: "front".into(),
            source,
        })?;
        let segment = PrbmSegment {
            length: x[3],
            ..problem.segment
        };
        let mechanism =
            MechanismReport::build_with(&linkage, Some(&segment), &options).map_err(|source| {
                Error::Mechanism {
                    file: file.to_string(),
                    path: "front".into(),
                    source,
                }
            })?;
        front.push(FrontDesign {
            crank_ratio: x[0],
            coupler_ratio: x[1],
            rocker_ratio: x[2],
            crank: linkage.crank,
            coupler: linkage.coupler,
            rocker: linkage.rocker,
            ground: linkage.ground,
            segment_length: x[3],
            time_ratio_offset: mechanism.time_ratio - requirements.time_ratio,
            rocker_swing_offset_deg: mechanism.rocker_swing_deg
                - requirements.flapping_amplitude_deg,
            transmission_deviation_deg: e.objectives[0],
            peak_potential_energy: e.objectives[1],
            objectives: e.objectives.clone(),
            constraints: e.constraints.clone(),
            structural: structural_quantities(&problem, x),
            structural_search: Vec::new(),
            mechanism,
        });
    }
    for f in &mut front {
        f.structural_search = f.structural.clone();
    }
    let mut warnings = requirements.warnings();
    let front_verification =
        super::verify::verify_front(&problem, &mut front, file, &mut warnings)?;
    let objectives: Vec<Vec<f64>> = front.iter().map(|f| f.objectives.clone()).collect();
    let compromise_index = if problem.n_objectives() == 2 {
        let points: Vec<[f64; 2]> = objectives.iter().map(|o| [o[0], o[1]]).collect();
        knee_index(&points).unwrap_or(0)
    } else {
        compromise_programming_index(&objectives).unwrap_or(0)
    };
    let hypervolume = FrontHypervolume::of(&objectives);
    let result = ActuatorOptimization {
        requirements: requirements.name.clone(),
        settings: settings.resolved(problem.variable_names().len()),
        variable_names: problem.variable_names(),
        hold_nominal: requirements.hold_nominal,
        warnings,
        objective_names: objective_names(&problem),
        constraint_names: CONSTRAINT_NAMES
            .iter()
            .map(|s| s.to_string())
            .chain(problem.structural_bounds().iter().map(|b| b.name.clone()))
            .collect(),
        structural_quantity_names: structural
            .map(|s| s.plan().terms.iter().map(|t| t.label()).collect())
            .unwrap_or_default(),
        front,
        baseline_index: 0,
        compromise_index,
        hypervolume,
        front_verification,
        selection_rules: SelectionRules {
            baseline: BASELINE_RULE,
            compromise: if problem.n_objectives() == 2 {
                COMPROMISE_RULE
            } else {
                COMPROMISE_RULE_MANY
            },
        },
        evaluations: front_run.evaluations + baseline_run.evaluations,
        failed_evaluations: front_run.failed_evaluations + baseline_run.failed_evaluations,
        feasible_in_final_population,
    };
    // The two designs written to disk must expand into a structure.
    for (role, f) in [
        ("baseline", result.baseline()),
        ("compromise", result.compromise()),
    ] {
        let name = format!("{}-{role}", requirements.name);
        f.to_design(requirements, &name)
            .expand_actuator(&format!("{name} (generated from {file})"))?;
    }
    Ok(result)
}

/// Names of the problem's objectives: the two geometric ones, then each structural one
/// (a maximised quantity enters negated, and its name says so).
fn objective_names(problem: &ActuatorProblem) -> Vec<String> {
    let mut names: Vec<String> = OBJECTIVE_NAMES.iter().map(|s| s.to_string()).collect();
    if let Some(s) = problem.structural() {
        let plan = s.plan();
        for &(t, sign) in &plan.objectives {
            let label = plan.terms[t].label();
            names.push(if sign < 0.0 {
                format!("-{label} (maximised)")
            } else {
                label
            });
        }
    }
    names
}

/// The value of every structural term at full design `x` (empty without a `structural`
/// section; NaN where the model could not be analysed).
fn structural_quantities(problem: &ActuatorProblem, x: &[f64; 4]) -> Vec<f64> {
    let Some(s) = problem.structural() else {
        return Vec::new();
    };
    let stress = problem
        .metrics(x)
        .map_or(f64::NAN, |m| m.bending_stress_max);
    s.values(*x, stress, super::evaluate::Resolution::Search)
        .unwrap_or_else(|_| vec![f64::NAN; s.plan().terms.len()])
}

/// The best feasible decision vector of a single-objective run (ties: smaller x,
/// lexicographically).
fn best_single_objective(run: &OptimizationResult) -> Option<Vec<f64>> {
    run.population
        .iter()
        .filter(|i| i.is_feasible())
        .min_by(|a, b| {
            a.objectives[0].total_cmp(&b.objectives[0]).then_with(|| {
                a.x.iter()
                    .zip(&b.x)
                    .map(|(u, v)| u.total_cmp(v))
                    .find(|o| o.is_ne())
                    .unwrap_or(std::cmp::Ordering::Equal)
            })
        })
        .map(|i: &Individual| i.x.clone())
}

/// Points per axis of the grid over the tolerance box `[K ± tol_K] × [ψ ± tol_ψ]` on which the
/// baseline candidates are synthesised (corners, edge midpoints and centre).
const SYNTHESIS_GRID: usize = 5;

/// Geometry-only candidates in closed form: for each (K, ψ) of a grid over the tolerance box,
/// the crank-rocker of best transmission quality ([`synthesize_crank_rocker`], i.e. the minimum
/// of objective 1 for that K and ψ), as `[a/d, b/d, c/d, L_min]`. Points whose synthesis fails
/// are skipped; the caller checks the bounds and every constraint.
fn synthesis_candidates(requirements: &Requirements) -> Vec<[f64; 4]> {
    let d = requirements.ground;
    // With `hold_nominal` the tolerance box shrinks to the nominal point.
    let (n, spread) = if requirements.hold_nominal {
        (1, 0.0)
    } else {
        (SYNTHESIS_GRID, 1.0)
    };
    let steps = (n.max(2) - 1) as f64;
    let mut out = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let u = if n == 1 {
                0.0
            } else {
                2.0 * i as f64 / steps - 1.0
            };
            let v = if n == 1 {
                0.0
            } else {
                2.0 * j as f64 / steps - 1.0
            };
            let k = requirements.time_ratio + requirements.time_ratio_tolerance * spread * u;
            let psi = requirements.flapping_amplitude_deg
                + requirements.flapping_amplitude_tolerance_deg * spread * v;
            if let Ok(s) = synthesize_crank_rocker(k, psi.to_radians(), d) {
                let l = s.linkage;
                out.push([
                    l.crank / d,
                    l.coupler / d,
                    l.rocker / d,
                    requirements.bounds.segment_length[0],
                ]);
            }
        }
    }
    out
}

/// The same geometry with the longest segment that fits: `min(L_max, c/γ)` less a relative
/// 1e-9, never shorter than the given one.
fn lengthen_segment(
    x: [f64; 4],
    requirements: &Requirements,
    problem: &ActuatorProblem,
) -> [f64; 4] {
    let fit = x[2] * requirements.ground / problem.segment.gamma * (1.0 - SEGMENT_FIT_MARGIN);
    let longest = fit.min(requirements.bounds.segment_length[1]);
    [x[0], x[1], x[2], longest.max(x[3])]
}

/// The error when no feasible design was found: names the constraints the least-violating
/// design of the final population breaks.
fn no_feasible_design(
    file: &str,
    requirements: &Requirements,
    problem: &ActuatorProblem,
    run: &OptimizationResult,
) -> Error {
    let proven = infeasibility_report(requirements);
    let closest = run
        .population
        .iter()
        .min_by(|a, b| a.violation.total_cmp(&b.violation));
    let detail = closest
        .map(|i| {
            let e = problem.evaluate(&i.x);
            let broken: Vec<String> = e
                .constraints
                .iter()
                .zip(CONSTRAINT_NAMES)
                .filter(|(g, _)| g.is_nan() || **g > 0.0)
                .map(|(g, name)| format!("{name} (g = {g:.4e})"))
                .collect();
            format!(
                "; the least-violating design x = {:?} breaks {}",
                i.x,
                broken.join(", ")
            )
        })
        .unwrap_or_default();
    let Some(first) = proven.first() else {
        return Error::invalid(
            file,
            "bounds",
            format!(
                "no design in the search box meets every constraint after {} evaluations: widen the bounds or the tolerances{detail}",
                run.evaluations
            ),
        );
    };
    // The key a user would change first for the first provably violated constraint.
    let path = if first.starts_with("transmission_angle") {
        "transmission_angle_band_deg"
    } else if first.starts_with("prbm_validity") {
        "flapping_amplitude_deg"
    } else if first.starts_with("bending_stress") {
        "template.compliant_segment"
    } else {
        "bounds"
    };
    Error::invalid(
        file,
        path,
        format!(
            "no design can meet every constraint: {}{detail}",
            proven.join("; ")
        ),
    )
}
