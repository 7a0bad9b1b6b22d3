//! Mode-by-mode comparison of two designs, the way the source study sets its optimized design
//! against a geometry-only baseline.
//!
//! Shapes are compared in the wing's frame ([`super::wing_frame`]) when both designs are
//! actuators — the two wings sit at different rocker angles at the analysed crank angle, and
//! global translations would compare rotated shapes — and in global coordinates otherwise.
//! Modes are paired by a score matrix, greedily (largest score first, each mode used once,
//! ties to the nearest mode number), a standard choice in test–analysis correlation
//! (Allemang 2003). The score, and the [`Pairing`] reported, depends on what the two models
//! share:
//! - `"mac"`: the meshes correspond node for node — the MAC of the full shapes;
//! - `"wing_grid"`: different meshes, two actuator wings — the MAC of the shapes sampled on a
//!   common normalised wing grid, times the strain-energy signature similarity, so a rigid
//!   swing of the wing and its first bending (alike on the wing) are told apart by where their
//!   energy sits;
//! - `"strain_energy"`: different meshes, no common wing — the strain-energy signature alone,
//!   S = Σₚ min(eₐ,ₚ, e_b,ₚ) over the parts p (1 for identical shares, 0 for disjoint ones);
//! - `"order"`: none of these is informative (different meshes of a single-part model).
//!
//! When either design has complex modes (non-proportional damping), shapes are compared by the
//! complex MAC `|ψₐᴴψ_b|² / ((ψₐᴴψₐ)(ψ_bᴴψ_b))` ([`super::mac::complex_mac`]) of the complex
//! shapes (a real mode enters with a zero imaginary part), rotated into the wing frame or sampled
//! on the wing grid part by part (both linear), and `complex_mac` says so.
//!
//! Changes are in percent relative to A; the damping ratio's change is given both relative
//! (`damping_ratio_change_pct`, (ζ_B − ζ_A)/ζ_A) and in percentage points of critical damping
//! (`damping_ratio_change_pp`, 100(ζ_B − ζ_A)), beside each mode's strain energy share by part
//! and kinetic energy shares by part — where a mode stores its energy is what its damping
//! depends on (a loss factor η on a part
//! holding the share eₚ contributes about ηeₚ/2 to ζ).

use std::collections::BTreeMap;

use serde::Serialize;

use super::mac::{complex_mac_matrix, mac_matrix};
use super::wing_frame::{sample_located, WingFrame};
use super::{ModalAnalysis, Mode, ModeKind};

/// How modes were paired.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Pairing {
    /// MAC of the full shapes on corresponding meshes.
    Mac,
    /// MAC on the common wing grid times the strain-energy signature similarity.
    WingGrid,
    /// Strain-energy signature similarity alone.
    StrainEnergy,
    /// Mode order.
    Order,
}

impl Pairing {
    /// One line saying how the modes were paired (compare.md and the terminal).
    pub fn description(self) -> String {
        match self {
            Pairing::Mac => "MAC of the full mode shapes (the meshes correspond node for node)".to_string(),
            Pairing::WingGrid => format!(
                "MAC of the wing shapes sampled on a common {} × {} normalised spanwise × chordwise wing grid, times the strain-energy-by-part similarity (the meshes do not correspond)",
                super::wing_frame::SPANWISE_STATIONS,
                super::wing_frame::CHORDWISE_STATIONS
            ),
            Pairing::StrainEnergy => "strain-energy-by-part similarity (the meshes do not correspond and there is no common wing)".to_string(),
            Pairing::Order => "order (the meshes do not correspond and the models have one part, so neither shapes nor strain energies tell modes apart)".to_string(),
        }
    }
}

/// The coordinates the shapes were compared in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ShapeFrame {
    /// Each actuator's wing frame (root, spar, chord, normal): independent of the rocker angle.
    Wing,
    /// Global coordinates.
    Global,
}

