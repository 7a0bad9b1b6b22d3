//! Quality indicators of an approximate Pareto front (all objectives minimised).
//!
//! - Hypervolume (Zitzler & Thiele 1998, "Multiobjective optimization using evolutionary
//!   algorithms — a comparative case study", PPSN V): the area dominated by the front and
//!   bounded by a reference point. Exact for two objectives by a sweep in `f1` (`O(n log n)`).
//!   For any number of objectives, exact by slicing objectives (Zitzler 2001; While, Hingston,
//!   Barone & Huband 2006, "A faster algorithm for calculating hypervolume", IEEE TEC 10:
//!   HSO): sort by the last objective, sum each slab's depth times the hypervolume of the
//!   points below it projected onto the other objectives, down to the two-objective sweep.
//!   Its cost grows like `n^(m−1)`: fine for the fronts of 3–5 objectives an actuator run
//!   gives (≤ a few hundred points).
//! - Inverted generational distance (Coello & Reyes Sierra 2004, MICAI; the form used by
//!   pymoo): the mean, over the points of a reference (true) front, of the Euclidean distance to
//!   the nearest point of the approximation. Lower is better; 0 iff every reference point is
//!   attained.

use super::OptimizeError;

/// Exact hypervolume of a two-objective point set with respect to `reference`: the area of
/// `{ y : ∃ p, p ≤ y ≤ reference }`. Points that do not strictly dominate the reference point
/// (including any with a NaN coordinate) contribute nothing and are ignored; dominated points
/// are allowed and add nothing.
pub fn hypervolume_2d(points: &[[f64; 2]], reference: [f64; 2]) -> f64 {
    let mut inside: Vec<[f64; 2]> = points
        .iter()
        .copied()
        .filter(|p| p[0] < reference[0] && p[1] < reference[1])
        .collect();
    inside.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    // Sweep in increasing f1: each point that lowers the best f2 seen so far adds the slab
    // between its f2 and that previous best, extending to the reference f1.
    let mut area = 0.0;
    let mut best_f2 = reference[1];
    for p in inside {
        if p[1] < best_f2 {
            area += (reference[0] - p[0]) * (best_f2 - p[1]);
            best_f2 = p[1];
        }
    }
    area
}

/// Exact hypervolume of an `m`-objective point set with respect to `reference` (HSO, module
/// docs): the volume of `{ y : ∃ p, p ≤ y ≤ reference }`. Points that do not strictly
/// dominate the reference point (or have a NaN coordinate) contribute nothing. Errors when a
/// point's dimension differs from the reference's, or the reference is empty or not finite.
pub fn hypervolume<P: AsRef<[f64]>>(points: &[P], reference: &[f64]) -> Result<f64, OptimizeError> {
    let m = reference.len();
    if m == 0 || reference.iter().any(|v| !v.is_finite()) {
        return Err(OptimizeError::IndicatorInput(format!(
            "hypervolume needs a finite reference point with at least one coordinate, found {reference:?}"
        )));
    }
    let mut inside = Vec::with_capacity(points.len());
    for (k, p) in points.iter().enumerate() {
        let p = p.as_ref();
        if p.len() != m {
            return Err(OptimizeError::IndicatorInput(format!(
                "point {k} has {} coordinates, the reference point {m}",
                p.len()
            )));
        }
        if p.iter().zip(reference).all(|(v, r)| v < r) {
            inside.push(p.to_vec());
        }
    }
    Ok(slice_volume(inside, reference))
}

/// HSO recursion on points that all strictly dominate `reference`.
fn slice_volume(mut points: Vec<Vec<f64>>, reference: &[f64]) -> f64 {
    let m = reference.len();
    if points.is_empty() {
        return 0.0;
    }
    match m {
        1 => reference[0] - points.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min),
        2 => {
            let pairs: Vec<[f64; 2]> = points.iter().map(|p| [p[0], p[1]]).collect();
            hypervolume_2d(&pairs, [reference[0], reference[1]])
        }
        _ => {
            points.sort_by(|a, b| a[m - 1].total_cmp(&b[m - 1]));
            let mut volume = 0.0;
            for i in 0..points.len() {
                let top = points.get(i + 1).map_or(reference[m - 1], |p| p[m - 1]);
                let depth = top - points[i][m - 1];
                if depth <= 0.0 {
                    continue;
                }
                // The points below this slab, projected; dominated ones add nothing.
                let projected: Vec<Vec<f64>> =
                    points[..=i].iter().map(|p| p[..m - 1].to_vec()).collect();
                let kept: Vec<Vec<f64>> = projected
                    .iter()
                    .filter(|p| {
                        !projected
                            .iter()
                            .any(|q| super::nsga2::pareto_dominates(q, p))
                    })
                    .cloned()
                    .collect();
                volume += depth * slice_volume(kept, &reference[..m - 1]);
            }
            volume
        }
    }
}

/// Inverted generational distance of `front` to `reference_front`:
/// `IGD = (1/|R|) Σ_{r∈R} min_{p∈front} ‖r − p‖₂`.
///
/// Errors if either set is empty, points differ in dimension, or an entry is not finite.
pub fn igd<A: AsRef<[f64]>, B: AsRef<[f64]>>(
    front: &[A],
    reference_front: &[B],
) -> Result<f64, OptimizeError> {
    if front.is_empty() || reference_front.is_empty() {
        return Err(OptimizeError::IndicatorInput(format!(
            "IGD needs non-empty sets, got {} front points and {} reference points",
            front.len(),
            reference_front.len()
        )));
    }
    let dimension = reference_front[0].as_ref().len();
    let check = |set: &str, p: &[f64], k: usize| {
        if p.len() != dimension {
            Err(OptimizeError::IndicatorInput(format!(
                "{set} point {k} has {} coordinates, expected {dimension}",
                p.len()
            )))
        } else if p.iter().any(|v| !v.is_finite()) {
            Err(OptimizeError::IndicatorInput(format!(
                "{set} point {k} has a non-finite coordinate"
            )))
        } else {
            Ok(())
        }
    };
    for (k, p) in front.iter().enumerate() {
        check("front", p.as_ref(), k)?;
    }
    for (k, r) in reference_front.iter().enumerate() {
        check("reference", r.as_ref(), k)?;
    }
    let total: f64 = reference_front
        .iter()
        .map(|r| {
            front
                .iter()
                .map(|p| {
                    r.as_ref()
                        .iter()
                        .zip(p.as_ref())
                        .map(|(a, b)| (a - b) * (a - b))
                        .sum::<f64>()
                        .sqrt()
                })
                .fold(f64::INFINITY, f64::min)
        })
        .sum();
    Ok(total / reference_front.len() as f64)
}
