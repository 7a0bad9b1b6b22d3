//! Structural evaluation of one candidate actuator inside the search: the terms of the
//! requirements' `structural` section ([`super::structural`]) on the design's finite-element
//! model, through the fast modal evaluation ([`crate::modal::fast`]: topology, constraint
//! reduction, sparsity pattern and symbolic factorization shared by every design, built once
//! from the nominal K, ψ crank-rocker of the requirements).
//!
//! Modal quantities are computed at two resolutions too: inside the search
//! ([`Resolution::Search`], [`FastModal::evaluate_search`]) on the wing's Craig–Bampton
//! reduction ([`crate::modal::fast::craig_bampton`]: 189 instead of 1,162 DOFs, frequencies
//! within about 1e-7 of the unreduced pencil's) with each pair converged to the relative
//! residual [`crate::modal::fast::SEARCH_TOLERANCE`] (1e-3: frequencies within about 5e-7);
//! on the stroke bench (10 designs × 8 crank angles) within 6.4e-7 of the final front's, in
//! 1.24 ms per angle against 2.79 ms unreduced at the same residual. The final front
//! ([`Resolution::Full`]) is solved unreduced to [`crate::modal::fast::FAST_TOLERANCE`] (1e-5:
//! `analyze`'s frequencies within 1e-9).
//!
//! Over the stroke each crank angle is started from the reference design's converged modes at
//! that angle, solved once when the evaluator is built (a deterministic warm start: the result
//! does not depend on which thread evaluates which design, so a run is reproducible from its
//! seed for any thread count; warm starts from a design's parent are not used for that
//! reason). Modes change more between crank angles 45° apart than between designs at one
//! angle: on the stroke bench (10 designs × 8 angles, residual 1e-3) 2.15 block solves per
//! angle against 3.67 when each angle starts from the design's previous angle, and 2.51
//! against 3.71 with the designs spread over crank ratios 0.26–0.44. Modes are tracked between
//! neighbouring angles by the greedy MAC matching `sweep` uses, in each angle's wing frame
//! ([`crate::modal::wing_frame`]).
//!
//! Cycle quantities come from the flapping-cycle analysis of the design
//! ([`crate::dynamics::cycle`], what the `cycle` command runs) at two resolutions:
//! - **search** ([`Resolution::Search`]), every design the search evaluates: the coarse
//!   settings of `structural.cycle` ([`CycleSearchSettings`]: by default the `cycle` model with
//!   72 steps per period and one period after the shooting solve, within
//!   [`super::structural::SEARCH_ERROR`] of the full analysis; optionally fewer model angles,
//!   a smaller basis or a coarser wing mesh);
//! - **full** ([`Resolution::Full`]), the final front: the `cycle` command's defaults on the
//!   design as written to disk, so a front design's cycle values are exactly what `cycle`
//!   reports for its design file.
//!
//! The cycle analysis is deterministic (its parallel loops collect in order), so the search
//! stays reproducible from its seed for any thread count. Results are cached per design
//! vector: NSGA-II's offspring often repeat a parent (no crossover, no mutation), and the
//! front assembly re-evaluates its candidates.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use super::structural::{CycleSearchSettings, Over, Quantity, StructuralPlan, Term};
use super::Requirements;
use crate::error::Error;
use crate::mechanism::synthesize_crank_rocker;
use crate::modal::fast::{FastModal, FastModalError, FAST_TOLERANCE};
use crate::modal::mac::mac_matrix;
use crate::modal::resonance::nearest_harmonic;
use crate::modal::wing_frame::WingFrame;
use crate::modal::RayleighCoefficients;
use faer::Mat;

/// Modes 1…3 enter a `resonance_margin` without `mode`.
pub const RESONANCE_MODES: usize = 3;

/// Frequencies (Hz) of each tracked mode at each crank angle, `[track][angle]`, and the MAC
/// of each track with its partner at the previous angle.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackedModes {
    pub crank_angles_deg: Vec<f64>,
    pub frequency_hz: Vec<Vec<f64>>,
    pub mac: Vec<Vec<f64>>,
    /// Mode number (1-based, ascending frequency) of each track at each angle.
    pub mode: Vec<Vec<usize>>,
}

/// The resolution of a modal or cycle evaluation (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Resolution {
    /// The coarse settings of `structural.cycle` and modes on the wing's Craig–Bampton
    /// reduction converged to [`crate::modal::fast::SEARCH_TOLERANCE`], inside the search.
    Search,
    /// The `cycle` command's defaults on the design as written and modes converged to
    /// [`crate::modal::fast::FAST_TOLERANCE`], for the final front.
    Full,
}

