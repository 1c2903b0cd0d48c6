//! Geometry of the 6-6 platform of paper 002: leg-end coordinates (Table 1) and the six
//! measuring probes (Table 2), in the base frame of Fig. 2, SI units (the paper's mm at the
//! edges only).
//!
//! Table 1 as printed has y_M2 = 214 mm; the Jacobian (28) the paper computed from it is
//! reproduced only with 124 mm, the mirror image of leg 1 (docs/papers.md §3(d), check 1), so
//! [`TABLE1_MM`] holds 124 and [`TABLE1_PRINTED_Y_M2_MM`] records the misprint.
//!
//! [`HexapodGeometry::from_urdf`] reads the same numbers back from `urdf/hexapod_6dof.urdf` by
//! composing the joint origins of the kinematic tree (legs: `leg{i}_base_weld_rx` at M_i,
//! `leg{i}_top_weld[_rx]` at N_i; probes: link `probe{k}` whose x axis is the measuring
//! direction, REP 103 sensor convention), so the URDF is the single source of the model.

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use rand::Rng;
use rand_distr::StandardNormal;

use super::HexapodError;
use crate::urdf::{Origin, StageUrdf};

/// Number of legs (and of probes).
pub const LEGS: usize = 6;

/// Table 1 [mm]: x_N, y_N, z_N (upper ends, platform), x_M, y_M, z_M (lower ends, base), with
/// y_M2 corrected from the printed 214 to 124 (see the module doc).
pub const TABLE1_MM: [[f64; 6]; LEGS] = [
    [32.0, 160.0, 25.0, 167.0, 124.0, -80.0],
    [-32.0, 160.0, 25.0, -167.0, 124.0, -80.0],
    [-156.5, -52.0, 25.0, -191.0, 83.0, -80.0],
    [-123.5, -108.0, 25.0, -24.0, -207.5, -80.0],
    [123.5, -108.0, 25.0, 24.0, -207.5, -80.0],
    [156.5, -52.0, 25.0, 191.0, 83.0, -80.0],
];

/// y_M2 as printed in Table 1 [mm] (inconsistent with matrix (28)).
pub const TABLE1_PRINTED_Y_M2_MM: f64 = 214.0;

/// Table 2 [mm, -]: contact point X, Y, Z and measuring direction A_x, A_y, A_z of probes 1–6.
pub const TABLE2: [[f64; 6]; LEGS] = [
    [-47.148, -80.337, 55.0, 0.5, -0.866, 0.0],
    [63.311, -39.658, 55.0, 0.5, -0.866, 0.0],
    [55.060, 30.634, 55.0, 0.866, 0.5, 0.0],
    [122.622, -72.387, 25.0, 0.0, 0.0, 1.0],
    [1.220, 143.887, 25.0, 0.0, 0.0, 1.0],
    [-125.842, -68.036, 25.0, 0.0, 0.0, 1.0],
];

/// A displacement probe touching the platform.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Probe {
    /// Contact point in the base frame [m].
    pub point: Vector3<f64>,
    /// Direction of positive reading (unit vector) [-].
    pub direction: Vector3<f64>,
}

/// Leg ends and probes of the platform in the base frame.
#[derive(Debug, Clone, PartialEq)]
pub struct HexapodGeometry {
    /// Upper leg ends r_N (welded to the platform) [m].
    pub leg_top: [Vector3<f64>; LEGS],
    /// Lower leg ends r_M (welded to the base) [m].
    pub leg_base: [Vector3<f64>; LEGS],
    /// Probes 1–6.
    pub probes: [Probe; LEGS],
}

impl HexapodGeometry {
    /// Tables 1 and 2 as printed (y_M2 corrected; probe directions as rounded in Table 2).
    pub fn paper_nominal() -> Self {
        let v = |a: f64, b: f64, c: f64| Vector3::new(a, b, c);
        HexapodGeometry {
            leg_top: TABLE1_MM.map(|r| v(r[0], r[1], r[2]) * 1e-3),
            leg_base: TABLE1_MM.map(|r| v(r[3], r[4], r[5]) * 1e-3),
            probes: TABLE2.map(|r| Probe {
                point: v(r[0], r[1], r[2]) * 1e-3,
                direction: v(r[3], r[4], r[5]),
            }),
        }
    }

    /// Leg vector r_i = r_Ni − r_Mi (Eq. 2) [m].
    pub fn leg_vector(&self, i: usize) -> Vector3<f64> {
        self.leg_top[i] - self.leg_base[i]
    }

    /// Leg lengths l_i = |r_i| [m].
    pub fn leg_lengths(&self) -> [f64; LEGS] {
        std::array::from_fn(|i| self.leg_vector(i).norm())
    }

    /// The same platform with every leg-end coordinate moved by an independent normal error of
    /// RMS `rms_m` [m] drawn from `rng`: the "real values of the coordinates of the legs' fixed
    /// points deviate from the nominal values" of paper Sec. 6. Probes are kept (they are the
    /// measurement reference).
    pub fn perturbed<R: Rng>(&self, rms_m: f64, rng: &mut R) -> Self {
        let mut g = self.clone();
        for p in g.leg_top.iter_mut().chain(g.leg_base.iter_mut()) {
            for c in p.iter_mut() {
                let n: f64 = rng.sample(StandardNormal);
                *c += rms_m * n;
            }
        }
        g
    }

