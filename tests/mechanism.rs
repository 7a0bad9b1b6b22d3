//! Tests of the closed-form mechanism model: four-bar kinematics and the PRBM.
//!
//! Order: identities (loop closure, finite differences, dead-centre conditions, monotone
//! transmission angle), then reference numbers (`docs/references.md`, Norton, Howell),
//! then errors.

use approx::assert_relative_eq;
use flapmodal::material::Isotropic;
use flapmodal::mechanism::{
    crank_rocker_from_extended_crank_angle, crank_rocker_with_crank_length,
    limit_crank_angle_from_time_ratio, synthesize_crank_rocker, time_ratio_from_limit_crank_angle,
    Circuit, FourBar, Grashof, Link, MechanismError, MechanismOptions, MechanismReport,
    PrbmSegment, TransmissionBand, VALIDITY_LIMIT_RAD,
};
use std::f64::consts::{PI, TAU};

/// ω₂ = 2π · 4.5 Hz = 28.2743 rad/s (references.md test vectors).
const CRANK_SPEED: f64 = TAU * 4.5;

fn bar(a: f64, b: f64, c: f64, d: f64) -> FourBar {
    FourBar::new(a, b, c, d).expect("valid test linkage")
}

/// Residual of a e^{iθ₂} + b e^{iθ₃} − c e^{iθ₄} − d, relative to the longest link.
fn loop_residual(l: &FourBar, t2: f64, t3: f64, t4: f64) -> f64 {
    let x = l.crank * t2.cos() + l.coupler * t3.cos() - l.rocker * t4.cos() - l.ground;
    let y = l.crank * t2.sin() + l.coupler * t3.sin() - l.rocker * t4.sin();
    x.hypot(y) / l.crank.max(l.coupler).max(l.rocker).max(l.ground)
}

fn angle_diff(x: f64, y: f64) -> f64 {
    (x - y).sin().atan2((x - y).cos())
}

// ---------------------------------------------------------------------------------------------
// Identities
// ---------------------------------------------------------------------------------------------

#[test]
fn loop_closure_holds_on_both_circuits() {
    for l in [
        bar(2.0, 7.0, 9.0, 6.0),
        bar(8.0, 30.0, 20.0, 28.0),
        bar(4.0, 5.0, 6.0, 2.0),
    ] {
        for k in 0..72 {
            let t2 = TAU * k as f64 / 72.0;
            for circuit in [Circuit::Open, Circuit::Crossed] {
                let p = l.position(t2, circuit).unwrap();
                assert!(loop_residual(&l, t2, p.coupler_angle, p.rocker_angle) < 1e-13);
                // μ is the interior angle at C: cos μ = cos(θ₄ − θ₃) on either circuit.
                let mu = l.transmission_angle(t2).unwrap();
                assert_relative_eq!(
                    mu.cos(),
                    (p.rocker_angle - p.coupler_angle).cos(),
                    epsilon = 1e-12
                );
            }
            // The crossed circuit is the mirror image of the open one about BD: the two rocker
            // positions differ, except at a toggle.
            let open = l.position(t2, Circuit::Open).unwrap();
            let crossed = l.position(t2, Circuit::Crossed).unwrap();
            assert!(angle_diff(open.rocker_angle, crossed.rocker_angle).abs() > 1e-6);
        }
    }
}

