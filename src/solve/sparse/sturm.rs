//! Sturm-sequence check of the sparse eigen solver (step 6 of [`super`]): fences in clear gaps
//! of the spectrum around the returned modes, inertia counts of `K − λ̂M = P L D Lᵀ Pᵀ` at them
//! (Sylvester's law of inertia; Bathe, *Finite Element Procedures*, 2nd ed., §11.4.3), and the
//! verdict: the count between the fences must equal the converged eigenvalues there.

use faer::sparse::SparseColMatRef;
use faer::Par;

use super::pencil::Pencil;
use super::ritz::select_modes;
use super::{Search, FENCE_GAP};
use crate::solve::SolveError;

/// Number of eigenvalues of `K φ = λ M φ` below `lambda` (rad²/s²): the count of negative and
/// zero pivots of `K − λM = L D Lᵀ` (Sylvester's law of inertia, the Sturm-sequence property;
/// Bathe, *Finite Element Procedures*, 2nd ed., §11.4.3). Massless DOFs (λ = ∞) are not
/// counted. Gives a mode found by a shifted search its place in the spectrum: its global mode
/// number is one more than the count just below it.
pub fn eigenvalues_below(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
    lambda: f64,
) -> Result<usize, SolveError> {
    if !lambda.is_finite() {
        return Err(SolveError::InvalidInput(format!(
            "the Sturm count needs a finite shift, got {lambda}"
        )));
    }
    let pencil = Pencil::new(k, m, Par::Seq)?;
    let inertia = pencil.inertia_at(lambda);
    Ok(inertia.negative + inertia.zero)
}

/// `b − a` is a gap a Sturm fence can sit in: relative [`FENCE_GAP`], and above the rounding
/// level `10³ ε ‖K‖_F/‖M‖_F` of eigenvalues near zero.
pub(super) fn clear_gap(a: f64, b: f64, scale: f64) -> bool {
    b - a > FENCE_GAP * a.abs().max(b.abs()) + 1e3 * f64::EPSILON * scale
}

/// Where the inertia is counted: `lower < returned modes < upper`.
pub(super) struct Fences {
    pub(super) upper: f64,
    pub(super) lower: f64,
    /// Eigenvalues below `lower` when already known (`K − σM` definite, `lower = σ`: none).
    pub(super) lower_count: Option<usize>,
    /// Both fences sit in a gap between two estimates (not past the last one).
    pub(super) in_gaps: bool,
}

/// Fences in the first clear gap above the highest, and below the lowest, selected eigenvalue
/// of the (ascending) estimates.
pub(super) fn place_fences(
    estimates: &[f64],
    search: &Search,
    sigma: f64,
    definite: bool,
) -> Fences {
    let sel = select_modes(estimates, search.modes, search.user_shift);
    let floor = 1e3 * f64::EPSILON * search.scale;
    let gap_ok = |a: f64, b: f64| clear_gap(a, b, search.scale);
    let (lo, hi) = match (sel.first(), sel.last()) {
        (Some(&lo), Some(&hi)) => (lo, hi),
        _ => (0, 0),
    };
    // The iteration converges the eigenvalues nearest σ, so (if the Sturm count confirms it)
    // none lies in [σ − r, σ + r] besides the estimates, r the farthest estimate's distance:
    // the window edges can serve as the outer neighbours.
    let reach = estimates
        .iter()
        .map(|e| (e - sigma).abs())
        .fold(0.0f64, f64::max);
    let (window_lo, window_hi) = (sigma - reach, sigma + reach);
    let top = estimates.last().copied().unwrap_or(0.0);
    let bottom = estimates.first().copied().unwrap_or(0.0);
    let upper_gap = (hi + 1..estimates.len())
        .find(|&j| gap_ok(estimates[j - 1], estimates[j]))
        .map(|j| 0.5 * (estimates[j - 1] + estimates[j]))
        .or_else(|| gap_ok(top, window_hi).then_some(0.5 * (top + window_hi)));
    let upper = upper_gap.unwrap_or(top + FENCE_GAP * top.abs() + floor);
    if definite && sigma < bottom {
        return Fences {
            upper,
            lower: sigma,
            lower_count: Some(0),
            in_gaps: upper_gap.is_some(),
        };
    }
    let lower_gap = (1..=lo)
        .rev()
        .find(|&j| gap_ok(estimates[j - 1], estimates[j]))
        .map(|j| 0.5 * (estimates[j - 1] + estimates[j]))
        .or_else(|| gap_ok(window_lo, bottom).then_some(0.5 * (window_lo + bottom)));
    let lower = lower_gap.unwrap_or(bottom - FENCE_GAP * bottom.abs() - floor);
    Fences {
        upper,
        lower,
        lower_count: None,
        in_gaps: upper_gap.is_some() && lower_gap.is_some(),
    }
}

