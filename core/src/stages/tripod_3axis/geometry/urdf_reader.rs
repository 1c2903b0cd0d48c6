//! Reading [`TripodGeometry`] from the tripod URDF: the world pose of every link through the
//! tree joints, the inertia of a link about its frame origin, and from these the platform and
//! each actuation line, checked against the design the model assumes (vertical pillar,
//! parallel flexure axes, APA along the beam, non-zero lever arms).

use nalgebra::{Matrix3, Rotation3, Vector3};

use super::{
    ApaMount, FlexureStiffness, LineGeometry, LineMasses, PlacedFlexure, PlatformInertia,
    TripodGeometry,
};
use crate::stages::tripod_3axis::{TripodError, LINES};
use crate::urdf::{JointInfo, StageUrdf};

/// A rigid transform: rotation and translation [m] of a frame in the base frame.
#[derive(Debug, Clone, Copy)]
struct Pose {
    r: Matrix3<f64>,
    p: Vector3<f64>,
}

impl Pose {
    /// The frame of joint `j` on a parent link at `self`.
    fn then(&self, j: &JointInfo) -> Pose {
        let o = j.origin;
        let r = Rotation3::from_euler_angles(o.rpy[0], o.rpy[1], o.rpy[2]);
        Pose {
            r: self.r * r.matrix(),
            p: self.p + self.r * Vector3::from(o.xyz),
        }
    }
}

/// The parsed URDF with the world pose of every link reachable from `base`.
struct Reader<'a> {
    source_name: &'a str,
    urdf: StageUrdf,
    /// urdf-rs's robot, for the full inertia tensors `StageUrdf` does not keep.
    full: urdf_rs::Robot,
    poses: Vec<(String, Pose)>,
}

impl<'a> Reader<'a> {
    fn new(text: &str, source_name: &'a str) -> Result<Self, TripodError> {
        let urdf = StageUrdf::parse(text, source_name)?;
        let model_err = |message: &str| model_error(source_name, "robot", message.into());
        let mut poses: Vec<(String, Pose)> = vec![(
            "base".into(),
            Pose {
                r: Matrix3::identity(),
                p: Vector3::zeros(),
            },
        )];
        if urdf.inertia("base").is_err() {
            return Err(model_err("needs a link named \"base\""));
        }
        let tree: Vec<&JointInfo> = urdf.joints.iter().filter(|j| !j.loop_closure).collect();
        loop {
            let before = poses.len();
            for j in &tree {
                if poses.iter().any(|(l, _)| *l == j.child) {
                    continue;
                }
                if let Some(parent) = poses.iter().find(|(l, _)| *l == j.parent).map(|x| x.1) {
                    poses.push((j.child.clone(), parent.then(j)));
                }
            }
            if poses.len() == before {
                break;
            }
        }
        let full = urdf_rs::read_from_string(text).map_err(|e| model_err(&e.to_string()))?;
        Ok(Reader {
            source_name,
            urdf,
            full,
            poses,
        })
    }

    fn err(&self, element: &str, message: String) -> TripodError {
        model_error(self.source_name, element, message)
    }

    fn pose_of(&self, link: &str) -> Result<Pose, TripodError> {
        self.poses
            .iter()
            .find(|(l, _)| l == link)
            .map(|x| x.1)
            .ok_or_else(|| {
                self.err(
                    &format!("link \"{link}\""),
                    "is not connected to base".into(),
                )
            })
    }

    /// Joint `name` and its frame in the base frame.
    fn joint_frame(&self, name: &str) -> Result<(&JointInfo, Pose), TripodError> {
        let j = self.urdf.joint(name)?;
        Ok((j, self.pose_of(&j.parent)?.then(j)))
    }

