//! NSGA-II, the elitist non-dominated sorting genetic algorithm for real-coded variables.
//!
//! Reference: K. Deb, A. Pratap, S. Agarwal, T. Meyarivan, "A fast and elitist multiobjective
//! genetic algorithm: NSGA-II", IEEE Trans. Evol. Comput. 6(2):182–197, 2002. Operators: bounded
//! simulated binary crossover (SBX; Deb & Agrawal, Complex Systems 9, 1995, bounded form of
//! Deb's NSGA-II code) and polynomial mutation (Deb & Goyal 1996, same code).
//!
//! One generation: binary tournaments by constrained-domination, then crowding distance, pick
//! `N` parents; consecutive pairs give two children each by SBX (probability `p_c`, each variable
//! crossed with probability 0.5) followed by polynomial mutation of each variable with
//! probability `p_m`; parents and children (`2N`) are sorted into fronts by fast non-dominated
//! sorting under constrained-domination (Deb 2002 §VI: a feasible design beats an infeasible one,
//! the smaller total normalised violation wins between infeasible ones, Pareto dominance decides
//! between feasible ones), and the best `N` survive front by front, the last front truncated by
//! decreasing crowding distance ((μ+λ) elitism).
//!
//! Determinism: every random draw comes from one `ChaCha8Rng` seeded from `seed` on the calling
//! thread; only `Problem::evaluate` runs in parallel (rayon), its results collected in input
//! order. The same seed therefore gives the same result whatever the number of threads. Ties in
//! sorting are broken by position in the population, never by hashing or thread timing.

use super::{Evaluation, OptimizeError, Problem};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::cmp::Ordering;

/// Probability that SBX crosses a given variable of a pair selected for crossover (Deb's code
/// and the spec: 0.5, i.e. a uniform choice of which variables are recombined).
pub const VARIABLE_CROSSOVER_PROBABILITY: f64 = 0.5;

/// Parents closer than this in a variable are copied instead of crossed: SBX divides by their
/// distance (same threshold as Deb's code).
const SBX_MIN_PARENT_DISTANCE: f64 = 1.0e-14;

/// Settings of [`nsga2`]. The defaults are Deb et al. (2002)'s: `N = 100`, 250 generations,
/// SBX `p_c = 0.9`, `η_c = 20`, polynomial mutation `p_m = 1/n`, `η_m = 20`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Nsga2Settings {
    /// Population size `N`: even (children come in pairs) and at least 4.
    pub population: usize,
    /// Number of generations after the random initial population; the run evaluates
    /// `N·(generations + 1)` designs.
    pub generations: usize,
    /// Seed of the ChaCha8 random stream; same seed ⇒ same result.
    pub seed: u64,
    /// Probability `p_c ∈ [0, 1]` that a pair of parents is recombined by SBX.
    pub crossover_probability: f64,
    /// SBX distribution index `η_c ≥ 0` (large ⇒ children close to parents).
    pub eta_crossover: f64,
    /// Per-variable mutation probability `p_m ∈ [0, 1]`; `None` means `1/n` for `n` variables.
    pub mutation_probability: Option<f64>,
    /// Polynomial-mutation distribution index `η_m ≥ 0`.
    pub eta_mutation: f64,
}

impl Default for Nsga2Settings {
    fn default() -> Self {
        Self {
            population: 100,
            generations: 250,
            seed: 0,
            crossover_probability: 0.9,
            eta_crossover: 20.0,
            mutation_probability: None,
            eta_mutation: 20.0,
        }
    }
}

/// Largest population [`Nsga2Settings::validate`] accepts: sorting is O(N²) per generation,
/// so 10⁵ already takes minutes; larger requests are refused before any allocation.
pub const MAX_POPULATION: usize = 100_000;
/// Largest number of evaluations `N·(generations + 1)` of one run.
pub const MAX_EVALUATIONS: usize = 100_000_000;

impl Nsga2Settings {
    /// `p_m` as used for `n_variables` variables: the setting, or `1/n` by default.
    pub fn effective_mutation_probability(&self, n_variables: usize) -> f64 {
        self.mutation_probability
            .unwrap_or(1.0 / n_variables.max(1) as f64)
    }

    /// These settings with every default resolved for `n_variables` variables, as a report
    /// should state them.
    pub fn resolved(&self, n_variables: usize) -> Self {
        Self {
            mutation_probability: Some(self.effective_mutation_probability(n_variables)),
            ..self.clone()
        }
    }

