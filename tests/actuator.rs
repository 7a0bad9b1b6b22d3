//! Verification of the flapping-wing actuator model (issue 3): how an `actuator` section is
//! expanded into a frame-and-shell design, and what the expanded model does.
//!
//! Order: identities of the expanded geometry (joint points, the four-bar closed form, the spar
//! continuing the rocker, planform area, total mass by an independent hand computation), then
//! reference numbers (PRBM tip stiffness vs the beam's 3EI/L³, Howell; the baseline's time ratio
//! and limit crank angle, references.md), then the mechanism mode with and without drive
//! stiffness (Rayleigh's upper bound for the rigid mechanism motion), the PRBM vs the beam
//! representation of the compliant segment, the CLI contract, and bad input.
//!
//! Runtime: every FE case but the CLI run uses a coarse wing (6 × 2 shells, ≈ 250 DOF), so each
//! analysis takes tens of milliseconds in release mode.

mod common;

use common::{freudenstein_open, rocker_speed_ratio};
use std::f64::consts::{PI, TAU};

use approx::assert_relative_eq;
use flapmodal::design::actuator::ExpandedActuator;
use flapmodal::design::{Design, Joint};
use flapmodal::mechanism::{Grashof, MechanismError, PrbmSegment};
use flapmodal::mesh::Mesh;
use flapmodal::modal::{analyze, analyze_design, AnalysisOptions, ModalAnalysis, ModeKind};
use flapmodal::Error;
use nalgebra::Vector3;
use serde_json::{json, Value};

// ---------------------------------------------------------------------------------------------
// Fixtures
// ---------------------------------------------------------------------------------------------

/// The K = 1.1, ψ = 50° crank-rocker of the closed-form synthesis (a 8.9084, b 27.0163,
/// c 21.5561 mm on d = 30 mm, `examples/size_crank_rocker.rs`) with the battened 300 mm wing:
/// a fixed fixture, independent of the optimiser that writes `cases/baseline.json`.
const BASELINE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/fixtures/actuator-k1.1.json"
);

fn baseline_json() -> Value {
    let text = std::fs::read_to_string(BASELINE).expect("the actuator fixture is readable");
    serde_json::from_str(&text).expect("the actuator fixture is JSON")
}

/// The baseline with a 6 × 2 wing mesh (battens every 2 spanwise divisions): the mechanism and
/// the masses do not depend on the wing mesh, and the model is ~5× smaller.
fn coarse_json() -> Value {
    let mut v = baseline_json();
    v["actuator"]["wing"]["elements"] = json!([6, 2]);
    v
}

fn design(v: &Value, file: &str) -> Design {
    Design::from_json_str(&v.to_string(), file).expect("valid design")
}

fn expand(v: &Value, file: &str) -> ExpandedActuator {
    design(v, file)
        .expand_actuator(file)
        .expect("the actuator expands")
        .expect("the design has an actuator section")
}

fn options(modes: usize) -> AnalysisOptions {
    AnalysisOptions {
        modes: Some(modes),
        ..Default::default()
    }
}

fn analyze_expanded(ex: &ExpandedActuator, file: &str, modes: usize) -> ModalAnalysis {
    analyze(&ex.design, file, &options(modes)).expect("the expanded design analyses")
}

/// Rotation about the joint axis (global x) of the rocker at D in mode `i`, per unit modal mass.
fn rocker_rotation(a: &ModalAnalysis, ex: &ExpandedActuator, i: usize) -> f64 {
    let node = a.mesh.point_nodes[ex.points.rocker_d].expect("D is meshed");
    a.shapes[i][node * 6 + 3]
}

/// Index of the rocker-dominated (flapping) mode: the mode with the largest effective rotary
/// inertia Γ² about the hinge axis through D, Γ = φᵀ M r for the rigid rotation r of the whole
/// model about that axis (the rotational counterpart of Chopra's effective modal mass, §13.2).
fn flapping_mode(a: &ModalAnalysis, ex: &ExpandedActuator) -> usize {
    let d = Vector3::from(ex.design.points[ex.points.rocker_d]);
    let mut r = vec![0.0; a.mesh.node_count() * 6];
    for (n, x) in a.mesh.nodes.iter().enumerate() {
        // u = eₓ × (x − D), rotation eₓ.
        let rel = x - d;
        r[6 * n + 1] = -rel.z;
        r[6 * n + 2] = rel.y;
        r[6 * n + 3] = 1.0;
    }
    let mut mr = vec![0.0; r.len()];
    for (m, (i, j)) in a.system.m_full.iter() {
        mr[i] += m * r[j];
    }
    let gamma = |i: usize| -> f64 { a.shapes[i].iter().zip(&mr).map(|(p, q)| p * q).sum() };
    (0..a.shapes.len())
        .max_by(|&i, &j| gamma(i).abs().total_cmp(&gamma(j).abs()))
        .expect("at least one mode")
}

fn num(v: &Value) -> f64 {
    v.as_f64().expect("a number")
}

fn wrap_deg(x: f64) -> f64 {
    x.to_degrees().rem_euclid(360.0)
}

/// Section area from the design file's section description, m².
fn section_area(v: &Value, name: &str) -> f64 {
    let s = &v["sections"][name];
    if let Some(r) = s.get("rectangle") {
        num(&r["width"]) * num(&r["height"])
    } else if let Some(c) = s.get("circle") {
        PI / 4.0 * num(&c["diameter"]).powi(2)
    } else if let Some(t) = s.get("tube") {
        PI / 4.0 * (num(&t["outer_diameter"]).powi(2) - num(&t["inner_diameter"]).powi(2))
    } else {
        panic!("unexpected section {s}")
    }
}

