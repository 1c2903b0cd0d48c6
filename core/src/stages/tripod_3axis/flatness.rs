//! Differential-flatness control of the electromechanical model (27) — paper 001 Eqs. 28–35.
//!
//! The position x is a flat output y of (27): with q = H3⁻¹(ÿ + H1y + H2ẏ) (Eq. 28) and
//! q̇ = H3⁻¹(y⃛ + H1ẏ + H2ÿ), the voltage that realises y is (Eq. 30)
//!
//! ```text
//!   V = K_m1 y⃛ + K_m2 ÿ + K_m3 ẏ + K_m4 y,
//!   K_m1 = H7⁻¹H3⁻¹, K_m2 = H7⁻¹(H3⁻¹H2 + H6H3⁻¹),
//!   K_m3 = H7⁻¹(H3⁻¹H1 + H5 + H6H3⁻¹H2), K_m4 = H7⁻¹(H4 + H6H3⁻¹H1)
//! ```
//!
//! and the flat system is y⃛ = Φ (Eq. 31). The law (Eqs. 32–33) is V1 = V1,ff + V1,fb with
//! V1,ff = K_m(y_ref) and V1,fb = K_m1K_fl ë + K_m2K_fl ė + K_m3K_fl e + K_m4K_fl∫e, e = y_ref − y,
//! which is V1 = K_m(s)·[y_ref + K_fl·E/s]. On the nominal plant x = K_m(s)⁻¹V1, so
//! (sI + K_fl)E = 0: the error dynamics (35) are (K_m1s³ + K_m2s² + K_m3s + K_m4)(Is + K_fl)E/s
//! = 0, whose roots are the nine poles of (27) (cancelled, not moved: Table 1's electrical and
//! mechanical roots) and −K_fl (the one tuning parameter; Table 1: −200 s⁻¹ thrice).
//!
//! The feedback needs ÿ, ẏ, y: measured acceleration (accelerometers), estimated velocity and
//! position ([`super::fusion`]). No derivative of a measurement is taken.

use nalgebra::{Complex, Matrix3, SMatrix, Vector3};

use super::electromech::{eigenvalues, ElectromechModel};
use super::reference::RefSample;
use super::TripodError;

/// Measured/estimated state of the platform used by the feedback.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StateEstimate {
    /// Position x = (z, θx, θy) [m, rad, rad].
    pub x: Vector3<f64>,
    /// Velocity [m/s, rad/s].
    pub xd: Vector3<f64>,
    /// Acceleration [m/s², rad/s²].
    pub xdd: Vector3<f64>,
}

/// K_m1 … K_m4 of Eq. 30.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlatnessGains {
    /// K_m1 [V·s³/m], K_m2 [V·s²/m], K_m3 [V·s/m], K_m4 [V/m] (per rad for the rotations).
    pub km: [Matrix3<f64>; 4],
}

impl FlatnessGains {
    /// From the H terms of the model.
    pub fn new(model: &ElectromechModel) -> Result<Self, TripodError> {
        let h = &model.h;
        let h3i = h[3]
            .try_inverse()
            .ok_or_else(|| TripodError::Singular("H3".into()))?;
        let h7i = h[7]
            .try_inverse()
            .ok_or_else(|| TripodError::Singular("H7".into()))?;
        Ok(FlatnessGains {
            km: [
                h7i * h3i,
                h7i * (h3i * h[2] + h[6] * h3i),
                h7i * (h3i * h[1] + h[5] + h[6] * h3i * h[2]),
                h7i * (h[4] + h[6] * h3i * h[1]),
            ],
        })
    }

    /// Eq. 30: V = K_m1·y⃛ + K_m2·ÿ + K_m3·ẏ + K_m4·y [V].
    pub fn voltage(&self, r: &RefSample) -> Vector3<f64> {
        self.km[0] * r.yddd + self.km[1] * r.ydd + self.km[2] * r.yd + self.km[3] * r.y
    }
}

/// A state (x, ẋ, q) of (27) [m and rad, m/s and rad/s, C].
pub type FlatState = (Vector3<f64>, Vector3<f64>, Vector3<f64>);

