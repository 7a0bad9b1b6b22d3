//! Requirements of the actuator optimisation: what the actuator must do (time ratio, flapping
//! amplitude, transmission-angle band, flapping frequency), the search box, and the structural
//! template that dresses the chosen designs; parsing, validation with key paths, and
//! plausibility warnings for values that look like unit slips.

use std::collections::BTreeMap;
use std::path::Path;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::design::actuator::{
    ActuatorLinks, ActuatorSpec, CompliantSegment, Drive, SegmentModel, Wing,
};
use crate::design::{Damping, Design, SectionSpec};
use crate::error::Error;
use crate::material::Isotropic;
use crate::mechanism::PrbmSegment;

use super::structural::{StructuralPlan, StructuralRequirements};

fn default_frequency() -> f64 {
    crate::mechanism::DEFAULT_FLAPPING_FREQUENCY_HZ
}

fn default_band() -> [f64; 2] {
    [45.0, 135.0]
}

/// What the actuator must do, the search box, and the structure that dresses the result
/// (SI units, angles in degrees).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Requirements {
    /// Name of the study: the default report directory is `reports/optimize-<name>/` and the
    /// generated designs are named `<name>-baseline`, `<name>-compromise`, `<name>-front-NNN`.
    pub name: String,
    /// Required time ratio K = forward-stroke time / return-stroke time (> 0; K = 1.1 gives a
    /// crank angle of 8.571° between the limit positions).
    pub time_ratio: f64,
    /// Admissible |K − K_req| (> 0).
    pub time_ratio_tolerance: f64,
    /// Required flapping amplitude: the rocker swing ψ peak to peak, degrees, in (0, 180).
    pub flapping_amplitude_deg: f64,
    /// Admissible |ψ − ψ_req|, degrees (> 0).
    pub flapping_amplitude_tolerance_deg: f64,
    /// Hold K and ψ exactly at `time_ratio` and `flapping_amplitude_deg` (default false): the
    /// search then runs over the one-parameter family of crank-rockers with exactly that K
    /// and ψ (closed-form synthesis, parameterised by the crank ratio a/d within
    /// `bounds.crank_ratio`) and the segment length; b/d and c/d follow from the synthesis and
    /// a design whose b/d or c/d leaves its bounds is not evaluated. The tolerances then only
    /// scale the constraint report (the two constraints sit at −tolerance).
    #[serde(default)]
    pub hold_nominal: bool,
    /// Ground length d (fuselage pivot distance AD), m.
    pub ground: f64,
    /// Flapping frequency, Hz (default 4.5): the crank turns once per wing beat.
    #[serde(default = "default_frequency")]
    pub flapping_frequency_hz: f64,
    /// Admissible transmission angle band `[μ_lo, μ_hi]` over the whole crank turn, degrees
    /// (default `[45, 135]`), with 0 < μ_lo < 90 < μ_hi < 180.
    #[serde(default = "default_band")]
    pub transmission_angle_band_deg: [f64; 2],
    /// The search box.
    pub bounds: DesignBounds,
    /// Materials, sections, wing, drive and damping of the generated designs.
    pub template: ActuatorTemplate,
    /// Constraints and objectives over the structural analysis of every design (modal
    /// frequencies, resonance margin, damping ratios, the compliant segment's stress); see
    /// [`super::structural`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub structural: Option<StructuralRequirements>,
    /// The NSGA-II run this study is meant for (absent: pop 100 × 100 generations, as in the
    /// study); `--population` and `--generations` on the command line override it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub search: Option<SearchSettings>,
}

/// The population and generation count a requirements file recommends: a study with cycle
/// quantities (about half a second per evaluated design) is meant for a small population.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SearchSettings {
    /// Population size (even, ≥ 4; default 100).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub population: Option<usize>,
    /// Number of generations (default 100).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub generations: Option<usize>,
}