    /// Check every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), OptimizeError> {
        if self.population < 4 || self.population % 2 != 0 {
            return Err(OptimizeError::InvalidSetting {
                field: "population",
                reason: format!("expected an even number >= 4, found {}", self.population),
            });
        }
        if self.population > MAX_POPULATION {
            return Err(OptimizeError::InvalidSetting {
                field: "population",
                reason: format!("{} exceeds the limit of {MAX_POPULATION}", self.population),
            });
        }
        let evaluations = self
            .population
            .saturating_mul(self.generations.saturating_add(1));
        if evaluations > MAX_EVALUATIONS {
            return Err(OptimizeError::InvalidSetting {
                field: "generations",
                reason: format!(
                    "{} generations of {} designs is {evaluations} evaluations, more than the limit of {MAX_EVALUATIONS}",
                    self.generations, self.population
                ),
            });
        }
        check_probability("crossover_probability", self.crossover_probability)?;
        check_distribution_index("eta_crossover", self.eta_crossover)?;
        if let Some(p) = self.mutation_probability {
            check_probability("mutation_probability", p)?;
        }
        check_distribution_index("eta_mutation", self.eta_mutation)?;
        Ok(())
    }
}

fn check_probability(field: &'static str, p: f64) -> Result<(), OptimizeError> {
    if (0.0..=1.0).contains(&p) {
        Ok(())
    } else {
        Err(OptimizeError::InvalidSetting {
            field,
            reason: format!("expected a probability in [0, 1], found {p}"),
        })
    }
}

fn check_distribution_index(field: &'static str, eta: f64) -> Result<(), OptimizeError> {
    if eta.is_finite() && eta >= 0.0 {
        Ok(())
    } else {
        Err(OptimizeError::InvalidSetting {
            field,
            reason: format!("expected a finite distribution index >= 0, found {eta}"),
        })
    }
}

/// One evaluated design of the population.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Individual {
    /// Design variables, within the problem's bounds.
    pub x: Vec<f64>,
    /// Objective values (minimised); all `+∞` if the evaluation failed.
    pub objectives: Vec<f64>,
    /// Total normalised constraint violation `Σ max(0, g_i)/s_i ≥ 0`; 0 iff feasible, `+∞` if
    /// the evaluation failed (serialised as `null` in JSON).
    pub violation: f64,
    /// The evaluation returned a NaN/infinite entry (or [`Evaluation::failed`]).
    pub failed: bool,
    /// Index of the non-dominated front (0 = best) in the last survival sort.
    pub rank: usize,
    /// Crowding distance within that front (`+∞` at the front's extremes).
    pub crowding_distance: f64,
}

impl Individual {
    /// Feasible: every constraint satisfied and the evaluation succeeded.
    pub fn is_feasible(&self) -> bool {
        self.violation <= 0.0
    }
}

/// Outcome of a run: the final population and the bookkeeping of the run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OptimizationResult {
    /// Name of the problem solved.
    pub problem: String,
    /// Final population (`N` individuals) with rank and crowding distance of the last survival.
    pub population: Vec<Individual>,
    /// Generations run.
    pub generations: usize,
    /// Number of `Problem::evaluate` calls: `N·(generations + 1)`.
    pub evaluations: usize,
    /// How many of those evaluations failed (NaN/infinite entries).
    pub failed_evaluations: usize,
}

impl OptimizationResult {
    /// The feasible non-dominated designs of the final population, sorted lexicographically by
    /// objectives (f1 first, then f2, ...; ties by `x`), designs with identical objective vectors
    /// kept once. Empty when no design is feasible.
    pub fn pareto_front(&self) -> Vec<&Individual> {
        let feasible: Vec<&Individual> =
            self.population.iter().filter(|i| i.is_feasible()).collect();
        let mut front: Vec<&Individual> = feasible
            .iter()
            .filter(|a| {
                !feasible
                    .iter()
                    .any(|b| pareto_dominates(&b.objectives, &a.objectives))
            })
            .copied()
            .collect();
        front.sort_by(|a, b| {
            lexicographic(&a.objectives, &b.objectives).then_with(|| lexicographic(&a.x, &b.x))
        });
        front.dedup_by(|a, b| a.objectives == b.objectives);
        front
    }
}