#[test]
fn velocities_and_accelerations_match_central_differences() {
    // ω = (dθ/dθ₂) ω₂ and α = (d²θ/dθ₂²) ω₂² + (dθ/dθ₂) α₂ (chain rule), both by central
    // differences of the position analysis, h = 1e-4 rad (truncation ~h² ≈ 1e-8 relative).
    let h = 1e-4;
    let alpha2 = 37.0; // an arbitrary non-zero crank acceleration exercises the α₂ terms
    for (l, circuit) in [
        (bar(2.0, 7.0, 9.0, 6.0), Circuit::Open),
        (bar(8.0, 30.0, 20.0, 28.0), Circuit::Crossed),
        (bar(4.0, 5.0, 6.0, 2.0), Circuit::Open),
    ] {
        for k in 0..24 {
            let t2 = 0.1 + TAU * k as f64 / 24.0;
            let s = l.kinematics(t2, CRANK_SPEED, alpha2, circuit).unwrap();
            let p0 = l.position(t2, circuit).unwrap();
            let pm = l.position(t2 - h, circuit).unwrap();
            let pp = l.position(t2 + h, circuit).unwrap();
            for (theta0, thetam, thetap, w, a) in [
                (
                    p0.coupler_angle,
                    pm.coupler_angle,
                    pp.coupler_angle,
                    s.velocity.coupler,
                    s.acceleration.coupler,
                ),
                (
                    p0.rocker_angle,
                    pm.rocker_angle,
                    pp.rocker_angle,
                    s.velocity.rocker,
                    s.acceleration.rocker,
                ),
            ] {
                let d1 = angle_diff(thetap, thetam) / (2.0 * h);
                let d2 = (angle_diff(thetap, theta0) - angle_diff(theta0, thetam)) / (h * h);
                let scale = CRANK_SPEED * CRANK_SPEED;
                assert_relative_eq!(w, d1 * CRANK_SPEED, epsilon = 1e-6 * CRANK_SPEED);
                assert_relative_eq!(a, d2 * scale + d1 * alpha2, epsilon = 1e-4 * scale);
            }
        }
    }
}

#[test]
fn dead_centres_are_collinear_with_zero_rocker_velocity() {
    for l in [bar(2.0, 7.0, 9.0, 6.0), bar(8.0, 30.0, 20.0, 28.0)] {
        let lim = l.limit_positions().unwrap();
        let ext = l
            .kinematics(lim.extended_crank_angle, CRANK_SPEED, 0.0, Circuit::Open)
            .unwrap();
        let fold = l
            .kinematics(lim.folded_crank_angle, CRANK_SPEED, 0.0, Circuit::Open)
            .unwrap();
        // Extended: coupler continues the crank (θ₃ = θ₂); folded: it doubles back (θ₃ = θ₂ − π).
        assert!(angle_diff(ext.position.coupler_angle, lim.extended_crank_angle).abs() < 1e-7);
        assert!(angle_diff(fold.position.coupler_angle, lim.folded_crank_angle - PI).abs() < 1e-7);
        assert!(ext.velocity.rocker.abs() < 1e-6 * CRANK_SPEED);
        assert!(fold.velocity.rocker.abs() < 1e-6 * CRANK_SPEED);
        assert_relative_eq!(
            ext.position.rocker_angle,
            lim.extended_rocker_angle,
            epsilon = 1e-9
        );
        assert_relative_eq!(
            fold.position.rocker_angle,
            lim.folded_rocker_angle,
            epsilon = 1e-9
        );
        // The dead centres bound the rocker motion over a dense scan.
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for k in 0..20000 {
            let t4 = l
                .position(TAU * k as f64 / 20000.0, Circuit::Open)
                .unwrap()
                .rocker_angle;
            lo = lo.min(t4);
            hi = hi.max(t4);
        }
        assert!(lo >= lim.extended_rocker_angle - 1e-12 && lo - lim.extended_rocker_angle < 1e-6);
        assert!(hi <= lim.folded_rocker_angle + 1e-12 && lim.folded_rocker_angle - hi < 1e-6);
        assert_relative_eq!(lim.rocker_swing, hi - lo, epsilon = 1e-6);
        // The extended-to-folded stroke takes π + θ of crank rotation (counter-clockwise crank).
        let stroke = (lim.folded_crank_angle - lim.extended_crank_angle).rem_euclid(TAU);
        assert_relative_eq!(stroke, PI + lim.limit_crank_angle, epsilon = 1e-12);
        assert_relative_eq!(
            lim.time_ratio,
            time_ratio_from_limit_crank_angle(lim.limit_crank_angle).unwrap(),
            epsilon = 1e-14
        );
    }
}

