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

/// A coarse actuator whose reduced model is small enough (≤ 200 DOF) for the dense eigen
/// solver to return every mode, so the cycle's Ritz basis spans the whole model. Every
/// membrane node lies on the spar or a batten (a batten at each spanwise station), so no DOF
/// is massless (a shell-only node's drilling rotation carries no mass: an infinite
/// eigenvalue no mode spans).
fn small_actuator() -> Value {
    let mut v = baseline_json();
    let a = &mut v["actuator"];
    for link in ["crank", "coupler", "rocker"] {
        a["links"][link]["elements"] = serde_json::json!(2);
    }
    a["wing"]["elements"] = serde_json::json!([2, 1]);
    a["wing"]["battens"]["count"] = serde_json::json!(2);
    v
}

/// The steady state of one response DOF at the sampled times, `Re(U e^{iωt})`.
fn harmonic_samples(re: f64, im: f64, w: f64, times: &[f64]) -> Vec<f64> {
    times
        .iter()
        .map(|t| re * (w * t).cos() - im * (w * t).sin())
        .collect()
}

/// Cross-check cycle ↔ frf: the linkage frozen at one crank angle (the crank-angle models all
/// replaced by the model at that angle, no rigid-motion loads, no frame rotation) and loaded by
/// a harmonic force `F cos ωt` at the wing tip. The cycle's integrator and shooting solve
/// (`periodic_response`, on a Ritz basis that here spans every mode) and the frf module's
/// direct complex solve (`harmonic::analyze_at`, method direct, the same expanded design) must
/// give the same steady state.
///
/// Expected numbers: the average-acceleration rule (HHT α = 0) is the trapezoidal rule on
/// (q, q̇), so its periodic response to `F e^{iωt}` sampled at Δt is exactly the continuous
/// frequency response at the warped frequency ω̃ = (2/Δt) tan(ωΔt/2) (the bilinear map
/// z = e^{iωΔt} ↦ s = (2/Δt)(z − 1)/(z + 1); Hughes, *The Finite Element Method*, §9.3):
/// agreement with frf at ω̃ to round-off (1e-8 of the largest amplitude), whatever the step.
/// At ω itself the same run is off by the integrator's period error, O((ωΔt)²), and the
/// default HHT-α integrator (α = −0.05) converges to frf at ω at second order: halving the
/// step divides its error by 4 (3.5…4.5 allowed for the next-order terms).
#[test]
fn frozen_linkage_under_harmonic_load_matches_frf() {
    use flapmodal::design::harmonic::{Excitation, Harmonic, ResponseDof};
    use flapmodal::design::Dof;
    use flapmodal::dynamics::flexible::{FlexibleModel, FlexibleOptions, FlexibleSetup};
    use flapmodal::dynamics::integration::periodic_response;
    use flapmodal::harmonic::{analyze_at, FrfOptions, Method};

    let v = small_actuator();
    let d = design(&v);
    let act = d.actuator.as_ref().unwrap();
    let exp = d.expand_actuator("t").unwrap().unwrap();
    let probe = flapmodal::dynamics::model::model_at(&d, "t", 0.0).unwrap();
    let n = probe.system.reduction.reduced_dofs();
    assert!(n <= 200, "{n} DOF: the dense solver must return every mode");
    let flex = FlexibleOptions {
        mode_angles: 1,
        modes_per_angle: n,
        basis_angles: 1,
        geometric_stiffness: false,
        frame_damping: false,
        ..FlexibleOptions::default()
    };
    let setup = FlexibleSetup {
        design: &d,
        file: "t",
        linkage: &exp.linkage,
        start_angle: act.crank_angle_deg.to_radians(),
        crank_speed: TAU * act.flapping_frequency_hz,
        spring: None,
        gravity: None,
        aero: None,
        drive_damping: None,
        options: flex,
    };
    let mut fm = FlexibleModel::build(&setup).unwrap();
    assert_eq!(fm.basis_size(), n, "the basis spans the model");
    // The harmonic load at the wing tip, in and out of the mechanism plane (N).
    let force = [0.3, 0.2, 1.0];
    let model0 = &fm.models[0];
    let tip = model0.points.wing_tip.expect("the baseline has a wing");
    let tip_node = model0.mesh.point_nodes[tip].unwrap();
    let mut f_full = vec![0.0; fm.basis_full.nrows()];
    for (i, f) in force.iter().enumerate() {
        f_full[tip_node * 6 + i] = *f;
    }
    let f_r = fm.basis_full.transpose() * nalgebra::DVector::from_vec(f_full);
    // Four frozen copies carrying F cos x_j: the trigonometric interpolation of the crank-angle
    // models reproduces F cos(ωt) exactly.
    let frozen = fm.reduced[0].clone();
    fm.reduced = (0..4)
        .map(|j| {
            let mut m = frozen.clone();
            m.f = &f_r * (TAU * j as f64 / 4.0).cos();
            m
        })
        .collect();
    // Responses: the wing tip (in-plane uz and out-of-plane ux), C and B of the linkage.
    let pts = model0.points;
    let responses = [
        (tip, Dof::Uz),
        (tip, Dof::Ux),
        (pts.rocker_c, Dof::Uy),
        (pts.crank_b, Dof::Rx),
    ];
    let mut plain = model0.design.clone();
    plain.harmonic = Some(Harmonic {
        from_hz: 1.0,
        to_hz: 100.0,
        points: 2,
        excitation: Excitation {
            point: Some(tip),
            force: Some(force),
            ..Default::default()
        },
        responses: responses
            .iter()
            .map(|&(point, dof)| ResponseDof { point, dof })
            .collect(),
        modes: None,
    });
    let rows: Vec<usize> = responses
        .iter()
        .map(|&(p, dof)| model0.mesh.point_nodes[p].unwrap() * 6 + dof.index())
        .collect();
    // Driven between the first elastic modes' neighbourhood and the flapping harmonics.
    let f_exc = 0.6 * fm.first_frequency_hz;
    let w = TAU * f_exc;
    let frf = |hz: f64| {
        let r = analyze_at(
            &plain,
            "t",
            &FrfOptions {
                method: Method::Direct,
            },
            &[hz],
        )
        .unwrap()
        .result;
        r.responses
            .iter()
            .map(|c| (c.real[0], c.imag[0]))
            .collect::<Vec<_>>()
    };
    // Largest deviation of the cycle's samples from frf's steady state, relative to the
    // largest sampled amplitude.
    let deviation = |steps: usize, alpha: f64, warped: bool| {
        let o = FlexibleOptions {
            hht_alpha: alpha,
            ..flex
        };
        let resp = periodic_response(&fm, w, steps, 2, &o, "t").unwrap();
        let dt = resp.dt;
        let times: Vec<f64> = (0..steps).map(|k| k as f64 * dt).collect();
        let hz = if warped {
            (2.0 / dt) * (0.5 * w * dt).tan() / TAU
        } else {
            f_exc
        };
        let expected = frf(hz);
        let mut worst: f64 = 0.0;
        let mut scale: f64 = 0.0;
        for (&row, &(re, im)) in rows.iter().zip(&expected) {
            let reference = harmonic_samples(re, im, w, &times);
            for (k, s) in resp.steps.iter().enumerate() {
                let u: f64 = fm.basis_full.row(row).transpose().dot(&s.q);
                worst = worst.max((u - reference[k]).abs());
                scale = scale.max(reference[k].abs());
            }
        }
        assert!(scale > 0.0);
        worst / scale
    };
    let exact = deviation(48, 0.0, true);
    assert!(exact < 1e-8, "average acceleration vs frf at ω̃: {exact:e}");
    let unwarped = deviation(48, 0.0, false);
    assert!(
        unwarped > 100.0 * exact,
        "the period error is visible at ω: {unwarped:e} vs {exact:e}"
    );
    let coarse = deviation(90, -0.05, false);
    let fine = deviation(180, -0.05, false);
    let order = coarse / fine;
    eprintln!(
        "frf cross-check ({} DOF, {f_exc:.2} Hz): α = 0 at ω̃ {exact:.1e}, at ω {unwarped:.1e}; HHT-α at 90 / 180 steps {coarse:.2e} / {fine:.2e} (ratio {order:.2})",
        n
    );
    assert!(
        (3.5..=4.5).contains(&order),
        "HHT-α error {coarse:e} → {fine:e}: ratio {order}"
    );
}

