//! The report of a comparison (`compare`): the Markdown (and terminal) rendering of two
//! designs' modes paired by MAC, their energy shares by part, the mechanism table and the MAC
//! matrix.

use std::fmt::Write as _;

use super::{markdown, to_json};
use crate::modal::compare::Comparison;

fn opt_pct(v: Option<f64>) -> String {
    v.map(|x| format!("{x:+.2} %"))
        .unwrap_or_else(|| "-".into())
}

/// A damping ratio in % of critical, 3 significant digits.
fn opt_num(v: Option<f64>) -> String {
    v.map(|x| markdown::significant(100.0 * x, 3))
        .unwrap_or_else(|| "-".into())
}

/// Markdown (and terminal) rendering of a comparison.
pub fn comparison_markdown(c: &Comparison) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# {} vs {}\n", c.b, c.a);
    let _ = writeln!(
        s,
        "Pairing: {} (`{}`). Shapes compared in {}. Changes relative to {}.\n",
        c.pairing_method,
        to_json(&c.pairing).trim().trim_matches('"'),
        match c.shape_frame {
            crate::modal::compare::ShapeFrame::Wing =>
                "each wing's frame (root, spar, chord, normal), independent of the rocker angle",
            crate::modal::compare::ShapeFrame::Global => "global coordinates",
        },
        c.a
    );
    let _ = writeln!(
        s,
        "| mode A | mode B | {} | energy similarity | f A [Hz] | f B [Hz] | Δf/f | ζ A [%] | ζ B [%] | Δζ/ζ | Δζ [pp] | strain energy mostly in (A / B) |\n|---|---|---|---|---|---|---|---|---|---|---|---|",
        if c.complex_mac { "complex MAC" } else { "MAC" }
    );
    let share = |d: &Option<crate::modal::compare::PartShare>| match d {
        Some(d) => format!("{} {:.0} %", d.part, 100.0 * d.share),
        None => "–".to_string(),
    };
    for p in &c.pairs {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.3} | {:.4} | {:.4} | {} | {} | {} | {} | {} | {} / {} |",
            p.mode_a,
            p.mode_b,
            p.mac
                .map(|m| format!("{m:.3}"))
                .unwrap_or_else(|| "-".into()),
            p.energy_similarity,
            p.frequency_hz[0],
            p.frequency_hz[1],
            opt_pct(p.frequency_change_pct),
            opt_num(p.damping_ratio[0]),
            opt_num(p.damping_ratio[1]),
            opt_pct(p.damping_ratio_change_pct),
            p.damping_ratio_change_pp
                .map(|x| format!("{x:+.4}"))
                .unwrap_or_else(|| "-".into()),
            share(&p.dominant_part[0]),
            share(&p.dominant_part[1])
        );
    }
    // Where each pair stores its strain energy: what a change of ζ comes from.
    let damped = c
        .pairs
        .iter()
        .any(|p| p.damping_ratio_change_pp.is_some_and(|x| x != 0.0));
    if damped {
        let _ = writeln!(
            s,
            "\nEnergy shares by part, A → B (parts holding at least 1 % in either), beside the damping change they explain:\n\n| mode A | mode B | Δζ [pp] | strain energy share A → B | kinetic energy share A → B |\n|---|---|---|---|---|"
        );
        for p in &c.pairs {
            let Some(dz) = p.damping_ratio_change_pp else {
                continue;
            };
            let shares = |[ea, eb]: &[std::collections::BTreeMap<String, f64>; 2]| {
                let parts: std::collections::BTreeSet<&String> =
                    ea.keys().chain(eb.keys()).collect();
                let cells: Vec<String> = parts
                    .into_iter()
                    .filter_map(|part| {
                        let (x, y) = (
                            ea.get(part).copied().unwrap_or(0.0),
                            eb.get(part).copied().unwrap_or(0.0),
                        );
                        (x.max(y) >= 0.01)
                            .then(|| format!("{part} {:.1} → {:.1} %", 100.0 * x, 100.0 * y))
                    })
                    .collect();
                if cells.is_empty() {
                    "–".to_string()
                } else {
                    cells.join("; ")
                }
            };
            let _ = writeln!(
                s,
                "| {} | {} | {dz:+.4} | {} | {} |",
                p.mode_a,
                p.mode_b,
                shares(&p.strain_energy_fraction),
                shares(&p.kinetic_energy_fraction)
            );
        }
    }
    if let Some(m) = &c.mechanism {
        let _ = writeln!(
            s,
            "\n| mechanism | {} | {} | change |\n|---|---|---|---|",
            c.a, c.b
        );
        let rows = [
            ("transmission angle min [°]", &m.transmission_angle_min_deg),
            ("transmission angle max [°]", &m.transmission_angle_max_deg),
            (
                "transmission angle range [°]",
                &m.transmission_angle_range_deg,
            ),
            ("potential energy min [J]", &m.potential_energy_min),
            ("potential energy max [J]", &m.potential_energy_max),
            ("potential energy mean [J]", &m.potential_energy_mean),
            ("rocker ω std [°/s]", &m.rocker_angular_velocity_std_deg_s),
            ("rocker swing [°]", &m.rocker_swing_deg),
            ("time ratio K", &m.time_ratio),
            ("PRBM stiffness [N·m/rad]", &m.prbm_stiffness),
        ];
        for (label, v) in rows {
            let _ = writeln!(
                s,
                "| {label} | {:.6} | {:.6} | {} |",
                v.a,
                v.b,
                opt_pct(v.change_pct)
            );
        }
    }
    if !c.mac_matrix.is_empty() {
        let _ = writeln!(
            s,
            "\n{} matrix (rows: {}, columns: {}):\n",
            if c.complex_mac { "Complex MAC" } else { "MAC" },
            c.a,
            c.b
        );
        for row in &c.mac_matrix {
            let cells: Vec<String> = row.iter().map(|v| format!("{v:.3}")).collect();
            let _ = writeln!(s, "    {}", cells.join("  "));
        }
    }
    for w in &c.warnings {
        let _ = writeln!(s, "\nwarning: {w}");
    }
    s
}
