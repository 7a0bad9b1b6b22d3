//! Warnings for suspicious but legal models: the checks an experienced analyst makes before
//! trusting a frequency.
//!
//! - Units: material constants or model sizes far outside anything physical in SI betray the
//!   classic slip of millimetres (or g/cm³, or MPa) in an SI file. The bands are wide on purpose:
//!   from foams and films to tungsten, from a 0.1 mm flexure to a 1 km structure.
//! - Shell quality: aspect ratio above 10, corner angles outside 30°–150°, any warping of a flat
//!   element (the usual limits of NAFEMS' element-quality guidance).
//! - Beams so short that shear deformation dominates bending (Φ = 12EI/(kGAL²) > 1): the
//!   Timoshenko element is still right, but such a member is better modelled as a solid or a
//!   shell, and its frequencies converge only as h².
//! - Partial connections: a beam line lying along a shell patch's edge or along another beam
//!   line is connected only at the nodes the two share (the mesh merges coincident nodes, it
//!   does not tie a node to an element's side), so unequal divisions leave most of the length
//!   unconnected and the model far softer than the one drawn.
//! - Overdamping: the Rayleigh fit ζ(ω) = α/(2ω) + βω/2 grows without bound away from its
//!   anchors, and a computed mode with ζ ≥ 1 does not oscillate at all.
//! - Unresolved modes: the rigid modes' computed ω² (zero in exact arithmetic) measure the
//!   round-off of the solve, about ε‖K‖ in the mass-normalised basis. An elastic mode whose ω²
//!   is within [`UNRESOLVED_FACTOR`] of that level is not told apart from a rigid motion: its
//!   frequency is noise, and the usual cause is a spring or section typed in the wrong unit
//!   (a stiffness 10¹⁰ or more below the rest of the model).
//!
//! # Plausibility bands
//!
//! A value outside its band is legal but betrays a unit slip; the warning names the key path
//! and, when a power of 10³ brings the value into the band, the unit it was probably typed in.
//!
//! | quantity | key | band | why |
//! |---|---|---|---|
//! | density | `materials.*.density` | 5 – 25 000 kg/m³ | foams to tungsten |
//! | Young's modulus | `materials.*.youngs_modulus` | 0.1 MPa – 1.5 TPa | elastomers to diamond |
//! | model size (bounding-box diagonal) | `points` | 0.1 mm – 1 km | MEMS flexure to a bridge |
//! | beam length / section depth √A | `beams[i]`, `sections.*` | 1 – 10⁴ | a section deeper than its beam is no beam; 10⁴ is a 1 m rod of 0.1 mm wire |
//! | shell patch size / thickness | `shells[i].thickness` | 5 – 10⁵ | thicker than a fifth of its width is no thin shell; 10⁵ is a 5 m film of 50 µm |
//! | actuator link lengths a, b, c, d | `actuator.crank`, `.coupler`, `.rocker`, `.ground` | 1 mm – 0.5 m | linkages of bird-scale robots (0.3–2 m span) are tens of mm |
//! | wing semi-span | `actuator.wing.semi_span` | 20 mm – 1.5 m | bird-scale robots span 0.3–2 m (docs/references.md) |
//! | wing chords | `actuator.wing.root_chord`, `.tip_chord` | 5 mm – 1 m | |
//! | compliant segment length | `actuator.compliant_segment.length` | 0.5 mm – 0.5 m | at most the rocker's scale |
//! | membrane thickness | `actuator.wing.thickness` | 2 µm – 2 mm | PET films are 12–50 µm (docs/references.md) |
//! | longest link / semi-span | `actuator` | 0.01 – 3 | a linkage in mm with a wing in m is 1000 times off |
//!
//! The wing rows and the longest-link ratio apply only with a wing, the segment row only
//! with a compliant segment.
//!
//! | quantity | key | band | why |
//! |---|---|---|---|
//! | actuator total mass | `actuator` | 1 g – 1 kg | a 29 cm vehicle weighs 23 g, a 1.2 m ornithopter a few hundred g (docs/references.md) |
//! | damping ratio of a computed mode | `damping` | ζ < 1 | an overdamped mode does not oscillate |

use std::collections::BTreeSet;

use nalgebra::Vector3;

use super::naming::ModelNames;
use super::{ModalResult, Mode, ModeKind};
use crate::design::Design;
use crate::element::shell::ShellElement;
use crate::element::shell_triangle::TriangleShellElement;
use crate::mesh::Mesh;

