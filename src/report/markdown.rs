//! The human-readable Markdown report of a modal analysis: design summary, mechanism table,
//! modal table, warnings and embedded figures.
//!
//! The report only formats results that the library computed (nothing is recomputed here).
//! Lengths of the mechanism are printed in mm and angles in degrees, everything else in SI with
//! its unit in the column header; every number goes through [`significant`] (no `1.009417e0`),
//! and damping ratios are in % of critical. Mode shapes are reported scaled to a 1 mm reference
//! translation ([`crate::modal::scaled`]) in mm, with the part and the named point where they
//! move most. Tables are GitHub-flavoured Markdown; `|` inside a cell is
//! escaped.

use std::fmt::Write as _;

use crate::mechanism::MechanismReport;
use crate::modal::{ModalResult, ModeKind};
use crate::solve::SturmCheck;

/// `v` with `digits` significant digits: plain decimals for 10⁻⁴ ≤ |v| < 10⁷, scientific
/// notation otherwise; "0" for zero, and "NaN"/"inf" as Rust prints them.
pub fn significant(v: f64, digits: usize) -> String {
    let digits = digits.max(1);
    if !v.is_finite() {
        return format!("{v}");
    }
    if v == 0.0 {
        return "0".into();
    }
    // Round first, then place the decimal point, so 9.9996 → "10.00" keeps 4 digits.
    let rounded: f64 = format!("{v:.*e}", digits - 1).parse().unwrap_or(v);
    let exponent = rounded.abs().log10().floor() as i32;
    if !(-4..7).contains(&exponent) {
        return format!("{rounded:.*e}", digits - 1);
    }
    let decimals = (digits as i32 - 1 - exponent).max(0) as usize;
    format!("{rounded:.decimals$}")
}

/// Escapes a string for a Markdown table cell.
fn cell(s: &str) -> String {
    s.replace('|', "\\|").replace(['\n', '\r'], " ")
}

/// The Markdown report. `figures` are (caption, relative image path) pairs, embedded in order.
pub fn modal_markdown(
    result: &ModalResult,
    mechanism: Option<&MechanismReport>,
    figures: &[(String, String)],
) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Modal analysis: {}\n", result.name.replace('\n', " "));
    design_summary(&mut s, result);
    if let Some(m) = mechanism {
        mechanism_table(&mut s, m);
    }
    modal_table(&mut s, result);

    let _ = writeln!(s, "## Warnings\n");
    if result.warnings.is_empty() {
        let _ = writeln!(s, "None.\n");
    } else {
        for w in &result.warnings {
            let _ = writeln!(s, "- {}", w.replace(['\n', '\r'], " "));
        }
        s.push('\n');
    }
    energy_table(&mut s, result);

    if !figures.is_empty() {
        let _ = writeln!(s, "## Figures\n");
        for (caption, path) in figures {
            let alt = caption
                .replace('[', "\\[")
                .replace(']', "\\]")
                .replace('\n', " ");
            // CommonMark: a destination with spaces or parentheses goes in angle brackets.
            let dest = if path.contains([' ', '(', ')']) {
                format!("<{path}>")
            } else {
                path.clone()
            };
            let _ = writeln!(s, "![{alt}]({dest})\n\n*{}*\n", caption.replace('\n', " "));
        }
    }
    s
}

fn design_summary(s: &mut String, r: &ModalResult) {
    let rigid = r.modes.iter().filter(|m| m.kind == ModeKind::Rigid).count();
    let sturm = match r.sturm_check {
        SturmCheck::Passed => "passed",
        SturmCheck::Failed => "FAILED",
        SturmCheck::NotApplicable => "not applicable",
    };
    let damping = super::modal_report::damping_summary(r);
    let _ = writeln!(s, "## Design summary\n");
    let _ = writeln!(s, "| Quantity | Value |\n|---|---|");
    let _ = writeln!(s, "| Independent DOFs | {} |", r.dofs);
    let _ = writeln!(s, "| Nodes | {} |", r.nodes);
    let _ = writeln!(s, "| Elements | {} |", r.elements);
    let _ = writeln!(s, "| Total mass | {} kg |", significant(r.total_mass, 5));
    let _ = writeln!(s, "| Damping | {} |", cell(&damping));
    let _ = writeln!(s, "| Solver | {} (Sturm check: {sturm}) |", cell(&r.solver));
    let _ = writeln!(
        s,
        "| Modes | {} ({} elastic, {rigid} rigid-body/mechanism) |\n",
        r.modes.len(),
        r.modes.len() - rigid
    );
}

