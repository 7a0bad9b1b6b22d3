//! The report of a harmonic analysis: `DIR/frf-<name>/` (its own folder, recognised by its key
//! file `frf.json`, so no other command's report is replaced) with
//! - `frf.json`: the [`FrfResult`] object (`flapmodal frf --json` prints the same);
//! - `frf.csv`: one row per frequency, `frequency_hz` then for each response
//!   `p<point>_<dof>_magnitude`, `_phase_deg`, `_real`, `_imag`;
//! - `bode_magnitude.png` / `.svg`: 20 log₁₀ |U| (dB re 1 m or 1 rad per unit excitation) of
//!   every response over frequency, the natural frequencies in range marked;
//! - `bode_phase.png` / `.svg`: the phase in degrees;
//! - `report.md`: the excitation, method, damping, modes, peaks and warnings.
//!
//! The directory is assembled and swapped in atomically ([`super::write_owned_report_dir`]).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::error::Error;
use crate::harmonic::{FrfAnalysis, FrfResult};
use crate::report::markdown::significant;
use crate::report::plot::{self, LineChart, Series};
use crate::report::{to_json, write_atomic, write_owned_report_dir};

/// The key file of an `frf` report folder.
pub const KEY_FILE: &str = "frf.json";

/// Most natural frequencies marked on a Bode figure (the lowest in range).
const MARKED_MODES: usize = 8;

/// `frf-<name>`.
pub fn folder_name(name: &str) -> String {
    format!("frf-{name}")
}

/// Writes `out/frf-<name>/` and returns its path.
pub fn write_frf_report(out: &Path, analysis: &FrfAnalysis) -> Result<PathBuf, Error> {
    let result = &analysis.result;
    write_owned_report_dir(out, &folder_name(&result.name), KEY_FILE, |dir| {
        write_atomic(&dir.join(KEY_FILE), to_json(result).as_bytes())?;
        write_atomic(&dir.join("frf.csv"), frf_csv(result).as_bytes())?;
        let (magnitude, phase) = bode_charts(result);
        plot::line_chart(dir, "bode_magnitude", &magnitude)?;
        plot::line_chart(dir, "bode_phase", &phase)?;
        write_atomic(&dir.join("report.md"), frf_markdown(result).as_bytes())
    })
}

fn csv_num(v: f64) -> String {
    ryu::Buffer::new().format(v).to_string()
}

fn label(point: usize, dof: crate::design::Dof) -> String {
    let d = ["ux", "uy", "uz", "rx", "ry", "rz"][dof.index()];
    format!("p{point}_{d}")
}

/// `frf.csv`.
pub fn frf_csv(result: &FrfResult) -> String {
    let mut s = String::from("frequency_hz");
    for r in &result.responses {
        let l = label(r.point, r.dof);
        let _ = write!(
            s,
            ",{l}_magnitude_{u},{l}_phase_deg,{l}_real_{u},{l}_imag_{u}",
            u = r.unit
        );
    }
    s.push('\n');
    for (k, f) in result.frequencies_hz.iter().enumerate() {
        s.push_str(&csv_num(*f));
        for r in &result.responses {
            for v in [r.magnitude[k], r.phase_deg[k], r.real[k], r.imag[k]] {
                s.push(',');
                s.push_str(&csv_num(v));
            }
        }
        s.push('\n');
    }
    s
}