fn density(v: &Value, material: &str) -> f64 {
    num(&v["materials"][material]["density"])
}

/// ρ A per unit length of a link/spar/batten spec `{section, material}`, kg/m.
fn line_density(v: &Value, spec: &Value, section_key: &str, material_key: &str) -> f64 {
    let section = spec[section_key].as_str().expect("section name");
    let material = spec[material_key].as_str().expect("material name");
    section_area(v, section) * density(v, material)
}

// ---------------------------------------------------------------------------------------------
// Identities of the expanded geometry
// ---------------------------------------------------------------------------------------------

/// Freudenstein's equation reproduces the references.md test vectors, so it can stand as the
/// independent closed form in the geometry tests below.
#[test]
fn freudenstein_reproduces_the_reference_vectors() {
    // references.md, four-bar table (open circuit, ω₂ = 28.2743 rad/s).
    for (l, t2, t3_deg, t4_deg, w4) in [
        ([2.0, 7.0, 9.0, 6.0], 0.3, 96.7313, 123.0613, -13.9307),
        ([2.0, 7.0, 9.0, 6.0], 1.7, 65.4821, 111.8723, 4.5883),
        ([8.0, 30.0, 20.0, 28.0], 0.3, 34.9419, 77.7760, -5.0723),
    ] {
        let (t3, t4) = freudenstein_open(l[0], l[1], l[2], l[3], t2);
        assert!((wrap_deg(t3) - t3_deg).abs() < 1e-4, "θ₃ {}", wrap_deg(t3));
        assert!((wrap_deg(t4) - t4_deg).abs() < 1e-4, "θ₄ {}", wrap_deg(t4));
        let ratio = rocker_speed_ratio(l[0], l[2], t2, t3, t4);
        assert_relative_eq!(ratio * TAU * 4.5, w4, max_relative = 1e-4);
    }
}

/// Joint points coincide, B = a(cos θ₂, sin θ₂) and C from the closed-form rocker angle in the
/// y–z plane, the spar continues the rocker beyond D, and the meshed planform is the trapezoid.
#[test]
fn expanded_geometry_matches_the_closed_forms() {
    let theta2_deg: f64 = 30.0;
    for model in ["prbm", "beam"] {
        let mut v = coarse_json();
        v["actuator"]["crank_angle_deg"] = json!(theta2_deg);
        v["actuator"]["compliant_segment"]["model"] = json!(model);
        let ex = expand(&v, model);
        let act = &v["actuator"];
        let (a, b, c, d) = (
            num(&act["crank"]),
            num(&act["coupler"]),
            num(&act["rocker"]),
            num(&act["ground"]),
        );
        let p = |i: usize| Vector3::from(ex.design.points[i]);
        let scale = d;

        // Revolute joints tie coincident points (mesh requirement) about the hinge axis x.
        assert!(!ex.design.joints.is_empty());
        for j in &ex.design.joints {
            let Joint::Revolute { points, axis, .. } = j;
            assert!((p(points[0]) - p(points[1])).norm() <= 1e-15 * scale);
            assert_eq!(*axis, [1.0, 0.0, 0.0]);
        }
        let pts = ex.points;
        // The named pairs are the two sides of the joints at A, B and C.
        assert_eq!(p(pts.ground_a), p(pts.crank_a));
        assert_eq!(p(pts.crank_b), p(pts.coupler_b));
        assert_eq!(p(pts.coupler_c), p(pts.rocker_c));

        // Mechanism (X, Y) → global (0, X, Y): A at the origin, D at (0, d, 0).
        let t2 = theta2_deg.to_radians();
        assert!(p(pts.ground_a).norm() <= 1e-15);
        assert!((p(pts.rocker_d) - Vector3::new(0.0, d, 0.0)).norm() <= 1e-15 * scale);
        let b_expected = Vector3::new(0.0, a * t2.cos(), a * t2.sin());
        assert!((p(pts.crank_b) - b_expected).norm() <= 1e-15 * scale);

        // C from Freudenstein's closed form (open circuit), and the link lengths hold.
        let (_, t4) = freudenstein_open(a, b, c, d, t2);
        let c_expected = Vector3::new(0.0, d + c * t4.cos(), c * t4.sin());
        let cpt = p(pts.rocker_c);
        assert!((cpt - c_expected).norm() <= 1e-12 * scale, "C {cpt:?}");
        assert_relative_eq!((cpt - p(pts.crank_b)).norm(), b, max_relative = 1e-12);
        assert_relative_eq!((cpt - p(pts.rocker_d)).norm(), c, max_relative = 1e-12);
        for i in [pts.crank_b, pts.coupler_c, pts.rocker_c] {
            assert_eq!(p(i).x, 0.0, "mechanism points lie in the y–z plane");
        }
        // The library's own kinematics agree with the report's linkage.
        let pos = ex
            .linkage
            .position(t2, flapmodal::mechanism::Circuit::Open)
            .unwrap();
        assert!((pos.rocker_angle - t4).sin().abs() < 1e-12);

        // The spar continues the rocker beyond D, one semi-span long.
        let span = num(&act["wing"]["semi_span"]);
        let dv = p(pts.rocker_d);
        let outward = (dv - cpt).normalize();
        let wing_tip = pts.wing_tip.expect("the actuator has a wing");
        assert!((p(wing_tip) - (dv + outward * span)).norm() <= 1e-14 * span);
        let spar = ex
            .design
            .beams
            .iter()
            .find(|l| l.section == act["wing"]["spar_section"].as_str().unwrap())
            .expect("a spar beam line");
        assert_eq!(spar.points, [pts.rocker_d, wing_tip]);

        // Planform: the meshed shells cover the trapezoid ½(root + tip)·span, in one plane
        // containing the spar and the chordwise direction −x.
        let (root, tip) = (
            num(&act["wing"]["root_chord"]),
            num(&act["wing"]["tip_chord"]),
        );
        let mesh = Mesh::generate(&ex.design, model).unwrap();
        let normal = outward.cross(&Vector3::new(-1.0, 0.0, 0.0));
        let mut area = 0.0;
        for s in &mesh.shells {
            let x = s.nodes.map(|n| mesh.nodes[n]);
            // Planar quadrilateral: area = ½ |d₁ × d₂| of its diagonals.
            area += 0.5 * (x[2] - x[0]).cross(&(x[3] - x[1])).norm();
            for xi in x {
                assert!((xi - dv).dot(&normal).abs() <= 1e-14 * span);
            }
        }
        assert_relative_eq!(area, 0.5 * (root + tip) * span, max_relative = 1e-12);
    }
}

