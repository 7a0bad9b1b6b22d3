//! Verification of the linear static analysis (`flapmodal::statics`, `flapmodal static`).
//!
//! Order: identities (equilibrium on every shipped case, gravity = total mass × g), closed
//! forms (cantilever under tip force, axial force, torque and a line load; the simply supported
//! plate under pressure by Navier's series), CalculiX on the exported `*STATIC` deck (run when
//! `ccx` is on PATH, else skipped with a notice), then bad input through the CLI (exit code 2
//! and the key path). Closed forms: docs/references.md, "Statics". Measured values are printed
//! (`cargo test --release --test statics -- --nocapture`).

mod common;

use common::ccx;
use std::path::Path;
use std::process::Command;

use flapmodal::design::Design;
use flapmodal::element::section::BeamSection;
use flapmodal::export::calculix::{write_inp_step, Step};
use flapmodal::mesh::Mesh;
use flapmodal::statics::{self, StaticAnalysis};

fn design(json: &str) -> Design {
    Design::from_json_str(json, "test.json").expect("valid design")
}

fn solve(json: &str) -> StaticAnalysis {
    statics::analyze_design(&design(json), "test.json").expect("static analysis")
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b) / b
}

const E: f64 = 2.1e11;
const NU: f64 = 0.3;
const WIDTH: f64 = 0.02;
const HEIGHT: f64 = 0.01;

/// Steel cantilever 1 m along x, 20 mm (width, local y = global y) × 10 mm (height, local z =
/// global z), clamped at x = 0, 20 elements, with `loads` (JSON).
fn cantilever(loads: &str) -> String {
    format!(
        r#"{{
  "name": "cantilever",
  "materials": {{ "steel": {{ "youngs_modulus": {E}, "poisson_ratio": {NU}, "density": 7850.0 }} }},
  "sections": {{ "s": {{ "rectangle": {{ "width": {WIDTH}, "height": {HEIGHT} }} }} }},
  "points": [[0, 0, 0], [1, 0, 0]],
  "beams": [ {{ "points": [0, 1], "section": "s", "material": "steel", "elements": 20 }} ],
  "supports": [ {{ "at": {{ "point": 0 }}, "fixed": ["ux", "uy", "uz", "rx", "ry", "rz"] }} ],
  "loads": {loads}
}}"#
    )
}

fn tip(a: &StaticAnalysis) -> ([f64; 3], [f64; 3]) {
    let p = &a.result.points[1];
    (p.displacement.unwrap(), p.rotation.unwrap())
}

// ───────────────────────────── closed forms: beams ─────────────────────────────