    /// Read the geometry from the stage URDF (see the module doc for the names).
    pub fn from_urdf(urdf: &StageUrdf) -> Result<Self, HexapodError> {
        let mut leg_top = [Vector3::zeros(); LEGS];
        let mut leg_base = [Vector3::zeros(); LEGS];
        for i in 0..LEGS {
            let n = i + 1;
            leg_base[i] = joint_location(urdf, &format!("leg{n}_base_weld_rx"))?;
            let top = [format!("leg{n}_top_weld_rx"), format!("leg{n}_top_weld")]
                .into_iter()
                .find(|name| urdf.joint(name).is_ok())
                .ok_or_else(|| HexapodError::Model {
                    source_name: urdf.source_name.clone(),
                    element: format!("leg {n}"),
                    message: format!(
                        "no top weld joint `leg{n}_top_weld_rx` (tree) or `leg{n}_top_weld` (loop)"
                    ),
                })?;
            leg_top[i] = joint_location(urdf, &top)?;
            if (leg_top[i] - leg_base[i]).norm() < 1e-6 {
                return Err(HexapodError::Model {
                    source_name: urdf.source_name.clone(),
                    element: format!("leg {n}"),
                    message: "its two welds coincide (zero leg length)".into(),
                });
            }
        }
        let mut probes = [Probe {
            point: Vector3::zeros(),
            direction: Vector3::x(),
        }; LEGS];
        for (k, p) in probes.iter_mut().enumerate() {
            let f = link_frame(urdf, &format!("probe{}", k + 1))?;
            p.point = f.translation.vector;
            p.direction = f.rotation * Vector3::x();
        }
        Ok(HexapodGeometry {
            leg_top,
            leg_base,
            probes,
        })
    }
}

/// Rigid transform of a URDF origin: translation, then fixed-axis roll-pitch-yaw
/// R = Rz(yaw)·Ry(pitch)·Rx(roll) (nalgebra's `from_euler_angles` applies roll, pitch, yaw in
/// that order, which is this product).
pub fn origin_transform(o: &Origin) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(o.xyz[0], o.xyz[1], o.xyz[2]),
        UnitQuaternion::from_euler_angles(o.rpy[0], o.rpy[1], o.rpy[2]),
    )
}

/// Pose of link `name` in the root frame at zero joint positions, composing the origins of the
/// tree joints from the root.
pub fn link_frame(urdf: &StageUrdf, name: &str) -> Result<Isometry3<f64>, HexapodError> {
    let mut pose = Isometry3::identity();
    let mut link = name.to_string();
    urdf.inertia(name)?; // the link must exist (error names the file and the link)
    for _ in 0..=urdf.joints.len() {
        match urdf
            .joints
            .iter()
            .find(|j| !j.loop_closure && j.child == link)
        {
            None => return Ok(pose),
            Some(j) => {
                pose = origin_transform(&j.origin) * pose;
                link = j.parent.clone();
            }
        }
    }
    Err(HexapodError::Model {
        source_name: urdf.source_name.clone(),
        element: format!("link \"{name}\""),
        message: "the joints above it form a cycle".into(),
    })
}

/// Location of joint `name` (its frame origin) in the root frame [m].
pub fn joint_location(urdf: &StageUrdf, name: &str) -> Result<Vector3<f64>, HexapodError> {
    let j = urdf.joint(name)?;
    let parent = link_frame(urdf, &j.parent)?;
    Ok((parent * origin_transform(&j.origin)).translation.vector)
}

/// Skew matrix [v]× with [v]×·w = v × w.
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn leg_lengths_match_the_digest() {
        // docs/papers.md §3(d): 174.774, 174.774, 174.471, 175.572, 175.572, 174.471 mm.
        let l = HexapodGeometry::paper_nominal().leg_lengths();
        let paper = [174.774, 174.774, 174.471, 175.572, 175.572, 174.471];
        for (a, b) in l.iter().zip(paper) {
            assert!((a * 1e3 - b).abs() < 1e-3, "{a} vs {b}");
        }
    }

    #[test]
    fn urdf_rpy_convention_is_z_y_x() {
        let o = Origin {
            xyz: [1.0, 2.0, 3.0],
            rpy: [0.0, std::f64::consts::FRAC_PI_2, 0.0],
        };
        // Pitch +90° about y takes x to −z.
        let x = origin_transform(&o).rotation * Vector3::x();
        assert!((x - Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-15);
        let o = Origin {
            xyz: [0.0; 3],
            rpy: [0.1, 0.2, 0.3],
        };
        let r = origin_transform(&o).rotation.to_rotation_matrix();
        let rz = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), 0.3);
        let ry = nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), 0.2);
        let rx = nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), 0.1);
        assert!((r.matrix() - (rz * ry * rx).matrix()).norm() < 1e-15);
        let v = Vector3::new(1.0, -2.0, 0.5);
        assert!(
            (skew(&v) * Vector3::new(0.3, 0.1, -4.0) - v.cross(&Vector3::new(0.3, 0.1, -4.0)))
                .norm()
                < 1e-15
        );
    }
}
