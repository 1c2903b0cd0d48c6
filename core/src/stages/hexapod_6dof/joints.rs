//! The hexapod's `joint_states`: every movable joint of urdf/hexapod_6dof.urdf from the
//! platform's displacement Δ = (dx, dy, dz [m], α, β, γ [rad]) relative to rest (the pose
//! with every leg at zero elongation, where the platform frame is the base frame).
//!
//! The URDF builds each leg as a base weld (revolutes `_rx`, `_ry`, `_rz` about the leg frame's
//! x, y, z), a prismatic `_actuator` along the leg (z) and, for the leg that carries the
//! platform in the tree (leg 1), a top weld `_rx`, `_ry`, `_rz`; the other legs meet the
//! platform at spherical loop joints. The welds are stiff in translation, so each leg is the
//! rigid line from its base weld M_i to its top weld N_i on the displaced platform:
//!
//! - `_actuator`: |N_i' − M_i| − l_i, the change of the distance between the welds [m]. To first
//!   order this is R_d·Δ (Eq. 6). It is the leg's length, not the free elongation δ of
//!   the hydraulic cylinder: the difference is the pipe's elastic strain and, in the simulator,
//!   its real leg ends against the URDF's nominal ones (neither is a URDF joint).
//! - base `_rx`, `_ry`: the angles that turn the leg frame's z onto M_i → N_i'.
//! - base `_rz`: the twist about the leg. Nothing but the two welds' equal torsional stiffness
//!   resists it, so each takes half of the platform's rotation about the leg axis.
//! - top `_rx`, `_ry`, `_rz` (leg 1): the rest of the platform's rotation after the leg's,
//!   Rb⁻¹·R0⁻¹·R(ω)·R0, as x-y-z angles.
//!
//! The rotation of Δ is taken as the rotation vector ω = (α, β, γ) (to first order the
//! paper's small rotations about X, Y, Z).

use nalgebra::{Rotation3, Vector3, Vector6};

use super::geometry::{joint_location, link_frame, LEGS};
use super::HexapodError;
use crate::urdf::StageUrdf;

/// One leg as the URDF places it at rest.
#[derive(Debug, Clone, PartialEq)]
struct Leg {
    /// Base weld M [m].
    base: Vector3<f64>,
    /// Top weld N [m].
    top: Vector3<f64>,
    /// The leg frame at the base weld (z along M → N) [-].
    frame: Rotation3<f64>,
    /// Rest length |N − M| [m].
    length: f64,
    /// Whether the top weld is a tree joint (the leg carrying the platform).
    tree_top: bool,
}

/// The hexapod's joints: leg frames from the URDF and the `joint_states` names.
#[derive(Debug, Clone, PartialEq)]
pub struct HexapodJoints {
    legs: Vec<Leg>,
    names: Vec<String>,
}

/// x-y-z angles (a, b, c) of R = Rx(a)·Ry(b)·Rz(c) [rad].
fn xyz_angles(r: &Rotation3<f64>) -> [f64; 3] {
    let m = r.matrix();
    [
        (-m[(1, 2)]).atan2(m[(2, 2)]),
        m[(0, 2)].clamp(-1.0, 1.0).asin(),
        (-m[(0, 1)]).atan2(m[(0, 0)]),
    ]
}

fn xyz_rotation(a: [f64; 3]) -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Vector3::x_axis(), a[0])
        * Rotation3::from_axis_angle(&Vector3::y_axis(), a[1])
        * Rotation3::from_axis_angle(&Vector3::z_axis(), a[2])
}

