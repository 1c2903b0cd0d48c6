//! The tripod's `joint_states`: every movable joint of urdf/tripod_3axis.urdf from the stage's
//! state (platform position x and APA charges q), so that the URDF's tree puts every link where
//! the model has it.
//!
//! - `platform_z`, `platform_theta_x`, `platform_theta_y`: x itself. The URDF chain is a
//!   translation along z then Rx(θx) then Ry(θy), which to first order is the small rotation
//!   of [`super::transform`] (a point p rises by θx·p_y − θy·p_x).
//! - `apa_i`: the APA's own elongation δp − F1/k_p (what its strain gauge sees; δp = α·q is
//!   the free displacement, F1 the beam force of Eq. 18).
//! - `flexure_3_i` (lever pivot): the lever rotation that moves its input end P2 by the beam
//!   deformation δ1 = δp − F1/k_e1 along the APA axis (δ1/a to first order, Eqs. 1–2: α2 =
//!   α3 = α4 = δ1/a), as an angle about the URDF joint axis.
//! - `flexure_1_i` (beam tilt): the angle that points the beam (with the APA at its
//!   elongation) at the lever's end P2, which has risen by a·(1 − cos) as the lever turned.
//! - `flexure_4_i` (pillar on the lever): the angle that points the pillar from the lever's
//!   P4 at the platform's attachment point P5.
//!
//! The two loops of each line (flexure_2 beam → lever, flexure_5 pillar → platform) then close
//! across them; what is left open lies along the beam and along the pillar: the axial
//! compression of flexures 1, 2 (F1/k_a,1 + F1/k_a,2) and of the pillar (δ3 = F/k_e3), which
//! the lumped hinges carry elastically and the URDF has no joint for, and, out of the line's
//! plane, the second-order sideways motion of P5 under tilt (≤ r·|θ|², 0.1 µm at 1 mrad) that
//! the platform's restricted x, y, θz (not joints) would take up.

use nalgebra::{Rotation3, Unit, Vector3};

use super::electromech::ElectromechModel;
use super::geometry::TripodGeometry;
use super::LINES;

/// URDF joints of the platform's three principal DOF, in chain order.
pub const PLATFORM_JOINTS: [&str; 3] = ["platform_z", "platform_theta_x", "platform_theta_y"];

/// The joints of one actuation line.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LineJoints {
    /// `flexure_1`: beam rotation about the joint axis [rad].
    pub flexure_1: f64,
    /// `apa`: APA elongation along the joint axis [m].
    pub apa: f64,
    /// `flexure_3`: lever rotation about the pivot's joint axis [rad].
    pub flexure_3: f64,
    /// `flexure_4`: pillar rotation relative to the lever about the joint axis [rad].
    pub flexure_4: f64,
}

/// Every movable URDF joint of the tripod.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TripodJoints {
    /// `platform_z` [m], `platform_theta_x` [rad], `platform_theta_y` [rad].
    pub platform: Vector3<f64>,
    /// Lines a, b, c.
    pub lines: [LineJoints; 3],
}

impl TripodJoints {
    /// The joint names in URDF order: the platform's, then per line flexure_1, apa, flexure_3,
    /// flexure_4.
    pub fn names() -> Vec<String> {
        let mut n: Vec<String> = PLATFORM_JOINTS.iter().map(|s| s.to_string()).collect();
        for l in LINES {
            for j in ["flexure_1", "apa", "flexure_3", "flexure_4"] {
                n.push(format!("{j}_{l}"));
            }
        }
        n
    }

    /// The positions in the order of [`TripodJoints::names`] [m or rad].
    pub fn positions(&self) -> Vec<f64> {
        let mut p: Vec<f64> = self.platform.iter().copied().collect();
        for l in &self.lines {
            p.extend([l.flexure_1, l.apa, l.flexure_3, l.flexure_4]);
        }
        p
    }
}

/// The platform frame in the base frame for x = (z, θx, θy) [m, rad, rad], as the URDF's
/// chain builds it: rotation Rx(θx)·Ry(θy) [-] and origin [m].
pub fn platform_frame(g: &TripodGeometry, x: &Vector3<f64>) -> (Rotation3<f64>, Vector3<f64>) {
    let r = Rotation3::from_axis_angle(&Vector3::x_axis(), x[1])
        * Rotation3::from_axis_angle(&Vector3::y_axis(), x[2]);
    (r, g.platform.centre + Vector3::z() * x[0])
}

