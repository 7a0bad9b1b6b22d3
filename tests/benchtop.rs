//! Bench-top linkages (issue 14): an actuator without a wing (the rocker alone, its load a
//! payload) and without a compliant segment (a plain pin at D), checked against closed forms
//! computed here from the four-bar's own kinematics — rigid inverse dynamics by the rate of the
//! kinetic energy, the quasi-static flexible limit by the drive spring's wind-up, the first mode
//! by Rayleigh's quotient of the rigid mechanism — and the new bounds.
//!
//! The design is the shipped `cases/benchtop-rocker.json` (118 DOF): aluminium bars (E 69 GPa,
//! ρ 2700 kg/m³, 6 mm wide in the mechanism plane, 4 mm along the joint axis), a 15/55/40/60 mm
//! crank-rocker, a 50 g payload (1e-6 kg·m²) at the rocker's end C, a 2 N·m/rad drive.

mod common;

use std::f64::consts::TAU;
use std::process::{Command, Output};

use flapmodal::design::Design;
use flapmodal::dynamics::{cycle, CycleAnalysis, CycleOptions};
use flapmodal::modal::{analyze_design, AnalysisOptions};
use serde_json::{json, Value};

const CASE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/cases/benchtop-rocker.json");

fn case_json() -> Value {
    serde_json::from_str(&std::fs::read_to_string(CASE).expect("shipped case")).unwrap()
}

fn design(v: &Value) -> Design {
    Design::from_json_str(&v.to_string(), "benchtop.json").unwrap()
}

fn run(v: &Value, options: &CycleOptions) -> CycleAnalysis {
    cycle(&design(v), "benchtop.json", options).unwrap()
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn flapmodal(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_flapmodal"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run flapmodal")
}

/// The linkage and its rigid bodies as written in the case file, for the closed forms below.
struct Rig {
    a: f64,
    b: f64,
    c: f64,
    d: f64,
    /// Mass per length ρA and in-plane section width w of the (identical) link bars.
    rho_a: f64,
    width: f64,
    /// Payload mass and inertia at distance `payload_at` from D toward C.
    payload: (f64, f64, f64),
    /// Gear inertia plus the reflected motor rotor inertia N² J, on the crank.
    crank_extra_inertia: f64,
    drive_stiffness: f64,
}

impl Rig {
    fn of(v: &Value) -> Self {
        let act = &v["actuator"];
        let bar = &v["sections"]["bar"]["rectangle"];
        let (w, h) = (num(&bar["width"]), num(&bar["height"]));
        let rho = num(&v["materials"]["aluminium"]["density"]);
        for link in ["crank", "coupler", "rocker"] {
            assert_eq!(act["links"][link]["section"], "bar");
            assert_eq!(act["links"][link]["material"], "aluminium");
        }
        let p = &act["payloads"][0];
        assert_eq!(p["link"], "rocker");
        assert_eq!(act["payloads"].as_array().unwrap().len(), 1);
        let drive = &act["drive"];
        Rig {
            a: num(&act["crank"]),
            b: num(&act["coupler"]),
            c: num(&act["rocker"]),
            d: num(&act["ground"]),
            rho_a: rho * w * h,
            width: w,
            payload: (num(&p["mass"]), num(&p["inertia"]), num(&p["distance"])),
            crank_extra_inertia: num(&drive["gear_inertia"])
                + num(&drive["motor_rotor_inertia"]) * num(&drive["gear_ratio"]).powi(2),
            drive_stiffness: num(&drive["stiffness"]),
        }
    }

    /// Coupler and rocker angles θ₃, θ₄ on the open circuit: Freudenstein's equation
    /// K₁ cos θ₄ − K₂ cos θ₂ + K₃ = cos(θ₂ − θ₄) solved as the half-angle quadratic (Norton,
    /// *Design of Machinery*, §4.5, the "−√" root), θ₃ from the closed loop.
    fn angles(&self, t2: f64) -> (f64, f64) {
        common::freudenstein_open(self.a, self.b, self.c, self.d, t2)
    }

    /// ω₃/ω₂ = a sin(θ₄ − θ₂)/(b sin(θ₃ − θ₄)), ω₄/ω₂ = a sin(θ₂ − θ₃)/(c sin(θ₄ − θ₃))
    /// (Norton §6.7).
    fn speed_ratios(&self, t2: f64) -> (f64, f64) {
        let (t3, t4) = self.angles(t2);
        (
            self.a * (t4 - t2).sin() / (self.b * (t3 - t4).sin()),
            common::rocker_speed_ratio(self.a, self.c, t2, t3, t4),
        )
    }

