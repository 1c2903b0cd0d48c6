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
use crate::flexure::{CircularHinge, RectBeam};
use crate::urdf::{JointInfo, StageUrdf, UrdfError};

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
    /// Build the mechanism. Every revolute joint (tree or loop) needs a
    /// `<flexstage:flexure kind="circular_notch">`; prismatic joints must hang from the root.
    pub fn from_urdf(u: &StageUrdf) -> Result<Self, MechanismError> {
        let link_pose = link_poses(u)?;
        let root = u
            .links
            .iter()
            .map(|(l, _)| l.clone())
            .find(|l| !u.joints.iter().any(|j| !j.loop_closure && &j.child == l))
            .expect("root checked");
        // Bodies: links joined by fixed joints.
        let mut uf: BTreeMap<String, String> = BTreeMap::new();
        for j in u.joints.iter().filter(|j| j.joint_type == "fixed") {
            let (a, b) = (find(&mut uf, &j.parent), find(&mut uf, &j.child));
            if a != b {
                uf.insert(b, a);
            }
        }
        let body_of = |uf: &mut BTreeMap<String, String>, l: &str| find(uf, l);
        let mut frame = Frame2d::new();
        let mut attach = BTreeMap::new();
        let mut rigid_master: BTreeMap<String, NodeId> = BTreeMap::new();
        let mut sliders = BTreeMap::new();
        let mut hinges = BTreeMap::new();
        let mut beam_mass = 0.0;

        // Joint world frames.
        let mut joint_pose: BTreeMap<String, Pose2> = BTreeMap::new();
        for j in &u.joints {
            planar_origin(u, j)?;
            let pp = link_pose.get(&j.parent).ok_or_else(|| {
                unsupported(
                    u,
                    format!("joint \"{}\"", j.name),
                    format!("parent link \"{}\" is not connected to the root", j.parent),
                )
            })?;
            joint_pose.insert(
                j.name.clone(),
                pp.then([j.origin.xyz[0], j.origin.xyz[1]], j.origin.rpy[2]),
            );
        }
        let movable: Vec<&JointInfo> = u
            .joints
            .iter()
            .filter(|j| j.joint_type != "fixed")
            .collect();

        // Rigid bodies get one master node, at the frame of the body's heaviest link (the
        // plate, not the massless link that only places its hinge), so that the plate's
        // coordinates are its centre's.
        let body_names: Vec<String> = u.links.iter().map(|(l, _)| l.clone()).collect();
        let mut heaviest: BTreeMap<String, (String, f64)> = BTreeMap::new();
        for l in &body_names {
            let b = body_of(&mut uf, l);
            let m = u.inertia(l)?.mass;
            let e = heaviest.entry(b).or_insert((l.clone(), -1.0));
            if m > e.1 {
                *e = (l.clone(), m);
            }
        }
        for l in &body_names {
            if u.beams.contains_key(l) {
                continue;
            }
            let b = body_of(&mut uf, l);
            if u.beams.contains_key(&b) {
                return Err(unsupported(
                    u,
                    format!("link \"{l}\""),
                    "a beam link cannot be merged with other links by a fixed joint",
                ));
            }
            let master = match rigid_master.get(&b) {
                Some(m) => *m,
                None => {
                    let n = frame.add_node(link_pose[&heaviest[&b].0].p);
                    rigid_master.insert(b.clone(), n);
                    n
                }
            };
            rigid_master.insert(l.clone(), master);
            let inertia = u.inertia(l)?;
            if inertia.mass > 0.0 {
                let lp = link_pose[l];
                let com = lp.then([inertia.com[0], inertia.com[1]], 0.0).p;
                frame.add_rigid_mass(master, inertia.mass, inertia.izz, com);
            }
        }
        frame.fix(rigid_master[&root]);
        for j in u.joints.iter().filter(|j| j.joint_type == "prismatic") {
            if body_of(&mut uf, &j.parent) != body_of(&mut uf, &root) {
                return Err(unsupported(
                    u,
                    format!("joint \"{}\"", j.name),
                    "an actuator (prismatic) joint must hang from the root link",
                ));
            }
            let Some(&m) = rigid_master.get(&j.child) else {
                return Err(unsupported(
                    u,
                    format!("joint \"{}\"", j.name),
                    "the child of an actuator joint must be a rigid link",
                ));
            };
            let jp = joint_pose[&j.name];
            let (s, c) = jp.yaw.sin_cos();
            let dir = [c * j.axis[0] - s * j.axis[1], s * j.axis[0] + c * j.axis[1]];
            frame
                .slider(m, dir)
                .map_err(|e| frame_err(u, format!("joint \"{}\"", j.name), e))?;
            sliders.insert(j.name.clone(), (m, dir));
        }

        // Attachment nodes: rigid bodies tie them to the master; beams own them.
        for j in &movable {
            for l in [&j.parent, &j.child] {
                let p = joint_pose[&j.name].p;
                let n = frame.add_node(p);
                if let Some(&m) = rigid_master.get(l.as_str()) {
                    frame
                        .tie(n, m)
                        .map_err(|e| frame_err(u, format!("joint \"{}\"", j.name), e))?;
                }
                attach.insert((l.to_string(), j.name.clone()), n);
            }
        }

        // Beams: attachments sorted along the principal axis, consecutive ones joined.
        for (l, spec) in &u.beams {
            let mut nodes: Vec<NodeId> = attach
                .iter()
                .filter(|((al, _), _)| al == l)
                .map(|(_, n)| *n)
                .collect();
            if nodes.len() < 2 {
                return Err(unsupported(
                    u,
                    format!("link \"{l}\""),
                    "a beam link needs at least two joints",
                ));
            }
            let (mut i0, mut j0, mut dmax) = (nodes[0], nodes[1], -1.0);
            for &a in &nodes {
                for &b in &nodes {
                    let (pa, pb) = (frame.position(a), frame.position(b));
                    let d = (pa[0] - pb[0]).hypot(pa[1] - pb[1]);
                    if d > dmax {
                        (i0, j0, dmax) = (a, b, d);
                    }
                }
            }
            let (p0, p1) = (frame.position(i0), frame.position(j0));
            let axis = [(p1[0] - p0[0]) / dmax, (p1[1] - p0[1]) / dmax];
            nodes.sort_by(|a, b| {
                let pa = frame.position(*a);
                let pb = frame.position(*b);
                let sa = (pa[0] - p0[0]) * axis[0] + (pa[1] - p0[1]) * axis[1];
                let sb = (pb[0] - p0[0]) * axis[0] + (pb[1] - p0[1]) * axis[1];
                sa.total_cmp(&sb)
            });
            for w in nodes.windows(2) {
                let (pa, pb) = (frame.position(w[0]), frame.position(w[1]));
                let len = (pb[0] - pa[0]).hypot(pb[1] - pa[1]);
                let el = format!("beam of link \"{l}\"");
                if len < 1e-9 {
                    return Err(unsupported(u, el, "two of its joints coincide"));
                }
                let b = RectBeam {
                    length: len,
                    height: spec.get("height")?,
                    width: spec.get("width")?,
                    material: spec.material,
                };
                frame
                    .add_segment(w[0], w[1], pa, pb, &b.compliance())
                    .map_err(|e| frame_err(u, el.clone(), e))?;
                // Each half of the segment is lumped rigidly on its end node (exact for the
                // rigid-body part of the half's inertia).
                let m2 = 0.5 * b.mass();
                let izz = m2 * (0.5 * len).powi(2) / 12.0;
                let qa = [
                    pa[0] + 0.25 * (pb[0] - pa[0]),
                    pa[1] + 0.25 * (pb[1] - pa[1]),
                ];
                let qb = [
                    pa[0] + 0.75 * (pb[0] - pa[0]),
                    pa[1] + 0.75 * (pb[1] - pa[1]),
                ];
                frame.add_rigid_mass(w[0], m2, izz, qa);
                frame.add_rigid_mass(w[1], m2, izz, qb);
                beam_mass += b.mass();
            }
        }

        // Hinges.
        for j in movable
            .iter()
            .filter(|j| j.joint_type == "revolute" || j.joint_type == "continuous")
        {
            let el = format!("joint \"{}\"", j.name);
            let spec = u.flexure(&j.name)?;
            if spec.kind != "circular_notch" {
                return Err(unsupported(
                    u,
                    el,
                    format!(
                        "flexure kind \"{}\" is not a planar hinge kind (circular_notch)",
                        spec.kind
                    ),
                ));
            }
            let hinge = CircularHinge {
                radius: spec.get("radius")?,
                thickness: spec.get("thickness")?,
                width: spec.get("width")?,
                material: spec.material,
            };
            hinge
                .validate()
                .map_err(|m| unsupported(u, el.clone(), m.to_string()))?;
            let jp = joint_pose[&j.name];
            let dir = jp.x_axis();
            let r = hinge.radius;
            let start = [jp.p[0] - r * dir[0], jp.p[1] - r * dir[1]];
            let end = [jp.p[0] + r * dir[0], jp.p[1] + r * dir[1]];
            let pn = attach[&(j.parent.clone(), j.name.clone())];
            let cn = attach[&(j.child.clone(), j.name.clone())];
            frame
                .add_segment(pn, cn, start, end, &hinge.compliance())
                .map_err(|e| frame_err(u, el.clone(), e))?;
            hinges.insert(
                j.name.clone(),
                HingeInfo {
                    hinge,
                    centre: jp.p,
                    direction: dir,
                    parent_node: pn,
                    child_node: cn,
                },
            );
        }
        Ok(PlanarMechanism {
            frame,
            link_pose,
            attach,
            rigid_master,
            sliders,
            hinges,
            beam_mass,
        })
    }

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
