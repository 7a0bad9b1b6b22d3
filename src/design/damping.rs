//! Damping input: global Rayleigh damping, hysteretic loss factors per material or per part,
//! viscous dashpots and rotational dampers on revolute joints.
//!
//! Every source is optional and they add up:
//! - `damping.rayleigh` (`C = αM + βK`, α in 1/s, β in s) or `damping.ratios` (two
//!   frequency–ratio anchors from which α and β follow, Chopra §11.4): proportional damping.
//! - `loss_factor` η on a material, or on a part in `damping.parts` (a part's value replaces its
//!   materials' on that part): structural (hysteretic) damping, the element stiffness taken as
//!   `Kₑ(1 + iη)` (ANSYS `MP,DMPR`, Nastran `GE`, Abaqus structural damping).
//! - `dampers`: viscous dashpots laid out like springs — one point to ground or two points —
//!   with the force `c n·(u̇₂ − u̇₁)` along `translation_axis` (N·s/m) or the moment about
//!   `rotation_axis` (N·m·s/rad), `u₂ = 0` for a grounded damper.
//! - `damping` on a revolute joint: a rotational dashpot (N·m·s/rad) on the relative rotation of
//!   the joint's two points about the joint axis.
//! - `damping.component_modes`: modal damping of a flexible body (one part or several), as a
//!   multibody code damps it — each of the body's own modes at a constant `ratio` or at the
//!   ratio of the frequency `bands` it falls in (ADAMS's default: 1 % below 100 Hz, 10 % below
//!   1 kHz, 100 % above). The body's modes, its interface and the damping matrix are described in
//!   [`crate::assembly::component_modes`].
//!
//! The two forms of earlier designs, `{"rayleigh": {…}}` and `{"ratios": […]}` alone, are the
//! same object with one key, so they parse and serialise exactly as before. Loss factors, joint
//! dampers and dashpots make the damping non-proportional; [`non_proportional_sources`] names
//! them (the modal analysis then computes complex modes, see [`crate::modal::complex`]).
//! References: docs/references.md ("Damping beyond Rayleigh").

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::{Design, Joint};
use crate::error::Error;

/// Largest loss factor accepted (exclusive). η is the energy dissipated per cycle over 2π
/// times the peak stored energy; polymers near their glass transition reach about 1–2.
pub const MAX_LOSS_FACTOR: f64 = 10.0;

/// Largest modal damping ratio accepted (inclusive; 1 is critical).
pub const MAX_DAMPING_RATIO: f64 = 10.0;

/// The `damping` object of a design.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Damping {
    /// Rayleigh coefficients given directly: α in 1/s, β in s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rayleigh: Option<RayleighSpec>,
    /// Two (frequency, damping ratio) anchors from which the Rayleigh α and β are solved.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ratios: Option<Vec<DampingAnchor>>,
    /// Hysteretic loss factors per part (replacing the materials' `loss_factor` on that part).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub parts: Vec<PartLossFactor>,
    /// Component modal damping of flexible bodies ([`ComponentModes`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub component_modes: Vec<ComponentModes>,
}

/// Modal damping of one flexible body: the modes of the body on its own (free interfaces to
/// the rest, its supports kept; [`crate::assembly::component_modes`]) each damped at `ratio`,
/// or at the ratio of the first of the `bands` whose `below_hz` exceeds the mode's frequency.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ComponentModes {
    /// The part that is the body (`part` of beams, shells, springs and point masses).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub part: Option<String>,
    /// Several parts forming one body (e.g. a wing's spar, battens and membrane).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub parts: Vec<String>,
    /// One damping ratio (fraction of critical, in [0, 10]) for every mode of the body.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ratio: Option<f64>,
    /// Ratios by the body modes' frequency, ascending in `below_hz`; the last band has no
    /// `below_hz` and holds every mode above the one before.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub bands: Vec<ModalDampingBand>,
}

/// One frequency band of [`ComponentModes::bands`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ModalDampingBand {
    /// Upper end of the band (exclusive), Hz of the body's own modes; absent on the last band.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub below_hz: Option<f64>,
    /// Damping ratio of the body modes in the band (fraction of critical).
    pub ratio: f64,
}