    /// Mass [kg] and inertia tensor of a link about its frame origin, in its frame [kg·m²].
    fn inertia_at_origin(&self, link: &str) -> Result<(f64, Matrix3<f64>), TripodError> {
        let l = self
            .full
            .links
            .iter()
            .find(|l| l.name == link)
            .ok_or_else(|| self.err(&format!("link \"{link}\""), "missing".into()))?;
        let i = &l.inertial;
        let m = i.mass.value;
        let t = &i.inertia;
        let ic = Matrix3::new(
            t.ixx, t.ixy, t.ixz, //
            t.ixy, t.iyy, t.iyz, //
            t.ixz, t.iyz, t.izz,
        );
        let o = &i.origin;
        let r = Rotation3::from_euler_angles(o.rpy.0[0], o.rpy.0[1], o.rpy.0[2]);
        let c = Vector3::from(o.xyz.0);
        let parallel = (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * m;
        Ok((m, r.matrix() * ic * r.matrix().transpose() + parallel))
    }

    /// The platform's inertia about its frame, in the base axes; all of it must be positive.
    fn platform(&self) -> Result<PlatformInertia, TripodError> {
        let pose = self.pose_of("platform")?;
        let (pm, pi) = self.inertia_at_origin("platform")?;
        let pi_world = pose.r * pi * pose.r.transpose();
        let platform = PlatformInertia {
            mass: pm,
            jx: pi_world[(0, 0)],
            jy: pi_world[(1, 1)],
            jz: pi_world[(2, 2)],
            centre: pose.p,
        };
        if !(pm > 0.0 && platform.jx > 0.0 && platform.jy > 0.0 && platform.jz > 0.0) {
            return Err(self.err(
                "link \"platform\" inertial",
                "needs a positive mass and positive ixx, iyy, izz".into(),
            ));
        }
        Ok(platform)
    }

    /// Flexure `j` of line `name`, a `lumped_hinge` whose axis is perpendicular to `ligament`.
    fn placed_flexure(
        &self,
        name: &str,
        j: usize,
        ligament: Vector3<f64>,
    ) -> Result<PlacedFlexure, TripodError> {
        let jn = format!("flexure_{j}_{name}");
        let (ji, frame) = self.joint_frame(&jn)?;
        let principal = (frame.r * Vector3::from(ji.axis)).normalize();
        let spec = self.urdf.flexure(&jn)?;
        if spec.kind != "lumped_hinge" {
            return Err(self.err(
                &format!("flexstage:flexure of joint \"{jn}\""),
                format!(
                    "kind \"{}\" is not supported (expected lumped_hinge)",
                    spec.kind
                ),
            ));
        }
        let stiffness = FlexureStiffness {
            k_b: spec.get("k_b")?,
            k_b2: spec.get("k_b2")?,
            k_t: spec.get("k_t")?,
            k_a: spec.get("k_a")?,
            k_s: spec.get("k_s")?,
        };
        if ligament.dot(&principal).abs() > 1e-6 {
            return Err(self.err(
                &format!("joint \"{jn}\""),
                "axis must be perpendicular to the flexure's ligament".into(),
            ));
        }
        Ok(PlacedFlexure {
            position: frame.p,
            ligament,
            principal,
            stiffness,
        })
    }

    /// The `apa_mount` flexure of line `name`'s APA joint.
    fn apa_mount(&self, name: &str) -> Result<ApaMount, TripodError> {
        let mount = self.urdf.flexure(&format!("apa_{name}"))?;
        if mount.kind != "apa_mount" {
            return Err(self.err(
                &format!("flexstage:flexure of joint \"apa_{name}\""),
                format!(
                    "kind \"{}\" is not supported (expected apa_mount)",
                    mount.kind
                ),
            ));
        }
        Ok(ApaMount {
            length: mount.get("length")?,
            k_lateral: mount.get("k_lateral")?,
            k_bend: mount.get("k_bend")?,
            k_torsion: mount.get("k_torsion")?,
        })
    }

    /// The moving masses of line `name`; `e` is its principal axis and `p3` its pivot.
    fn line_masses(
        &self,
        name: &str,
        e: Vector3<f64>,
        p3: Vector3<f64>,
    ) -> Result<LineMasses, TripodError> {
        let lever = format!("lever_{name}");
        let (_, lever_i) = self.inertia_at_origin(&lever)?;
        let lever_axis = self.pose_of(&lever)?.r.transpose() * e;
        let masses = LineMasses {
            pillar_kg: self.inertia_at_origin(&format!("pillar_{name}"))?.0,
            lever_pivot_kg_m2: lever_axis.dot(&(lever_i * lever_axis)),
            beam_inner_kg: self.inertia_at_origin(&format!("beam_inner_{name}"))?.0,
        };
        // The lever frame must sit on the pivot for the inertia about the pivot axis.
        if (self.pose_of(&lever)?.p - p3).norm() > 1e-9 {
            return Err(self.err(
                &format!("link \"{lever}\""),
                "its frame must be at the pivot (flexure_3 is its parent joint)".into(),
            ));
        }
        Ok(masses)
    }

    /// Actuation line `name`, attached to the platform centred at `centre` [m].
    fn line(&self, name: &str, centre: Vector3<f64>) -> Result<LineGeometry, TripodError> {
        let at = |j: &str| -> Result<Vector3<f64>, TripodError> {
            Ok(self.joint_frame(&format!("{j}_{name}"))?.1.p)
        };
        let (p1, p2, p3, p4, p5) = (
            at("flexure_1")?,
            at("flexure_2")?,
            at("flexure_3")?,
            at("flexure_4")?,
            at("flexure_5")?,
        );
        let beam = (p2 - p1).normalize();
        let pillar = (p5 - p4).normalize();
        if pillar.z < 0.999 {
            return Err(self.err(
                &format!("joints \"flexure_4_{name}\", \"flexure_5_{name}\""),
                "the pillar P4→P5 must be vertical (upwards)".into(),
            ));
        }
        let flexures = [
            self.placed_flexure(name, 1, beam)?,
            self.placed_flexure(name, 2, beam)?,
            self.placed_flexure(name, 3, Vector3::z())?,
            self.placed_flexure(name, 4, pillar)?,
            self.placed_flexure(name, 5, pillar)?,
        ];
        let e = flexures[2].principal;
        if flexures
            .iter()
            .any(|f| (f.principal - e).norm() > 1e-6 && (f.principal + e).norm() > 1e-6)
        {
            return Err(self.err(
                &format!("line {name}"),
                "all five flexure axes must be parallel (one lever plane)".into(),
            ));
        }
        let (apa, apa_frame) = self.joint_frame(&format!("apa_{name}"))?;
        let apa_axis = (apa_frame.r * Vector3::from(apa.axis)).normalize();
        if apa_axis.dot(&beam).abs() < 0.999 {
            return Err(self.err(
                &format!("joint \"apa_{name}\""),
                "the APA axis must lie along the beam P1→P2".into(),
            ));
        }
        let apa_mount = self.apa_mount(name)?;
        let a = (p2 - p3).cross(&beam).dot(&e).abs();
        let b = (p4 - p3).cross(&Vector3::z()).dot(&e).abs();
        if !(a > 1e-4 && b > 1e-4) {
            return Err(self.err(
                &format!("line {name}"),
                format!("lever arms a = {a} m, b = {b} m must be > 0.1 mm"),
            ));
        }
        let longitudinal = e.cross(&(p5 - p4)).normalize();
        Ok(LineGeometry {
            name: name.into(),
            flexures,
            apa_centre: apa_frame.p,
            apa_axis,
            apa_mount,
            a,
            b,
            a_tilde: -e.cross(&(p4 - p3)).dot(&longitudinal),
            l1: (p2 - p1).norm(),
            l3: (p5 - p4).norm(),
            longitudinal,
            attachment: p5 - centre,
            masses: self.line_masses(name, e, p3)?,
        })
    }
}

fn model_error(source_name: &str, element: &str, message: String) -> TripodError {
    TripodError::Model {
        source_name: source_name.into(),
        element: element.into(),
        message,
    }
}

impl TripodGeometry {
    /// Read the geometry from URDF text (`source_name` appears in every error).
    pub fn from_urdf(text: &str, source_name: &str) -> Result<Self, TripodError> {
        let r = Reader::new(text, source_name)?;
        let platform = r.platform()?;
        let lines = LINES
            .iter()
            .map(|name| r.line(name, platform.centre))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(TripodGeometry {
            source_name: source_name.into(),
            lines,
            platform,
            joint_names: r.urdf.movable_joint_names(),
        })
    }
}