/// Numbers of eigenvalues below the two fences (`None` never happens; kept for a failed
/// thread).
pub(super) fn sturm_counts(pencil: &Pencil<'_>, fences: &Fences) -> Option<(usize, usize)> {
    let below = |s: f64| {
        let inertia = pencil.inertia_at(s);
        inertia.negative + inertia.zero
    };
    let upper = below(fences.upper);
    let lower = fences.lower_count.unwrap_or_else(|| below(fences.lower));
    Some((lower, upper))
}

pub(super) enum SturmOutcome {
    Passed,
    /// The count exceeds the eigenvalues found by this many.
    Missing(usize),
    Failed,
}

pub(super) fn judge_sturm(
    lambda: &[f64],
    fences: &Fences,
    counts: Option<(usize, usize)>,
) -> SturmOutcome {
    let Some((lower, upper)) = counts else {
        return SturmOutcome::Failed;
    };
    let expected = lambda
        .iter()
        .filter(|&&l| l > fences.lower && l < fences.upper)
        .count();
    let counted = upper.saturating_sub(lower);
    if counted == expected {
        SturmOutcome::Passed
    } else if counted > expected {
        SturmOutcome::Missing(counted - expected)
    } else {
        SturmOutcome::Failed
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::sparse::kronecker;
    use faer::Par;
    use kronecker::{
        kronecker_eigenvalues, kronecker_shell_pencil, mass_block, stiffness_block, Grid,
        GridSupport,
    };

    fn search(modes: usize, scale: f64) -> Search {
        Search {
            modes,
            user_shift: None,
            tolerance: 1e-8,
            zero_scale: f64::EPSILON.sqrt() * scale,
            scale,
        }
    }

    #[test]
    fn sturm_count_flags_a_skipped_eigenvalue() {
        // Exact eigenvalues (closed form) as the "converged" list: the count passes; with the
        // 3rd one removed it reports exactly one missing mode.
        let g = Grid {
            nx: 8,
            ny: 7,
            lx: 1.0,
            ly: 0.8,
            support: GridSupport::ClampedEdge,
        };
        let (k, m) = kronecker_shell_pencil(&g, &stiffness_block(), &mass_block(false));
        let pencil = Pencil::new(k.as_ref(), m.as_ref(), Par::Seq).unwrap();
        let exact = kronecker_eigenvalues(&g, &stiffness_block(), &mass_block(false));
        let sigma = -1.0;
        let s = search(6, pencil.spectral_scale());
        let all = exact[..9].to_vec();
        let fences = place_fences(&all, &s, sigma, true);
        assert!(fences.in_gaps);
        let counts = sturm_counts(&pencil, &fences);
        assert!(matches!(
            judge_sturm(&all, &fences, counts),
            SturmOutcome::Passed
        ));
        let mut skipped = all.clone();
        skipped.remove(2);
        let fences = place_fences(&skipped, &s, sigma, true);
        let counts = sturm_counts(&pencil, &fences);
        assert!(matches!(
            judge_sturm(&skipped, &fences, counts),
            SturmOutcome::Missing(1)
        ));
    }

    #[test]
    fn fences_skip_clusters() {
        // A cluster straddling the requested modes: the upper fence goes past it.
        let est = [
            1.0,
            2.0,
            3.0,
            3.0 * (1.0 + 1e-9),
            3.0 * (1.0 + 2e-9),
            5.0,
            6.0,
        ];
        let s = search(3, 100.0);
        let f = place_fences(&est, &s, -0.1, true);
        assert!(f.in_gaps && f.upper > 3.0 * (1.0 + 2e-9) && f.upper < 5.0);
        assert_eq!(f.lower_count, Some(0));
        // No estimate beyond the cluster: no gap.
        let f = place_fences(&est[..5], &s, -0.1, true);
        assert!(!f.in_gaps);
    }
}
