//! The actuator in motion: the flapping cycle, rigid and flexible.
//!
//! The crank turns at constant speed ω₂ = 2π f (`flapping_frequency_hz`, one crank turn per
//! wing beat; `drive.direction` ±1 about +x) behind the gear train's compliance.
//!
//! - [`rigid`]: closed-form kinematics of every link and the wing
//!   ([`crate::mechanism::kinematics`]) and the rigid-body inverse dynamics — the drive torque
//!   over the cycle from the inertia of the links, payloads, wing and gears, the PRBM spring,
//!   gravity and the air, its peak and RMS, the wing's centre-of-mass path.
//! - [`flexible`]: kineto-elastodynamics, small elastic deformation about the rigid motion on
//!   the same FE model as `analyze` (Turcic & Midha 1984; Erdman & Sandor), with the geometric
//!   stiffness of the links' forces, damping on the deformation rates in the links' frames;
//!   [`integration`]: HHT-α integration and a shooting solve for the periodic steady state.
//! - [`aerodynamics`]: quasi-steady blade-element normal force on the wing (Dickinson, Lehmann
//!   & Sane 1999; Sane & Dickinson 2001).
//!
//! Assumptions: planar rigid motion in the mechanism plane (global y–z, joints about x); the
//! open assembly circuit; the rigid motion imposed (the deformation does not slow the crank);
//! linear elasticity about the rigid configuration; the "beam" flexure model refused (its
//! large bending is not a small deformation), a "free" drive refused (nothing turns the crank).
//!
//! References (docs/references.md): A. G. Erdman & G. N. Sandor, *Mechanism Design* (1997),
//! kineto-elastodynamics ch. 7; P. K. Turcic & A. Midha, "Dynamic analysis of elastic
//! mechanism systems", J. Dyn. Sys. Meas. Control 106 (1984); N. M. Newmark, "A method of
//! computation for structural dynamics", J. Eng. Mech. Div. 85 (1959); Hilber, Hughes &
//! Taylor (1977) for the α-family (here α = −0.05 by default, [`FlexibleOptions::hht_alpha`]).

pub mod aerodynamics;
pub mod compare;
pub mod flexible;
pub mod integration;
pub mod model;
pub mod rigid;

use std::collections::BTreeMap;
use std::f64::consts::TAU;

use serde::Serialize;

use crate::design::actuator::{part, SegmentModel};
use crate::design::Design;
use crate::element::DOFS_PER_NODE;
use crate::error::Error;
use crate::mechanism::Planar;
use flexible::{FlexibleModel, FlexibleOptions, FlexibleSetup};
use model::{check_cycle_actuator, motion_at, LinkId};
use rigid::{peak, rms, std_dev, unwrap, Bodies, RigidModel, RockerSpring};

/// Default periods integrated.
pub const DEFAULT_PERIODS: usize = 6;
/// Default time steps per period.
pub const DEFAULT_STEPS_PER_PERIOD: usize = 360;
/// Most steps per period accepted.
pub const MAX_STEPS_PER_PERIOD: usize = 100_000;
/// Most periods accepted.
pub const MAX_PERIODS: usize = 10_000;

/// Options of a cycle analysis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleOptions {
    pub periods: usize,
    pub steps_per_period: usize,
    pub flexible: FlexibleOptions,
}

impl Default for CycleOptions {
    fn default() -> Self {
        Self {
            periods: DEFAULT_PERIODS,
            steps_per_period: DEFAULT_STEPS_PER_PERIOD,
            flexible: FlexibleOptions::default(),
        }
    }
}