impl ComponentModes {
    /// The part names of the body.
    pub fn part_names(&self) -> Vec<&str> {
        self.part
            .iter()
            .map(String::as_str)
            .chain(self.parts.iter().map(String::as_str))
            .collect()
    }

    /// The damping ratio of a body mode of frequency `frequency_hz`.
    pub fn ratio_at(&self, frequency_hz: f64) -> f64 {
        if let Some(r) = self.ratio {
            return r;
        }
        self.bands
            .iter()
            .find(|b| b.below_hz.map_or(true, |f| frequency_hz < f))
            .map_or(0.0, |b| b.ratio)
    }

    /// Whether any of its ratios is positive.
    fn damps(&self) -> bool {
        self.ratio.is_some_and(|r| r > 0.0) || self.bands.iter().any(|b| b.ratio > 0.0)
    }
}

/// Rayleigh damping `C = αM + βK`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RayleighSpec {
    /// Mass-proportional coefficient α, 1/s.
    pub alpha: f64,
    /// Stiffness-proportional coefficient β, s.
    pub beta: f64,
}

/// A damping ratio required at a frequency.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DampingAnchor {
    /// Frequency in Hz.
    pub frequency_hz: f64,
    /// Damping ratio ζ (fraction of critical, e.g. 0.02).
    pub ratio: f64,
}

/// A hysteretic loss factor on every element (beam, shell, spring) of a part.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PartLossFactor {
    /// Part name (`part` of beams, shells and springs; "beams", "shells", "springs" for the
    /// unnamed ones).
    pub part: String,
    /// Loss factor η (dimensionless, in [0, 10)); ζ ≈ η/2 for a mode straining only this part.
    pub loss_factor: f64,
}

/// A viscous dashpot: the force `c n·(u̇₂ − u̇₁)` along a unit direction n, `u₂ = 0` when only
/// one point is given (a damper to ground).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Damper {
    /// One point (damper to ground) or two distinct points.
    pub points: Vec<usize>,
    /// Coefficient c: N·s/m for a translational damper, N·m·s/rad for a rotational one.
    pub coefficient: f64,
    /// Direction of a translational damper.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub translation_axis: Option<[f64; 3]>,
    /// Axis of a rotational damper.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotation_axis: Option<[f64; 3]>,
}

impl Damper {
    /// The unit direction and the offset of the DOFs it acts on within a node (0: translations,
    /// 3: rotations); `None` when it has no axis (refused by validation).
    pub fn axis_and_offset(&self) -> Option<(nalgebra::Vector3<f64>, usize)> {
        let (axis, offset) = match (&self.translation_axis, &self.rotation_axis) {
            (Some(a), None) => (a, 0),
            (None, Some(a)) => (a, 3),
            _ => return None,
        };
        let v = nalgebra::Vector3::new(axis[0], axis[1], axis[2]);
        (v.norm() > 0.0).then(|| (v.normalize(), offset))
    }
}

/// The design features that make damping non-proportional, by key path (`dampers[0]`,
/// `joints[2].revolute.damping`, `materials.pet.loss_factor`, `damping.parts[0]`), in file
/// order. Zero coefficients count as absent.
pub fn non_proportional_sources(design: &Design) -> Vec<String> {
    let mut out = Vec::new();
    for (name, m) in &design.materials {
        if m.loss_factor.is_some_and(|eta| eta > 0.0) {
            out.push(format!("materials.{name}.loss_factor"));
        }
    }
    if let Some(d) = &design.damping {
        for (i, p) in d.parts.iter().enumerate() {
            if p.loss_factor > 0.0 {
                out.push(format!("damping.parts[{i}]"));
            }
        }
        for (i, c) in d.component_modes.iter().enumerate() {
            if c.damps() {
                out.push(format!("damping.component_modes[{i}]"));
            }
        }
    }
    for (i, d) in design.dampers.iter().enumerate() {
        if d.coefficient > 0.0 {
            out.push(format!("dampers[{i}]"));
        }
    }
    for (i, j) in design.joints.iter().enumerate() {
        match j {
            Joint::Revolute { damping, .. } => {
                if damping.is_some_and(|c| c > 0.0) {
                    out.push(format!("joints[{i}].revolute.damping"));
                }
            }
        }
    }
    out
}

