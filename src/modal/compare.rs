//! Mode-by-mode comparison of two designs, the way the source study sets its optimized design
//! against a geometry-only baseline.
//!
//! Modes are paired by the modal assurance criterion, not by index: two designs meshed with the
//! same divisions have corresponding nodes, so their shapes compare directly and a mode that
//! moved past another in frequency still finds its partner. The pairing is greedy on the MAC
//! matrix (largest MAC first, each mode used once), a standard choice in test–analysis
//! correlation (Allemang 2003). Where the meshes do not correspond the MAC is meaningless, so the
//! modes are paired by order and the report says so. Changes are in percent relative to A.

use serde::Serialize;

use super::mac::mac_matrix;
use super::{ModalAnalysis, Mode, ModeKind};

/// How modes were paired.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Pairing {
    Mac,
    Order,
}

/// One pair of corresponding modes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModePair {
    pub mode_a: usize,
    pub mode_b: usize,
    /// MAC of the pair (`null` when paired by order on non-corresponding meshes).
    pub mac: Option<f64>,
    pub frequency_hz: [f64; 2],
    /// `null` when A's frequency is zero (rigid modes).
    pub frequency_change_pct: Option<f64>,
    pub damping_ratio: [Option<f64>; 2],
    pub damping_ratio_change_pct: Option<f64>,
    pub kind: [ModeKind; 2],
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
    pub pairing: Pairing,
    /// Whether the two meshes have corresponding nodes and elements.
    pub meshes_correspond: bool,
    pub pairs: Vec<ModePair>,
    /// MAC of every mode of A (rows) against every mode of B (columns); empty when the meshes
    /// do not correspond.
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
}

/// Compares design B with design A.
pub fn compare(a: &ModalAnalysis, b: &ModalAnalysis) -> Comparison {
    let mut warnings = Vec::new();
    let correspond = meshes_correspond(a, b);
    let (pairing, mac, index_pairs) = if correspond {
        let mac = mac_matrix(&a.shapes, &b.shapes);
        let mut candidates: Vec<(usize, usize, f64)> = mac
            .iter()
            .enumerate()
            .flat_map(|(i, row)| row.iter().enumerate().map(move |(j, &v)| (i, j, v)))
            .collect();
        // Largest MAC first; ties by index so the result is deterministic.
        candidates.sort_by(|x, y| y.2.total_cmp(&x.2).then(x.0.cmp(&y.0)).then(x.1.cmp(&y.1)));
        let mut used_a = vec![false; a.shapes.len()];
        let mut used_b = vec![false; b.shapes.len()];
        let mut pairs = Vec::new();
        for (i, j, _) in candidates {
            if !used_a[i] && !used_b[j] {
                used_a[i] = true;
                used_b[j] = true;
                pairs.push((i, j));
            }
        }
        pairs.sort_unstable();
        (Pairing::Mac, mac, pairs)
    } else {
        warnings.push(
            "the two meshes do not correspond (different divisions or topology): modes are paired by order, and MAC is not available".to_string(),
        );
        let n = a.shapes.len().min(b.shapes.len());
        (Pairing::Order, Vec::new(), (0..n).map(|i| (i, i)).collect())
    };
    let pairs: Vec<ModePair> = index_pairs
        .iter()
        .map(|&(i, j)| {
            let (ma, mb) = (&a.result.modes[i], &b.result.modes[j]);
            let dz = match (ma.damping_ratio, mb.damping_ratio) {
                (Some(x), Some(y)) => change_pct(x, y),
                _ => None,
            };
            ModePair {
                mode_a: ma.mode,
                mode_b: mb.mode,
                mac: (pairing == Pairing::Mac).then(|| mac[i][j]),
                frequency_hz: [ma.frequency_hz, mb.frequency_hz],
                frequency_change_pct: change_pct(ma.frequency_hz, mb.frequency_hz),
                damping_ratio: [ma.damping_ratio, mb.damping_ratio],
                damping_ratio_change_pct: dz,
                kind: [ma.kind, mb.kind],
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
    for &(i, j) in &index_pairs {
        let (ka, kb) = (a.result.modes[i].kind, b.result.modes[j].kind);
        if ka != kb {
            warnings.push(format!(
                "mode {} of A ({}) is paired with mode {} of B ({})",
                i + 1,
                ka.name(),
                j + 1,
                kb.name()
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
        meshes_correspond: correspond,
        pairs,
        mac_matrix: mac,
        mechanism,
        warnings,
    }
}
