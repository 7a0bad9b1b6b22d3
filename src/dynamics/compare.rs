//! The flapping-cycle quantities of two designs side by side (`compare --cycle`): the output
//! angular velocity's range and spread, the deformation, the drive torque and the wing's
//! centre-of-mass path, rigid and flexible, with the change of B relative to A.

use serde::Serialize;

use super::CycleResult;

/// One quantity of both designs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CycleRow {
    pub quantity: String,
    pub unit: &'static str,
    pub a: f64,
    pub b: f64,
    /// 100 (b − a)/|a|; `null` when a is 0.
    pub change_percent: Option<f64>,
}

/// The cycle comparison of design B with design A.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CycleComparison {
    pub a: String,
    pub b: String,
    pub flapping_frequency_hz: [f64; 2],
    pub rows: Vec<CycleRow>,
}

/// The smallest and largest distance of the wing's centre of mass from the crank pivot A (the
/// global origin) over the cycle, m; `None` without a wing.
fn com_distance_range(com: &[[f64; 2]]) -> Option<[f64; 2]> {
    if com.is_empty() {
        return None;
    }
    let d = com.iter().map(|g| g[0].hypot(g[1]));
    Some([
        d.clone().fold(f64::INFINITY, f64::min),
        d.fold(f64::NEG_INFINITY, f64::max),
    ])
}

/// Compares the cycles of two designs (B relative to A).
pub fn compare_cycles(a: &CycleResult, b: &CycleResult) -> CycleComparison {
    let mut rows = Vec::new();
    let mut row = |quantity: &str, unit: &'static str, va: f64, vb: f64| {
        rows.push(CycleRow {
            quantity: quantity.to_string(),
            unit,
            a: va,
            b: vb,
            change_percent: (va != 0.0).then(|| 100.0 * (vb - va) / va.abs()),
        });
    };
    for (label, sa, sb) in [
        ("rigid", &a.rigid, &b.rigid),
        ("flexible", &a.flexible.motion, &b.flexible.motion),
    ] {
        row(
            &format!("{label} output angular velocity, min"),
            "deg/s",
            sa.output_angular_velocity_range_deg_s[0],
            sb.output_angular_velocity_range_deg_s[0],
        );
        row(
            &format!("{label} output angular velocity, max"),
            "deg/s",
            sa.output_angular_velocity_range_deg_s[1],
            sb.output_angular_velocity_range_deg_s[1],
        );
        row(
            &format!("{label} output angular velocity, std"),
            "deg/s",
            sa.output_angular_velocity_std_deg_s,
            sb.output_angular_velocity_std_deg_s,
        );
        row(
            &format!("{label} peak drive torque"),
            "N·m",
            sa.peak_drive_torque_nm,
            sb.peak_drive_torque_nm,
        );
        row(
            &format!("{label} RMS drive torque"),
            "N·m",
            sa.rms_drive_torque_nm,
            sb.rms_drive_torque_nm,
        );
        if let (Some(ra), Some(rb)) = (
            com_distance_range(&sa.wing_com),
            com_distance_range(&sb.wing_com),
        ) {
            row(
                &format!("{label} wing CoM distance from A, min"),
                "m",
                ra[0],
                rb[0],
            );
            row(
                &format!("{label} wing CoM distance from A, max"),
                "m",
                ra[1],
                rb[1],
            );
        }
    }
    row(
        "largest elastic displacement",
        "m",
        a.flexible.max_deformation_m,
        b.flexible.max_deformation_m,
    );
    row(
        "energy dissipated per cycle",
        "J",
        a.energy.dissipated_per_cycle_j,
        b.energy.dissipated_per_cycle_j,
    );
    row(
        "first elastic mode of the cycle model",
        "Hz",
        a.method.first_frequency_hz,
        b.method.first_frequency_hz,
    );
    CycleComparison {
        a: a.name.clone(),
        b: b.name.clone(),
        flapping_frequency_hz: [a.flapping_frequency_hz, b.flapping_frequency_hz],
        rows,
    }
}

impl CycleComparison {
    /// The comparison as a Markdown table.
    pub fn markdown(&self) -> String {
        use std::fmt::Write;
        let mut s = format!(
            "## Flapping cycle: {} vs {}\n\n| quantity | unit | {} | {} | change |\n|---|---|---|---|---|\n",
            self.b, self.a, self.a, self.b
        );
        for r in &self.rows {
            let change = r
                .change_percent
                .map_or_else(|| "–".to_string(), |c| format!("{c:+.1} %"));
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {change} |",
                r.quantity,
                r.unit,
                crate::report::markdown::significant(r.a, 5),
                crate::report::markdown::significant(r.b, 5)
            );
        }
        s
    }
}
