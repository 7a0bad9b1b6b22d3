//! Shared oracles and generators of the flapmodal fuzz targets.
//!
//! Every target feeds text through the public entry points (`Design::from_json_str`,
//! `Requirements::from_json_str`), exactly as a file would go, and checks the contract of
//! issue 6: an input either fails with an input error that names the file, or gives a result
//! with no NaN/Inf anywhere, in its fields or its JSON. A panic is a finding.

use arbitrary::{Arbitrary, Result as ArbResult, Unstructured};
use flapmodal::design::Design;
use flapmodal::modal::{self, AnalysisOptions, ModalResult};
use flapmodal::solve::SolverChoice;
use flapmodal::Error;
use serde_json::{json, Map, Value};

/// The file name the targets give their input in error messages.
pub const FILE: &str = "fuzz-input.json";

/// Designs shipped in `cases/` (the seeds of the structure-aware target).
pub const SHIPPED_DESIGNS: [&str; 9] = [
    include_str!("../../cases/cantilever-beam.json"),
    include_str!("../../cases/free-free-beam.json"),
    include_str!("../../cases/frame-joint.json"),
    include_str!("../../cases/ss-plate.json"),
    include_str!("../../cases/cantilever-plate.json"),
    include_str!("../../cases/baseline.json"),
    include_str!("../../cases/optimized.json"),
    include_str!("../../cases/baseline-adams.json"),
    include_str!("../../cases/benchtop-rocker.json"),
];

/// The shipped requirements file.
pub const SHIPPED_REQUIREMENTS: &str = include_str!("../../cases/requirements.json");

/// Keys whose JSON value may legitimately be `null` (an `Option` that is `None`). Any other
/// `null` in a report is a NaN or an infinity that serde_json wrote as `null`.
const NULLABLE_KEYS: &[&str] = &[
    "damping_ratio",
    "rayleigh",
    "unstressed_rocker_angle_rad",
    "exceeds_allowable_stress",
    "mac",
    "frequency_change_pct",
    "damping_ratio_change_pct",
    "change_pct",
    "error",
];

/// An error from input must be an input error (exit code 2) whose message names the file.
pub fn check_error(e: &Error, file: &str) {
    let message = e.to_string();
    assert!(e.is_input_error(), "not an input error: {message}");
    if !matches!(e, Error::Optimize { .. }) {
        assert!(
            message.contains(file),
            "the message does not name the file: {message}"
        );
    }
}

/// Panics on a non-finite number or an unexpected `null` anywhere in `v`.
pub fn check_json_finite(v: &Value, path: &str) {
    match v {
        Value::Null => {
            let key = path.rsplit('.').next().unwrap_or("");
            let key = key.split('[').next().unwrap_or("");
            assert!(
                NULLABLE_KEYS.contains(&key),
                "null (a NaN or infinity) at {path}"
            );
        }
        Value::Number(n) => {
            if let Some(x) = n.as_f64() {
                assert!(x.is_finite(), "non-finite number at {path}");
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                check_json_finite(x, &format!("{path}[{i}]"));
            }
        }
        Value::Object(o) => {
            for (k, x) in o {
                check_json_finite(x, &format!("{path}.{k}"));
            }
        }
        Value::Bool(_) | Value::String(_) => {}
    }
}

/// Every number of a modal result is finite, frequencies are non-negative and ascending,
/// and its JSON (the `--json` contract) holds no NaN/Inf.
pub fn check_result(r: &ModalResult) {
    assert!(r.total_mass.is_finite(), "total mass {}", r.total_mass);
    let mut last = f64::NEG_INFINITY;
    for m in &r.modes {
        let numbers = [
            m.frequency_hz,
            m.angular_frequency,
            m.eigenvalue,
            m.effective_mass_fraction.ux,
            m.effective_mass_fraction.uy,
            m.effective_mass_fraction.uz,
            m.participation_factor.ux,
            m.participation_factor.uy,
            m.participation_factor.uz,
            m.max_displacement,
            m.max_displacement_at[0],
            m.max_displacement_at[1],
            m.max_displacement_at[2],
            m.residual,
            m.backward_error,
        ];
        assert!(
            numbers.iter().all(|x| x.is_finite()),
            "mode {}: non-finite value in {numbers:?}",
            m.mode
        );
        let kinetic: f64 = m.kinetic_energy_fraction.values().sum();
        assert!(
            m.kinetic_energy_fraction.is_empty() || (kinetic - 1.0).abs() < 1e-9,
            "mode {}: kinetic energy shares sum to {kinetic}",
            m.mode
        );
        if let Some(z) = m.damping_ratio {
            assert!(z.is_finite(), "mode {}: damping ratio {z}", m.mode);
        }
        for x in [m.decay_rate, m.damped_frequency_hz, m.mse_damping_ratio, m.complex_residual]
            .into_iter()
            .flatten()
        {
            assert!(x.is_finite(), "mode {}: non-finite damping field {x}", m.mode);
        }
        assert!(m.frequency_hz >= 0.0, "mode {}: negative frequency", m.mode);
        assert!(
            m.eigenvalue >= last,
            "mode {}: eigenvalues out of order",
            m.mode
        );
        last = m.eigenvalue;
    }
    let text = flapmodal::report::to_json(r);
    let v: Value = serde_json::from_str(&text).expect("the report is valid JSON");
    check_json_finite(&v, "$");
}