/// The whole-cycle quantities of one design's flexible response.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleQuantities {
    /// Largest elastic displacement of any node, m.
    pub max_deformation_m: f64,
    /// Peak drive torque, N·m.
    pub peak_drive_torque_nm: f64,
    /// Standard deviation of the output angular velocity, °/s.
    pub angular_velocity_std_deg_s: f64,
    /// Wall time of the analysis, s.
    pub seconds: f64,
}

impl CycleQuantities {
    /// The value of cycle quantity `q`.
    pub fn value(&self, q: Quantity) -> f64 {
        match q {
            Quantity::MaxDeformation => self.max_deformation_m,
            Quantity::PeakDriveTorque => self.peak_drive_torque_nm,
            Quantity::AngularVelocityStd => self.angular_velocity_std_deg_s,
            _ => f64::NAN,
        }
    }
}

type Key = [u64; 4];

fn key(x: [f64; 4]) -> Key {
    x.map(f64::to_bits)
}

/// The structural side of the actuator problem.
pub struct StructuralEvaluator {
    requirements: Requirements,
    file: String,
    plan: StructuralPlan,
    fast: FastModal,
    /// The reference design's converged block at each of [`Self::crank_angles_deg`]: the
    /// start of every design's solve at that angle.
    angle_starts: Vec<Mat<f64>>,
    rayleigh: Option<RayleighCoefficients>,
    modal_cache: Mutex<HashMap<(Key, Resolution), Arc<TrackedModes>>>,
    cycle_cache: Mutex<HashMap<(Key, Resolution), CycleQuantities>>,
}

impl std::fmt::Debug for StructuralEvaluator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StructuralEvaluator")
            .field("plan", &self.plan)
            .field("dofs", &self.fast.dofs())
            .finish()
    }
}

/// A shared evaluator (the problem is cloned for the baseline pass).
#[derive(Debug, Clone)]
pub struct StructuralHandle(pub Arc<StructuralEvaluator>);

impl PartialEq for StructuralHandle {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

impl StructuralEvaluator {
    /// The evaluator of validated `requirements` with a resolved `plan`.
    pub fn new(
        requirements: &Requirements,
        file: &str,
        plan: StructuralPlan,
    ) -> Result<Self, Error> {
        let d = requirements.ground;
        let s = synthesize_crank_rocker(
            requirements.time_ratio,
            requirements.flapping_amplitude_deg.to_radians(),
            d,
        )
        .map_err(|source| Error::Mechanism {
            file: file.to_string(),
            path: "time_ratio".into(),
            source,
        })?;
        let l = s.linkage;
        let gamma = requirements.template.compliant_segment.gamma;
        let [l_lo, l_hi] = requirements.bounds.segment_length;
        let length = (l.rocker / gamma * (1.0 - 1e-9)).min(l_hi).max(l_lo);
        let x = [l.crank / d, l.coupler / d, l.rocker / d, length];
        let reference = requirements.design_for(x, &format!("{}-reference", requirements.name));
        let expanded = reference
            .expand_actuator(file)?
            .expect("requirements designs are actuators");
        let fast = FastModal::new(&expanded.design, file, plan.modes)?;
        let rayleigh = crate::modal::rayleigh_coefficients(reference.damping.as_ref());
        let mut evaluator = Self {
            requirements: requirements.clone(),
            file: file.to_string(),
            plan,
            fast,
            angle_starts: Vec::new(),
            rayleigh,
            modal_cache: Mutex::new(HashMap::new()),
            cycle_cache: Mutex::new(HashMap::new()),
        };
        if evaluator.has_cycle_terms() {
            // The template must suit the cycle analysis, and the search's wing mesh must
            // expand: errors re-rooted at the requirements' keys.
            let reroot = |e: Error, from: &str, to: &str| match e {
                Error::Invalid {
                    file,
                    path,
                    message,
                } if path.starts_with(from) => Error::Invalid {
                    file,
                    path: format!("{to}{}", &path[from.len()..]),
                    message,
                },
                other => other,
            };
            crate::dynamics::model::check_cycle_actuator(&reference, file)
                .map_err(|e| reroot(e, "actuator.", "template."))?;
            let coarse = evaluator.cycle_design(x, Resolution::Search, "reference");
            coarse
                .expand_actuator(file)
                .map_err(|e| {
                    reroot(
                        e,
                        "actuator.wing.elements",
                        "structural.cycle.wing_elements",
                    )
                })
                .map_err(|e| {
                    reroot(e, "actuator.wing.battens", "structural.cycle.wing_elements")
                })?;
        }
        // The reference's modes at each crank angle, each angle started from the previous.
        let mut starts: Vec<Mat<f64>> = Vec::new();
        for (k, &angle) in evaluator.crank_angles_deg().iter().enumerate() {
            let mut at = reference.clone();
            if let Some(a) = at.actuator.as_mut() {
                a.crank_angle_deg = angle;
            }
            let expanded = at
                .expand_actuator(file)?
                .expect("requirements designs are actuators");
            let modes = evaluator
                .fast
                .evaluate_from(&expanded.design, file, starts.last())
                .map_err(|e| match e {
                    FastModalError::Failed(e) => e,
                    FastModalError::Topology(s) => Error::invalid(
                        file,
                        "template",
                        format!("the template at crank angle {angle}° (stroke angle {k}): {s}"),
                    ),
                })?;
            starts.push(modes.block);
        }
        evaluator.angle_starts = starts;
        Ok(evaluator)
    }