/// Output angle, drive torque and wing path over the cycle (rigid or flexible).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MotionSeries {
    /// Angle of the line from D to the wing's centre of mass in the mechanism plane (the
    /// rocker's own angle without a wing), degrees, made continuous.
    pub output_angle_deg: Vec<f64>,
    pub output_angular_velocity_deg_s: Vec<f64>,
    pub output_angular_velocity_std_deg_s: f64,
    /// `[min, max]`.
    pub output_angular_velocity_range_deg_s: [f64; 2],
    /// Torque the drive applies to the crank about +x, N·m.
    pub drive_torque_nm: Vec<f64>,
    pub peak_drive_torque_nm: f64,
    pub rms_drive_torque_nm: f64,
    /// Wing centre of mass `[y, z]` (global), m; empty without a wing.
    pub wing_com: Vec<[f64; 2]>,
}

/// One link's midspan deflection.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinkDeflection {
    pub max_midspan_deflection_m: f64,
    /// Elastic displacement of the link's midpoint transverse to the chord between its
    /// joints, in the mechanism plane, relative to the chord's own displacement, m.
    pub midspan_deflection_m: Vec<f64>,
}

/// The flexible response.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FlexibleSeries {
    #[serde(flatten)]
    pub motion: MotionSeries,
    /// Largest elastic displacement of any node over the cycle, m.
    pub max_deformation_m: f64,
    /// Where it is at that instant (global, m).
    pub max_deformation_at: [f64; 3],
    pub max_deformation_part: String,
    pub max_deformation_crank_angle_deg: f64,
    /// Largest elastic displacement per part, m.
    pub max_deformation_by_part_m: BTreeMap<String, f64>,
    pub links: BTreeMap<String, LinkDeflection>,
    /// Largest bending stress per part over the cycle, Pa (beams with known fibre distances;
    /// the compliant segment from its PRBM deflection including the elastic rotation at D).
    pub max_stress_pa: BTreeMap<String, f64>,
}

/// The energy balance over the steady period.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnergyBalance {
    /// Work of the drive per cycle: the rigid motion's (the air's share) plus the work of the
    /// rigid-motion loads on the deformation and of the configuration-dependent K and M, J.
    pub drive_work_per_cycle_j: f64,
    /// Energy lost per cycle to damping and to the air, J.
    pub dissipated_per_cycle_j: f64,
    /// |work − dissipated| / dissipated (relative to the gross exchanged work when nothing
    /// dissipates).
    pub balance_error: f64,
}

/// How the flexible response was computed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CycleMethod {
    pub model_angles: usize,
    pub basis_vectors: usize,
    pub steady_state: &'static str,
    pub integrator: &'static str,
    /// HHT-α parameter of the integrator.
    pub hht_alpha: f64,
    pub interpolation_error: f64,
    pub first_frequency_hz: f64,
    pub coriolis_coupling: bool,
}

/// The `cycle` result of one design (the `--json` contract).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CycleResult {
    pub name: String,
    pub flapping_frequency_hz: f64,
    pub steps_per_period: usize,
    pub periods: usize,
    pub periodicity_error: f64,
    pub crank_angle_deg: Vec<f64>,
    pub time_s: Vec<f64>,
    pub rigid: MotionSeries,
    pub flexible: FlexibleSeries,
    pub energy: EnergyBalance,
    pub method: CycleMethod,
    pub warnings: Vec<String>,
}

/// The cycle result with what reports and figures need besides (the mesh, the node positions
/// and elastic displacements over the period).
pub struct CycleAnalysis {
    pub result: CycleResult,
    /// Mesh at the first crank angle (element connectivity for the VTU frames).
    pub mesh: crate::mesh::Mesh,
    /// Node positions (global) at each step.
    pub positions: Vec<Vec<[f64; 3]>>,
    /// Elastic displacement on all nodal DOFs at each step.
    pub displacements: Vec<Vec<f64>>,
    /// Wall time of the model building (assembly, basis, reduction), of the time integration
    /// and of the post-processing, s.
    pub timings: [f64; 3],
}