#[test]
fn cantilever_tip_force_both_planes_axial_and_torsion() {
    let s = BeamSection::rectangle(WIDTH, HEIGHT, NU).unwrap();
    let g = E / (2.0 * (1.0 + NU));
    let (l, p): (f64, f64) = (1.0, 10.0);
    // δ = PL³/3EI + PL/(κGA) (docs/references.md, Statics), κ the section's Timoshenko factor.
    let z = solve(&cantilever(
        r#"{ "point_loads": [ { "point": 1, "force": [0, 0, -10] } ] }"#,
    ));
    let expected_z =
        p * l.powi(3) / (3.0 * E * s.iy) + p * l / (s.shear_factor_z.unwrap() * g * s.area);
    let y = solve(&cantilever(
        r#"{ "point_loads": [ { "point": 1, "force": [0, 10, 0] } ] }"#,
    ));
    let expected_y =
        p * l.powi(3) / (3.0 * E * s.iz) + p * l / (s.shear_factor_y.unwrap() * g * s.area);
    // δ = PL/EA; θ = TL/GJ.
    let x = solve(&cantilever(
        r#"{ "point_loads": [ { "point": 1, "force": [1000, 0, 0] } ] }"#,
    ));
    let expected_x = 1000.0 * l / (E * s.area);
    let t = solve(&cantilever(
        r#"{ "point_loads": [ { "point": 1, "moment": [2, 0, 0] } ] }"#,
    ));
    let expected_t = 2.0 * l / (g * s.torsion_constant);
    let cases = [
        ("tip force along -z", -tip(&z).0[2], expected_z),
        ("tip force along y", tip(&y).0[1], expected_y),
        ("axial force", tip(&x).0[0], expected_x),
        ("torque", tip(&t).1[0], expected_t),
    ];
    for (label, got, want) in cases {
        println!(
            "{label}: {got:.9e} vs closed form {want:.9e} ({:+.2e})",
            relative(got, want)
        );
        assert!(relative(got, want).abs() < 1e-3, "{label}: {got} vs {want}");
    }
    // Root section forces: My = −PL·(sign) in magnitude PL, axial force N = +1000 (tension).
    assert!(relative(z.result.beams[0].max_bending_moment, p * l).abs() < 1e-9);
    assert!(relative(x.result.beams[0].max_axial_force, 1000.0).abs() < 1e-9);
    // Extreme fibre at the root: σ = M (h/2) / Iy = 6 M / (w h²).
    let sigma = 6.0 * p * l / (WIDTH * HEIGHT * HEIGHT);
    assert!(relative(z.result.beams[0].max_stress.unwrap(), sigma).abs() < 1e-9);
    assert_eq!(z.result.beams[0].max_stress_at, Some([0.0, 0.0, 0.0]));
    // Strain energy ½ P δ.
    assert!(relative(z.result.strain_energy, 0.5 * p * expected_z).abs() < 1e-3);
}

#[test]
fn cantilever_line_load() {
    let s = BeamSection::rectangle(WIDTH, HEIGHT, NU).unwrap();
    let g = E / (2.0 * (1.0 + NU));
    let q = 50.0;
    // δ = qL⁴/8EI + qL²/(2κGA) (docs/references.md, Statics), L = 1.
    let expected = q / (8.0 * E * s.iy) + q / (2.0 * s.shear_factor_z.unwrap() * g * s.area);
    for loads in [
        r#"{ "line_loads": [ { "beam": 0, "per_length": [0, 0, -50] } ] }"#,
        r#"{ "line_loads": [ { "line": [0, 1], "per_length": [0, 0, -50] } ] }"#,
    ] {
        let a = solve(&cantilever(loads));
        let got = -tip(&a).0[2];
        println!(
            "line load {loads}: {got:.9e} vs {expected:.9e} ({:+.2e})",
            relative(got, expected)
        );
        assert!(relative(got, expected).abs() < 1e-3);
        // Root moment qL²/2 from the end forces minus the element's consistent load.
        assert!(relative(a.result.beams[0].max_bending_moment, q / 2.0).abs() < 1e-9);
    }
    // Gravity is the same kind of load: ρAg per length.
    let ga = solve(&cantilever(r#"{ "gravity": [0, 0, -9.81] }"#));
    let w = 7850.0 * s.area * 9.81;
    let expected_g = w / (8.0 * E * s.iy) + w / (2.0 * s.shear_factor_z.unwrap() * g * s.area);
    assert!(relative(-tip(&ga).0[2], expected_g).abs() < 1e-3);
    assert!(relative(ga.result.beams[0].max_bending_moment, w / 2.0).abs() < 1e-9);
}

// ───────────────────────────── closed forms: plate ─────────────────────────────

/// Steel plate 1 m × 1 m × 10 mm, `n × n` MITC4 shells, uniform pressure 1 kPa, the four edges
/// hard simply supported: w = 0 and the rotation about the edge normal (the tangential slope
/// of the normal, zero along a straight supported edge in Kirchhoff theory) fixed; membrane
/// and drilling DOFs fixed everywhere (a flat plate's bending does not couple to them). With
/// the soft support (w only) the Mindlin plate grows a boundary layer of O(h/a) and converges
/// to a deflection +0.3 % off Kirchhoff at a/h = 100 (measured), not to the closed form.
fn ss_plate(n: usize) -> String {
    format!(
        r#"{{
  "name": "ss-plate-{n}",
  "materials": {{ "steel": {{ "youngs_modulus": 2.0e11, "poisson_ratio": 0.3, "density": 7850.0 }} }},
  "points": [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]],
  "shells": [ {{ "points": [0, 1, 2, 3], "thickness": 0.01, "material": "steel", "elements": [{n}, {n}] }} ],
  "supports": [
    {{ "at": {{ "line": [0, 1] }}, "fixed": ["uz", "ry"] }}, {{ "at": {{ "line": [1, 2] }}, "fixed": ["uz", "rx"] }},
    {{ "at": {{ "line": [2, 3] }}, "fixed": ["uz", "ry"] }}, {{ "at": {{ "line": [3, 0] }}, "fixed": ["uz", "rx"] }},
    {{ "at": "all", "fixed": ["ux", "uy", "rz"] }} ],
  "loads": {{ "pressures": [ {{ "shell": 0, "pressure": 1000.0 }} ] }}
}}"#
    )
}