/// State (x, ẋ, q) realising the flat output (Eq. 28) [m, m/s, C].
pub fn state_from_flat(model: &ElectromechModel, r: &RefSample) -> Result<FlatState, TripodError> {
    let h3i = model.h[3]
        .try_inverse()
        .ok_or_else(|| TripodError::Singular("H3".into()))?;
    Ok((
        r.y,
        r.yd,
        h3i * (r.ydd + model.h[1] * r.y + model.h[2] * r.yd),
    ))
}

/// Flat output and derivatives of a state (Eq. 29): (y, ẏ, ÿ).
pub fn flat_from_state(
    model: &ElectromechModel,
    x: &Vector3<f64>,
    xd: &Vector3<f64>,
    q: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    (*x, *xd, -model.h[1] * x - model.h[2] * xd + model.h[3] * q)
}

/// Terms of one control update [V].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControlTerms {
    /// Feedforward V1,ff (Eq. 33).
    pub v_ff: Vector3<f64>,
    /// Feedback V1,fb (Eq. 33).
    pub v_fb: Vector3<f64>,
    /// V1 = V1,ff + V1,fb (Eq. 32).
    pub v1: Vector3<f64>,
}

/// The flatness-based feedforward/feedback controller with its error integral.
#[derive(Debug, Clone, PartialEq)]
pub struct FlatnessController {
    gains: FlatnessGains,
    k_fl: Matrix3<f64>,
    integral: Vector3<f64>,
}

impl FlatnessController {
    /// Controller with the diagonal tuning K_fl = diag(`k_fl`) [1/s] (each > 0).
    pub fn new(gains: FlatnessGains, k_fl: [f64; 3]) -> Result<Self, TripodError> {
        if k_fl.iter().any(|k| !(k.is_finite() && *k > 0.0)) {
            return Err(TripodError::Reference(format!(
                "K_fl = {k_fl:?} s⁻¹: every entry must be finite and > 0 (the error roots are −K_fl)"
            )));
        }
        Ok(FlatnessController {
            gains,
            k_fl: Matrix3::from_diagonal(&Vector3::from(k_fl)),
            integral: Vector3::zeros(),
        })
    }

    /// The gains.
    pub fn gains(&self) -> &FlatnessGains {
        &self.gains
    }

    /// Clear the error integral.
    pub fn reset(&mut self) {
        self.integral = Vector3::zeros();
    }

    /// Feedforward only (the open-loop test of Fig. 12) [V].
    pub fn feedforward(&self, r: &RefSample) -> Result<Vector3<f64>, TripodError> {
        if !r.is_finite() {
            return Err(TripodError::Reference(
                "reference sample is not finite".into(),
            ));
        }
        Ok(self.gains.voltage(r))
    }

    /// The law of Eq. 33 in task space: the flat-output derivatives the voltage must realise,
    /// w = (y_ref + K_fl·∫e, ẏ_ref + K_fl·e, ÿ_ref + K_fl·ė, y⃛_ref + K_fl·ë), so that
    /// V1 = K_m1·w.yddd + K_m2·w.ydd + K_m3·w.yd + K_m4·w.y ([`FlatnessGains::voltage`]) equals
    /// V1,ff + V1,fb. This is the split of the node set: the controller node computes w, the
    /// kinematics node inverts the model. Same arguments as [`FlatnessController::update`].
    pub fn flat_command(
        &mut self,
        dt_s: f64,
        r: &RefSample,
        est: &StateEstimate,
        integrate: bool,
    ) -> Result<RefSample, TripodError> {
        if !r.is_finite() {
            return Err(TripodError::Reference(
                "reference sample is not finite".into(),
            ));
        }
        let e = r.y - est.x;
        if integrate && dt_s.is_finite() && dt_s > 0.0 {
            self.integral += e * dt_s;
        }
        let kf = &self.k_fl;
        Ok(RefSample {
            y: r.y + kf * self.integral,
            yd: r.yd + kf * e,
            ydd: r.ydd + kf * (r.yd - est.xd),
            yddd: r.yddd + kf * (r.ydd - est.xdd),
        })
    }

    /// One update over `dt_s` [s]: reference `r`, estimate `est`. `integrate` = false freezes
    /// the error integral (anti-windup while the APA voltage is clamped).
    pub fn update(
        &mut self,
        dt_s: f64,
        r: &RefSample,
        est: &StateEstimate,
        integrate: bool,
    ) -> Result<ControlTerms, TripodError> {
        let v_ff = self.feedforward(r)?;
        let e = r.y - est.x;
        let ed = r.yd - est.xd;
        let edd = r.ydd - est.xdd;
        if integrate && dt_s.is_finite() && dt_s > 0.0 {
            self.integral += e * dt_s;
        }
        let k = &self.gains.km;
        let kf = &self.k_fl;
        let v_fb = k[0] * kf * edd + k[1] * kf * ed + k[2] * kf * e + k[3] * kf * self.integral;
        Ok(ControlTerms {
            v_ff,
            v_fb,
            v1: v_ff + v_fb,
        })
    }
}