/// Beam and shell elements a design asks for (saturating).
pub fn element_count(d: &Design) -> usize {
    let beams = d.beams.iter().fold(0usize, |a, b| a.saturating_add(b.elements));
    d.shells.iter().fold(beams, |a, s| {
        let per_cell = if s.triangles { 2 } else { 1 };
        a.saturating_add(s.elements[0].saturating_mul(s.elements[1]).saturating_mul(per_cell))
    })
}

/// Parses, validates, expands an actuator, meshes and assembles; analyses densely when the mesh
/// is small (at most `solve_nodes` nodes). Larger models stop after meshing or assembly so the
/// target stays fast; the element limit of the validation is checked separately in tests.
pub fn check_design_text(text: &str, solve_nodes: usize) {
    let design = match Design::from_json_str(text, FILE) {
        Ok(d) => d,
        Err(e) => return check_error(&e, FILE),
    };
    let structure = match design.expand_actuator(FILE) {
        Ok(Some(x)) => x.design,
        Ok(None) => design.clone(),
        Err(e) => return check_error(&e, FILE),
    };
    if element_count(&structure) > 5_000 {
        return;
    }
    let mesh = match flapmodal::mesh::Mesh::generate(&structure, FILE) {
        Ok(m) => m,
        Err(e) => return check_error(&e, FILE),
    };
    if mesh.node_count() > solve_nodes {
        if let Err(e) = flapmodal::assembly::assemble(&structure, &mesh, FILE) {
            check_error(&e, FILE);
        }
        return;
    }
    let options = AnalysisOptions {
        modes: None,
        solver: SolverChoice::Dense,
        around_hz: None,
        harmonics: None,
        ..Default::default()
    };
    match modal::analyze_design(&design, FILE, &options) {
        Ok(a) => check_result(&a.result),
        Err(e) => check_error(&e, FILE),
    }
}

/// Numbers a mutation may write: boundaries, extremes, unit slips.
const INTERESTING: &[f64] = &[
    0.0,
    -0.0,
    1.0,
    -1.0,
    0.5,
    0.499999,
    2.0,
    3.0,
    1e-3,
    1e3,
    1e-9,
    1e9,
    1e-300,
    1e300,
    -1e300,
    5e-324,
    f64::MAX,
    f64::MIN,
    2.0e11,
    7850.0,
    4294967296.0,
    9.007199254740993e15,
];

fn leaf_paths(v: &Value, prefix: &mut Vec<PathStep>, out: &mut Vec<Vec<PathStep>>) {
    out.push(prefix.clone());
    match v {
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                prefix.push(PathStep::Index(i));
                leaf_paths(x, prefix, out);
                prefix.pop();
            }
        }
        Value::Object(o) => {
            for (k, x) in o {
                prefix.push(PathStep::Key(k.clone()));
                leaf_paths(x, prefix, out);
                prefix.pop();
            }
        }
        _ => {}
    }
}

#[derive(Clone, Debug)]
enum PathStep {
    Key(String),
    Index(usize),
}

fn at<'a>(v: &'a mut Value, path: &[PathStep]) -> Option<&'a mut Value> {
    let mut cur = v;
    for s in path {
        cur = match s {
            PathStep::Key(k) => cur.get_mut(k.as_str())?,
            PathStep::Index(i) => cur.get_mut(*i)?,
        };
    }
    Some(cur)
}