#[test]
fn transmission_angle_extremes_are_at_zero_and_half_turn() {
    // references.md: μ_min at θ₂ = 0, μ_max at θ₂ = 180° (cos μ is affine in cos θ₂).
    for l in [
        bar(2.0, 7.0, 9.0, 6.0),
        bar(8.0, 30.0, 20.0, 28.0),
        bar(4.0, 5.0, 6.0, 2.0),
    ] {
        let x = l.transmission_angle_extremes().unwrap();
        assert_eq!(x.min_crank_angle, 0.0);
        assert_eq!(x.max_crank_angle, PI);
        for k in 0..3600 {
            let mu = l.transmission_angle(TAU * k as f64 / 3600.0).unwrap();
            assert!(mu >= x.min - 1e-14 && mu <= x.max + 1e-14);
        }
        // Closed form at θ₂ = 0: cos μ = (b² + c² − (d − a)²)/(2bc).
        let (a, b, c, d) = (l.crank, l.coupler, l.rocker, l.ground);
        let mu0 = ((b * b + c * c - (d - a) * (d - a)) / (2.0 * b * c)).acos();
        assert_relative_eq!(x.min, mu0, epsilon = 1e-14);
    }
    // (2, 7, 9, 6): cos μ_min = (49 + 81 − 16)/126, cos μ_max = (49 + 81 − 64)/126.
    let x = bar(2.0, 7.0, 9.0, 6.0)
        .transmission_angle_extremes()
        .unwrap();
    assert_relative_eq!(x.min, (114.0f64 / 126.0).acos(), epsilon = 1e-14);
    assert_relative_eq!(x.max, (66.0f64 / 126.0).acos(), epsilon = 1e-14);
    // 25.2° – 58.4°: outside the default 45°–135° band, inside a 20°–60° one.
    assert!(!x.is_within(&TransmissionBand::default()));
    assert!(x.is_within(&TransmissionBand {
        min_rad: 20f64.to_radians(),
        max_rad: 60f64.to_radians()
    }));
}

// ---------------------------------------------------------------------------------------------
// Reference numbers
// ---------------------------------------------------------------------------------------------

#[test]
fn closed_form_test_vectors_of_references_md() {
    // references.md, open circuit, ω₂ = 28.2743 rad/s, α₂ = 0. Tolerances: half a unit of the
    // last printed digit plus the effect of ω₂ printed to 4 decimals.
    let cases = [
        (
            [2.0, 7.0, 9.0, 6.0],
            0.3,
            [96.7313, 123.0613],
            [-17.5190, -13.9307],
            [-83.21, 218.75],
        ),
        (
            [2.0, 7.0, 9.0, 6.0],
            1.7,
            [65.4821, 111.8723],
            [-2.7878, 4.5883],
            [275.47, 196.55],
        ),
        (
            [8.0, 30.0, 20.0, 28.0],
            0.3,
            [34.9419, 77.7760],
            [-9.6605, -5.0723],
            [229.42, 626.10],
        ),
    ];
    for (abcd, t2, theta_deg, omega, alpha) in cases {
        let l = bar(abcd[0], abcd[1], abcd[2], abcd[3]);
        let s = l.kinematics(t2, CRANK_SPEED, 0.0, Circuit::Open).unwrap();
        assert!((s.position.coupler_angle.to_degrees() - theta_deg[0]).abs() < 6e-5);
        assert!((s.position.rocker_angle.to_degrees() - theta_deg[1]).abs() < 6e-5);
        assert!((s.velocity.coupler - omega[0]).abs() < 1e-4);
        assert!((s.velocity.rocker - omega[1]).abs() < 1e-4);
        assert!((s.acceleration.coupler - alpha[0]).abs() < 6e-3);
        assert!((s.acceleration.rocker - alpha[1]).abs() < 6e-3);
    }
}

#[test]
fn time_ratio_and_limit_crank_angle() {
    // references.md: K = 1.1 ⇒ θ = 180°·0.1/2.1 = 8.5714°.
    let theta = limit_crank_angle_from_time_ratio(1.1).unwrap();
    assert!((theta.to_degrees() - 8.5714).abs() < 5e-5);
    assert_relative_eq!(
        time_ratio_from_limit_crank_angle(theta).unwrap(),
        1.1,
        epsilon = 1e-14
    );
    assert_eq!(limit_crank_angle_from_time_ratio(1.0).unwrap(), 0.0);
    assert!(limit_crank_angle_from_time_ratio(-1.0).is_err());
    assert!(limit_crank_angle_from_time_ratio(f64::NAN).is_err());
    assert!(time_ratio_from_limit_crank_angle(PI).is_err());
}

