//! The report of a sweep over the crank turn (`sweep`): `sweep.csv`, the figure of the tracked
//! modes' frequencies against the flapping harmonics, and the terminal table.

use std::fmt::Write as _;
use std::path::Path;

use super::{csv_number, plot};
use crate::error::Error;
use crate::modal::sweep::Sweep;

/// `sweep.csv`: one row per crank angle, one column pair per tracked mode.
pub fn sweep_csv(sw: &Sweep) -> String {
    let mut s = String::from("crank_angle_deg");
    for t in &sw.tracks {
        let _ = write!(
            s,
            ",track{}_frequency_hz,track{}_damping_ratio_pct",
            t.track, t.track
        );
    }
    s.push('\n');
    for (k, angle) in sw.crank_angles_deg.iter().enumerate() {
        let _ = write!(s, "{angle}");
        for t in &sw.tracks {
            let _ = write!(
                s,
                ",{},{}",
                csv_number(t.frequency_hz[k]),
                t.damping_ratio[k]
                    .map(|z| csv_number(100.0 * z))
                    .unwrap_or_default()
            );
        }
        s.push('\n');
    }
    s
}

/// The sweep figure: one line per tracked mode ("track N", the track keeps its shape across
/// the stroke while its mode number may change), the flapping harmonics as horizontal lines
/// (labelled at n ≤ 5 and every fifth), and the crank angle the design is meshed at as a
/// vertical line.
pub fn sweep_chart(sw: &Sweep) -> plot::LineChart {
    plot::LineChart {
        title: format!("{}: frequencies over the flapping stroke", sw.name),
        x_label: "crank angle θ₂ [°]".into(),
        y_label: "frequency [Hz]".into(),
        series: sw
            .tracks
            .iter()
            .map(|t| plot::Series {
                label: format!("track {}", t.track),
                points: sw
                    .crank_angles_deg
                    .iter()
                    .copied()
                    .zip(t.frequency_hz.iter().copied())
                    .collect(),
            })
            .collect(),
        horizontal_lines: sw
            .harmonics_hz
            .iter()
            .enumerate()
            .map(|(i, &h)| {
                let n = i + 1;
                let label = if n <= 5 || n % 5 == 0 {
                    format!("{n}× f_flap")
                } else {
                    String::new()
                };
                (h, label)
            })
            .collect(),
        vertical_lines: vec![(
            sw.design_crank_angle_deg,
            format!("analysed θ₂ = {}°", sw.design_crank_angle_deg),
        )],
    }
}

/// Writes the sweep figure ([`sweep_chart`]) as DIR/sweep.png (and whatever else
/// [`plot::line_chart`] writes).
pub fn write_sweep_figure(dir: &Path, sw: &Sweep) -> Result<(), Error> {
    plot::line_chart(dir, "sweep", &sweep_chart(sw))
}

/// Terminal table of a sweep.
pub fn sweep_table(sw: &Sweep) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: modes over the crank turn (flapping at {} Hz)",
        sw.name, sw.flapping_frequency_hz
    );
    let _ = writeln!(
        s,
        "{:>5}  {:>12}  {:>12}  {:>12}  {:>9}  crossed harmonics",
        "track", "f min [Hz]", "f max [Hz]", "margin", "harmonic"
    );
    for t in &sw.tracks {
        let lo = t.frequency_hz.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = t
            .frequency_hz
            .iter()
            .cloned()
            .fold(f64::NEG_INFINITY, f64::max);
        let _ = writeln!(
            s,
            "{:>5}  {:>12.4}  {:>12.4}  {:>10.1} %  {:>9}  {}",
            t.track,
            lo,
            hi,
            t.resonance_margin * 100.0,
            t.nearest_harmonic,
            match (t.crossed_harmonics.first(), t.crossed_harmonics.last()) {
                (Some(a), Some(b)) if a == b => a.to_string(),
                (Some(a), Some(b)) => format!("{a}–{b}"),
                _ => "–".to_string(),
            }
        );
    }
    let _ = writeln!(
        s,
        "margin: smallest |f − n·f_flap|/(n·f_flap) over the stroke and harmonics n = 1…{} (0 when a harmonic is crossed)",
        sw.harmonics_hz.len()
    );
    s
}