/// One pair of corresponding modes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModePair {
    pub mode_a: usize,
    pub mode_b: usize,
    /// MAC of the pair: of the full shapes (`"mac"` pairing) or of the wing-grid samples
    /// (`"wing_grid"`); `null` otherwise.
    pub mac: Option<f64>,
    /// Strain-energy signature similarity Σₚ min(eₐ,ₚ, e_b,ₚ) (1 for two rigid modes, 0 for a
    /// rigid mode against a straining one).
    pub energy_similarity: f64,
    pub frequency_hz: [f64; 2],
    /// `null` when A's frequency is zero (rigid modes).
    pub frequency_change_pct: Option<f64>,
    pub damping_ratio: [Option<f64>; 2],
    pub damping_ratio_change_pct: Option<f64>,
    /// 100 (ζ_B − ζ_A): the change in percentage points of critical damping.
    pub damping_ratio_change_pp: Option<f64>,
    pub kind: [ModeKind; 2],
    /// Each mode's strain energy share by part (A, B), which explains its damping change.
    pub strain_energy_fraction: [BTreeMap<String, f64>; 2],
    /// Each mode's kinetic energy share by part (A, B): what mass-proportional and component
    /// modal damping follow.
    pub kinetic_energy_fraction: [BTreeMap<String, f64>; 2],
    /// The part holding the largest share of each mode's strain energy (`null` for rigid
    /// modes): tells which pair is the flapping (mechanism-driven) mode and which are the wing's.
    pub dominant_part: [Option<PartShare>; 2],
}

/// A part and its share of a mode's strain energy.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PartShare {
    pub part: String,
    pub share: f64,
}

fn dominant(mode: &Mode) -> Option<PartShare> {
    mode.dominant_part().map(|(part, share)| PartShare {
        part: part.to_string(),
        share,
    })
}

/// One mechanism metric of both designs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MetricPair {
    pub a: f64,
    pub b: f64,
    pub change_pct: Option<f64>,
}

impl MetricPair {
    fn new(a: f64, b: f64) -> Self {
        Self {
            a,
            b,
            change_pct: change_pct(a, b),
        }
    }
}

/// Mechanism metrics side by side.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MechanismComparison {
    pub transmission_angle_min_deg: MetricPair,
    pub transmission_angle_max_deg: MetricPair,
    /// μ_max − μ_min.
    pub transmission_angle_range_deg: MetricPair,
    pub potential_energy_min: MetricPair,
    pub potential_energy_max: MetricPair,
    pub potential_energy_mean: MetricPair,
    pub rocker_angular_velocity_std_deg_s: MetricPair,
    pub rocker_swing_deg: MetricPair,
    pub time_ratio: MetricPair,
    pub prbm_stiffness: MetricPair,
}

/// The `compare --json` contract.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    pub a: String,
    pub b: String,
    /// How the modes were paired (see the module documentation).
    pub pairing: Pairing,
    /// The same in words, as compare.md states it.
    pub pairing_method: String,
    /// The coordinates the shapes were compared in.
    pub shape_frame: ShapeFrame,
    /// Whether the two meshes have corresponding nodes and elements.
    pub meshes_correspond: bool,
    /// Whether the MAC is the complex MAC of complex shapes (either design has complex modes).
    pub complex_mac: bool,
    pub pairs: Vec<ModePair>,
    /// MAC of every mode of A (rows) against every mode of B (columns): of the full shapes
    /// (`"mac"`) or of the wing-grid samples (`"wing_grid"`); empty otherwise.
    pub mac_matrix: Vec<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mechanism: Option<MechanismComparison>,
    pub warnings: Vec<String>,
}

fn change_pct(a: f64, b: f64) -> Option<f64> {
    (a != 0.0 && a.is_finite() && b.is_finite()).then(|| (b - a) / a * 100.0)
}