    /// Mean wall time of the search-resolution cycle analyses run so far, s (0 without any).
    pub fn mean_search_cycle_seconds(&self) -> f64 {
        let cache = self.cycle_cache.lock().expect("cache");
        let times: Vec<f64> = cache
            .iter()
            .filter(|((_, r), _)| *r == Resolution::Search)
            .map(|(_, q)| q.seconds)
            .collect();
        if times.is_empty() {
            0.0
        } else {
            times.iter().sum::<f64>() / times.len() as f64
        }
    }

    /// Whether the plan has a cycle quantity.
    pub fn has_cycle_terms(&self) -> bool {
        self.plan.terms.iter().any(|t| t.quantity.is_cycle())
    }

    /// Whether any term needs the modal analysis.
    pub fn has_modal_terms(&self) -> bool {
        self.plan.terms.iter().any(|t| t.quantity.is_modal())
    }

    /// The design the cycle analysis of `x` runs on at `resolution`: the requirements' design
    /// (named `name`), with the search's wing mesh at [`Resolution::Search`].
    pub fn cycle_design(
        &self,
        x: [f64; 4],
        resolution: Resolution,
        name: &str,
    ) -> crate::design::Design {
        let mut design = self.requirements.design_for(x, name);
        if resolution == Resolution::Search {
            if let (Some(w), Some(e)) = (
                design.actuator.as_mut().and_then(|a| a.wing.as_mut()),
                self.plan.cycle.wing_elements,
            ) {
                w.elements = e;
            }
        }
        design
    }

    /// The cycle analysis options at `resolution`.
    pub fn cycle_options(&self, resolution: Resolution) -> crate::dynamics::CycleOptions {
        match resolution {
            Resolution::Search => self.plan.cycle.cycle_options(),
            Resolution::Full => crate::dynamics::CycleOptions::default(),
        }
    }

    /// The search's cycle settings.
    pub fn cycle_settings(&self) -> &CycleSearchSettings {
        &self.plan.cycle
    }

    /// The whole-cycle quantities of design `x` at `resolution` (cached).
    pub fn cycle_quantities(
        &self,
        x: [f64; 4],
        resolution: Resolution,
    ) -> Result<CycleQuantities, String> {
        let k = (key(x), resolution);
        if let Some(c) = self.cycle_cache.lock().expect("cache").get(&k) {
            return Ok(*c);
        }
        let clock = std::time::Instant::now();
        let design = self.cycle_design(x, resolution, &self.requirements.name);
        let analysis = crate::dynamics::cycle(&design, &self.file, &self.cycle_options(resolution))
            .map_err(|e| e.to_string())?;
        let flexible = &analysis.result.flexible;
        let q = CycleQuantities {
            max_deformation_m: flexible.max_deformation_m,
            peak_drive_torque_nm: flexible.motion.peak_drive_torque_nm,
            angular_velocity_std_deg_s: flexible.motion.output_angular_velocity_std_deg_s,
            seconds: clock.elapsed().as_secs_f64(),
        };
        if ![
            q.max_deformation_m,
            q.peak_drive_torque_nm,
            q.angular_velocity_std_deg_s,
        ]
        .iter()
        .all(|v| v.is_finite())
        {
            return Err("the cycle analysis gave a non-finite quantity".into());
        }
        self.cycle_cache.lock().expect("cache").insert(k, q);
        Ok(q)
    }

    /// The resolved plan.
    pub fn plan(&self) -> &StructuralPlan {
        &self.plan
    }

    /// Degrees of freedom of the family's model.
    pub fn dofs(&self) -> usize {
        self.fast.dofs()
    }

