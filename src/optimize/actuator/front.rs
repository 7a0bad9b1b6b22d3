//! The result of an actuator optimisation: the front's designs with their mechanism reports,
//! the baseline and compromise picks, the CSV table and the modal analysis of the front.

use std::fmt::Write as _;
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;
use serde::Serialize;

use super::{Requirements, FRONT_MODES};
use crate::design::Design;
use crate::error::Error;
use crate::mechanism::MechanismReport;
use crate::modal::{self, AnalysisOptions, ModalResult, ModeKind};
use crate::optimize::nsga2::Nsga2Settings;

// ---------------------------------------------------------------------------------------------
// The run
// ---------------------------------------------------------------------------------------------

/// One design of the front, with everything the reports need.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrontDesign {
    /// a/d.
    pub crank_ratio: f64,
    /// b/d.
    pub coupler_ratio: f64,
    /// c/d.
    pub rocker_ratio: f64,
    /// Crank a, m.
    pub crank: f64,
    /// Coupler b, m.
    pub coupler: f64,
    /// Rocker c, m.
    pub rocker: f64,
    /// Ground d, m.
    pub ground: f64,
    /// Compliant segment length L, m.
    pub segment_length: f64,
    /// Distance from the nominal time ratio, K − K_req.
    pub time_ratio_offset: f64,
    /// Distance from the nominal flapping amplitude, ψ − ψ_req, degrees.
    pub rocker_swing_offset_deg: f64,
    /// Objective 1: max |90° − μ| over the crank turn, degrees.
    pub transmission_deviation_deg: f64,
    /// Objective 2: peak PRBM potential energy over the cycle, J.
    pub peak_potential_energy: f64,
    /// Every objective value as minimised (structural ones after the two geometric ones; a
    /// maximised quantity negated), in the order of `objective_names`.
    pub objectives: Vec<f64>,
    /// Constraint values g (≤ 0), in the order of `constraint_names` ([`CONSTRAINT_NAMES`],
    /// then the structural bounds).
    pub constraints: Vec<f64>,
    /// The value of every structural quantity of the requirements, in the order of
    /// `structural_quantity_names` (Hz, fractions, Pa, m, N·m, °/s); empty without a
    /// `structural` section. Cycle quantities at full resolution (the `cycle` command's).
    pub structural: Vec<f64>,
    /// The same quantities as the search evaluated them (cycle quantities at the search's
    /// coarse resolution; the modal ones equal `structural`).
    pub structural_search: Vec<f64>,
    /// The full mechanism report (cycle analysis at the flapping frequency).
    pub mechanism: MechanismReport,
}

impl FrontDesign {
    /// The decision vector `[a/d, b/d, c/d, L]`.
    pub fn x(&self) -> [f64; 4] {
        [
            self.crank_ratio,
            self.coupler_ratio,
            self.rocker_ratio,
            self.segment_length,
        ]
    }

    /// A ready-to-analyse actuator design named `name`: the requirements' template with this
    /// design's link lengths and segment length (loadable by `Design::from_json_str`, accepted
    /// unchanged by `analyze`, `compare` and `sweep`).
    pub fn to_design(&self, requirements: &Requirements, name: &str) -> Design {
        requirements.design_for(self.x(), name)
    }
}