impl HexapodJoints {
    /// The legs of `urdf` (joint names `leg<n>_base_weld_rx|ry|rz`, `leg<n>_actuator`, and
    /// `leg<n>_top_weld_rx|ry|rz` or the loop joint `leg<n>_top_weld`); errors name the joint.
    pub fn from_urdf(urdf: &StageUrdf) -> Result<Self, HexapodError> {
        let bad = |element: String, message: &str| HexapodError::Model {
            source_name: urdf.source_name.clone(),
            element,
            message: message.into(),
        };
        let mut legs = Vec::with_capacity(LEGS);
        let mut names = Vec::new();
        for n in 1..=LEGS {
            let mut chain: Vec<(String, [f64; 3])> = ["rx", "ry", "rz"]
                .iter()
                .zip([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
                .map(|(s, a)| (format!("leg{n}_base_weld_{s}"), a))
                .collect();
            chain.push((format!("leg{n}_actuator"), [0.0, 0.0, 1.0]));
            let tree_top = urdf.joint(&format!("leg{n}_top_weld_rx")).is_ok();
            if tree_top {
                for (s, a) in ["rx", "ry", "rz"].iter().zip([
                    [1.0, 0.0, 0.0],
                    [0.0, 1.0, 0.0],
                    [0.0, 0.0, 1.0],
                ]) {
                    chain.push((format!("leg{n}_top_weld_{s}"), a));
                }
            }
            // The maths below assumes this chain: the axes as named, no turn between joints.
            for (k, (name, axis)) in chain.iter().enumerate() {
                let j = urdf.joint(name)?;
                if j.loop_closure || j.axis != *axis || (k > 0 && j.origin.rpy != [0.0; 3]) {
                    return Err(bad(
                        format!("joint \"{name}\""),
                        &format!("must be a tree joint about {axis:?}, its origin unrotated"),
                    ));
                }
            }
            let base = joint_location(urdf, &chain[0].0)?;
            let top_name = if tree_top {
                format!("leg{n}_top_weld_rx")
            } else {
                format!("leg{n}_top_weld")
            };
            let top = joint_location(urdf, &top_name)?;
            let frame = link_frame(urdf, &format!("leg{n}_base_weld_x"))?.rotation;
            let frame = frame.to_rotation_matrix();
            let length = (top - base).norm();
            if length < 1e-6 || (frame * Vector3::z()).dot(&(top - base)) < 0.999999 * length {
                return Err(bad(
                    format!("leg {n}"),
                    "the leg frame's z must point from the base weld to the top weld",
                ));
            }
            names.extend(chain.into_iter().map(|(name, _)| name));
            legs.push(Leg {
                base,
                top,
                frame,
                length,
                tree_top,
            });
        }
        let mut want = urdf.movable_joint_names();
        let mut got = names.clone();
        want.sort();
        got.sort();
        if want != got {
            return Err(bad(
                "robot".into(),
                &format!("movable joints {want:?} are not the legs' {got:?}"),
            ));
        }
        Ok(HexapodJoints { legs, names })
    }

    /// The joint names, per leg: base weld rx, ry, rz, actuator (and top weld rx, ry, rz for the
    /// tree leg), legs 1…6 — the URDF's movable joints.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Positions [rad, m] in the order of [`HexapodJoints::names`] for the platform's
    /// displacement `pose` = (dx, dy, dz [m], α, β, γ [rad]) from rest.
    pub fn positions(&self, pose: &Vector6<f64>) -> Vec<f64> {
        let v = Vector3::new(pose[0], pose[1], pose[2]);
        let omega = Vector3::new(pose[3], pose[4], pose[5]);
        let rot = Rotation3::new(omega);
        let mut out = Vec::with_capacity(self.names.len());
        for leg in &self.legs {
            let r0 = leg.frame;
            let w = r0.inverse() * (v + rot * leg.top - leg.base);
            let len = w.norm();
            let u = w / len;
            let twist = (r0.inverse() * omega).z / 2.0;
            let base = [(-u.y).atan2(u.z), u.x.clamp(-1.0, 1.0).asin(), twist];
            out.extend(base);
            out.push(len - leg.length);
            if leg.tree_top {
                let rb = xyz_rotation(base);
                out.extend(xyz_angles(&(rb.inverse() * r0.inverse() * rot * r0)));
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use std::collections::HashMap;

    use nalgebra::{Isometry3, Translation3, UnitQuaternion};

    use super::*;
    use crate::stages::hexapod_6dof::plucker::{displacement_from_elongations, jacobian_rd};
    use crate::stages::hexapod_6dof::stage::{PARAMS, URDF};
    use crate::stages::hexapod_6dof::HexapodSetup;
    use crate::urdf_fk::{link_poses, loop_ends};

    fn joints() -> HexapodJoints {
        HexapodJoints::from_urdf(&StageUrdf::parse(URDF.text, URDF.path).unwrap()).unwrap()
    }

    fn urdf_movable() -> Vec<String> {
        let doc = roxmltree::Document::parse(URDF.text).unwrap();
        doc.descendants()
            .filter(|n| n.has_tag_name("joint") && n.attribute("type") != Some("fixed"))
            .map(|n| n.attribute("name").unwrap().to_string())
            .collect()
    }

    #[test]
    fn names_are_the_urdf_movable_joints_and_rest_is_the_zero_configuration() {
        let j = joints();
        assert_eq!(j.names(), urdf_movable());
        assert_eq!(j.names().len(), 27);
        let p = j.positions(&Vector6::zeros());
        // Zero up to the rounding of the file's coordinates (12 digits).
        assert!(p.iter().all(|v| v.abs() < 1e-12), "{p:?}");
    }

    /// With the published positions the URDF's tree (through leg 1) puts the platform at Δ,
    /// legs 2–6 meet it at their loop joints, and the leg lengths agree with R_d·Δ (Eq. 6) to
    /// second order.
    #[test]
    fn the_urdf_chains_close_at_the_published_positions() {
        let j = joints();
        let s = HexapodSetup::load(URDF.text, URDF.path, PARAMS.text, PARAMS.path).unwrap();
        let rd = jacobian_rd(&s.model.geometry);
        // Every leg 20 µm out (about the operating elongation), by the nominal map (Eq. 7).
        let up = displacement_from_elongations(&rd, &Vector6::repeat(20e-6)).unwrap();
        let poses = [
            up,
            Vector6::new(20e-6, 0.0, 0.0, 0.0, 0.0, 0.0),
            Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 2e-4),
            Vector6::new(-12e-6, 7e-6, 25e-6, 1.5e-4, -8e-5, 1.2e-4),
        ];
        for pose in poses {
            let p = j.positions(&pose);
            let q: HashMap<String, f64> = j.names().iter().cloned().zip(p.clone()).collect();
            let rot = Rotation3::new(Vector3::new(pose[3], pose[4], pose[5]));
            let want = Isometry3::from_parts(
                Translation3::new(pose[0], pose[1], pose[2]),
                UnitQuaternion::from_rotation_matrix(&rot),
            );
            let rest = link_poses(URDF.text, "base", &HashMap::new())["platform"];
            let got = link_poses(URDF.text, "base", &q)["platform"];
            let moved = got * rest.inverse();
            assert!(
                (moved.translation.vector - want.translation.vector).norm() < 1e-12,
                "{pose:?}: {moved:?}"
            );
            assert!(moved.rotation.angle_to(&want.rotation) < 1e-12, "{pose:?}");
            for (name, a, b) in loop_ends(URDF.text, "base", &q) {
                assert!(
                    (a - b).norm() < 1e-12,
                    "{name} at {pose:?}: {:e}",
                    (a - b).norm()
                );
            }
            let lin = rd * pose;
            let scale = pose.fixed_rows::<3>(0).norm() + 0.3 * pose.fixed_rows::<3>(3).norm();
            for i in 0..LEGS {
                let d = q[&format!("leg{}_actuator", i + 1)];
                assert!(
                    (d - lin[i]).abs() < 10.0 * scale * scale,
                    "leg {}: {d:e} vs {:e}",
                    i + 1,
                    lin[i]
                );
                assert!((d - lin[i]).abs() < 0.01 * lin.amax(), "leg {}", i + 1);
            }
        }
    }
}
