//! The tripod's law on the [`Motion`](crate::limits::motion::Motion) step: paper 001's
//! flatness feedforward/feedback (Eqs. 32–33) on the fused state, on the slew-limited target
//! passed through the C³ smoother (the law needs y⃛_ref), giving the flat command the
//! `kinematics` node inverts. The safe state is the rest command (0 V on every APA) with the
//! law and the smoother reset. The integral is frozen while the APA driver clamps, and that
//! clamp is what the saturation guard counts.

use nalgebra::Vector3;

use crate::limits::motion::Law;
use crate::limits::tripod::TripodLimits;
use crate::stages::tripod_3axis::flatness::{FlatnessController, FlatnessGains, StateEstimate};
use crate::stages::tripod_3axis::params::ControllerParams;
use crate::stages::tripod_3axis::reference::{C3Smoother, RefSample};
use crate::stages::tripod_3axis::TripodError;

/// The tripod controller's law: params, the flatness law and its reference smoother.
#[derive(Debug, Clone)]
pub struct TripodLaw {
    p: ControllerParams,
    gains: FlatnessGains,
    ctrl: FlatnessController,
    smoother: C3Smoother,
    /// This period's smoothed reference (z [m], θx, θy [rad] and three derivatives).
    r: RefSample,
    /// Whether the APA driver reports a clamped voltage: the integral then holds
    /// (anti-windup).
    pub actuators_clamped: bool,
}

impl TripodLaw {
    /// A fresh law (integral zero, smoother at rest) with `gains` and params `p`.
    pub fn new(gains: FlatnessGains, p: &ControllerParams) -> Result<Self, TripodError> {
        Ok(TripodLaw {
            p: p.clone(),
            gains,
            ctrl: FlatnessController::new(gains, p.node_k_fl_per_s)?,
            smoother: C3Smoother::new(p.reference_smoother_hz, 1.0 / p.rate_hz)?,
            r: RefSample::default(),
            actuators_clamped: false,
        })
    }

    /// Take `np` live: the law with its new K_fl starts afresh; the smoother keeps its state,
    /// so the reference goes on from where it is.
    pub fn retune(&mut self, np: &ControllerParams) -> Result<(), TripodError> {
        self.ctrl = FlatnessController::new(self.gains, np.node_k_fl_per_s)?;
        self.p = np.clone();
        Ok(())
    }
}

impl Law for TripodLaw {
    type Measured = StateEstimate;
    type Command = RefSample;

    fn pose(&self, e: &StateEstimate) -> Vec<f64> {
        e.x.iter().copied().collect()
    }

    fn reference(&mut self, slewed: &[f64], _dt: f64) -> Vec<f64> {
        self.r = self
            .smoother
            .update(&Vector3::new(slewed[0], slewed[1], slewed[2]));
        self.r.y.iter().copied().collect()
    }

    fn outside(&self, y: &[f64]) -> Option<String> {
        TripodLimits::outside(&self.p, &[y[0], y[1], y[2]])
    }

    fn safe(&self) -> RefSample {
        RefSample::default()
    }

    fn update(&mut self, _r: &[f64], e: &StateEstimate, dt: f64) -> Result<RefSample, String> {
        self.ctrl
            .flat_command(dt, &self.r, e, !self.actuators_clamped)
            .map_err(|err| err.to_string())
    }

    fn saturated(&self) -> bool {
        self.actuators_clamped
    }

    fn reset(&mut self) -> Result<(), String> {
        let clamped = self.actuators_clamped;
        *self = TripodLaw::new(self.gains, &self.p).map_err(|e| e.to_string())?;
        self.actuators_clamped = clamped;
        Ok(())
    }
}