    /// Kinetic energy of the rigid linkage at crank angle θ₂ and crank speed ω₂: uniform bars
    /// (m = ρAL, I_G = m (L² + w²)/12 about the joint axis, the section's own rotary inertia
    /// included), the payload at its distance from D, the gear and reflected motor inertia
    /// turning with the crank.
    fn kinetic_energy(&self, t2: f64, w2: f64) -> f64 {
        let (t3, t4) = self.angles(t2);
        let (r3, r4) = self.speed_ratios(t2);
        let (w3, w4) = (r3 * w2, r4 * w2);
        let bar = |len: f64| {
            let m = self.rho_a * len;
            (m, m * (len * len + self.width * self.width) / 12.0)
        };
        let e = |t: f64| [t.cos(), t.sin()];
        let cross = |w: f64, r: [f64; 2]| [-w * r[1], w * r[0]];
        let sq = |v: [f64; 2]| v[0] * v[0] + v[1] * v[1];
        let mut t = 0.0;
        // Crank about A.
        let (m, ig) = bar(self.a);
        let r = e(t2).map(|x| 0.5 * self.a * x);
        t += 0.5 * (m * sq(cross(w2, r)) + ig * w2 * w2);
        // Coupler: v_G = v_B + ω₃ × (b/2) e₃.
        let (m, ig) = bar(self.b);
        let vb = cross(w2, e(t2).map(|x| self.a * x));
        let vg = cross(w3, e(t3).map(|x| 0.5 * self.b * x));
        t += 0.5 * (m * sq([vb[0] + vg[0], vb[1] + vg[1]]) + ig * w3 * w3);
        // Rocker about D.
        let (m, ig) = bar(self.c);
        t += 0.5 * (m * sq(cross(w4, e(t4).map(|x| 0.5 * self.c * x))) + ig * w4 * w4);
        // Payload on the rocker.
        let (mp, jp, s) = self.payload;
        t += 0.5 * (mp * sq(cross(w4, e(t4).map(|x| s * x))) + jp * w4 * w4);
        t + 0.5 * self.crank_extra_inertia * w2 * w2
    }

    /// Drive torque at constant crank speed: τ ω₂ = dT/dt = ω₂ dT/dθ₂, so τ = dT/dθ₂ (no
    /// spring, gravity or air), by a central difference (step 1e-4 rad: truncation ~1e-8 of τ).
    fn drive_torque(&self, t2: f64, w2: f64) -> f64 {
        let h = 1e-4;
        (self.kinetic_energy(t2 + h, w2) - self.kinetic_energy(t2 - h, w2)) / (2.0 * h)
    }
}

/// The wingless, pinned case expands without wing features or a PRBM spring, and its mechanism
/// report says the segment is absent with zero PRBM quantities.
#[test]
fn wingless_pinned_case_expands_without_wing_or_spring() {
    let v = case_json();
    assert!(v["actuator"].get("wing").is_none());
    assert!(v["actuator"].get("compliant_segment").is_none());
    let d = design(&v);
    let ex = d.expand_actuator("benchtop.json").unwrap().unwrap();
    assert_eq!(ex.points.wing_tip, None);
    assert!(ex.design.shells.is_empty());
    let parts: Vec<&str> = ex
        .design
        .beams
        .iter()
        .filter_map(|b| b.part.as_deref())
        .collect();
    assert!(parts
        .iter()
        .all(|p| ["crank", "coupler", "rocker"].contains(p)));
    // Springs: the drive's alone; no compliant joint.
    assert_eq!(ex.design.springs.len(), 1);
    assert_eq!(ex.design.springs[0].part.as_deref(), Some("drive"));
    assert!(ex.design.compliant_joints.is_empty());
    let m = &ex.mechanism;
    assert!(!m.compliant_segment);
    assert_eq!(m.prbm_stiffness, 0.0);
    assert_eq!(m.potential_energy_max, 0.0);
    assert_eq!(m.bending_stress_max, 0.0);
    assert_eq!(m.exceeds_allowable_stress, None);
    // The design writes back without the absent keys.
    let written = serde_json::to_value(&d).unwrap();
    assert!(written["actuator"].get("wing").is_none());
    assert!(written["actuator"].get("compliant_segment").is_none());
}

