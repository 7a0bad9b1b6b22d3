//! Design optimisation of the flapping actuator: NSGA-II over the crank-rocker proportions and
//! the compliant segment's length, trading the transmission angle against the energy stored in
//! the compliant rocker.
//!
//! Model: the closed-form mechanism of [`crate::mechanism`] — rigid four-bar (Norton, *Design of
//! Machinery*) with Howell's fixed–pinned PRBM segment at D (*Compliant Mechanisms*, 2001),
//! unstressed in the middle of the rocker swing (the [`MechanismReport`] default). Without a
//! `structural` section no finite elements enter the search and the structural template only
//! dresses the winners as design files; with one, every candidate's finite-element model is
//! evaluated in the loop ([`structural`], [`evaluate`]).
//!
//! Decision variables `x = [a/d, b/d, c/d, L]`: crank, coupler and rocker lengths over the ground
//! length `d` (fixed by the requirements) and the segment length `L` in m, each within the box of
//! [`DesignBounds`]. With [`Requirements::hold_nominal`] the search runs instead over
//! `x = [a/d, L]` on the one-parameter family of crank-rockers with exactly the nominal K and ψ
//! ([`crank_rocker_with_crank_length`]); b/d and c/d follow, and a design whose b/d or c/d
//! leaves its bounds (or whose crank ratio has no crank-rocker in the family) counts as a
//! failed evaluation. The result's designs always carry all four values.
//!
//! Objectives, both minimised:
//! 1. the worst transmission-angle deviation over the crank turn, `max_θ₂ |90° − μ(θ₂)|` in
//!    degrees. μ is monotone in θ₂ on each half turn with its extremes at θ₂ = 0 and π, so this
//!    is `max(90° − μ_min, μ_max − 90°)` = `90° − min(μ_min, 180° − μ_max)`: the complement of
//!    the "transmission quality" that [`crate::mechanism::synthesize_crank_rocker`] maximises.
//!    This is the study's "maximum transmission angle" objective read as a deviation: its two
//!    designs have μ in 79°–112° and 64°–94°, and the angles it reports (78.76° vs 63.64°) are
//!    their minimum μ; the deviation ranks them the same way and also penalises μ_max > 90°;
//! 2. the compliant rocker's peak PRBM potential energy over the cycle, `V_max = ½ k Θ_max²` in J,
//!    `k = γ K_Θ E I / L`. With the segment unstressed mid-swing, `Θ_max = ψ/2` (reached at both
//!    dead centres), so `V_max = γ K_Θ E I ψ² / (8 L)`: a longer segment stores less energy, but
//!    its pseudo-rigid link γL must fit in the rocker (γL ≤ c), which pulls the four-bar away
//!    from its best transmission angle — the conflict the front resolves.
//!
//! Constraints `g ≤ 0`, each with a scale for the total violation (Deb 2000: divide by the
//! constraint's own constant), in the order of [`CONSTRAINT_NAMES`]:
//! `|K − K_req| − tol_K` (scale tol_K); `|ψ − ψ_req| − tol_ψ` (deg, scale tol_ψ);
//! `μ_lo − μ_min` (deg, scale μ_lo); `μ_max − μ_hi` (deg, scale μ_hi), the band 45°–135° by
//! default; the Grashof inequality `(s + l − p − q)/d` and the crank being the shortest link
//! `(a − min(b, c, d))/d` (together: a Grashof crank-rocker); the PRBM validity range
//! `Θ_max − 64°` (deg, scale 64°); the bending stress bound of [`PrbmSegment::bending_stress`]
//! `σ − σ_allow` (Pa, scale σ_allow); and the segment fitting in the rocker `γL − c` (m,
//! scale d). The last keeps the geometry the PRBM describes: the segment's free end is pinned to
//! the rocker γL from D (at C when γL = c, [`crate::design::actuator`]); a longer segment's end
//! would lie beyond C, off the rocker. A linkage that is not a crank-rocker has no time ratio, swing or dead centres: its
//! two Grashof constraints are still evaluated exactly, every other constraint is set to
//! [`UNDEFINED_KINEMATICS_VIOLATION`] times its scale and both objectives to `f64::MAX`, so such
//! designs rank behind every crank-rocker and among themselves by their Grashof margins. A
//! design the model cannot evaluate at all gets [`Evaluation::failed`].
//!
//! Results: the Pareto front of a two-objective NSGA-II run (Deb et al. 2002) and two picks.
//! - The **baseline** is the study's "geometry only" control group: the optimum of objective 1
//!   alone, taken as the best feasible design (smallest f1, then smallest f2) among three
//!   sources: (i) a second, single-objective NSGA-II pass with the same settings and
//!   constraints; (ii) the closed-form synthesis of best transmission quality
//!   ([`synthesize_crank_rocker`], which minimises objective 1 exactly for a given K and ψ) on a
//!   5 × 5 grid of the tolerance box of K and ψ — NSGA-II alone stops about 0.2° short of this
//!   optimum in 100 generations; (iii) the front's own f1-extreme. The
//!   candidates of (i) and (ii) get the longest segment that fits (`min(L_max, c/γ)`, less 1e-9
//!   relative), which leaves objective 1 unchanged and lowers objective 2, so the baseline is
//!   the lexicographic (f1, then f2) optimum. It is merged into the front, which is then
//!   filtered for dominance again: the baseline is always the front's first point.
//! - Every front design also gets the longest segment that fits (same rule): its kinematics and
//!   objective 1 do not depend on L, objective 2 and the stress fall with L, so a shorter one is
//!   dominated. The front's segments are therefore pinned at C (γL = c) wherever c/γ ≤ L_max,
//!   and no front design has its segment's pinned end a sliver short of the coupler joint.
//! - Each front design reports its distance from the nominal K and ψ (`time_ratio_offset`,
//!   `rocker_swing_offset_deg`): with tolerances the optimum sits on their lower edges, with
//!   `hold_nominal` both are zero to round-off.
//! - The **compromise** is the knee of the front (Das 1999, "On characterizing the 'knee' of the
//!   Pareto curve based on normal-boundary intersection", Struct. Optim. 18): with each objective
//!   normalised to [0, 1] over the front, the point farthest from the straight line through the
//!   two extreme points, on the side of the ideal point (see [`knee_index`]).
//!
//! Infeasible requirements: when no feasible design is found, [`infeasibility_report`] states,
//! for the transmission band, the PRBM validity range and the bending stress, the best value any
//! design of the box can reach (a direct search, see [`diagnosis`](self::infeasibility_report)),
//! and the error names the constraint, the variables and that value.
//!
//! Limitation: the tolerances on K and ψ make the feasible set a thin tube around the
//! one-parameter family of crank-rockers with that K and ψ, running diagonally in (a, b, c).
//! NSGA-II's per-variable operators (SBX, polynomial mutation) move along it slowly, so the front
//! after 100 generations is an approximation whose extent varies from seed to seed; widen the
//! tolerances or run more generations for a fuller front.