/// Plausibility band of the ground length d, m: flapping-wing linkages of bird- and bat-scale
/// vehicles (wings of 0.3–2 m, docs/references.md) have pivots a few mm to ~100 mm apart; a
/// value outside 2 mm – 0.5 m is most likely a unit slip (`"ground": 30` meant in mm).
pub const PLAUSIBLE_GROUND_M: [f64; 2] = [0.002, 0.5];
/// Plausibility band of the compliant segment's length bounds, m (a spring-steel or polymer
/// flexure of 0.5 mm – 0.5 m).
pub const PLAUSIBLE_SEGMENT_LENGTH_M: [f64; 2] = [0.0005, 0.5];
/// Plausibility band of the flapping frequency, Hz: bird-scale robots flap at 2–11 Hz
/// (docs/references.md); the band leaves a factor of about 5 either side. Insect-scale
/// vehicles (~100 Hz) get the warning and may ignore it.
pub const PLAUSIBLE_FLAPPING_FREQUENCY_HZ: [f64; 2] = [0.5, 60.0];
/// Largest plausible ratio between the segment's length bounds and the ground length (either
/// way): a segment 20× longer or shorter than the pivot distance points at mixed units.
pub const PLAUSIBLE_SEGMENT_TO_GROUND_RATIO: f64 = 20.0;

/// Bounds `[lower, upper]` of the decision variables.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DesignBounds {
    /// Crank over ground, a/d.
    pub crank_ratio: [f64; 2],
    /// Coupler over ground, b/d.
    pub coupler_ratio: [f64; 2],
    /// Rocker over ground, c/d.
    pub rocker_ratio: [f64; 2],
    /// Compliant segment length L, m.
    pub segment_length: [f64; 2],
}

impl DesignBounds {
    fn as_pairs(&self) -> [(&'static str, [f64; 2]); 4] {
        [
            ("crank_ratio", self.crank_ratio),
            ("coupler_ratio", self.coupler_ratio),
            ("rocker_ratio", self.rocker_ratio),
            ("segment_length", self.segment_length),
        ]
    }
}

/// The structure of the generated actuator designs: everything of an actuator design file
/// except the link lengths and the segment length, which the optimisation chooses.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ActuatorTemplate {
    /// Named materials (as in a design file).
    pub materials: BTreeMap<String, Isotropic>,
    /// Named sections (as in a design file).
    pub sections: BTreeMap<String, SectionSpec>,
    /// Crank angle at which the designs are meshed, degrees (default 0).
    #[serde(default)]
    pub crank_angle_deg: f64,
    /// Sections, materials and element counts of crank, coupler and rocker.
    pub links: ActuatorLinks,
    /// The compliant segment without its length (required: its length is a decision
    /// variable and its stress a constraint).
    pub compliant_segment: SegmentTemplate,
    /// The wing; absent: the rocker alone (as in an actuator design).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wing: Option<Wing>,
    /// The gear train holding the crank.
    #[serde(default)]
    pub drive: Drive,
    /// Rayleigh damping of the designs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<Damping>,
    /// Modes computed by `analyze` (default 6).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub modes: Option<usize>,
}

/// The compliant segment of the template: [`CompliantSegment`] without its length, which is a
/// decision variable. (A separate type because serde's `flatten` cannot be combined with
/// `deny_unknown_fields`; the defaults are the design's.)
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SegmentTemplate {
    /// Section name (in-plane bending uses its `iz`, the stress its `extreme_fibre_y`).
    pub section: String,
    /// Material name; it must give an `allowable_stress` (the stress constraint).
    pub material: String,
    /// Characteristic radius factor γ in (0, 1] (default 0.85).
    #[serde(default = "crate::mechanism::prbm::default_gamma")]
    pub gamma: f64,
    /// Stiffness coefficient K_Θ (default 2.65).
    #[serde(default = "crate::mechanism::prbm::default_stiffness_coefficient")]
    pub stiffness_coefficient: f64,
    /// FE representation (default "prbm").
    #[serde(default)]
    pub model: SegmentModel,
    /// Beam elements when `model` is "beam" (default 8).
    #[serde(default = "crate::design::actuator::default_segment_elements")]
    pub elements: usize,
}

/// Whether a name is usable as a report directory and design name (the rule of
/// `Design::validate`).
fn is_valid_name(name: &str) -> bool {
    !name.trim().is_empty()
        && !name.starts_with('.')
        && name
            .chars()
            .all(|ch| ch.is_ascii_alphanumeric() || "-_.+".contains(ch))
}

impl Requirements {
    /// Parses requirements from JSON text (unknown keys are errors) and validates them. `file`
    /// names the source in error messages.
    pub fn from_json_str(text: &str, file: &str) -> Result<Self, Error> {
        let requirements: Requirements = crate::design::parse_json(text, file)?;
        requirements.validate(file)?;
        Ok(requirements)
    }