/// Rigid inverse dynamics of the wingless, pinned four-bar with the payload on the rocker: the
/// drive torque at every step equals dT/dθ₂ from the closed-form kinematics and bodies above
/// (≤ 1e-6 of the peak: the FE consistent mass reproduces a rigid bar's kinetic energy
/// exactly, the finite difference is ~1e-8), and the output angle is the rocker's closed-form
/// θ₄.
#[test]
fn rigid_drive_torque_is_the_rate_of_kinetic_energy_and_output_is_the_rocker_angle() {
    let v = case_json();
    let rig = Rig::of(&v);
    let r = run(&v, &CycleOptions::default()).result;
    let w2 = TAU * r.flapping_frequency_hz;
    let peak = r.rigid.peak_drive_torque_nm;
    assert!(peak > 0.0);
    let mut worst_torque: f64 = 0.0;
    let mut worst_angle: f64 = 0.0;
    for (k, &deg) in r.crank_angle_deg.iter().enumerate() {
        let t2 = deg.to_radians();
        let expected = rig.drive_torque(t2, w2);
        worst_torque = worst_torque.max((r.rigid.drive_torque_nm[k] - expected).abs() / peak);
        let (_, t4) = rig.angles(t2);
        let diff = (r.rigid.output_angle_deg[k] - t4.to_degrees()).rem_euclid(360.0);
        worst_angle = worst_angle.max(diff.min(360.0 - diff));
        let rate = rig.speed_ratios(t2).1 * w2;
        assert!(
            (r.rigid.output_angular_velocity_deg_s[k] - rate.to_degrees()).abs()
                <= 1e-9 * rate.to_degrees().abs().max(1.0),
            "step {k}: ω₄ {} vs {}",
            r.rigid.output_angular_velocity_deg_s[k],
            rate.to_degrees()
        );
    }
    println!("drive torque: worst |Δτ|/τ_peak = {worst_torque:.2e}; output angle: worst {worst_angle:.2e}°");
    assert!(worst_torque <= 1e-6, "{worst_torque}");
    assert!(worst_angle <= 1e-9, "{worst_angle}");
    // No wing: no centre-of-mass path.
    assert!(r.rigid.wing_com.is_empty() && r.flexible.motion.wing_com.is_empty());
    assert!(!r.flexible.max_stress_pa.contains_key("compliant segment"));
    assert!(
        ["crank", "coupler", "rocker"].contains(&r.flexible.max_deformation_part.as_str()),
        "{}",
        r.flexible.max_deformation_part
    );
}

/// Quasi-static limit of the wingless design: far below its first elastic mode (≈ 50–120 Hz
/// over the stroke) the flexible cycle tends to the rigid one, and its output angle is the
/// rigid θ₄ plus the elastic rotation of the rocker's node at D. The drive spring holds nearly
/// all the strain energy (99.8 % in mode 1), so that rotation is the spring's wind-up carried
/// through the linkage: δθ₄ = (ω₄/ω₂) δθ₂ with δθ₂ = −τ/k (the crank lags by the torque it
/// needs over the drive stiffness). Both scale with f² (1 Hz over 0.5 Hz: 4).
#[test]
fn flexible_cycle_tends_to_the_rigid_one_and_adds_the_elastic_rotation_at_d() {
    let base = case_json();
    let rig = Rig::of(&base);
    let at = |f: f64| {
        let mut v = base.clone();
        v["actuator"]["flapping_frequency_hz"] = json!(f);
        run(&v, &CycleOptions::default())
    };
    let d = design(&base);
    let model = flapmodal::dynamics::model::model_at(&d, "t", 0.0).unwrap();
    let node_d = model.mesh.point_nodes[model.points.rocker_d].unwrap();
    let mut rotation_peak = Vec::new();
    for f in [0.5, 1.0] {
        let a = at(f);
        let r = &a.result;
        let mut peak: f64 = 0.0;
        let mut worst_windup: f64 = 0.0;
        let rot_scale = r
            .rigid
            .drive_torque_nm
            .iter()
            .zip(&r.crank_angle_deg)
            .map(|(t, deg)| (t / rig.drive_stiffness * rig.speed_ratios(deg.to_radians()).1).abs())
            .fold(0.0, f64::max);
        for k in 0..r.time_s.len() {
            let rot_d = a.displacements[k][node_d * 6 + 3];
            let diff =
                (r.flexible.motion.output_angle_deg[k] - r.rigid.output_angle_deg[k]).to_radians();
            // Output angle = rigid angle + the elastic rotation at D (exactly: that is its
            // definition without a wing).
            assert!(
                (diff - rot_d).abs() <= 1e-12 + 1e-9 * rot_d.abs(),
                "{f} Hz step {k}: {diff} vs {rot_d}"
            );
            peak = peak.max(rot_d.abs());
            let t2 = r.crank_angle_deg[k].to_radians();
            let windup = -r.rigid.drive_torque_nm[k] / rig.drive_stiffness * rig.speed_ratios(t2).1;
            worst_windup = worst_windup.max((rot_d - windup).abs() / rot_scale);
        }
        println!(
            "{f} Hz: peak elastic rotation at D {peak:.4e} rad, drive wind-up estimate {rot_scale:.4e} rad, worst departure {worst_windup:.2e} of it; RMS torque rigid {:.6e} flexible {:.6e}",
            r.rigid.rms_drive_torque_nm, r.flexible.motion.rms_drive_torque_nm
        );
        // The links hold ~0.2 % of the strain energy and the harmonics n f ≤ 10 Hz are
        // amplified by ≤ 1/(1 − (10/50)²) − 1 = 4 %: 5 % of the peak wind-up bounds both.
        assert!(worst_windup <= 0.05, "{f} Hz: {worst_windup}");
        let (t_r, t_f) = (
            r.rigid.rms_drive_torque_nm,
            r.flexible.motion.rms_drive_torque_nm,
        );
        assert!((t_f - t_r).abs() <= 0.01 * t_r, "{f} Hz: {t_f} vs {t_r}");
        rotation_peak.push(peak);
    }
    let ratio = rotation_peak[1] / rotation_peak[0];
    assert!((ratio / 4.0 - 1.0).abs() < 0.02, "ratio {ratio}");
}