/// Total mass of the FE model (rᵀMr of the consistent mass) equals the hand sum
/// Σ ρAL of the links + spar + battens + membrane ρ h S + gear mass (+ flexure for "beam").
#[test]
fn total_mass_equals_the_hand_computation() {
    for model in ["prbm", "beam"] {
        let mut v = coarse_json();
        v["actuator"]["compliant_segment"]["model"] = json!(model);
        let act = v["actuator"].clone();
        let links = &act["links"];
        let mut mass = 0.0;
        for (link, length) in [
            ("crank", "crank"),
            ("coupler", "coupler"),
            ("rocker", "rocker"),
        ] {
            mass += line_density(&v, &links[link], "section", "material") * num(&act[length]);
        }
        let wing = &act["wing"];
        let span = num(&wing["semi_span"]);
        let (root, tip) = (num(&wing["root_chord"]), num(&wing["tip_chord"]));
        mass += line_density(&v, wing, "spar_section", "spar_material") * span;
        let membrane_density = density(&v, wing["material"].as_str().unwrap());
        mass += membrane_density * num(&wing["thickness"]) * 0.5 * (root + tip) * span;
        // Battens at the root and at `count` equal stations out to the tip, one chord long.
        let battens = &wing["battens"];
        let count = battens["count"].as_u64().unwrap() as usize;
        let batten_density = line_density(&v, battens, "section", "material");
        for k in 0..=count {
            let t = k as f64 / count as f64;
            mass += batten_density * (root + (tip - root) * t);
        }
        mass += num(&act["drive"]["gear_mass"]);
        if model == "beam" {
            let seg = &act["compliant_segment"];
            mass += line_density(&v, seg, "section", "material") * num(&seg["length"]);
        }
        let ex = expand(&v, model);
        let a = analyze_expanded(&ex, model, 2);
        assert_relative_eq!(a.result.total_mass, mass, max_relative = 1e-12);
    }
}

// ---------------------------------------------------------------------------------------------
// Reference numbers
// ---------------------------------------------------------------------------------------------

/// Issue 3: "the PRBM tip stiffness of a cantilevered segment within 5 % of the beam
/// element's". The FE tip stiffness of a plain cantilever with the flexure's section, material
/// and length comes from its first bending frequency with a tip mass M ≫ beam mass m:
/// k = M ω² (1 + (33/140) m/M) (Rayleigh's tip-mass correction; m/M ≈ 1e-4 here).
#[test]
fn prbm_tip_stiffness_is_within_5_percent_of_the_fe_cantilever() {
    let v = baseline_json();
    let seg = &v["actuator"]["compliant_segment"];
    let length = num(&seg["length"]);
    let section = v["sections"][seg["section"].as_str().unwrap()].clone();
    let material_name = seg["material"].as_str().unwrap();
    let material = v["materials"][material_name].clone();
    let tip_mass = 1.0; // kg, ≈ 1e4 × the flexure's 1.13e-4 kg
    let plain = json!({
        "name": "flexure-cantilever",
        "units": "SI",
        "materials": { "m": material },
        "sections": { "s": section },
        "points": [[0.0, 0.0, 0.0], [length, 0.0, 0.0]],
        // Default orientation: local z = global z, so the 0.15 mm width lies along y and
        // the weak-axis bending (iz) is the uy deflection, as in the actuator's plane.
        "beams": [{ "points": [0, 1], "section": "s", "material": "m", "elements": 8 }],
        "point_masses": [{ "point": 1, "mass": tip_mass }],
        "supports": [{ "at": { "point": 0 }, "fixed": ["ux", "uy", "uz", "rx", "ry", "rz"] }],
        "modes": 2
    });
    let d = design(&plain, "flexure-cantilever");
    let a = analyze_design(&d, "flexure-cantilever", &options(1)).unwrap();
    let mode = &a.result.modes[0];
    assert_eq!(mode.kind, ModeKind::Elastic);
    // The first mode bends the weak axis: the tip moves along y.
    assert!(mode.effective_mass_fraction.uy > 0.99);

    let (w, h) = (
        num(&v["sections"]["flexure"]["rectangle"]["width"]),
        num(&v["sections"]["flexure"]["rectangle"]["height"]),
    );
    let (e, rho) = (
        num(&v["materials"][material_name]["youngs_modulus"]),
        num(&v["materials"][material_name]["density"]),
    );
    let ei = e * h * w.powi(3) / 12.0;
    let beam_mass = rho * w * h * length;
    let k_fe =
        tip_mass * mode.angular_frequency.powi(2) * (1.0 + 33.0 / 140.0 * beam_mass / tip_mass);
    // Identity first: the FE cantilever is Euler–Bernoulli's 3EI/L³ (Hermite cubics are
    // exact for a tip load; Timoshenko shear adds (w/L)² ≈ 1e-4; the Rayleigh correction
    // leaves O((m/M)²)).
    let k_beam = 3.0 * ei / length.powi(3);
    assert_relative_eq!(k_fe, k_beam, max_relative = 1e-3);

    // PRBM with the design's constants (γ = 0.85, K_Θ = 2.65) and Howell's transverse-load
    // constants (0.8517, 2.676): K_Θ EI/(γ L³) = 3.118 and 3.142 EI/L³ (references.md).
    let mut segment = PrbmSegment::new(length, e, ei / e, w / 2.0).unwrap();
    for (gamma, k_theta) in [
        (num(&seg["gamma"]), num(&seg["stiffness_coefficient"])),
        (0.8517, 2.676),
    ] {
        segment.gamma = gamma;
        segment.stiffness_coefficient = k_theta;
        let k_prbm = segment.small_deflection_tip_stiffness();
        assert_relative_eq!(
            k_prbm,
            k_theta / gamma * ei / length.powi(3),
            max_relative = 1e-12
        );
        let ratio = k_prbm / k_fe;
        assert!((ratio - 1.0).abs() < 0.05, "PRBM/FE tip stiffness {ratio}");
        assert_relative_eq!(ratio, k_theta / (3.0 * gamma), max_relative = 1e-3);
    }
}

