//! Shared helpers of the end-to-end tests: a small builder for design JSON, the analysis
//! pipeline in one call, closed-form beam frequencies and a classifier of beam mode shapes.
//!
//! Designs are built as JSON text and go through `Design::from_json_str`, exactly the path a
//! design file takes, so the tests exercise parsing and validation too.

#![allow(dead_code)]

pub mod ccx;

use std::f64::consts::PI;

use flapmodal::design::Design;
use flapmodal::modal::{self, AnalysisOptions, ModalAnalysis, Mode, ModeKind};
use flapmodal::solve::SolverChoice;
use serde_json::{json, Value};

/// Structural steel as in references.md's beam example: E 210 GPa, ν 0.3, ρ 7850 kg/m³.
pub const STEEL_E: f64 = 210e9;
pub const STEEL_NU: f64 = 0.3;
pub const STEEL_RHO: f64 = 7850.0;

/// A design under construction, kept as a JSON value.
#[derive(Debug, Clone)]
pub struct Builder {
    pub v: Value,
}

impl Builder {
    /// An empty design named `name` with the steel material `"steel"`.
    pub fn new(name: &str) -> Self {
        let mut b = Self {
            v: json!({
                "name": name,
                "units": "SI",
                "materials": {},
                "sections": {},
                "points": [],
                "beams": [],
                "shells": [],
                "point_masses": [],
                "springs": [],
                "rigid_links": [],
                "joints": [],
                "supports": []
            }),
        };
        b.material("steel", STEEL_E, STEEL_NU, STEEL_RHO);
        b
    }

    pub fn material(&mut self, name: &str, e: f64, nu: f64, rho: f64) -> &mut Self {
        self.v["materials"][name] =
            json!({"youngs_modulus": e, "poisson_ratio": nu, "density": rho});
        self
    }

    /// Rectangle `width` along local y, `height` along local z (m).
    pub fn rectangle(&mut self, name: &str, width: f64, height: f64) -> &mut Self {
        self.v["sections"][name] = json!({"rectangle": {"width": width, "height": height}});
        self
    }

    pub fn section(&mut self, name: &str, spec: Value) -> &mut Self {
        self.v["sections"][name] = spec;
        self
    }

    /// Adds a point, returns its index.
    pub fn point(&mut self, p: [f64; 3]) -> usize {
        let list = self.v["points"].as_array_mut().expect("points");
        list.push(json!(p));
        list.len() - 1
    }

    fn push(&mut self, key: &str, item: Value) -> &mut Self {
        self.v[key].as_array_mut().expect("list").push(item);
        self
    }

    pub fn beam(
        &mut self,
        a: usize,
        b: usize,
        section: &str,
        elements: usize,
        orientation: Option<[f64; 3]>,
    ) -> &mut Self {
        self.beam_of(a, b, section, "steel", elements, orientation)
    }

    pub fn beam_of(
        &mut self,
        a: usize,
        b: usize,
        section: &str,
        material: &str,
        elements: usize,
        orientation: Option<[f64; 3]>,
    ) -> &mut Self {
        let mut beam = json!({"points": [a, b], "section": section, "material": material,
                              "elements": elements});
        if let Some(o) = orientation {
            beam["orientation"] = json!(o);
        }
        self.push("beams", beam)
    }

    pub fn shell(
        &mut self,
        corners: [usize; 4],
        thickness: f64,
        material: &str,
        divisions: [usize; 2],
    ) -> &mut Self {
        self.push(
            "shells",
            json!({"points": corners, "thickness": thickness, "material": material,
                   "elements": divisions}),
        )
    }

    pub fn support_point(&mut self, p: usize, fixed: &[&str]) -> &mut Self {
        self.push("supports", json!({"at": {"point": p}, "fixed": fixed}))
    }

    pub fn support_line(&mut self, a: usize, b: usize, fixed: &[&str]) -> &mut Self {
        self.push("supports", json!({"at": {"line": [a, b]}, "fixed": fixed}))
    }

    pub fn support_all(&mut self, fixed: &[&str]) -> &mut Self {
        self.push("supports", json!({"at": "all", "fixed": fixed}))
    }

    pub fn revolute(&mut self, a: usize, b: usize, axis: [f64; 3]) -> &mut Self {
        self.push(
            "joints",
            json!({"revolute": {"points": [a, b], "axis": axis}}),
        )
    }