/// The outcome of [`optimize_actuator`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ActuatorOptimization {
    /// Name of the requirements.
    pub requirements: String,
    /// NSGA-II settings of both passes.
    pub settings: Nsga2Settings,
    /// Names of the decision variables (`[a/d, L]` with `hold_nominal`), objectives and
    /// constraints. Front designs always carry all four of a/d, b/d, c/d, L.
    pub variable_names: Vec<&'static str>,
    /// Whether K and ψ were held at their nominal values.
    pub hold_nominal: bool,
    /// Plausibility warnings about the requirements ([`Requirements::warnings`]).
    pub warnings: Vec<String>,
    pub objective_names: Vec<String>,
    pub constraint_names: Vec<String>,
    /// Labels of the structural quantities each front design carries.
    pub structural_quantity_names: Vec<String>,
    /// The feasible non-dominated designs, by increasing objective 1.
    pub front: Vec<FrontDesign>,
    /// Index in `front` of the geometry-only baseline (always 0).
    pub baseline_index: usize,
    /// Index in `front` of the compromise (the knee).
    pub compromise_index: usize,
    /// Hypervolume of the front against its stated reference point.
    pub hypervolume: Option<FrontHypervolume>,
    /// The full-resolution check of the modal and cycle quantities (with such quantities only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub front_verification: Option<super::verify::FrontVerification>,
    /// How the baseline and the compromise were chosen.
    pub selection_rules: SelectionRules,
    /// Evaluations of both passes, and how many failed.
    pub evaluations: usize,
    pub failed_evaluations: usize,
    /// Feasible designs in the final population of the two-objective pass.
    pub feasible_in_final_population: usize,
}

/// The hypervolume of a front (all objectives minimised), in objectives normalised by the
/// front's own range: `(f − ideal)/(nadir − ideal)`, reference point 1.1 in every normalised
/// objective, i.e. `nadir + 0.1 (nadir − ideal)` in the objectives' units (Zitzler & Thiele
/// 1998; the 1.1 convention of Ishibuchi et al. 2017, "Reference point specification in
/// hypervolume calculation"). The largest possible value is 1.1^m.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrontHypervolume {
    /// Normalised hypervolume.
    pub value: f64,
    /// The reference point in the objectives' own units.
    pub reference_point: Vec<f64>,
    pub ideal: Vec<f64>,
    pub nadir: Vec<f64>,
}

impl FrontHypervolume {
    /// The hypervolume of the objective vectors `front` (`None` when empty or non-finite).
    pub fn of(front: &[Vec<f64>]) -> Option<Self> {
        let m = front.first()?.len();
        if m == 0 || front.iter().flatten().any(|v| !v.is_finite()) {
            return None;
        }
        let ideal: Vec<f64> = (0..m)
            .map(|k| front.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min))
            .collect();
        let nadir: Vec<f64> = (0..m)
            .map(|k| front.iter().map(|p| p[k]).fold(f64::NEG_INFINITY, f64::max))
            .collect();
        let normalised: Vec<Vec<f64>> = front
            .iter()
            .map(|p| {
                (0..m)
                    .map(|k| {
                        let w = nadir[k] - ideal[k];
                        if w > 0.0 {
                            (p[k] - ideal[k]) / w
                        } else {
                            0.0
                        }
                    })
                    .collect()
            })
            .collect();
        let value = crate::optimize::indicators::hypervolume(&normalised, &vec![1.1; m]).ok()?;
        Some(Self {
            value,
            reference_point: (0..m)
                .map(|k| nadir[k] + 0.1 * (nadir[k] - ideal[k]))
                .collect(),
            ideal,
            nadir,
        })
    }
}

/// The documented selection rules, carried into `pareto.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SelectionRules {
    pub baseline: &'static str,
    pub compromise: &'static str,
}

pub(super) const BASELINE_RULE: &str = "geometry only: minimum of objective 1 (max |90 deg - mu|), then of objective 2, over a single-objective NSGA-II pass, the closed-form crank-rocker synthesis on a 5x5 grid of the K and psi tolerance box, and the front's f1-extreme, with the longest compliant segment that fits (min(L_max, c/gamma)); merged into the front as its first point";
pub(super) const COMPROMISE_RULE_MANY: &str = "compromise programming (Zeleny 1973, p = 2): objectives normalised to [0, 1] over the front, the point nearest the ideal point (0, ..., 0) in the Euclidean norm";
pub(super) const COMPROMISE_RULE: &str = "knee (Das 1999): objectives normalised to [0, 1] over the front, the point farthest from the line through the two extremes on the ideal-point side";

