//! The flapping-cycle report: `cycle.json`, `cycle.csv`, the figures (output angular velocity
//! rigid vs flexible over the crank turn; deformation and drive torque; the wing's centre-of-mass
//! path rigid vs flexible), `report.md` and the ParaView time series `cycle.pvd`.

use std::fmt::Write as _;
use std::path::Path;

use super::plot::{self, LineChart, Series};
use super::{to_json, vtu, write_atomic};
use crate::dynamics::{CycleAnalysis, CycleResult};
use crate::error::Error;

/// Frames of the ParaView time series (every k-th step so that at most this many are written).
pub const MAX_VTU_FRAMES: usize = 72;

/// `cycle.csv`: one row per step of the steady period.
pub fn cycle_csv(r: &CycleResult) -> String {
    let mut s = String::from(
        "step,time_s,crank_angle_deg,rigid_output_angle_deg,flexible_output_angle_deg,rigid_output_angular_velocity_deg_s,flexible_output_angular_velocity_deg_s,rigid_drive_torque_nm,flexible_drive_torque_nm,crank_midspan_deflection_m,coupler_midspan_deflection_m,rocker_midspan_deflection_m,rigid_wing_com_y_m,rigid_wing_com_z_m,flexible_wing_com_y_m,flexible_wing_com_z_m\n",
    );
    let link = |name: &str, k: usize| {
        r.flexible
            .links
            .get(name)
            .and_then(|l| l.midspan_deflection_m.get(k).copied())
            .unwrap_or(0.0)
    };
    for k in 0..r.time_s.len() {
        let com = |c: &[[f64; 2]], i: usize| c.get(k).map(|p| p[i].to_string()).unwrap_or_default();
        let _ = writeln!(
            s,
            "{k},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.time_s[k],
            r.crank_angle_deg[k],
            r.rigid.output_angle_deg[k],
            r.flexible.motion.output_angle_deg[k],
            r.rigid.output_angular_velocity_deg_s[k],
            r.flexible.motion.output_angular_velocity_deg_s[k],
            r.rigid.drive_torque_nm[k],
            r.flexible.motion.drive_torque_nm[k],
            link("crank", k),
            link("coupler", k),
            link("rocker", k),
            com(&r.rigid.wing_com, 0),
            com(&r.rigid.wing_com, 1),
            com(&r.flexible.motion.wing_com, 0),
            com(&r.flexible.motion.wing_com, 1),
        );
    }
    s
}

/// Crank angle measured from the first sample along the motion, so the axis runs 0…360°.
fn phase(r: &CycleResult) -> Vec<f64> {
    let n = r.time_s.len();
    (0..n).map(|k| 360.0 * k as f64 / n as f64).collect()
}

fn series(label: &str, x: &[f64], y: &[f64]) -> Series {
    Series {
        label: label.into(),
        points: x.iter().copied().zip(y.iter().copied()).collect(),
    }
}

/// The figures' charts: angular velocity, deformation and torque, wing centre-of-mass path.
pub fn cycle_charts(r: &CycleResult) -> Vec<(&'static str, LineChart)> {
    let x = phase(r);
    let start = r.crank_angle_deg.first().copied().unwrap_or(0.0);
    let x_label = format!("crank turn from θ₂ = {start:.0}° [°]");
    let mut out = vec![(
        "angular_velocity",
        LineChart {
            title: format!("{}: output angular velocity over the wing beat", r.name),
            x_label: x_label.clone(),
            y_label: "output angular velocity [°/s]".into(),
            series: vec![
                series("rigid", &x, &r.rigid.output_angular_velocity_deg_s),
                series(
                    "flexible",
                    &x,
                    &r.flexible.motion.output_angular_velocity_deg_s,
                ),
            ],
            ..Default::default()
        },
    )];
    let mut defl: Vec<Series> = r
        .flexible
        .links
        .iter()
        .map(|(name, l)| {
            let mm: Vec<f64> = l.midspan_deflection_m.iter().map(|v| v * 1e3).collect();
            series(&format!("{name} midspan"), &x, &mm)
        })
        .collect();
    defl.retain(|s| !s.points.is_empty());
    out.push((
        "deformation",
        LineChart {
            title: format!(
                "{}: link deflections (largest deformation {:.3} mm, {})",
                r.name,
                r.flexible.max_deformation_m * 1e3,
                r.flexible.max_deformation_part
            ),
            x_label: x_label.clone(),
            y_label: "midspan deflection [mm]".into(),
            series: defl,
            ..Default::default()
        },
    ));
    out.push((
        "drive_torque",
        LineChart {
            title: format!("{}: drive torque at the crank", r.name),
            x_label,
            y_label: "drive torque [N·m]".into(),
            series: vec![
                series("rigid", &x, &r.rigid.drive_torque_nm),
                series("flexible", &x, &r.flexible.motion.drive_torque_nm),
            ],
            horizontal_lines: vec![(0.0, String::new())],
            ..Default::default()
        },
    ));
    if !r.rigid.wing_com.is_empty() {
        let path = |c: &[[f64; 2]], label: &str| Series {
            label: label.into(),
            points: c
                .iter()
                .chain(c.first())
                .map(|p| (p[0] * 1e3, p[1] * 1e3))
                .collect(),
        };
        out.push((
            "wing_com_path",
            LineChart {
                title: format!("{}: wing centre-of-mass path", r.name),
                x_label: "y [mm]".into(),
                y_label: "z [mm]".into(),
                series: vec![
                    path(&r.rigid.wing_com, "rigid"),
                    path(&r.flexible.motion.wing_com, "flexible"),
                ],
                ..Default::default()
            },
        ));
    }
    out
}