#[test]
fn grashof_classes_of_known_linkages() {
    // Grashof's rule (Norton, Design of Machinery §2.12): s + l vs p + q, then the shortest link.
    assert_eq!(bar(2.0, 7.0, 9.0, 6.0).grashof(), Grashof::CrankRocker); // 2 + 9 < 7 + 6
    assert_eq!(bar(8.0, 30.0, 20.0, 28.0).grashof(), Grashof::CrankRocker); // 8 + 30 < 48
    assert_eq!(bar(4.0, 5.0, 6.0, 2.0).grashof(), Grashof::DoubleCrank); // ground shortest
    assert_eq!(bar(4.0, 2.0, 6.0, 5.0).grashof(), Grashof::DoubleRocker); // coupler shortest
    assert_eq!(bar(4.0, 5.0, 2.0, 6.0).grashof(), Grashof::RockerCrank); // rocker shortest
    assert_eq!(bar(2.0, 6.0, 2.0, 6.0).grashof(), Grashof::ChangePoint); // parallelogram
    assert_eq!(bar(5.0, 6.0, 7.0, 8.0).grashof(), Grashof::ChangePoint); // 5 + 8 = 6 + 7
    assert_eq!(bar(4.0, 6.0, 7.0, 10.0).grashof(), Grashof::NonGrashof); // 14 > 13
                                                                         // Serialised names used by the CLI.
    assert_eq!(
        serde_json::to_string(&Grashof::CrankRocker).unwrap(),
        "\"crank-rocker\""
    );
    assert_eq!(
        serde_json::to_string(&Grashof::NonGrashof).unwrap(),
        "\"non-grashof\""
    );
    // Only Grashof linkages with the crank or ground shortest let the crank turn fully.
    assert!(bar(2.0, 7.0, 9.0, 6.0).crank_fully_rotates());
    assert!(bar(4.0, 5.0, 6.0, 2.0).crank_fully_rotates());
    assert!(!bar(4.0, 2.0, 6.0, 5.0).crank_fully_rotates());
    assert!(!bar(4.0, 6.0, 7.0, 10.0).crank_fully_rotates());
}

#[test]
fn synthesis_reproduces_reference_proportions() {
    // references.md: K = 1.1, d = 30 mm: ψ = 40° → a 7.900, b 25.433, c 23.694 mm,
    // μ 53.3°–100.9°; ψ = 60° → a 9.800, b 27.948, c 19.987 mm, μ 46.3°–111.2°.
    // Those proportions maximise μ_min with the crank on a 0.1 mm grid: with the crank fixed at
    // the reference value, the closed-form family must give b and c to the printed 1 µm.
    let d = 0.030;
    let refs = [
        (40.0f64, 7.900e-3, 25.433e-3, 23.694e-3, 53.3, 100.9),
        (60.0f64, 9.800e-3, 27.948e-3, 19.987e-3, 46.3, 111.2),
    ];
    for (psi_deg, a, b, c, mu_min, mu_max) in refs {
        let psi = psi_deg.to_radians();
        let at_ref = crank_rocker_with_crank_length(1.1, psi, d, a).unwrap();
        let l = at_ref.linkage;
        assert!((l.crank - a).abs() < 1e-12);
        assert!((l.coupler - b).abs() < 1e-6, "b = {}", l.coupler);
        assert!((l.rocker - c).abs() < 1e-6, "c = {}", l.rocker);
        assert!((at_ref.transmission.min.to_degrees() - mu_min).abs() < 0.05);
        assert!((at_ref.transmission.max.to_degrees() - mu_max).abs() < 0.05);
        // The sized linkage has the requested K and ψ (identity of the construction).
        let lim = l.limit_positions().unwrap();
        assert_relative_eq!(lim.time_ratio, 1.1, epsilon = 1e-10);
        assert_relative_eq!(lim.rocker_swing, psi, epsilon = 1e-10);

        // The continuous optimum is at least as good and lies within one 0.1 mm grid step.
        let opt = synthesize_crank_rocker(1.1, psi, d).unwrap();
        assert!(opt.transmission.quality() >= at_ref.transmission.quality() - 1e-12);
        assert!(
            (opt.linkage.crank - a).abs() < 0.1e-3,
            "a = {}",
            opt.linkage.crank
        );
        let lim = opt.linkage.limit_positions().unwrap();
        assert_relative_eq!(lim.time_ratio, 1.1, epsilon = 1e-10);
        assert_relative_eq!(lim.rocker_swing, psi, epsilon = 1e-10);
        // Local optimality in the free parameter.
        for dt in [-1e-3, 1e-3] {
            let q =
                crank_rocker_from_extended_crank_angle(1.1, psi, d, opt.extended_crank_angle + dt)
                    .unwrap()
                    .transmission_angle_extremes()
                    .unwrap()
                    .quality();
            assert!(q <= opt.transmission.quality() + 1e-12);
        }
    }
    // references.md: "with μ ≥ 45° the rocker swing tops out near 60–65°".
    let q60 = synthesize_crank_rocker(1.1, 60f64.to_radians(), d).unwrap();
    let q66 = synthesize_crank_rocker(1.1, 66f64.to_radians(), d).unwrap();
    assert!(q60.transmission.quality() > 45f64.to_radians());
    assert!(q66.transmission.quality() < 45f64.to_radians());
}