/// Navier's double series for the simply supported square plate under uniform load
/// (Timoshenko & Woinowsky-Krieger §30): centre deflection w/(qa⁴/D) and centre moment
/// M_x/(qa²), summed over odd m, n up to 401 (converged to < 1e-6).
fn navier(nu: f64) -> (f64, f64) {
    let pi = std::f64::consts::PI;
    let (mut w, mut m) = (0.0, 0.0);
    for i in (1..=401).step_by(2) {
        for j in (1..=401).step_by(2) {
            let (a, b) = (i as f64, j as f64);
            let sign = if ((i + j) / 2 - 1) % 2 == 0 {
                1.0
            } else {
                -1.0
            };
            let denom = a * b * (a * a + b * b).powi(2);
            w += sign / denom;
            m += sign * (a * a + nu * b * b) / denom;
        }
    }
    (16.0 / pi.powi(6) * w, 16.0 / pi.powi(4) * m)
}

#[test]
fn simply_supported_plate_under_pressure() {
    let (w_series, m_series) = navier(0.3);
    // Timoshenko & Woinowsky-Krieger Table 8 (docs/references.md): 0.00406 and 0.0479.
    assert!((w_series - 0.00406).abs() < 5e-6, "{w_series}");
    assert!((m_series - 0.0479).abs() < 5e-5, "{m_series}");
    let d = 2.0e11 * 0.01f64.powi(3) / (12.0 * (1.0 - 0.09));
    let q = 1000.0;
    // The Mindlin plate with hard simple supports deflects by Kirchhoff's w plus the shear
    // term M/(κGh), M = (Mx + My)/(1 + ν) Marcus's moment sum, and has Kirchhoff's moments
    // (Wang, Reddy & Lee, *Shear Deformable Beams and Plates*, 2000, §7.2): +0.052 % here.
    let kgh = 5.0 / 6.0 * 2.0e11 / 2.6 * 0.01;
    let w_mindlin = w_series + 2.0 * m_series / 1.3 * (1.0 / kgh) / (1.0 / d);
    let mut errors = Vec::new();
    // Centre deflection on even meshes (the centre is a node), centre moment on odd meshes
    // (the centre is an element centroid, where moments are evaluated).
    for (n_even, n_odd) in [(8, 9), (16, 17), (32, 33)] {
        let a = solve(&ss_plate(n_even));
        let centre = a
            .mesh
            .nodes
            .iter()
            .position(|x| (x.x - 0.5).abs() < 1e-9 && (x.y - 0.5).abs() < 1e-9)
            .unwrap();
        let w = a.displacement[6 * centre + 2] / (q / d);
        let w_error = relative(w, w_mindlin).abs();
        let b = solve(&ss_plate(n_odd));
        let e = b
            .shell_states
            .iter()
            .position(|s| (s.centroid.x - 0.5).abs() < 1e-9 && (s.centroid.y - 0.5).abs() < 1e-9)
            .unwrap();
        let m = b.shell_states[e].bending[0] / q;
        println!(
            "n = {n_even}/{n_odd}: w = {w:.6e} ({:+.3} % of Kirchhoff, {:+.3} % of Mindlin), M = {m:.6e} ({:+.3} %)",
            100.0 * relative(w, w_series),
            100.0 * relative(w, w_mindlin),
            100.0 * relative(m, m_series)
        );
        assert!(relative(w, 0.00406).abs() < 0.01 || n_even < 16);
        errors.push((w_error, relative(m, m_series).abs()));
        // Equilibrium: the four edges carry the whole load.
        assert!(relative(a.result.reaction.force[2], -q).abs() < 1e-9);
    }
    // Within 1 % at 16 × 16 (17 × 17 for the moment), error falling with refinement (the
    // deflection against the Mindlin closed form it converges to).
    assert!(errors[1].0 < 0.01 && errors[1].1 < 0.01, "{errors:?}");
    assert!(
        errors[2].0 < errors[1].0 && errors[1].0 < errors[0].0,
        "{errors:?}"
    );
    assert!(
        errors[2].1 < errors[1].1 && errors[1].1 < errors[0].1,
        "{errors:?}"
    );
}