    /// Crank angles evaluated: the template's, then (with a stroke term) the others of the
    /// turn.
    pub fn crank_angles_deg(&self) -> Vec<f64> {
        let start = self.requirements.template.crank_angle_deg;
        let stroke = self
            .plan
            .terms
            .iter()
            .any(|t| t.over == Over::Stroke && t.quantity.is_modal());
        let n = if stroke { self.plan.stroke_angles } else { 1 };
        (0..n)
            .map(|k| start + 360.0 * k as f64 / n as f64)
            .collect()
    }

    /// The tracked modes of design `x = [a/d, b/d, c/d, L]` over [`Self::crank_angles_deg`],
    /// converged as `resolution` asks.
    pub fn tracked_modes(
        &self,
        x: [f64; 4],
        resolution: Resolution,
    ) -> Result<TrackedModes, String> {
        let angles = self.crank_angles_deg();
        let mut frames: Vec<Vec<Vec<f64>>> = Vec::with_capacity(angles.len());
        let mut freqs: Vec<Vec<f64>> = Vec::with_capacity(angles.len());
        for (k, &angle) in angles.iter().enumerate() {
            let mut design = self.requirements.design_for(x, &self.requirements.name);
            if let Some(a) = design.actuator.as_mut() {
                a.crank_angle_deg = angle;
            }
            let expanded = design
                .expand_actuator(&self.file)
                .map_err(|e| e.to_string())?
                .ok_or("not an actuator")?;
            let frame = WingFrame::of_actuator(&design, &expanded);
            let start = self.angle_starts.get(k);
            let modes = match resolution {
                Resolution::Search => {
                    self.fast
                        .evaluate_search(&expanded.design, &self.file, start)
                }
                Resolution::Full => {
                    self.fast
                        .evaluate_to(&expanded.design, &self.file, start, FAST_TOLERANCE)
                }
            }
            .map_err(|e| match e {
                FastModalError::Topology(s) => format!("topology differs: {s}"),
                FastModalError::Failed(e) => e.to_string(),
            })?;
            let shapes: Vec<Vec<f64>> = (0..modes.frequencies_hz.len())
                .map(|i| frame.local_shape(&modes.full_shape(self.fast.reduction(), i)))
                .collect();
            frames.push(shapes);
            freqs.push(modes.frequencies_hz);
        }
        let n_modes = self.plan.modes;
        let mut order: Vec<Vec<usize>> = vec![(0..n_modes).collect()];
        let mut macs: Vec<Vec<f64>> = vec![vec![1.0; n_modes]];
        for k in 1..angles.len() {
            let prev: Vec<Vec<f64>> = order[k - 1]
                .iter()
                .map(|&i| frames[k - 1][i].clone())
                .collect();
            let mac = mac_matrix(&prev, &frames[k]);
            let (next, next_mac) = greedy_match(&mac);
            order.push(next);
            macs.push(next_mac);
        }
        let tracks = 0..n_modes;
        Ok(TrackedModes {
            crank_angles_deg: angles.clone(),
            frequency_hz: tracks
                .clone()
                .map(|t| (0..angles.len()).map(|k| freqs[k][order[k][t]]).collect())
                .collect(),
            mac: tracks
                .clone()
                .map(|t| (0..angles.len()).map(|k| macs[k][t]).collect())
                .collect(),
            mode: tracks
                .map(|t| (0..angles.len()).map(|k| order[k][t] + 1).collect())
                .collect(),
        })
    }

    /// The value of every term of the plan for design `x` whose closed-form bending stress
    /// bound is `bending_stress` (Pa), modal and cycle quantities at `resolution`. `Err` when the model
    /// cannot be analysed.
    pub fn values(
        &self,
        x: [f64; 4],
        bending_stress: f64,
        resolution: Resolution,
    ) -> Result<Vec<f64>, String> {
        self.values_of(
            x,
            bending_stress,
            resolution,
            &vec![true; self.plan.terms.len()],
        )
    }

    /// As [`Self::values`] for the terms with `needed[i]` only (NaN for the others): no modal
    /// or cycle analysis runs unless a needed term asks for it.
    pub fn values_of(
        &self,
        x: [f64; 4],
        bending_stress: f64,
        resolution: Resolution,
        needed: &[bool],
    ) -> Result<Vec<f64>, String> {
        let terms = &self.plan.terms;
        let wants =
            |f: fn(Quantity) -> bool| terms.iter().zip(needed).any(|(t, &n)| n && f(t.quantity));
        let tracked = if wants(Quantity::is_modal) {
            Some(self.cached_tracked_modes(x, resolution)?)
        } else {
            None
        };
        let cycle = if wants(Quantity::is_cycle) {
            Some(self.cycle_quantities(x, resolution)?)
        } else {
            None
        };
        let f_flap = self.requirements.flapping_frequency_hz;
        let values = terms
            .iter()
            .zip(needed)
            .map(|(t, &n)| match t.quantity {
                _ if !n => f64::NAN,
                Quantity::MaxStress => bending_stress,
                q if q.is_cycle() => cycle.as_ref().expect("cycle terms have a cycle").value(q),
                _ => term_value(
                    t,
                    tracked.as_ref().expect("modal terms have modes"),
                    f_flap,
                    self.rayleigh,
                ),
            })
            .collect();
        Ok(values)
    }