/// Roots of the error dynamics (35): the poles of (27) and −K_fl [1/s].
pub fn error_dynamics_roots(
    model: &ElectromechModel,
    k_fl: [f64; 3],
) -> Result<Vec<Complex<f64>>, TripodError> {
    let mut r = eigenvalues(&model.a_ss)?;
    r.extend(k_fl.iter().map(|k| Complex::new(-k, 0.0)));
    Ok(r)
}

/// The law of Eq. 33 with r = 0 as a state feedback V = F·(x, ẋ, q, ξ) (3×12; ξ = ∫e, e = −x),
/// with ÿ = −H1x − H2ẋ + H3q measured exactly [V per state unit].
pub fn feedback_matrix(
    model: &ElectromechModel,
    gains: &FlatnessGains,
    k_fl: [f64; 3],
) -> SMatrix<f64, 3, 12> {
    let h = &model.h;
    let kf = Matrix3::from_diagonal(&Vector3::from(k_fl));
    let [k1, k2, k3, k4] = gains.km;
    // V = −K_m1K_fl·ẍ − K_m2K_fl·ẋ − K_m3K_fl·x + K_m4K_fl·ξ, ẍ = −H1x − H2ẋ + H3q.
    let mut f = SMatrix::<f64, 3, 12>::zeros();
    f.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(k1 * kf * h[1] - k3 * kf));
    f.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(k1 * kf * h[2] - k2 * kf));
    f.fixed_view_mut::<3, 3>(0, 6).copy_from(&(-k1 * kf * h[3]));
    f.fixed_view_mut::<3, 3>(0, 9).copy_from(&(k4 * kf));
    f
}

/// The open loop of [`feedback_matrix`]'s state (x, ẋ, q, ξ): (27) and ξ̇ = −x (12×12), and
/// its voltage input (12×3).
pub fn open_loop_matrices(model: &ElectromechModel) -> (SMatrix<f64, 12, 12>, SMatrix<f64, 12, 3>) {
    let mut a = SMatrix::<f64, 12, 12>::zeros();
    a.fixed_view_mut::<9, 9>(0, 0).copy_from(&model.a_ss);
    a.fixed_view_mut::<3, 3>(9, 0)
        .copy_from(&(-Matrix3::identity()));
    let mut b = SMatrix::<f64, 12, 3>::zeros();
    b.fixed_view_mut::<9, 3>(0, 0).copy_from(&model.b_v);
    (a, b)
}

/// State matrix of the nominal closed loop with r = 0, state (x, ẋ, q, ∫e) (12×12): the law
/// of Eq. 33 with ÿ = −H1x − H2ẋ + H3q measured exactly.
pub fn closed_loop_matrix(
    model: &ElectromechModel,
    gains: &FlatnessGains,
    k_fl: [f64; 3],
) -> SMatrix<f64, 12, 12> {
    let (a, b) = open_loop_matrices(model);
    a + b * feedback_matrix(model, gains, k_fl)
}

#[cfg(test)]
mod tests {
    use super::super::dynamics::MechanicalModel;
    use super::super::geometry::TripodGeometry;
    use super::*;
    use crate::actuator::apa::ApaParams;
    use crate::trajectory::tanh_steps::TanhSteps;

    const URDF: &str = include_str!("../../../../urdf/tripod_3axis.urdf");

    fn model() -> ElectromechModel {
        let g = TripodGeometry::from_urdf(URDF, "t.urdf").unwrap();
        let apa = ApaParams::default();
        let mech = MechanicalModel::new(&g, apa.stiffness_n_per_m, 0.0, 0.0).unwrap();
        ElectromechModel::new(mech, &apa).unwrap()
    }