// ───────────────────────────── equilibrium on every shipped case ─────────────────────────────

#[test]
fn reactions_balance_gravity_on_every_shipped_case() {
    let g = [0.0, 0.0, -9.81];
    let mut checked = 0;
    for entry in std::fs::read_dir("cases").unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        // Requirements files (requirements*.json) are not designs.
        if path.extension().and_then(|e| e.to_str()) != Some("json")
            || name.starts_with("requirements")
        {
            continue;
        }
        let mut d = Design::load(&path).expect("shipped case loads");
        d.loads = Some(flapmodal::design::loads::Loads {
            gravity: Some(g),
            ..Default::default()
        });
        let result = statics::analyze_design(&d, &name);
        if name == "free-free-beam.json" {
            // Unsupported: an input error naming the free motions.
            let message = result.expect_err("a free beam is not held").to_string();
            assert!(message.contains("free translation along z"), "{message}");
            continue;
        }
        let a = result.unwrap_or_else(|e| panic!("{name}: {e}"));
        let r = &a.result;
        let size = a.mesh.nodes.iter().map(|x| x.norm()).fold(1.0, f64::max);
        let f_scale = r.total_mass * 9.81;
        for (c, &gc) in g.iter().enumerate() {
            let df = (r.applied.force[c] + r.reaction.force[c]).abs();
            let dm = (r.applied.moment[c] + r.reaction.moment[c]).abs();
            println!(
                "{name}: component {c}: force imbalance {:.2e}, moment {:.2e} (relative)",
                df / f_scale,
                dm / (f_scale * size)
            );
            assert!(df <= 1e-9 * f_scale, "{name}: force {c}: {df}");
            assert!(dm <= 1e-9 * f_scale * size, "{name}: moment {c}: {dm}");
            // The applied gravity is the total mass times g.
            assert!((r.applied.force[c] - r.total_mass * gc).abs() <= 1e-12 * f_scale);
        }
        assert!(r.strain_energy > 0.0 && r.strain_energy.is_finite());
        checked += 1;
    }
    assert!(checked >= 6, "{checked} cases");
}

// ───────────────────────────── CalculiX on the exported *STATIC deck ─────────────────────────────

/// Node displacements (1-based deck node → [ux, uy, uz]) of the first
/// "displacements (vx,vy,vz)" table of a ccx `.dat` file.
fn dat_displacements(dat: &str) -> std::collections::BTreeMap<usize, [f64; 3]> {
    let mut out = std::collections::BTreeMap::new();
    let mut inside = false;
    for line in dat.lines() {
        if line.contains("displacements (vx,vy,vz)") {
            inside = out.is_empty();
            continue;
        }
        if !inside {
            continue;
        }
        let f: Vec<&str> = line.split_whitespace().collect();
        if f.len() == 4 {
            if let Ok(node) = f[0].parse::<usize>() {
                out.insert(
                    node,
                    [
                        f[1].parse().unwrap(),
                        f[2].parse().unwrap(),
                        f[3].parse().unwrap(),
                    ],
                );
                continue;
            }
        }
        if !out.is_empty() && !line.trim().is_empty() {
            inside = false;
        }
    }
    out
}

