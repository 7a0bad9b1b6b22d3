//! Strain energy by part and mechanism modes (modal::energy, modal::MECHANISM_ENERGY_SHARE).
//!
//! Order: the identity Σ parts = ½ φᵀKφ = ½ω² for mass-normalised modes, then the split of a
//! cantilever's bending energy between its halves against the Euler–Bernoulli mode shape, then
//! mechanism modes of an explicit compliant joint, then the input checks.

mod common;

use common::*;
use flapmodal::design::Design;
use flapmodal::modal::energy::strain_energy_by_part;
use flapmodal::modal::{self, AnalysisOptions, ModeKind};
use flapmodal::report::modes_csv;
use serde_json::json;

const CLAMPED_FREE: [f64; 2] = [1.875_104_07, 4.694_091_13];

/// Steel cantilever, 1 m, 20 mm (local y) × 10 mm (local z = global z), in two parts of equal
/// length, 20 elements each.
fn two_part_cantilever() -> Builder {
    let mut b = Builder::new("two-part");
    b.rectangle("bar", 0.02, 0.01);
    let p0 = b.point([0.0, 0.0, 0.0]);
    let p1 = b.point([0.5, 0.0, 0.0]);
    let p2 = b.point([1.0, 0.0, 0.0]);
    b.beam(p0, p1, "bar", 20, Some([0.0, 0.0, 1.0]));
    b.beam(p1, p2, "bar", 20, Some([0.0, 0.0, 1.0]));
    b.v["beams"][0]["part"] = json!("root half");
    b.v["beams"][1]["part"] = json!("tip half");
    b.support_point(p0, &["ux", "uy", "uz", "rx", "ry", "rz"]);
    b
}

/// Share of an Euler–Bernoulli cantilever mode's bending energy ∫ EI φ''² in its root half:
/// φ''(ξ) ∝ cosh βξ + cos βξ − σ (sinh βξ + sin βξ), σ = (cosh β + cos β)/(sinh β + sin β)
/// (Blevins, Table 8-1), integrated by Simpson's rule on 2,000 intervals (error ~1e-12).
fn root_half_share(beta: f64) -> f64 {
    let sigma = (beta.cosh() + beta.cos()) / (beta.sinh() + beta.sin());
    let curvature = |x: f64| {
        let t = beta * x;
        t.cosh() + t.cos() - sigma * (t.sinh() + t.sin())
    };
    let integral = |a: f64, b: f64| {
        let n = 2000;
        let h = (b - a) / n as f64;
        let mut s = curvature(a).powi(2) + curvature(b).powi(2);
        for i in 1..n {
            let w = if i % 2 == 1 { 4.0 } else { 2.0 };
            s += w * curvature(a + i as f64 * h).powi(2);
        }
        s * h / 3.0
    };
    integral(0.0, 0.5) / integral(0.0, 1.0)
}

#[test]
fn part_energies_add_up_to_half_omega_squared() {
    let b = two_part_cantilever();
    let a = run_dense(&b, 6);
    let design = b.design().unwrap();
    let e = strain_energy_by_part(
        &design,
        &a.mesh,
        &a.system.k_full,
        &a.shapes,
        "two-part.json",
    )
    .unwrap();
    for (m, parts) in a.result.modes.iter().zip(&e) {
        let total: f64 = parts.values().sum();
        // φᵀMφ = 1 ⇒ ½φᵀKφ = ½λ; the backward error ≤ 1e-15 bounds the gap far below 1e-9.
        assert!(
            rel(total, 0.5 * m.eigenvalue) < 1e-9,
            "mode {}: {total} vs {}",
            m.mode,
            0.5 * m.eigenvalue
        );
        let shares: f64 = m.strain_energy_fraction.values().sum();
        assert!((shares - 1.0).abs() < 1e-12);
        assert_eq!(
            m.strain_energy_fraction.keys().collect::<Vec<_>>(),
            ["root half", "tip half"]
        );
    }
}

#[test]
fn cantilever_bending_energy_splits_between_its_halves_as_the_closed_form() {
    let a = run_dense(&two_part_cantilever(), 4);
    // Modes in order: first bending along z (weak), along y (strong), second bending along z.
    for (i, beta) in [
        (0, CLAMPED_FREE[0]),
        (1, CLAMPED_FREE[0]),
        (2, CLAMPED_FREE[1]),
    ] {
        let expected = root_half_share(beta);
        let got = a.result.modes[i].strain_energy_fraction["root half"];
        // 20 Hermite elements per half: curvature error O((βh)²/12) ≲ 1e-3 pointwise, which
        // largely cancels in the ratio; shear energy of a 1 m × 20 mm bar is ~(βr)² ≈ 1e-4.
        assert!(
            (got - expected).abs() < 2e-3,
            "mode {}: root share {got}, Euler–Bernoulli {expected}",
            i + 1
        );
    }
    // The closed form itself: most of the first mode's energy is near the clamp.
    assert!(root_half_share(CLAMPED_FREE[0]) > 0.9);
}