/// Time ratio K and limit crank angle θ of the baseline from the dead-centre triangles
/// (Norton §3.4: A, B, C collinear at AC = b ± a), against the report and the synthesis target
/// K = 1.1 ⇒ θ = 180°(K − 1)/(K + 1) = 8.5714° (references.md).
#[test]
fn baseline_time_ratio_and_limit_angle_match_the_synthesis_target() {
    let v = baseline_json();
    let act = &v["actuator"];
    let l = [
        num(&act["crank"]),
        num(&act["coupler"]),
        num(&act["rocker"]),
        num(&act["ground"]),
    ];
    let time_ratio = |[a, b, c, d]: [f64; 4]| {
        let crank_line = |r: f64| ((d * d + r * r - c * c) / (2.0 * d * r)).acos();
        let theta = crank_line(b - a) - crank_line(b + a);
        (PI + theta) / (PI - theta)
    };
    let k = time_ratio(l);
    let ex = expand(&v, "baseline");
    assert_eq!(ex.mechanism.grashof, Grashof::CrankRocker);
    assert_relative_eq!(ex.mechanism.time_ratio, k, max_relative = 1e-12);

    // "Within the synthesis precision": the file gives the lengths to 0.1 µm, so each may be
    // off by 0.05 µm; propagate that rounding to K by finite differences.
    let rounding = 0.05e-6;
    let mut dk = 0.0;
    for i in 0..4 {
        let (mut up, mut down) = (l, l);
        up[i] += rounding;
        down[i] -= rounding;
        dk += 0.5 * (time_ratio(up) - time_ratio(down)).abs();
    }
    assert!(dk > 0.0 && dk < 1e-4);
    assert!(
        (ex.mechanism.time_ratio - 1.1).abs() <= dk,
        "K {} ± {dk}",
        ex.mechanism.time_ratio
    );
    let theta_target = 180.0 * 0.1 / 2.1; // 8.5714°
                                          // dθ/dK = 360°/(K + 1)².
    let dtheta = 360.0 / 2.1f64.powi(2) * dk;
    assert!((ex.mechanism.limit_crank_angle_deg - theta_target).abs() <= dtheta);
    assert!((theta_target - 8.5714).abs() < 1e-4);
}

// ---------------------------------------------------------------------------------------------
// The mechanism mode
// ---------------------------------------------------------------------------------------------

/// Rayleigh's quotient of the rigid mechanism motion (the four-bar turning as rigid links
/// about A and D, the wing swinging rigidly with the rocker), for a rocker rate ω₄ = 1 and the
/// PRBM spring at D as the only stiffness: ω_R² = k / J with J = 2T/ω₄², T the kinetic energy.
/// The rotary inertia of beam and shell cross-sections is left out, so J is slightly low and
/// ω_R an upper bound on the FE's lowest eigenvalue (Rayleigh's principle).
fn rigid_mechanism_frequency_hz(v: &Value, k: f64) -> f64 {
    let act = &v["actuator"];
    let (a, b, c, d) = (
        num(&act["crank"]),
        num(&act["coupler"]),
        num(&act["rocker"]),
        num(&act["ground"]),
    );
    let t2 = num(&act["crank_angle_deg"]).to_radians();
    let (t3, t4) = freudenstein_open(a, b, c, d, t2);
    let w2 = 1.0 / rocker_speed_ratio(a, c, t2, t3, t4); // crank rate for ω₄ = 1
    let links = &act["links"];
    let rho_a = |link: &str| line_density(v, &links[link], "section", "material");
    // Uniform bars: about a fixed end m L²/3; a bar with end velocities v₁, v₂ has
    // T = (m/6)(v₁² + v₁·v₂ + v₂²).
    let mut j = rho_a("crank") * a * a.powi(2) / 3.0 * w2 * w2;
    j += rho_a("rocker") * c * c.powi(2) / 3.0;
    let vb = Vector3::new(-t2.sin(), t2.cos(), 0.0) * (a * w2);
    let vc = Vector3::new(-t4.sin(), t4.cos(), 0.0) * c;
    j += rho_a("coupler") * b / 3.0 * (vb.norm_squared() + vb.dot(&vc) + vc.norm_squared());
    // Gear and reflected motor inertia on the crank.
    let drive = &act["drive"];
    let j_crank = num(&drive["gear_inertia"])
        + num(&drive["motor_rotor_inertia"]) * num(&drive["gear_ratio"]).powi(2);
    j += j_crank * w2 * w2;
    // Wing about the x axis through D: every point sits at its spanwise distance s from it.
    let wing = &act["wing"];
    let s = num(&wing["semi_span"]);
    let (root, tip) = (num(&wing["root_chord"]), num(&wing["tip_chord"]));
    j += line_density(v, wing, "spar_section", "spar_material") * s.powi(3) / 3.0;
    let rho_h = density(v, wing["material"].as_str().unwrap()) * num(&wing["thickness"]);
    // ∫₀ˢ x² (root + (tip − root) x/s) dx
    j += rho_h * (root * s.powi(3) / 3.0 + (tip - root) * s.powi(3) / 4.0);
    let battens = &wing["battens"];
    let count = battens["count"].as_u64().unwrap() as usize;
    for i in 0..=count {
        let t = i as f64 / count as f64;
        let chord = root + (tip - root) * t;
        j += line_density(v, battens, "section", "material") * chord * (s * t).powi(2);
    }
    (k / j).sqrt() / TAU
}