fn mechanism_table(s: &mut String, m: &MechanismReport) {
    let mm = |v: f64| format!("{} mm", significant(1e3 * v, 5));
    let deg = |v: f64| format!("{}°", significant(v, 4));
    let _ = writeln!(s, "## Mechanism\n");
    let _ = writeln!(s, "| Parameter | Value |\n|---|---|");
    let _ = writeln!(s, "| Crank AB, a | {} |", mm(m.crank));
    let _ = writeln!(s, "| Coupler BC, b | {} |", mm(m.coupler));
    let _ = writeln!(s, "| Rocker CD, c | {} |", mm(m.rocker));
    let _ = writeln!(s, "| Ground AD, d | {} |", mm(m.ground));
    let _ = writeln!(s, "| Grashof class | {} |", cell(&m.grashof.to_string()));
    let _ = writeln!(
        s,
        "| Flapping frequency | {} Hz |",
        significant(m.flapping_frequency_hz, 4)
    );
    let _ = writeln!(s, "| Time ratio K | {} |", significant(m.time_ratio, 5));
    let _ = writeln!(
        s,
        "| Limit crank angle θ | {} |",
        deg(m.limit_crank_angle_deg)
    );
    let _ = writeln!(
        s,
        "| Rocker swing ψ | {} (θ₄ from {} to {}) |",
        deg(m.rocker_swing_deg),
        deg(m.rocker_angle_min_deg),
        deg(m.rocker_angle_max_deg)
    );
    let _ = writeln!(
        s,
        "| Transmission angle μ | {} – {} ({}) |",
        deg(m.transmission_angle_min_deg),
        deg(m.transmission_angle_max_deg),
        if m.transmission_angle_feasible {
            "inside the admissible band"
        } else {
            "OUTSIDE the admissible band"
        }
    );
    let _ = writeln!(
        s,
        "| Rocker angular velocity ω₄ | std {} °/s, max \\|ω₄\\| {} °/s |",
        significant(m.rocker_angular_velocity_std_deg_s, 4),
        significant(m.rocker_angular_velocity_max_abs_deg_s, 4)
    );
    let _ = writeln!(
        s,
        "| Rocker angular acceleration, max \\|α₄\\| | {} °/s² |",
        significant(m.rocker_angular_acceleration_max_abs_deg_s2, 4)
    );
    if !m.compliant_segment {
        let _ = writeln!(
            s,
            "| Compliant segment | none: a plain pin at D (no PRBM spring, elastic energy or segment stress) |\n"
        );
        return;
    }
    let _ = writeln!(
        s,
        "| PRBM spring constant k | {} N·m/rad |",
        significant(m.prbm_stiffness, 4)
    );
    let _ = writeln!(
        s,
        "| PRBM tip stiffness k/(γL)² | {} N/m |",
        significant(m.prbm_tip_stiffness, 4)
    );
    let _ = writeln!(
        s,
        "| Unstressed rocker angle θ₄,₀ | {} |",
        deg(m.unstressed_rocker_angle_deg)
    );
    let _ = writeln!(
        s,
        "| PRBM deflection, max \\|Θ − Θ₀\\| | {} ({}) |",
        deg(m.prbm_deflection_max_deg),
        if m.prbm_exceeds_validity_range {
            "EXCEEDS the 64° PRBM validity range"
        } else {
            "within the 64° PRBM validity range"
        }
    );
    let _ = writeln!(
        s,
        "| Elastic energy V | min {} J, max {} J, mean {} J |",
        significant(m.potential_energy_min, 4),
        significant(m.potential_energy_max, 4),
        significant(m.potential_energy_mean, 4)
    );
    let allowable = match m.exceeds_allowable_stress {
        Some(true) => " (EXCEEDS the allowable)",
        Some(false) => " (below the allowable)",
        None => "",
    };
    let _ = writeln!(
        s,
        "| Bending stress bound | {} MPa{allowable} |\n",
        significant(1e-6 * m.bending_stress_max, 4)
    );
}

