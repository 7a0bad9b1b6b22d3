//! Multi-objective design optimisation: the problem interface, NSGA-II, quality indicators and
//! the classical benchmark problems.
//!
//! The layout follows argmin's separation: a [`Problem`] (what the user implements) knows nothing
//! of the solver; [`nsga2::nsga2`] (the solver) knows nothing of any particular problem;
//! [`benchmarks`] holds the standard test problems apart from both, and [`indicators`] measures
//! fronts (hypervolume, IGD).
//!
//! Conventions, shared by every module here:
//! - every objective is **minimised**;
//! - a constraint is written `g_i(x) ≤ 0` (feasible when non-positive);
//! - the **total normalised violation** of a design is `CV(x) = Σ_i max(0, g_i(x)) / s_i`, with the
//!   per-constraint scale `s_i > 0` given by [`Problem::constraint_scales`] (default 1). The scale
//!   puts constraints of different units on one footing (Deb 2000, "An efficient constraint
//!   handling method for genetic algorithms", CMAME 186: normalise each constraint by its own
//!   constant, e.g. `g = (x₁² + x₂² − 225)/225`). A design is feasible iff `CV = 0`;
//! - an evaluation with a NaN or infinite entry (or a design the model could not assemble, which a
//!   problem reports with [`Evaluation::failed`]) is infeasible with `CV = +∞` and objectives
//!   `+∞`: it loses to every design that evaluated, and never enters a comparison as NaN.

pub mod actuator;
pub mod benchmarks;
pub mod indicators;
pub mod nsga2;

pub use benchmarks::{
    benchmark_by_name, run_benchmark, Benchmark, BenchmarkReport, FrontPoint, BENCHMARK_NAMES,
};
pub use indicators::{hypervolume, hypervolume_2d, igd};
pub use nsga2::{nsga2, Individual, Nsga2Settings, OptimizationResult};

use serde::{Deserialize, Serialize};

/// A multi-objective, box-bounded, inequality-constrained minimisation problem.
///
/// `Sync` because the solver evaluates designs of one generation in parallel (rayon), sharing
/// `&self` between threads. `evaluate` must be a pure function of `x` for a run to be
/// reproducible from its seed.
pub trait Problem: Sync {
    /// Short name used in reports (e.g. "ZDT1").
    fn name(&self) -> &str;
    /// Lower and upper bound of every design variable, `lower ≤ upper`, both finite. The number
    /// of entries is the number of design variables.
    fn bounds(&self) -> Vec<(f64, f64)>;
    /// Number of objectives (all minimised), at least 1.
    fn n_objectives(&self) -> usize;
    /// Number of inequality constraints `g_i(x) ≤ 0`.
    fn n_constraints(&self) -> usize;
    /// Positive scale `s_i` of each constraint in the total violation `Σ max(0, g_i)/s_i`.
    /// Defaults to 1 for every constraint (the problem's `g_i` are already normalised).
    fn constraint_scales(&self) -> Vec<f64> {
        vec![1.0; self.n_constraints()]
    }
    /// Objectives and constraint values of the design `x` (`x.len()` = number of bounds).
    fn evaluate(&self, x: &[f64]) -> Evaluation;
}

/// The outcome of evaluating one design.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Objective values, all minimised; `n_objectives` entries.
    pub objectives: Vec<f64>,
    /// Constraint values `g_i(x)`, feasible when `≤ 0`; `n_constraints` entries.
    pub constraints: Vec<f64>,
}

impl Evaluation {
    /// An evaluation with objectives and constraint values.
    pub fn new(objectives: Vec<f64>, constraints: Vec<f64>) -> Self {
        Self {
            objectives,
            constraints,
        }
    }

    /// An evaluation of an unconstrained problem.
    pub fn unconstrained(objectives: Vec<f64>) -> Self {
        Self {
            objectives,
            constraints: Vec::new(),
        }
    }

    /// The evaluation of a design the model could not analyse (e.g. a mesh that cannot be
    /// assembled): every entry NaN, which the solver turns into an infeasible design with
    /// infinite violation.
    pub fn failed(n_objectives: usize, n_constraints: usize) -> Self {
        Self {
            objectives: vec![f64::NAN; n_objectives],
            constraints: vec![f64::NAN; n_constraints],
        }
    }
}

/// Errors of the optimisation module.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OptimizeError {
    /// A solver setting is out of its domain.
    #[error("invalid NSGA-II setting `{field}`: {reason}")]
    InvalidSetting {
        /// Name of the offending field of `Nsga2Settings`.
        field: &'static str,
        /// What was expected and what was found.
        reason: String,
    },
    /// The problem definition itself is unusable (no variables, no objectives, bad scales, ...).
    #[error("problem `{problem}` is invalid: {reason}")]
    InvalidProblem {
        /// Problem name.
        problem: String,
        /// What is wrong.
        reason: String,
    },
    /// A variable's bounds are not finite or have `lower > upper`.
    #[error("problem `{problem}`: bounds of variable {variable} are [{lower}, {upper}], expected finite with lower <= upper")]
    InvalidBounds {
        /// Problem name.
        problem: String,
        /// Zero-based index of the variable.
        variable: usize,
        /// Lower bound found.
        lower: f64,
        /// Upper bound found.
        upper: f64,
    },
    /// `Problem::evaluate` returned the wrong number of objectives or constraints.
    #[error("problem `{problem}`: evaluate returned {found} {what}, expected {expected}")]
    EvaluationShape {
        /// Problem name.
        problem: String,
        /// "objectives" or "constraints".
        what: &'static str,
        /// Declared count.
        expected: usize,
        /// Returned count.
        found: usize,
    },
    /// No benchmark of that name.
    #[error("unknown benchmark `{name}`; known: {known}")]
    UnknownBenchmark {
        /// Name asked for.
        name: String,
        /// Comma-separated list of known names.
        known: String,
    },
    /// An indicator was given sets it cannot measure (empty, mismatched dimensions, non-finite).
    #[error("indicator input: {0}")]
    IndicatorInput(String),
}