/// Density band, kg/m³.
const DENSITY_BAND: (f64, f64) = (5.0, 25_000.0);
/// Young's modulus band, Pa.
const MODULUS_BAND: (f64, f64) = (1.0e5, 1.5e12);
/// Model size band (bounding-box diagonal), m.
const SIZE_BAND: (f64, f64) = (1.0e-4, 1.0e3);

/// All warnings for a meshed design, naming its features as `names` says.
pub fn model_warnings(design: &Design, mesh: &Mesh, names: &ModelNames) -> Vec<String> {
    let mut w = design.import_warnings();
    for (name, m) in &design.materials {
        if m.density < DENSITY_BAND.0 || m.density > DENSITY_BAND.1 {
            w.push(format!(
                "materials.{name}.density = {} kg/m³ is outside {:?}: is it in SI (kg/m³, not g/cm³ or t/mm³)?",
                m.density, DENSITY_BAND
            ));
        }
        if m.youngs_modulus < MODULUS_BAND.0 || m.youngs_modulus > MODULUS_BAND.1 {
            w.push(format!(
                "materials.{name}.youngs_modulus = {} Pa is outside {:?}: is it in Pa (not MPa or GPa)?",
                m.youngs_modulus, MODULUS_BAND
            ));
        }
    }
    let size = mesh.tolerance / crate::design::COINCIDENCE_TOLERANCE;
    if size.is_finite() && (size < SIZE_BAND.0 || size > SIZE_BAND.1) {
        w.push(format!(
            "the model is {size:.3e} m across, outside {SIZE_BAND:?}: are the coordinates in metres?"
        ));
    }

    let mut bad_aspect = 0usize;
    let mut bad_angle = 0usize;
    let mut warped = 0usize;
    let mut worst_aspect: f64 = 1.0;
    for s in &mesh.shells {
        let patch = &design.shells[s.patch];
        let el = ShellElement {
            x: s.nodes.map(|i| mesh.nodes[i]),
            thickness: patch.thickness,
            material: &design.materials[&patch.material],
        };
        let q = el.quality();
        if q.aspect_ratio > 10.0 {
            bad_aspect += 1;
            worst_aspect = worst_aspect.max(q.aspect_ratio);
        }
        if q.min_corner_angle_deg < 30.0 || q.max_corner_angle_deg > 150.0 {
            bad_angle += 1;
        }
        if q.warping > 1e-6 {
            warped += 1;
        }
    }
    let mut slivers = 0usize;
    for t in &mesh.triangles {
        let patch = &design.shells[t.patch];
        let q = TriangleShellElement {
            x: t.nodes.map(|i| mesh.nodes[i]),
            thickness: patch.thickness,
            material: &design.materials[&patch.material],
        }
        .quality();
        if q.aspect_ratio > 10.0 {
            bad_aspect += 1;
            worst_aspect = worst_aspect.max(q.aspect_ratio);
        }
        if q.min_angle_deg < 10.0 || q.max_angle_deg > 160.0 {
            slivers += 1;
        }
    }
    if slivers > 0 {
        w.push(format!(
            "{slivers} triangular shell elements have an angle below 10° or above 160° (slivers): their membrane and bending strains are poorly resolved"
        ));
    }
    if bad_aspect > 0 {
        w.push(format!(
            "{bad_aspect} shell elements have an aspect ratio above 10 (worst {worst_aspect:.1}): refine the longer direction"
        ));
    }
    if bad_angle > 0 {
        w.push(format!(
            "{bad_angle} shell elements have corner angles outside 30°–150°: skewed quads stiffen in-plane bending"
        ));
    }
    if warped > 0 {
        w.push(format!("{warped} shell elements are warped"));
    }

    let mut shear_dominated: Vec<usize> = Vec::new();
    // Elements per line: `elements` for a generated line, the group's size for an imported one.
    let mut per_line = vec![0usize; design.beams.len()];
    for b in &mesh.beams {
        per_line[b.line] += 1;
    }
    for (index, b) in mesh.beams.iter().enumerate() {
        // A section that cannot be evaluated is reported by the assembly, not here.
        let Ok((py, pz)) = crate::assembly::with_beam_element(design, mesh, index, "", |el| {
            Ok(el.shear_parameters())
        }) else {
            continue;
        };
        // Φ for the whole line (L = line length): per-element Φ grows with refinement and
        // says nothing about the member.
        let n = per_line[b.line] as f64;
        if py.max(pz) / (n * n) > 1.0 && !shear_dominated.contains(&b.line) {
            shear_dominated.push(b.line);
        }
    }
    for l in shear_dominated {
        w.push(format!(
            "{} is so short for its section that shear deformation dominates bending (12EI/(kGAL²) > 1): consider a shell or solid model",
            names.beam_line(design, l)
        ));
    }
    slenderness_warnings(design, names, &mut w);
    connection_warnings(design, mesh, names, &mut w);
    w
}