/// The wingless, pinned design's first mode is the linkage swinging rigidly on the drive
/// spring: Rayleigh's quotient of the rigid mechanism motion, ω_R² = k / J_A with J_A = 2T/ω₂²
/// from the closed-form kinematics at the meshed crank angle (0°), is an upper bound (the
/// rigid-link shape is admissible and the FE mass reproduces its kinetic energy), and the
/// links' own compliance lowers it little: they hold 0.2 % of the mode's strain energy and the
/// next in-plane mode lies above 2.5 kHz, 40 times higher, so 1 % bounds it from below.
#[test]
fn first_mode_is_the_rigid_linkage_on_the_drive_spring() {
    let v = case_json();
    let rig = Rig::of(&v);
    let t2 = num(&v["actuator"]["crank_angle_deg"]).to_radians();
    let j = 2.0 * rig.kinetic_energy(t2, 1.0);
    let f_r = (rig.drive_stiffness / j).sqrt() / TAU;
    let a = analyze_design(&design(&v), "benchtop.json", &AnalysisOptions::default()).unwrap();
    let m1 = &a.result.modes[0];
    println!(
        "mode 1: {:.5} Hz, Rayleigh bound {f_r:.5} Hz (J_A = {j:.5e} kg·m²)",
        m1.frequency_hz
    );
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
    assert!(m1.strain_energy_fraction["drive"] > 0.99);
    assert!(!m1.strain_energy_fraction.contains_key("compliant segment"));
    // The shapes are scaled at the rocker's far end C (no wing tip).
    assert!(a.wing_frame.is_some());
}

/// The shipped case runs through every command from the command line: `analyze`, `cycle`,
/// `sweep`, `compare` (with itself, `--cycle`, and with the winged baseline), `export`, and
/// with gravity added `static` and `buckle`.
#[test]
fn shipped_case_runs_every_command() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().to_str().unwrap();
    let mut loaded = case_json();
    loaded["name"] = json!("benchtop-gravity");
    loaded["loads"] = json!({ "gravity": [0.0, 0.0, -9.81] });
    let loaded_path = tmp.path().join("benchtop-gravity.json");
    std::fs::write(&loaded_path, loaded.to_string()).unwrap();
    let loaded_path = loaded_path.to_str().unwrap();
    let deck = tmp.path().join("benchtop.inp");
    let case = "cases/benchtop-rocker.json";
    let runs: [Vec<&str>; 8] = [
        vec!["analyze", case, "--out", out],
        vec!["cycle", case, "--out", out],
        vec!["sweep", case, "--out", out],
        vec!["compare", case, case, "--cycle", "--out", out],
        vec!["compare", case, "cases/baseline.json", "--out", out],
        vec!["export", case, "--inp", deck.to_str().unwrap()],
        vec!["static", loaded_path, "--out", out],
        vec!["buckle", loaded_path, "--out", out],
    ];
    for args in &runs {
        let o = flapmodal(args);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let o = flapmodal(&["cycle", "cases/benchtop-rocker.json", "--json"]);
    let r: Value = serde_json::from_slice(&o.stdout).unwrap();
    let r = if r.is_array() { r[0].clone() } else { r };
    assert_eq!(r["rigid"]["wing_com"], json!([]));
}