#[test]
fn cycle_analysis_statistics() {
    let l = crank_rocker_with_crank_length(1.1, 40f64.to_radians(), 0.030, 7.9e-3)
        .unwrap()
        .linkage;
    let c = l.cycle_analysis(4.5, 360).unwrap();
    assert_eq!(c.crank_angle_rad.len(), 360);
    assert_relative_eq!(c.crank_speed_rad_s, CRANK_SPEED, epsilon = 1e-14);
    // Samples agree with the pointwise kinematics.
    let s = l
        .kinematics(c.crank_angle_rad[17], CRANK_SPEED, 0.0, Circuit::Open)
        .unwrap();
    assert_eq!(c.rocker_angular_velocity_rad_s[17], s.velocity.rocker);
    assert_eq!(
        c.rocker_angular_acceleration_rad_s2[17],
        s.acceleration.rocker
    );
    // ω₄ is the derivative of a periodic θ₄: its mean over a period vanishes, and uniform
    // sampling of a smooth periodic function converges spectrally, so 360 and 3600 samples
    // give the same standard deviation.
    let max_w = c
        .rocker_angular_velocity_min_rad_s
        .abs()
        .max(c.rocker_angular_velocity_max_rad_s);
    assert!(c.rocker_angular_velocity_mean_rad_s.abs() < 1e-10 * max_w);
    let fine = l.cycle_analysis(4.5, 3600).unwrap();
    assert_relative_eq!(
        c.rocker_angular_velocity_std_rad_s,
        fine.rocker_angular_velocity_std_rad_s,
        max_relative = 1e-10
    );
    assert!(c.rocker_angular_velocity_min_rad_s < 0.0 && c.rocker_angular_velocity_max_rad_s > 0.0);
    // Rocker extremes are the exact dead centres: 40° apart; samples stay inside.
    assert_relative_eq!(
        c.rocker_angle_max_rad - c.rocker_angle_min_rad,
        40f64.to_radians(),
        epsilon = 1e-10
    );
    for &t4 in &c.rocker_angle_rad {
        assert!(t4 >= c.rocker_angle_min_rad - 1e-12 && t4 <= c.rocker_angle_max_rad + 1e-12);
    }
    // Speed scales linearly with frequency, acceleration quadratically (α₂ = 0).
    let double = l.cycle_analysis(9.0, 360).unwrap();
    assert_relative_eq!(
        double.rocker_angular_velocity_std_rad_s,
        2.0 * c.rocker_angular_velocity_std_rad_s,
        max_relative = 1e-12
    );
    assert_relative_eq!(
        double.rocker_angular_acceleration_max_abs_rad_s2,
        4.0 * c.rocker_angular_acceleration_max_abs_rad_s2,
        max_relative = 1e-12
    );
    let json = serde_json::to_value(&c).unwrap();
    assert!(json["rocker_angular_velocity_std_rad_s"].is_number());
    assert!(json["limits"]["time_ratio"].is_number());
}