/// With `drive.stiffness: "free"` only the compliant segment holds the linkage: the lowest mode
/// is the mechanism swinging the wing, just below the rigid-mechanism Rayleigh bound
/// ω_R² = k_PRBM / J, with (nearly) all its strain energy in the PRBM spring: a mechanism mode
/// (issue 3: "without drive stiffness the mechanism mode must be reported as a rigid/mechanism
/// mode, not as an elastic one"). A torsional drive or a locked crank removes it: every mode is
/// elastic and nothing is left near ω_R.
#[test]
fn mechanism_mode_appears_without_drive_stiffness_and_disappears_with_it() {
    let mut v = coarse_json();
    v["actuator"]["drive"]["stiffness"] = json!("free");
    let ex = expand(&v, "free");
    let a = analyze_expanded(&ex, "free", 6);
    let f_r = rigid_mechanism_frequency_hz(&v, ex.mechanism.prbm_stiffness);
    let m1 = &a.result.modes[0];
    assert_eq!(
        flapping_mode(&a, &ex),
        0,
        "mode 1 is the rocker-dominated mode"
    );
    assert_eq!(m1.kind, ModeKind::Mechanism);
    // Everything but the spring is nearly rigid: the wing's flexing under the swing stores a
    // share of order (f₁/f₂)² ≤ 1/400 (the next mode is ≥ 20 f_R, checked below).
    let share = m1.strain_energy_fraction["compliant segment"];
    assert!(share >= 1.0 - 1.0 / 400.0, "PRBM share {share}");
    assert!(a.result.modes[1..]
        .iter()
        .all(|m| m.kind == ModeKind::Elastic));
    // Rayleigh: λ₁ ≤ R(rigid mechanism motion). The wing's flexibility lowers the mode; with
    // the next mode far above (≥ 20 f_R, checked below) the coupling lowers it by
    // O((f₁/f₂)²) ≲ 0.25 %, so 1 % bounds it from below.
    assert!(
        m1.frequency_hz <= f_r * (1.0 + 1e-9),
        "{} > {f_r}",
        m1.frequency_hz
    );
    assert!(
        m1.frequency_hz >= 0.99 * f_r,
        "{} vs {f_r}",
        m1.frequency_hz
    );
    assert!(a.result.modes[1].frequency_hz >= 20.0 * f_r);
    // The mode swings the wing as a rigid body about D: the tip moves by θ_D × semi-span.
    let tip = a.mesh.point_nodes[ex.points.wing_tip.expect("a wing")].unwrap();
    let u_tip = Vector3::from_column_slice(&a.shapes[0][6 * tip..6 * tip + 3]).norm();
    let span = num(&v["actuator"]["wing"]["semi_span"]);
    assert_relative_eq!(
        rocker_rotation(&a, &ex, 0).abs() * span,
        u_tip,
        max_relative = 0.05
    );

    for stiffness in [json!(5.0), json!("locked")] {
        let mut w = coarse_json();
        w["actuator"]["drive"]["stiffness"] = stiffness.clone();
        let ex = expand(&w, "driven");
        let a = analyze_expanded(&ex, "driven", 6);
        for m in &a.result.modes {
            assert_eq!(m.kind, ModeKind::Elastic, "{stiffness}: mode {}", m.mode);
        }
        // The drive, reflected to the rocker as k_drive (ω₂/ω₄)² ≫ k_PRBM, or a locked crank
        // stiffens the mechanism motion by orders of magnitude: no mode is left near f_R.
        assert!(
            a.result.modes[0].frequency_hz > 3.0 * f_r,
            "{stiffness}: {} Hz",
            a.result.modes[0].frequency_hz
        );
    }
}

/// With an ideal pin at D (`"model": "pin"`) and a free drive the four-bar has one degree of
/// freedom with zero stiffness: exactly one rigid mode at 0 Hz, and none once the drive is
/// given a stiffness.
#[test]
fn free_drive_gives_exactly_one_rigid_mode() {
    let mut v = coarse_json();
    v["actuator"]["drive"]["stiffness"] = json!("free");
    v["actuator"]["compliant_segment"]["model"] = json!("pin");
    let a = analyze_design(&design(&v, "free"), "free", &options(6)).unwrap();
    let mut stiff = v.clone();
    stiff["actuator"]["drive"]["stiffness"] = json!(5.0);
    let b = analyze_design(&design(&stiff, "stiff"), "stiff", &options(6)).unwrap();
    assert!(b.result.modes.iter().all(|m| m.kind == ModeKind::Elastic));
    let rigid: Vec<_> = a
        .result
        .modes
        .iter()
        .filter(|m| m.kind == ModeKind::Rigid)
        .collect();
    assert_eq!(
        rigid.len(),
        1,
        "modes: {:?}",
        a.result
            .modes
            .iter()
            .map(|m| (m.kind, m.frequency_hz))
            .collect::<Vec<_>>()
    );
    assert_eq!(rigid[0].frequency_hz, 0.0);
}

