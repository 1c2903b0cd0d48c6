//! The tripod controller's limits: a set-point must be finite, inside the workspace box
//! (`workspace_min` … `workspace_max`, the hard limits; the tripod has no separate soft
//! limits) and held at rest with every APA `stroke_margin_m` inside its stroke
//! (`flexstage_core::limits::tripod_reach`); live parameters may shrink the box, never widen it
//! beyond the params file's, nor weaken the margin settings; live K_fl needs the flatness
//! loop model's gain margin (`super::tripod_loop`). The node shell adds the message's
//! finiteness.

use super::setpoint::{
    guard_not_weakened, not_raised, safety_not_lowered, GuardSettings, Refusal, SetpointLimits,
};
use super::soft::SoftLimits;
use super::tripod_loop::check_k_fl;
use super::tripod_reach::TripodReach;
use crate::stages::tripod_3axis::electromech::ElectromechModel;
use crate::stages::tripod_3axis::params::ControllerParams;
use crate::stages::tripod_3axis::TripodSetup;

/// Axis names of the limits and the `on_target` statuses.
pub const AXIS_NAMES: [&str; 3] = ["z", "theta_x", "theta_y"];

/// Built once at start from the stage model and the params file.
#[derive(Debug, Clone)]
pub struct TripodLimits {
    model: ElectromechModel,
    reach: TripodReach,
}

impl TripodLimits {
    /// Limits of `s` with the start-up parameters `file` (its hardware values); the file's own
    /// K_fl must pass the margin check.
    pub fn new(s: &TripodSetup, file: &ControllerParams) -> Result<Self, String> {
        let l = TripodLimits {
            model: s.model.clone(),
            reach: TripodReach::new(&s.model, &s.params.apa_driver)?,
        };
        l.margin(file)?;
        Ok(l)
    }

    /// The gain margin of `p`'s K_fl in the loop model, or why it is refused.
    pub fn margin(&self, p: &ControllerParams) -> Result<f64, String> {
        check_k_fl(
            &self.model,
            p.node_k_fl_per_s,
            p.rate_hz,
            p.assumed_delay_periods as usize,
            p.min_gain_margin,
        )
    }