/// Spring-steel strip 20 mm × 10 mm × 0.3 mm: I = w t³/12 = 2.25e-14 m⁴, c = 0.15 mm,
/// E = 206 GPa, σ_y = 1160 MPa (references.md materials).
fn steel_strip() -> PrbmSegment {
    let steel = Isotropic {
        youngs_modulus: 206e9,
        poisson_ratio: 0.3,
        density: 7850.0,
        allowable_stress: Some(1160e6),
        loss_factor: None,
    };
    PrbmSegment::from_material(0.020, &steel, 0.010 * 0.0003f64.powi(3) / 12.0, 0.15e-3).unwrap()
}

#[test]
fn prbm_constants_and_geometry() {
    let s = steel_strip();
    assert_eq!(s.gamma, 0.85);
    assert_eq!(s.stiffness_coefficient, 2.65);
    assert_eq!(s.allowable_stress, Some(1160e6));
    // k = γ K_Θ E I / L = 0.85 · 2.65 · 206e9 · 2.25e-14 / 0.02 = 0.522016875 N·m/rad (by hand).
    assert_relative_eq!(s.spring_constant(), 0.522016875, max_relative = 1e-12);
    // Characteristic pivot (1 − γ)L = 3 mm from the fixed end.
    assert_relative_eq!(s.characteristic_pivot_offset(), 3e-3, max_relative = 1e-12);
    // Tip: undeflected at (L, 0); always γL from the characteristic pivot (rigid PRB link).
    let (x0, y0) = s.tip_position(0.0);
    assert_relative_eq!(x0, 0.020, max_relative = 1e-15);
    assert_eq!(y0, 0.0);
    for theta_deg in [-60.0f64, -10.0, 25.0, 64.0] {
        let (x, y) = s.tip_position(theta_deg.to_radians());
        let r = (x - s.characteristic_pivot_offset()).hypot(y);
        assert_relative_eq!(r, s.pseudo_rigid_link_length(), max_relative = 1e-12);
    }
    // Θ = 90°: a/L = 1 − γ, b/L = γ.
    let (x, y) = s.tip_position(PI / 2.0);
    assert_relative_eq!(x, 0.15 * 0.020, max_relative = 1e-12);
    assert_relative_eq!(y, 0.85 * 0.020, max_relative = 1e-12);
    assert_relative_eq!(s.tip_slope(0.5), 1.2385 * 0.5, max_relative = 1e-15);
    assert_relative_eq!(VALIDITY_LIMIT_RAD, 64f64.to_radians(), max_relative = 1e-15);
}

#[test]
fn prbm_small_deflection_stiffness_and_stress() {
    let s = steel_strip();
    let ei_over_l3 = s.youngs_modulus * s.second_moment / s.length.powi(3);
    // references.md: k/(γL)² = K_Θ EI/(γ L³) = (2.65/0.85) EI/L³ ≈ 3.12 EI/L³ ...
    let ratio = s.small_deflection_tip_stiffness() / ei_over_l3;
    assert_relative_eq!(ratio, 2.65 / 0.85, max_relative = 1e-12);
    assert!((ratio - 3.12).abs() < 0.005);
    // ... within 4 % of the Euler–Bernoulli cantilever's 3 EI/L³.
    assert!((ratio / 3.0 - 1.0).abs() < 0.04);
    // Stress bound vs beam theory for a small tip deflection δ = γLΘ under a tip force:
    // σ_EB = (3 EI δ/L³) L c / I. The bound exceeds it by K_Θ/(3γ) = 1.039 (conservative).
    let theta = 1e-3;
    let delta = s.pseudo_rigid_link_length() * theta;
    let sigma_eb = 3.0 * ei_over_l3 * delta * s.length * s.extreme_fibre / s.second_moment;
    assert_relative_eq!(
        s.bending_stress(theta) / sigma_eb,
        2.65 / (3.0 * 0.85),
        max_relative = 1e-12
    );
}