fn lexicographic(a: &[f64], b: &[f64]) -> Ordering {
    a.iter()
        .zip(b)
        .map(|(u, v)| u.total_cmp(v))
        .find(|o| o.is_ne())
        .unwrap_or(Ordering::Equal)
}

/// `a` Pareto-dominates `b` (minimisation): no worse in every objective, better in one.
pub fn pareto_dominates(a: &[f64], b: &[f64]) -> bool {
    let mut strictly_better = false;
    for (u, v) in a.iter().zip(b) {
        if u > v {
            return false;
        }
        if u < v {
            strictly_better = true;
        }
    }
    strictly_better
}

/// Constrained-domination of `a` over `b` (Deb et al. 2002, §VI-B): `a` feasible and `b` not; or
/// both infeasible and `a` has the smaller violation; or both feasible and `a` Pareto-dominates
/// `b`.
pub fn constrained_dominates(a: &Individual, b: &Individual) -> bool {
    constrained_relation(a, b) == Ordering::Less
}

/// Constrained-domination in one pass: `Less` if `a` dominates `b`, `Greater` if `b` dominates
/// `a`, `Equal` if neither does.
fn constrained_relation(a: &Individual, b: &Individual) -> Ordering {
    match (a.is_feasible(), b.is_feasible()) {
        (true, false) => Ordering::Less,
        (false, true) => Ordering::Greater,
        // Violations are never NaN (failed evaluations get +inf), so this is a total order.
        (false, false) => a
            .violation
            .partial_cmp(&b.violation)
            .unwrap_or(Ordering::Equal),
        (true, true) => {
            let (mut a_better, mut b_better) = (false, false);
            for (u, v) in a.objectives.iter().zip(&b.objectives) {
                a_better |= u < v;
                b_better |= v < u;
            }
            match (a_better, b_better) {
                (true, false) => Ordering::Less,
                (false, true) => Ordering::Greater,
                _ => Ordering::Equal,
            }
        }
    }
}

/// Fast non-dominated sorting (Deb et al. 2002, §III-A) under constrained-domination:
/// the fronts as lists of indices into `individuals`, best front first, each in increasing index
/// order. `O(M N²)`.
pub fn fast_non_dominated_sort(individuals: &[Individual]) -> Vec<Vec<usize>> {
    let n = individuals.len();
    // dominated[p]: the designs p dominates; domination_count[p]: how many dominate p.
    let mut dominated: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut domination_count = vec![0usize; n];
    for p in 0..n {
        for q in (p + 1)..n {
            match constrained_relation(&individuals[p], &individuals[q]) {
                Ordering::Less => {
                    dominated[p].push(q);
                    domination_count[q] += 1;
                }
                Ordering::Greater => {
                    dominated[q].push(p);
                    domination_count[p] += 1;
                }
                Ordering::Equal => {}
            }
        }
    }
    let mut fronts = Vec::new();
    let mut current: Vec<usize> = (0..n).filter(|&p| domination_count[p] == 0).collect();
    while !current.is_empty() {
        let mut next = Vec::new();
        for &p in &current {
            for &q in &dominated[p] {
                domination_count[q] -= 1;
                if domination_count[q] == 0 {
                    next.push(q);
                }
            }
        }
        next.sort_unstable();
        fronts.push(current);
        current = next;
    }
    fronts
}

/// Crowding distance of each member of one front (Deb et al. 2002, §III-B): for each objective
/// the members are sorted by value, the two extremes get `+∞`, and every interior member adds
/// the gap between its two neighbours divided by the front's extent `f_max − f_min` in that
/// objective. An objective of zero or non-finite extent adds nothing to interior members.
pub fn crowding_distances(front: &[&[f64]]) -> Vec<f64> {
    let n = front.len();
    let mut distance = vec![0.0; n];
    if n == 0 {
        return distance;
    }
    // Objectives present in every member (all of them for a well-formed front).
    let n_objectives = front.iter().map(|f| f.len()).min().unwrap_or(0);
    for m in 0..n_objectives {
        let values: Vec<f64> = front.iter().map(|f| f[m]).collect();
        // Stable sort from index order: equal values keep index order (deterministic).
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
        let (first, last) = (order[0], order[n - 1]);
        distance[first] = f64::INFINITY;
        distance[last] = f64::INFINITY;
        let extent = values[last] - values[first];
        if !(extent.is_finite() && extent > 0.0) {
            continue;
        }
        for k in 1..n.saturating_sub(1) {
            distance[order[k]] += (values[order[k + 1]] - values[order[k - 1]]) / extent;
        }
    }
    distance
}

