//! Rotational participation (modal::participation), shapes scaled to 1 mm (modal::scaled) and
//! the warnings of modal::checks: unit slips named by the user's keys, overdamped modes and
//! partial connections.
//!
//! Order: the sum rule Σ Γ_θ² = J over all modes against closed-form rotary inertias, then the
//! scaled shapes, then the warnings.

mod common;

use common::*;
use flapmodal::design::Design;
use flapmodal::modal::{self, AnalysisOptions};
use serde_json::{json, Value};

/// All modes of a small model: the dense solver with as many modes as DOFs (massless DOFs,
/// such as a shell's drilling rotation, give no finite mode and are left out).
fn all_modes(b: &Builder) -> modal::ModalAnalysis {
    let design = b.design().expect("valid design");
    let probe = run_dense(b, 1);
    let options = AnalysisOptions {
        modes: Some(probe.result.dofs),
        solver: flapmodal::solve::SolverChoice::Dense,
        ..Default::default()
    };
    modal::analyze(&design, "all.json", &options).expect("analysis runs")
}

/// Σ Γ_θ² over the modes about axis k, and the partial sums (ascending frequency).
fn inertia_sums(a: &modal::ModalAnalysis, k: usize) -> Vec<f64> {
    let mut sum = 0.0;
    a.result
        .modes
        .iter()
        .map(|m| {
            sum += m.effective_inertia.to_array()[k];
            sum
        })
        .collect()
}

/// A 0.3 m (span, x) × 0.1 m (chord, y) × 1 mm aluminium plate hinged along its root edge
/// x = 0 (ry free, so the rigid rotation about y is admissible) with a torsional spring there.
fn hinged_plate(span_divisions: usize) -> Builder {
    let mut b = Builder::new("hinged-plate");
    b.material("al", 69e9, 0.33, 2700.0);
    let p0 = b.point([0.0, 0.0, 0.0]);
    let p1 = b.point([0.3, 0.0, 0.0]);
    let p2 = b.point([0.3, 0.1, 0.0]);
    let p3 = b.point([0.0, 0.1, 0.0]);
    b.shell([p0, p1, p2, p3], 1e-3, "al", [span_divisions, 2]);
    b.support_line(p3, p0, &["ux", "uy", "uz", "rx", "rz"]);
    b.spring(&[p0], 5.0, [0.0, 1.0, 0.0], true);
    b
}

#[test]
fn effective_inertias_of_a_hinged_plate_sum_to_its_rotary_inertia() {
    let b = hinged_plate(6);
    let a = all_modes(&b);
    // Closed form about the root edge (y axis through the origin): ∫ρh x² dA = ρ h b a³/3, plus
    // the shell's rotary inertia ρh³/12 per unit area (the consistent mass of the MITC4 shell
    // for the bending rotations), ρ h³ a b/12. The rigid rotation (u_z = −x, θ_y = 1) is linear,
    // so the bilinear consistent mass integrates it exactly.
    let (rho, h, span, chord): (f64, f64, f64, f64) = (2700.0, 1e-3, 0.3, 0.1);
    let j = rho * h * chord * span.powi(3) / 3.0 + rho * h.powi(3) * span * chord / 12.0;
    let total = a.result.rotation_axes.total_inertia.ry;
    eprintln!("J_y = {total:.9e} kg·m² (closed form {j:.9e})");
    assert!(rel(total, j) < 1e-12, "total rotary inertia {total} vs {j}");
    assert_eq!(a.result.rotation_axes.through, "global origin");
    // Sum rule over every mode with mass: Σ Γ² = rᵀMr exactly (ΦΦᵀ = M⁻¹ on the space the
    // supports leave free, which contains r): only round-off in Φ, ~n ε.
    let sums = inertia_sums(&a, 1);
    let last = *sums.last().expect("modes");
    eprintln!(
        "{} modes: Σ Γ_θ² = {last:.9e}, mode 1 alone {:.6}",
        a.result.modes.len(),
        sums[0] / total
    );
    assert!(rel(last, total) < 1e-9, "Σ Γ² = {last} vs J = {total}");
    let fractions: f64 = a
        .result
        .modes
        .iter()
        .map(|m| m.effective_inertia_fraction.ry)
        .sum();
    assert!((fractions - 1.0).abs() < 1e-9);
    // Bessel's inequality: every partial sum stays below J, and the flapping mode 1 (the plate
    // swinging on its hinge spring) carries most of it.
    assert!(sums.iter().all(|s| *s <= total * (1.0 + 1e-12)));
    assert!(sums[0] > 0.5 * total);
}

