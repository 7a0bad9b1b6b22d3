//! Checks on a parsed design that need no mesh: references, ranges, geometry of features.

use nalgebra::Vector3;

use super::{Design, Joint, NodeSelector, SectionSpec};
use crate::error::Error;
use crate::material::Isotropic;

/// Largest Young's modulus (Pa), density (kg/m³), point mass (kg, kg·m²) or spring stiffness
/// (N/m, N·m/rad) accepted, and the
/// inverse of the smallest non-zero one. Real materials stop near 1e12 Pa and 2.3e4 kg/m³; 1e30
/// still admits a part 10¹⁸ times stiffer than steel, while the norms of K and M (sums of
/// squared entries) and ω² stay far inside double range.
pub const MAX_MATERIAL_CONSTANT: f64 = 1e30;

/// Largest coordinate, section dimension or thickness (m) accepted, and the inverse of the
/// smallest dimension: sections enter K through fourth powers, which stay inside
/// [1e-28, 1e28] m⁴, from MEMS flexures (µm) to aircraft (10⁴ m to spare).
pub const MAX_LENGTH: f64 = 1e7;

/// Largest number of elements a design may ask for. A 300k-DOF shell model has 50k elements;
/// this leaves room for large sparse runs while refusing absurd requests before any allocation.
/// Models below it that still do not fit the machine (about 1.4 GB at 300k DOF, growing a
/// little faster than the DOF count) are refused by assembly and by the sparse solver before
/// their large allocations, against the memory the system has left ([`crate::memory`]).
pub const MAX_ELEMENTS: usize = 2_000_000;
/// Largest flapping (crank) frequency accepted, Hz. Insect wings beat below about 1 kHz; the
/// bound keeps the crank speed, the rocker's angular velocity and its variance far inside
/// double range (a fuzzed 7.5e168 Hz squared past it and put a NaN in the report).
pub const MAX_FLAPPING_FREQUENCY_HZ: f64 = 1e5;

/// Largest number of modes a design may ask for.
pub const MAX_MODES: usize = 2_000;

/// Relative tolerance (of the model's bounding-box diagonal) under which two points coincide.
pub const COINCIDENCE_TOLERANCE: f64 = 1e-9;

/// Relative out-of-plane distance (of the patch's mean edge) above which a shell patch is not
/// planar enough to be meshed with flat elements.
pub const MAX_PATCH_WARPING: f64 = 1e-3;

struct Checker<'a> {
    file: &'a str,
}