fn err(file: &str, path: impl Into<String>, message: impl Into<String>) -> Error {
    Error::invalid(file, path, message)
}

/// A loss factor in [0, MAX_LOSS_FACTOR).
pub(crate) fn check_loss_factor(file: &str, path: &str, eta: f64) -> Result<(), Error> {
    if eta.is_finite() && (0.0..MAX_LOSS_FACTOR).contains(&eta) {
        Ok(())
    } else {
        Err(err(
            file,
            path,
            format!("a loss factor must lie in [0, {MAX_LOSS_FACTOR}), found {eta}"),
        ))
    }
}

/// Checks of the damping sources that need no mesh. Part names are checked by
/// [`check_part_names`] on designs with explicit geometry.
pub(crate) fn validate_damping(design: &Design, file: &str) -> Result<(), Error> {
    for (name, m) in &design.materials {
        if let Some(eta) = m.loss_factor {
            check_loss_factor(file, &format!("materials.{name}.loss_factor"), eta)?;
        }
    }
    if let Some(d) = &design.damping {
        validate_object(design, d, file)?;
    }
    let constant = |path: &str, value: f64| -> Result<(), Error> {
        let max = super::validate::MAX_MATERIAL_CONSTANT;
        if !(value.is_finite() && value > 0.0) {
            return Err(err(
                file,
                path,
                format!("must be a positive finite damping coefficient, found {value}"),
            ));
        }
        if !(1.0 / max..=max).contains(&value) {
            return Err(err(
                file,
                path,
                format!(
                    "{value:e} is outside [{:e}, {max:e}] (SI): the damping matrix would leave double range",
                    1.0 / max
                ),
            ));
        }
        Ok(())
    };
    for (i, d) in design.dampers.iter().enumerate() {
        let path = format!("dampers[{i}]");
        if d.points.is_empty() || d.points.len() > 2 {
            return Err(err(
                file,
                format!("{path}.points"),
                format!(
                    "needs one point (damper to ground) or two, found {}",
                    d.points.len()
                ),
            ));
        }
        for (k, &p) in d.points.iter().enumerate() {
            if p >= design.points.len() {
                return Err(err(
                    file,
                    format!("{path}.points[{k}]"),
                    format!(
                        "point index {p} is out of range (the design has {} points)",
                        design.points.len()
                    ),
                ));
            }
        }
        if d.points.len() == 2 && d.points[0] == d.points[1] {
            return Err(err(
                file,
                format!("{path}.points"),
                "the two points of a damper must differ",
            ));
        }
        constant(&format!("{path}.coefficient"), d.coefficient)?;
        let (key, axis) = match (&d.translation_axis, &d.rotation_axis) {
            (Some(a), None) => ("translation_axis", a),
            (None, Some(a)) => ("rotation_axis", a),
            _ => {
                return Err(err(
                    file,
                    path,
                    "give exactly one of translation_axis or rotation_axis",
                ))
            }
        };
        let n = nalgebra::Vector3::new(axis[0], axis[1], axis[2]);
        if !n.iter().all(|c| c.is_finite()) || n.norm() == 0.0 {
            return Err(err(
                file,
                format!("{path}.{key}"),
                format!("must be a non-zero finite direction vector, found {axis:?}"),
            ));
        }
    }
    for (i, j) in design.joints.iter().enumerate() {
        match j {
            Joint::Revolute {
                damping: Some(c), ..
            } => constant(&format!("joints[{i}].revolute.damping"), *c)?,
            Joint::Revolute { .. } => {}
        }
    }
    Ok(())
}