/// Whether two meshes have the same nodes in the same order and the same elements.
fn meshes_correspond(a: &ModalAnalysis, b: &ModalAnalysis) -> bool {
    a.mesh.nodes.len() == b.mesh.nodes.len()
        && a.mesh.beams.len() == b.mesh.beams.len()
        && a.mesh.shells.len() == b.mesh.shells.len()
        && a.mesh
            .beams
            .iter()
            .zip(&b.mesh.beams)
            .all(|(x, y)| x.nodes == y.nodes)
        && a.mesh
            .shells
            .iter()
            .zip(&b.mesh.shells)
            .all(|(x, y)| x.nodes == y.nodes)
        && a.mesh.triangles == b.mesh.triangles
}

/// Strain-energy signature similarity of two modes: Σₚ min(eₐ,ₚ, e_b,ₚ) over the parts
/// (histogram intersection of the energy shares); 1 for two rigid modes (no strain energy
/// either), 0 for a rigid mode against a straining one.
pub fn energy_similarity(a: &Mode, b: &Mode) -> f64 {
    let (ea, eb) = (&a.strain_energy_fraction, &b.strain_energy_fraction);
    match (ea.is_empty(), eb.is_empty()) {
        (true, true) => 1.0,
        (true, false) | (false, true) => 0.0,
        _ => ea
            .iter()
            .filter_map(|(part, &x)| eb.get(part).map(|&y| x.min(y)))
            .sum::<f64>()
            .clamp(0.0, 1.0),
    }
}

/// Greedy pairing on a score matrix: largest score first, each row and column used once; ties
/// go to the pair of nearest mode indices, then the lower index, so the result is
/// deterministic. Returns index pairs in ascending order of A's index.
pub fn greedy_pairs(score: &[Vec<f64>]) -> Vec<(usize, usize)> {
    let rows = score.len();
    let cols = score.first().map_or(0, |r| r.len());
    let mut candidates: Vec<(usize, usize, f64)> = score
        .iter()
        .enumerate()
        .flat_map(|(i, row)| row.iter().enumerate().map(move |(j, &v)| (i, j, v)))
        .collect();
    candidates.sort_by(|x, y| {
        y.2.total_cmp(&x.2)
            .then(x.0.abs_diff(x.1).cmp(&y.0.abs_diff(y.1)))
            .then(x.0.cmp(&y.0))
            .then(x.1.cmp(&y.1))
    });
    let mut used_a = vec![false; rows];
    let mut used_b = vec![false; cols];
    let mut pairs = Vec::new();
    for (i, j, _) in candidates {
        if !used_a[i] && !used_b[j] {
            used_a[i] = true;
            used_b[j] = true;
            pairs.push((i, j));
        }
    }
    pairs.sort_unstable();
    pairs
}

/// The shapes of an analysis in the frame they are compared in.
fn framed_shapes(x: &ModalAnalysis, frame: ShapeFrame) -> Vec<Vec<f64>> {
    match (frame, &x.wing_frame) {
        (ShapeFrame::Wing, Some(f)) => x.shapes.iter().map(|s| f.local_shape(s)).collect(),
        _ => x.shapes.clone(),
    }
}

/// The shapes of an analysis sampled on the common wing grid, or `None`.
fn wing_grid_samples(x: &ModalAnalysis, frame: &WingFrame) -> Option<Vec<Vec<f64>>> {
    let located = frame.locate_stations(&x.mesh)?;
    Some(
        x.shapes
            .iter()
            .map(|s| sample_located(frame, &located, s))
            .collect(),
    )
}

/// Each mode's complex shape as (real, imaginary) parts on all nodal DOFs: the complex shape of
/// a complex mode, the real shape with a zero imaginary part otherwise.
fn complex_parts(x: &ModalAnalysis) -> Vec<(Vec<f64>, Vec<f64>)> {
    x.shapes
        .iter()
        .enumerate()
        .map(
            |(i, s)| match x.complex_shapes.get(i).and_then(Option::as_ref) {
                Some(c) => (c.re.clone(), c.im.clone()),
                None => (s.clone(), vec![0.0; s.len()]),
            },
        )
        .collect()
}

