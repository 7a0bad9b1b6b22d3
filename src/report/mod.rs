//! Reports: JSON, CSV and text tables of modal results, written atomically.
//!
//! Reports read results, never solvers. Every file is written to a temporary name in the target
//! directory and renamed into place, and a report directory is assembled under a temporary name
//! and swapped in only when complete, so an interrupted run leaves the previous report or the new
//! one, never a half-written file. A file is flushed to disk before it is renamed into place; the
//! files of a report directory are flushed together, all at once, just before the directory is
//! swapped in (one journal commit instead of one per file).

pub mod cycle;
pub mod frf_report;
pub mod markdown;
pub mod plot;
pub mod static_report;
pub mod vtu;

use std::fmt::Write as _;
use std::fs;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use crate::error::Error;
use crate::modal::compare::Comparison;
use crate::modal::sweep::Sweep;
use crate::modal::ModalResult;

/// Report directories being assembled ([`write_report_dir`]): their files are flushed to disk
/// together when the directory is complete, not one by one.
static STAGING: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

fn flushed_with_directory(dir: &Path) -> bool {
    STAGING
        .lock()
        .map(|dirs| dirs.iter().any(|d| d == dir))
        .unwrap_or(false)
}

/// Flushes every file of `dir` to disk, each on its own thread so that the file system commits
/// them together, then the directory itself.
fn sync_directory(dir: &Path) -> std::io::Result<()> {
    let files: Vec<PathBuf> = fs::read_dir(dir)?
        .map(|e| e.map(|e| e.path()))
        .collect::<std::io::Result<_>>()?;
    let files: Vec<&PathBuf> = files.iter().filter(|p| p.is_file()).collect();
    for group in files.chunks(32) {
        std::thread::scope(|scope| {
            let handles: Vec<_> = group
                .iter()
                .map(|p| scope.spawn(move || fs::File::open(p)?.sync_all()))
                .collect();
            handles.into_iter().try_for_each(|h| {
                h.join()
                    .unwrap_or_else(|_| Err(std::io::Error::other("flushing a report file")))
            })
        })?;
    }
    fs::File::open(dir)?.sync_all()
}

/// Writes `bytes` to `path` through a temporary file in the same directory and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    let werr = |source| Error::Write {
        path: path.display().to_string(),
        source,
    };
    let dir = path.parent().unwrap_or_else(|| Path::new("."));
    if !dir.as_os_str().is_empty() {
        fs::create_dir_all(dir).map_err(werr)?;
    }
    let file_name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".into());
    let tmp = dir.join(format!(".{file_name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        if !flushed_with_directory(dir) {
            f.sync_all()?;
        }
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result.map_err(werr)
}

/// Builds a report directory `parent/name` atomically: `fill` writes into a fresh temporary
/// directory, which then replaces any previous `parent/name` in one step — on Linux an atomic
/// exchange of the two directories (`renameat2(RENAME_EXCHANGE)`), so an interrupted run
/// leaves either the previous report or the new one, never neither. Where the exchange is not
/// available (another OS, or a file system without it) the previous report is moved aside
/// first, and restored if the new one cannot be moved in.
pub fn write_report_dir(
    parent: &Path,
    name: &str,
    fill: impl FnOnce(&Path) -> Result<(), Error>,
) -> Result<PathBuf, Error> {
    let target = parent.join(name);
    let werr = |p: &Path| {
        let p = p.display().to_string();
        move |source| Error::Write { path: p, source }
    };
    fs::create_dir_all(parent).map_err(werr(parent))?;
    let pid = std::process::id();
    let staging = parent.join(format!(".{name}.new-{pid}"));
    let _ = fs::remove_dir_all(&staging);
    fs::create_dir_all(&staging).map_err(werr(&staging))?;
    if let Ok(mut dirs) = STAGING.lock() {
        dirs.push(staging.clone());
    }
    let filled = fill(&staging).and_then(|()| sync_directory(&staging).map_err(werr(&staging)));
    if let Ok(mut dirs) = STAGING.lock() {
        dirs.retain(|d| d != &staging);
    }
    if let Err(e) = filled {
        let _ = fs::remove_dir_all(&staging);
        return Err(e);
    }
    if target.exists() && exchange(&staging, &target) {
        // `staging` now holds the previous report.
        let _ = fs::remove_dir_all(&staging);
        return Ok(target);
    }
    let old = parent.join(format!(".{name}.old-{pid}"));
    if target.exists() {
        fs::rename(&target, &old).map_err(werr(&target))?;
    }
    if let Err(source) = fs::rename(&staging, &target) {
        // Put the previous report back rather than leave none.
        if old.exists() {
            let _ = fs::rename(&old, &target);
        }
        return Err(Error::Write {
            path: target.display().to_string(),
            source,
        });
    }
    let _ = fs::remove_dir_all(&old);
    Ok(target)
}

/// [`write_report_dir`] for a folder that belongs to one command, recognised by its key file
/// (`modal.json` for `analyze`, `sweep.json` for `sweep`, …): an existing `parent/name` is
/// replaced only when it is empty or holds `key_file`. Anything else there — another
/// command's report whose folder name happens to match, or a user's own folder given as
/// `--out` — is refused (exit 2) and left untouched.
pub fn write_owned_report_dir(
    parent: &Path,
    name: &str,
    key_file: &str,
    fill: impl FnOnce(&Path) -> Result<(), Error>,
) -> Result<PathBuf, Error> {
    check_report_dir_owner(parent, name, key_file)?;
    write_report_dir(parent, name, fill)
}