/// Payloads: point masses along the links add exactly their mass, first moment m s and
/// inertia m s² + J about each link's first joint (A for the crank, B for the coupler, D for
/// the rocker; parallel-axis theorem) to the bodies the rigid and flexible analyses use —
/// splitting a link's beam at the payload leaves its own rigid-body mass unchanged (the
/// consistent mass is exact on rigid motions).
#[test]
fn payloads_add_their_closed_form_inertia_to_the_links() {
    let v0 = baseline_json();
    let mut v1 = v0.clone();
    let (ma, mb, mc) = (0.004, 0.002, 0.003);
    let (ja, jb, jc) = (1e-8, 2e-8, 3e-8);
    let act = design(&v0).actuator.unwrap();
    let (sa, sb, sc) = (0.37 * act.crank, 0.5 * act.coupler, act.rocker);
    v1["actuator"]["payloads"] = serde_json::json!([
        { "link": "crank", "distance": sa, "mass": ma, "inertia": ja },
        { "link": "coupler", "distance": sb, "mass": mb, "inertia": jb },
        { "link": "rocker", "distance": sc, "mass": mc, "inertia": jc },
    ]);
    let bodies = |v: &Value| {
        let d = design(v);
        let model = flapmodal::dynamics::model::model_at(&d, "t", 0.0).unwrap();
        let linkage = d.actuator.as_ref().unwrap().linkage().unwrap();
        let motion = flapmodal::dynamics::model::motion_at(&linkage, 0.0, TAU * 4.5, "t").unwrap();
        let topo = flapmodal::dynamics::model::Topology::of(&model, &motion, "t").unwrap();
        flapmodal::dynamics::rigid::Bodies::of(&model.mesh, &model.system.m_full, &topo, &motion)
    };
    let (b0, b1) = (bodies(&v0), bodies(&v1));
    for (label, p0, p1, m, s, j) in [
        ("crank", b0.crank, b1.crank, ma, sa, ja),
        ("coupler", b0.coupler, b1.coupler, mb, sb, jb),
        ("rocker", b0.rocker, b1.rocker, mc, sc, jc),
    ] {
        assert!(rel(p1.mass - p0.mass, m) < 1e-9, "{label} mass");
        let moment = p1.mass * p1.com_local[0] - p0.mass * p0.com_local[0];
        assert!(rel(moment, m * s) < 1e-9, "{label} first moment {moment}");
        let normal = p1.mass * p1.com_local[1] - p0.mass * p0.com_local[1];
        assert!(normal.abs() < 1e-9 * m * s, "{label} off the link {normal}");
        let di = p1.inertia_about_origin - p0.inertia_about_origin;
        assert!(rel(di, m * s * s + j) < 1e-9, "{label} inertia {di}");
    }
    // A cycle runs with them (the drive torque grows with the rocker's inertia).
    let r0 = run(
        &v0,
        &CycleOptions {
            periods: 2,
            ..Default::default()
        },
    )
    .result;
    let r1 = run(
        &v1,
        &CycleOptions {
            periods: 2,
            ..Default::default()
        },
    )
    .result;
    assert!(r1.rigid.peak_drive_torque_nm > r0.rigid.peak_drive_torque_nm);
}