/// Applies 1–4 structure-aware mutations chosen by `u` to a JSON document: replace a value
/// by an interesting number, integer, string, boolean, null or empty container; delete a
/// key or element; duplicate an element; add an unknown key.
pub fn mutate(v: &mut Value, u: &mut Unstructured) -> ArbResult<()> {
    let rounds = u.int_in_range(1..=4)?;
    for _ in 0..rounds {
        let mut paths = Vec::new();
        leaf_paths(v, &mut Vec::new(), &mut paths);
        let path = u.choose(&paths)?.clone();
        let op = u.int_in_range(0..=11u8)?;
        match op {
            0..=3 => {
                let x = *u.choose(INTERESTING)?;
                if let Some(t) = at(v, &path) {
                    *t = json!(x);
                }
            }
            4 => {
                let i: i64 = u.choose(&[0i64, 1, 2, 3, 5, 7, 255, 65536, -1, i64::MAX])?.to_owned();
                if let Some(t) = at(v, &path) {
                    *t = json!(i);
                }
            }
            5 => {
                let bits = u64::arbitrary(u)?;
                let x = f64::from_bits(bits);
                if let Some(t) = at(v, &path) {
                    *t = if x.is_finite() { json!(x) } else { json!(bits) };
                }
            }
            6 => {
                let s = *u.choose(&["", "x", "steel", "bar", "all", "ux", "SI", "mm", "."])?;
                if let Some(t) = at(v, &path) {
                    *t = json!(s);
                }
            }
            7 => {
                let choices = [json!(null), json!(true), json!([]), json!({})];
                let r = choices[u.choose_index(choices.len())?].clone();
                if let Some(t) = at(v, &path) {
                    *t = r;
                }
            }
            8 | 9 => {
                // Delete the value at `path` from its parent.
                if let Some((last, parent)) = path.split_last() {
                    if let Some(p) = at(v, parent) {
                        match (last, p) {
                            (PathStep::Key(k), Value::Object(o)) => {
                                o.shift_remove(k.as_str());
                            }
                            (PathStep::Index(i), Value::Array(a)) if *i < a.len() => {
                                a.remove(*i);
                            }
                            _ => {}
                        }
                    }
                }
            }
            10 => {
                if let Some(Value::Array(a)) = at(v, &path) {
                    if !a.is_empty() {
                        let i = u.choose_index(a.len())?;
                        let copy = a[i].clone();
                        a.push(copy);
                    }
                }
            }
            _ => {
                if let Some(Value::Object(o)) = at(v, &path) {
                    o.insert("unexpected_key".into(), json!(1));
                }
            }
        }
    }
    Ok(())
}

/// A small structure drawn from fuzz bytes: at most 8 points on a coarse grid, 4 beams of up
/// to 4 elements, 2 shell patches of up to 3 × 3, and any supports, joints, springs, masses,
/// rigid links and damping. Materials, sections and sizes come from tables of realistic and
/// extreme values, so most drawn models are valid and reach the solver.
#[derive(Debug, Arbitrary)]
pub struct SmallModel {
    scale: u8,
    points: Vec<[u8; 3]>,
    materials: Vec<u8>,
    sections: Vec<(u8, u8, u8)>,
    beams: Vec<(u8, u8, u8, u8, u8, u8)>,
    shells: Vec<([u8; 4], u8, u8, [u8; 2])>,
    masses: Vec<(u8, u8, bool)>,
    springs: Vec<(u8, u8, bool, u8, u8, bool)>,
    links: Vec<(u8, u8)>,
    joints: Vec<(u8, u8, u8)>,
    supports: Vec<(u8, u8, u8, u8)>,
    damping: Option<(bool, u8, u8)>,
    /// Dashpots (like springs), a loss factor on the first material, a joint damper.
    dampers: Vec<(u8, u8, bool, u8, u8, bool)>,
    loss_factor: Option<(u8, u8)>,
    /// Component modal damping: (body part, constant ratio or bands, band edge).
    component_modes: Option<(u8, u8, u8)>,
    modes: u8,
    /// One number of the design replaced by an arbitrary finite value.
    wild: Option<(u16, u64)>,
    pub solver: u8,
    /// Loads: (kind, a, b, magnitude) → gravity, point load, line load (beam or line), pressure.
    loads: Vec<(u8, u8, u8, u8)>,
    /// Harmonic section: (excitation kind, point a, point b, range, grid) → force/moment at a
    /// point, base acceleration, base rotation, or none/several (refused); responses at a, b.
    harmonic: Option<(u8, u8, u8, u8, u8)>,
}

