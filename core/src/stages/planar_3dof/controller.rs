//! The closed-loop task-space controller (the `controller` node's block): PID on the fused
//! pose with paper 000's gains, a filtered derivative and a second-order output low-pass (see
//! `circle_run` for why the low-pass is needed), producing the task-space command; optional
//! servo filters per axis (notches on the output, a low-pass on the measured pose).

use nalgebra::DVector;

use super::model::PlanarError;
use crate::control::lowpass::Lowpass2;
use crate::control::pid::{Pid, PidGains};
use crate::control::servo_filter::ServoFilters;

/// Output limit of the task-space command around zero: ±1 mm / ±1 rad, far outside the
/// stage's workspace, so that only the PPCA clamp in the compensator is ever active.
const TASK_LIMIT: f64 = 1e-3;

/// PID + low-pass on (x, y, θ).
#[derive(Debug, Clone)]
pub struct TaskController {
    pid: Pid,
    lowpass: Lowpass2,
    filters: Option<ServoFilters>,
    dt: f64,
}

impl TaskController {
    /// Controller with `gains` at period `dt` [s] and output low-pass cut-off `lowpass_hz`.
    pub fn new(gains: PidGains, lowpass_hz: f64, dt: f64) -> Result<Self, PlanarError> {
        Ok(TaskController {
            pid: Pid::new(
                gains,
                DVector::from_element(3, -TASK_LIMIT),
                DVector::from_element(3, TASK_LIMIT),
            ),
            lowpass: Lowpass2::new(3, lowpass_hz, dt)?,
            filters: None,
            dt,
        })
    }

    /// Change the gains live (the integrator state is kept).
    pub fn set_gains(&mut self, gains: PidGains) {
        self.pid.gains = gains;
    }

    /// Put servo filters on (x, y, θ) (None = off); they start without a bump.
    pub fn set_filters(&mut self, filters: Option<ServoFilters>) -> Result<(), PlanarError> {
        if let Some(f) = &filters {
            if f.axes() != 3 {
                return Err(PlanarError::Invalid(format!(
                    "servo filters for {} axes on a 3-axis controller",
                    f.axes()
                )));
            }
        }
        self.filters = filters;
        Ok(())
    }

    /// Current gains.
    pub fn gains(&self) -> PidGains {
        self.pid.gains
    }

    /// One period: reference and measured pose → task-space command.
    pub fn update(&mut self, reference: [f64; 3], measured: [f64; 3]) -> [f64; 3] {
        let mut y = measured;
        if let Some(f) = &mut self.filters {
            y = std::array::from_fn(|i| f.sensor(i, measured[i]));
        }
        let e = DVector::from_fn(3, |i, _| reference[i] - y[i]);
        let u = self
            .lowpass
            .update(&self.pid.update(self.dt, &e, &DVector::zeros(3)));
        match &mut self.filters {
            Some(f) => std::array::from_fn(|i| f.output(i, u[i])),
            None => [u[0], u[1], u[2]],
        }
    }
}