/// The check of [`write_owned_report_dir`] alone, for a command to refuse a folder before its
/// work rather than after.
pub fn check_report_dir_owner(parent: &Path, name: &str, key_file: &str) -> Result<(), Error> {
    let target = parent.join(name);
    let replaceable = match fs::symlink_metadata(&target) {
        Err(_) => true,
        Ok(meta) if meta.is_dir() => {
            target.join(key_file).is_file()
                || fs::read_dir(&target).is_ok_and(|mut entries| entries.next().is_none())
        }
        Ok(_) => false,
    };
    if !replaceable {
        return Err(Error::invalid(
            "command line",
            "--out",
            format!(
                "{} exists and holds no {key_file}, so it is not this command's report folder \
                 (another command's report of the same name, or other files); it is left \
                 untouched: remove it, rename the design or choose another --out",
                target.display()
            ),
        ));
    }
    Ok(())
}

/// Atomically swaps two existing paths; `false` where the system cannot.
#[cfg(any(target_os = "linux", target_os = "android"))]
fn exchange(a: &Path, b: &Path) -> bool {
    use rustix::fs::{renameat_with, RenameFlags, CWD};
    renameat_with(CWD, a, CWD, b, RenameFlags::EXCHANGE).is_ok()
}

#[cfg(not(any(target_os = "linux", target_os = "android")))]
fn exchange(_: &Path, _: &Path) -> bool {
    false
}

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

/// A CSV field, quoted when it holds a comma, a quote or a line break (RFC 4180).
fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// "wing membrane (97.3 %)", or "–" for a rigid mode.
pub(crate) fn dominant_part_text(m: &crate::modal::Mode) -> String {
    match m.dominant_part() {
        Some((part, share)) => format!("{part} ({:.1} %)", 100.0 * share),
        None => "–".to_string(),
    }
}

/// "12 mm at wing tip (trailing edge)": the scaled shape's largest translation and where.
pub(crate) fn scaled_text(m: &crate::modal::Mode) -> String {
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

/// One line naming the damping of a modal result: Rayleigh coefficients, the non-proportional
/// sources and how their complex modes were solved, or "undamped".
pub(crate) fn damping_summary(result: &crate::modal::ModalResult) -> String {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn entries(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(dir)
            .expect("read_dir")
            .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn a_report_directory_is_replaced_whole_and_nothing_is_left_behind() {
        let tmp = tempfile::tempdir().expect("tempdir");
        let write = |file: &str| {
            write_report_dir(tmp.path(), "r", |dir| {
                write_atomic(&dir.join(file), file.as_bytes())
            })
            .expect("report written")
        };
        let target = write("first.txt");
        assert_eq!(entries(&target), ["first.txt"]);
        write("second.txt");
        assert_eq!(entries(&target), ["second.txt"], "the old files are gone");
        assert_eq!(
            entries(tmp.path()),
            ["r"],
            "no staging or old directory left"
        );
        // A failing fill leaves the previous report untouched.
        let failed = write_report_dir(tmp.path(), "r", |_| {
            Err(Error::invalid("x", "y", "fill failed"))
        });
        assert!(failed.is_err());
        assert_eq!(entries(&target), ["second.txt"]);
        assert_eq!(entries(tmp.path()), ["r"]);
    }

    #[test]
    fn an_owned_report_folder_replaces_only_its_own_kind() {
        let tmp = tempfile::tempdir().expect("tempdir");
        let write = |key: &str| {
            write_owned_report_dir(tmp.path(), "r", key, |dir| {
                write_atomic(&dir.join(key), b"{}")
            })
        };
        // Absent, then its own kind: written and replaced.
        write("modal.json").expect("absent folder");
        write("modal.json").expect("own kind");
        // Another command's key file: refused, the folder untouched.
        let err = write("sweep.json").expect_err("another kind");
        assert!(err.is_input_error());
        assert!(err.to_string().contains("sweep.json"), "{err}");
        assert_eq!(entries(&tmp.path().join("r")), ["modal.json"]);
        // A user's folder of other files, and a plain file: refused.
        fs::create_dir(tmp.path().join("mine")).expect("mkdir");
        fs::write(tmp.path().join("mine").join("notes.txt"), "keep").expect("write");
        fs::write(tmp.path().join("file"), "keep").expect("write");
        for name in ["mine", "file"] {
            let r = write_owned_report_dir(tmp.path(), name, "modal.json", |_| Ok(()));
            assert!(r.is_err(), "{name} replaced");
        }
        assert_eq!(entries(&tmp.path().join("mine")), ["notes.txt"]);
        // An empty folder is taken.
        fs::create_dir(tmp.path().join("empty")).expect("mkdir");
        write_owned_report_dir(tmp.path(), "empty", "modal.json", |dir| {
            write_atomic(&dir.join("modal.json"), b"{}")
        })
        .expect("empty folder");
        assert_eq!(entries(&tmp.path().join("empty")), ["modal.json"]);
    }

    #[cfg(any(target_os = "linux", target_os = "android"))]
    #[test]
    fn exchange_swaps_two_directories_in_one_step() {
        // tmpfs, ext4, xfs and btrfs support RENAME_EXCHANGE; the test directory lives on one
        // of them here.
        let tmp = tempfile::tempdir().expect("tempdir");
        let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
        for (d, f) in [(&a, "in_a"), (&b, "in_b")] {
            fs::create_dir(d).expect("mkdir");
            fs::write(d.join(f), f).expect("write");
        }
        assert!(exchange(&a, &b));
        assert_eq!(entries(&a), ["in_b"]);
        assert_eq!(entries(&b), ["in_a"]);
    }
}