/// [`complex_parts`] in the frame the shapes are compared in.
fn framed_complex(x: &ModalAnalysis, frame: ShapeFrame) -> Vec<(Vec<f64>, Vec<f64>)> {
    let parts = complex_parts(x);
    match (frame, &x.wing_frame) {
        (ShapeFrame::Wing, Some(f)) => parts
            .into_iter()
            .map(|(r, i)| (f.local_shape(&r), f.local_shape(&i)))
            .collect(),
        _ => parts,
    }
}

/// [`complex_parts`] sampled on the common wing grid, or `None`.
fn wing_grid_complex(x: &ModalAnalysis, frame: &WingFrame) -> Option<Vec<(Vec<f64>, Vec<f64>)>> {
    let located = frame.locate_stations(&x.mesh)?;
    Some(
        complex_parts(x)
            .into_iter()
            .map(|(r, i)| {
                (
                    sample_located(frame, &located, &r),
                    sample_located(frame, &located, &i),
                )
            })
            .collect(),
    )
}

/// Compares design B with design A.
pub fn compare(a: &ModalAnalysis, b: &ModalAnalysis) -> Comparison {
    let mut warnings = Vec::new();
    let correspond = meshes_correspond(a, b);
    let shape_frame = match (&a.wing_frame, &b.wing_frame) {
        (Some(_), Some(_)) => ShapeFrame::Wing,
        _ => ShapeFrame::Global,
    };
    let energy: Vec<Vec<f64>> = a
        .result
        .modes
        .iter()
        .map(|x| {
            b.result
                .modes
                .iter()
                .map(|y| energy_similarity(x, y))
                .collect()
        })
        .collect();
    let complex = a
        .complex_shapes
        .iter()
        .chain(&b.complex_shapes)
        .any(Option::is_some);
    let grids = match (&a.wing_frame, &b.wing_frame) {
        (Some(fa), Some(fb)) if !correspond && complex => wing_grid_complex(a, fa)
            .zip(wing_grid_complex(b, fb))
            .map(|(x, y)| complex_mac_matrix(&x, &y)),
        (Some(fa), Some(fb)) if !correspond => wing_grid_samples(a, fa)
            .zip(wing_grid_samples(b, fb))
            .map(|(x, y)| mac_matrix(&x, &y)),
        _ => None,
    };
    // The models' parts, for whether the energy signature can tell modes apart.
    let parts: std::collections::BTreeSet<&str> = a
        .result
        .modes
        .iter()
        .chain(&b.result.modes)
        .flat_map(|m| m.strain_energy_fraction.keys().map(String::as_str))
        .collect();
    let (pairing, mac, score) = if correspond {
        let mac = if complex {
            complex_mac_matrix(
                &framed_complex(a, shape_frame),
                &framed_complex(b, shape_frame),
            )
        } else {
            mac_matrix(
                &framed_shapes(a, shape_frame),
                &framed_shapes(b, shape_frame),
            )
        };
        (Pairing::Mac, mac.clone(), mac)
    } else if let Some(mac) = grids {
        let score = mac
            .iter()
            .zip(&energy)
            .map(|(m, e)| m.iter().zip(e).map(|(x, y)| x * y).collect())
            .collect();
        (Pairing::WingGrid, mac, score)
    } else if parts.len() >= 2 {
        warnings.push(
            "the two meshes do not correspond and the designs share no wing grid: modes are paired by their strain-energy-by-part signature, and MAC is not available".to_string(),
        );
        (Pairing::StrainEnergy, Vec::new(), energy.clone())
    } else {
        warnings.push(
            "the two meshes do not correspond (different divisions or topology) and the models have one part: modes are paired by order, and MAC is not available".to_string(),
        );
        let n = a.shapes.len();
        let m = b.shapes.len();
        let order = (0..n)
            .map(|i| (0..m).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
            .collect();
        (Pairing::Order, Vec::new(), order)
    };
    let index_pairs = match pairing {
        Pairing::Order => (0..a.shapes.len().min(b.shapes.len()))
            .map(|i| (i, i))
            .collect(),
        _ => greedy_pairs(&score),
    };
    let has_mac = matches!(pairing, Pairing::Mac | Pairing::WingGrid);
    let pairs: Vec<ModePair> = index_pairs
        .iter()
        .map(|&(i, j)| {
            let (ma, mb) = (&a.result.modes[i], &b.result.modes[j]);
            let (dz, dz_pp) = match (ma.damping_ratio, mb.damping_ratio) {
                (Some(x), Some(y)) => (change_pct(x, y), Some(100.0 * (y - x))),
                _ => (None, None),
            };
            ModePair {
                mode_a: ma.mode,
                mode_b: mb.mode,
                mac: has_mac.then(|| mac[i][j]),
                energy_similarity: energy[i][j],
                frequency_hz: [ma.frequency_hz, mb.frequency_hz],
                frequency_change_pct: change_pct(ma.frequency_hz, mb.frequency_hz),
                damping_ratio: [ma.damping_ratio, mb.damping_ratio],
                damping_ratio_change_pct: dz,
                damping_ratio_change_pp: dz_pp,
                kind: [ma.kind, mb.kind],
                strain_energy_fraction: [
                    ma.strain_energy_fraction.clone(),
                    mb.strain_energy_fraction.clone(),
                ],
                kinetic_energy_fraction: [
                    ma.kinetic_energy_fraction.clone(),
                    mb.kinetic_energy_fraction.clone(),
                ],
                dominant_part: [dominant(ma), dominant(mb)],
            }
        })
        .collect();
    for p in &pairs {
        if let Some(m) = p.mac {
            if m < 0.5 {
                warnings.push(format!(
                    "mode {} of A and mode {} of B are paired with a MAC of only {m:.2}: no mode of B resembles it closely",
                    p.mode_a, p.mode_b
                ));
            }
        }
    }
    for p in &pairs {
        if p.kind[0] != p.kind[1] {
            warnings.push(format!(
                "mode {} of A ({}) is paired with mode {} of B ({})",
                p.mode_a,
                p.kind[0].name(),
                p.mode_b,
                p.kind[1].name()
            ));
        }
    }
    let mechanism = match (&a.result.mechanism, &b.result.mechanism) {
        (Some(x), Some(y)) => Some(MechanismComparison {
            transmission_angle_min_deg: MetricPair::new(
                x.transmission_angle_min_deg,
                y.transmission_angle_min_deg,
            ),
            transmission_angle_max_deg: MetricPair::new(
                x.transmission_angle_max_deg,
                y.transmission_angle_max_deg,
            ),
            transmission_angle_range_deg: MetricPair::new(
                x.transmission_angle_max_deg - x.transmission_angle_min_deg,
                y.transmission_angle_max_deg - y.transmission_angle_min_deg,
            ),
            potential_energy_min: MetricPair::new(x.potential_energy_min, y.potential_energy_min),
            potential_energy_max: MetricPair::new(x.potential_energy_max, y.potential_energy_max),
            potential_energy_mean: MetricPair::new(
                x.potential_energy_mean,
                y.potential_energy_mean,
            ),
            rocker_angular_velocity_std_deg_s: MetricPair::new(
                x.rocker_angular_velocity_std_deg_s,
                y.rocker_angular_velocity_std_deg_s,
            ),
            rocker_swing_deg: MetricPair::new(x.rocker_swing_deg, y.rocker_swing_deg),
            time_ratio: MetricPair::new(x.time_ratio, y.time_ratio),
            prbm_stiffness: MetricPair::new(x.prbm_stiffness, y.prbm_stiffness),
        }),
        _ => None,
    };
    Comparison {
        a: a.result.name.clone(),
        b: b.result.name.clone(),
        pairing,
        pairing_method: pairing.description(),
        shape_frame,
        meshes_correspond: correspond,
        complex_mac: complex && matches!(pairing, Pairing::Mac | Pairing::WingGrid),
        pairs,
        mac_matrix: mac,
        mechanism,
        warnings,
    }
}