/// The magnitude (dB) and phase charts.
pub fn bode_charts(result: &FrfResult) -> (LineChart, LineChart) {
    let marks: Vec<(f64, String)> = result
        .natural_frequencies
        .iter()
        .filter(|m| {
            result
                .frequencies_hz
                .first()
                .is_some_and(|&lo| m.frequency_hz >= lo)
                && result
                    .frequencies_hz
                    .last()
                    .is_some_and(|&hi| m.frequency_hz <= hi)
        })
        .take(MARKED_MODES)
        .map(|m| (m.frequency_hz, format!("f{}", m.mode)))
        .collect();
    let series = |value: &dyn Fn(&crate::harmonic::ResponseCurve, usize) -> f64| -> Vec<Series> {
        result
            .responses
            .iter()
            .map(|r| Series {
                label: label(r.point, r.dof),
                points: result
                    .frequencies_hz
                    .iter()
                    .enumerate()
                    .map(|(k, &f)| (f, value(r, k)))
                    .collect(),
            })
            .collect()
    };
    let base = if result.excitation_kind == "force" {
        ""
    } else {
        ", relative to the base"
    };
    let magnitude = LineChart {
        title: format!("{} — FRF magnitude ({})", result.name, result.method),
        x_label: "frequency (Hz)".into(),
        y_label: format!("20 log10 |U| (dB re 1 m or 1 rad{base})"),
        series: series(&|r, k| {
            let m = r.magnitude[k];
            if m > 0.0 {
                20.0 * m.log10()
            } else {
                f64::NAN
            }
        }),
        horizontal_lines: Vec::new(),
        vertical_lines: marks.clone(),
    };
    let phase = LineChart {
        title: format!("{} — FRF phase ({})", result.name, result.method),
        x_label: "frequency (Hz)".into(),
        y_label: "phase (deg)".into(),
        series: series(&|r, k| r.phase_deg[k]),
        horizontal_lines: Vec::new(),
        vertical_lines: marks,
    };
    (magnitude, phase)
}

/// `report.md`, also the terminal text of `frf`.
pub fn frf_markdown(result: &FrfResult) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Harmonic response — {}\n", result.name);
    let _ = writeln!(s, "- excitation: {}", result.excitation);
    let _ = writeln!(s, "- responses: {}", result.response_quantity);
    let method = if result.method == "modal" {
        format!(
            "modal superposition of {} undamped modes with the residual static correction",
            result.modes_used
        )
    } else {
        format!(
            "direct sparse complex solve of (K − ω²M + iωC + iK_η) U = F at each frequency ({} modes computed for the grid)",
            result.modes_used
        )
    };
    let _ = writeln!(s, "- method: {method}; {} DOFs", result.dofs);
    let _ = writeln!(s, "- damping: {}", result.damping);
    let _ = writeln!(
        s,
        "- frequencies: {} ({} uniform + {} around natural frequencies), {} to {} Hz",
        result.frequencies_hz.len(),
        result.grid.uniform_points,
        result.grid.band_points,
        result.frequencies_hz.first().map_or(0.0, |f| *f),
        result.frequencies_hz.last().map_or(0.0, |f| *f)
    );
    let _ = writeln!(s, "\n## Natural frequencies\n");
    let _ = writeln!(s, "| mode | f (Hz) | ζ (band) |\n|---:|---:|---:|");
    for m in &result.natural_frequencies {
        let _ = writeln!(
            s,
            "| {} | {} | {} |",
            m.mode,
            significant(m.frequency_hz, 6),
            significant(m.damping_ratio, 4)
        );
    }
    let _ = writeln!(s, "\n## Peaks\n");
    if result.peaks.is_empty() {
        let _ = writeln!(s, "No peak inside the frequency range.");
    } else {
        let _ = writeln!(
            s,
            "| response | f (Hz) | magnitude | phase (deg) |\n|---|---:|---:|---:|"
        );
        for p in &result.peaks {
            let unit = if p.dof.index() < 3 { "m" } else { "rad" };
            let _ = writeln!(
                s,
                "| {} | {} | {} {unit} | {} |",
                label(p.point, p.dof),
                significant(p.frequency_hz, 6),
                significant(p.magnitude, 5),
                significant(p.phase_deg, 4)
            );
        }
    }
    if !result.warnings.is_empty() {
        let _ = writeln!(s, "\n## Warnings\n");
        for w in &result.warnings {
            let _ = writeln!(s, "- {w}");
        }
    }
    let _ = writeln!(
        s,
        "\nFiles: frf.json, frf.csv (per frequency: magnitude, phase, real, imaginary part of each response), bode_magnitude.png/svg, bode_phase.png/svg."
    );
    s
}
