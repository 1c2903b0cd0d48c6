//! The DFM controller's limits: a set-point must be finite, inside ±`max_offset_m` and the
//! soft limits, and leave `stroke_margin_m` of the motion head's ±travel stroke (the stage is
//! 1-DOF: the stroke is the travel of the URDF's two slides); live parameters may lower the
//! hard limit, never raise it above the params file's value, nor weaken the margin settings;
//! live gains need the loop model's stability margin (`super::dfm_loop`). The node shell adds
//! the message's finiteness.

use super::dfm_loop::dfm_loop;
use super::reach::within_strokes;
use super::sampled_loop::SampledLoop;
use super::setpoint::{not_raised, safety_not_lowered, Refusal, SetpointLimits};
use super::soft::SoftLimits;
use crate::control::pid::PidGains;
use crate::stages::dfm_1dof::params::ControllerParams;
use crate::stages::dfm_1dof::DfmSetup;

/// Built once at start from the stage model, the params file and the start-up gains.
#[derive(Debug, Clone)]
pub struct DfmLimits {
    model: SampledLoop,
    /// Motion-head stroke, ± [m].
    travel: f64,
    /// Gains in use when the file gives kp = ki = kd = 0 (Ziegler–Nichols at start-up).
    start_gains: PidGains,
}

impl DfmLimits {
    /// Limits of `s` with the start-up parameters `file` (its hardware values) and the
    /// start-up gains; the file's own gains must pass the margin check.
    pub fn new(
        s: &DfmSetup,
        file: &ControllerParams,
        start_gains: PidGains,
    ) -> Result<Self, String> {
        let model = dfm_loop(s, file.rate_hz)?;
        let l = DfmLimits {
            model,
            travel: s.model.travel,
            start_gains,
        };
        if file.max_offset_m > l.travel {
            return Err(format!(
                "max_offset_m {:.3e} m is beyond the stage's ±{:.3e} m travel",
                file.max_offset_m, l.travel
            ));
        }
        l.check_gains(file)?;
        Ok(l)
    }

    /// The gains `p` asks for: its own, or the start-up ones when it gives none.
    pub fn gains(&self, p: &ControllerParams) -> PidGains {
        if p.kp == 0.0 && p.ki == 0.0 && p.kd == 0.0 {
            self.start_gains
        } else {
            PidGains {
                kp: p.kp,
                ki: p.ki,
                kd: p.kd,
                derivative_filter_s: 0.0,
            }
        }
    }

    fn check_gains(&self, p: &ControllerParams) -> Result<f64, String> {
        self.model.check(
            &self.gains(p),
            p.assumed_delay_periods as usize,
            p.min_gain_margin,
        )
    }

    /// The gain margin of `p`'s gains in the loop model (0 = unstable).
    pub fn margin(&self, p: &ControllerParams) -> f64 {
        self.model
            .gain_margin(&self.gains(p), p.assumed_delay_periods as usize)
    }

    /// The live check of `p` against the params file's values `file`.
    pub fn live_check(&self, file: &ControllerParams, p: &ControllerParams) -> Result<(), String> {
        not_raised(&[("max_offset_m", p.max_offset_m, file.max_offset_m)])?;
        let safety = |c: &ControllerParams| {
            [
                c.min_gain_margin,
                c.assumed_delay_periods.into(),
                c.stroke_margin_m,
            ]
        };
        safety_not_lowered(safety(p), safety(file))?;
        self.check_gains(p).map(|_| ())
    }

    /// Hard limit on the measured head position `x` [m]: None inside, else the reason.
    pub fn outside(p: &ControllerParams, x: f64) -> Option<String> {
        (x.abs() > p.max_offset_m).then(|| {
            format!(
                "x = {x:.4e} m is outside ±max_offset_m {:.3e} m",
                p.max_offset_m
            )
        })
    }

    /// The set-point `x` [m], or why it is refused.
    pub fn check_setpoint(&self, p: &ControllerParams, x: f64) -> Result<f64, Refusal> {
        let soft = SoftLimits::new(&["x"], &[p.soft_min], &[p.soft_max], &[p.max_offset_m])
            .map_err(|e| ("soft_limit", e))?;
        let limits = SetpointLimits {
            hard_lo: vec![-p.max_offset_m],
            hard_hi: vec![p.max_offset_m],
            soft,
        };
        let t = self.travel;
        let reach = |v: &[f64]| within_strokes(v, &[-t], &[t], p.stroke_margin_m, &["motion_head"]);
        limits.check(&[x], reach)?;
        Ok(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hostile_gains_hard_limits_and_the_stroke_edge_are_refused() {
        use crate::stages::contract::Stage;
        let s = crate::stages::dfm_1dof::Dfm1dof::embedded().unwrap();
        let p = ControllerParams::default();
        let zn = PidGains {
            kp: 867.0,
            ki: 12126.0,
            kd: 15.5,
            derivative_filter_s: 1.8e-3,
        };
        let l = DfmLimits::new(&s, &p, zn).unwrap();
        assert!((l.check_setpoint(&p, 1e-3).unwrap() - 1e-3).abs() < 1e-18);
        // Inside ±10 mm but within the 0.25 mm stroke margin: unreachable.
        assert_eq!(l.check_setpoint(&p, 9.9e-3).unwrap_err().0, "unreachable");
        assert_eq!(l.check_setpoint(&p, 20e-3).unwrap_err().0, "workspace");
        let rule = |q: &ControllerParams| l.live_check(&p, q);
        let with = |f: &dyn Fn(&mut ControllerParams)| {
            let mut q = p.clone();
            f(&mut q);
            rule(&q)
        };
        assert!(with(&|q| q.max_offset_m = 1.0)
            .unwrap_err()
            .contains("max_offset_m"));
        assert!(with(&|q| q.max_offset_m = 5e-3).is_ok());
        assert!(with(&|q| q.kp = 1e9).unwrap_err().contains("unstable"));
        assert!(with(&|q| q.ki = 1e9).is_err());
        assert!(with(&|q| q.min_gain_margin = 1.0).is_err());
        // A live change that gives no gains keeps the start-up ones, which pass.
        assert!(with(&|q| q.slew_rate = 0.01).is_ok());
    }
}