/// Bad payloads: each an input error naming its key.
#[test]
fn bad_payloads_name_the_key() {
    let rocker = design(&baseline_json()).actuator.unwrap().rocker;
    for (payload, key) in [
        (
            serde_json::json!({ "link": "wing", "distance": 0.0, "mass": 0.01 }),
            "actuator.payloads[0].link",
        ),
        (
            serde_json::json!({ "link": "rocker", "distance": -0.001, "mass": 0.01 }),
            "actuator.payloads[0].distance",
        ),
        (
            serde_json::json!({ "link": "rocker", "distance": 1.01 * rocker, "mass": 0.01 }),
            "actuator.payloads[0].distance",
        ),
        (
            serde_json::json!({ "link": "crank", "distance": 0.0, "mass": -0.01 }),
            "actuator.payloads[0].mass",
        ),
        (
            serde_json::json!({ "link": "coupler", "distance": 0.0, "mass": 0.01, "inertia": -1.0 }),
            "actuator.payloads[0].inertia",
        ),
    ] {
        let mut v = baseline_json();
        v["actuator"]["payloads"] = serde_json::json!([payload]);
        let err = match Design::from_json_str(&v.to_string(), "bad.json") {
            Err(e) => e,
            Ok(d) => d.expand_actuator("bad.json").expect_err("an error"),
        };
        assert!(err.is_input_error(), "{key}: {err}");
        assert!(err.to_string().contains(key), "{key}: {err}");
    }
}

/// `compare --cycle`: both designs' cycle quantities beside each other, B's change relative to
/// A; the rigid output angular-velocity std of each is its mechanism report's closed-form
/// rocker std, and the change column is 100 (b − a)/|a| of the two.
#[test]
fn compare_with_cycle_lists_both_designs_cycle_quantities() {
    use flapmodal::commands::compare::{compare, CompareOptions};
    let root = env!("CARGO_MANIFEST_DIR");
    let out = tempfile::tempdir().unwrap();
    let mut o = CompareOptions::new(
        format!("{root}/cases/baseline.json").into(),
        format!("{root}/cases/optimized.json").into(),
    );
    o.cycle = true;
    o.out = out.path().to_path_buf();
    let run = compare(&o).unwrap();
    let c = run.cycle.as_ref().expect("cycle comparison");
    let std_of = |file: &str| {
        let d = Design::load(format!("{root}/cases/{file}").as_ref()).unwrap();
        d.expand_actuator("t")
            .unwrap()
            .unwrap()
            .mechanism
            .rocker_angular_velocity_std_deg_s
    };
    let row = c
        .rows
        .iter()
        .find(|r| r.quantity == "rigid output angular velocity, std")
        .unwrap();
    assert!(rel(row.a, std_of("baseline.json")) < 1e-9);
    assert!(rel(row.b, std_of("optimized.json")) < 1e-9);
    let change = row.change_percent.unwrap();
    assert!((change - 100.0 * (row.b - row.a) / row.a).abs() < 1e-12);
    let json: Value = serde_json::from_str(&run.json()).unwrap();
    assert!(json["cycle"]["rows"].as_array().unwrap().len() == c.rows.len());
    let md = std::fs::read_to_string(run.report_dir.join("compare.md")).unwrap();
    assert!(md.contains("Flapping cycle: optimized vs baseline"));
}