impl ActuatorOptimization {
    /// The baseline design of the front.
    pub fn baseline(&self) -> &FrontDesign {
        &self.front[self.baseline_index]
    }

    /// The compromise design of the front.
    pub fn compromise(&self) -> &FrontDesign {
        &self.front[self.compromise_index]
    }

    /// `pareto.csv`: one row per front design, SI units except the `_deg` columns.
    pub fn pareto_csv(&self) -> String {
        let mut s = String::from(
            "index,role,crank_ratio,coupler_ratio,rocker_ratio,crank_m,coupler_m,rocker_m,ground_m,segment_length_m,transmission_deviation_deg,peak_potential_energy_j,time_ratio,rocker_swing_deg,transmission_angle_min_deg,transmission_angle_max_deg,prbm_stiffness_n_m_per_rad,bending_stress_max_pa,time_ratio_offset,rocker_swing_offset_deg",
        );
        // The structural quantities follow, one column each (labels hold no commas).
        for name in &self.structural_quantity_names {
            let _ = write!(s, ",{name}");
        }
        // Then the cycle quantities as the search's coarse analysis evaluated them.
        let search = self.search_columns();
        for &k in &search {
            let _ = write!(s, ",{} (search)", self.structural_quantity_names[k]);
        }
        s.push('\n');
        for (i, f) in self.front.iter().enumerate() {
            let role = match (i == self.baseline_index, i == self.compromise_index) {
                (true, true) => "baseline+compromise",
                (true, false) => "baseline",
                (false, true) => "compromise",
                _ => "",
            };
            let m = &f.mechanism;
            let _ = writeln!(
                s,
                "{i},{role},{:.9},{:.9},{:.9},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.6},{:.9e},{:.6},{:.6},{:.6},{:.6},{:.6e},{:.6e},{:.6e},{:.6e}",
                f.crank_ratio,
                f.coupler_ratio,
                f.rocker_ratio,
                f.crank,
                f.coupler,
                f.rocker,
                f.ground,
                f.segment_length,
                f.transmission_deviation_deg,
                f.peak_potential_energy,
                m.time_ratio,
                m.rocker_swing_deg,
                m.transmission_angle_min_deg,
                m.transmission_angle_max_deg,
                m.prbm_stiffness,
                m.bending_stress_max,
                f.time_ratio_offset,
                f.rocker_swing_offset_deg
            );
            s.pop();
            for v in &f.structural {
                let _ = write!(s, ",{v:.9e}");
            }
            for &k in &search {
                let _ = write!(s, ",{:.9e}", f.structural_search[k]);
            }
            s.push('\n');
        }
        s
    }

    /// Indices of the structural quantities whose search values differ in kind from the final
    /// ones (the modal and cycle quantities, re-analysed at full resolution).
    fn search_columns(&self) -> Vec<usize> {
        match &self.front_verification {
            None => Vec::new(),
            Some(v) => self
                .structural_quantity_names
                .iter()
                .enumerate()
                .filter(|(_, n)| v.errors.iter().any(|e| &e.quantity == *n))
                .map(|(k, _)| k)
                .collect(),
        }
    }

    /// The objective pairs `[f1, f2]` of the front (for plots).
    pub fn front_objectives(&self) -> Vec<[f64; 2]> {
        self.front
            .iter()
            .map(|f| [f.transmission_deviation_deg, f.peak_potential_energy])
            .collect()
    }

    /// Design name of front member `index`: `<requirements>-front-NNN`.
    pub fn front_design_name(&self, index: usize) -> String {
        format!("{}-front-{index:03}", self.requirements)
    }

