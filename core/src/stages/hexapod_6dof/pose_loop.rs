//! The hexapod's outer pose loop on the [`Motion`](crate::limits::motion::Motion) step: the
//! pose command is the reference plus the integral of the probe-measured pose error,
//! Δ_cmd = Δ_ref + k_i·∫(Δ_ref − Δ_meas) dt (`pose_gain_per_s` [1/s]); with
//! `coarse_correction` the coarse axis' measured error is subtracted from the translation
//! reference (the fine-feed correction of paper 002 Sec. 7). The integral is bounded by the
//! workspace (anti-windup) and holds while the command is clamped to the legs' strokes less
//! `travel_margin_pa`; a stale pose freezes it and the command follows the reference. The
//! safe state is the home command (every leg at its operating pressure), integral reset. The
//! saturation guard counts the clamp and a leg whose pressure demand sits at the end of its
//! range in `hydraulic_valve_driver` (its own loop then has no authority left).

use nalgebra::Vector6;

use crate::limits::hexapod::{workspace, HexapodLimits};
use crate::limits::motion::Law;
use crate::stages::hexapod_6dof::params::ControllerParams;

/// The pose loop: params, the legs' limits, the integral and this period's target.
#[derive(Debug, Clone)]
pub struct PoseLoop<'a> {
    limits: &'a HexapodLimits,
    p: ControllerParams,
    /// ∫ k_i·(Δ_ref − Δ_meas) dt [m, rad].
    integral: Vector6<f64>,
    /// The integral at the start of the period (restored when the command clamps).
    before: Vector6<f64>,
    /// This period's reference with the coarse correction [m, rad].
    target: Vector6<f64>,
    /// The coarse axis' measured error (x, y, z [m]; rotations 0).
    pub coarse: Vector6<f64>,
    /// Whether the valve driver reports a leg clamped (its reference to the stroke, or its
    /// pressure demand at 0 or p_max).
    pub legs_clamped: bool,
}

impl<'a> PoseLoop<'a> {
    /// At home with the integral zero.
    pub fn new(limits: &'a HexapodLimits, p: &ControllerParams) -> Self {
        PoseLoop {
            limits,
            p: p.clone(),
            integral: Vector6::zeros(),
            before: Vector6::zeros(),
            target: Vector6::zeros(),
            coarse: Vector6::zeros(),
            legs_clamped: false,
        }
    }

    /// Take `np` live (the integral is kept).
    pub fn retune(&mut self, np: &ControllerParams) {
        self.p = np.clone();
    }

    fn command(&self) -> Vector6<f64> {
        self.target + self.integral
    }
}

impl Law for PoseLoop<'_> {
    type Measured = Vector6<f64>;
    type Command = Vector6<f64>;

    fn pose(&self, y: &Vector6<f64>) -> Vec<f64> {
        y.iter().copied().collect()
    }

    fn reference(&mut self, slewed: &[f64], _dt: f64) -> Vec<f64> {
        self.before = self.integral;
        let r = Vector6::from_row_slice(slewed);
        self.target = if self.p.coarse_correction {
            r - self.coarse
        } else {
            r
        };
        slewed.to_vec()
    }

    fn outside(&self, y: &[f64]) -> Option<String> {
        // A NaN pose is fusion's flag for a probe out of its range: the platform left the
        // probes' range, so home (inside it) is where the readings come back.
        match y.iter().all(|v| v.is_finite()) {
            true => HexapodLimits::outside(&self.p, &std::array::from_fn(|i| y[i])),
            false => Some("not measurable (a probe out of its range)".into()),
        }
    }

    fn safe(&self) -> Vector6<f64> {
        Vector6::zeros()
    }

    fn update(&mut self, _r: &[f64], y: &Vector6<f64>, dt: f64) -> Result<Vector6<f64>, String> {
        self.integral += (self.target - y) * (self.p.pose_gain_per_s * dt);
        // Anti-windup: the correction never exceeds the workspace itself.
        let (lo, hi) = workspace(&self.p);
        for i in 0..6 {
            self.integral[i] = self.integral[i].clamp(lo[i], hi[i]);
        }
        Ok(self.command())
    }

    fn stale(&mut self, _r: &[f64]) -> Option<Vector6<f64>> {
        Some(self.command())
    }

    fn clamp(&mut self, c: &Vector6<f64>) -> Option<Vector6<f64>> {
        let limited = self
            .limits
            .clamp_command(&self.p, &std::array::from_fn(|i| c[i]))?;
        // Clamped: the integral holds (it would only wind up against the stroke's end).
        self.integral = self.before;
        Some(Vector6::from(limited))
    }

    fn saturated(&self) -> bool {
        self.legs_clamped
    }

    fn reset(&mut self) -> Result<(), String> {
        self.integral = Vector6::zeros();
        Ok(())
    }
}
