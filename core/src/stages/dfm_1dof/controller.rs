//! The DS1104 position loop: references, the setpoint guard and the controller (core PID,
//! optionally with inverse-model feedforward). The controller's output is a force [N]; the
//! loop converts it to GUI volts through the nominal chain gain, as the paper's model did
//! ("proper care has been taken to add all these gains").

use nalgebra::DVector;

use super::feedforward::InverseModelFeedforward;
pub use super::reference::{Reference, Sine, Step};
use super::DfmError;
use crate::control::pid::{Pid, PidGains};

/// Reject a setpoint beyond ±`travel` [m] with a message naming it.
pub fn check_setpoint(what: &str, r: f64, travel: f64) -> Result<(), DfmError> {
    if !r.is_finite() || r.abs() > travel {
        return Err(DfmError::BeyondTravel {
            what: what.into(),
            value_mm: r * 1e3,
            limit_mm: travel * 1e3,
        });
    }
    Ok(())
}

/// Position controller: PID on e = r − y (core [`Pid`], output clamped to the amplifier's
/// force range with conditional-integration anti-windup), plus optional feedforward.
#[derive(Debug, Clone)]
pub struct DfmController {
    pid: Pid,
    feedforward: Option<InverseModelFeedforward>,
    ts: f64,
    travel: f64,
    e: DVector<f64>,
    ff: DVector<f64>,
    clamped_samples: u64,
}

impl DfmController {
    /// A PID with `gains` [N/m, N/(m·s), N·s/m], sample time `ts` [s], output limit
    /// ±`max_force` [N] and setpoint guard ±`travel` [m].
    pub fn pid(gains: PidGains, ts: f64, max_force: f64, travel: f64) -> Self {
        DfmController {
            pid: Pid::new(
                gains,
                DVector::from_element(1, -max_force),
                DVector::from_element(1, max_force),
            ),
            feedforward: None,
            ts,
            travel,
            e: DVector::zeros(1),
            ff: DVector::zeros(1),
            clamped_samples: 0,
        }
    }

    /// Add inverse-model feedforward.
    pub fn with_feedforward(mut self, ff: InverseModelFeedforward) -> Self {
        self.feedforward = Some(ff);
        self
    }

    /// The PID gains.
    pub fn gains(&self) -> PidGains {
        self.pid.gains
    }

    /// Samples in which the setpoint had to be clamped to the travel.
    pub fn clamped_samples(&self) -> u64 {
        self.clamped_samples
    }

    /// One sample at time `t` [s] with encoder reading `y` [m] → force command [N]. A
    /// reference beyond the travel is clamped to it (and counted), so a live setpoint stream
    /// can never drive the head into the end of its travel.
    pub fn update(&mut self, t: f64, reference: &dyn Reference, y: f64) -> f64 {
        let raw = reference.r(t);
        let r = raw.clamp(-self.travel, self.travel);
        if r != raw {
            self.clamped_samples += 1;
        }
        self.e[0] = r - y;
        self.ff[0] = match &self.feedforward {
            Some(f) if r == raw => f.force(reference, t),
            // While clamped the reference's derivatives do not describe the clamped path.
            Some(f) => f.model.a0 * r / f.model.b,
            None => 0.0,
        };
        self.pid.update(self.ts, &self.e, &self.ff)[0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn setpoint_beyond_travel_is_rejected_with_the_numbers_or_clamped() {
        let e = check_setpoint("setpoint", 0.012, 0.010)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("12.000 mm") && e.contains("±10.000 mm") && e.contains("travel"),
            "{e}"
        );
        assert!(check_setpoint("setpoint", -0.0099, 0.010).is_ok());
        let g = PidGains {
            kp: 1.0,
            ki: 0.0,
            kd: 0.0,
            derivative_filter_s: 0.0,
        };
        let mut c = DfmController::pid(g, 1e-4, 100.0, 0.010);
        let u = c.update(0.0, &Step(0.05), 0.0);
        assert!((u - 0.010).abs() < 1e-15 && c.clamped_samples() == 1);
    }
}