#[test]
fn effective_inertias_of_a_hinged_rod_sum_to_m_l_squared_over_three() {
    // Steel rod, 0.5 m along x, 10 mm diameter, hinged about z at x = 0 with a torsional spring.
    let mut b = Builder::new("hinged-rod");
    b.section("rod", json!({"circle": {"diameter": 0.01}}));
    let p0 = b.point([0.0, 0.0, 0.0]);
    let p1 = b.point([0.5, 0.0, 0.0]);
    b.beam(p0, p1, "rod", 10, Some([0.0, 0.0, 1.0]));
    b.support_point(p0, &["ux", "uy", "uz", "rx", "ry"]);
    b.spring(&[p0], 50.0, [0.0, 0.0, 1.0], true);
    let a = all_modes(&b);
    // J_z = ρAL³/3 (the rod about its end) + ρ I L (the sections' rotary inertia, I = πd⁴/64).
    let (rho, d, l): (f64, f64, f64) = (STEEL_RHO, 0.01, 0.5);
    let area = std::f64::consts::PI * d * d / 4.0;
    let i = std::f64::consts::PI * d.powi(4) / 64.0;
    let j = rho * area * l.powi(3) / 3.0 + rho * i * l;
    let total = a.result.rotation_axes.total_inertia.rz;
    eprintln!("J_z = {total:.9e} kg·m² (closed form {j:.9e})");
    assert!(rel(total, j) < 1e-12);
    let sums = inertia_sums(&a, 2);
    let last = *sums.last().expect("modes");
    assert!(rel(last, total) < 1e-9, "Σ Γ² = {last} vs J = {total}");
    // The rotation about x (the rod's own axis) is admissible too except that rx is fixed at
    // the hinge: its inertia ρ I_p L is held by the support, and the sum over modes is smaller.
    assert!(
        inertia_sums(&a, 0).last().copied().unwrap_or(0.0)
            <= a.result.rotation_axes.total_inertia.rx * (1.0 + 1e-9)
    );
}

#[test]
fn a_cantilever_mode_is_scaled_to_1_mm_at_its_largest_translation() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/cases/cantilever-beam.json"
    ))
    .expect("case");
    let design = Design::from_json_str(&text, "cantilever-beam.json").expect("valid");
    let a = modal::analyze(&design, "cantilever-beam.json", &Default::default()).expect("runs");
    let m = &a.result.modes[0];
    let s = m.scaled.as_ref().expect("scaled shape");
    assert_eq!(s.reference, "largest translation");
    assert!((s.max_displacement_mm - 1.0).abs() < 1e-12);
    // q · max|u| = 1 mm by definition of q.
    assert!(rel(s.modal_amplitude * m.max_displacement, 1e-3) < 1e-12);
    // The first bending mode of a cantilever moves most at the free end, point 1 at x = 1 m.
    assert_eq!(s.nearest_point, "points[1]");
    assert!(s.nearest_point_distance_mm < 1e-9);
    assert!((s.max_displacement_at_mm[0] - 1000.0).abs() < 1e-9);
    assert_eq!(s.max_displacement_part, "beams[0]");
    assert!(s.flapping_rotation_deg.is_none());
}

// ---------------------------------------------------------------------------------------------
// Warnings
// ---------------------------------------------------------------------------------------------

fn baseline() -> Value {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/baseline.json"))
        .expect("case");
    serde_json::from_str(&text).expect("JSON")
}

fn analyze_value(v: &Value) -> modal::ModalAnalysis {
    let design = Design::from_json_str(&v.to_string(), "case.json").expect("valid");
    modal::analyze_design(&design, "case.json", &Default::default()).expect("runs")
}

fn warning_with<'a>(warnings: &'a [String], needle: &str) -> &'a str {
    warnings
        .iter()
        .find(|w| w.contains(needle))
        .unwrap_or_else(|| panic!("no warning with {needle:?} in {warnings:#?}"))
}

#[test]
fn an_actuator_wing_thickness_in_micrometres_is_named_by_its_key() {
    let mut v = baseline();
    v["actuator"]["wing"]["thickness"] = json!(50.0);
    let a = analyze_value(&v);
    let w = &a.result.warnings;
    let t = warning_with(w, "actuator.wing.thickness = 50 m is outside");
    assert!(t.contains("did you mean 50 µm?"), "{t}");
    // The membrane alone: ρ h × area = 1390 × 50 × 0.3 (0.12 + 0.08)/2 = 2085 kg (by hand).
    assert!(
        rel(a.result.total_mass, 2085.0) < 1e-3,
        "{}",
        a.result.total_mass
    );
    warning_with(w, "total mass is 2085 kg");
    // No warning names an expanded feature index: the user's file has no beams or shells.
    assert!(
        w.iter()
            .all(|s| !s.contains("beams[") && !s.contains("shells[")),
        "{w:#?}"
    );
}