fn validate_object(design: &Design, d: &Damping, file: &str) -> Result<(), Error> {
    let non_negative = |path: &str, v: f64| {
        if v.is_finite() && v >= 0.0 {
            Ok(())
        } else {
            Err(err(
                file,
                path,
                format!("must be a non-negative finite number, found {v}"),
            ))
        }
    };
    match (&d.rayleigh, &d.ratios) {
        (Some(_), Some(_)) => {
            return Err(err(
                file,
                "damping",
                "give either rayleigh (α, β) or ratios (two anchors), not both",
            ))
        }
        (Some(r), None) => {
            non_negative("damping.rayleigh.alpha", r.alpha)?;
            non_negative("damping.rayleigh.beta", r.beta)?;
        }
        (None, Some(anchors)) => {
            if anchors.len() != 2 {
                return Err(err(
                    file,
                    "damping.ratios",
                    format!(
                        "needs exactly two {{frequency_hz, ratio}} anchors, found {}",
                        anchors.len()
                    ),
                ));
            }
            for (k, a) in anchors.iter().enumerate() {
                let path = format!("damping.ratios[{k}].frequency_hz");
                if !(a.frequency_hz.is_finite() && a.frequency_hz > 0.0) {
                    return Err(err(
                        file,
                        path,
                        format!("must be a positive finite number, found {}", a.frequency_hz),
                    ));
                }
                if !(a.ratio.is_finite() && (0.0..1.0).contains(&a.ratio)) {
                    return Err(err(
                        file,
                        format!("damping.ratios[{k}].ratio"),
                        format!(
                            "must be a fraction of critical damping in [0, 1), found {}",
                            a.ratio
                        ),
                    ));
                }
            }
            let (f0, f1) = (anchors[0].frequency_hz, anchors[1].frequency_hz);
            if (f0 - f1).abs() <= 1e-9 * f0.max(f1) {
                return Err(err(
                    file,
                    "damping.ratios",
                    format!("the two anchor frequencies must differ, found {f0} and {f1}"),
                ));
            }
            let r = crate::modal::rayleigh_coefficients(design.damping.as_ref());
            if !r.is_some_and(|r| r.alpha.is_finite() && r.beta.is_finite()) {
                return Err(err(
                    file,
                    "damping.ratios",
                    format!(
                        "the anchors ({f0} Hz, {f1} Hz) give non-finite Rayleigh coefficients: use frequencies of the modes of interest"
                    ),
                ));
            }
        }
        (None, None) => {}
    }
    for (i, p) in d.parts.iter().enumerate() {
        check_loss_factor(
            file,
            &format!("damping.parts[{i}].loss_factor"),
            p.loss_factor,
        )?;
        if let Some(k) = d.parts[..i].iter().position(|q| q.part == p.part) {
            return Err(err(
                file,
                format!("damping.parts[{i}].part"),
                format!(
                    "the part {:?} is already given in damping.parts[{k}]",
                    p.part
                ),
            ));
        }
    }
    for (i, c) in d.component_modes.iter().enumerate() {
        validate_component(d, i, c, file)?;
    }
    Ok(())
}

/// A damping ratio in [0, MAX_DAMPING_RATIO].
fn check_ratio(file: &str, path: &str, ratio: f64) -> Result<(), Error> {
    if ratio.is_finite() && (0.0..=MAX_DAMPING_RATIO).contains(&ratio) {
        Ok(())
    } else {
        Err(err(
            file,
            path,
            format!(
                "a damping ratio must be a finite fraction of critical in [0, {MAX_DAMPING_RATIO}], found {ratio}"
            ),
        ))
    }
}

