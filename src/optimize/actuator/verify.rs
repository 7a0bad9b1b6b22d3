//! The final front's full-resolution check of the modal and cycle quantities: every front
//! design's modes are solved again, unreduced, to [`crate::modal::fast::FAST_TOLERANCE`] (the
//! search's come from the wing's Craig–Bampton reduction, converged to
//! [`crate::modal::fast::SEARCH_TOLERANCE`]) and its flapping cycle is
//! re-analysed with the `cycle` command's own settings on the design as written to disk
//! ([`Resolution::Full`]); its structural values, objectives and constraints
//! are replaced by those, designs that then break a structural bound are dropped, the rest is
//! filtered for dominance again, and the search's error (search against full, per modal or cycle
//! quantity) is measured and reported ([`FrontVerification`]).

use rayon::prelude::*;
use serde::Serialize;

use super::evaluate::Resolution;
use super::structural::CycleSearchSettings;
use super::{ActuatorProblem, FrontDesign, CONSTRAINT_NAMES};
use crate::error::Error;
use crate::optimize::nsga2::pareto_dominates;

/// The search's error on one modal or cycle quantity over the final front.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResolutionError {
    /// The quantity's label (as in `structural_quantity_names`).
    pub quantity: String,
    /// Largest |search − full| / |full| over the re-analysed front designs.
    pub max_relative_error: f64,
    /// Mean of the same.
    pub mean_relative_error: f64,
}

/// How the final front's modal and cycle quantities were checked.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrontVerification {
    /// The cycle analysis's resolution inside the search (with cycle quantities).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub search: Option<CycleSearchSettings>,
    /// The relative residual the search's modes were converged to, and the final front's
    /// (with modal quantities).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub modal_tolerance: Option<ModalTolerance>,
    /// The full resolution of the cycle quantities: the cycle command's defaults (360 steps
    /// per period, 6 periods, 36 model angles, the template's wing mesh; with cycle
    /// quantities).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub full: Option<&'static str>,
    /// Front designs re-analysed.
    pub designs: usize,
    /// Per modal or cycle quantity, the search's error against the full analysis.
    pub errors: Vec<ResolutionError>,
    /// Designs dropped because they break a structural bound at full resolution.
    pub dropped_infeasible: usize,
    /// Designs dropped because they are dominated at full resolution.
    pub dropped_dominated: usize,
    /// Mean wall time of one cycle analysis inside the search, s (cached repeats excluded; 0
    /// without cycle quantities).
    pub search_seconds_per_design: f64,
    /// Mean wall time of one full-resolution cycle analysis, s (0 without cycle quantities).
    pub full_seconds_per_design: f64,
}

/// The relative residuals of the modal evaluations.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ModalTolerance {
    /// Inside the search: [`crate::modal::fast::SEARCH_TOLERANCE`] (on the wing's
    /// Craig–Bampton reduction).
    pub search: f64,
    /// On the final front: [`crate::modal::fast::FAST_TOLERANCE`].
    pub full: f64,
}

/// The full-resolution settings as [`FrontVerification::full`] states them.
pub const FULL_RESOLUTION: &str = "the cycle command's defaults: 360 steps per period, 6 periods, 36 crank-angle models, a Ritz basis of 12 quasi-static and 4 x 8 modal vectors, the template's wing mesh";