/// Bounded simulated binary crossover of two parents (Deb & Agrawal 1995, bounded form of
/// Deb's NSGA-II code). Each variable is crossed with probability
/// [`VARIABLE_CROSSOVER_PROBABILITY`]; the spread factor is drawn so that both children stay
/// within `bounds`, and the two children are exchanged with probability 0.5. Variables with
/// equal bounds or parents closer than 1e-14 are copied.
pub fn sbx_crossover<R: Rng + ?Sized>(
    parent_1: &[f64],
    parent_2: &[f64],
    bounds: &[(f64, f64)],
    eta: f64,
    rng: &mut R,
) -> (Vec<f64>, Vec<f64>) {
    let mut child_1 = parent_1.to_vec();
    let mut child_2 = parent_2.to_vec();
    for (i, &(lower, upper)) in bounds.iter().enumerate() {
        if rng.gen::<f64>() >= VARIABLE_CROSSOVER_PROBABILITY {
            continue;
        }
        let (a, b) = (parent_1[i], parent_2[i]);
        if (a - b).abs() <= SBX_MIN_PARENT_DISTANCE || upper <= lower {
            continue;
        }
        let (y1, y2) = if a < b { (a, b) } else { (b, a) };
        let spread = y2 - y1;
        let u: f64 = rng.gen();
        // The spread factor's distribution is truncated so that the child stays inside the
        // bound on its side: beta measures the room between the parents and that bound.
        let beta_q = |beta: f64| {
            let alpha = 2.0 - beta.powf(-(eta + 1.0));
            if u <= 1.0 / alpha {
                (u * alpha).powf(1.0 / (eta + 1.0))
            } else {
                (1.0 / (2.0 - u * alpha)).powf(1.0 / (eta + 1.0))
            }
        };
        let low = 0.5 * ((y1 + y2) - beta_q(1.0 + 2.0 * (y1 - lower) / spread) * spread);
        let high = 0.5 * ((y1 + y2) + beta_q(1.0 + 2.0 * (upper - y2) / spread) * spread);
        let (low, high) = (low.clamp(lower, upper), high.clamp(lower, upper));
        if rng.gen::<f64>() < 0.5 {
            child_1[i] = high;
            child_2[i] = low;
        } else {
            child_1[i] = low;
            child_2[i] = high;
        }
    }
    (child_1, child_2)
}

/// Polynomial mutation in place (Deb & Goyal 1996, bounded form of Deb's NSGA-II code): each
/// variable is perturbed with probability `probability` by `δ_q·(upper − lower)`, with `δ_q`
/// drawn from a polynomial distribution of index `eta` truncated at the bounds.
pub fn polynomial_mutation<R: Rng + ?Sized>(
    x: &mut [f64],
    bounds: &[(f64, f64)],
    probability: f64,
    eta: f64,
    rng: &mut R,
) {
    for (xi, &(lower, upper)) in x.iter_mut().zip(bounds) {
        if rng.gen::<f64>() >= probability || upper <= lower {
            continue;
        }
        let range = upper - lower;
        let delta_1 = (*xi - lower) / range;
        let delta_2 = (upper - *xi) / range;
        let u: f64 = rng.gen();
        let exponent = 1.0 / (eta + 1.0);
        let delta_q = if u <= 0.5 {
            let value = 2.0 * u + (1.0 - 2.0 * u) * (1.0 - delta_1).powf(eta + 1.0);
            value.powf(exponent) - 1.0
        } else {
            let value = 2.0 * (1.0 - u) + 2.0 * (u - 0.5) * (1.0 - delta_2).powf(eta + 1.0);
            1.0 - value.powf(exponent)
        };
        *xi = (*xi + delta_q * range).clamp(lower, upper);
    }
}

