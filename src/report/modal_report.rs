//! The report of a modal analysis (`analyze`): `modes.csv`, `complex_shapes.csv`, the terminal
//! table of the modes, and the report folder with `modal.json`, the figures, the ParaView files
//! and `report.md` (written by [`super::markdown`]); with the one-line texts of a mode's
//! dominant part, scaled shape and the result's damping that the Markdown report shares.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::{
    csv_field, csv_number, markdown, plot, to_json, vtu, write_atomic, write_owned_report_dir,
};
use crate::error::Error;
use crate::modal::ModalResult;

/// `modes.csv`: one row per mode. Damping in % of critical (`damping_ratio_pct`), effective
/// masses and inertias as fractions of the totals, the shape scaled to its 1 mm reference in mm
/// and degrees ([`crate::modal::scaled`]).
pub fn modes_csv(result: &ModalResult) -> String {
    let parts: std::collections::BTreeSet<&str> = result
        .modes
        .iter()
        .flat_map(|m| m.strain_energy_fraction.keys().map(String::as_str))
        .collect();
    let mut s = String::from(
        "mode,kind,frequency_hz,angular_frequency_rad_s,damping_ratio_pct,eff_mass_ux,eff_mass_uy,eff_mass_uz,eff_inertia_rx,eff_inertia_ry,eff_inertia_rz,effective_inertia_rx_kg_m2,effective_inertia_ry_kg_m2,effective_inertia_rz_kg_m2,scaled_reference,max_displacement_mm,flapping_rotation_deg,max_displacement_part,max_displacement_x_mm,max_displacement_y_mm,max_displacement_z_mm,nearest_point,nearest_point_distance_mm,max_displacement,max_displacement_node,residual,backward_error,converged",
    );
    for part in &parts {
        s.push(',');
        s.push_str(&csv_field(&format!("strain_energy_fraction:{part}")));
    }
    let mass_parts: std::collections::BTreeSet<&str> = result
        .modes
        .iter()
        .flat_map(|m| m.kinetic_energy_fraction.keys().map(String::as_str))
        .collect();
    for part in &mass_parts {
        s.push(',');
        s.push_str(&csv_field(&format!("kinetic_energy_fraction:{part}")));
    }
    s.push('\n');
    let opt = |v: Option<f64>| v.map(csv_number).unwrap_or_default();
    for m in &result.modes {
        let fi = m.effective_inertia_fraction;
        let ei = m.effective_inertia;
        let sc = m.scaled.as_ref();
        let _ = write!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            m.mode,
            m.kind.name(),
            csv_number(m.frequency_hz),
            csv_number(m.angular_frequency),
            opt(m.damping_ratio.map(|z| 100.0 * z)),
            csv_number(m.effective_mass_fraction.ux),
            csv_number(m.effective_mass_fraction.uy),
            csv_number(m.effective_mass_fraction.uz),
            csv_number(fi.rx),
            csv_number(fi.ry),
            csv_number(fi.rz),
            csv_number(ei.rx),
            csv_number(ei.ry),
            csv_number(ei.rz),
            sc.map(|c| csv_field(&c.reference)).unwrap_or_default(),
            opt(sc.map(|c| c.max_displacement_mm)),
            opt(sc.and_then(|c| c.flapping_rotation_deg)),
            sc.map(|c| csv_field(&c.max_displacement_part))
                .unwrap_or_default(),
            opt(sc.map(|c| c.max_displacement_at_mm[0])),
            opt(sc.map(|c| c.max_displacement_at_mm[1])),
            opt(sc.map(|c| c.max_displacement_at_mm[2])),
            sc.map(|c| csv_field(&c.nearest_point)).unwrap_or_default(),
            opt(sc.map(|c| c.nearest_point_distance_mm)),
            csv_number(m.max_displacement),
            m.max_displacement_node,
            markdown::significant(m.residual, 4),
            markdown::significant(m.backward_error, 4),
            m.converged
        );
        for part in &parts {
            match m.strain_energy_fraction.get(*part) {
                Some(share) => {
                    let _ = write!(s, ",{}", csv_number(*share));
                }
                None => s.push(','),
            }
        }
        for part in &mass_parts {
            match m.kinetic_energy_fraction.get(*part) {
                Some(share) => {
                    let _ = write!(s, ",{}", csv_number(*share));
                }
                None => s.push(','),
            }
        }
        s.push('\n');
    }
    s
}

/// "wing membrane (97.3 %)", or "–" for a rigid mode.
pub(super) fn dominant_part_text(m: &crate::modal::Mode) -> String {
    match m.dominant_part() {
        Some((part, share)) => format!("{part} ({:.1} %)", 100.0 * share),
        None => "–".to_string(),
    }
}