fn check_options(file: &str, o: &CycleOptions) -> Result<(), Error> {
    if o.periods == 0 || o.periods > MAX_PERIODS {
        return Err(Error::invalid(
            file,
            "--periods",
            format!("must be 1…{MAX_PERIODS}, found {}", o.periods),
        ));
    }
    if o.steps_per_period < 8 || o.steps_per_period > MAX_STEPS_PER_PERIOD {
        return Err(Error::invalid(
            file,
            "--steps-per-period",
            format!(
                "must be 8…{MAX_STEPS_PER_PERIOD}, found {}",
                o.steps_per_period
            ),
        ));
    }
    let f = &o.flexible;
    if f.model_angles < 4 || f.basis_angles == 0 || f.mode_angles == 0 {
        return Err(Error::invalid(
            file,
            "cycle",
            "at least 4 model angles and one basis and mode angle are needed",
        ));
    }
    Ok(())
}

/// The flapping cycle of an actuator design: rigid and flexible response over the steady
/// period. `file` names the design in errors.
pub fn cycle(design: &Design, file: &str, options: &CycleOptions) -> Result<CycleAnalysis, Error> {
    check_options(file, options)?;
    check_cycle_actuator(design, file)?;
    let act = design.actuator.as_ref().expect("checked");
    let expanded = design.expand_actuator(file)?.expect("an actuator");
    let mut warnings = expanded.warnings.clone();
    let linkage = expanded.linkage;
    let f = act.flapping_frequency_hz;
    let direction = act.drive.direction_sign();
    let w2 = direction * TAU * f;
    let start = act.crank_angle_deg.to_radians();
    let spring = match act.compliant_segment_spec().map(|s| s.model) {
        Some(SegmentModel::Prbm) => Some(RockerSpring {
            stiffness: expanded.mechanism.prbm_stiffness,
            unstressed_angle: expanded.mechanism.unstressed_rocker_angle_deg.to_radians(),
        }),
        _ => None,
    };
    let gravity3 = design.loads.as_ref().and_then(|l| l.gravity);
    let aero = act.aerodynamics_model();

    let setup = FlexibleSetup {
        design,
        file,
        linkage: &linkage,
        start_angle: start,
        crank_speed: w2,
        spring,
        gravity: gravity3,
        aero: aero.as_ref(),
        drive_damping: act.drive.damping,
        options: options.flexible,
    };
    let clock = std::time::Instant::now();
    let fm = FlexibleModel::build(&setup)?;
    let build_s = clock.elapsed().as_secs_f64();
    warnings.extend(fm.warnings.iter().cloned());
    let m0 = &fm.models[0];
    let bodies = Bodies::of(&m0.mesh, &m0.system.m_full, &fm.topology, &fm.motions[0]);
    let rigid_model = RigidModel {
        linkage: &linkage,
        bodies,
        spring,
        gravity: gravity3.map(|g| [g[1], g[2]]),
        aerodynamics: aero.as_ref(),
    };
    let resp = integration::periodic_response(
        &fm,
        w2,
        options.steps_per_period,
        options.periods,
        &options.flexible,
        file,
    )?;
    let integrate_s = clock.elapsed().as_secs_f64() - build_s;
    let ms = options.steps_per_period;
    let dt = resp.dt;
    let w = w2.abs();
    let period = TAU / w;
    let topo = &fm.topology;
    let vf = &fm.basis_full;
    let mesh0 = &m0.mesh;
    let ground_d: Planar = [linkage.ground, 0.0];
    let has_wing = bodies.wing.is_some();

    let mut crank_angle_deg = Vec::with_capacity(ms);
    let mut time_s = Vec::with_capacity(ms);
    let mut rig = Vec::with_capacity(ms);
    let mut positions = Vec::with_capacity(ms);
    let mut displacements = Vec::with_capacity(ms);
    let mut flex_angle = Vec::with_capacity(ms);
    let mut flex_rate = Vec::with_capacity(ms);
    let mut flex_torque = Vec::with_capacity(ms);
    let mut flex_com = Vec::new();
    let mut links: Vec<Vec<f64>> = (0..3).map(|_| Vec::with_capacity(ms)).collect();
    let mut max_def = (0.0, 0usize, 0usize);
    let mut by_part: BTreeMap<String, f64> = BTreeMap::new();
    let mut seg_stress: f64 = 0.0;
    let rd_rx = topo.rocker_d * DOFS_PER_NODE + 3;
    for k in 0..ms {
        let x = TAU * k as f64 / ms as f64;
        let theta = start + direction * x;
        crank_angle_deg.push(theta.to_degrees().rem_euclid(360.0));
        time_s.push(k as f64 * dt);
        let motion = motion_at(&linkage, theta, w2, file)?;
        let rs = rigid_model.state(motion);
        let step = &resp.steps[k];
        let (mk, dk) = &resp.models[k];
        let u: Vec<f64> = (vf * &step.q).iter().copied().collect();
        let pos = topo.positions(&motion, ground_d);
        for (i, p) in pos.iter().enumerate() {
            let t = &u[i * DOFS_PER_NODE..i * DOFS_PER_NODE + 3];
            let mag = (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt();
            if mag > max_def.0 {
                max_def = (mag, i, k);
            }
            let e = by_part
                .entry(display_part(&topo.node_part[i]))
                .or_insert(0.0);
            *e = e.max(mag);
            let _ = p;
        }
        for (l, nodes) in topo.link_nodes.iter().enumerate() {
            let [a, m, b] = *nodes;
            let (pa, pb) = (pos[a], pos[b]);
            let len = (pb[0] - pa[0]).hypot(pb[1] - pa[1]);
            let n = [-(pb[1] - pa[1]) / len, (pb[0] - pa[0]) / len];
            let uy = |i: usize| [u[i * DOFS_PER_NODE + 1], u[i * DOFS_PER_NODE + 2]];
            let (ua, um, ub) = (uy(a), uy(m), uy(b));
            links[l].push(
                n[0] * (um[0] - 0.5 * (ua[0] + ub[0])) + n[1] * (um[1] - 0.5 * (ua[1] + ub[1])),
            );
        }
        let q = &step.q;
        let v = &step.v;
        let torque = mk.rk.dot(q) + mk.rm.dot(&step.a) + mk.rc.dot(v) + mk.rw.dot(q) - mk.f_drive;
        flex_torque.push(torque);
        let rot_d = u[rd_rx];
        let rot_d_rate: f64 = vf.row(rd_rx).transpose().dot(v);
        if let Some(s) = spring {
            let defl_r = motion.rocker.angle - s.unstressed_angle;
            let max_r = expanded.mechanism.prbm_deflection_max_deg.to_radians();
            if max_r > 0.0 {
                seg_stress = seg_stress
                    .max(expanded.mechanism.bending_stress_max * (defl_r + rot_d).abs() / max_r);
            }
        }
        match rs.wing_com {
            Some(g) => {
                let dg = [mk.wing[0].dot(q), mk.wing[1].dot(q)];
                let vg_r = motion.rocker.velocity_at(g);
                let vg = [
                    vg_r[0] + mk.wing[0].dot(v) + dk.wing[0].dot(q) * w,
                    vg_r[1] + mk.wing[1].dot(v) + dk.wing[1].dot(q) * w,
                ];
                let xg = [g[0] + dg[0] - ground_d[0], g[1] + dg[1] - ground_d[1]];
                flex_angle.push(xg[1].atan2(xg[0]));
                flex_rate.push((xg[0] * vg[1] - xg[1] * vg[0]) / (xg[0].powi(2) + xg[1].powi(2)));
                flex_com.push([g[0] + dg[0], g[1] + dg[1]]);
            }
            None => {
                flex_angle.push(motion.rocker.angle + rot_d);
                flex_rate.push(motion.rocker.angular_velocity + rot_d_rate);
            }
        }
        positions.push(
            pos.iter()
                .zip(&mesh0.nodes)
                .map(|(p, n0)| [n0.x, p[0], p[1]])
                .collect::<Vec<_>>(),
        );
        displacements.push(u);
        rig.push(rs);
    }
    // Beam stresses at the model angles that fall on a step.
    let mut max_stress: BTreeMap<String, f64> = BTreeMap::new();
    if spring.is_some() {
        max_stress.insert(part::COMPLIANT_SEGMENT.to_string(), seg_stress);
    }
    let nm = fm.models.len();
    for (j, model) in fm.models.iter().enumerate() {
        let k = ((j as f64 * ms as f64 / nm as f64).round() as usize) % ms;
        let lv = crate::statics::load_vector::LoadVector {
            full: vec![0.0; displacements[k].len()],
            beam_line_load: vec![nalgebra::Vector3::zeros(); model.mesh.beams.len()],
        };
        let states = crate::statics::recovery::beam_states(
            &model.design,
            &model.mesh,
            &displacements[k],
            &lv,
            None,
            file,
        )?;
        for (e, s) in states.iter().enumerate() {
            if let Some(sig) = s.max_stress {
                let p = display_part(
                    model.design.beams[model.mesh.beams[e].line]
                        .part
                        .as_deref()
                        .unwrap_or("beams"),
                );
                let entry = max_stress.entry(p).or_insert(0.0);
                *entry = entry.max(sig);
            }
        }
    }

    // Energy over the steady period.
    let mut work_loads = 0.0;
    let mut work_param = 0.0;
    let mut dissipated = 0.0;
    let mut gross = 0.0;
    let chi = if options.flexible.coriolis { 1.0 } else { 0.0 };
    // Newmark's own discrete balance over each step (Δq = Δt (q̇ₙ + q̇ₙ₊₁)/2 against the
    // step-averaged forces), the parametric work from the interpolated derivatives of K and M.
    let damping_force = |k: usize| {
        let (mk, dk) = &resp.models[k];
        let s = &resp.steps[k];
        let mut d = &mk.c * &s.v + &mk.kw * &s.q;
        if options.flexible.coriolis {
            d += &dk.m * &s.v * w;
        }
        d
    };
    for k in 0..ms {
        let k1 = (k + 1) % ms;
        let (s0, s1) = (&resp.steps[k], &resp.steps[k1]);
        let (m0, d0) = &resp.models[k];
        let (m1, d1) = &resp.models[k1];
        let dq = (&s0.v + &s1.v) * (0.5 * dt);
        let p_load = dq.dot(&((&m0.f + &m1.f) * 0.5));
        work_loads += p_load;
        gross += p_load.abs();
        let param = |s: &integration::ResponseStep, d: &flexible::ReducedModel| {
            0.5 * s.q.dot(&(&d.k * &s.q)) * w + (0.5 - chi) * s.v.dot(&(&d.m * &s.v)) * w
        };
        work_param += 0.5 * (param(s0, d0) + param(s1, d1)) * dt;
        dissipated += dq.dot(&((damping_force(k) + damping_force(k1)) * 0.5));
    }
    let rigid_work: f64 = rig.iter().map(|s| s.drive_torque * w2 * dt).sum();
    let aero_work: f64 = rig.iter().map(|s| s.aerodynamic_power * dt).sum();
    let drive_work = rigid_work + work_loads + work_param;
    let lost = aero_work + dissipated;
    let denominator = if lost > 1e-12 * (gross + rigid_work.abs()) {
        lost
    } else {
        gross.max(f64::MIN_POSITIVE)
    };
    let energy = EnergyBalance {
        drive_work_per_cycle_j: drive_work,
        dissipated_per_cycle_j: lost,
        balance_error: (drive_work - lost).abs() / denominator,
    };
    let _ = period;

    let series = |angle: Vec<f64>, rate: Vec<f64>, torque: Vec<f64>, com: Vec<[f64; 2]>| {
        let mut angle = angle;
        unwrap(&mut angle);
        let rate_deg: Vec<f64> = rate.iter().map(|r| r.to_degrees()).collect();
        MotionSeries {
            output_angle_deg: angle.iter().map(|a| a.to_degrees()).collect(),
            output_angular_velocity_std_deg_s: std_dev(&rate_deg),
            output_angular_velocity_range_deg_s: [
                rate_deg.iter().copied().fold(f64::INFINITY, f64::min),
                rate_deg.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            ],
            output_angular_velocity_deg_s: rate_deg,
            peak_drive_torque_nm: peak(&torque),
            rms_drive_torque_nm: rms(&torque),
            drive_torque_nm: torque,
            wing_com: com,
        }
    };
    let rigid_series = series(
        rig.iter().map(|s| s.output_angle).collect(),
        rig.iter().map(|s| s.output_angular_velocity).collect(),
        rig.iter().map(|s| s.drive_torque).collect(),
        rig.iter().filter_map(|s| s.wing_com).collect(),
    );
    let (def, node, kmax) = max_def;
    let at = positions[kmax][node];
    let link_names = [part::CRANK, part::COUPLER, part::ROCKER];
    let flexible_series = FlexibleSeries {
        motion: series(
            flex_angle,
            flex_rate,
            flex_torque,
            if has_wing { flex_com } else { Vec::new() },
        ),
        max_deformation_m: def,
        max_deformation_at: at,
        max_deformation_part: display_part(&topo.node_part[node]),
        max_deformation_crank_angle_deg: crank_angle_deg[kmax],
        max_deformation_by_part_m: by_part,
        links: link_names
            .iter()
            .zip(links)
            .map(|(n, d)| {
                (
                    n.to_string(),
                    LinkDeflection {
                        max_midspan_deflection_m: peak(&d),
                        midspan_deflection_m: d,
                    },
                )
            })
            .collect(),
        max_stress_pa: max_stress,
    };
    if resp.floquet_radius > 1.0 {
        warnings.push(format!(
            "the periodic response is unstable: a Floquet multiplier of the period map has |μ| = {:.6} > 1",
            resp.floquet_radius
        ));
    }
    if resp.periodicity_error > 1e-4 {
        warnings.push(format!(
            "the response has not settled to a periodic state: periodicity error {:.1e} after {} periods",
            resp.periodicity_error, options.periods
        ));
    }
    if fm.first_frequency_hz > 0.0 && fm.first_frequency_hz < 2.0 * f {
        warnings.push(format!(
            "the first elastic mode ({:.2} Hz) lies below twice the flapping frequency: the small-deformation model may not hold",
            fm.first_frequency_hz
        ));
    }
    let result = CycleResult {
        name: design.name.clone(),
        flapping_frequency_hz: f,
        steps_per_period: ms,
        periods: options.periods,
        periodicity_error: resp.periodicity_error,
        crank_angle_deg,
        time_s,
        rigid: rigid_series,
        flexible: flexible_series,
        energy,
        method: CycleMethod {
            model_angles: nm,
            basis_vectors: fm.basis_size(),
            steady_state: match options.flexible.steady_state {
                flexible::SteadyState::Shooting => "shooting",
                flexible::SteadyState::Transient => "transient",
            },
            integrator: "hht-alpha",
            hht_alpha: options.flexible.hht_alpha,
            interpolation_error: fm.interpolation_error,
            first_frequency_hz: fm.first_frequency_hz,
            coriolis_coupling: options.flexible.coriolis,
        },
        warnings,
    };
    let _ = LinkId::Ground;
    Ok(CycleAnalysis {
        result,
        mesh: mesh0.clone(),
        positions,
        displacements,
        timings: [
            build_s,
            integrate_s,
            clock.elapsed().as_secs_f64() - build_s - integrate_s,
        ],
    })
}

/// A part name for reports ("" → "ground").
fn display_part(p: &str) -> String {
    if p.is_empty() {
        "ground".into()
    } else {
        p.to_string()
    }
}
