use flapmodal::design::Design;
use flapmodal::dynamics::{cycle, CycleOptions};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let d = Design::load(args[1].as_ref()).unwrap();
    let m: usize = args[2].parse().unwrap();
    let ba: usize = args[3].parse().unwrap();
    let ma: usize = args[4].parse().unwrap();
    let mp: usize = args[5].parse().unwrap();
    let mut o = CycleOptions {
        steps_per_period: m,
        ..Default::default()
    };
    o.flexible.basis_angles = ba;
    o.flexible.mode_angles = ma;
    o.flexible.modes_per_angle = mp;
    o.flexible.hht_alpha = std::env::var("HHT")
        .map(|v| v.parse().unwrap())
        .unwrap_or(0.0);
    o.flexible.geometric_stiffness = std::env::var("NOKG").is_err();
    o.flexible.frame_damping = std::env::var("NOFD").is_err();
    let t = std::time::Instant::now();
    let a = cycle(&d, "x", &o).unwrap();
    let r = &a.result;
    println!("M={m} basis={} maxdef={:.6e} flexstd={:.3} range={:?} peakT={:.5e} W={:.4e} D={:.4e} err={:.2e} per={:.1e} mu={:?} t={:.2}s {:?}",
        r.method.basis_vectors, r.flexible.max_deformation_m, r.flexible.motion.output_angular_velocity_std_deg_s,
        r.flexible.motion.output_angular_velocity_range_deg_s, r.flexible.motion.peak_drive_torque_nm,
        r.energy.drive_work_per_cycle_j, r.energy.dissipated_per_cycle_j, r.energy.balance_error, r.periodicity_error, r.warnings, t.elapsed().as_secs_f64(), a.timings);
}
