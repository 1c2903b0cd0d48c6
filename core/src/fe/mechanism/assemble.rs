//! Assembling a [`PlanarMechanism`] from a stage URDF, one element kind after the other in a
//! fixed order (the FE node numbering, and with it every reduced matrix, depends on it):
//! rigid bodies with their master nodes and masses, actuator sliders, the attachment nodes of
//! every movable joint, the elastic beams, and last the hinges between attachment nodes.

use std::collections::BTreeMap;

use super::{find, frame_err, link_poses, planar_origin, unsupported};
use super::{HingeInfo, MechanismError, PlanarMechanism, Pose2};
use crate::fe::frame2d::{Frame2d, NodeId};
use crate::flexure::{CircularHinge, RectBeam};
use crate::urdf::{BeamSpec, JointInfo, StageUrdf};

/// The mechanism while it is being assembled.
struct Assembly<'u> {
    u: &'u StageUrdf,
    /// Union-find of links merged into one body by fixed joints (link → representative).
    bodies: BTreeMap<String, String>,
    root: String,
    link_pose: BTreeMap<String, Pose2>,
    /// World frame of every joint (tree and loop) at rest.
    joint_pose: BTreeMap<String, Pose2>,
    frame: Frame2d,
    attach: BTreeMap<(String, String), NodeId>,
    rigid_master: BTreeMap<String, NodeId>,
    sliders: BTreeMap<String, (NodeId, [f64; 2])>,
    hinges: BTreeMap<String, HingeInfo>,
    beam_mass: f64,
}

impl<'u> Assembly<'u> {
    /// Link and joint poses, and the bodies that fixed joints make of the links.
    fn new(u: &'u StageUrdf) -> Result<Self, MechanismError> {
        let link_pose = link_poses(u)?;
        let root = u
            .links
            .iter()
            .map(|(l, _)| l.clone())
            .find(|l| !u.joints.iter().any(|j| !j.loop_closure && &j.child == l))
            .expect("root checked");
        let mut bodies: BTreeMap<String, String> = BTreeMap::new();
        for j in u.joints.iter().filter(|j| j.joint_type == "fixed") {
            let (a, b) = (find(&mut bodies, &j.parent), find(&mut bodies, &j.child));
            if a != b {
                bodies.insert(b, a);
            }
        }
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
        Ok(Assembly {
            u,
            bodies,
            root,
            link_pose,
            joint_pose,
            frame: Frame2d::new(),
            attach: BTreeMap::new(),
            rigid_master: BTreeMap::new(),
            sliders: BTreeMap::new(),
            hinges: BTreeMap::new(),
            beam_mass: 0.0,
        })
    }

    fn body_of(&mut self, l: &str) -> String {
        find(&mut self.bodies, l)
    }

    /// Rigid bodies get one master node, at the frame of the body's heaviest link (the
    /// plate, not the massless link that only places its hinge), so that the plate's
    /// coordinates are its centre's; the root body is fixed.
    fn rigid_bodies(&mut self) -> Result<(), MechanismError> {
        let u = self.u;
        let mut heaviest: BTreeMap<String, (String, f64)> = BTreeMap::new();
        for (l, _) in &u.links {
            let b = self.body_of(l);
            let m = u.inertia(l)?.mass;
            let e = heaviest.entry(b).or_insert((l.clone(), -1.0));
            if m > e.1 {
                *e = (l.clone(), m);
            }
        }
        for (l, _) in &u.links {
            if u.beams.contains_key(l) {
                continue;
            }
            let b = self.body_of(l);
            if u.beams.contains_key(&b) {
                return Err(unsupported(
                    u,
                    format!("link \"{l}\""),
                    "a beam link cannot be merged with other links by a fixed joint",
                ));
            }
            let master = match self.rigid_master.get(&b) {
                Some(m) => *m,
                None => {
                    let n = self.frame.add_node(self.link_pose[&heaviest[&b].0].p);
                    self.rigid_master.insert(b.clone(), n);
                    n
                }
            };
            self.rigid_master.insert(l.clone(), master);
            let inertia = u.inertia(l)?;
            if inertia.mass > 0.0 {
                let com = self.link_pose[l]
                    .then([inertia.com[0], inertia.com[1]], 0.0)
                    .p;
                self.frame
                    .add_rigid_mass(master, inertia.mass, inertia.izz, com);
            }
        }
        let root = self.rigid_master[&self.root];
        self.frame.fix(root);
        Ok(())
    }

