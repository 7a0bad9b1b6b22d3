//! The expansion of an actuator section into the points, beams, shells, joints, springs and
//! supports of an ordinary design (the geometry of the [module docs](super)).

use nalgebra::Vector3;

use super::payloads::{place_payloads, split_elements};
use super::segment::{
    rocker_offset, segment_damping, segment_warnings, SegmentGeometry, SegmentModel,
};
use super::{part, ActuatorPoints, DriveKeyword, DriveStiffness, ExpandedActuator, LinkSpec};
use crate::design::{
    BeamLine, Design, Dof, Joint, NodeSelector, PointMass, ShellPatch, Spring, Support,
};
use crate::error::Error;
use crate::mechanism::{Circuit, MechanismError, MechanismOptions, MechanismReport, PrbmSegment};

fn mech_err(file: &str, path: &str, source: MechanismError) -> Error {
    Error::Mechanism {
        file: file.to_string(),
        path: path.to_string(),
        source,
    }
}

impl Design {
    /// A design with an `actuator` section expanded into points, beams, shells, joints,
    /// springs and supports (the original must have none of its own).
    pub fn expand_actuator(&self, file: &str) -> Result<Option<ExpandedActuator>, Error> {
        let Some(act) = &self.actuator else {
            return Ok(None);
        };
        // Imported mesh files are not generated: they stay, in global axes.
        let has_features = !(self.points.is_empty()
            && self
                .beams
                .iter()
                .all(|b| b.points[0] == crate::design::mesh_files::IMPORTED)
            && self
                .shells
                .iter()
                .all(|s| s.points[0] == crate::design::mesh_files::IMPORTED)
            && self.point_masses.is_empty()
            && self.springs.is_empty()
            && self.rigid_links.is_empty()
            && self.joints.is_empty()
            && self.supports.is_empty()
            && self.compliant_joints.is_empty());
        if has_features {
            return Err(Error::invalid(
                file,
                "actuator",
                "a design with an `actuator` section is generated from it: remove points, beams, shells, point_masses, springs, rigid_links, joints, supports and compliant_joints",
            ));
        }
        let c = |path: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::invalid(
                    file,
                    format!("actuator.{path}"),
                    format!("must be a positive finite number, found {v}"),
                ))
            }
        };
        c("crank", act.crank)?;
        c("coupler", act.coupler)?;
        c("rocker", act.rocker)?;
        c("ground", act.ground)?;
        c("flapping_frequency_hz", act.flapping_frequency_hz)?;
        if act.flapping_frequency_hz > crate::design::MAX_FLAPPING_FREQUENCY_HZ {
            return Err(Error::invalid(
                file,
                "actuator.flapping_frequency_hz",
                format!(
                    "must be at most {:e} Hz, found {}",
                    crate::design::MAX_FLAPPING_FREQUENCY_HZ,
                    act.flapping_frequency_hz
                ),
            ));
        }
        if let Some(cd) = act.drive.damping {
            c("drive.damping", cd)?;
        }
        if let Some(seg) = &act.compliant_segment {
            if let Some(eta) = seg.loss_factor {
                crate::design::damping::check_loss_factor(
                    file,
                    "actuator.compliant_segment.loss_factor",
                    eta,
                )?;
            }
            c("compliant_segment.length", seg.length)?;
            c("compliant_segment.gamma", seg.gamma)?;
            c(
                "compliant_segment.stiffness_coefficient",
                seg.stiffness_coefficient,
            )?;
            if seg.gamma > 1.0 {
                return Err(Error::invalid(
                    file,
                    "actuator.compliant_segment.gamma",
                    format!(
                        "the characteristic radius factor must lie in (0, 1], found {}",
                        seg.gamma
                    ),
                ));
            }
        }
        if act.compliant_segment.is_none() && act.unstressed_rocker_angle_deg.is_some() {
            return Err(Error::invalid(
                file,
                "actuator.unstressed_rocker_angle_deg",
                "is the compliant segment's unstressed angle, and this actuator has none (`actuator.compliant_segment` is absent: a plain pin at D): remove it or add the segment",
            ));
        }
        if let Some(wing) = &act.wing {
            c("wing.semi_span", wing.semi_span)?;
            c("wing.root_chord", wing.root_chord)?;
            c("wing.tip_chord", wing.tip_chord)?;
            c("wing.thickness", wing.thickness)?;
        }
        if !act.crank_angle_deg.is_finite() {
            return Err(Error::invalid(
                file,
                "actuator.crank_angle_deg",
                "must be finite",
            ));
        }
        for (path, v) in [
            ("drive.gear_mass", act.drive.gear_mass),
            ("drive.gear_inertia", act.drive.gear_inertia),
            ("drive.motor_rotor_inertia", act.drive.motor_rotor_inertia),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid(
                    file,
                    format!("actuator.{path}"),
                    format!("must be a non-negative finite number, found {v}"),
                ));
            }
        }
        c("drive.gear_ratio", act.drive.gear_ratio)?;
        if let Some(d) = act.drive.direction {
            if d != 1 && d != -1 {
                return Err(Error::invalid(
                    file,
                    "actuator.drive.direction",
                    format!("must be 1 or -1 (the crank's sense of rotation about +x), found {d}"),
                ));
            }
        }
        if let Some(a) = &act.aerodynamics {
            if act.wing.is_none() {
                return Err(Error::invalid(
                    file,
                    "actuator.aerodynamics",
                    "the aerodynamic load acts on the wing, and this actuator has none (`actuator.wing` is absent): remove `aerodynamics` or add a wing",
                ));
            }
            for (path, v) in [
                ("aerodynamics.air_density", a.air_density),
                (
                    "aerodynamics.normal_force_coefficient",
                    a.normal_force_coefficient,
                ),
                ("aerodynamics.forward_speed", a.forward_speed),
            ] {
                if !(v.is_finite() && v >= 0.0) {
                    return Err(Error::invalid(
                        file,
                        format!("actuator.{path}"),
                        format!("must be a non-negative finite number, found {v}"),
                    ));
                }
            }
            if a.air_density > 1e4 || a.normal_force_coefficient > 100.0 || a.forward_speed > 1e3 {
                return Err(Error::invalid(
                    file,
                    "actuator.aerodynamics",
                    "air density above 1e4 kg/m³, coefficient above 100 or forward speed above 1e3 m/s is not an aerodynamic load this model covers",
                ));
            }
        }
        if let DriveStiffness::Torsional(k) = act.drive.stiffness {
            c("drive.stiffness", k)?;
        }
        let section = |path: &str, name: &str| {
            self.sections.get(name).ok_or_else(|| {
                Error::invalid(
                    file,
                    format!("actuator.{path}"),
                    format!("no section named {name:?}"),
                )
            })
        };
        let material = |path: &str, name: &str| {
            self.materials.get(name).ok_or_else(|| {
                Error::invalid(
                    file,
                    format!("actuator.{path}"),
                    format!("no material named {name:?}"),
                )
            })
        };
        for (path, l) in [
            ("links.crank", &act.links.crank),
            ("links.coupler", &act.links.coupler),
            ("links.rocker", &act.links.rocker),
        ] {
            section(&format!("{path}.section"), &l.section)?;
            material(&format!("{path}.material"), &l.material)?;
        }
        let seg = act.compliant_segment.as_ref();
        let seg_model = act.segment_model();
        // The segment's closed-form model (absent without a segment).
        let mut segment = None;
        let mut warnings = Vec::new();
        if let Some(seg) = seg {
            let seg_material = material("compliant_segment.material", &seg.material)?;
            let seg_section = section("compliant_segment.section", &seg.section)?
                .properties(seg_material.poisson_ratio)
                .map_err(|source| Error::Element {
                    file: file.to_string(),
                    path: format!("sections.{}", seg.section),
                    source,
                })?;
            let mut prbm = PrbmSegment::from_material(
                seg.length,
                seg_material,
                seg_section.iz,
                seg_section.extreme_fibre_y,
            )
            .map_err(|e| mech_err(file, "actuator.compliant_segment", e))?;
            prbm.gamma = seg.gamma;
            prbm.stiffness_coefficient = seg.stiffness_coefficient;
            segment = Some(prbm);
            warnings = segment_warnings(
                act,
                seg,
                &SegmentGeometry::of(act.rocker, seg),
                2.0 * seg_section.extreme_fibre_y,
            );
        }
        if let Some(wing) = &act.wing {
            material("wing.material", &wing.material)?;
            material("wing.spar_material", &wing.spar_material)?;
            section("wing.spar_section", &wing.spar_section)?;
        }

        // Mechanism: closed forms first, so a linkage that cannot work is reported as such.
        let linkage = act.linkage().map_err(|e| mech_err(file, "actuator", e))?;
        let options = MechanismOptions {
            flapping_frequency_hz: act.flapping_frequency_hz,
            unstressed_rocker_angle_rad: act.unstressed_rocker_angle_deg.map(f64::to_radians),
            ..MechanismOptions::default()
        };
        let mechanism = MechanismReport::build_with(&linkage, segment.as_ref(), &options)
            .map_err(|e| mech_err(file, "actuator", e))?;
        let theta2 = act.crank_angle_deg.to_radians();
        let pos = linkage
            .position(theta2, Circuit::Open)
            .map_err(|e| mech_err(file, "actuator.crank_angle_deg", e))?;

        // Points in the mechanism plane (global y–z).
        let plane = |x: f64, y: f64| [0.0, x, y];
        let a = plane(0.0, 0.0);
        let b = plane(act.crank * theta2.cos(), act.crank * theta2.sin());
        let d = plane(act.ground, 0.0);
        let (c4, s4) = (pos.rocker_angle.cos(), pos.rocker_angle.sin());
        let cpt = plane(act.ground + act.rocker * c4, act.rocker * s4);
        let toward_c = Vector3::new(0.0, c4, s4);
        let outward = -toward_c;
        let dv = Vector3::from(d);
        let x_aft = Vector3::new(-1.0, 0.0, 0.0);

        let mut points: Vec<[f64; 3]> = Vec::new();
        let mut add = |p: [f64; 3]| {
            points.push(p);
            points.len() - 1
        };
        let ground_a = add(a);
        let crank_a = add(a);
        let crank_b = add(b);
        let coupler_b = add(b);
        let coupler_c = add(cpt);
        let rocker_c = add(cpt);
        let rocker_d = add(d);
        // The wing's corners: spar tip (leading edge), tip and root trailing edges.
        let wing_corners = act.wing.as_ref().map(|wing| {
            let tip_le = dv + outward * wing.semi_span;
            let tip_te = tip_le + x_aft * wing.tip_chord;
            let root_te = dv + x_aft * wing.root_chord;
            [add(tip_le.into()), add(tip_te.into()), add(root_te.into())]
        });

        let hinge = [1.0, 0.0, 0.0];
        let link = |points: [usize; 2], spec: &LinkSpec, part: &str| BeamLine {
            points,
            section: spec.section.clone(),
            material: spec.material.clone(),
            elements: spec.elements,
            orientation: Some(hinge),
            part: Some(part.to_string()),
        };
        let mut beams = vec![
            link([crank_a, crank_b], &act.links.crank, part::CRANK),
            link([coupler_b, coupler_c], &act.links.coupler, part::COUPLER),
        ];
        let mut joints = vec![
            Joint::Revolute {
                points: [coupler_b, crank_b],
                axis: hinge,
                damping: None,
            },
            Joint::Revolute {
                points: [coupler_c, rocker_c],
                axis: hinge,
                damping: None,
            },
        ];
        let mut springs = Vec::new();
        let mut rigid_links = Vec::new();
        let mut supports = Vec::new();
        let ground_support = |p: usize| Support {
            at: NodeSelector::Point(p),
            fixed: Dof::ALL.to_vec(),
        };
        match act.drive.stiffness {
            DriveStiffness::DefaultLocked | DriveStiffness::Keyword(DriveKeyword::Locked) => {
                if act.drive.damping.is_some() {
                    return Err(Error::invalid(
                        file,
                        "actuator.drive.damping",
                        "a locked drive does not turn, so a damper at the crank does nothing: give the drive a torsional stiffness or \"free\"",
                    ));
                }
                supports.push(Support {
                    at: NodeSelector::Point(crank_a),
                    fixed: Dof::ALL.to_vec(),
                });
            }
            DriveStiffness::Keyword(DriveKeyword::Free) => {
                supports.push(ground_support(ground_a));
                joints.push(Joint::Revolute {
                    points: [ground_a, crank_a],
                    axis: hinge,
                    damping: act.drive.damping,
                });
            }
            DriveStiffness::Torsional(k) => {
                supports.push(ground_support(ground_a));
                joints.push(Joint::Revolute {
                    points: [ground_a, crank_a],
                    axis: hinge,
                    damping: act.drive.damping,
                });
                springs.push(Spring {
                    points: vec![ground_a, crank_a],
                    stiffness: k,
                    translation_axis: None,
                    rotation_axis: Some(hinge),
                    part: Some(part::DRIVE.to_string()),
                });
            }
        }

        let rocker_spec = &act.links.rocker;
        // Every model turns the rocker about its pivot at D on the fuselage; the models differ
        // in what else holds it there.
        let ground_d = add(d);
        joints.push(Joint::Revolute {
            points: [ground_d, rocker_d],
            axis: hinge,
            damping: None,
        });
        supports.push(ground_support(ground_d));
        match seg_model {
            SegmentModel::Pin => {
                beams.push(link([rocker_c, rocker_d], rocker_spec, part::ROCKER));
            }
            SegmentModel::Prbm => {
                beams.push(link([rocker_c, rocker_d], rocker_spec, part::ROCKER));
                springs.push(Spring {
                    points: vec![ground_d, rocker_d],
                    stiffness: mechanism.prbm_stiffness,
                    translation_axis: None,
                    rotation_axis: Some(hinge),
                    part: Some(part::COMPLIANT_SEGMENT.to_string()),
                });
            }
            SegmentModel::Beam => {
                let seg = seg.expect("the beam model belongs to a compliant segment");
                // The rocker turns about its pivot at D as in the PRBM; the flexible segment is
                // a real beam beside it (offset along x by the rocker's section height, so the
                // two share no node): clamped to the fuselage (1 − γ)L behind D, its free end
                // pinned to the rocker at the junction γL from D (at C itself when γL = c) —
                // Howell's fixed–pinned segment, loaded at its free end by a force only.
                let offset =
                    Vector3::new(rocker_offset(self, &rocker_spec.section, file)?, 0.0, 0.0);
                let geometry = SegmentGeometry::of(act.rocker, seg);
                let junction = if geometry.junction_at_c {
                    Vector3::from(cpt)
                } else {
                    dv + toward_c * geometry.pseudo_rigid_link
                };
                let rocker_junction = if geometry.junction_at_c {
                    beams.push(link([rocker_c, rocker_d], rocker_spec, part::ROCKER));
                    rocker_c
                } else {
                    let p = add(junction.into());
                    let [near_c, near_d] = split_elements(
                        rocker_spec.elements,
                        (act.rocker - geometry.pseudo_rigid_link) / act.rocker,
                    );
                    beams.push(BeamLine {
                        elements: near_c,
                        ..link([rocker_c, p], rocker_spec, part::ROCKER)
                    });
                    beams.push(BeamLine {
                        elements: near_d,
                        ..link([p, rocker_d], rocker_spec, part::ROCKER)
                    });
                    p
                };
                // The rocker's eye for the segment's pin, rigid with the rocker.
                let eye = add((junction + offset).into());
                rigid_links.push(crate::design::RigidLink {
                    points: [rocker_junction, eye],
                });
                let flex_tip = add((junction + offset).into());
                joints.push(Joint::Revolute {
                    points: [eye, flex_tip],
                    axis: hinge,
                    damping: None,
                });
                let flex_clamp = add((dv - toward_c * geometry.pivot_offset + offset).into());
                beams.push(BeamLine {
                    points: [flex_clamp, flex_tip],
                    section: seg.section.clone(),
                    material: seg.material.clone(),
                    elements: seg.elements,
                    orientation: Some(hinge),
                    part: Some(part::COMPLIANT_SEGMENT.to_string()),
                });
                supports.push(ground_support(flex_clamp));
            }
        }

        let mut shells = Vec::new();
        let mut mesh_files = self.mesh_files.clone();
        if let (Some(wing), Some([wing_tip, wing_tip_te, wing_root_te])) = (&act.wing, wing_corners)
        {
            let [span_divs, chord_divs] = wing.elements;
            // A meshed wing brings its own membrane, spar and battens (placed below).
            let beams_before_wing = beams.len();
            beams.push(BeamLine {
                points: [rocker_d, wing_tip],
                section: wing.spar_section.clone(),
                material: wing.spar_material.clone(),
                elements: span_divs,
                orientation: Some(hinge),
                part: Some(part::WING_SPAR.to_string()),
            });
            if let Some(bat) = &wing.battens {
                section("wing.battens.section", &bat.section)?;
                material("wing.battens.material", &bat.material)?;
                if span_divs == 0 {
                    // Without this, 0 % count == 0 passed and step_by(0) panicked (fuzz finding).
                    return Err(Error::invalid(
                        file,
                        "actuator.wing.elements",
                        "the spanwise divisions must be at least 1, found 0",
                    ));
                }
                if bat.count == 0 || span_divs % bat.count != 0 {
                    return Err(Error::invalid(
                        file,
                        "actuator.wing.battens.count",
                        format!(
                            "must be at least 1 and divide the spanwise divisions ({span_divs}), found {}",
                            bat.count
                        ),
                    ));
                }
                let step = span_divs / bat.count;
                for station in (0..=span_divs).step_by(step) {
                    let t = station as f64 / span_divs as f64;
                    let (le, te) = if station == 0 {
                        (rocker_d, wing_root_te)
                    } else if station == span_divs {
                        (wing_tip, wing_tip_te)
                    } else {
                        let le = dv + outward * (wing.semi_span * t);
                        let chord = wing.root_chord + (wing.tip_chord - wing.root_chord) * t;
                        let te = le + x_aft * chord;
                        (add(le.into()), add(te.into()))
                    };
                    beams.push(BeamLine {
                        points: [le, te],
                        section: bat.section.clone(),
                        material: bat.material.clone(),
                        elements: chord_divs,
                        // Height out of the wing plane.
                        orientation: Some(outward.cross(&x_aft).into()),
                        part: Some(part::BATTENS.to_string()),
                    });
                }
            }
            shells.push(ShellPatch {
                points: [rocker_d, wing_tip, wing_tip_te, wing_root_te],
                thickness: wing.thickness,
                material: wing.material.clone(),
                elements: [span_divs, chord_divs],
                triangles: false,
                diagonals: None,
                part: Some(part::WING_MEMBRANE.to_string()),
            });
            if let Some(wing_mesh) = &wing.mesh {
                beams.truncate(beams_before_wing);
                shells.clear();
                mesh_files.push(crate::design::mesh_files::place_in_wing_frame(
                    wing_mesh, rocker_d, dv, outward, x_aft, file,
                )?);
            }
        }

        // After the wing (its beams may be truncated by index above).
        let point_masses_payload = place_payloads(
            act,
            [(a, b), (b, cpt), (d, cpt)],
            &mut points,
            &mut beams,
            file,
        )?;

        let reflected = act.drive.motor_rotor_inertia * act.drive.gear_ratio.powi(2);
        let crank_inertia = act.drive.gear_inertia + reflected;
        let mut point_masses = point_masses_payload;
        if act.drive.gear_mass > 0.0 || crank_inertia > 0.0 {
            point_masses.push(PointMass {
                point: crank_a,
                mass: act.drive.gear_mass,
                // A disc about x: Iyy = Izz = Ixx / 2.
                inertia: Some([crank_inertia, 0.5 * crank_inertia, 0.5 * crank_inertia]),
                part: Some(part::DRIVE.to_string()),
            });
        }

        // Orientation: the shell patch corners must be counter-clockwise about their normal;
        // the patch is convex by construction, so either order is valid for the element.
        let mut design = Design {
            name: self.name.clone(),
            units: self.units.clone(),
            materials: self.materials.clone(),
            sections: self.sections.clone(),
            points,
            beams,
            shells,
            point_masses,
            springs,
            rigid_links,
            joints,
            supports,
            damping: match seg {
                Some(seg) => segment_damping(self.damping.as_ref(), seg),
                None => self.damping.clone(),
            },
            dampers: Vec::new(),
            modes: self.modes,
            compliant_joints: match seg_model {
                SegmentModel::Pin => Vec::new(),
                SegmentModel::Prbm | SegmentModel::Beam => vec![part::COMPLIANT_SEGMENT.into()],
            },
            actuator: None,
            prestress: self.prestress.clone(),
            // Gravity is a direction only, so it applies to the generated structure as given
            // (the actuator's frame is the design's global frame); validation refuses point,
            // line and pressure loads on an actuator, whose points are generated.
            loads: self.loads.clone(),
            harmonic: None,
            mesh_files,
        };
        design.attach_imported();
        design.validate(file)?;
        Ok(Some(ExpandedActuator {
            design,
            mechanism,
            linkage,
            points: ActuatorPoints {
                ground_a,
                crank_a,
                crank_b,
                coupler_b,
                coupler_c,
                rocker_c,
                rocker_d,
                wing_tip: wing_corners.map(|[tip, _, _]| tip),
            },
            warnings,
        }))
    }
}