/// Re-analyses `front` at full resolution (see the module docs). `None` when the problem has
/// no cycle quantity. Errors when no front design survives.
pub(super) fn verify_front(
    problem: &ActuatorProblem,
    front: &mut Vec<FrontDesign>,
    file: &str,
    warnings: &mut Vec<String>,
) -> Result<Option<FrontVerification>, Error> {
    let Some(s) = problem.structural() else {
        return Ok(None);
    };
    let (modal, cycle) = (s.has_modal_terms(), s.has_cycle_terms());
    if !modal && !cycle {
        return Ok(None);
    }
    let plan = s.plan();
    let full: Vec<Result<Vec<f64>, String>> = front
        .par_iter()
        .map(|f| {
            let stress = problem
                .metrics(&f.x())
                .map_or(f64::NAN, |m| m.bending_stress_max);
            s.values(f.x(), stress, Resolution::Full)
        })
        .collect();
    let verified_terms: Vec<usize> = (0..plan.terms.len())
        .filter(|&t| plan.terms[t].quantity.is_cycle() || plan.terms[t].quantity.is_modal())
        .collect();
    let mut sums = vec![(0.0f64, 0.0f64, 0usize); verified_terms.len()];
    let mut full_seconds = 0.0;
    let designs = front.len();
    let mut kept = Vec::with_capacity(front.len());
    let mut dropped_infeasible = 0;
    for (mut f, values) in front.drain(..).zip(full) {
        let values = match values {
            Ok(v) => v,
            Err(e) => {
                warnings.push(format!(
                    "front design {:?}: the full-resolution analysis failed ({e}); dropped",
                    f.x()
                ));
                dropped_infeasible += 1;
                continue;
            }
        };
        if cycle {
            full_seconds += s
                .cycle_quantities(f.x(), Resolution::Full)
                .map_or(0.0, |q| q.seconds);
        }
        for (k, &t) in verified_terms.iter().enumerate() {
            let (search, exact) = (f.structural[t], values[t]);
            let rel = (search - exact).abs() / exact.abs().max(f64::MIN_POSITIVE);
            sums[k].0 = sums[k].0.max(rel);
            sums[k].1 += rel;
            sums[k].2 += 1;
        }
        f.structural_search = std::mem::replace(&mut f.structural, values);
        let n_geometric = f.objectives.len() - plan.objectives.len();
        for (i, &(t, sign)) in plan.objectives.iter().enumerate() {
            f.objectives[n_geometric + i] = sign * f.structural[t];
        }
        for (i, b) in plan.bounds.iter().enumerate() {
            f.constraints[CONSTRAINT_NAMES.len() + i] = b.sign * (f.structural[b.term] - b.bound);
        }
        if f.constraints.iter().all(|g| *g <= 0.0) {
            kept.push(f);
        } else {
            dropped_infeasible += 1;
        }
    }
    let objectives: Vec<Vec<f64>> = kept.iter().map(|f| f.objectives.clone()).collect();
    let before = kept.len();
    let mut index = 0;
    kept.retain(|_| {
        let i = index;
        index += 1;
        !objectives
            .iter()
            .any(|other| pareto_dominates(other, &objectives[i]))
    });
    let dropped_dominated = before - kept.len();
    if kept.is_empty() {
        return Err(Error::invalid(
            file,
            "structural.constraints",
            format!(
                "none of the {designs} front designs meets every structural constraint in the full-resolution analysis: the search's coarse cycle analysis (structural.cycle) or its modes misjudge them; refine structural.cycle or relax the bounds"
            ),
        ));
    }
    if dropped_infeasible > 0 {
        warnings.push(format!(
            "{dropped_infeasible} of {designs} front designs break a structural constraint in the full-resolution analysis and were dropped"
        ));
    }
    *front = kept;
    let search_seconds = s.mean_search_cycle_seconds();
    Ok(Some(FrontVerification {
        search: cycle.then(|| s.cycle_settings().clone()),
        modal_tolerance: modal.then_some(ModalTolerance {
            search: crate::modal::fast::SEARCH_TOLERANCE,
            full: crate::modal::fast::FAST_TOLERANCE,
        }),
        full: cycle.then_some(FULL_RESOLUTION),
        designs,
        errors: verified_terms
            .iter()
            .zip(sums)
            .map(|(&t, (max, sum, n))| ResolutionError {
                quantity: plan.terms[t].label(),
                max_relative_error: max,
                mean_relative_error: if n > 0 { sum / n as f64 } else { f64::NAN },
            })
            .collect(),
        dropped_infeasible,
        dropped_dominated,
        search_seconds_per_design: search_seconds,
        full_seconds_per_design: if designs > 0 {
            full_seconds / designs as f64
        } else {
            0.0
        },
    }))
}