/// Length over section depth above which a beam line is suspicious: a 1 m rod of 0.1 mm wire
/// is 10⁴; a 1 m bar typed in mm (1000) with its section in m is 5·10⁴ and more.
const MAX_BEAM_SLENDERNESS: f64 = 1.0e4;
/// Patch size over thickness above which a shell patch is suspicious: a 0.3 m wing of 50 µm
/// film is 6·10³; the same wing typed in mm with its thickness in m is 6·10⁶.
const MAX_SHELL_SLENDERNESS: f64 = 1.0e5;
/// Length over section depth below which a beam line is suspicious: a section deeper than its
/// beam is long is a block, or a section typed in mm with the points in m.
const MIN_BEAM_SLENDERNESS: f64 = 1.0;
/// Patch size over thickness below which a shell patch is suspicious: thicker than a fifth of
/// its width, no thin (or Mindlin) plate theory holds, and a thickness typed in µm or mm in an
/// SI file lands here.
const MIN_SHELL_SLENDERNESS: f64 = 5.0;

/// The mm-in-SI slip of coordinates (sections and thicknesses in m, points in mm) makes
/// members 1000 times too long for their sections: flag lines and patches whose length over
/// depth is beyond anything physical.
fn slenderness_warnings(design: &Design, names: &ModelNames, w: &mut Vec<String>) {
    let point = |i: usize| nalgebra::Vector3::from(design.points[i]);
    for (i, line) in design.beams.iter().enumerate() {
        if design.is_imported_line(i) {
            // Explicit elements: no end points (the mesh-size warnings cover a unit slip).
            continue;
        }
        let length = (point(line.points[1]) - point(line.points[0])).norm();
        let (Some(section), Some(material)) = (
            design.sections.get(&line.section),
            design.materials.get(&line.material),
        ) else {
            continue;
        };
        let Ok(props) = section.properties(material.poisson_ratio) else {
            continue;
        };
        let ratio = length / props.area.sqrt();
        if ratio > MAX_BEAM_SLENDERNESS {
            w.push(format!(
                "{} is {} times longer ({} m) than its section {} is deep (√A = {} m): are the coordinates in mm while the sections are in m?",
                names.beam_line(design, i),
                num(ratio),
                num(length),
                names.section(&line.section),
                num(props.area.sqrt())
            ));
        } else if ratio < MIN_BEAM_SLENDERNESS {
            w.push(format!(
                "{} is {} m long but its section {} is {} m deep (√A): a section deeper than its beam is long is no beam; is the section in mm while the lengths are in m?",
                names.beam_line(design, i),
                num(length),
                names.section(&line.section),
                num(props.area.sqrt())
            ));
        }
    }
    for (i, patch) in design.shells.iter().enumerate() {
        if design.is_imported_patch(i) {
            continue;
        }
        let c = patch.points.map(point);
        let size = (0..4).map(|k| (c[(k + 1) % 4] - c[k]).norm()).sum::<f64>() / 4.0;
        let ratio = size / patch.thickness;
        let key = if names.actuator {
            "actuator.wing.thickness".to_string()
        } else {
            format!("shells[{i}].thickness")
        };
        if ratio > MAX_SHELL_SLENDERNESS {
            w.push(format!(
                "{} is {} times wider ({} m) than it is thick ({key} = {} m): are the coordinates in mm while the thickness is in m?",
                names.shell_patch(design, i),
                num(ratio),
                num(size),
                num(patch.thickness)
            ));
        } else if ratio < MIN_SHELL_SLENDERNESS {
            w.push(format!(
                "{} is thicker ({key} = {} m) than a fifth of its mean width ({} m): no thin-shell theory holds there; is the thickness in mm or µm while the coordinates are in m?",
                names.shell_patch(design, i),
                num(patch.thickness),
                num(size)
            ));
        }
    }
}

