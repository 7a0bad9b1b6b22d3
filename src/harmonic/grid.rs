//! The frequency grid of a harmonic sweep: the uniform grid the user asked for, plus points
//! placed densely around every natural frequency in range so that each resonance peak is
//! resolved whatever the uniform spacing.
//!
//! Around a natural frequency fₙ with (modal) damping ratio ζ the response of an isolated mode is
//! `H ∝ 1/(1 − r² + 2iζr)`, `r = f/fₙ`, whose half-power band is `fₙ(1 ± ζ)` (Chopra,
//! *Dynamics of Structures*, §3.2). [`BAND_POINTS`] points are added at
//! `fₙ(1 + ζ t)`, `t = −4, −3.75, …, 4`: four half-power half-bandwidths either side, a quarter
//! of one apart. The continuous peak then lies at most ζfₙ/8 from a sample, where the
//! isolated-mode magnitude `∝ 1/√(δ² + ζ²)` (δ the relative detuning) is `1/√(1 + (1/8)²)` of
//! the peak: the sampled peak is within 0.8 % of the true one. ζ is taken in [[`MIN_BAND_RATIO`], [`MAX_BAND_RATIO`]]: an undamped
//! mode (ζ = 0, an unbounded peak) still gets a narrow band, and a heavily damped one, whose
//! peak is broad, no wider band than the uniform grid already covers well.

/// Points added around each natural frequency in range.
pub const BAND_POINTS: usize = 33;

/// Smallest damping ratio used to size a band (an undamped mode's band is ±4·10⁻⁴ fₙ).
pub const MIN_BAND_RATIO: f64 = 1e-4;

/// Largest damping ratio used to size a band.
pub const MAX_BAND_RATIO: f64 = 0.2;

/// The uniform grid `from + k (to − from)/(points − 1)`, `k = 0 … points − 1` (both ends exact).
pub fn uniform(from_hz: f64, to_hz: f64, points: usize) -> Vec<f64> {
    let step = (to_hz - from_hz) / (points - 1) as f64;
    (0..points)
        .map(|k| {
            if k + 1 == points {
                to_hz
            } else {
                from_hz + k as f64 * step
            }
        })
        .collect()
}

/// The band of [`BAND_POINTS`] frequencies around `f_n` (Hz) for damping ratio `zeta`.
pub fn band(f_n: f64, zeta: f64) -> Vec<f64> {
    let z = if zeta.is_finite() {
        zeta.clamp(MIN_BAND_RATIO, MAX_BAND_RATIO)
    } else {
        MIN_BAND_RATIO
    };
    let half = (BAND_POINTS / 2) as f64;
    (0..BAND_POINTS)
        .map(|k| f_n * (1.0 + z * 4.0 * (k as f64 - half) / half))
        .collect()
}

/// The sweep's frequencies, ascending: the uniform grid and the bands of every `(fₙ, ζ)` with
/// fₙ in range, clipped to [from, to]; frequencies closer than 10⁻¹⁰ relative are merged (the
/// uniform grid's value kept). Returns the frequencies and how many the bands added.
pub fn frequencies(
    from_hz: f64,
    to_hz: f64,
    points: usize,
    natural: &[(f64, f64)],
) -> (Vec<f64>, usize) {
    let base = uniform(from_hz, to_hz, points);
    let mut extra: Vec<f64> = natural
        .iter()
        .filter(|(f, _)| *f >= from_hz && *f <= to_hz)
        .flat_map(|&(f, z)| band(f, z))
        .filter(|f| *f > from_hz && *f < to_hz)
        .collect();
    extra.sort_by(f64::total_cmp);
    let mut all: Vec<(f64, bool)> = base.iter().map(|&f| (f, true)).collect();
    all.extend(extra.iter().map(|&f| (f, false)));
    all.sort_by(|a, b| a.0.total_cmp(&b.0).then(b.1.cmp(&a.1)));
    let mut out: Vec<(f64, bool)> = Vec::with_capacity(all.len());
    for (f, uniform_point) in all {
        match out.last_mut() {
            Some(last) if (f - last.0).abs() <= 1e-10 * f.abs().max(last.0.abs()) => {
                if uniform_point && !last.1 {
                    *last = (f, true);
                }
            }
            _ => out.push((f, uniform_point)),
        }
    }
    let added = out.iter().filter(|(_, u)| !u).count();
    (out.into_iter().map(|(f, _)| f).collect(), added)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_grid_has_both_ends_and_the_asked_spacing() {
        let g = uniform(1.0, 200.0, 400);
        assert_eq!(g.len(), 400);
        assert_eq!(g[0], 1.0);
        assert_eq!(g[399], 200.0);
        // from + k (to − from)/(points − 1) (the definition).
        assert!((g[1] - (1.0 + 199.0 / 399.0)).abs() < 1e-12);
    }

    #[test]
    fn bands_surround_each_mode_in_range_and_keep_the_uniform_points() {
        let (f, added) = frequencies(1.0, 100.0, 100, &[(50.0, 0.01), (500.0, 0.01)]);
        // The 500 Hz mode is out of range; the 50 Hz band is 50 + 0.125 j Hz, j = −16 … 16, of
        // which 48, 49, 50, 51 and 52 Hz are uniform points already (kept once, exactly).
        assert_eq!(added, BAND_POINTS - 5);
        assert!(f.windows(2).all(|w| w[0] < w[1]));
        assert!(f.contains(&48.0) && f.contains(&52.0));
        assert!(f.iter().any(|x| (x - 50.125).abs() < 1e-9));
        for k in uniform(1.0, 100.0, 100) {
            assert!(f.contains(&k));
        }
    }
}