    #[test]
    fn flat_maps_invert_the_model_exactly() {
        // Along a C³ reference, (x, ẋ, q) from Eq. 28 and V from Eq. 30 satisfy (27):
        // d/dt(x, ẋ, q) = A_ss·(x, ẋ, q) + B_ss·V, with q̇ = H3⁻¹(y⃛ + H1ẏ + H2ÿ).
        let e = model();
        let g = FlatnessGains::new(&e).unwrap();
        let steps = TanhSteps::pyramid(&[25e-6, 1e-4, -1e-4], 2, 5.0, 10.0).unwrap();
        use super::super::reference::FlatReference;
        let h3i = e.h[3].try_inverse().unwrap();
        for k in 0..50 {
            let r = steps.sample(0.1 * k as f64);
            let (x, xd, q) = state_from_flat(&e, &r).unwrap();
            let qd = h3i * (r.yddd + e.h[1] * r.yd + e.h[2] * r.ydd);
            let v = g.voltage(&r);
            let mut s = SMatrix::<f64, 9, 1>::zeros();
            s.fixed_rows_mut::<3>(0).copy_from(&x);
            s.fixed_rows_mut::<3>(3).copy_from(&xd);
            s.fixed_rows_mut::<3>(6).copy_from(&q);
            let ds = e.a_ss * s + e.b_v * v;
            let want = [r.yd, r.ydd, qd];
            for (i, w) in want.iter().enumerate() {
                let got: Vector3<f64> = ds.fixed_rows::<3>(3 * i).into_owned();
                // Scale: the sizes of the terms that cancel in this row block.
                let scale = w.norm()
                    + (0..3)
                        .map(|j| {
                            let blk = e.a_ss.fixed_view::<3, 3>(3 * i, 3 * j);
                            (blk * s.fixed_rows::<3>(3 * j)).norm()
                        })
                        .sum::<f64>()
                    + (e.b_v * v).fixed_rows::<3>(3 * i).norm();
                assert!(
                    (got - w).norm() <= 1e-12 * scale,
                    "t {} block {i}: {:e} vs scale {:e}",
                    0.1 * k as f64,
                    (got - w).norm(),
                    scale
                );
            }
            let (y, yd, ydd) = flat_from_state(&e, &x, &xd, &q);
            assert!((y - r.y).norm() == 0.0 && (yd - r.yd).norm() == 0.0);
            assert!((ydd - r.ydd).norm() <= 1e-12 * (r.ydd.norm() + e.h[1].norm() * r.y.norm()));
        }
    }

    #[test]
    fn flat_command_through_the_gains_is_the_control_voltage() {
        let e = model();
        let g = FlatnessGains::new(&e).unwrap();
        let mut a = FlatnessController::new(g, [200.0, 150.0, 100.0]).unwrap();
        let mut b = a.clone();
        let r = RefSample {
            y: Vector3::new(2e-5, 1e-4, -5e-5),
            yd: Vector3::new(1e-4, 0.0, 2e-4),
            ydd: Vector3::new(-3e-3, 1e-2, 0.0),
            yddd: Vector3::new(0.1, -0.2, 0.05),
        };
        let est = StateEstimate {
            x: Vector3::new(1.9e-5, 1.1e-4, -4e-5),
            xd: Vector3::new(2e-4, -1e-4, 0.0),
            xdd: Vector3::new(0.0, 2e-2, -1e-2),
        };
        for _ in 0..3 {
            let v1 = a.update(1e-3, &r, &est, true).unwrap().v1;
            let w = b.flat_command(1e-3, &r, &est, true).unwrap();
            let v = b.gains().voltage(&w);
            assert!((v - v1).norm() <= 1e-12 * v1.norm(), "{v} vs {v1}");
        }
    }

    #[test]
    fn closed_loop_roots_are_the_plant_poles_and_minus_k_fl() {
        let e = model();
        let g = FlatnessGains::new(&e).unwrap();
        let kfl = [200.0, 200.0, 200.0];
        let cl = eigenvalues(&closed_loop_matrix(&e, &g, kfl)).unwrap();
        let want = error_dynamics_roots(&e, kfl).unwrap();
        assert_eq!(cl.len(), want.len());
        for w in &want {
            let best = cl
                .iter()
                .map(|c| (c - w).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(
                best < 1e-6 * w.norm().max(1.0) + 1e-3,
                "root {w} not in the closed loop"
            );
        }
        assert!(cl.iter().all(|c| c.re < 0.0));
        assert!(FlatnessController::new(g, [200.0, 0.0, 200.0]).is_err());
    }
}