const MATERIALS: &[(f64, f64, f64)] = &[
    (2.1e11, 0.3, 7850.0),
    (7.0e10, 0.33, 2700.0),
    (1.34e11, 0.3, 1500.0),
    (4.5e9, 0.38, 1390.0),
    (1.0e6, 0.45, 1000.0),
    (2.1e23, 0.3, 7850.0), // 1e12 × steel: the ill-conditioned case
    (2.1e5, 0.3, 7.85e-6), // steel in N/mm² and kg/mm³... of a sort
];
const LENGTHS: &[f64] = &[1e-4, 1e-3, 5e-3, 0.01, 0.02, 0.1, 1.0];
const SCALES: &[f64] = &[1e-3, 0.01, 0.1, 1.0, 10.0, 1000.0];
const AXES: &[[f64; 3]] = &[
    [1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, 0.0, 1.0],
    [1.0, 1.0, 0.0],
    [0.3, -0.2, 0.9],
    [0.0, 0.0, 0.0],
];
const STIFFNESS: &[f64] = &[1e-3, 1.0, 1e3, 1e6, 1e12];
const MASSES: &[f64] = &[0.0, 1e-3, 1.0, 1e3];
const DOF_NAMES: [&str; 6] = ["ux", "uy", "uz", "rx", "ry", "rz"];

fn pick<T: Copy>(table: &[T], i: u8) -> T {
    table[i as usize % table.len()]
}

/// An index into `n` items; 255 means "one past the end" (an out-of-range reference).
fn index(i: u8, n: usize) -> usize {
    if i == 255 || n == 0 {
        n
    } else {
        i as usize % n
    }
}

