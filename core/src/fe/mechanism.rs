//! A planar flexure mechanism built from a stage URDF: every link becomes a rigid body or an
//! elastic beam, every flexure joint a compliant hinge element, every prismatic joint from
//! the ground an actuator slider, every fixed joint a rigid merge. Nothing here knows a
//! particular stage; stage modules look up the nodes they need by link and joint name.
//!
//! Conventions (see [`crate::urdf`]): a joint frame's x axis is the hinge's ligament direction
//! (from the parent side to the child side), z the rotation axis; the mechanism lies in the
//! base x–y plane, so joint roll and pitch must be zero.

use std::collections::BTreeMap;

use thiserror::Error;

use super::frame2d::{Frame2d, FrameError, NodeId};
use crate::flexure::CircularHinge;
use crate::urdf::{JointInfo, StageUrdf, UrdfError};

mod assemble;

/// Errors building a mechanism from a URDF; each names the source and element.
#[derive(Debug, Error, PartialEq)]
pub enum MechanismError {
    /// The URDF itself.
    #[error(transparent)]
    Urdf(#[from] UrdfError),
    /// The URDF is valid but does not describe a supported planar flexure mechanism.
    #[error("{source_name}: {element}: {message}")]
    Unsupported {
        source_name: String,
        element: String,
        message: String,
    },
    /// The FE assembly refused an element.
    #[error("{source_name}: {element}: {err}")]
    Frame {
        source_name: String,
        element: String,
        err: FrameError,
    },
    /// A link and joint that do not meet in the mechanism.
    #[error("no joint \"{joint}\" on link \"{link}\"")]
    NoAttachment { link: String, joint: String },
}

/// A planar rigid transform: position [m] and yaw [rad].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose2 {
    /// Position [m].
    pub p: [f64; 2],
    /// Orientation about z [rad].
    pub yaw: f64,
}

impl Pose2 {
    /// Compose: `self` followed by the local transform (`xy` [m], `yaw` [rad]).
    pub fn then(&self, xy: [f64; 2], yaw: f64) -> Pose2 {
        let (s, c) = self.yaw.sin_cos();
        Pose2 {
            p: [
                self.p[0] + c * xy[0] - s * xy[1],
                self.p[1] + s * xy[0] + c * xy[1],
            ],
            yaw: self.yaw + yaw,
        }
    }

    /// Unit vector of the frame's x axis.
    pub fn x_axis(&self) -> [f64; 2] {
        [self.yaw.cos(), self.yaw.sin()]
    }
}

/// A hinge element with its geometry and world placement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HingeInfo {
    /// Hinge geometry and material.
    pub hinge: CircularHinge,
    /// Centre of the notch (world) [m].
    pub centre: [f64; 2],
    /// Ligament direction (unit, world).
    pub direction: [f64; 2],
    /// Node on the parent side.
    pub parent_node: NodeId,
    /// Node on the child side.
    pub child_node: NodeId,
}

/// The assembled mechanism with its name → node maps.
#[derive(Debug, Clone)]
pub struct PlanarMechanism {
    /// The FE frame (not yet reduced).
    pub frame: Frame2d,
    /// World pose of every link frame at rest.
    pub link_pose: BTreeMap<String, Pose2>,
    /// Node where joint `j` attaches to link `l`: key (l, j).
    pub attach: BTreeMap<(String, String), NodeId>,
    /// Master node of every rigid body, by each of its links.
    pub rigid_master: BTreeMap<String, NodeId>,
    /// Actuator sliders by prismatic joint name: (node, unit direction).
    pub sliders: BTreeMap<String, (NodeId, [f64; 2])>,
    /// Hinges by joint name.
    pub hinges: BTreeMap<String, HingeInfo>,
    /// Total mass of the elastic beams [kg] (for reports).
    pub beam_mass: f64,
}

fn unsupported(u: &StageUrdf, element: String, message: impl Into<String>) -> MechanismError {
    MechanismError::Unsupported {
        source_name: u.source_name.clone(),
        element,
        message: message.into(),
    }
}

fn frame_err(u: &StageUrdf, element: String, err: FrameError) -> MechanismError {
    MechanismError::Frame {
        source_name: u.source_name.clone(),
        element,
        err,
    }
}

/// World poses of all links from the tree joints (loop joints excluded).
pub fn link_poses(u: &StageUrdf) -> Result<BTreeMap<String, Pose2>, MechanismError> {
    let tree: Vec<&JointInfo> = u.joints.iter().filter(|j| !j.loop_closure).collect();
    let roots: Vec<&String> = u
        .links
        .iter()
        .map(|(l, _)| l)
        .filter(|l| !tree.iter().any(|j| &j.child == *l))
        .collect();
    if roots.len() != 1 {
        return Err(unsupported(
            u,
            format!("robot \"{}\"", u.robot),
            format!("needs exactly one root link, found {roots:?}"),
        ));
    }
    let mut pose = BTreeMap::new();
    pose.insert(
        roots[0].clone(),
        Pose2 {
            p: [0.0, 0.0],
            yaw: 0.0,
        },
    );
    let mut changed = true;
    while changed {
        changed = false;
        for j in &tree {
            if pose.contains_key(&j.child) {
                continue;
            }
            if let Some(pp) = pose.get(&j.parent).copied() {
                planar_origin(u, j)?;
                pose.insert(
                    j.child.clone(),
                    pp.then([j.origin.xyz[0], j.origin.xyz[1]], j.origin.rpy[2]),
                );
                changed = true;
            }
        }
    }
    Ok(pose)
}

fn planar_origin(u: &StageUrdf, j: &JointInfo) -> Result<(), MechanismError> {
    let o = &j.origin;
    if o.xyz[2].abs() > 1e-12 || o.rpy[0].abs() > 1e-12 || o.rpy[1].abs() > 1e-12 {
        return Err(unsupported(
            u,
            format!("joint \"{}\"", j.name),
            "a planar mechanism needs z = roll = pitch = 0 in every joint origin",
        ));
    }
    Ok(())
}

fn find(parent: &mut BTreeMap<String, String>, l: &str) -> String {
    let p = parent.get(l).cloned().unwrap_or_else(|| l.to_string());
    if p == l {
        return p;
    }
    let r = find(parent, &p);
    parent.insert(l.to_string(), r.clone());
    r
}

impl PlanarMechanism {
    /// The node where joint `joint` attaches to link `link`.
    pub fn node(&self, link: &str, joint: &str) -> Result<NodeId, MechanismError> {
        self.attach
            .get(&(link.to_string(), joint.to_string()))
            .copied()
            .ok_or_else(|| MechanismError::NoAttachment {
                link: link.into(),
                joint: joint.into(),
            })
    }
}
