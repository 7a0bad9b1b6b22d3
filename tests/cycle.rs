//! Verification of the flapping-cycle analysis (issue 14): rigid inverse dynamics against closed
//! forms, the flexible (kineto-elastodynamic) response against its limits, its numerical
//! convergence, and bad input.
//!
//! Runtime: every case is the shipped baseline actuator (1,162 DOF), about 1.5 s of CPU per
//! cycle at 360 steps per period in release mode.

use std::f64::consts::TAU;

use flapmodal::design::Design;
use flapmodal::dynamics::flexible::SteadyState;
use flapmodal::dynamics::{cycle, CycleAnalysis, CycleOptions};
use serde_json::Value;

const BASELINE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/cases/baseline.json");

fn baseline_json() -> Value {
    let text = std::fs::read_to_string(BASELINE).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// The shipped baseline actuator (1,162 DOF).
fn coarse() -> Value {
    baseline_json()
}

fn design(v: &Value) -> Design {
    Design::from_json_str(&v.to_string(), "test.json").unwrap()
}

fn run(v: &Value, options: &CycleOptions) -> CycleAnalysis {
    cycle(&design(v), "test.json", options).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The crank's rigid-body inertia about A from the FE consistent mass equals the closed form
/// of a uniform bar turning about one end in its plane, m (a²/3 + w²/12), plus the gear's
/// inertia and the motor rotor's reflected N² J; the rocker's (with the wing) is positive and
/// its centre of mass lies on the wing side of D.
#[test]
fn link_inertia_from_the_fe_mass_is_the_closed_form() {
    let v = baseline_json();
    let d = design(&v);
    let act = d.actuator.as_ref().unwrap();
    let exp = d.expand_actuator("test.json").unwrap().unwrap();
    let mesh = flapmodal::mesh::Mesh::generate(&exp.design, "t").unwrap();
    let sys = flapmodal::assembly::assemble(&exp.design, &mesh, "t").unwrap();
    let model = flapmodal::dynamics::model::model_at(&d, "t", 0.0).unwrap();
    let motion = flapmodal::dynamics::model::motion_at(&exp.linkage, 0.0, TAU * 4.5, "t").unwrap();
    let topo = flapmodal::dynamics::model::Topology::of(&model, &motion, "t").unwrap();
    let bodies = flapmodal::dynamics::rigid::Bodies::of(&mesh, &sys.m_full, &topo, &motion);
    // crank_bar: 4 mm in-plane width, 2 mm height, carbon 1500 kg/m³ (cases/baseline.json).
    let (w, h, rho) = (0.004, 0.002, 1500.0);
    let a = act.crank;
    let m_bar = rho * w * h * a;
    let gear =
        act.drive.gear_inertia + act.drive.motor_rotor_inertia * act.drive.gear_ratio.powi(2);
    let exact = m_bar * (a * a / 3.0 + w * w / 12.0) + gear;
    assert!(
        rel(bodies.crank.inertia_about_origin, exact) < 1e-9,
        "{} vs {exact}",
        bodies.crank.inertia_about_origin
    );
    assert!(rel(bodies.crank.mass, m_bar + act.drive.gear_mass) < 1e-12);
    // The bar's centre of mass: gear mass at A, bar's at a/2.
    let g = m_bar * a / 2.0 / (m_bar + act.drive.gear_mass);
    assert!(
        (bodies.crank.com_local[0] - g).abs() < 1e-12 && bodies.crank.com_local[1].abs() < 1e-12
    );
    assert!(bodies.rocker.inertia_about_origin > 0.0);
    assert!(
        bodies.rocker.com_local[0] < 0.0,
        "the wing outweighs the rocker arm"
    );
}

/// Rigid: without damping and air the drive does no net work per cycle (a conservative system
/// returns to its state), and the rigid output angular velocity is the rocker's closed-form ω₄
/// (the line D → wing CoM turns with the rocker), whose std the mechanism report gives.
#[test]
fn rigid_cycle_is_conservative_and_follows_the_closed_form_rocker() {
    let v = coarse();
    let d = design(&v);
    let a = run(&v, &CycleOptions::default());
    let r = &a.result;
    let w2 = TAU * r.flapping_frequency_hz;
    let dt = r.time_s[1];
    let work: f64 = r.rigid.drive_torque_nm.iter().map(|t| t * w2 * dt).sum();
    let gross: f64 = r
        .rigid
        .drive_torque_nm
        .iter()
        .map(|t| (t * w2 * dt).abs())
        .sum();
    assert!(work.abs() < 1e-9 * gross, "net work {work} of {gross}");
    let exp = d.expand_actuator("t").unwrap().unwrap();
    // Both sample the 360 crank angles 0°, 1°, …: the same std.
    assert!(
        rel(
            r.rigid.output_angular_velocity_std_deg_s,
            exp.mechanism.rocker_angular_velocity_std_deg_s
        ) < 1e-9
    );
}

/// Quasi-static limit: far below the first elastic mode (41 Hz) the deformation of a
/// spring-free linkage ("pin" at D, so only the inertial loads ∝ ω² act) scales with f²:
/// 2 Hz over 1 Hz gives 4, with the dynamic amplification 1/(1 − (n f / f₁)²) of the low
/// harmonics n the only departure (< 1 % for n f ≤ 6 Hz); and the flexible output motion and
/// drive torque tend to the rigid ones.
#[test]
fn quasi_static_limit_deformation_scales_with_frequency_squared() {
    let mut v = coarse();
    v["actuator"]["compliant_segment"]["model"] = serde_json::json!("pin");
    let at = |f: f64| {
        let mut w = v.clone();
        w["actuator"]["flapping_frequency_hz"] = serde_json::json!(f);
        run(&w, &CycleOptions::default()).result
    };
    let (r1, r2) = (at(1.0), at(2.0));
    let ratio = r2.flexible.max_deformation_m / r1.flexible.max_deformation_m;
    assert!((ratio / 4.0 - 1.0).abs() < 0.02, "ratio {ratio}");
    let std_r = r1.rigid.output_angular_velocity_std_deg_s;
    let std_f = r1.flexible.motion.output_angular_velocity_std_deg_s;
    assert!(rel(std_f, std_r) < 1e-3, "{std_f} vs {std_r}");
    let t_r = r1.rigid.rms_drive_torque_nm;
    let t_f = r1.flexible.motion.rms_drive_torque_nm;
    assert!(rel(t_f, t_r) < 0.01, "{t_f} vs {t_r}");
}

/// Energy: over the steady period the drive's work equals what damping dissipates (no air
/// here) to ≤ 1e-3 at 1440 steps; halving the step from 720 changes the largest deformation by
/// < 0.5 %; the shooting solve gives a periodic state (error < 1e-4).
#[test]
fn energy_balance_step_convergence_and_periodicity() {
    let v = coarse();
    let fine = run(
        &v,
        &CycleOptions {
            steps_per_period: 1440,
            periods: 2,
            ..Default::default()
        },
    )
    .result;
    assert!(fine.energy.balance_error <= 1e-3, "{:?}", fine.energy);
    assert!(fine.energy.dissipated_per_cycle_j > 0.0);
    let half = run(
        &v,
        &CycleOptions {
            steps_per_period: 720,
            periods: 2,
            ..Default::default()
        },
    )
    .result;
    let change = rel(
        half.flexible.max_deformation_m,
        fine.flexible.max_deformation_m,
    );
    assert!(
        change < 0.005,
        "step halving changes the deformation by {change}"
    );
    assert!(fine.periodicity_error < 1e-4 && half.periodicity_error < 1e-4);
}

/// Convergence with the Ritz basis: more quasi-static angles and more modes at more angles
/// change the largest deformation and the flexible angular-velocity std by < 1 %; the left-out
/// Ṁ u̇ (Coriolis/centripetal) coupling changes them by < 1 % too.
#[test]
fn basis_convergence_and_coriolis_coupling_are_small() {
    let v = coarse();
    let base = run(&v, &CycleOptions::default()).result;
    let mut big = CycleOptions::default();
    big.flexible.basis_angles = 18;
    big.flexible.mode_angles = 6;
    big.flexible.modes_per_angle = 12;
    let rich = run(&v, &big).result;
    let mut cor = CycleOptions::default();
    cor.flexible.coriolis = true;
    let with = run(&v, &cor).result;
    for (label, other) in [("basis", &rich), ("coriolis", &with)] {
        let d = rel(
            other.flexible.max_deformation_m,
            base.flexible.max_deformation_m,
        );
        let s = rel(
            other.flexible.motion.output_angular_velocity_std_deg_s,
            base.flexible.motion.output_angular_velocity_std_deg_s,
        );
        let t = rel(
            other.flexible.motion.peak_drive_torque_nm,
            base.flexible.motion.peak_drive_torque_nm,
        );
        assert!(d < 0.01 && s < 0.01 && t < 0.01, "{label}: {d} {s} {t}");
    }
    assert!(rich.method.basis_vectors > base.method.basis_vectors);
}

/// Shooting and plain integration from the quasi-static state reach the same periodic state
/// (the transient decays with the damping; 40 periods at the flapping mode's ζ ≈ 2 % leave
/// e^(−2π ζ (f₁/f) 40) ≈ 1e-20 of it).
#[test]
fn transient_integration_reaches_the_shooting_state() {
    let v = coarse();
    let shot = run(&v, &CycleOptions::default()).result;
    let mut o = CycleOptions {
        periods: 40,
        steps_per_period: 360,
        ..Default::default()
    };
    o.flexible.steady_state = SteadyState::Transient;
    let tr = run(&v, &o).result;
    assert!(
        rel(
            tr.flexible.max_deformation_m,
            shot.flexible.max_deformation_m
        ) < 1e-4
    );
    assert!(tr.periodicity_error < 1e-4);
}

/// An edit of a design's JSON.
type Edit = Box<dyn Fn(&mut Value)>;

/// Bad input: each an input error (exit 2) naming its key.
#[test]
fn bad_input_names_the_key() {
    let cases: Vec<(Edit, &str)> = vec![
        (
            Box::new(|v| v["actuator"]["drive"]["stiffness"] = "free".into()),
            "actuator.drive.stiffness",
        ),
        (
            Box::new(|v| v["actuator"]["compliant_segment"]["model"] = "beam".into()),
            "actuator.compliant_segment.model",
        ),
        (
            Box::new(|v| v["actuator"]["drive"]["direction"] = 2.into()),
            "actuator.drive.direction",
        ),
        (
            Box::new(|v| v["actuator"]["aerodynamics"] = serde_json::json!({"air_density": -1.0})),
            "actuator.aerodynamics.air_density",
        ),
        (
            Box::new(|v| {
                v["actuator"]["aerodynamics"] =
                    serde_json::json!({"normal_force_coefficient": -3.4})
            }),
            "actuator.aerodynamics.normal_force_coefficient",
        ),
    ];
    for (edit, key) in cases {
        let mut v = coarse();
        edit(&mut v);
        let err = match Design::from_json_str(&v.to_string(), "bad.json") {
            Err(e) => e,
            Ok(d) => cycle(&d, "bad.json", &CycleOptions::default())
                .err()
                .expect("an error"),
        };
        assert!(err.is_input_error(), "{key}: {err}");
        assert!(err.to_string().contains(key), "{key}: {err}");
    }
    let d = Design::from_json_str(
        &std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/cases/cantilever-beam.json"
        ))
        .unwrap(),
        "beam.json",
    )
    .unwrap();
    let err = cycle(&d, "beam.json", &CycleOptions::default())
        .err()
        .unwrap();
    assert!(err.is_input_error() && err.to_string().contains("actuator"));
    let err = cycle(
        &design(&coarse()),
        "x.json",
        &CycleOptions {
            periods: 0,
            ..Default::default()
        },
    )
    .err()
    .unwrap();
    assert!(err.is_input_error() && err.to_string().contains("--periods"));
}
