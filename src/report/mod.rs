//! Reports: JSON, CSV, Markdown, text tables, figures and ParaView files of the results,
//! written atomically.
//!
//! Reports read results, never solvers. One module per report: `modal_report.rs` (`analyze`;
//! its Markdown in [`markdown`]), `compare_report.rs`, `sweep_report.rs`, [`static_report`],
//! [`frf_report`] and [`cycle`]; `atomic.rs` holds the atomic file and folder writes they all
//! use ([`write_atomic`], [`write_report_dir`]), and this module the JSON and CSV formatting
//! they share.

mod atomic;
mod compare_report;
pub mod cycle;
pub mod frf_report;
pub mod markdown;
mod modal_report;
pub mod plot;
pub mod static_report;
mod sweep_report;
pub mod vtu;

pub use atomic::{check_report_dir_owner, write_atomic, write_owned_report_dir, write_report_dir};
pub use compare_report::comparison_markdown;
pub use modal_report::{
    complex_shapes_csv, modes_csv, modes_table, write_modal_report, FIGURE_MODES,
};
pub use sweep_report::{sweep_chart, sweep_csv, sweep_table, write_sweep_figure};

/// Pretty JSON of any serialisable report, with a trailing newline.
pub fn to_json<T: serde::Serialize>(value: &T) -> String {
    let mut s = serde_json::to_string_pretty(value).expect("reports serialise");
    s.push('\n');
    s
}

/// A number for CSV: ten significant digits in the report's one number style (plain decimals
/// from 10⁻⁴ to 10⁷, `1.596e-19` outside; [`markdown::significant`]).
fn csv_number(v: f64) -> String {
    markdown::significant(v, 10)
}

/// A CSV field, quoted when it holds a comma, a quote or a line break (RFC 4180).
fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}