/// Signed angle [rad] about `axis` that turns `from` towards `to`, both projected onto the
/// plane normal to `axis`.
fn signed_angle(from: &Vector3<f64>, to: &Vector3<f64>, axis: &Vector3<f64>) -> f64 {
    let f = from - axis * axis.dot(from);
    let t = to - axis * axis.dot(to);
    axis.dot(&f.cross(&t)).atan2(f.dot(&t))
}

/// Every movable joint of the tripod of geometry `g` and model `m` at platform position `x`
/// (z [m], θx, θy [rad]) with APA charges `q` [C].
pub fn joint_positions(
    g: &TripodGeometry,
    m: &ElectromechModel,
    x: &Vector3<f64>,
    q: &Vector3<f64>,
) -> TripodJoints {
    let xa = m.mech.transform.lines_from_platform(x);
    let (rp, op) = platform_frame(g, x);
    let mut out = TripodJoints {
        platform: *x,
        lines: [LineJoints::default(); 3],
    };
    for (i, (lg, lj)) in g.lines.iter().zip(out.lines.iter_mut()).enumerate() {
        let line = &m.mech.lines[i];
        let delta_p = m.alpha * q[i];
        // Eq. 9 solved for the pillar load, then Eq. 18 for the beam force.
        let f_pillar = (line.a1 * delta_p - xa[i]) / line.a2;
        let f1 = line.beam_force(f_pillar, xa[i]);
        let delta_1 = line.beam_deformation(delta_p, f1);
        lj.apa = line.apa_elongation(delta_p, f1);
        let [f1p, p2, f3p, f4p, f5p] = lg.flexures.map(|f| f.position);
        let e3 = lg.flexures[2].principal;
        let u = lg.apa_axis;
        // The lever input P2 moves along the APA axis by δ1: sin θ = δ1 / (u·(e3 × (P2 − P3)))
        // (θ = δ1/a to first order, Eqs. 1–2).
        lj.flexure_3 = (delta_1 / u.dot(&e3.cross(&(p2 - f3p)))).asin();
        let lever = Rotation3::from_axis_angle(&Unit::new_unchecked(e3), lj.flexure_3);
        let p2_lever = f3p + lever * (p2 - f3p);
        let beam = (p2 - f1p) + u * lj.apa;
        lj.flexure_1 = signed_angle(&beam, &(p2_lever - f1p), &lg.flexures[0].principal);
        let p4 = f3p + lever * (f4p - f3p);
        let target = op + rp * lg.attachment;
        let e4 = lg.flexures[3].principal;
        let pillar = lever * (f5p - f4p);
        lj.flexure_4 = e4.dot(&e3).signum() * signed_angle(&pillar, &(target - p4), &e3);
    }
    out
}

#[cfg(test)]
mod tests {
    use std::collections::HashMap;

    use super::*;
    use crate::stages::tripod_3axis::{TripodSetup, PARAMS, URDF};
    use crate::urdf_fk::{link_poses, loop_ends};

    fn setup() -> TripodSetup {
        TripodSetup::load(URDF.text, URDF.path, PARAMS.text, PARAMS.path).unwrap()
    }

    /// Attribute `k` of the `<flexstage:flexure>` of joint `joint`, read from the file.
    fn flexure_attr(joint: &str, k: &str) -> f64 {
        let doc = roxmltree::Document::parse(URDF.text).unwrap();
        let n = doc
            .descendants()
            .find(|n| n.has_tag_name("flexure") && n.attribute("joint") == Some(joint))
            .unwrap();
        n.attribute(k).unwrap().parse().unwrap()
    }

    #[test]
    fn names_are_the_urdf_movable_joints_and_home_is_the_zero_configuration() {
        let doc = roxmltree::Document::parse(URDF.text).unwrap();
        let want: Vec<String> = doc
            .descendants()
            .filter(|n| n.has_tag_name("joint") && n.attribute("type") != Some("fixed"))
            .map(|n| n.attribute("name").unwrap().to_string())
            .collect();
        assert_eq!(TripodJoints::names(), want);
        let s = setup();
        let j = joint_positions(&s.geometry, &s.model, &Vector3::zeros(), &Vector3::zeros());
        // Zero up to the rounding of the file's coordinates (17 digits).
        assert!(j.positions().iter().all(|p| p.abs() < 1e-15), "{j:?}");
    }