mod diagnosis;
pub mod evaluate;
mod front;
mod knee;
mod problem;
mod requirements;
mod run;
pub mod structural;
mod verify;

pub use diagnosis::{best_transmission_band, infeasibility_report, BandOptimum};
pub use front::{
    front_modal_csv, ActuatorOptimization, FrontDesign, FrontHypervolume, FrontModal,
    FrontModalSummary, SelectionRules,
};
pub use knee::{compromise_programming_index, knee_index};
pub use problem::{ActuatorProblem, CandidateMetrics, ObjectiveSet};
pub use requirements::{
    ActuatorTemplate, DesignBounds, Requirements, SearchSettings, SegmentTemplate,
};
pub use run::{optimize_actuator, progress_steps};
pub use verify::{FrontVerification, ModalTolerance, ResolutionError, FULL_RESOLUTION};

/// Names of the two objectives, in order (both minimised).
pub const OBJECTIVE_NAMES: [&str; 2] = ["transmission_deviation_deg", "peak_potential_energy_j"];

/// Names of the constraints `g ≤ 0`, in the order [`ActuatorProblem::evaluate`] returns them.
pub const CONSTRAINT_NAMES: [&str; 9] = [
    "time_ratio",
    "rocker_swing",
    "transmission_angle_min",
    "transmission_angle_max",
    "grashof",
    "crank_shortest",
    "prbm_validity",
    "bending_stress",
    "segment_within_rocker",
];

/// Names of the decision variables, in order.
pub const VARIABLE_NAMES: [&str; 4] = [
    "crank_ratio",
    "coupler_ratio",
    "rocker_ratio",
    "segment_length_m",
];

/// Normalised violation given to each constraint that needs the kinematics of a linkage that is
/// not a crank-rocker. A crank-rocker's normalised violations stay far below this in any
/// sensible box (K = 10 against 1.1 ± 0.02 gives 444), so every crank-rocker ranks ahead.
pub const UNDEFINED_KINEMATICS_VIOLATION: f64 = 1.0e4;

/// Relative shortening of the baseline's segment below `c/γ`, so that `γL ≤ c` survives the
/// round-off of `c/γ·γ`.
pub(crate) const SEGMENT_FIT_MARGIN: f64 = 1.0e-9;

/// Number of elastic modes reported along the front with `--modal`.
pub const FRONT_MODES: usize = 3;