    /// The live check of `p` against the params file's values `file`.
    pub fn live_check(&self, file: &ControllerParams, p: &ControllerParams) -> Result<(), String> {
        for i in 0..3 {
            let name = AXIS_NAMES[i];
            not_raised(&[
                (
                    &format!("workspace_max[{name}]"),
                    p.workspace_max[i],
                    file.workspace_max[i],
                ),
                (
                    &format!("-workspace_min[{name}]"),
                    -p.workspace_min[i],
                    -file.workspace_min[i],
                ),
            ])?;
        }
        let safety = |c: &ControllerParams| {
            [
                c.min_gain_margin,
                c.assumed_delay_periods.into(),
                c.stroke_margin_m,
            ]
        };
        safety_not_lowered(safety(p), safety(file))?;
        fn guard(c: &ControllerParams) -> GuardSettings<'_> {
            GuardSettings {
                divergence_error: &c.divergence_error,
                divergence_periods: c.divergence_periods,
                saturation_error: &c.saturation_error,
                saturation_periods: c.saturation_periods,
            }
        }
        guard_not_weakened(&AXIS_NAMES, guard(p), guard(file))?;
        self.margin(p).map(|_| ())
    }

    /// Hard limit on the estimated pose `y`: None inside the workspace box, else the reason.
    pub fn outside(p: &ControllerParams, y: &[f64; 3]) -> Option<String> {
        (0..3)
            .find(|&i| !(p.workspace_min[i]..=p.workspace_max[i]).contains(&y[i]))
            .map(|i| {
                format!(
                    "{} = {:.4e} is outside the workspace [{:.3e}, {:.3e}]",
                    AXIS_NAMES[i], y[i], p.workspace_min[i], p.workspace_max[i]
                )
            })
    }

    /// The set-point `v` (z [m], θx [rad], θy [rad]), or why it is refused.
    pub fn check_setpoint(&self, p: &ControllerParams, v: [f64; 3]) -> Result<[f64; 3], Refusal> {
        let hard: Vec<f64> = (0..3)
            .map(|i| p.workspace_min[i].abs().max(p.workspace_max[i].abs()))
            .collect();
        let soft = SoftLimits::new(&AXIS_NAMES, &p.workspace_min, &p.workspace_max, &hard)
            .map_err(|e| ("soft_limit", e))?;
        let limits = SetpointLimits {
            hard_lo: p.workspace_min.to_vec(),
            hard_hi: p.workspace_max.to_vec(),
            soft,
        };
        let reach = |v: &[f64]| self.reach.check(v, p.stroke_margin_m);
        limits.check(&v, reach)?;
        Ok(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stages::contract::Stage;

    #[test]
    fn hostile_k_fl_a_widened_box_and_set_points_beyond_the_strokes_are_refused() {
        let s = crate::stages::tripod_3axis::Tripod3axis::embedded().unwrap();
        let p = ControllerParams::default();
        let l = TripodLimits::new(&s, &p).unwrap();
        let v = l.check_setpoint(&p, [20e-6, 50e-6, -50e-6]).unwrap();
        assert!((v[0] - 20e-6).abs() < 1e-15 && (v[1] - 50e-6).abs() < 1e-12);
        // Inside the box (z ≤ 80 µm) but beyond the APAs' 150 V: unreachable.
        let (kind, why) = l.check_setpoint(&p, [75e-6, 0.0, 0.0]).unwrap_err();
        assert!(kind == "unreachable" && why.contains("apa_"), "{why}");
        assert_eq!(
            l.check_setpoint(&p, [90e-6, 0.0, 0.0]).unwrap_err().0,
            "workspace"
        );
        assert_eq!(
            l.check_setpoint(&p, [f64::NAN, 0.0, 0.0]).unwrap_err().0,
            "non_finite"
        );
        let rule = |q: &ControllerParams| l.live_check(&p, q);
        let with = |f: &dyn Fn(&mut ControllerParams)| {
            let mut q = p.clone();
            f(&mut q);
            rule(&q)
        };
        let e = with(&|q| q.workspace_max = [1.0; 3]).unwrap_err();
        assert!(
            e.contains("workspace_max") && e.contains("may not exceed"),
            "{e}"
        );
        assert!(with(&|q| q.workspace_min[0] = -1.0).is_err());
        assert!(with(&|q| q.workspace_max = [50e-6, 0.5e-3, 0.5e-3]).is_ok());
        assert!(with(&|q| q.node_k_fl_per_s = [1e9; 3])
            .unwrap_err()
            .contains("unstable"));
        // ė = −K_fl·e with 10 periods of delay and the hold's half period: the ultimate K_fl
        // is about π/(2·τ) with τ = 10.5 ms, 149.6 1/s, so 25 1/s keeps a margin of ≈ 5.98.
        let gm = l.margin(&p).unwrap();
        let want = std::f64::consts::PI / (2.0 * 10.5e-3) / 25.0;
        assert!((gm / want - 1.0).abs() < 0.01, "{gm} vs {want}");
        // 130 1/s is stable but under the required 1.2; 150 1/s is past the ultimate gain.
        let e = with(&|q| q.node_k_fl_per_s = [130.0, 25.0, 25.0]).unwrap_err();
        assert!(e.contains("below the required"), "{e}");
        let e = with(&|q| q.node_k_fl_per_s = [150.0, 25.0, 25.0]).unwrap_err();
        assert!(e.contains("unstable"), "{e}");
        assert!(with(&|q| q.min_gain_margin = 1.0).is_err());
        assert!(with(&|q| q.stroke_margin_m = 0.0).is_err());
        assert!(with(&|q| q.slew_rate = [1e-3, 1e-2, 1e-2]).is_ok());
        // The guards may trip sooner, never later.
        let e = with(&|q| q.saturation_periods = 201).unwrap_err();
        assert!(
            e.contains("saturation_periods") && e.contains("weaken"),
            "{e}"
        );
        assert!(with(&|q| q.divergence_periods = 101).is_err());
        let e = with(&|q| q.divergence_error[2] = 0.31e-3).unwrap_err();
        assert!(e.contains("divergence_error[theta_y]"), "{e}");
        assert!(with(&|q| q.saturation_error[0] = 3e-6).is_err());
        assert!(with(&|q| q.saturation_periods = 50).is_ok());
    }
}