/// "12 mm at wing tip (trailing edge)": the scaled shape's largest translation and where.
fn scaled_text(m: &crate::modal::Mode) -> String {
    match &m.scaled {
        Some(sc) => format!(
            "{} mm, {} near {}",
            markdown::significant(sc.max_displacement_mm, 3),
            sc.max_displacement_part,
            sc.nearest_point
        ),
        None => "–".to_string(),
    }
}

/// A readable table of the modes, for the terminal. Numbers in the report's one style
/// ([`markdown::significant`]); ζ in % of critical; effective masses and inertias as fractions
/// of the totals; "max |u| @ 1 mm ref" is the largest translation when the reference (the wing
/// tip of an actuator, else the largest translation itself) moves 1 mm.
pub fn modes_table(result: &ModalResult) -> String {
    use markdown::significant;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: {} DOFs, {} nodes, {} elements, total mass {} kg, {} solver",
        result.name,
        result.dofs,
        result.nodes,
        result.elements,
        significant(result.total_mass, 5),
        result.solver
    );
    let _ = writeln!(s, "{}", damping_summary(result));
    let axes = &result.rotation_axes;
    let _ = writeln!(
        s,
        "rotary inertia about x, y, z through {}: {}, {}, {} kg·m²{}",
        axes.through,
        significant(axes.total_inertia.rx, 4),
        significant(axes.total_inertia.ry, 4),
        significant(axes.total_inertia.rz, 4),
        match &axes.flapping_axis {
            Some(a) => format!(" (flapping axis: {a})"),
            None => String::new(),
        }
    );
    let _ = writeln!(
        s,
        "{:>4}  {:<9}  {:>11}  {:>7}  {:>6}  {:>6}  {:>6}  {:>6}  {:>6}  {:>6}  {:>8}  {:<30}  strain energy mostly in",
        "mode", "kind", "f [Hz]", "ζ [%]", "m_x", "m_y", "m_z", "I_rx", "I_ry", "I_rz", "bwd err", "max |u| @ 1 mm ref"
    );
    for m in &result.modes {
        let fi = m.effective_inertia_fraction;
        let _ = writeln!(
            s,
            "{:>4}  {:<9}  {:>11}  {:>7}  {:>6.4}  {:>6.4}  {:>6.4}  {:>6.4}  {:>6.4}  {:>6.4}  {:>8}  {:<30}  {}{}",
            m.mode,
            m.kind.name(),
            significant(m.frequency_hz, 6),
            m.damping_ratio
                .map(|z| significant(100.0 * z, 3))
                .unwrap_or_else(|| "–".into()),
            m.effective_mass_fraction.ux,
            m.effective_mass_fraction.uy,
            m.effective_mass_fraction.uz,
            fi.rx,
            fi.ry,
            fi.rz,
            significant(m.backward_error, 2),
            scaled_text(m),
            dominant_part_text(m),
            if m.converged { "" } else { "  NOT CONVERGED" }
        );
    }
    for w in &result.warnings {
        let _ = writeln!(s, "warning: {w}");
    }
    s
}

/// `complex_shapes.csv`: one row per node of every complex mode — the magnitude and phase
/// (degrees) of its ux, uy, uz, normalised as [`crate::modal::complex::ComplexShape`] states
/// (`ψᴴMψ = 1`, largest translation component real and positive). `None` when the analysis has
/// no complex modes (proportional damping: the report is unchanged).
pub fn complex_shapes_csv(analysis: &crate::modal::ModalAnalysis) -> Option<String> {
    if analysis.complex_shapes.iter().all(Option::is_none) {
        return None;
    }
    let mut s = String::from(
        "mode,node,x,y,z,ux_magnitude,uy_magnitude,uz_magnitude,ux_phase_deg,uy_phase_deg,uz_phase_deg\n",
    );
    for (mode, shape) in analysis.result.modes.iter().zip(&analysis.complex_shapes) {
        let Some(shape) = shape else {
            continue;
        };
        let report = shape.report();
        for (node, (mag, ph)) in report.magnitude.iter().zip(&report.phase_deg).enumerate() {
            let p = analysis.mesh.nodes[node];
            let _ = write!(s, "{},{node}", mode.mode);
            for v in [
                p[0], p[1], p[2], mag[0], mag[1], mag[2], ph[0], ph[1], ph[2],
            ] {
                let _ = write!(s, ",{}", csv_number(v));
            }
            s.push('\n');
        }
    }
    Some(s)
}

/// Number of mode shapes drawn in a design report.
pub const FIGURE_MODES: usize = 3;