/// `v` to 4 significant digits, plain between 10⁻⁴ and 10⁷, scientific outside (the report's
/// number style, [`crate::report::markdown::significant`]).
fn num(v: f64) -> String {
    if !v.is_finite() || v == 0.0 {
        return format!("{v}");
    }
    let rounded: f64 = format!("{v:.3e}").parse().unwrap_or(v);
    let exponent = rounded.abs().log10().floor() as i32;
    if !(-4..7).contains(&exponent) {
        return format!("{rounded:.3e}");
    }
    let decimals = (3 - exponent).max(0) as usize;
    let text = format!("{rounded:.decimals$}");
    // "4.500" reads as a measured 4.5: drop the trailing zeros of a decimal fraction.
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

/// Length bands of an actuator's dimensions, m: (key under `actuator.`, what it is, band).
const ACTUATOR_LENGTH_BANDS: [(&str, &str, (f64, f64)); 9] = [
    ("crank", "a link length", (1e-3, 0.5)),
    ("coupler", "a link length", (1e-3, 0.5)),
    ("rocker", "a link length", (1e-3, 0.5)),
    ("ground", "a link length", (1e-3, 0.5)),
    (
        "wing.semi_span",
        "a bird-scale wing's semi-span",
        (0.02, 1.5),
    ),
    ("wing.root_chord", "a wing chord", (5e-3, 1.0)),
    ("wing.tip_chord", "a wing chord", (5e-3, 1.0)),
    (
        "compliant_segment.length",
        "a compliant segment",
        (5e-4, 0.5),
    ),
    ("wing.thickness", "a wing membrane", (2e-6, 2e-3)),
];

/// Band of an actuator's total mass (wing, linkage, gears), kg.
pub const ACTUATOR_MASS_BAND: (f64, f64) = (1e-3, 1.0);
/// Band of the longest link over the wing's semi-span.
pub const LINK_TO_SPAN_BAND: (f64, f64) = (0.01, 3.0);

/// "50 µm" style: a length in the SI unit that shows it best.
fn length_text(v: f64) -> String {
    let a = v.abs();
    if a >= 1.0 || a == 0.0 {
        format!("{} m", num(v))
    } else if a >= 1e-3 {
        format!("{} mm", num(1e3 * v))
    } else {
        format!("{} µm", num(1e6 * v))
    }
}

/// The unit a length above its band was probably typed in: the first of mm, µm that brings it
/// inside `band`.
fn probable_unit(v: f64, band: (f64, f64)) -> Option<&'static str> {
    [(1e-3, "mm"), (1e-6, "µm")]
        .into_iter()
        .find(|(factor, _)| (band.0..=band.1).contains(&(v * factor)))
        .map(|(_, unit)| unit)
}

/// Plausibility of an actuator's dimensions and mass ([the bands](self)), named by the keys of
/// the user's `actuator` section. `design` is the design as written (with its `actuator`),
/// `result` the analysis of its expansion.
pub fn actuator_warnings(design: &Design, result: &ModalResult) -> Vec<String> {
    let mut w = Vec::new();
    let Some(act) = &design.actuator else {
        return w;
    };
    // Absent for the keys of an absent wing or compliant segment.
    let wing = act.wing.as_ref();
    let value = |key: &str| match key {
        "crank" => Some(act.crank),
        "coupler" => Some(act.coupler),
        "rocker" => Some(act.rocker),
        "ground" => Some(act.ground),
        "wing.semi_span" => wing.map(|w| w.semi_span),
        "wing.root_chord" => wing.map(|w| w.root_chord),
        "wing.tip_chord" => wing.map(|w| w.tip_chord),
        "compliant_segment.length" => act.compliant_segment.as_ref().map(|s| s.length),
        _ => wing.map(|w| w.thickness),
    };
    for (key, what, band) in ACTUATOR_LENGTH_BANDS {
        let Some(v) = value(key) else {
            continue;
        };
        if (band.0..=band.1).contains(&v) {
            continue;
        }
        let hint = match probable_unit(v, band) {
            Some(unit) => format!("; did you mean {} {unit}?", num(v)),
            None => ": is it in metres?".to_string(),
        };
        w.push(format!(
            "actuator.{key} = {} m is outside the plausible band for {what} ({} – {}){hint}",
            num(v),
            length_text(band.0),
            length_text(band.1)
        ));
    }
    let longest = act.crank.max(act.coupler).max(act.rocker).max(act.ground);
    if let Some(wing) = wing {
        let ratio = longest / wing.semi_span;
        if !(LINK_TO_SPAN_BAND.0..=LINK_TO_SPAN_BAND.1).contains(&ratio) {
            w.push(format!(
                "the longest link ({} m) is {} times actuator.wing.semi_span ({} m), outside {} – {}: are the link lengths and the wing in the same unit?",
                num(longest),
                num(ratio),
                num(wing.semi_span),
                num(LINK_TO_SPAN_BAND.0),
                num(LINK_TO_SPAN_BAND.1)
            ));
        }
    }
    let mass = result.total_mass;
    if !(ACTUATOR_MASS_BAND.0..=ACTUATOR_MASS_BAND.1).contains(&mass) {
        w.push(format!(
            "the actuator's total mass is {} kg ({} g), outside the band of bird-scale flapping robots ({} g – {} kg): check the units of {}the sections, the densities and the payloads",
            num(mass),
            num(1e3 * mass),
            num(1e3 * ACTUATOR_MASS_BAND.0),
            num(ACTUATOR_MASS_BAND.1),
            if wing.is_some() {
                "actuator.wing.thickness, "
            } else {
                ""
            }
        ));
    }
    w
}