fn validate_component(d: &Damping, i: usize, c: &ComponentModes, file: &str) -> Result<(), Error> {
    let path = format!("damping.component_modes[{i}]");
    match (&c.part, c.parts.is_empty()) {
        (Some(_), false) => {
            return Err(err(
                file,
                &path,
                "give part (one part) or parts (a list forming one body), not both",
            ))
        }
        (None, true) => {
            return Err(err(
                file,
                &path,
                "needs the part (or parts) whose modes are damped",
            ))
        }
        _ => {}
    }
    let names = c.part_names();
    for (k, name) in names.iter().enumerate() {
        let key = match &c.part {
            Some(_) => format!("{path}.part"),
            None => format!("{path}.parts[{k}]"),
        };
        if names[..k].contains(name) {
            return Err(err(file, key, format!("the part {name:?} is given twice")));
        }
        if let Some(j) = d.component_modes[..i]
            .iter()
            .position(|o| o.part_names().contains(name))
        {
            return Err(err(
                file,
                key,
                format!(
                    "the part {name:?} is already a body of damping.component_modes[{j}] (a part belongs to one body)"
                ),
            ));
        }
    }
    match (c.ratio, c.bands.is_empty()) {
        (Some(_), false) => {
            return Err(err(
                file,
                &path,
                "give either ratio (one ratio for every mode) or bands, not both",
            ))
        }
        (None, true) => {
            return Err(err(
                file,
                &path,
                "needs a ratio or frequency bands ([{below_hz, ratio}, …, {ratio}])",
            ))
        }
        (Some(r), true) => check_ratio(file, &format!("{path}.ratio"), r)?,
        (None, false) => {
            let last = c.bands.len() - 1;
            let mut previous: Option<f64> = None;
            for (k, b) in c.bands.iter().enumerate() {
                let key = format!("{path}.bands[{k}]");
                check_ratio(file, &format!("{key}.ratio"), b.ratio)?;
                match (b.below_hz, k == last) {
                    (Some(f), true) => {
                        return Err(err(
                            file,
                            format!("{key}.below_hz"),
                            format!(
                                "the last band is open-ended (it holds every mode above the band before it): remove its below_hz ({f})"
                            ),
                        ))
                    }
                    (None, false) => {
                        return Err(err(
                            file,
                            format!("{key}.below_hz"),
                            "only the last band may be open-ended: give below_hz",
                        ))
                    }
                    (Some(f), false) => {
                        if !(f.is_finite() && f > 0.0) {
                            return Err(err(
                                file,
                                format!("{key}.below_hz"),
                                format!("must be a positive finite frequency in Hz, found {f}"),
                            ));
                        }
                        if let Some(p) = previous.filter(|p| f <= *p) {
                            return Err(err(
                                file,
                                format!("{key}.below_hz"),
                                format!(
                                    "the bands must ascend in below_hz: {f} Hz does not exceed the band before ({p} Hz)"
                                ),
                            ));
                        }
                        previous = Some(f);
                    }
                    (None, true) => {}
                }
            }
        }
    }
    Ok(())
}

/// Every `damping.parts` entry must name a part that has beams, shells or springs (the only
/// features with stiffness to scale).
pub(crate) fn check_part_names(
    design: &Design,
    stiff_parts: &std::collections::BTreeSet<String>,
    file: &str,
) -> Result<(), Error> {
    let Some(d) = &design.damping else {
        return Ok(());
    };
    for (i, p) in d.parts.iter().enumerate() {
        if !stiff_parts.contains(&p.part) {
            let known: Vec<&str> = stiff_parts.iter().map(String::as_str).collect();
            return Err(err(
                file,
                format!("damping.parts[{i}].part"),
                format!(
                    "names no part with elements or springs: found {:?}, the parts are {known:?}",
                    p.part
                ),
            ));
        }
    }
    for (i, c) in d.component_modes.iter().enumerate() {
        for (k, name) in c.part_names().into_iter().enumerate() {
            if !stiff_parts.contains(name) {
                let known: Vec<&str> = stiff_parts.iter().map(String::as_str).collect();
                let key = match &c.part {
                    Some(_) => format!("damping.component_modes[{i}].part"),
                    None => format!("damping.component_modes[{i}].parts[{k}]"),
                };
                return Err(err(
                    file,
                    key,
                    format!(
                        "component modes need a part with elements or springs: found {name:?}, the parts are {known:?}"
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The loss factor of the elements of `part` made of `material` (`None` for springs): the
/// part's own value if `damping.parts` gives one, else the material's, else 0.
pub fn loss_factor_of(design: &Design, part: &str, material: Option<&str>) -> f64 {
    if let Some(p) = design
        .damping
        .as_ref()
        .and_then(|d| d.parts.iter().find(|p| p.part == part))
    {
        return p.loss_factor;
    }
    material
        .and_then(|m| design.materials.get(m))
        .and_then(|m| m.loss_factor)
        .unwrap_or(0.0)
}