/// Exports `json` with a `*STATIC` step, runs ccx, returns (flapmodal, ccx displacements).
fn static_with_ccx(json: &str) -> (StaticAnalysis, std::collections::BTreeMap<usize, [f64; 3]>) {
    let d = design(json);
    let mesh = Mesh::generate(&d, "test.json").unwrap();
    let deck = write_inp_step(&d, &mesh, &Step::Static, "test.json").unwrap();
    let dat = ccx::run(&deck);
    (solve(json), dat_displacements(&dat))
}

#[test]
fn ccx_pressure_sign_and_plate_deflection() {
    if !ccx::available("ccx_pressure_sign_and_plate_deflection") {
        return;
    }
    // Cantilevered steel plate 1 m × 1 m × 10 mm (edge x = 0 clamped), 16 × 16 shells, a
    // positive pressure of 1 kPa: along +z, the patch normal (p1 − p0) × (p3 − p0). ccx expands
    // S4 into one layer of C3D8I bricks (element edge / thickness 6.25, far from locking);
    // measured on this mesh: corner deflection 0.3 % below flapmodal's. Band 2 %, sign exact.
    let json = r#"{
  "name": "plate",
  "materials": { "steel": { "youngs_modulus": 2.0e11, "poisson_ratio": 0.3, "density": 8000.0 } },
  "points": [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]],
  "shells": [ { "points": [0, 1, 2, 3], "thickness": 0.01, "material": "steel", "elements": [16, 16] } ],
  "supports": [ { "at": { "line": [0, 3] }, "fixed": ["ux", "uy", "uz", "rx", "ry", "rz"] } ],
  "loads": { "pressures": [ { "shell": 0, "pressure": 1000.0 } ] }
}"#;
    let (ours, ccx) = static_with_ccx(json);
    for p in [1usize, 2] {
        let node = ours.mesh.point_nodes[p].unwrap();
        let (a, b) = (ours.displacement[6 * node + 2], ccx[&(node + 1)][2]);
        println!(
            "plate corner point {p}: flapmodal {a:.6e} m, ccx {b:.6e} m ({:+.2} %)",
            100.0 * relative(b, a)
        );
        assert!(
            a > 0.0 && b > 0.0,
            "a positive pressure deflects along +n in both codes"
        );
        assert!(relative(b, a).abs() < 0.02);
    }
}

#[test]
fn ccx_frame_under_gravity_point_and_line_loads() {
    if !ccx::available("ccx_frame_under_gravity_point_and_line_loads") {
        return;
    }
    // An L frame: a 1 m post along z clamped at its foot, then a 0.8 m arm along x, rectangle
    // 20 × 10 mm, 20 and 16 elements; gravity, a 5 N tip force along −z and a line load of
    // 20 N/m along −z on the arm: every load in the x–z plane, so both members bend and the
    // post is compressed, nothing twists (ccx's single brick across a section makes its
    // torsion about 17 % stiff, tests/export_calculix.rs, and a −y tip force was measured 9 %
    // apart through the post's twist). ccx expands B31 into C3D8I bricks, within 0.5 % of
    // Euler–Bernoulli bending at 20 elements (tests/export_calculix.rs). Band 1 % of the tip
    // displacement on each component (measured: printed).
    let json = r#"{
  "name": "frame",
  "materials": { "steel": { "youngs_modulus": 2.1e11, "poisson_ratio": 0.3, "density": 7850.0 } },
  "sections": { "s": { "rectangle": { "width": 0.02, "height": 0.01 } } },
  "points": [[0, 0, 0], [0, 0, 1], [0.8, 0, 1]],
  "beams": [ { "points": [0, 1], "section": "s", "material": "steel", "elements": 20 },
             { "points": [1, 2], "section": "s", "material": "steel", "elements": 16 } ],
  "supports": [ { "at": { "point": 0 }, "fixed": ["ux", "uy", "uz", "rx", "ry", "rz"] } ],
  "loads": { "gravity": [0, 0, -9.81],
             "point_loads": [ { "point": 2, "force": [0, 0, -5] } ],
             "line_loads": [ { "beam": 1, "per_length": [0, 0, -20] } ] }
}"#;
    let (ours, ccx) = static_with_ccx(json);
    let node = ours.mesh.point_nodes[2].unwrap();
    let a = &ours.displacement[6 * node..6 * node + 3];
    let b = ccx[&(node + 1)];
    let norm = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    for (c, (x, y)) in a.iter().zip(&b).enumerate() {
        println!("frame tip u[{c}]: flapmodal {x:.6e}, ccx {y:.6e}");
        assert!((x - y).abs() < 0.01 * norm, "component {c}");
    }
}