    fn cached_tracked_modes(
        &self,
        x: [f64; 4],
        resolution: Resolution,
    ) -> Result<Arc<TrackedModes>, String> {
        let cache_key = (key(x), resolution);
        if let Some(t) = self.modal_cache.lock().expect("cache").get(&cache_key) {
            return Ok(t.clone());
        }
        let t = Arc::new(self.tracked_modes(x, resolution)?);
        self.modal_cache
            .lock()
            .expect("cache")
            .insert(cache_key, t.clone());
        Ok(t)
    }
}

/// Greedy one-to-one matching on a MAC matrix (largest first, ties by index): for each row
/// (track) its column (mode) and MAC.
pub fn greedy_match(mac: &[Vec<f64>]) -> (Vec<usize>, Vec<f64>) {
    let n = mac.len();
    let mut cand: Vec<(usize, usize, f64)> = mac
        .iter()
        .enumerate()
        .flat_map(|(t, row)| row.iter().enumerate().map(move |(j, &v)| (t, j, v)))
        .collect();
    cand.sort_by(|x, y| y.2.total_cmp(&x.2).then(x.0.cmp(&y.0)).then(x.1.cmp(&y.1)));
    let cols = mac.first().map_or(0, |r| r.len());
    let (mut used_t, mut used_j) = (vec![false; n], vec![false; cols]);
    let (mut next, mut next_mac) = (vec![0; n], vec![0.0; n]);
    for (t, j, v) in cand {
        if !used_t[t] && !used_j[j] {
            used_t[t] = true;
            used_j[j] = true;
            next[t] = j;
            next_mac[t] = v;
        }
    }
    (next, next_mac)
}

fn worst(values: impl Iterator<Item = f64>, min: bool) -> f64 {
    if min {
        values.fold(f64::INFINITY, f64::min)
    } else {
        values.fold(f64::NEG_INFINITY, f64::max)
    }
}

/// The value of a modal term on tracked modes (the first angle is the template's).
fn term_value(
    t: &Term,
    modes: &TrackedModes,
    f_flap: f64,
    rayleigh: Option<RayleighCoefficients>,
) -> f64 {
    let samples = match t.over {
        Over::Design => 1,
        Over::Stroke => modes.crank_angles_deg.len(),
    };
    match t.quantity {
        Quantity::FrequencyHz => {
            let track = &modes.frequency_hz[t.mode.expect("validated") - 1];
            worst(track[..samples].iter().copied(), t.worst_is_min)
        }
        Quantity::DampingRatio => {
            let track = &modes.frequency_hz[t.mode.expect("validated") - 1];
            worst(
                track[..samples].iter().map(|&f| {
                    let omega = 2.0 * std::f64::consts::PI * f;
                    match rayleigh {
                        Some(r) if omega > 0.0 => r.damping_ratio(omega),
                        _ => 0.0,
                    }
                }),
                t.worst_is_min,
            )
        }
        Quantity::ResonanceMargin => {
            let harmonics = t.harmonics.expect("validated");
            let tracks: Vec<usize> = match t.mode {
                Some(m) => vec![m - 1],
                None => (0..RESONANCE_MODES).collect(),
            };
            let mut margin = f64::INFINITY;
            for &k in &tracks {
                let f = &modes.frequency_hz[k][..samples];
                for &v in f {
                    margin = margin.min(nearest_harmonic(v, f_flap, harmonics).1);
                }
                // A track passing through n·f_flap between two angles (and back from the last
                // angle to the first: the stroke is periodic) has margin 0.
                if samples > 1 {
                    for i in 0..samples {
                        let (a, b) = (f[i], f[(i + 1) % samples]);
                        let (lo, hi) = (a.min(b), a.max(b));
                        if lo <= 0.0 {
                            continue;
                        }
                        let first = (lo / f_flap).ceil().max(1.0) as usize;
                        let last = ((hi / f_flap).floor() as usize).min(harmonics);
                        if first <= last {
                            margin = 0.0;
                        }
                    }
                }
            }
            margin
        }
        _ => unreachable!("non-modal terms are evaluated by the caller"),
    }
}