#[test]
fn prbm_energy_over_the_cycle() {
    let s = steel_strip();
    // V = ½ k Θ² for Θ = 30°: 0.5 · 0.522016875 · (π/6)² = 0.0715569 J (by hand).
    assert_relative_eq!(
        s.potential_energy(PI / 6.0),
        0.071556945,
        max_relative = 1e-8
    );
    assert_eq!(s.potential_energy(0.0), 0.0);

    let l = crank_rocker_with_crank_length(1.1, 40f64.to_radians(), 0.030, 7.9e-3)
        .unwrap()
        .linkage;
    let c = l.cycle_analysis(4.5, 360).unwrap();
    let lim = l.limit_positions().unwrap();
    // Unstressed at mid-swing: max |Θ| = ψ/2 = 20°, V_max = ½ k (20°)² = 0.0318031 J, V_min = 0.
    let mid = 0.5 * (lim.extended_rocker_angle + lim.folded_rocker_angle);
    let p = s.over_cycle(&c, mid).unwrap();
    assert_relative_eq!(
        p.deflection_max_abs_rad,
        20f64.to_radians(),
        epsilon = 1e-10
    );
    assert_relative_eq!(p.potential_energy_max_j, 0.031803087, max_relative = 1e-7);
    assert_eq!(p.potential_energy_min_j, 0.0);
    assert!(
        p.potential_energy_mean_j > 0.0 && p.potential_energy_mean_j < p.potential_energy_max_j
    );
    for (x, v) in p.deflection_rad.iter().zip(&p.potential_energy_j) {
        assert_relative_eq!(*v, 0.5 * s.spring_constant() * x * x, max_relative = 1e-14);
    }
    assert!(!p.exceeds_validity_range);
    // σ = (k Θ/γ) c/I = 1.429 GPa at 20°, above the 1160 MPa yield: flagged.
    assert_relative_eq!(p.bending_stress_max_pa, 1.429162858e9, max_relative = 1e-8);
    assert_eq!(p.exceeds_allowable_stress, Some(true));
    // Unstressed at the extended dead centre: max |Θ| = ψ = 40°, V_min = 0, V_max = 4× above.
    let p = s.over_cycle(&c, lim.extended_rocker_angle).unwrap();
    assert_relative_eq!(
        p.potential_energy_max_j,
        4.0 * 0.031803087,
        max_relative = 1e-7
    );
    assert_eq!(p.potential_energy_min_j, 0.0);
    // Unstressed 50° below the swing: |Θ| from 50° to 90°, beyond the 64° validity range.
    let p = s
        .over_cycle(&c, lim.extended_rocker_angle - 50f64.to_radians())
        .unwrap();
    assert!(p.exceeds_validity_range);
    assert_relative_eq!(
        p.potential_energy_min_j,
        s.potential_energy(50f64.to_radians()),
        max_relative = 1e-9
    );
    // No allowable: no stress verdict.
    let mut free = s;
    free.allowable_stress = None;
    assert_eq!(
        free.over_cycle(&c, mid).unwrap().exceeds_allowable_stress,
        None
    );
}

#[test]
fn mechanism_report_combines_the_models() {
    let l = crank_rocker_with_crank_length(1.1, 40f64.to_radians(), 0.030, 7.9e-3)
        .unwrap()
        .linkage;
    let s = steel_strip();
    let r = MechanismReport::build(&l, &s, 4.5).unwrap();
    assert_eq!(r.grashof, Grashof::CrankRocker);
    assert_relative_eq!(r.time_ratio, 1.1, epsilon = 1e-10);
    assert_relative_eq!(r.rocker_swing_deg, 40.0, epsilon = 1e-8);
    assert!((r.limit_crank_angle_deg - 8.5714).abs() < 5e-5);
    assert!((r.transmission_angle_min_deg - 53.3).abs() < 0.05);
    assert!((r.transmission_angle_max_deg - 100.9).abs() < 0.05);
    assert!(r.transmission_angle_feasible);
    assert_relative_eq!(r.prbm_stiffness, s.spring_constant(), max_relative = 1e-15);
    assert_relative_eq!(r.potential_energy_max, 0.031803087, max_relative = 1e-7);
    assert_eq!(r.potential_energy_min, 0.0);
    let c = l.cycle_analysis(4.5, 360).unwrap();
    assert_relative_eq!(
        r.rocker_angular_velocity_std_deg_s,
        c.rocker_angular_velocity_std_rad_s.to_degrees(),
        max_relative = 1e-14
    );
    let json = serde_json::to_value(&r).unwrap();
    assert_eq!(json["grashof"], "crank-rocker");
    for key in [
        "crank",
        "coupler",
        "rocker",
        "ground",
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
        assert!(json[key].is_number(), "{key}");
    }
    // ψ = 66°: μ_min < 45° even at the best proportions → infeasible against the default band.
    let wide = synthesize_crank_rocker(1.1, 66f64.to_radians(), 0.030)
        .unwrap()
        .linkage;
    let r = MechanismReport::build_with(&wide, Some(&s), &MechanismOptions::default()).unwrap();
    assert!(!r.transmission_angle_feasible);
    // Options deserialise with defaults.
    let o: MechanismOptions = serde_json::from_str("{\"flapping_frequency_hz\": 6.0}").unwrap();
    assert_eq!(o.samples, 360);
    assert_eq!(o.unstressed_rocker_angle_rad, None);
}