impl Checker<'_> {
    fn err(&self, path: impl Into<String>, message: impl Into<String>) -> Error {
        Error::invalid(self.file, path, message)
    }

    fn positive(&self, path: &str, value: f64) -> Result<(), Error> {
        if value.is_finite() && value > 0.0 {
            Ok(())
        } else {
            Err(self.err(
                path,
                format!("must be a positive finite number, found {value}"),
            ))
        }
    }

    fn non_negative(&self, path: &str, value: f64) -> Result<(), Error> {
        if value.is_finite() && value >= 0.0 {
            Ok(())
        } else {
            Err(self.err(
                path,
                format!("must be a non-negative finite number, found {value}"),
            ))
        }
    }

    fn point(&self, design: &Design, path: &str, index: usize) -> Result<Vector3<f64>, Error> {
        design
            .points
            .get(index)
            .map(|p| Vector3::new(p[0], p[1], p[2]))
            .ok_or_else(|| {
                self.err(
                    path,
                    format!(
                        "point index {index} is out of range (the design has {} points)",
                        design.points.len()
                    ),
                )
            })
    }

    fn direction(&self, path: &str, v: &[f64; 3]) -> Result<Vector3<f64>, Error> {
        let d = Vector3::new(v[0], v[1], v[2]);
        if !d.iter().all(|c| c.is_finite()) || d.norm() == 0.0 {
            return Err(self.err(
                path,
                format!("must be a non-zero finite direction vector, found {v:?}"),
            ));
        }
        Ok(d.normalize())
    }

    /// A positive stiffness or mass constant within [1/MAX, MAX] of SI
    /// ([`MAX_MATERIAL_CONSTANT`]), so matrix entries, their squares and ω² = k/m stay inside
    /// double range.
    fn representable(&self, path: &str, value: f64) -> Result<(), Error> {
        if value > MAX_MATERIAL_CONSTANT || (value > 0.0 && value < 1.0 / MAX_MATERIAL_CONSTANT) {
            return Err(self.err(
                path,
                format!(
                    "{value:e} is outside [{:e}, {MAX_MATERIAL_CONSTANT:e}] (SI): the matrix entries and ω² would overflow double precision (model a rigid part with rigid_links, a massless one with mass 0)",
                    1.0 / MAX_MATERIAL_CONSTANT
                ),
            ));
        }
        Ok(())
    }

    /// A positive length within [1/MAX_LENGTH, MAX_LENGTH] m ([`MAX_LENGTH`]).
    fn length(&self, path: &str, value: f64) -> Result<(), Error> {
        self.positive(path, value)?;
        if !(1.0 / MAX_LENGTH..=MAX_LENGTH).contains(&value) {
            return Err(self.err(
                path,
                format!(
                    "{value:e} m is outside [{:e}, {MAX_LENGTH:e}] m: the section's fourth powers would leave double range",
                    1.0 / MAX_LENGTH
                ),
            ));
        }
        Ok(())
    }

    fn material(&self, path: &str, m: &Isotropic) -> Result<(), Error> {
        self.positive(&format!("{path}.youngs_modulus"), m.youngs_modulus)?;
        self.positive(&format!("{path}.density"), m.density)?;
        for (key, value) in [("youngs_modulus", m.youngs_modulus), ("density", m.density)] {
            self.representable(&format!("{path}.{key}"), value)?;
        }
        let nu = m.poisson_ratio;
        if !(nu.is_finite() && nu > -1.0 && nu < 0.5) {
            return Err(self.err(
                format!("{path}.poisson_ratio"),
                format!("must lie in (-1, 0.5) for a stable isotropic material, found {nu}"),
            ));
        }
        if let Some(s) = m.allowable_stress {
            self.positive(&format!("{path}.allowable_stress"), s)?;
        }
        Ok(())
    }

    fn section(&self, path: &str, s: &SectionSpec) -> Result<(), Error> {
        match s {
            SectionSpec::Rectangle { width, height } => {
                self.length(&format!("{path}.rectangle.width"), *width)?;
                self.length(&format!("{path}.rectangle.height"), *height)
            }
            SectionSpec::Circle { diameter } => {
                self.length(&format!("{path}.circle.diameter"), *diameter)
            }
            SectionSpec::Tube {
                outer_diameter,
                inner_diameter,
            } => {
                self.length(&format!("{path}.tube.outer_diameter"), *outer_diameter)?;
                self.non_negative(&format!("{path}.tube.inner_diameter"), *inner_diameter)?;
                if inner_diameter >= outer_diameter {
                    return Err(self.err(
                        format!("{path}.tube.inner_diameter"),
                        format!(
                            "must be smaller than outer_diameter {outer_diameter}, found {inner_diameter}"
                        ),
                    ));
                }
                Ok(())
            }
            SectionSpec::General {
                area,
                iy,
                iz,
                j,
                shear_factor,
                c_y,
                c_z,
            } => {
                for (key, c) in [("c_y", c_y), ("c_z", c_z)] {
                    if let Some(c) = c {
                        self.length(&format!("{path}.general.{key}"), *c)?;
                    }
                }
                self.positive(&format!("{path}.general.area"), *area)?;
                self.representable(&format!("{path}.general.area"), *area)?;
                self.positive(&format!("{path}.general.iy"), *iy)?;
                self.representable(&format!("{path}.general.iy"), *iy)?;
                self.positive(&format!("{path}.general.iz"), *iz)?;
                self.representable(&format!("{path}.general.iz"), *iz)?;
                self.positive(&format!("{path}.general.j"), *j)?;
                self.representable(&format!("{path}.general.j"), *j)?;
                if let Some(k) = shear_factor {
                    self.positive(&format!("{path}.general.shear_factor"), *k)?;
                }
                Ok(())
            }
        }
    }
}