/// An elastic mode with ω² at most this many times the largest |ω²| of the rigid modes is
/// reported as unresolved: a factor 10 clears the scatter of round-off between the near-zero
/// pairs of one solve.
pub const UNRESOLVED_FACTOR: f64 = 10.0;

/// Warns about elastic modes whose ω² lies at the round-off level of the rigid modes' (module
/// docs). Nothing when the model has no rigid modes.
pub fn unresolved_warnings(modes: &[Mode]) -> Vec<String> {
    let noise = modes
        .iter()
        .filter(|m| m.kind == ModeKind::Rigid)
        .map(|m| m.eigenvalue.abs())
        .fold(0.0_f64, f64::max);
    if noise <= 0.0 {
        return Vec::new();
    }
    modes
        .iter()
        .filter(|m| m.kind != ModeKind::Rigid && m.eigenvalue.abs() <= UNRESOLVED_FACTOR * noise)
        .map(|m| {
            format!(
                "mode {} deforms the structure but its ω² = {:.3e} rad²/s² is at the round-off level of the rigid modes' (|ω²| ≤ {noise:.3e}): its frequency is not resolved from zero; a spring or section in the model is probably 10¹⁰ or more softer than the rest (a unit slip?)",
                m.mode, m.eigenvalue
            )
        })
        .collect()
}

/// A warning for every computed mode the Rayleigh fit makes overdamped (ζ ≥ 1), naming the
/// mode and the anchors (or coefficients) the fit came from.
pub fn overdamped_warnings(design: &Design, modes: &[Mode]) -> Vec<String> {
    let Some(damping) = &design.damping else {
        return Vec::new();
    };
    let source = if let Some(anchors) = &damping.ratios {
        let list: Vec<String> = anchors
            .iter()
            .map(|a| {
                format!(
                    "{} Hz at ζ = {} %",
                    num(a.frequency_hz),
                    num(100.0 * a.ratio)
                )
            })
            .collect();
        format!("the fit through damping.ratios ({})", list.join(", "))
    } else if let Some(r) = &damping.rayleigh {
        format!(
            "damping.rayleigh (alpha = {} 1/s, beta = {} s)",
            num(r.alpha),
            num(r.beta)
        )
    } else {
        return Vec::new();
    };
    let over: Vec<(&Mode, f64)> = modes
        .iter()
        .filter_map(|m| m.damping_ratio.filter(|z| *z >= 1.0).map(|z| (m, z)))
        .collect();
    let list: Vec<String> = over
        .iter()
        .map(|(m, z)| {
            format!(
                "mode {} at {} Hz: ζ = {} %",
                m.mode,
                num(m.frequency_hz),
                num(100.0 * z)
            )
        })
        .collect();
    match over.len() {
        0 => Vec::new(),
        n => vec![format!(
            "{} overdamped (ζ ≥ 100 %) under {source}: {}; ζ = α/(2ω) + βω/2 grows away from the anchors and an overdamped mode does not oscillate: put the anchors around the modes of interest",
            if n == 1 { "one mode is" } else { "modes are" },
            list.join(", ")
        )],
    }
}

/// Relative distance (of the model size) within which a beam line lies along another
/// feature's edge. Far above the merging tolerance (10⁻⁹), far below any deliberate offset.
const ALONG_TOLERANCE: f64 = 1e-6;