    /// Reads, parses and validates a requirements file.
    pub fn load(path: &Path) -> Result<Self, Error> {
        let file = path.display().to_string();
        Self::from_json_str(&crate::design::read_text(path)?, &file)
    }

    /// Checks every value and reference; the error names the file and the key path of the first
    /// bad one (`bounds.crank_ratio`, `template.compliant_segment.material`, ...).
    pub fn validate(&self, file: &str) -> Result<(), Error> {
        let err = |path: &str, message: String| Error::invalid(file, path, message);
        let positive = |path: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(err(
                    path,
                    format!("must be a positive finite number, found {v}"),
                ))
            }
        };
        if !is_valid_name(&self.name) {
            return Err(err(
                "name",
                format!(
                    "names the report directory and the generated designs, so it may contain only letters, digits and - _ . + (and not start with '.'), found {:?}",
                    self.name
                ),
            ));
        }
        positive("time_ratio", self.time_ratio)?;
        positive("time_ratio_tolerance", self.time_ratio_tolerance)?;
        let psi = self.flapping_amplitude_deg;
        if !(psi.is_finite() && psi > 0.0 && psi < 180.0) {
            return Err(err(
                "flapping_amplitude_deg",
                format!("must lie in (0, 180) degrees, found {psi}"),
            ));
        }
        positive(
            "flapping_amplitude_tolerance_deg",
            self.flapping_amplitude_tolerance_deg,
        )?;
        positive("ground", self.ground)?;
        positive("flapping_frequency_hz", self.flapping_frequency_hz)?;
        let max_hz = crate::design::MAX_FLAPPING_FREQUENCY_HZ;
        if self.flapping_frequency_hz > max_hz {
            return Err(err(
                "flapping_frequency_hz",
                format!(
                    "must be at most {max_hz:e} Hz, found {}",
                    self.flapping_frequency_hz
                ),
            ));
        }
        let [lo, hi] = self.transmission_angle_band_deg;
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo < 90.0 && hi > 90.0 && hi < 180.0) {
            return Err(err(
                "transmission_angle_band_deg",
                format!("must be [lo, hi] with 0 < lo < 90 < hi < 180 degrees, found [{lo}, {hi}]"),
            ));
        }
        for (key, [lower, upper]) in self.bounds.as_pairs() {
            if !(lower.is_finite() && upper.is_finite() && lower > 0.0 && lower <= upper) {
                return Err(err(
                    &format!("bounds.{key}"),
                    format!(
                        "must be [lower, upper] with 0 < lower <= upper, both finite, found [{lower}, {upper}]"
                    ),
                ));
            }
        }
        self.template.validate(file)?;
        if self.template.wing.is_none()
            && self
                .structural
                .as_ref()
                .is_some_and(|st| st.cycle.wing_elements.is_some())
        {
            return Err(err(
                "structural.cycle.wing_elements",
                "the template has no wing (`template.wing` is absent), so there is no wing mesh to coarsen: remove `wing_elements`".into(),
            ));
        }
        self.structural_plan(file)?;
        if let Some(search) = &self.search {
            let settings = crate::optimize::Nsga2Settings {
                population: search.population.unwrap_or(100),
                generations: search.generations.unwrap_or(100),
                ..Default::default()
            };
            if let Err(crate::optimize::OptimizeError::InvalidSetting { field, reason }) =
                settings.validate()
            {
                return Err(err(&format!("search.{field}"), reason));
            }
        }
        // Materials, sections, damping and modes as a design file checks them, with the key
        // paths re-rooted at `template`.
        let lower = self.bounds.as_pairs().map(|(_, [lo, _])| lo);
        match self.design_for(lower, "template").validate(file) {
            Err(Error::Invalid {
                file,
                path,
                message,
            }) => Err(Error::Invalid {
                file,
                path: format!("template.{path}"),
                message,
            }),
            other => other,
        }
    }

    /// The resolved `structural` section (`None` without one); errors name its keys.
    pub fn structural_plan(&self, file: &str) -> Result<Option<StructuralPlan>, Error> {
        let Some(section) = &self.structural else {
            return Ok(None);
        };
        let seg = &self.template.compliant_segment;
        let allowable = self
            .template
            .materials
            .get(&seg.material)
            .and_then(|m| m.allowable_stress);
        let lower = self.bounds.as_pairs().map(|(_, [lo, _])| lo);
        let design = self.design_for(lower, "template");
        let sources = crate::design::damping::non_proportional_sources(&design);
        section
            .plan(file, allowable, &seg.material, &sources)
            .map(Some)
    }

    /// Warnings for values that are valid but implausible for a flapping-wing actuator (most
    /// likely a unit slip), each starting with the key it concerns; see the `PLAUSIBLE_*`
    /// bands. The requirements should be valid.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        let band = |key: &str,
                    value: f64,
                    [lo, hi]: [f64; 2],
                    unit: &str,
                    out: &mut Vec<String>| {
            if value < lo || value > hi {
                out.push(format!(
                    "{key}: {value} {unit} lies outside the plausible {lo}–{hi} {unit} of a flapping-wing actuator (SI units: lengths in m, frequencies in Hz); check for a unit slip"
                ));
            }
        };
        band("ground", self.ground, PLAUSIBLE_GROUND_M, "m", &mut out);
        let [l_lo, l_hi] = self.bounds.segment_length;
        band(
            "bounds.segment_length[0]",
            l_lo,
            PLAUSIBLE_SEGMENT_LENGTH_M,
            "m",
            &mut out,
        );
        band(
            "bounds.segment_length[1]",
            l_hi,
            PLAUSIBLE_SEGMENT_LENGTH_M,
            "m",
            &mut out,
        );
        let r = PLAUSIBLE_SEGMENT_TO_GROUND_RATIO;
        if l_hi > r * self.ground || l_lo * r < self.ground {
            out.push(format!(
                "bounds.segment_length: [{l_lo}, {l_hi}] m against a ground length of {} m differs by more than {r}×: are both in m?",
                self.ground
            ));
        }
        band(
            "flapping_frequency_hz",
            self.flapping_frequency_hz,
            PLAUSIBLE_FLAPPING_FREQUENCY_HZ,
            "Hz",
            &mut out,
        );
        if let Some(structural) = &self.structural {
            let cycle = structural
                .constraints
                .iter()
                .map(|c| c.quantity)
                .chain(structural.objectives.iter().map(|o| o.quantity))
                .any(|q| q.is_cycle());
            if cycle {
                out.extend(structural.cycle.warnings());
            }
        }
        out
    }

    /// The design generated for `x = [a/d, b/d, c/d, L]`, named `name`: the template with the
    /// link lengths `a, b, c` = ratios × `ground` and the segment length `L`.
    pub fn design_for(&self, x: [f64; 4], name: &str) -> Design {
        let d = self.ground;
        let t = &self.template;
        let seg = &t.compliant_segment;
        Design {
            name: name.to_string(),
            units: Some("SI".to_string()),
            materials: t.materials.clone(),
            sections: t.sections.clone(),
            points: Vec::new(),
            beams: Vec::new(),
            shells: Vec::new(),
            point_masses: Vec::new(),
            springs: Vec::new(),
            rigid_links: Vec::new(),
            joints: Vec::new(),
            supports: Vec::new(),
            damping: t.damping.clone(),
            dampers: Vec::new(),
            modes: t.modes,
            compliant_joints: Vec::new(),
            loads: None,
            harmonic: None,
            prestress: None,
            mesh_files: Vec::new(),
            actuator: Some(ActuatorSpec {
                crank: x[0] * d,
                coupler: x[1] * d,
                rocker: x[2] * d,
                ground: d,
                crank_angle_deg: t.crank_angle_deg,
                flapping_frequency_hz: self.flapping_frequency_hz,
                unstressed_rocker_angle_deg: None,
                links: t.links.clone(),
                compliant_segment: Some(CompliantSegment {
                    length: x[3],
                    section: seg.section.clone(),
                    material: seg.material.clone(),
                    gamma: seg.gamma,
                    stiffness_coefficient: seg.stiffness_coefficient,
                    model: seg.model,
                    elements: seg.elements,
                    loss_factor: None,
                }),
                wing: t.wing.clone(),
                drive: t.drive.clone(),
                aerodynamics: None,
                payloads: Vec::new(),
            }),
        }
    }

    /// The PRBM segment of the template with length `length` (E, I, c and σ_allow from the
    /// template's section and material). The template must be valid.
    pub(super) fn segment(&self, length: f64, file: &str) -> Result<PrbmSegment, Error> {
        let seg = &self.template.compliant_segment;
        let path = "template.compliant_segment";
        let material = self.template.materials.get(&seg.material).ok_or_else(|| {
            Error::invalid(
                file,
                format!("{path}.material"),
                format!("no material named {:?}", seg.material),
            )
        })?;
        let section = self
            .template
            .sections
            .get(&seg.section)
            .ok_or_else(|| {
                Error::invalid(
                    file,
                    format!("{path}.section"),
                    format!("no section named {:?}", seg.section),
                )
            })?
            .properties(material.poisson_ratio)
            .map_err(|source| Error::Element {
                file: file.to_string(),
                path: format!("template.sections.{}", seg.section),
                source,
            })?;
        let segment = PrbmSegment {
            length,
            youngs_modulus: material.youngs_modulus,
            second_moment: section.iz,
            extreme_fibre: section.extreme_fibre_y,
            gamma: seg.gamma,
            stiffness_coefficient: seg.stiffness_coefficient,
            allowable_stress: material.allowable_stress,
        };
        segment.validate().map_err(|source| Error::Mechanism {
            file: file.to_string(),
            path: path.to_string(),
            source,
        })?;
        Ok(segment)
    }
}