impl Design {
    /// The length under which two points are the same place: a fraction of the model's size.
    pub fn coincidence_tolerance(&self) -> f64 {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in &self.points {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let diagonal = (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum::<f64>().sqrt();
        if diagonal.is_finite() && diagonal > 0.0 {
            COINCIDENCE_TOLERANCE * diagonal
        } else {
            f64::MIN_POSITIVE
        }
    }

    /// Checks references, ranges and feature geometry. `file` names the source in messages.
    pub fn validate(&self, file: &str) -> Result<(), Error> {
        let c = Checker { file };
        if self.name.trim().is_empty() {
            return Err(c.err("name", "must not be empty"));
        }
        if !self
            .name
            .chars()
            .all(|ch| ch.is_ascii_alphanumeric() || "-_.+".contains(ch))
            || self.name.starts_with('.')
        {
            return Err(c.err(
                "name",
                format!(
                    "is used as a report directory name, so it may contain only letters, digits and - _ . + (and not start with '.'), found {:?}",
                    self.name
                ),
            ));
        }
        if let Some(units) = &self.units {
            if units != "SI" {
                return Err(c.err(
                    "units",
                    format!("only \"SI\" (m, kg, s, N, Pa) is supported, found {units:?}"),
                ));
            }
        }
        for (name, m) in &self.materials {
            c.material(&format!("materials.{name}"), m)?;
        }
        for (name, s) in &self.sections {
            c.section(&format!("sections.{name}"), s)?;
        }
        for (i, p) in self.points.iter().enumerate() {
            if !p.iter().all(|x| x.is_finite() && x.abs() <= MAX_LENGTH) {
                return Err(c.err(
                    format!("points[{i}]"),
                    format!("coordinates must be finite and within ±{MAX_LENGTH:e} m, found {p:?}"),
                ));
            }
        }
        let tol = self.coincidence_tolerance();

        let mut elements: usize = 0;
        for (i, b) in self.beams.iter().enumerate() {
            let path = format!("beams[{i}]");
            let p0 = c.point(self, &format!("{path}.points[0]"), b.points[0])?;
            let p1 = c.point(self, &format!("{path}.points[1]"), b.points[1])?;
            if (p1 - p0).norm() <= tol {
                return Err(c.err(
                    format!("{path}.points"),
                    format!(
                        "the beam's end points {:?} coincide: a beam needs a length",
                        b.points
                    ),
                ));
            }
            if !self.sections.contains_key(&b.section) {
                return Err(c.err(
                    format!("{path}.section"),
                    format!(
                        "no section named {:?} (defined: {})",
                        b.section,
                        names(self.sections.keys())
                    ),
                ));
            }
            if !self.materials.contains_key(&b.material) {
                return Err(c.err(
                    format!("{path}.material"),
                    format!(
                        "no material named {:?} (defined: {})",
                        b.material,
                        names(self.materials.keys())
                    ),
                ));
            }
            if b.elements == 0 || b.elements > MAX_ELEMENTS {
                return Err(c.err(
                    format!("{path}.elements"),
                    format!("must be between 1 and {MAX_ELEMENTS}, found {}", b.elements),
                ));
            }
            if let Some(o) = &b.orientation {
                let o = c.direction(&format!("{path}.orientation"), o)?;
                let axis = (p1 - p0).normalize();
                if axis.cross(&o).norm() < 1e-6 {
                    return Err(c.err(
                        format!("{path}.orientation"),
                        "is parallel to the beam axis: it must give the direction of the section's local z (height) axis",
                    ));
                }
            }
            elements = elements.saturating_add(b.elements);
        }
        for (i, s) in self.shells.iter().enumerate() {
            let path = format!("shells[{i}]");
            let mut corners = [Vector3::zeros(); 4];
            for (k, corner) in corners.iter_mut().enumerate() {
                *corner = c.point(self, &format!("{path}.points[{k}]"), s.points[k])?;
            }
            c.length(&format!("{path}.thickness"), s.thickness)?;
            if !self.materials.contains_key(&s.material) {
                return Err(c.err(
                    format!("{path}.material"),
                    format!(
                        "no material named {:?} (defined: {})",
                        s.material,
                        names(self.materials.keys())
                    ),
                ));
            }
            let [n, m] = s.elements;
            if n == 0 || m == 0 {
                return Err(c.err(
                    format!("{path}.elements"),
                    format!("divisions must be at least 1, found {:?}", s.elements),
                ));
            }
            let count = n.saturating_mul(m);
            if count > MAX_ELEMENTS {
                return Err(c.err(
                    format!("{path}.elements"),
                    format!("{n} × {m} = {count} elements exceeds the limit of {MAX_ELEMENTS}"),
                ));
            }
            check_patch_geometry(&c, &path, &corners, s.points, tol)?;
            elements = elements.saturating_add(count);
        }
        if elements > MAX_ELEMENTS {
            return Err(c.err(
                "beams/shells",
                format!("the design asks for {elements} elements in all, more than the limit of {MAX_ELEMENTS}"),
            ));
        }
        // A lumped model (point masses on springs and dampers) is a structure too.
        if elements == 0
            && self.actuator.is_none()
            && self.point_masses.is_empty()
            && self.springs.is_empty()
        {
            return Err(c.err(
                "beams/shells",
                "the design has no beams, shells, point masses or springs: there is no structure to analyse",
            ));
        }
        for (i, pm) in self.point_masses.iter().enumerate() {
            let path = format!("point_masses[{i}]");
            c.point(self, &format!("{path}.point"), pm.point)?;
            c.non_negative(&format!("{path}.mass"), pm.mass)?;
            c.representable(&format!("{path}.mass"), pm.mass)?;
            if let Some(inertia) = &pm.inertia {
                for (k, v) in inertia.iter().enumerate() {
                    c.non_negative(&format!("{path}.inertia[{k}]"), *v)?;
                    c.representable(&format!("{path}.inertia[{k}]"), *v)?;
                }
            }
        }
        for (i, s) in self.springs.iter().enumerate() {
            let path = format!("springs[{i}]");
            if s.points.is_empty() || s.points.len() > 2 {
                return Err(c.err(
                    format!("{path}.points"),
                    format!(
                        "needs one point (spring to ground) or two, found {}",
                        s.points.len()
                    ),
                ));
            }
            for (k, &p) in s.points.iter().enumerate() {
                c.point(self, &format!("{path}.points[{k}]"), p)?;
            }
            if s.points.len() == 2 && s.points[0] == s.points[1] {
                return Err(c.err(
                    format!("{path}.points"),
                    "the two points of a spring must differ",
                ));
            }
            c.positive(&format!("{path}.stiffness"), s.stiffness)?;
            c.representable(&format!("{path}.stiffness"), s.stiffness)?;
            match (&s.translation_axis, &s.rotation_axis) {
                (Some(a), None) => {
                    c.direction(&format!("{path}.translation_axis"), a)?;
                }
                (None, Some(a)) => {
                    c.direction(&format!("{path}.rotation_axis"), a)?;
                }
                _ => {
                    return Err(c.err(
                        path,
                        "give exactly one of translation_axis or rotation_axis",
                    ))
                }
            }
        }
        for (i, l) in self.rigid_links.iter().enumerate() {
            let path = format!("rigid_links[{i}]");
            c.point(self, &format!("{path}.points[0]"), l.points[0])?;
            c.point(self, &format!("{path}.points[1]"), l.points[1])?;
            if l.points[0] == l.points[1] {
                return Err(c.err(
                    format!("{path}.points"),
                    "a rigid link needs two different points",
                ));
            }
        }
        for (i, j) in self.joints.iter().enumerate() {
            match j {
                Joint::Revolute { points, axis, .. } => {
                    let path = format!("joints[{i}].revolute");
                    let a = c.point(self, &format!("{path}.points[0]"), points[0])?;
                    let b = c.point(self, &format!("{path}.points[1]"), points[1])?;
                    if points[0] == points[1] {
                        return Err(c.err(
                            format!("{path}.points"),
                            "a joint needs two different points (one on each body)",
                        ));
                    }
                    if (a - b).norm() > tol {
                        return Err(c.err(
                            format!("{path}.points"),
                            format!(
                                "the joint's points {points:?} must coincide, but are {:.6e} m apart",
                                (a - b).norm()
                            ),
                        ));
                    }
                    c.direction(&format!("{path}.axis"), axis)?;
                }
            }
        }
        for (i, s) in self.supports.iter().enumerate() {
            let path = format!("supports[{i}]");
            match &s.at {
                NodeSelector::Point(p) => {
                    c.point(self, &format!("{path}.at.point"), *p)?;
                }
                NodeSelector::Line([p, q]) => {
                    let a = c.point(self, &format!("{path}.at.line[0]"), *p)?;
                    let b = c.point(self, &format!("{path}.at.line[1]"), *q)?;
                    if (a - b).norm() <= tol {
                        return Err(
                            c.err(format!("{path}.at.line"), "the line's two points coincide")
                        );
                    }
                }
                NodeSelector::All => {}
            }
            if s.fixed.is_empty() {
                return Err(c.err(
                    format!("{path}.fixed"),
                    "lists no DOF: give some of ux, uy, uz, rx, ry, rz",
                ));
            }
        }
        super::damping::validate_damping(self, file)?;
        if let Some(m) = self.modes {
            if m == 0 || m > MAX_MODES {
                return Err(c.err(
                    "modes",
                    format!("must be between 1 and {MAX_MODES}, found {m}"),
                ));
            }
        }
        super::loads::validate(self, file)?;
        super::harmonic::validate(self, file)?;
        if self.actuator.is_none() {
            let stiff_parts: std::collections::BTreeSet<String> = (self.beams.iter().map(|b| {
                b.part
                    .clone()
                    .unwrap_or(crate::modal::energy::UNNAMED_BEAMS.into())
            }))
            .chain(self.shells.iter().map(|s| {
                s.part
                    .clone()
                    .unwrap_or(crate::modal::energy::UNNAMED_SHELLS.into())
            }))
            .chain(self.springs.iter().map(|s| {
                s.part
                    .clone()
                    .unwrap_or(crate::modal::energy::UNNAMED_SPRINGS.into())
            }))
            .collect();
            super::damping::check_part_names(self, &stiff_parts, file)?;
            let parts: std::collections::BTreeSet<&str> = (self.beams.iter().map(|b| &b.part))
                .chain(self.shells.iter().map(|s| &s.part))
                .chain(self.springs.iter().map(|s| &s.part))
                .filter_map(|p| p.as_deref())
                .collect();
            for (i, joint) in self.compliant_joints.iter().enumerate() {
                if !parts.contains(joint.as_str()) {
                    let known: Vec<&str> = parts.iter().copied().collect();
                    return Err(c.err(
                        format!("compliant_joints[{i}]"),
                        format!(
                            "names no part of the design: found {joint:?}, the parts are {known:?} (set `part` on beams, shells or springs)"
                        ),
                    ));
                }
            }
        }
        super::prestress::validate(self, file)?;
        Ok(())
    }
}

fn names<'a>(keys: impl Iterator<Item = &'a String>) -> String {
    let list: Vec<&str> = keys.map(String::as_str).collect();
    if list.is_empty() {
        "none".to_string()
    } else {
        list.join(", ")
    }
}

/// A patch must be a planar, strictly convex quadrilateral with four distinct corners.
fn check_patch_geometry(
    c: &Checker<'_>,
    path: &str,
    corners: &[Vector3<f64>; 4],
    indices: [usize; 4],
    tol: f64,
) -> Result<(), Error> {
    for a in 0..4 {
        for b in (a + 1)..4 {
            if (corners[a] - corners[b]).norm() <= tol {
                return Err(c.err(
                    format!("{path}.points"),
                    format!(
                        "corners {a} and {b} (points {} and {}) coincide: the patch is degenerate",
                        indices[a], indices[b]
                    ),
                ));
            }
        }
    }
    let normal = (corners[2] - corners[0]).cross(&(corners[3] - corners[1]));
    let mean_edge = (0..4)
        .map(|k| (corners[(k + 1) % 4] - corners[k]).norm())
        .sum::<f64>()
        / 4.0;
    if normal.norm() <= 1e-12 * mean_edge * mean_edge {
        return Err(c.err(
            format!("{path}.points"),
            "the patch has no net area: its corners are collinear, or listed out of order so the quadrilateral crosses itself (a bow-tie)",
        ));
    }
    let n = normal.normalize();
    let centroid = corners.iter().sum::<Vector3<f64>>() / 4.0;
    let warping = corners
        .iter()
        .map(|p| (p - centroid).dot(&n).abs())
        .fold(0.0, f64::max)
        / mean_edge;
    if warping > MAX_PATCH_WARPING {
        return Err(c.err(
            format!("{path}.points"),
            format!(
                "the patch is not planar: a corner lies {:.3e} mean edge lengths off its mean plane (limit {MAX_PATCH_WARPING:e}); split it into planar patches",
                warping
            ),
        ));
    }
    for k in 0..4 {
        let prev = corners[(k + 3) % 4];
        let here = corners[k];
        let next = corners[(k + 1) % 4];
        let turn = (here - prev).cross(&(next - here)).dot(&n);
        if turn <= 1e-9 * mean_edge * mean_edge {
            return Err(c.err(
                format!("{path}.points"),
                format!(
                    "the patch is not a convex quadrilateral at corner {k} (point {}): list the corners in order around the patch",
                    indices[k]
                ),
            ));
        }
    }
    Ok(())
}