    pub fn rigid_link(&mut self, master: usize, slave: usize) -> &mut Self {
        self.push("rigid_links", json!({"points": [master, slave]}))
    }

    pub fn point_mass(&mut self, p: usize, mass: f64) -> &mut Self {
        self.push("point_masses", json!({"point": p, "mass": mass}))
    }

    /// A translational spring (`rotation == false`) or a rotational one along `axis`.
    pub fn spring(
        &mut self,
        points: &[usize],
        stiffness: f64,
        axis: [f64; 3],
        rotation: bool,
    ) -> &mut Self {
        let key = if rotation {
            "rotation_axis"
        } else {
            "translation_axis"
        };
        let mut s = json!({"points": points, "stiffness": stiffness});
        s[key] = json!(axis);
        self.push("springs", s)
    }

    pub fn damping(&mut self, d: Value) -> &mut Self {
        self.v["damping"] = d;
        self
    }

    pub fn modes(&mut self, n: usize) -> &mut Self {
        self.v["modes"] = json!(n);
        self
    }

    pub fn name(&self) -> String {
        self.v["name"].as_str().expect("name").to_string()
    }

    pub fn text(&self) -> String {
        serde_json::to_string_pretty(&self.v).expect("serialise")
    }

    /// Parses and validates through the public entry point.
    pub fn design(&self) -> Result<Design, flapmodal::Error> {
        Design::from_json_str(&self.text(), &format!("{}.json", self.name()))
    }
}

/// Parses `text` and runs the modal analysis with `options`.
pub fn analyze_text(
    text: &str,
    file: &str,
    options: &AnalysisOptions,
) -> Result<ModalAnalysis, flapmodal::Error> {
    let design = Design::from_json_str(text, file)?;
    modal::analyze(&design, file, options)
}

/// The whole pipeline for a builder; panics with the error message (tests only).
pub fn run(b: &Builder, modes: usize, solver: SolverChoice) -> ModalAnalysis {
    let options = AnalysisOptions {
        modes: Some(modes),
        solver,
        around_hz: None,
        harmonics: None,
        ..Default::default()
    };
    let file = format!("{}.json", b.name());
    analyze_text(&b.text(), &file, &options).unwrap_or_else(|e| panic!("analysis failed: {e}"))
}

/// Dense solver (every test model here is small).
pub fn run_dense(b: &Builder, modes: usize) -> ModalAnalysis {
    run(b, modes, SolverChoice::Dense)
}

/// Relative difference `|a − b| / |b|`.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Euler–Bernoulli beam frequency `f = (βL)² / (2π L²) √(EI / ρA)` in Hz (references.md).
pub fn euler_bernoulli_hz(beta_l: f64, length: f64, e: f64, i: f64, rho: f64, area: f64) -> f64 {
    beta_l * beta_l / (2.0 * PI * length * length) * (e * i / (rho * area)).sqrt()
}

/// Saint-Venant torsion constant of a `a × b` rectangle (Timoshenko & Goodier, *Theory of
/// Elasticity*, §109): `J = a b³ [1/3 − (64/π⁵)(b/a) Σ_{n odd} tanh(nπa/2b)/n⁵]`, a ≥ b,
/// summed term by term (an independent evaluation of the library's series).
pub fn rectangle_torsion_constant(s1: f64, s2: f64) -> f64 {
    let (a, b) = if s1 >= s2 { (s1, s2) } else { (s2, s1) };
    let sum: f64 = (0..200)
        .map(|k| {
            let n = (2 * k + 1) as f64;
            (n * PI * a / (2.0 * b)).tanh() / n.powi(5)
        })
        .sum();
    a * b.powi(3) * (1.0 / 3.0 - 64.0 / PI.powi(5) * (b / a) * sum)
}

/// What a mode of a straight beam along global x mostly does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BeamMotion {
    /// Axial (ux dominant).
    Axial,
    /// Bending with deflection along global y.
    BendY,
    /// Bending with deflection along global z.
    BendZ,
    /// Torsion: nodal translations vanish, rx carries the motion.
    Torsion,
}

/// Classifies a full-DOF shape of a beam along x by the translation component carrying most of
/// `Σ u²`; a shape with (relatively) no translation but rx motion is torsion. Rotations are not
/// compared with translations (different units).
pub fn beam_motion(shape: &[f64]) -> BeamMotion {
    let mut t = [0.0f64; 3];
    let mut rx = 0.0f64;
    for node in shape.chunks(6) {
        for c in 0..3 {
            t[c] += node[c] * node[c];
        }
        rx += node[3] * node[3];
    }
    let tmax = t.iter().cloned().fold(0.0, f64::max);
    if tmax < 1e-12 * rx {
        return BeamMotion::Torsion;
    }
    let k = (0..3)
        .max_by(|&a, &b| t[a].total_cmp(&t[b]))
        .expect("three");
    [BeamMotion::Axial, BeamMotion::BendY, BeamMotion::BendZ][k]
}

