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

use crate::design::Design;
use crate::element::shell::ShellElement;
use crate::mesh::Mesh;

/// Density band, kg/m³.
const DENSITY_BAND: (f64, f64) = (5.0, 25_000.0);
/// Young's modulus band, Pa.
const MODULUS_BAND: (f64, f64) = (1.0e5, 1.5e12);
/// Model size band (bounding-box diagonal), m.
const SIZE_BAND: (f64, f64) = (1.0e-4, 1.0e3);

/// All warnings for a meshed design.
pub fn model_warnings(design: &Design, mesh: &Mesh) -> Vec<String> {
    let mut w = Vec::new();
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
    for (index, b) in mesh.beams.iter().enumerate() {
        let line = &design.beams[b.line];
        // A section that cannot be evaluated is reported by the assembly, not here.
        let Ok((py, pz)) = crate::assembly::with_beam_element(design, mesh, index, "", |el| {
            Ok(el.shear_parameters())
        }) else {
            continue;
        };
        // Φ for the whole line (L = line length): per-element Φ grows with refinement and
        // says nothing about the member.
        let n = line.elements as f64;
        if py.max(pz) / (n * n) > 1.0 && !shear_dominated.contains(&b.line) {
            shear_dominated.push(b.line);
        }
    }
    for l in shear_dominated {
        w.push(format!(
            "beams[{l}] is so short for its section that shear deformation dominates bending (12EI/(kGAL²) > 1): consider a shell or solid model"
        ));
    }
    slenderness_warnings(design, &mut w);
    w
}

/// Length over section depth above which a beam line is suspicious: a 1 m rod of 0.1 mm wire
/// is 10⁴; a 1 m bar typed in mm (1000) with its section in m is 5·10⁴ and more.
const MAX_BEAM_SLENDERNESS: f64 = 1.0e4;
/// Patch size over thickness above which a shell patch is suspicious: a 0.3 m wing of 50 µm
/// film is 6·10³; the same wing typed in mm with its thickness in m is 6·10⁶.
const MAX_SHELL_SLENDERNESS: f64 = 1.0e5;

/// The mm-in-SI slip of coordinates (sections and thicknesses in m, points in mm) makes
/// members 1000 times too long for their sections: flag lines and patches whose length over
/// depth is beyond anything physical.
fn slenderness_warnings(design: &Design, w: &mut Vec<String>) {
    let point = |i: usize| nalgebra::Vector3::from(design.points[i]);
    for (i, line) in design.beams.iter().enumerate() {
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
                "beams[{i}] is {ratio:.3e} times longer ({length:.3e} m) than its section is deep (√A = {:.3e} m): are the coordinates in mm while the sections are in m?",
                props.area.sqrt()
            ));
        }
    }
    for (i, patch) in design.shells.iter().enumerate() {
        let c = patch.points.map(point);
        let size = (0..4).map(|k| (c[(k + 1) % 4] - c[k]).norm()).sum::<f64>() / 4.0;
        let ratio = size / patch.thickness;
        if ratio > MAX_SHELL_SLENDERNESS {
            w.push(format!(
                "shells[{i}] is {ratio:.3e} times wider ({size:.3e} m) than it is thick ({:.3e} m): are the coordinates in mm while the thickness is in m?",
                patch.thickness
            ));
        }
    }
}