fn modal_table(s: &mut String, r: &ModalResult) {
    let _ = writeln!(s, "## Modes\n");
    let _ = writeln!(
        s,
        "| Mode | Kind | f [Hz] | ζ [%] | m_eff,x / m | m_eff,y / m | m_eff,z / m | I_eff,rx / I | I_eff,ry / I | I_eff,rz / I | max \\|u\\| at 1 mm reference [mm] | where (part, near, at [mm]) | Strain energy mostly in | Residual | Backward error | Converged |"
    );
    let _ = writeln!(
        s,
        "|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---|---:|---:|---|"
    );
    let mut sum = [0.0; 6];
    let mut reference: Option<&str> = None;
    for m in &r.modes {
        let e = &m.effective_mass_fraction;
        let i = &m.effective_inertia_fraction;
        for (acc, v) in sum.iter_mut().zip([e.ux, e.uy, e.uz, i.rx, i.ry, i.rz]) {
            *acc += v;
        }
        let kind = m.kind.name();
        let zeta = m
            .damping_ratio
            .map(|z| significant(100.0 * z, 3))
            .unwrap_or_else(|| "–".into());
        let (scaled, place) = match &m.scaled {
            Some(sc) => {
                if reference.is_none() || reference == Some("largest translation") {
                    reference = Some(sc.reference.as_str());
                }
                let at = sc.max_displacement_at_mm.map(|c| significant(c, 4));
                (
                    significant(sc.max_displacement_mm, 3),
                    cell(&format!(
                        "{}, near {}, ({}, {}, {})",
                        sc.max_displacement_part, sc.nearest_point, at[0], at[1], at[2]
                    )),
                )
            }
            None => ("–".into(), "–".into()),
        };
        let _ = writeln!(
            s,
            "| {} | {kind} | {} | {zeta} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {scaled} | {place} | {} | {} | {} | {} |",
            m.mode,
            significant(m.frequency_hz, 6),
            e.ux,
            e.uy,
            e.uz,
            i.rx,
            i.ry,
            i.rz,
            cell(&super::modal_report::dominant_part_text(m)),
            significant(m.residual, 2),
            significant(m.backward_error, 2),
            if m.converged { "yes" } else { "**NO**" }
        );
    }
    let _ = writeln!(
        s,
        "| Σ | | | | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | | | | | | |\n",
        sum[0], sum[1], sum[2], sum[3], sum[4], sum[5]
    );
    let axes = &r.rotation_axes;
    let _ = writeln!(
        s,
        "Effective inertias I_eff = Γ_θ², Γ_θ = φᵀM r_θ, about the global axes through {} ({}, {}, {} mm){}; totals I = {}, {}, {} kg·m². Each shape is scaled so that {} moves 1 mm.\n",
        axes.through,
        significant(1e3 * axes.origin[0], 4),
        significant(1e3 * axes.origin[1], 4),
        significant(1e3 * axes.origin[2], 4),
        match &axes.flapping_axis {
            Some(a) => format!("; the flapping axis is {a}"),
            None => String::new(),
        },
        significant(axes.total_inertia.rx, 4),
        significant(axes.total_inertia.ry, 4),
        significant(axes.total_inertia.rz, 4),
        match reference {
            Some("largest translation") | None => "the largest translation".to_string(),
            Some(p) => format!("the {p}"),
        }
    );
}

/// Strain and kinetic energy shares by part, one row per mode: where each mode deforms and
/// what moves ([`crate::modal::energy`]).
fn energy_table(s: &mut String, r: &ModalResult) {
    let parts: std::collections::BTreeSet<&str> = r
        .modes
        .iter()
        .flat_map(|m| {
            m.strain_energy_fraction
                .keys()
                .chain(m.kinetic_energy_fraction.keys())
                .map(String::as_str)
        })
        .collect();
    if parts.len() < 2 {
        return;
    }
    let _ = writeln!(
        s,
        "## Energy by part\n\nShare of each mode's strain energy / kinetic energy in each part, %.\n"
    );
    let _ = write!(s, "| mode | f [Hz] |");
    for p in &parts {
        let _ = write!(s, " {} |", cell(p));
    }
    let _ = write!(s, "\n|---|---|");
    for _ in &parts {
        s.push_str("---|");
    }
    s.push('\n');
    let pct = |v: Option<&f64>| v.map_or("–".to_string(), |v| format!("{:.1}", 100.0 * v));
    for m in &r.modes {
        let _ = write!(s, "| {} | {} |", m.mode, significant(m.frequency_hz, 6));
        for p in &parts {
            let _ = write!(
                s,
                " {} / {} |",
                pct(m.strain_energy_fraction.get(*p)),
                pct(m.kinetic_energy_fraction.get(*p))
            );
        }
        s.push('\n');
    }
    s.push('\n');
}

#[cfg(test)]
mod tests {
    use super::significant;

    #[test]
    fn significant_digits() {
        assert_eq!(significant(12.3456, 4), "12.35");
        assert_eq!(significant(0.0012345, 3), "0.00123");
        assert_eq!(significant(9.9996, 4), "10.00");
        assert_eq!(significant(123456.0, 3), "123000");
        assert_eq!(significant(1.5e-7, 2), "1.5e-7");
        assert_eq!(significant(-2.0e9, 3), "-2.00e9");
        assert_eq!(significant(0.0, 3), "0");
    }
}