/// The frame-joint case (cases/frame-joint.json): a carbon spar on a revolute hinge held by a
/// 0.74 N·m/rad spring. Named as a compliant joint, the spring makes mode 1 — the spar swinging
/// on the hinge, f ≈ 5 Hz — a mechanism mode: the spar is ~250× stiffer than the spring
/// (3EI/L ≈ 184 N·m/rad), so it stores about 1/250 of the energy.
#[test]
fn a_named_compliant_joint_makes_its_swing_a_mechanism_mode() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/cases/frame-joint.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let plain = Design::from_json_str(&v.to_string(), "frame-joint.json").unwrap();
    let options = AnalysisOptions {
        modes: Some(4),
        ..Default::default()
    };
    let a = modal::analyze(&plain, "frame-joint.json", &options).unwrap();
    assert!(a.result.modes.iter().all(|m| m.kind == ModeKind::Elastic));

    v["springs"][0]["part"] = json!("hinge spring");
    v["compliant_joints"] = json!(["hinge spring"]);
    let joint = Design::from_json_str(&v.to_string(), "frame-joint.json").unwrap();
    let b = modal::analyze(&joint, "frame-joint.json", &options).unwrap();
    let m1 = &b.result.modes[0];
    assert_eq!(m1.kind, ModeKind::Mechanism);
    assert!(m1.strain_energy_fraction["hinge spring"] > 1.0 - 3.0 / 250.0);
    // Same mode, same frequency and damping: the label changes, not the physics.
    assert_eq!(m1.frequency_hz, a.result.modes[0].frequency_hz);
    assert_eq!(m1.damping_ratio, a.result.modes[0].damping_ratio);
    // Rayleigh damping applies to it like any vibrating mode (ζ undefined only at ω = 0).
    assert!(m1.damping_ratio.unwrap() > 0.0);
    // The spar's own bending modes keep their energy in the spar and post.
    assert!(b.result.modes[1..]
        .iter()
        .all(|m| m.kind == ModeKind::Elastic));
    let csv = modes_csv(&b.result);
    let header = csv.lines().next().unwrap();
    // Strain energy columns, then the kinetic energy columns of the parts with mass.
    assert!(
        header.contains(",strain_energy_fraction:beams,strain_energy_fraction:hinge spring,kinetic_energy_fraction:"),
        "{header}"
    );
}

#[test]
fn a_compliant_joint_naming_no_part_is_refused() {
    let mut b = two_part_cantilever();
    b.v["compliant_joints"] = json!(["root half", "flexure"]);
    let err = b.design().unwrap_err().to_string();
    assert!(err.contains("compliant_joints[1]"), "{err}");
    assert!(err.contains("\"flexure\""), "{err}");
    assert!(err.contains("root half"), "{err}");
}

/// A model in one part takes the short path (½φᵀKφ on the assembled K, no element pass): the
/// same identity Σ = ½λ holds, and the whole share is that part's.
#[test]
fn a_single_part_model_holds_all_the_energy_in_that_part() {
    let mut b = Builder::new("one-part");
    b.rectangle("bar", 0.02, 0.01);
    let p0 = b.point([0.0, 0.0, 0.0]);
    let p1 = b.point([1.0, 0.0, 0.0]);
    b.beam(p0, p1, "bar", 20, Some([0.0, 0.0, 1.0]));
    b.support_point(p0, &["ux", "uy", "uz", "rx", "ry", "rz"]);
    let a = run_dense(&b, 4);
    let design = b.design().unwrap();
    let e = strain_energy_by_part(
        &design,
        &a.mesh,
        &a.system.k_full,
        &a.shapes,
        "one-part.json",
    )
    .unwrap();
    for (m, parts) in a.result.modes.iter().zip(&e) {
        // φᵀMφ = 1 ⇒ ½φᵀKφ = ½λ (backward error ≤ 1e-15).
        assert!(rel(parts["beams"], 0.5 * m.eigenvalue) < 1e-9);
        assert_eq!(m.strain_energy_fraction.len(), 1);
        assert_eq!(m.strain_energy_fraction["beams"], 1.0);
    }
}