/// The part of segment c–d lying on segment a–b within `tol`, as distances from a along a–b;
/// `None` when they are not collinear or overlap over less than `tol`.
fn collinear_overlap(
    a: Vector3<f64>,
    b: Vector3<f64>,
    c: Vector3<f64>,
    d: Vector3<f64>,
    tol: f64,
) -> Option<(f64, f64)> {
    let length = (b - a).norm();
    let u = (b - a) / length;
    let off_line = |p: Vector3<f64>| {
        let t = (p - a).dot(&u);
        (p - a - u * t).norm()
    };
    if off_line(c) > tol || off_line(d) > tol {
        return None;
    }
    let (tc, td) = ((c - a).dot(&u), (d - a).dot(&u));
    let (t0, t1) = (tc.min(td).max(0.0), tc.max(td).min(length));
    (t1 - t0 > tol).then_some((t0, t1))
}

/// Warns when a beam line lies along a shell patch edge or another beam line but their nodes
/// there do not all coincide: only the shared nodes connect them.
fn connection_warnings(design: &Design, mesh: &Mesh, names: &ModelNames, w: &mut Vec<String>) {
    let size = mesh.tolerance / crate::design::COINCIDENCE_TOLERANCE;
    if !(size.is_finite() && size > 0.0) || design.beams.is_empty() {
        return;
    }
    let tol = ALONG_TOLERANCE * size;
    let point = |i: usize| Vector3::from(design.points[i]);
    let mut line_nodes: Vec<BTreeSet<usize>> = vec![BTreeSet::new(); design.beams.len()];
    for b in &mesh.beams {
        line_nodes[b.line].extend(b.nodes);
    }
    let mut patch_nodes: Vec<BTreeSet<usize>> = vec![BTreeSet::new(); design.shells.len()];
    for (patch, nodes) in mesh.shell_elements() {
        patch_nodes[patch].extend(nodes.iter().copied());
    }
    // Nodes of `set` on segment c–d, within the overlap [t0, t1] measured from a along u.
    let on_overlap = |set: &BTreeSet<usize>,
                      a: Vector3<f64>,
                      u: Vector3<f64>,
                      (t0, t1): (f64, f64)|
     -> BTreeSet<usize> {
        set.iter()
            .copied()
            .filter(|&n| {
                let x = mesh.nodes[n];
                let t = (x - a).dot(&u);
                (x - a - u * t).norm() <= tol && t >= t0 - tol && t <= t1 + tol
            })
            .collect()
    };
    let report = |w: &mut Vec<String>,
                  beam: usize,
                  other: String,
                  ours: &BTreeSet<usize>,
                  theirs: &BTreeSet<usize>,
                  length: f64| {
        let shared = ours.intersection(theirs).count();
        let unmatched = ours.len() + theirs.len() - 2 * shared;
        if unmatched == 0 {
            return;
        }
        w.push(format!(
            "{} lies along {other} over {} m, but only {shared} of its {} nodes there coincide with the {} nodes of the other ({unmatched} unmatched): the two are connected at the shared nodes only; give both the same divisions along the common line",
            names.beam_line(design, beam),
            num(length),
            ours.len(),
            theirs.len()
        ));
    };
    for (i, line) in design.beams.iter().enumerate() {
        // Imported lines and patches have explicit elements, connected where nodes coincide.
        if design.is_imported_line(i) {
            continue;
        }
        let (a, b) = (point(line.points[0]), point(line.points[1]));
        let u = (b - a).normalize();
        for (j, patch) in design.shells.iter().enumerate() {
            if design.is_imported_patch(j) {
                continue;
            }
            for k in 0..4 {
                let (pc, pd) = (patch.points[k], patch.points[(k + 1) % 4]);
                let Some(overlap) = collinear_overlap(a, b, point(pc), point(pd), tol) else {
                    continue;
                };
                let ours = on_overlap(&line_nodes[i], a, u, overlap);
                let theirs = on_overlap(&patch_nodes[j], a, u, overlap);
                report(
                    w,
                    i,
                    format!(
                        "the edge from {} to {} of {}",
                        names.point(pc),
                        names.point(pd),
                        names.shell_patch(design, j)
                    ),
                    &ours,
                    &theirs,
                    overlap.1 - overlap.0,
                );
            }
        }
        for (j, other) in design.beams.iter().enumerate().skip(i + 1) {
            if design.is_imported_line(j) {
                continue;
            }
            let (c, d) = (point(other.points[0]), point(other.points[1]));
            let Some(overlap) = collinear_overlap(a, b, c, d, tol) else {
                continue;
            };
            let ours = on_overlap(&line_nodes[i], a, u, overlap);
            let theirs = on_overlap(&line_nodes[j], a, u, overlap);
            report(
                w,
                i,
                names.beam_line(design, j),
                &ours,
                &theirs,
                overlap.1 - overlap.0,
            );
        }
    }
}