#[test]
fn actuator_links_in_millimetres_are_warned_with_the_likely_unit() {
    let mut v = baseline();
    for key in ["crank", "coupler", "rocker", "ground"] {
        let x = v["actuator"][key].as_f64().expect("length");
        v["actuator"][key] = json!(1e3 * x);
    }
    let x = v["actuator"]["compliant_segment"]["length"]
        .as_f64()
        .expect("length");
    v["actuator"]["compliant_segment"]["length"] = json!(1e3 * x);
    let a = analyze_value(&v);
    let w = &a.result.warnings;
    for key in [
        "crank",
        "coupler",
        "rocker",
        "ground",
        "compliant_segment.length",
    ] {
        let t = warning_with(w, &format!("actuator.{key} = "));
        assert!(t.contains("did you mean") && t.contains(" mm?"), "{t}");
    }
    warning_with(w, "times actuator.wing.semi_span");
    // The 1000-times larger linkage flaps the wing at a few mHz, far below the damping
    // anchors (4.5 and 60 Hz): the Rayleigh fit overdamps it, and the warning names the
    // anchors and the mode.
    let t = warning_with(w, "overdamped");
    assert!(
        t.contains("mode 1 at ") && t.contains("4.5 Hz at ζ = 2 %"),
        "{t}"
    );
    assert!(a.result.modes[0].damping_ratio.expect("ζ") >= 1.0);
}

#[test]
fn the_shipped_baseline_passes_the_plausibility_bands_and_reports_its_flapping_inertia() {
    let a = analyze_value(&baseline());
    let w = &a.result.warnings;
    assert!(
        w.iter()
            .all(|s| !s.contains("plausible") && !s.contains("overdamped")),
        "{w:#?}"
    );
    let axes = &a.result.rotation_axes;
    assert_eq!(axes.through, "D (rocker pivot)");
    assert_eq!(axes.flapping_axis.as_deref(), Some("rx"));
    // D sits at (0, d, 0) (the actuator's frame, src/design/actuator/mod.rs).
    assert_eq!(axes.origin, [0.0, 0.03, 0.0]);
    let m1 = &a.result.modes[0];
    eprintln!(
        "mode 1: {:.3} Hz, effective inertia about the flapping axis {:.4e} kg·m² = {:.1} % of {:.4e}",
        m1.frequency_hz,
        m1.effective_inertia.rx,
        100.0 * m1.effective_inertia_fraction.rx,
        axes.total_inertia.rx
    );
    // Bessel: no mode carries more than the total, and the fractions are Γ²/J.
    for m in &a.result.modes {
        assert!(m.effective_inertia_fraction.rx <= 1.0 + 1e-12);
        assert!(
            rel(
                m.effective_inertia.rx,
                m.rotational_participation_factor.rx.powi(2)
            ) < 1e-12
        );
    }
    let s = m1.scaled.as_ref().expect("scaled");
    assert_eq!(s.reference, "wing tip (leading edge)");
    assert!(s.max_displacement_mm >= 1.0 - 1e-12);
    assert!(s.flapping_rotation_deg.is_some());
}

/// A 1 m × 1 m × 2 mm steel plate clamped along y = 0 in 8 × 8 elements, with a 20 mm × 5 mm
/// steel bar along its free edge y = 1 in `bar_elements` elements.
fn plate_with_edge_beam(bar_elements: usize) -> Builder {
    let mut b = Builder::new("edge-beam");
    b.rectangle("bar", 0.02, 0.005);
    let p0 = b.point([0.0, 0.0, 0.0]);
    let p1 = b.point([1.0, 0.0, 0.0]);
    let p2 = b.point([1.0, 1.0, 0.0]);
    let p3 = b.point([0.0, 1.0, 0.0]);
    b.shell([p0, p1, p2, p3], 2e-3, "steel", [8, 8]);
    b.beam(p2, p3, "bar", bar_elements, Some([0.0, 0.0, 1.0]));
    b.v["beams"][0]["part"] = json!("edge bar");
    b.support_line(p0, p1, &["ux", "uy", "uz", "rx", "ry", "rz"]);
    b
}

#[test]
fn a_beam_along_a_shell_edge_with_other_divisions_is_a_partial_connection() {
    let matched = run_dense(&plate_with_edge_beam(8), 4);
    assert!(
        matched
            .result
            .warnings
            .iter()
            .all(|w| !w.contains("lies along")),
        "{:#?}",
        matched.result.warnings
    );
    let partial = run_dense(&plate_with_edge_beam(10), 4);
    let w = warning_with(&partial.result.warnings, "lies along");
    // 11 bar nodes at 0.1 m spacing and 9 edge nodes at 0.125 m: they share x = 0, 0.5 and 1
    // (the multiples of 0.5 m, the least common multiple of the spacings), 3 nodes; 8 + 6 are
    // unmatched.
    assert!(w.contains("beams[0] (part \"edge bar\")"), "{w}");
    assert!(w.contains("shells[0]"), "{w}");
    assert!(
        w.contains("only 3 of its 11 nodes")
            && w.contains("the 9 nodes")
            && w.contains("14 unmatched"),
        "{w}"
    );
    // What the warning is for: the bar stiffens the free edge only where it is connected. The
    // plate's first mode bends it about the clamp uniformly along x and leaves the bar
    // straight; the second twists it and bends the bar. Printed, not asserted: the two models
    // differ in the bar's mesh as well as in its connection.
    for k in 0..2 {
        eprintln!(
            "mode {}: {:.4} Hz connected, {:.4} Hz partially connected",
            k + 1,
            matched.result.modes[k].frequency_hz,
            partial.result.modes[k].frequency_hz
        );
    }
}