/// Run NSGA-II on `problem`. `progress`, if given, is called on the calling thread with the
/// number of generations completed (1 ..= `settings.generations`).
///
/// Errors: invalid settings, invalid bounds or constraint scales, or an evaluation returning the
/// wrong number of objectives/constraints. A NaN/infinite evaluation is not an error: that
/// design is infeasible with infinite violation.
pub fn nsga2<P: Problem + ?Sized>(
    problem: &P,
    settings: &Nsga2Settings,
    progress: Option<&(dyn Fn(usize) + Sync)>,
) -> Result<OptimizationResult, OptimizeError> {
    settings.validate()?;
    let spec = ProblemSpec::new(problem)?;
    let n_variables = spec.bounds.len();
    let mutation_probability = settings.effective_mutation_probability(n_variables);
    let population_size = settings.population;
    let mut rng = ChaCha8Rng::seed_from_u64(settings.seed);

    let initial: Vec<Vec<f64>> = (0..population_size)
        .map(|_| {
            spec.bounds
                .iter()
                .map(|&(lower, upper)| lower + rng.gen::<f64>() * (upper - lower))
                .collect()
        })
        .collect();
    let mut population = spec.evaluate_all(problem, initial)?;
    // Survival of N into N: only assigns rank and crowding for the first tournaments.
    population = survive(population, population_size);

    for generation in 1..=settings.generations {
        let parents = tournament_selection(&population, &mut rng);
        let mut offspring = Vec::with_capacity(population_size);
        for pair in parents.chunks_exact(2) {
            let (p1, p2) = (&population[pair[0]].x, &population[pair[1]].x);
            let (mut c1, mut c2) = if rng.gen::<f64>() < settings.crossover_probability {
                sbx_crossover(p1, p2, &spec.bounds, settings.eta_crossover, &mut rng)
            } else {
                (p1.clone(), p2.clone())
            };
            for child in [&mut c1, &mut c2] {
                polynomial_mutation(
                    child,
                    &spec.bounds,
                    mutation_probability,
                    settings.eta_mutation,
                    &mut rng,
                );
            }
            offspring.push(c1);
            offspring.push(c2);
        }
        let mut combined = population;
        combined.extend(spec.evaluate_all(problem, offspring)?);
        population = survive(combined, population_size);
        if let Some(report) = progress {
            report(generation);
        }
    }

    Ok(OptimizationResult {
        problem: problem.name().to_string(),
        population,
        generations: settings.generations,
        evaluations: spec.evaluations.get(),
        failed_evaluations: spec.failed_evaluations.get(),
    })
}

/// The checked, cached description of a problem, and the evaluation counters of a run.
struct ProblemSpec {
    name: String,
    bounds: Vec<(f64, f64)>,
    n_objectives: usize,
    n_constraints: usize,
    scales: Vec<f64>,
    evaluations: std::cell::Cell<usize>,
    failed_evaluations: std::cell::Cell<usize>,
}

impl ProblemSpec {
    fn new<P: Problem + ?Sized>(problem: &P) -> Result<Self, OptimizeError> {
        let name = problem.name().to_string();
        let invalid = |reason: String| OptimizeError::InvalidProblem {
            problem: name.clone(),
            reason,
        };
        let bounds = problem.bounds();
        if bounds.is_empty() {
            return Err(invalid("no design variables (bounds is empty)".into()));
        }
        for (variable, &(lower, upper)) in bounds.iter().enumerate() {
            if !(lower.is_finite() && upper.is_finite() && lower <= upper) {
                return Err(OptimizeError::InvalidBounds {
                    problem: name.clone(),
                    variable,
                    lower,
                    upper,
                });
            }
        }
        let n_objectives = problem.n_objectives();
        if n_objectives == 0 {
            return Err(invalid("no objectives".into()));
        }
        let n_constraints = problem.n_constraints();
        let scales = problem.constraint_scales();
        if scales.len() != n_constraints {
            return Err(invalid(format!(
                "{} constraint scales for {} constraints",
                scales.len(),
                n_constraints
            )));
        }
        if let Some((i, s)) = scales
            .iter()
            .enumerate()
            .find(|(_, s)| !(s.is_finite() && **s > 0.0))
        {
            return Err(invalid(format!(
                "scale of constraint {i} is {s}, expected finite and > 0"
            )));
        }
        Ok(Self {
            name,
            bounds,
            n_objectives,
            n_constraints,
            scales,
            evaluations: std::cell::Cell::new(0),
            failed_evaluations: std::cell::Cell::new(0),
        })
    }