/// Writes `DIR/<name>/`: `modal.json`, `modes.csv`, `report.md` with the figures it embeds
/// (the first three mode shapes; for actuators also the transmission angle and the rocker
/// angular velocity over the crank turn), and `modes.vtu`/`modes.pvd` for ParaView. A
/// folder of that name holding anything but a modal report is refused
/// ([`write_owned_report_dir`]).
pub fn write_modal_report(
    out: &Path,
    analysis: &crate::modal::ModalAnalysis,
) -> Result<PathBuf, Error> {
    let result = &analysis.result;
    write_owned_report_dir(out, &result.name, "modal.json", |dir| {
        write_atomic(&dir.join("modal.json"), to_json(result).as_bytes())?;
        write_atomic(&dir.join("modes.csv"), modes_csv(result).as_bytes())?;
        if let Some(csv) = complex_shapes_csv(analysis) {
            write_atomic(&dir.join("complex_shapes.csv"), csv.as_bytes())?;
        }
        let frequencies: Vec<f64> = result.modes.iter().map(|m| m.frequency_hz).collect();
        // Complex modes go to ParaView as Re ψ and Im ψ; real modes as their shapes.
        let vtu_shapes: Vec<Vec<f64>> = analysis
            .shapes
            .iter()
            .zip(&analysis.complex_shapes)
            .map(|(s, c)| c.as_ref().map_or_else(|| s.clone(), |c| c.re.clone()))
            .collect();
        let vtu_imag: Vec<Option<Vec<f64>>> = analysis
            .complex_shapes
            .iter()
            .map(|c| c.as_ref().map(|c| c.im.clone()))
            .collect();
        // Figures and ParaView files are independent, and both slow on a large mesh.
        let (figures, vtu_written) = rayon::join(
            || plot::write_modal_figures(dir, analysis, FIGURE_MODES),
            || {
                vtu::write_complex_modes_vtu(
                    dir,
                    &analysis.mesh,
                    &vtu_shapes,
                    &vtu_imag,
                    &frequencies,
                )
            },
        );
        let mut figures = figures?;
        vtu_written?;
        if let Some(m) = &result.mechanism {
            figures.extend(mechanism_figures(dir, m)?);
        }
        let md = markdown::modal_markdown(result, result.mechanism.as_ref(), &figures);
        write_atomic(&dir.join("report.md"), md.as_bytes())
    })
}

/// Transmission angle and rocker angular velocity over one crank turn.
fn mechanism_figures(
    dir: &Path,
    m: &crate::mechanism::MechanismReport,
) -> Result<Vec<(String, String)>, Error> {
    let linkage = crate::mechanism::FourBar::new(m.crank, m.coupler, m.rocker, m.ground);
    let Ok(cycle) = linkage.and_then(|l| l.cycle_analysis(m.flapping_frequency_hz, 360)) else {
        return Ok(Vec::new());
    };
    let deg = |v: &[f64]| -> Vec<(f64, f64)> {
        cycle
            .crank_angle_rad
            .iter()
            .zip(v)
            .map(|(t, y)| (t.to_degrees(), y.to_degrees()))
            .collect()
    };
    plot::line_chart(
        dir,
        "transmission_angle",
        &plot::LineChart {
            title: format!(
                "Transmission angle over the crank turn ({} Hz)",
                m.flapping_frequency_hz
            ),
            x_label: "crank angle θ₂ [°]".into(),
            y_label: "transmission angle μ [°]".into(),
            series: vec![plot::Series {
                label: "μ".into(),
                points: deg(&cycle.transmission_angle_rad),
            }],
            horizontal_lines: vec![(45.0, "45°".into()), (135.0, "135°".into())],
            vertical_lines: Vec::new(),
        },
    )?;
    plot::line_chart(
        dir,
        "rocker_angular_velocity",
        &plot::LineChart {
            title: format!("Rocker angular velocity at {} Hz", m.flapping_frequency_hz),
            x_label: "crank angle θ₂ [°]".into(),
            y_label: "ω₄ [°/s]".into(),
            series: vec![plot::Series {
                label: "ω₄".into(),
                points: deg(&cycle.rocker_angular_velocity_rad_s),
            }],
            horizontal_lines: Vec::new(),
            vertical_lines: Vec::new(),
        },
    )?;
    Ok(vec![
        (
            "Transmission angle".to_string(),
            "transmission_angle.png".to_string(),
        ),
        (
            "Rocker angular velocity".to_string(),
            "rocker_angular_velocity.png".to_string(),
        ),
    ])
}

/// One line naming the damping of a modal result: Rayleigh coefficients, the non-proportional
/// sources and how their complex modes were solved, or "undamped".
pub(super) fn damping_summary(result: &crate::modal::ModalResult) -> String {
    let mut parts = Vec::new();
    if let Some(r) = &result.rayleigh {
        parts.push(format!(
            "Rayleigh damping: alpha = {} 1/s, beta = {} s",
            markdown::significant(r.alpha, 5),
            markdown::significant(r.beta, 5)
        ));
    }
    if !result.damping_sources.is_empty() {
        let method = result
            .complex_modes
            .as_deref()
            .map(|m| format!(", complex modes by {m}"))
            .unwrap_or_default();
        parts.push(format!(
            "non-proportional damping: {}{method}",
            result.damping_sources.join(", ")
        ));
    }
    if parts.is_empty() {
        "undamped".to_string()
    } else {
        parts.join("; ")
    }
}