    /// An actuator slider on every prismatic joint, which must hang from the root body.
    fn sliders(&mut self) -> Result<(), MechanismError> {
        let u = self.u;
        for j in u.joints.iter().filter(|j| j.joint_type == "prismatic") {
            let el = format!("joint \"{}\"", j.name);
            let root = self.root.clone();
            if self.body_of(&j.parent) != self.body_of(&root) {
                return Err(unsupported(
                    u,
                    el,
                    "an actuator (prismatic) joint must hang from the root link",
                ));
            }
            let Some(&m) = self.rigid_master.get(&j.child) else {
                return Err(unsupported(
                    u,
                    el,
                    "the child of an actuator joint must be a rigid link",
                ));
            };
            let jp = self.joint_pose[&j.name];
            let (s, c) = jp.yaw.sin_cos();
            let dir = [c * j.axis[0] - s * j.axis[1], s * j.axis[0] + c * j.axis[1]];
            self.frame
                .slider(m, dir)
                .map_err(|e| frame_err(u, el.clone(), e))?;
            self.sliders.insert(j.name.clone(), (m, dir));
        }
        Ok(())
    }

    /// A node on each side of every movable joint: rigid bodies tie it to their master,
    /// beams own it.
    fn attachments(&mut self, movable: &[&JointInfo]) -> Result<(), MechanismError> {
        for j in movable {
            for l in [&j.parent, &j.child] {
                let n = self.frame.add_node(self.joint_pose[&j.name].p);
                if let Some(&m) = self.rigid_master.get(l.as_str()) {
                    self.frame
                        .tie(n, m)
                        .map_err(|e| frame_err(self.u, format!("joint \"{}\"", j.name), e))?;
                }
                self.attach.insert((l.to_string(), j.name.clone()), n);
            }
        }
        Ok(())
    }

    /// Beam link `l`: its attachment nodes sorted along its principal axis (the line through
    /// the two farthest apart), consecutive ones joined by beam segments.
    fn beam(&mut self, l: &str, spec: &BeamSpec) -> Result<(), MechanismError> {
        let u = self.u;
        let frame = &mut self.frame;
        let mut nodes: Vec<NodeId> = self
            .attach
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
            self.beam_mass += b.mass();
        }
        Ok(())
    }

    /// The circular-notch hinge of revolute joint `j`, between its two attachment nodes.
    fn hinge(&mut self, j: &JointInfo) -> Result<(), MechanismError> {
        let u = self.u;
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
        let jp = self.joint_pose[&j.name];
        let dir = jp.x_axis();
        let r = hinge.radius;
        let start = [jp.p[0] - r * dir[0], jp.p[1] - r * dir[1]];
        let end = [jp.p[0] + r * dir[0], jp.p[1] + r * dir[1]];
        let pn = self.attach[&(j.parent.clone(), j.name.clone())];
        let cn = self.attach[&(j.child.clone(), j.name.clone())];
        self.frame
            .add_segment(pn, cn, start, end, &hinge.compliance())
            .map_err(|e| frame_err(u, el.clone(), e))?;
        self.hinges.insert(
            j.name.clone(),
            HingeInfo {
                hinge,
                centre: jp.p,
                direction: dir,
                parent_node: pn,
                child_node: cn,
            },
        );
        Ok(())
    }
}

impl PlanarMechanism {
    /// Build the mechanism. Every revolute joint (tree or loop) needs a
    /// `<flexstage:flexure kind="circular_notch">`; prismatic joints must hang from the root.
    pub fn from_urdf(u: &StageUrdf) -> Result<Self, MechanismError> {
        let mut a = Assembly::new(u)?;
        let movable: Vec<&JointInfo> = u
            .joints
            .iter()
            .filter(|j| j.joint_type != "fixed")
            .collect();
        a.rigid_bodies()?;
        a.sliders()?;
        a.attachments(&movable)?;
        for (l, spec) in &u.beams {
            a.beam(l, spec)?;
        }
        for j in movable
            .iter()
            .filter(|j| j.joint_type == "revolute" || j.joint_type == "continuous")
        {
            a.hinge(j)?;
        }
        Ok(PlanarMechanism {
            frame: a.frame,
            link_pose: a.link_pose,
            attach: a.attach,
            rigid_master: a.rigid_master,
            sliders: a.sliders,
            hinges: a.hinges,
            beam_mass: a.beam_mass,
        })
    }
}