// ---------------------------------------------------------------------------------------------
// PRBM vs beam representation of the compliant segment
// ---------------------------------------------------------------------------------------------

/// Free drive: only the compliant segment holds the linkage. In the `"beam"` model the rocker
/// turns about its pivot at D exactly as in the PRBM, and the segment is a straight cantilever
/// of length L clamped (1 − γ)L behind D whose free end is pinned to the rocker γL from D: a
/// rocker turn δθ moves that end sideways by γL δθ against the Euler–Bernoulli tip stiffness
/// 3EI/L³ with no end moment (the pin), so the segment resists the rocker with 3γ²EI/L, where
/// the PRBM spring is γ K_Θ EI/L. The constants that apply are Howell's *end-force* ones: a
/// fixed–pinned segment carries a force at its pinned end and no moment (Howell 2001 §5.1;
/// γ 0.8517, K_Θ 2.676 for a transverse force, 0.85 / 2.65 averaged over force directions,
/// docs/references.md). His end-moment constants (γ 0.7346, K_Θ 1.5164, §5.3) describe a
/// segment whose free end is clamped to a body that loads it by a moment, which is not this
/// construction. Both models swing the same inertia (wing, rocker, four-bar; the segment's
/// own 1.1e-4 kg lies within 16 mm of D and adds < 1e-6 of it), so the mechanism modes stand in
/// the ratio √(3γ/K_Θ) of the small-deflection tip stiffnesses (references.md: K_Θ EI/(γL³) vs
/// 3EI/L³): 0.981 (0.85 / 2.65) and 0.977 (0.8517 / 2.676). Band 0.5 %: shear deformation of
/// the strip, 12EI/(κGAL²) ≈ 1e-4, and the segment's mass are the only other differences.
/// Run on the fixture (γL = 13.6 mm < c: the segment is pinned to the rocker between D and C)
/// and on the shipped baseline (γL = c: pinned at C, together with the coupler).
#[test]
fn prbm_and_beam_mechanism_modes_stand_in_the_end_force_stiffness_ratio() {
    let shipped = {
        let text =
            std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/baseline.json"))
                .unwrap();
        let mut v: Value = serde_json::from_str(&text).unwrap();
        v["actuator"]["wing"]["elements"] = json!([6, 2]);
        v["actuator"]["wing"]["battens"]["count"] = json!(3);
        v
    };
    for (label, base, constants) in [
        (
            "fixture",
            coarse_json(),
            vec![(0.85_f64, 2.65_f64), (0.8517, 2.676)],
        ),
        ("cases/baseline.json", shipped, vec![(0.85, 2.65)]),
    ] {
        for (gamma, k_theta) in constants {
            let mut f = [0.0; 2];
            for (i, model) in ["prbm", "beam"].iter().enumerate() {
                let mut v = base.clone();
                v["actuator"]["drive"]["stiffness"] = json!("free");
                let seg = &mut v["actuator"]["compliant_segment"];
                seg["model"] = json!(model);
                seg["gamma"] = json!(gamma);
                seg["stiffness_coefficient"] = json!(k_theta);
                let ex = expand(&v, model);
                assert!(ex.warnings.is_empty(), "{label} {model}: {:?}", ex.warnings);
                let a = analyze_expanded(&ex, model, 4);
                assert_eq!(flapping_mode(&a, &ex), 0, "{label} {model}");
                assert_eq!(
                    a.result.modes[0].kind,
                    ModeKind::Mechanism,
                    "{label} {model}"
                );
                f[i] = a.result.modes[0].frequency_hz;
            }
            let expected = (3.0 * gamma / k_theta).sqrt();
            let ratio = f[1] / f[0];
            assert!(
                (ratio / expected - 1.0).abs() < 0.005,
                "{label}, γ {gamma}, K_Θ {k_theta}: beam/PRBM {ratio} (prbm {} Hz, beam {} Hz), expected {expected}",
                f[0],
                f[1]
            );
        }
    }
}

/// Issue 11: with the shipped drive (5 N·m/rad) the PRBM and the beam representation give the
/// same flapping mode on the shipped baseline and optimized designs (full meshes, as shipped).
/// Expected difference: the segment stores a share s ≈ 1e-3 of the mode's strain energy and
/// the two representations' segment stiffnesses differ by 1 − 3γ/K_Θ = 3.8 % (previous test),
/// so the frequencies differ by about ½ s · 3.8 % ≈ 2e-5 (first-order perturbation of the
/// Rayleigh quotient). Asserted: 1e-3 (the estimate with a 50× margin for the segment's mass
/// and the wing's share of the mode; well inside the 5 %). The energy split agrees too.
#[test]
fn prbm_and_beam_give_the_same_flapping_mode_with_the_drive_on() {
    for file in ["cases/baseline.json", "cases/optimized.json"] {
        let text = std::fs::read_to_string(format!("{}/{file}", env!("CARGO_MANIFEST_DIR")))
            .expect("shipped case");
        let base: Value = serde_json::from_str(&text).unwrap();
        assert_eq!(base["actuator"]["drive"]["stiffness"], json!(5.0));
        let mut modes = Vec::new();
        for model in ["prbm", "beam"] {
            let mut v = base.clone();
            v["actuator"]["compliant_segment"]["model"] = json!(model);
            let ex = expand(&v, file);
            assert!(ex.warnings.is_empty(), "{file} {model}: {:?}", ex.warnings);
            let a = analyze_expanded(&ex, file, 3);
            let i = flapping_mode(&a, &ex);
            assert_eq!(i, 0, "{file} {model}: the flapping mode is mode 1");
            let m = a.result.modes[i].clone();
            assert_eq!(m.kind, ModeKind::Elastic, "{file} {model}");
            let share = m.strain_energy_fraction["compliant segment"];
            assert!(share < 2e-3, "{file} {model}: segment share {share}");
            modes.push(m);
        }
        let (p, b) = (&modes[0], &modes[1]);
        let rel = (b.frequency_hz / p.frequency_hz - 1.0).abs();
        assert!(
            rel < 1e-3,
            "{file}: prbm {} Hz vs beam {} Hz",
            p.frequency_hz,
            b.frequency_hz
        );
        let drive = |m: &flapmodal::modal::Mode| m.strain_energy_fraction["drive"];
        assert!((drive(p) - drive(b)).abs() < 1e-3, "{file}: drive shares");
    }
}

