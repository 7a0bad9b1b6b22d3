//! The compromise pick of a two-objective front: its knee (Das 1999, "On characterizing the
//! 'knee' of the Pareto curve based on normal-boundary intersection", Struct. Optim. 18).

// ---------------------------------------------------------------------------------------------
// Knee
// ---------------------------------------------------------------------------------------------

/// The knee of a two-objective front (Das 1999): each objective is normalised to [0, 1] by its
/// range over `points`; the extremes are the point with the smallest f1 (ties: smaller f2) and
/// the one with the smallest f2 (ties: smaller f1); the knee is the point with the largest
/// signed distance from the straight line through them, positive on the side of the ideal point
/// (0, 0). Ties go to the earlier point. A point of a non-convex stretch lies behind the line
/// (negative distance), so a front without a convex bulge yields an extreme (distance 0).
/// `None` for an empty set or one with a non-finite coordinate.
pub fn knee_index(points: &[[f64; 2]]) -> Option<usize> {
    if points.is_empty() || points.iter().flatten().any(|v| !v.is_finite()) {
        return None;
    }
    let range = |k: usize| {
        let lo = points.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min);
        let hi = points
            .iter()
            .map(|p| p[k])
            .fold(f64::NEG_INFINITY, f64::max);
        (lo, hi - lo)
    };
    let ((lo1, w1), (lo2, w2)) = (range(0), range(1));
    let norm = |p: &[f64; 2]| {
        [
            if w1 > 0.0 { (p[0] - lo1) / w1 } else { 0.0 },
            if w2 > 0.0 { (p[1] - lo2) / w2 } else { 0.0 },
        ]
    };
    let q: Vec<[f64; 2]> = points.iter().map(norm).collect();
    let extreme = |k: usize| {
        (0..q.len())
            .min_by(|&i, &j| {
                q[i][k]
                    .total_cmp(&q[j][k])
                    .then(q[i][1 - k].total_cmp(&q[j][1 - k]))
                    .then(i.cmp(&j))
            })
            .unwrap_or(0)
    };
    let (ea, eb) = (q[extreme(0)], q[extreme(1)]);
    let (dx, dy) = (eb[0] - ea[0], eb[1] - ea[1]);
    let length = dx.hypot(dy);
    if length == 0.0 {
        return Some(0);
    }
    // Signed distance of p from the line A→B; the cross product's sign is fixed so that the
    // ideal point (0, 0) lies on the positive side.
    let cross = |p: [f64; 2]| (dx * (p[1] - ea[1]) - dy * (p[0] - ea[0])) / length;
    let sign = if cross([0.0, 0.0]) >= 0.0 { 1.0 } else { -1.0 };
    let mut best = 0;
    let mut best_distance = f64::NEG_INFINITY;
    for (i, p) in q.iter().enumerate() {
        let distance = sign * cross(*p);
        if distance > best_distance {
            best = i;
            best_distance = distance;
        }
    }
    Some(best)
}

/// The compromise of a front of three or more objectives (compromise programming, Zeleny
/// 1973, *Compromise programming*, with the Euclidean norm): each objective normalised to
/// [0, 1] by its range over `points` (an objective constant over the front contributes 0), the
/// point nearest the ideal point (0, …, 0). Ties go to the earlier point. `None` for an empty
/// set or one with a non-finite coordinate.
pub fn compromise_programming_index(points: &[Vec<f64>]) -> Option<usize> {
    let m = points.first()?.len();
    if points.iter().flatten().any(|v| !v.is_finite()) {
        return None;
    }
    let lo: Vec<f64> = (0..m)
        .map(|k| points.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min))
        .collect();
    let hi: Vec<f64> = (0..m)
        .map(|k| {
            points
                .iter()
                .map(|p| p[k])
                .fold(f64::NEG_INFINITY, f64::max)
        })
        .collect();
    let distance = |p: &Vec<f64>| -> f64 {
        (0..m)
            .map(|k| {
                let w = hi[k] - lo[k];
                let v = if w > 0.0 { (p[k] - lo[k]) / w } else { 0.0 };
                v * v
            })
            .sum()
    };
    let mut best = 0;
    let mut best_d = f64::INFINITY;
    for (i, p) in points.iter().enumerate() {
        let d = distance(p);
        if d < best_d {
            best = i;
            best_d = d;
        }
    }
    Some(best)
}