#[test]
fn two_collinear_beam_lines_with_other_divisions_are_a_partial_connection() {
    let mut b = Builder::new("doubled-bar");
    b.rectangle("bar", 0.02, 0.01);
    let p0 = b.point([0.0, 0.0, 0.0]);
    let p1 = b.point([1.0, 0.0, 0.0]);
    let p2 = b.point([0.5, 0.0, 0.0]);
    b.beam(p0, p1, "bar", 4, Some([0.0, 0.0, 1.0]));
    // A second line over the outer half, in 3 elements: nodes at 0.5, 0.667, 0.833, 1 against
    // the first line's 0.5, 0.75, 1.
    b.beam(p2, p1, "bar", 3, Some([0.0, 0.0, 1.0]));
    b.support_point(p0, &["ux", "uy", "uz", "rx", "ry", "rz"]);
    let a = run_dense(&b, 2);
    let w = warning_with(&a.result.warnings, "lies along beams[1]");
    assert!(
        w.starts_with("beams[0] lies along beams[1] over 0.5 m"),
        "{w}"
    );
    assert!(
        w.contains("only 2 of its 3 nodes") && w.contains("the 4 nodes"),
        "{w}"
    );
}

#[test]
fn a_section_deeper_than_its_beam_and_a_plate_thicker_than_wide_are_warned() {
    let mut b = Builder::new("blocky");
    b.rectangle("block", 0.2, 0.2);
    let p0 = b.point([0.0, 0.0, 0.0]);
    let p1 = b.point([0.1, 0.0, 0.0]);
    b.beam(p0, p1, "block", 2, Some([0.0, 0.0, 1.0]));
    b.support_point(p0, &["ux", "uy", "uz", "rx", "ry", "rz"]);
    let a = run_dense(&b, 2);
    let w = warning_with(&a.result.warnings, "deeper than its beam");
    assert!(
        w.starts_with("beams[0] is 0.1 m long but its section sections.block"),
        "{w}"
    );

    let mut b = hinged_plate(2);
    b.v["shells"][0]["thickness"] = json!(0.05);
    let a = run_dense(&b, 2);
    let w = warning_with(&a.result.warnings, "than a fifth of its mean width");
    assert!(w.contains("shells[0].thickness = 0.05 m"), "{w}");
}

#[test]
fn an_overdamped_mode_names_the_mode_and_the_coefficients() {
    let mut b = hinged_plate(2);
    b.damping(json!({"rayleigh": {"alpha": 0.0, "beta": 1.0}}));
    let a = run_dense(&b, 3);
    // β = 1 s gives ζ = ω/2 ≥ 1 for every mode above 1/π Hz.
    let w = warning_with(&a.result.warnings, "overdamped");
    assert!(
        w.contains("damping.rayleigh (alpha = 0 1/s, beta = 1 s)"),
        "{w}"
    );
    assert!(w.contains("mode 1 at "), "{w}");
}

#[test]
fn warnings_on_an_actuator_name_its_parts_and_keys_not_expanded_indices() {
    // A 30 mm square rocker bar on the 20.5 mm rocker: deeper than long, and shear-dominated
    // (12EI/(kGAL²) = E a²/(kG L²) ≈ 2.6 · (30/20.5)² / 0.85 ≈ 6.6 > 1 over the line).
    let mut v = baseline();
    v["sections"]["rocker_bar"] = json!({"rectangle": {"width": 0.03, "height": 0.03}});
    let a = analyze_value(&v);
    let w = &a.result.warnings;
    let deep = warning_with(w, "deeper than its beam");
    assert!(
        deep.starts_with("the rocker (actuator.links.rocker)")
            && deep.contains("sections.rocker_bar"),
        "{deep}"
    );
    let shear = warning_with(w, "shear deformation dominates");
    assert!(
        shear.starts_with("the rocker (actuator.links.rocker)"),
        "{shear}"
    );
    assert!(
        w.iter()
            .all(|s| !s.contains("beams[") && !s.contains("shells[")),
        "{w:#?}"
    );
}
