//! The planar stage's law on the [`Motion`](crate::limits::motion::Motion) step: paper 000's
//! PID (with its servo filters) on the fused pose, or in `semi_closed` mode the set-point
//! passed through; the safe state is home (a zero command) with the PID reset; the command is
//! limited to the hard workspace less `command_margin_m` ([`PlanarLimits::clamp_command`]).

use crate::control::pid::PidGains;
use crate::limits::motion::Law;
use crate::limits::planar::PlanarLimits;
use crate::stages::planar_3dof::controller::TaskController;
use crate::stages::planar_3dof::setup::ControllerParams;

/// The PID gains of `p`; the derivative filter's time constant is 1/(2π·f) [s] of its
/// `derivative_filter_hz`.
pub fn gains(p: &ControllerParams) -> PidGains {
    PidGains {
        kp: p.kp,
        ki: p.ki,
        kd: p.kd,
        derivative_filter_s: 1.0 / (2.0 * std::f64::consts::PI * p.derivative_filter_hz),
    }
}

/// The planar controller's law: params, period and PID state.
#[derive(Debug, Clone)]
pub struct PlanarLaw {
    p: ControllerParams,
    dt: f64,
    ctrl: TaskController,
}

fn controller(p: &ControllerParams, dt: f64) -> Result<TaskController, String> {
    let mut c =
        TaskController::new(gains(p), p.output_lowpass_hz, dt).map_err(|e| e.to_string())?;
    c.set_filters(p.servo_filters()?)
        .map_err(|e| e.to_string())?;
    Ok(c)
}

fn axes3(v: &[f64]) -> [f64; 3] {
    std::array::from_fn(|i| v[i])
}

impl PlanarLaw {
    /// A fresh law (PID reset, `p`'s servo filters on) at period `dt` [s].
    pub fn new(p: &ControllerParams, dt: f64) -> Result<Self, String> {
        Ok(PlanarLaw {
            p: p.clone(),
            dt,
            ctrl: controller(p, dt)?,
        })
    }

    /// Take `np` live: new gains keep the PID's state; the servo filters are rebuilt only if
    /// they changed (preset on their first sample: no bump). Returns whether they were.
    pub fn retune(&mut self, np: &ControllerParams) -> Result<bool, String> {
        self.ctrl.set_gains(gains(np));
        let rebuilt = np.servo != self.p.servo;
        if rebuilt {
            self.ctrl
                .set_filters(np.servo_filters()?)
                .map_err(|e| e.to_string())?;
        }
        self.p = np.clone();
        Ok(rebuilt)
    }
}

impl Law for PlanarLaw {
    type Measured = [f64; 3];
    type Command = [f64; 3];

    fn pose(&self, m: &[f64; 3]) -> Vec<f64> {
        m.to_vec()
    }

    fn outside(&self, y: &[f64]) -> Option<String> {
        PlanarLimits::outside(&self.p, axes3(y))
    }

    fn safe(&self) -> [f64; 3] {
        [0.0; 3]
    }

    fn open_loop(&self, reference: &[f64]) -> Option<[f64; 3]> {
        (self.p.mode == "semi_closed").then(|| axes3(reference))
    }

    fn update(&mut self, reference: &[f64], y: &[f64; 3], _dt: f64) -> Result<[f64; 3], String> {
        Ok(self.ctrl.update(axes3(reference), *y))
    }

    fn clamp(&mut self, c: &[f64; 3]) -> Option<[f64; 3]> {
        Some(PlanarLimits::clamp_command(&self.p, *c)).filter(|l| l != c)
    }

    fn reset(&mut self) -> Result<(), String> {
        self.ctrl = controller(&self.p, self.dt)?;
        Ok(())
    }
}