fn expect_invalid(v: &Value, key: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("bad.json");
    std::fs::write(&path, v.to_string()).unwrap();
    let o = flapmodal(&[
        "analyze",
        path.to_str().unwrap(),
        "--out",
        tmp.path().to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("bad.json") && err.contains(key), "{err}");
}

/// Aerodynamics without a wing, and the unstressed-angle key without a segment, are errors
/// naming the key (exit 2).
#[test]
fn keys_that_need_a_wing_or_a_segment_are_refused_without_them() {
    let mut v = case_json();
    v["actuator"]["aerodynamics"] = json!({ "air_density": 1.225 });
    expect_invalid(&v, "actuator.aerodynamics");
    let mut v = case_json();
    v["actuator"]["unstressed_rocker_angle_deg"] = json!(100.0);
    expect_invalid(&v, "actuator.unstressed_rocker_angle_deg");
}

/// The optimiser's template may omit the wing (its designs are then wingless, and `optimize`
/// with the modal `structural` section of `cases/requirements-dynamics.json` runs), but then a
/// coarser search wing mesh means nothing: an error naming `structural.cycle.wing_elements`.
#[test]
fn requirements_without_a_wing() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/cases/requirements-dynamics.json"
    ))
    .unwrap();
    let mut v: Value = serde_json::from_str(&text).unwrap();
    v["template"].as_object_mut().unwrap().remove("wing");
    let r = flapmodal::optimize::actuator::Requirements::from_json_str(&v.to_string(), "req.json")
        .unwrap();
    let d = r.design_for([0.3, 0.9, 0.7, 0.02], "x");
    assert!(d.actuator.as_ref().unwrap().wing.is_none());
    d.expand_actuator("req.json").unwrap().unwrap();
    // The whole optimisation runs on the wingless template (a small population).
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("req.json");
    std::fs::write(&path, v.to_string()).unwrap();
    let o = flapmodal(&[
        "optimize",
        path.to_str().unwrap(),
        "--population",
        "8",
        "--generations",
        "3",
        "--out",
        tmp.path().join("opt").to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    v["structural"]["cycle"] = json!({ "wing_elements": [8, 2] });
    let e = flapmodal::optimize::actuator::Requirements::from_json_str(&v.to_string(), "req.json")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("req.json") && e.contains("structural.cycle.wing_elements"),
        "{e}"
    );
}

/// The design schema no longer requires `wing` or `compliant_segment` in an actuator.
#[test]
fn schema_makes_wing_and_segment_optional() {
    let o = flapmodal(&["schema"]);
    let s: Value = serde_json::from_slice(&o.stdout).unwrap();
    let defs = s
        .get("definitions")
        .or_else(|| s.get("$defs"))
        .expect("definitions");
    let required: Vec<&str> = defs["ActuatorSpec"]["required"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_str().unwrap())
        .collect();
    assert!(required.contains(&"links"), "{required:?}");
    assert!(!required.contains(&"wing") && !required.contains(&"compliant_segment"));
}

/// CalculiX 2.20 on the exported deck of the wingless, pinned case (another code; its beams
/// are expanded into bricks, its joints into knots): mode 1, the linkage on the drive spring,
/// agrees to the band of the shipped actuator's cross-check in `tests/export_calculix.rs` —
/// ccx's beam bending accuracy (≤ 0.5 %) plus the knots' local stiffening (≤ 1.6 %): 3 %.
#[test]
fn ccx_agrees_on_the_first_mode_of_the_exported_deck() {
    if !common::ccx::available("ccx_agrees_on_the_first_mode_of_the_exported_deck") {
        return;
    }
    let d = design(&case_json());
    let ex = d.expand_actuator("benchtop.json").unwrap().unwrap();
    let mesh = flapmodal::mesh::Mesh::generate(&ex.design, "benchtop.json").unwrap();
    let deck = flapmodal::export::write_inp(&ex.design, &mesh, 6, "benchtop.json").unwrap();
    let dat = common::ccx::run(&deck);
    let ccx = common::ccx::frequencies(&dat);
    let ours = analyze_design(&d, "benchtop.json", &AnalysisOptions::default()).unwrap();
    println!("bench-top rocker: mode, ccx Hz, flapmodal Hz");
    for (i, (c, m)) in ccx.iter().zip(&ours.result.modes).enumerate() {
        println!("  {:2} {c:12.5} {:12.5}", i + 1, m.frequency_hz);
    }
    let f1 = ours.result.modes[0].frequency_hz;
    assert!((ccx[0] - f1).abs() <= 0.03 * f1, "ccx {} vs {f1}", ccx[0]);
}