// ───────────────────────────── bad input through the CLI ─────────────────────────────

/// Runs `flapmodal static` on `json`; returns (exit code, stderr).
fn cli(json: &str) -> (i32, String) {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("bad.json");
    std::fs::write(&file, json).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_flapmodal"))
        .arg("static")
        .arg(&file)
        .arg("--json")
        .arg("--out")
        .arg(dir.path().join("reports"))
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn bad_loads_name_the_key_and_exit_2() {
    let cases: &[(&str, String, &str)] = &[
        (
            "load on a missing point",
            cantilever(r#"{ "point_loads": [ { "point": 7, "force": [0, 0, 1] } ] }"#),
            "loads.point_loads[0].point",
        ),
        (
            "load on a point without a node",
            cantilever(r#"{ "point_loads": [ { "point": 2, "force": [0, 0, 1] } ] }"#)
                .replace("[[0, 0, 0], [1, 0, 0]]", "[[0, 0, 0], [1, 0, 0], [2, 0, 0]]"),
            "loads.point_loads[0].point",
        ),
        (
            "line load on a missing beam",
            cantilever(r#"{ "line_loads": [ { "beam": 3, "per_length": [0, 0, 1] } ] }"#),
            "loads.line_loads[0].beam",
        ),
        (
            "both beam and line",
            cantilever(r#"{ "line_loads": [ { "beam": 0, "line": [0, 1], "per_length": [0, 0, 1] } ] }"#),
            "loads.line_loads[0]: names both",
        ),
        (
            "line covering no mesh node",
            cantilever(r#"{ "line_loads": [ { "line": [2, 3], "per_length": [0, 0, 1] } ] }"#)
                .replace("[[0, 0, 0], [1, 0, 0]]", "[[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]"),
            "loads.line_loads[0].line: no mesh node",
        ),
        (
            "line covering a node but no element edge",
            cantilever(r#"{ "line_loads": [ { "line": [1, 2], "per_length": [0, 0, 1] } ] }"#)
                .replace("[[0, 0, 0], [1, 0, 0]]", "[[0, 0, 0], [1, 0, 0], [1, 1, 0]]"),
            "loads.line_loads[0].line: the line from point 1 to point 2 covers mesh nodes but no beam element",
        ),
        (
            "pressure on a missing shell",
            cantilever(r#"{ "pressures": [ { "shell": 0, "pressure": 100 } ] }"#),
            "loads.pressures[0].shell",
        ),
        (
            "out-of-range gravity",
            cantilever(r#"{ "gravity": [0, 0, -1e300] }"#),
            "loads.gravity",
        ),
        (
            "out-of-range force",
            cantilever(r#"{ "point_loads": [ { "point": 1, "force": [0, 0, 1e13] } ] }"#),
            "loads.point_loads[0].force",
        ),
        (
            "static without loads",
            cantilever("{}"),
            ": loads: a static analysis needs loads",
        ),
        (
            "unconstrained structure",
            cantilever(r#"{ "gravity": [0, 0, -9.81] }"#).replace(
                r#""supports": [ { "at": { "point": 0 }, "fixed": ["ux", "uy", "uz", "rx", "ry", "rz"] } ],"#,
                r#""supports": [ { "at": { "point": 0 }, "fixed": ["ux", "uy", "rx", "ry", "rz"] } ],"#,
            ),
            "supports: the structure is not held against every rigid motion: free translation along z",
        ),
        (
            "a hinge left free",
            cantilever(r#"{ "gravity": [0, 0, -9.81] }"#).replace(
                r#""fixed": ["ux", "uy", "uz", "rx", "ry", "rz"]"#,
                r#""fixed": ["ux", "uy", "uz", "rx", "rz"]"#,
            ),
            "free rotation about y through [0, 0, 0]",
        ),
        (
            "point loads on an actuator",
            std::fs::read_to_string("cases/baseline.json").unwrap().replacen(
                "\"name\": \"baseline\",",
                "\"name\": \"baseline\", \"loads\": { \"point_loads\": [ { \"point\": 0, \"force\": [0, 0, 1] } ] },",
                1,
            ),
            "loads.point_loads: an actuator's points",
        ),
    ];
    for (label, json, expected) in cases {
        let (code, stderr) = cli(json);
        println!("{label}: exit {code}: {}", stderr.trim());
        assert_eq!(code, 2, "{label}: {stderr}");
        assert!(
            stderr.contains(expected),
            "{label}: expected {expected:?} in {stderr}"
        );
        assert!(
            !stderr.contains("NaN") && !stderr.contains("panicked"),
            "{label}: {stderr}"
        );
    }
}

#[test]
fn cli_writes_the_report_files() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("c.json");
    std::fs::write(
        &file,
        cantilever(r#"{ "point_loads": [ { "point": 1, "force": [0, 0, -10] } ] }"#),
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_flapmodal"))
        .args(["static", file.to_str().unwrap(), "--json", "--out"])
        .arg(dir.path().join("reports"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let printed: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let report = dir.path().join("reports/static-cantilever");
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(report.join("static.json")).unwrap())
            .unwrap();
    assert_eq!(printed, written);
    for f in [
        "displacements.csv",
        "beam_forces.csv",
        "static.vtu",
        "deformed.png",
        "deformed.svg",
        "report.md",
    ] {
        assert!(report.join(f).is_file(), "{f}");
    }
    let csv = std::fs::read_to_string(report.join("displacements.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3);
    let md = std::fs::read_to_string(report.join("report.md")).unwrap();
    assert!(md.contains("Deformation") || md.contains("deformed"));
}

// ───────────────────────────── the actuator under its own weight ─────────────────────────────

#[test]
fn actuator_sags_under_gravity() {
    // cases/baseline-gravity.json: the baseline actuator with gravity along −z (the mechanism
    // plane y–z vertical). The weight is carried by the supports, the compliant segment and
    // the drive spring; the reaction is the total mass times g (identity), the spar tip moves
    // down and the deflection stays elastic and small (its size is printed for the README).
    let d = Design::load(Path::new("cases/baseline-gravity.json")).unwrap();
    let expanded = d.expand_actuator("baseline-gravity").unwrap().unwrap();
    let a = statics::analyze_design(&d, "baseline-gravity").unwrap();
    let r = &a.result;
    assert!(relative(r.reaction.force[2], r.total_mass * 9.81).abs() < 1e-9);
    let tip = r.points[expanded.points.wing_tip.expect("a wing")]
        .displacement
        .unwrap();
    println!(
        "baseline under gravity: spar tip displacement {tip:?} m, largest {:.4e} m at {:?}, spar stress {:?} Pa, membrane von Mises {:.4e} Pa, strain energy {:.4e} J",
        r.max_displacement,
        r.max_displacement_at,
        r.beams.iter().map(|b| b.max_stress.unwrap_or(0.0)).fold(0.0, f64::max),
        r.shells.iter().map(|s| s.max_von_mises).fold(0.0, f64::max),
        r.strain_energy
    );
    assert!(tip[2] < 0.0);
    assert!(r.max_displacement > 0.0 && r.max_displacement < 1e-2);
}