/// Geometry the PRBM cannot represent faithfully is flagged with the key it concerns: a
/// segment whose pinned end falls within one rocker element of the coupler joint C (two pins
/// a sliver apart, a sliver element between them) and a segment shorter than ten times its
/// in-plane depth (the PRBM constants are Euler–Bernoulli results). The fixture has neither.
#[test]
fn segment_geometry_the_prbm_cannot_represent_is_warned_about() {
    let v = coarse_json();
    assert!(expand(&v, "fixture").warnings.is_empty());
    let act = &v["actuator"];
    let (c, gamma) = (num(&act["rocker"]), num(&act["compliant_segment"]["gamma"]));
    let elements = act["links"]["rocker"]["elements"].as_u64().unwrap() as f64;
    // Pinned end half a rocker element short of C.
    let mut near_c = v.clone();
    near_c["actuator"]["compliant_segment"]["length"] = json!((c - 0.5 * c / elements) / gamma);
    for model in ["prbm", "beam"] {
        near_c["actuator"]["compliant_segment"]["model"] = json!(model);
        let w = expand(&near_c, model).warnings;
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(
            w[0].starts_with("actuator.compliant_segment.length"),
            "{w:?}"
        );
        assert!(w[0].contains("coupler joint C"), "{w:?}");
    }
    // Exactly at C (γL = c) is Howell's compliant rocker pinned to the coupler: no warning.
    let mut at_c = v.clone();
    at_c["actuator"]["compliant_segment"]["length"] = json!(c / gamma);
    at_c["actuator"]["compliant_segment"]["model"] = json!("beam");
    assert!(expand(&at_c, "at C").warnings.is_empty());
    // 1 mm of a 0.15 mm strip: L/h = 6.7.
    let mut stubby = v.clone();
    stubby["actuator"]["compliant_segment"]["length"] = json!(0.001);
    let w = expand(&stubby, "stubby").warnings;
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].contains("in-plane depth"), "{w:?}");
    // The analysis report carries them.
    let a = analyze_design(&design(&stubby, "stubby"), "stubby", &options(2)).unwrap();
    assert!(a
        .result
        .warnings
        .iter()
        .any(|s| s.contains("in-plane depth")));
}

// ---------------------------------------------------------------------------------------------
// CLI contract
// ---------------------------------------------------------------------------------------------