/// Frequencies (Hz) of the elastic modes of `analysis` whose shape is `motion`, ascending.
pub fn frequencies_of(analysis: &ModalAnalysis, motion: BeamMotion) -> Vec<f64> {
    analysis
        .result
        .modes
        .iter()
        .zip(&analysis.shapes)
        .filter(|(m, s)| m.kind == ModeKind::Elastic && beam_motion(s) == motion)
        .map(|(m, _)| m.frequency_hz)
        .collect()
}

/// The elastic modes with their shapes.
pub fn elastic(analysis: &ModalAnalysis) -> Vec<(&Mode, &Vec<f64>)> {
    analysis
        .result
        .modes
        .iter()
        .zip(&analysis.shapes)
        .filter(|(m, _)| m.kind == ModeKind::Elastic)
        .collect()
}

/// Number of modes reported as rigid.
pub fn rigid_count(analysis: &ModalAnalysis) -> usize {
    analysis
        .result
        .modes
        .iter()
        .filter(|m| m.kind == ModeKind::Rigid)
        .count()
}

/// Elastic frequencies in Hz, ascending.
pub fn elastic_hz(analysis: &ModalAnalysis) -> Vec<f64> {
    elastic(analysis)
        .iter()
        .map(|(m, _)| m.frequency_hz)
        .collect()
}

/// Root of `f` in `[lo, hi]` by bisection (f changes sign there), to round-off.
pub fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let mut flo = f(lo);
    assert!(flo * f(hi) < 0.0, "no sign change in [{lo}, {hi}]");
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        let fm = f(mid);
        if fm == 0.0 {
            return mid;
        }
        if (fm < 0.0) == (flo < 0.0) {
            lo = mid;
            flo = fm;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// A square plate `a × a` in the x–y plane, corners 0..4 counter-clockwise from the origin,
/// meshed `n × n`.
pub fn square_plate(name: &str, a: f64, thickness: f64, n: usize) -> (Builder, [usize; 4]) {
    let mut b = Builder::new(name);
    let c = [
        b.point([0.0, 0.0, 0.0]),
        b.point([a, 0.0, 0.0]),
        b.point([a, a, 0.0]),
        b.point([0.0, a, 0.0]),
    ];
    b.shell(c, thickness, "steel", [n, n]);
    (b, c)
}

/// `[1.2e-3, …]` for messages.
pub fn sci(values: &[f64]) -> String {
    let parts: Vec<String> = values.iter().map(|v| format!("{v:.2e}")).collect();
    format!("[{}]", parts.join(", "))
}

/// Open-circuit four-bar position by Freudenstein's equation (Norton, *Design of Machinery*,
/// §4.5) — an independent route from the library's law-of-cosines solution. Returns (θ₃, θ₄).
pub fn freudenstein_open(a: f64, b: f64, c: f64, d: f64, t2: f64) -> (f64, f64) {
    let (k1, k2, k3) = (
        d / a,
        d / c,
        (a * a - b * b + c * c + d * d) / (2.0 * a * c),
    );
    let aa = t2.cos() - k1 - k2 * t2.cos() + k3;
    let bb = -2.0 * t2.sin();
    let cc = k1 - (k2 + 1.0) * t2.cos() + k3;
    let t4 = 2.0 * (-bb - (bb * bb - 4.0 * aa * cc).sqrt()).atan2(2.0 * aa);
    // θ₃ from the closed loop: B + b e^{iθ₃} = D + c e^{iθ₄}.
    let (cx, cy) = (d + c * t4.cos(), c * t4.sin());
    let t3 = (cy - a * t2.sin()).atan2(cx - a * t2.cos());
    (t3, t4)
}

/// ω₄/ω₂ = a sin(θ₂ − θ₃) / (c sin(θ₄ − θ₃)) (Norton §6.7).
pub fn rocker_speed_ratio(a: f64, c: f64, t2: f64, t3: f64, t4: f64) -> f64 {
    a * (t2 - t3).sin() / (c * (t4 - t3).sin())
}