    /// Evaluate designs in parallel; results are collected in input order, so the outcome does
    /// not depend on the thread count.
    fn evaluate_all<P: Problem + ?Sized>(
        &self,
        problem: &P,
        designs: Vec<Vec<f64>>,
    ) -> Result<Vec<Individual>, OptimizeError> {
        let evaluations: Vec<Evaluation> =
            designs.par_iter().map(|x| problem.evaluate(x)).collect();
        self.evaluations
            .set(self.evaluations.get() + evaluations.len());
        designs
            .into_iter()
            .zip(evaluations)
            .map(|(x, evaluation)| self.individual(x, evaluation))
            .collect()
    }

    fn individual(&self, x: Vec<f64>, evaluation: Evaluation) -> Result<Individual, OptimizeError> {
        let shape_error = |what, expected, found| OptimizeError::EvaluationShape {
            problem: self.name.clone(),
            what,
            expected,
            found,
        };
        if evaluation.objectives.len() != self.n_objectives {
            return Err(shape_error(
                "objectives",
                self.n_objectives,
                evaluation.objectives.len(),
            ));
        }
        if evaluation.constraints.len() != self.n_constraints {
            return Err(shape_error(
                "constraints",
                self.n_constraints,
                evaluation.constraints.len(),
            ));
        }
        let failed = evaluation
            .objectives
            .iter()
            .chain(&evaluation.constraints)
            .any(|v| !v.is_finite());
        let (objectives, violation) = if failed {
            self.failed_evaluations
                .set(self.failed_evaluations.get() + 1);
            (vec![f64::INFINITY; self.n_objectives], f64::INFINITY)
        } else {
            let violation = evaluation
                .constraints
                .iter()
                .zip(&self.scales)
                .map(|(g, s)| g.max(0.0) / s)
                .sum();
            (evaluation.objectives, violation)
        };
        Ok(Individual {
            x,
            objectives,
            violation,
            failed,
            rank: 0,
            crowding_distance: 0.0,
        })
    }
}

/// (μ+λ) survival: the best `size` of `candidates` by front, the last front admitted truncated
/// by decreasing crowding distance (stable: ties keep population order). Sets rank and crowding.
fn survive(mut candidates: Vec<Individual>, size: usize) -> Vec<Individual> {
    let fronts = fast_non_dominated_sort(&candidates);
    let mut chosen: Vec<usize> = Vec::with_capacity(size);
    for (rank, front) in fronts.iter().enumerate() {
        if chosen.len() >= size {
            break;
        }
        let distances = {
            let objectives: Vec<&[f64]> = front
                .iter()
                .map(|&i| candidates[i].objectives.as_slice())
                .collect();
            crowding_distances(&objectives)
        };
        for (&i, &d) in front.iter().zip(&distances) {
            candidates[i].rank = rank;
            candidates[i].crowding_distance = d;
        }
        let room = size - chosen.len();
        if front.len() <= room {
            chosen.extend(front);
        } else {
            let mut by_crowding: Vec<usize> = (0..front.len()).collect();
            by_crowding.sort_by(|&a, &b| distances[b].total_cmp(&distances[a]));
            chosen.extend(by_crowding[..room].iter().map(|&k| front[k]));
        }
    }
    let mut slots: Vec<Option<Individual>> = candidates.into_iter().map(Some).collect();
    chosen.into_iter().filter_map(|i| slots[i].take()).collect()
}

/// `N` binary tournaments between consecutive members of two random permutations of the
/// population (so each design competes exactly twice, as in Deb's code). The winner: the
/// constrained-dominating design, else the larger crowding distance, else a fair coin.
fn tournament_selection<R: Rng + ?Sized>(population: &[Individual], rng: &mut R) -> Vec<usize> {
    let n = population.len();
    let mut competitors: Vec<usize> = Vec::with_capacity(2 * n);
    for _ in 0..2 {
        let mut permutation: Vec<usize> = (0..n).collect();
        permutation.shuffle(rng);
        competitors.extend(permutation);
    }
    competitors
        .chunks_exact(2)
        .map(|pair| {
            let (a, b) = (pair[0], pair[1]);
            let (ia, ib) = (&population[a], &population[b]);
            match constrained_relation(ia, ib) {
                Ordering::Less => return a,
                Ordering::Greater => return b,
                Ordering::Equal => {}
            }
            if ia.crowding_distance > ib.crowding_distance {
                a
            } else if ib.crowding_distance > ia.crowding_distance {
                b
            } else if rng.gen::<bool>() {
                a
            } else {
                b
            }
        })
        .collect()
}