/// `flapmodal analyze --json` of an actuator design carries the mechanism contract.
#[test]
fn cli_analyze_json_has_the_mechanism_contract() {
    let out = tempfile::tempdir().unwrap();
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_flapmodal"))
        .args(["analyze", BASELINE, "--json", "--out"])
        .arg(out.path())
        .output()
        .expect("the CLI runs");
    assert!(
        run.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    let report: Value = serde_json::from_slice(&run.stdout).expect("stdout is JSON");
    let mech = report["mechanism"].as_object().expect("a mechanism object");
    for key in [
        "crank",
        "coupler",
        "rocker",
        "ground",
        "grashof",
        "time_ratio",
        "limit_crank_angle_deg",
        "rocker_swing_deg",
        "transmission_angle_min_deg",
        "transmission_angle_max_deg",
        "rocker_angular_velocity_std_deg_s",
        "prbm_stiffness",
        "potential_energy_min",
        "potential_energy_max",
    ] {
        assert!(mech.contains_key(key), "missing mechanism.{key}");
        if key != "grashof" {
            assert!(mech[key].as_f64().is_some_and(f64::is_finite), "{key}");
        }
    }
    assert_eq!(mech["grashof"], "crank-rocker");
    // Same numbers as the library (time ratio and θ checked against references.md above).
    let ex = expand(&baseline_json(), "baseline");
    assert_relative_eq!(
        num(&mech["time_ratio"]),
        ex.mechanism.time_ratio,
        max_relative = 1e-12
    );
    assert!((num(&mech["time_ratio"]) - 1.1).abs() < 1e-4);
    assert!((num(&mech["limit_crank_angle_deg"]) - 180.0 * 0.1 / 2.1).abs() < 1e-3);
    // k = γ K_Θ E I / L for the flexure (references.md, Howell).
    let k = 0.85 * 2.65 * 206e9 * (0.006 * 0.00015f64.powi(3) / 12.0) / 0.016;
    assert_relative_eq!(num(&mech["prbm_stiffness"]), k, max_relative = 1e-12);
    assert!(num(&mech["potential_energy_min"]) <= num(&mech["potential_energy_max"]));
    assert!(out.path().join("baseline").join("modal.json").is_file());
}

// ---------------------------------------------------------------------------------------------
// Bad input
// ---------------------------------------------------------------------------------------------

/// The error of expanding/analysing `v`, which must be an input error at a key `actuator…`.
fn actuator_error(v: &Value) -> Error {
    let d = design(v, "bad.json");
    let err = analyze_design(&d, "bad.json", &options(2)).expect_err("bad actuator input");
    assert!(err.is_input_error(), "{err}");
    let path = match &err {
        Error::Invalid { path, .. } | Error::Mechanism { path, .. } => path.clone(),
        other => panic!("unexpected error kind: {other}"),
    };
    assert!(path.starts_with("actuator"), "path {path:?} in {err}");
    assert!(err.to_string().contains("bad.json"), "{err}");
    err
}

fn mechanism_source(err: &Error) -> &MechanismError {
    match err {
        Error::Mechanism { source, .. } => source,
        other => panic!("expected a mechanism error, got {other}"),
    }
}

#[test]
fn a_double_rocker_is_refused() {
    // Coupler shortest (8 + 30 < 20 + 25): Grashof double-rocker (Norton §2.12).
    let mut v = coarse_json();
    for (k, x) in [
        ("crank", 0.020),
        ("coupler", 0.008),
        ("rocker", 0.025),
        ("ground", 0.030),
    ] {
        v["actuator"][k] = json!(x);
    }
    let err = actuator_error(&v);
    assert_eq!(
        mechanism_source(&err),
        &MechanismError::NotCrankRocker {
            class: Grashof::DoubleRocker
        }
    );
}

#[test]
fn a_linkage_that_cannot_assemble_is_refused() {
    // d > a + b + c: the loop never closes (non-Grashof, 1 + 50 > 5 + 5).
    let mut v = coarse_json();
    for (k, x) in [
        ("crank", 0.001),
        ("coupler", 0.005),
        ("rocker", 0.005),
        ("ground", 0.05),
    ] {
        v["actuator"][k] = json!(x);
    }
    let err = actuator_error(&v);
    assert!(matches!(
        mechanism_source(&err),
        MechanismError::NotCrankRocker {
            class: Grashof::NonGrashof
        } | MechanismError::CannotAssemble { .. }
    ));
}

#[test]
fn a_flexure_longer_than_the_rocker_is_refused() {
    // γL = 0.85 × 0.03 = 25.5 mm > c = 21.56 mm.
    let mut v = coarse_json();
    v["actuator"]["compliant_segment"]["length"] = json!(0.03);
    let err = actuator_error(&v);
    match mechanism_source(&err) {
        MechanismError::FlexureLongerThanRocker {
            pseudo_rigid_link,
            rocker,
        } => {
            assert_relative_eq!(*pseudo_rigid_link, 0.85 * 0.03, max_relative = 1e-12);
            assert_eq!(*rocker, 0.0215561);
        }
        other => panic!("unexpected {other}"),
    }
}

#[test]
fn missing_section_and_material_names_are_named() {
    for (pointer, key) in [
        (
            "/actuator/links/crank/section",
            "actuator.links.crank.section",
        ),
        (
            "/actuator/links/rocker/material",
            "actuator.links.rocker.material",
        ),
        (
            "/actuator/compliant_segment/section",
            "actuator.compliant_segment.section",
        ),
        ("/actuator/wing/spar_section", "actuator.wing.spar_section"),
        ("/actuator/wing/material", "actuator.wing.material"),
        (
            "/actuator/wing/battens/section",
            "actuator.wing.battens.section",
        ),
    ] {
        let mut v = coarse_json();
        *v.pointer_mut(pointer).unwrap() = json!("no_such_name");
        let err = actuator_error(&v);
        match &err {
            Error::Invalid { path, message, .. } => {
                assert_eq!(path, key);
                assert!(message.contains("no_such_name"), "{message}");
            }
            other => panic!("{key}: unexpected {other}"),
        }
    }
}

#[test]
fn an_actuator_with_explicit_features_is_refused() {
    let mut v = coarse_json();
    v["points"] = json!([[0.0, 0.0, 0.0]]);
    let err = actuator_error(&v);
    assert!(
        matches!(&err, Error::Invalid { path, .. } if path == "actuator"),
        "{err}"
    );
}

#[test]
fn cli_reports_bad_actuator_input_with_exit_code_2() {
    let dir = tempfile::tempdir().unwrap();
    let mut v = coarse_json();
    v["actuator"]["links"]["coupler"]["section"] = json!("no_such_name");
    let file = dir.path().join("bad.json");
    std::fs::write(&file, v.to_string()).unwrap();
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_flapmodal"))
        .arg("analyze")
        .arg(&file)
        .arg("--out")
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        stderr.contains("actuator.links.coupler.section"),
        "{stderr}"
    );
}

/// A loss factor on a `"pin"` segment has nothing to act on (the pin stores no strain
/// energy): a warning naming the key, and the damping ratios equal those of the same pin
/// without it (the same model, so equal to round-off).
#[test]
fn a_loss_factor_on_a_pinned_segment_is_warned_about() {
    let mut v = coarse_json();
    v["actuator"]["compliant_segment"]["model"] = json!("pin");
    assert!(expand(&v, "pin").warnings.is_empty());
    let plain = analyze_design(&design(&v, "pin"), "pin", &options(2)).unwrap();
    v["actuator"]["compliant_segment"]["loss_factor"] = json!(0.05);
    let w = expand(&v, "pin with eta").warnings;
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].starts_with("actuator.compliant_segment.loss_factor") && w[0].contains("pin"),
        "{w:?}"
    );
    let damped = analyze_design(&design(&v, "pin with eta"), "pin with eta", &options(2)).unwrap();
    for (a, b) in plain.result.modes.iter().zip(&damped.result.modes) {
        assert_eq!(a.damping_ratio, b.damping_ratio);
    }
}