impl SmallModel {
    /// The design JSON text.
    pub fn to_json(&self) -> String {
        let scale = pick(SCALES, self.scale);
        let points: Vec<[f64; 3]> = self
            .points
            .iter()
            .take(8)
            .map(|p| p.map(|c| f64::from(c % 4) * scale))
            .collect();
        let np = points.len();
        let mut materials = Map::new();
        let nm = self.materials.len().clamp(1, 3);
        for k in 0..nm {
            let (e, nu, rho) = pick(MATERIALS, self.materials.get(k).copied().unwrap_or(0));
            materials.insert(
                format!("m{k}"),
                json!({"youngs_modulus": e, "poisson_ratio": nu, "density": rho}),
            );
        }
        let mut sections = Map::new();
        let ns = self.sections.len().clamp(1, 3);
        for k in 0..ns {
            let (kind, a, b) = self.sections.get(k).copied().unwrap_or((0, 3, 4));
            let (a, b) = (pick(LENGTHS, a), pick(LENGTHS, b));
            let spec = match kind % 5 {
                0 => json!({"rectangle": {"width": a, "height": b}}),
                1 => json!({"circle": {"diameter": a}}),
                2 => json!({"tube": {"outer_diameter": a.max(b), "inner_diameter": 0.5 * a.min(b)}}),
                3 => json!({"general": {"area": a * b, "iy": a * b.powi(3) / 12.0,
                                         "iz": b * a.powi(3) / 12.0, "j": a * b * (a * a + b * b) / 24.0}}),
                _ => json!({"general": {"area": a * b, "iy": a * b.powi(3) / 12.0,
                                         "iz": b * a.powi(3) / 12.0, "j": a * b * (a * a + b * b) / 24.0,
                                         "shear_factor": 5.0 / 6.0}}),
            };
            sections.insert(format!("s{k}"), spec);
        }
        let beams: Vec<Value> = self
            .beams
            .iter()
            .take(4)
            .map(|&(p, q, s, m, n, o)| {
                let mut b = json!({
                    "points": [index(p, np), index(q, np)],
                    "section": format!("s{}", s as usize % (ns + 1)),
                    "material": format!("m{}", m as usize % nm),
                    "elements": n % 5,
                });
                if o % 3 == 0 {
                    b["orientation"] = json!(pick(AXES, o / 3));
                }
                b
            })
            .collect();
        let shells: Vec<Value> = self
            .shells
            .iter()
            .take(2)
            .map(|&(c, t, m, d)| {
                let mut patch = json!({
                    "points": c.map(|i| index(i, np)),
                    "thickness": pick(LENGTHS, t),
                    "material": format!("m{}", m as usize % nm),
                    "elements": d.map(|x| (x % 3) as usize + 1),
                });
                // The material byte's high bits: 3-node shells, alternating diagonals.
                if m & 0x80 != 0 {
                    patch["triangles"] = json!(true);
                    if m & 0x40 != 0 {
                        patch["diagonals"] = json!("alternating");
                    }
                }
                patch
            })
            .collect();
        let point_masses: Vec<Value> = self
            .masses
            .iter()
            .take(3)
            .map(|&(p, m, inertia)| {
                let mut v = json!({"point": index(p, np), "mass": pick(MASSES, m)});
                if inertia {
                    v["inertia"] = json!([1e-6, 2e-6, 3e-6]);
                }
                v
            })
            .collect();
        let springs: Vec<Value> = self
            .springs
            .iter()
            .take(3)
            .map(|&(p, q, two, k, a, rot)| {
                let pts = if two {
                    vec![index(p, np), index(q, np)]
                } else {
                    vec![index(p, np)]
                };
                let mut s = json!({"points": pts, "stiffness": pick(STIFFNESS, k)});
                s[if rot { "rotation_axis" } else { "translation_axis" }] = json!(pick(AXES, a));
                s
            })
            .collect();
        let rigid_links: Vec<Value> = self
            .links
            .iter()
            .take(2)
            .map(|&(p, q)| json!({"points": [index(p, np), index(q, np)]}))
            .collect();
        let joints: Vec<Value> = self
            .joints
            .iter()
            .take(2)
            .map(|&(p, q, a)| {
                json!({"revolute": {"points": [index(p, np), index(q, np)], "axis": pick(AXES, a)}})
            })
            .collect();
        let supports: Vec<Value> = self
            .supports
            .iter()
            .take(3)
            .map(|&(kind, p, q, mask)| {
                let at = match kind % 3 {
                    0 => json!({"point": index(p, np)}),
                    1 => json!({"line": [index(p, np), index(q, np)]}),
                    _ => json!("all"),
                };
                let fixed: Vec<&str> = (0..6)
                    .filter(|k| mask & (1 << k) != 0)
                    .map(|k| DOF_NAMES[k])
                    .collect();
                json!({"at": at, "fixed": fixed})
            })
            .collect();
        let mut design = json!({
            "name": "fuzz",
            "units": "SI",
            "materials": materials,
            "sections": sections,
            "points": points,
            "beams": beams,
            "shells": shells,
            "point_masses": point_masses,
            "springs": springs,
            "rigid_links": rigid_links,
            "joints": joints,
            "supports": supports,
            "modes": (self.modes % 13) as usize,
        });
        if !self.loads.is_empty() {
            const MAGNITUDES: &[f64] = &[0.0, 1.0, -9.81, 1e3, 1e12, 2e12, 1e-6];
            let (nb, ns) = (design["beams"].as_array().map_or(0, |v| v.len()), design["shells"].as_array().map_or(0, |v| v.len()));
            let mut loads = json!({});
            let mut point_loads = Vec::new();
            let mut line_loads = Vec::new();
            let mut pressures = Vec::new();
            for &(kind, a, b, m) in self.loads.iter().take(4) {
                let v = pick(MAGNITUDES, m);
                let dir = pick(AXES, a ^ b).map(|c| c * v);
                match kind % 5 {
                    0 => loads["gravity"] = json!(dir),
                    1 => point_loads.push(json!({"point": index(a, np), "force": dir})),
                    2 => point_loads.push(json!({"point": index(a, np), "moment": dir})),
                    3 => line_loads.push(if b % 2 == 0 {
                        json!({"beam": index(a, nb), "per_length": dir})
                    } else {
                        json!({"line": [index(a, np), index(b, np)], "per_length": dir})
                    }),
                    _ => pressures.push(json!({"shell": index(a, ns), "pressure": v})),
                }
            }
            loads["point_loads"] = json!(point_loads);
            loads["line_loads"] = json!(line_loads);
            loads["pressures"] = json!(pressures);
            design["loads"] = loads;
        }
        if let Some((kind, a, b, range, grid)) = self.harmonic {
            const RANGES: &[(f64, f64)] = &[(1.0, 200.0), (0.1, 1e4), (50.0, 50.0), (0.0, 10.0), (1.0, 1e7)];
            let (from, to) = pick(RANGES, range);
            let dir = pick(AXES, a ^ b);
            let excitation = match kind % 6 {
                0 => json!({"point": index(a, np), "force": dir}),
                1 => json!({"point": index(a, np), "moment": dir}),
                2 => json!({"base_acceleration": dir}),
                3 => json!({"base_rotation": {"point": index(b, np), "axis": dir, "amplitude_rad_s2": 1.0}}),
                4 => json!({}),
                _ => json!({"point": index(a, np), "force": dir, "base_acceleration": dir}),
            };
            let dofs = ["ux", "uy", "uz", "rx", "ry", "rz"];
            design["harmonic"] = json!({
                "from_hz": from, "to_hz": to, "points": pick(&[2usize, 3, 40, 1, 0], grid),
                "excitation": excitation,
                "responses": [{"point": index(a, np), "dof": dofs[usize::from(b) % 6]},
                              {"point": index(b, np), "dof": dofs[usize::from(a) % 6]}]
            });
        }
        if let Some((ratios, a, b)) = self.damping {
            design["damping"] = if ratios {
                json!({"ratios": [{"frequency_hz": pick(&[1.0, 10.0, 100.0], a), "ratio": 0.02},
                                  {"frequency_hz": pick(&[50.0, 500.0, 10.0], b), "ratio": 0.05}]})
            } else {
                json!({"rayleigh": {"alpha": pick(&[0.0, 0.5, 10.0], a),
                                    "beta": pick(&[0.0, 1e-5, 1e-3], b)}})
            };
        }
        let dampers: Vec<Value> = self
            .dampers
            .iter()
            .take(2)
            .map(|&(p, q, two, c, a, rot)| {
                let pts = if two {
                    vec![index(p, np), index(q, np)]
                } else {
                    vec![index(p, np)]
                };
                let mut d = json!({"points": pts, "coefficient": pick(&[1e-3, 1.0, 1e3], c)});
                d[if rot { "rotation_axis" } else { "translation_axis" }] = json!(pick(AXES, a));
                d
            })
            .collect();
        if !dampers.is_empty() {
            design["dampers"] = json!(dampers);
        }
        if let Some((eta, joint)) = self.loss_factor {
            if let Some((_, m)) = design["materials"].as_object_mut().and_then(|m| m.iter_mut().next()) {
                m["loss_factor"] = json!(pick(&[0.0, 0.02, 0.5, 5.0], eta));
            }
            if let Some(j) = design["joints"].get_mut(0) {
                j["revolute"]["damping"] = json!(pick(&[1e-4, 1.0, 1e2], joint));
            }
        }
        if let Some((part, kind, edge)) = self.component_modes {
            let part = pick(&["beams", "shells", "springs"], part);
            let entry = if kind % 2 == 0 {
                json!({"part": part, "ratio": pick(&[0.0, 0.01, 1.0, 10.0], kind / 2)})
            } else {
                // The ADAMS default bands, the edges varied (at times not ascending: refused).
                let low = pick(&[100.0, 1.0, 1e4, 0.5], edge);
                let high = pick(&[1000.0, 50.0, 1e6, 100.0], edge / 4);
                json!({"parts": [part], "bands": [{"below_hz": low, "ratio": 0.01},
                                                  {"below_hz": high, "ratio": 0.1},
                                                  {"ratio": 1.0}]})
            };
            if !design["damping"].is_object() {
                design["damping"] = json!({});
            }
            design["damping"]["component_modes"] = json!([entry]);
        }
        if let Some((which, bits)) = self.wild {
            let mut numbers = Vec::new();
            leaf_paths(&design, &mut Vec::new(), &mut numbers);
            numbers.retain(|p| {
                let mut d = design.clone();
                matches!(at(&mut d, p), Some(Value::Number(_)))
            });
            if !numbers.is_empty() {
                let p = &numbers[which as usize % numbers.len()];
                let x = f64::from_bits(bits);
                if let Some(t) = at(&mut design, p) {
                    *t = if x.is_finite() { json!(x) } else { json!(bits >> 40) };
                }
            }
        }
        serde_json::to_string_pretty(&design).expect("serialise")
    }

    /// Which solver the target runs.
    pub fn solver_choice(&self) -> SolverChoice {
        if self.solver % 4 == 3 {
            SolverChoice::Sparse
        } else {
            SolverChoice::Dense
        }
    }
}