    /// With the published positions the URDF's tree puts the platform at x and each line's
    /// two loops close, up to what the URDF has no joint for: the axial compression of the
    /// beam's flexures 1, 2 (F1/k_a,1 + F1/k_a,2, read from the file) and of the pillar.
    #[test]
    fn the_urdf_chains_close_at_the_published_positions() {
        let s = setup();
        let mut plant = s.plant(0).unwrap();
        let (mut checked, mut worst) = (0, (0.0f64, 0.0f64));
        for v in [[60.0, 60.0, 60.0], [90.0, 10.0, 40.0], [0.0, 100.0, 30.0]] {
            let v = Vector3::from(v);
            for step in 0..4000 {
                plant.step(&v, &Vector3::zeros());
                // A moving pose too (mid-transient) and the settled one.
                if step != 40 && step != 3999 {
                    continue;
                }
                let t = plant.truth();
                let j = joint_positions(&s.geometry, plant.model(), &t.x, &t.q);
                let q: HashMap<String, f64> = TripodJoints::names()
                    .into_iter()
                    .zip(j.positions())
                    .collect();
                let poses = link_poses(URDF.text, "base", &q);
                let (rp, op) = platform_frame(&s.geometry, &t.x);
                let pf = poses["platform"];
                assert!((pf.translation.vector - op).norm() < 1e-15);
                assert!((pf.rotation.to_rotation_matrix().matrix() - rp.matrix()).norm() < 1e-15);
                assert!(t.x[0] > 1e-6, "the platform moved: {:?}", t.x);
                let ends = loop_ends(URDF.text, "base", &q);
                for (i, l) in LINES.iter().enumerate() {
                    let lg = &s.geometry.lines[i];
                    let gap = |name: &str| {
                        let (_, a, b) = ends.iter().find(|e| e.0 == name).unwrap();
                        a - b
                    };
                    // Beam → lever at P2: along the beam the flexures' compression, else 0.
                    let g2 = gap(&format!("flexure_2_{l}"));
                    let u = poses[&format!("beam_outer_{l}")].rotation * -Vector3::x();
                    let want = t.f1[i]
                        * (1.0 / flexure_attr(&format!("flexure_1_{l}"), "k_a")
                            + 1.0 / flexure_attr(&format!("flexure_2_{l}"), "k_a"));
                    assert!((g2.dot(&u) - want).abs() < 1e-12, "{l}: {g2:?} vs {want:e}");
                    assert!((g2 - u * g2.dot(&u)).norm() < 1e-12, "{l}: {g2:?}");
                    // Pillar → platform at P5: along the pillar its compression δ3 = F/k_e3
                    // (Eq. 6; F the line load of Eq. 9, k_a,4 and k_a,5 from the file), none in
                    // the line's plane across the pillar, out of the plane r·θ² at most.
                    let g5 = gap(&format!("flexure_5_{l}"));
                    let d = poses[&format!("pillar_{l}")].rotation * Vector3::z();
                    let line = &plant.model().mech.lines[i];
                    let xa = plant.model().mech.transform.lines_from_platform(&t.x)[i];
                    let load = (line.a1 * plant.model().alpha * t.q[i] - xa) / line.a2;
                    let want5 = load
                        * (1.0 / flexure_attr(&format!("flexure_4_{l}"), "k_a")
                            + 1.0 / flexure_attr(&format!("flexure_5_{l}"), "k_a"));
                    worst.0 = worst.0.max((g2.dot(&u) - want).abs());
                    worst.1 = worst.1.max((g5.dot(&d) - want5).abs());
                    assert!(
                        (g5.dot(&d) - want5).abs() < 2e-10,
                        "{l}: {g5:?} vs {want5:e}"
                    );
                    let e = lg.flexures[2].principal;
                    let across = (g5 - d * g5.dot(&d) - e * e.dot(&g5)).norm();
                    assert!(across < 1e-12, "{l}: {g5:?}");
                    let theta2 = t.x[1].powi(2) + t.x[2].powi(2);
                    assert!(e.dot(&g5).abs() <= 0.12 * theta2 + 1e-15, "{l}: {g5:?}");
                }
                checked += 1;
            }
        }
        assert_eq!(checked, 6);
        eprintln!(
            "worst loop residual: beam {:e} m, pillar {:e} m",
            worst.0, worst.1
        );
    }
}
