//! The `*STEADY STATE DYNAMICS` steps of an exported deck (`flapmodal export --step
//! steady-state`): the design's `harmonic` section in CalculiX 2.20 keywords (CalculiX
//! CrunchiX User's Manual 2.20, §6.9.x "Steady state dynamics", keywords `*STEADY STATE
//! DYNAMICS` and `*MODAL DAMPING`).
//!
//! - a `*FREQUENCY, STORAGE=YES` step for the modes (ccx composes the steady-state response
//!   from the eigenmodes it stores), carrying the excitation's nodal loads with magnitude zero:
//!   ccx requires point loads on nodes of beams and shells (which it expands into bricks) to
//!   appear in the preceding frequency step, or it drops them;
//! - a `*STEADY STATE DYNAMICS` step from `from_hz` to `to_hz` with ccx's own frequency
//!   placement (20 points in each interval between the eigenfrequencies in range, bias 3,
//!   which clusters them at the eigenfrequencies; ccx's defaults) and `*MODAL DAMPING,
//!   RAYLEIGH` with the design's α and β (`,,α,β`: ccx's first two fields are unused), the
//!   modal ratios ζᵢ = α/2ωᵢ + βωᵢ/2 of flapmodal;
//! - the excitation: a force/moment → `*CLOAD` on the point's node (moments on beam and shell
//!   nodes only, which have rotations in ccx); a base acceleration a → the equivalent inertial
//!   load −M a of the relative formulation, written as gravity `g = −a` (`*DLOAD`, `GRAV` on
//!   every element set, and `*CLOAD` `−m a` on point masses), so ccx's displacements are, like
//!   flapmodal's, relative to the moving base. A base rotation is refused (its load
//!   `−M (n × (x − p))θ̈` varies over the model and has no ccx card);
//! - `*NODE PRINT` of U on the response nodes (set `FRF_RESPONSES`): the `.dat` gets the real
//!   and then the imaginary part of each at every frequency.
//!
//! Non-proportional damping (dashpots, joint dampers, loss factors) is not written; a comment
//! says so.

use std::fmt::Write as _;

use super::loads::{static_step, Deck};
use crate::design::harmonic::ExcitationKind;
use crate::design::loads::{Loads, PointLoad};
use crate::design::Design;
use crate::error::Error;
use crate::mesh::Mesh;

/// Points ccx places in each interval between eigenfrequencies (its default).
pub const POINTS_PER_INTERVAL: usize = 20;

/// ccx's bias of the points towards the eigenfrequencies (its default).
pub const BIAS: f64 = 3.0;

/// Appends the response node set, the frequency step and the steady-state step.
pub(super) fn steady_state_steps(
    w: &mut String,
    design: &Design,
    mesh: &Mesh,
    deck: &Deck<'_>,
    modes: usize,
    file: &str,
) -> Result<(), Error> {
    let harmonic = design.harmonic.as_ref().ok_or_else(|| {
        Error::invalid(
            file,
            "harmonic",
            "a *STEADY STATE DYNAMICS step needs a `harmonic` section (range, excitation, responses)",
        )
    })?;
    let kind = harmonic.excitation.kind().ok_or_else(|| {
        Error::invalid(
            file,
            "harmonic.excitation",
            "give exactly one kind of excitation",
        )
    })?;
    let loads = match kind {
        ExcitationKind::PointLoad {
            point,
            force,
            moment,
        } => Loads {
            point_loads: vec![PointLoad {
                point,
                force: Some(force),
                moment: Some(moment),
            }],
            ..Loads::default()
        },
        ExcitationKind::BaseAcceleration(a) => Loads {
            gravity: Some([-a[0], -a[1], -a[2]]),
            ..Loads::default()
        },
        ExcitationKind::BaseRotation { .. } => {
            return Err(Error::invalid(
                file,
                "harmonic.excitation.base_rotation",
                "cannot be exported: ccx has no card for the base rotation's load −M (n × (x − p)) θ̈; use a force or base_acceleration excitation for the CalculiX deck",
            ))
        }
    };
    let mut loaded = design.clone();
    loaded.loads = Some(loads);
    let mut body = String::new();
    static_step(&mut body, &loaded, mesh, deck, file)?;
    // The *CLOAD lines of the load, for the zero-magnitude copy in the frequency step.
    let mut zero_cloads = String::new();
    let mut in_cload = false;
    for line in body.lines() {
        if line.starts_with('*') {
            in_cload = line == "*CLOAD";
            continue;
        }
        if in_cload {
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            if fields.len() == 3 {
                let _ = writeln!(zero_cloads, "{}, {}, 0.0", fields[0], fields[1]);
            }
        }
    }

    let mut nodes: Vec<usize> = Vec::new();
    for (i, r) in harmonic.responses.iter().enumerate() {
        let node = super::point_node(
            mesh,
            r.point,
            file,
            &format!("harmonic.responses[{i}].point"),
        )?;
        if !nodes.contains(&node) {
            nodes.push(node);
        }
    }
    nodes.sort_unstable();
    let _ = writeln!(w, "** response nodes of harmonic.responses");
    let _ = writeln!(w, "*NSET, NSET=FRF_RESPONSES");
    super::write_id_lines(w, &nodes.iter().map(|n| n + 1).collect::<Vec<_>>());
    if !crate::design::damping::non_proportional_sources(design).is_empty() {
        let _ = writeln!(
            w,
            "** not exported: the design's non-proportional damping ({}); only Rayleigh damping is written",
            crate::design::damping::non_proportional_sources(design).join(", ")
        );
    }
    let _ = writeln!(w, "*STEP");
    let _ = writeln!(w, "*FREQUENCY, STORAGE=YES");
    let _ = writeln!(w, "{modes}");
    if !zero_cloads.is_empty() {
        let _ = writeln!(
            w,
            "** the excitation's nodal loads with magnitude zero (ccx needs them here for beam and shell nodes)"
        );
        let _ = writeln!(w, "*CLOAD");
        w.push_str(&zero_cloads);
    }
    let _ = writeln!(w, "*END STEP");

    let mut header = format!(
        "*STEP\n*STEADY STATE DYNAMICS\n{}, {}, {POINTS_PER_INTERVAL}, {}\n",
        super::num(harmonic.from_hz),
        super::num(harmonic.to_hz),
        super::num(BIAS)
    );
    match crate::modal::rayleigh_coefficients(design.damping.as_ref()) {
        Some(r) => {
            let _ = write!(
                header,
                "*MODAL DAMPING, RAYLEIGH\n,,{}, {}\n",
                super::num(r.alpha),
                super::num(r.beta)
            );
        }
        None => header.push_str("** undamped: no *MODAL DAMPING\n"),
    }
    let body = body
        .replacen("*STEP\n*STATIC\n", &header, 1)
        .replace(
            "*NODE PRINT, NSET=NALL\nU\n",
            "*NODE PRINT, NSET=FRF_RESPONSES\nU\n",
        )
        .replace("*NODE PRINT, NSET=NALL, TOTALS=ONLY\nRF\n", "")
        .replace("*EL FILE\nS\n", "");
    w.push_str(&body);
    Ok(())
}