// ---------------------------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------------------------

#[test]
fn invalid_lengths_name_the_link() {
    let e = FourBar::new(1.0, -2.0, 3.0, 4.0).unwrap_err();
    assert_eq!(
        e,
        MechanismError::InvalidLength {
            link: Link::Coupler,
            value: -2.0
        }
    );
    assert!(e.to_string().contains("coupler BC"));
    assert!(FourBar::new(f64::NAN, 2.0, 3.0, 4.0).is_err());
    assert!(FourBar::new(1.0, 2.0, 3.0, f64::INFINITY).is_err());
    assert!(FourBar::new(1.0, 2.0, 0.0, 4.0).is_err());
    assert!(PrbmSegment::new(0.02, 206e9, -1.0, 1e-4).is_err());
    let mut s = steel_strip();
    s.gamma = 1.5;
    assert!(s.validate().is_err());
}

#[test]
fn unassemblable_linkage_is_an_error() {
    // 1 + 1 < 10 − 1: B and D are always too far apart for coupler + rocker.
    let l = bar(1.0, 1.0, 1.0, 10.0);
    let e = l.position(0.0, Circuit::Open).unwrap_err();
    assert!(matches!(e, MechanismError::CannotAssemble { .. }));
    assert!(e.to_string().contains("cannot be assembled"));
    // A non-Grashof linkage assembles near θ₂ = 0 (BD = 6) but not at θ₂ = π (BD = 14 > 13).
    let l = bar(4.0, 6.0, 7.0, 10.0);
    assert!(l.position(0.0, Circuit::Open).is_ok());
    assert!(matches!(
        l.position(PI, Circuit::Open),
        Err(MechanismError::CannotAssemble { .. })
    ));
    assert!(matches!(
        l.transmission_angle_extremes(),
        Err(MechanismError::CrankCannotRotate { .. })
    ));
}

#[test]
fn non_crank_rocker_is_an_error() {
    let double_rocker = bar(4.0, 2.0, 6.0, 5.0);
    let e = double_rocker.limit_positions().unwrap_err();
    assert_eq!(
        e,
        MechanismError::NotCrankRocker {
            class: Grashof::DoubleRocker
        }
    );
    assert!(e.to_string().contains("double-rocker"));
    assert!(MechanismReport::build(&double_rocker, &steel_strip(), 4.5).is_err());
    assert!(double_rocker.cycle_analysis(4.5, 360).is_err());
    // A double crank turns fully: the cycle analysis works, the limit positions do not.
    let double_crank = bar(4.0, 5.0, 6.0, 2.0);
    let c = double_crank.cycle_analysis(4.5, 360).unwrap();
    assert!(c.limits.is_none());
    assert!(double_crank.limit_positions().is_err());
    // Bad cycle parameters.
    let l = bar(2.0, 7.0, 9.0, 6.0);
    assert!(l.cycle_analysis(0.0, 360).is_err());
    assert!(l.cycle_analysis(4.5, 2).is_err());
    // Flexure longer than the rocker: γL = 0.85 · 20 mm = 17 mm > c = 9 mm.
    let short = bar(2e-3, 7e-3, 9e-3, 6e-3);
    assert!(matches!(
        MechanismReport::build(&short, &steel_strip(), 4.5),
        Err(MechanismError::FlexureLongerThanRocker { .. })
    ));
    // Infeasible synthesis inputs.
    assert!(synthesize_crank_rocker(1.1, 0.0, 0.03).is_err());
    assert!(synthesize_crank_rocker(1.1, 40f64.to_radians(), -0.03).is_err());
    assert!(crank_rocker_with_crank_length(1.1, 40f64.to_radians(), 0.03, 0.5).is_err());
}