/// Extent `[min, max]` of the wing centre of mass's z over the path, m.
pub fn com_extent(c: &[[f64; 2]], axis: usize) -> Option<[f64; 2]> {
    if c.is_empty() {
        return None;
    }
    Some([
        c.iter().map(|p| p[axis]).fold(f64::INFINITY, f64::min),
        c.iter().map(|p| p[axis]).fold(f64::NEG_INFINITY, f64::max),
    ])
}

/// `report.md`'s cycle section (also the terminal summary).
pub fn cycle_summary(r: &CycleResult) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "## Flapping cycle: {}\n", r.name);
    let _ = writeln!(
        s,
        "Crank at {} Hz, {} steps per period, {} periods; periodicity error {:.1e}; {} Ritz vectors from {} crank-angle models (interpolation error {:.1e}); first elastic mode {:.2} Hz.\n",
        r.flapping_frequency_hz,
        r.steps_per_period,
        r.periods,
        r.periodicity_error,
        r.method.basis_vectors,
        r.method.model_angles,
        r.method.interpolation_error,
        r.method.first_frequency_hz
    );
    s.push_str("| quantity | rigid | flexible |\n|---|---|---|\n");
    let rg = &r.rigid;
    let fl = &r.flexible.motion;
    let _ = writeln!(
        s,
        "| output angular velocity range [°/s] | {:.1} … {:.1} | {:.1} … {:.1} |",
        rg.output_angular_velocity_range_deg_s[0],
        rg.output_angular_velocity_range_deg_s[1],
        fl.output_angular_velocity_range_deg_s[0],
        fl.output_angular_velocity_range_deg_s[1]
    );
    let _ = writeln!(
        s,
        "| output angular velocity std [°/s] | {:.1} | {:.1} |",
        rg.output_angular_velocity_std_deg_s, fl.output_angular_velocity_std_deg_s
    );
    let _ = writeln!(
        s,
        "| peak drive torque [N·m] | {:.4e} | {:.4e} |",
        rg.peak_drive_torque_nm, fl.peak_drive_torque_nm
    );
    let _ = writeln!(
        s,
        "| RMS drive torque [N·m] | {:.4e} | {:.4e} |",
        rg.rms_drive_torque_nm, fl.rms_drive_torque_nm
    );
    for (axis, name) in [(0, "y"), (1, "z")] {
        if let (Some(a), Some(b)) = (
            com_extent(&rg.wing_com, axis),
            com_extent(&fl.wing_com, axis),
        ) {
            let _ = writeln!(
                s,
                "| wing CoM {name} range [mm] | {:.2} … {:.2} | {:.2} … {:.2} |",
                a[0] * 1e3,
                a[1] * 1e3,
                b[0] * 1e3,
                b[1] * 1e3
            );
        }
    }
    let f = &r.flexible;
    let _ = writeln!(
        s,
        "\nLargest elastic deformation {:.4} mm ({} at [{:.1}, {:.1}, {:.1}] mm, crank angle {:.0}°).",
        f.max_deformation_m * 1e3,
        f.max_deformation_part,
        f.max_deformation_at[0] * 1e3,
        f.max_deformation_at[1] * 1e3,
        f.max_deformation_at[2] * 1e3,
        f.max_deformation_crank_angle_deg
    );
    for (name, l) in &f.links {
        let _ = writeln!(
            s,
            "- {name}: largest midspan deflection {:.3e} m",
            l.max_midspan_deflection_m
        );
    }
    for (name, sigma) in &f.max_stress_pa {
        let _ = writeln!(s, "- {name}: largest bending stress {:.3e} Pa", sigma);
    }
    let _ = writeln!(
        s,
        "\nEnergy per cycle: drive work {:.4e} J, dissipated {:.4e} J (balance error {:.1e}).\n",
        r.energy.drive_work_per_cycle_j, r.energy.dissipated_per_cycle_j, r.energy.balance_error
    );
    for w in &r.warnings {
        let _ = writeln!(s, "warning: {w}");
    }
    s
}

/// Writes every file of the cycle report into `dir`.
pub fn write_cycle_report(dir: &Path, a: &CycleAnalysis) -> Result<(), Error> {
    let r = &a.result;
    write_atomic(&dir.join("cycle.json"), to_json(r).as_bytes())?;
    write_atomic(&dir.join("cycle.csv"), cycle_csv(r).as_bytes())?;
    let mut md = cycle_summary(r);
    md.push_str("\nFigures: ");
    for (stem, chart) in cycle_charts(r) {
        plot::line_chart(dir, stem, &chart)?;
        let _ = write!(md, "![{stem}]({stem}.png) ");
    }
    md.push_str(
        "\n\nParaView: open `cycle.pvd` (the actuator moves with the rigid motion; *Warp By Vector* on `displacement` magnifies the elastic deformation) and play the time series.\n",
    );
    write_atomic(&dir.join("report.md"), md.as_bytes())?;
    let n = a.positions.len();
    let every = n.div_ceil(MAX_VTU_FRAMES).max(1);
    let frames: Vec<vtu::Frame<'_>> = (0..n)
        .step_by(every)
        .map(|k| vtu::Frame {
            time_s: r.time_s[k],
            positions: &a.positions[k],
            displacement: &a.displacements[k],
        })
        .collect();
    vtu::write_time_series_vtu(dir, "cycle", &a.mesh, &frames)
}