    /// Modal analysis of every front design, in parallel (rayon), results in front order. Each
    /// design is `front[i].to_design(requirements, front_design_name(i))`. `progress`, if given,
    /// is called with the number of analyses finished so far (in completion order).
    pub fn analyze_front(
        &self,
        requirements: &Requirements,
        options: &AnalysisOptions,
        progress: Option<&(dyn Fn(usize) + Sync)>,
    ) -> Vec<FrontModal> {
        let done = AtomicUsize::new(0);
        self.front
            .par_iter()
            .enumerate()
            .map(|(index, f)| {
                let name = self.front_design_name(index);
                let design = f.to_design(requirements, &name);
                let result = modal::analyze_design(&design, &name, options).map(|a| a.result);
                let finished = done.fetch_add(1, Ordering::Relaxed) + 1;
                if let Some(report) = progress {
                    report(finished);
                }
                FrontModal {
                    index,
                    name,
                    result,
                }
            })
            .collect()
    }

    /// The first [`FRONT_MODES`] elastic frequencies and damping ratios along the front.
    pub fn front_modal_summary(&self, modal: &[FrontModal]) -> Vec<FrontModalSummary> {
        modal
            .iter()
            .map(|m| {
                let f = &self.front[m.index];
                let (frequencies_hz, damping_ratios, error) = match &m.result {
                    Ok(r) => {
                        let elastic: Vec<_> = r
                            .modes
                            .iter()
                            .filter(|mode| mode.kind != ModeKind::Rigid)
                            .take(FRONT_MODES)
                            .collect();
                        (
                            elastic.iter().map(|mode| mode.frequency_hz).collect(),
                            elastic.iter().map(|mode| mode.damping_ratio).collect(),
                            None,
                        )
                    }
                    Err(e) => (Vec::new(), Vec::new(), Some(e.to_string())),
                };
                FrontModalSummary {
                    index: m.index,
                    name: m.name.clone(),
                    transmission_deviation_deg: f.transmission_deviation_deg,
                    peak_potential_energy: f.peak_potential_energy,
                    frequencies_hz,
                    damping_ratios,
                    error,
                }
            })
            .collect()
    }
}

/// The modal analysis of one front design.
#[derive(Debug)]
pub struct FrontModal {
    /// Index in the front.
    pub index: usize,
    /// Design name.
    pub name: String,
    /// The modal report, or why it failed.
    pub result: Result<ModalResult, Error>,
}

/// One row of `front_modal.json` / `front_modal.csv`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrontModalSummary {
    pub index: usize,
    pub name: String,
    pub transmission_deviation_deg: f64,
    pub peak_potential_energy: f64,
    /// First elastic frequencies, Hz (up to [`FRONT_MODES`]).
    pub frequencies_hz: Vec<f64>,
    /// Their Rayleigh damping ratios (`null` when undamped).
    pub damping_ratios: Vec<Option<f64>>,
    /// Why the analysis failed, if it did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

/// `front_modal.csv`: index, objectives, then f1..f3 (Hz) and ζ1..ζ3 (empty when missing).
pub fn front_modal_csv(summary: &[FrontModalSummary]) -> String {
    let mut s = String::from("index,name,transmission_deviation_deg,peak_potential_energy_j");
    for k in 1..=FRONT_MODES {
        let _ = write!(s, ",frequency_{k}_hz");
    }
    for k in 1..=FRONT_MODES {
        let _ = write!(s, ",damping_ratio_{k}");
    }
    s.push_str(",error\n");
    for r in summary {
        let _ = write!(
            s,
            "{},{},{:.6},{:.9e}",
            r.index, r.name, r.transmission_deviation_deg, r.peak_potential_energy
        );
        for k in 0..FRONT_MODES {
            match r.frequencies_hz.get(k) {
                Some(f) => {
                    let _ = write!(s, ",{f:.6}");
                }
                None => s.push(','),
            }
        }
        for k in 0..FRONT_MODES {
            match r.damping_ratios.get(k).copied().flatten() {
                Some(z) => {
                    let _ = write!(s, ",{z:.6}");
                }
                None => s.push(','),
            }
        }
        // Quote the error text: it may contain commas.
        let error = r.error.as_deref().unwrap_or("").replace('"', "'");
        let _ = writeln!(s, ",\"{error}\"");
    }
    s
}