impl ActuatorTemplate {
    /// Checks the template's own values and its references to materials and sections.
    fn validate(&self, file: &str) -> Result<(), Error> {
        let err = |path: String, message: String| Error::invalid(file, path, message);
        let names = |keys: Vec<&String>| {
            keys.iter()
                .map(|k| k.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        };
        let material = |path: &str, name: &str| {
            self.materials.get(name).ok_or_else(|| {
                err(
                    format!("template.{path}"),
                    format!(
                        "no material named {name:?} (defined: {})",
                        names(self.materials.keys().collect())
                    ),
                )
            })
        };
        let section = |path: &str, name: &str| {
            self.sections.get(name).ok_or_else(|| {
                err(
                    format!("template.{path}"),
                    format!(
                        "no section named {name:?} (defined: {})",
                        names(self.sections.keys().collect())
                    ),
                )
            })
        };
        for (path, link) in [
            ("links.crank", &self.links.crank),
            ("links.coupler", &self.links.coupler),
            ("links.rocker", &self.links.rocker),
        ] {
            section(&format!("{path}.section"), &link.section)?;
            material(&format!("{path}.material"), &link.material)?;
        }
        let seg = &self.compliant_segment;
        let seg_material = material("compliant_segment.material", &seg.material)?;
        section("compliant_segment.section", &seg.section)?;
        if !(seg.gamma.is_finite() && seg.gamma > 0.0 && seg.gamma <= 1.0) {
            return Err(err(
                "template.compliant_segment.gamma".into(),
                format!("must lie in (0, 1], found {}", seg.gamma),
            ));
        }
        if !(seg.stiffness_coefficient.is_finite() && seg.stiffness_coefficient > 0.0) {
            return Err(err(
                "template.compliant_segment.stiffness_coefficient".into(),
                format!(
                    "must be a positive finite number, found {}",
                    seg.stiffness_coefficient
                ),
            ));
        }
        if seg_material.allowable_stress.is_none() {
            return Err(err(
                format!("template.materials.{}.allowable_stress", seg.material),
                "the compliant segment's material needs an allowable stress: the optimisation constrains the segment's bending stress".into(),
            ));
        }
        if let Some(wing) = &self.wing {
            material("wing.material", &wing.material)?;
            material("wing.spar_material", &wing.spar_material)?;
            section("wing.spar_section", &wing.spar_section)?;
            if let Some(b) = &wing.battens {
                section("wing.battens.section", &b.section)?;
                material("wing.battens.material", &b.material)?;
            }
        }
        if !self.crank_angle_deg.is_finite() {
            return Err(err(
                "template.crank_angle_deg".into(),
                format!("must be finite, found {}", self.crank_angle_deg),
            ));
        }
        // The segment's section must give the bending properties the PRBM needs.
        let props = self.sections[&seg.section]
            .properties(seg_material.poisson_ratio)
            .map_err(|source| Error::Element {
                file: file.to_string(),
                path: format!("template.sections.{}", seg.section),
                source,
            })?;
        if !(props.iz > 0.0 && props.extreme_fibre_y > 0.0) {
            return Err(err(
                format!("template.sections.{}", seg.section),
                "the compliant segment's section needs a positive iz and extreme-fibre distance (a `general` section gives none: use a rectangle, circle or tube)".into(),
            ));
        }
        Ok(())
    }
}
