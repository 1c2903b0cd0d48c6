//! The hexapod controller's limits: a set-point must be finite, inside the workspace box
//! (±`max_translation_m`, ±`max_rotation_rad` from home, the hard limits; the hexapod has no
//! separate soft limits) and held with every leg `travel_margin_pa`·k_p inside its stroke
//! (`super::hexapod_reach`); live parameters may shrink the box, never widen it beyond the
//! params file's, nor weaken the margin settings, nor change what the other nodes built their
//! loops from at start; a live `pose_gain_per_s` needs the loop model's gain margin
//! (`super::hexapod_loop`). An accepted set-point keeps the model's margin inside the box
//! (`super::hexapod_margin`: the loop's overshoot and the probe noise), so that the measured
//! pose stays inside it; the pose command is clamped to the legs' usable strokes. The node
//! shell adds the message's finiteness.

use nalgebra::Matrix6;

use super::hexapod_loop::{HexapodLoop, LEG_HOPS};
use super::hexapod_margin::{noise_band, overshoot};
use super::hexapod_reach::HexapodReach;
use super::setpoint::{
    guard_not_weakened, not_lowered, not_raised, GuardSettings, Refusal, SetpointLimits,
};
use super::soft::SoftLimits;
use crate::stages::hexapod_6dof::params::ControllerParams;
use crate::stages::hexapod_6dof::plant::PROBE_ADC_BITS;
use crate::stages::hexapod_6dof::HexapodSetup;

/// Axis names of the limits and the `on_target` statuses.
pub const AXIS_NAMES: [&str; 6] = ["x", "y", "z", "roll", "pitch", "yaw"];

/// Built once at start from the stage model and the params file.
#[derive(Debug, Clone)]
pub struct HexapodLimits {
    model: HexapodLoop,
    reach: HexapodReach,
    /// The fused pose's probe-noise band per axis [m, rad] (`hexapod_margin::noise_band`).
    noise: [f64; 6],
}

/// The workspace box of `p` [m, rad]: (lower, upper) per axis.
pub fn workspace(p: &ControllerParams) -> ([f64; 6], [f64; 6]) {
    let (t, r) = (p.max_translation_m, p.max_rotation_rad);
    ([-t, -t, -t, -r, -r, -r], [t, t, t, r, r, r])
}

impl HexapodLimits {
    /// Limits of `s` with the start-up parameters `file` (its hardware values); the file's own
    /// `pose_gain_per_s` must pass the margin check.
    pub fn new(s: &HexapodSetup, file: &ControllerParams) -> Result<Self, String> {
        let rm_inv = s
            .rm()
            .try_inverse()
            .unwrap_or_else(|| Matrix6::from_element(f64::INFINITY));
        let sim = &s.params.stage_sim;
        let step = sim.probe_range_m / 2f64.powi(PROBE_ADC_BITS as i32);
        let l = HexapodLimits {
            model: HexapodLoop::new(s, LEG_HOPS)?,
            reach: HexapodReach::new(s, file.bias_pressure_pa)?,
            noise: noise_band(&rm_inv, sim.probe_noise_rms_m, step),
        };
        l.margin(file)?;
        l.setpoint_margin(file)?;
        Ok(l)
    }

    /// How far inside the box an accepted set-point must lie with `p`'s gain, delay and slew
    /// rates [m, rad per axis]: the loop's overshoot of a slewed move across the box plus the
    /// noise band; an error if that leaves no room on an axis.
    pub fn setpoint_margin(&self, p: &ControllerParams) -> Result<[f64; 6], String> {
        let (lo, hi) = workspace(p);
        let delay = p.assumed_delay_periods as usize;
        let mut m = [0.0; 6];
        for i in 0..6 {
            let over = overshoot(
                &self.model,
                p.pose_gain_per_s,
                delay,
                p.slew_rate[i],
                hi[i] - lo[i],
            );
            m[i] = over + self.noise[i];
            if !(m[i].is_finite() && m[i] < hi[i]) {
                return Err(format!(
                    "{}: set-point margin {:.3e} (overshoot {over:.3e}, noise {:.3e}) leaves no room in the workspace ±{:.3e}",
                    AXIS_NAMES[i], m[i], self.noise[i], hi[i]
                ));
            }
        }
        Ok(m)
    }

    /// The pose command `cmd` (from home) clamped so that every leg stays `travel_margin_pa`·k_p
    /// inside its stroke: None if it already does.
    pub fn clamp_command(&self, p: &ControllerParams, cmd: &[f64; 6]) -> Option<[f64; 6]> {
        self.reach.clamp(cmd, p.travel_margin_pa)
    }

    /// The gain margin of `p`'s `pose_gain_per_s` in the loop model, or why it is refused.
    pub fn margin(&self, p: &ControllerParams) -> Result<f64, String> {
        self.model.check(
            p.pose_gain_per_s,
            p.assumed_delay_periods as usize,
            p.min_gain_margin,
        )
    }

    /// The live check of `p` against the params file's values `file`.
    pub fn live_check(&self, file: &ControllerParams, p: &ControllerParams) -> Result<(), String> {
        // The valve driver designed its leg loops, and the kinematics and fusion nodes put
        // home, from the file's values at start: changing them here would change nothing but
        // this node's idea of the loop.
        for (name, new, was) in [
            ("sample_time_s", p.sample_time_s, file.sample_time_s),
            ("crossover_rad_s", p.crossover_rad_s, file.crossover_rad_s),
            (
                "phase_margin_deg",
                p.phase_margin_deg,
                file.phase_margin_deg,
            ),
            (
                "bias_pressure_pa",
                p.bias_pressure_pa,
                file.bias_pressure_pa,
            ),
        ] {
            if new != was {
                return Err(format!(
                    "{name} is fixed at start ({was}): the other nodes built their loops from it"
                ));
            }
        }
        not_raised(&[
            (
                "max_translation_m",
                p.max_translation_m,
                file.max_translation_m,
            ),
            (
                "max_rotation_rad",
                p.max_rotation_rad,
                file.max_rotation_rad,
            ),
        ])?;
        not_lowered(&[
            ("min_gain_margin", p.min_gain_margin, file.min_gain_margin),
            (
                "assumed_delay_periods",
                p.assumed_delay_periods.into(),
                file.assumed_delay_periods.into(),
            ),
            (
                "travel_margin_pa",
                p.travel_margin_pa,
                file.travel_margin_pa,
            ),
        ])?;
        fn guard(c: &ControllerParams) -> GuardSettings<'_> {
            GuardSettings {
                divergence_error: &c.divergence_error,
                divergence_periods: c.divergence_periods,
                saturation_error: &c.saturation_error,
                saturation_periods: c.saturation_periods,
            }
        }
        guard_not_weakened(&AXIS_NAMES, guard(p), guard(file))?;
        self.setpoint_margin(p)?;
        self.margin(p).map(|_| ())
    }

    /// Hard limit on the measured pose `y` (from home): None while every axis is within the
    /// workspace box widened by its `divergence_error` (room for a transient about a
    /// set-point at the box's edge), else the reason.
    pub fn outside(p: &ControllerParams, y: &[f64; 6]) -> Option<String> {
        let (lo, hi) = workspace(p);
        (0..6)
            .find(|&i| {
                let e = p.divergence_error[i];
                !(lo[i] - e..=hi[i] + e).contains(&y[i])
            })
            .map(|i| {
                format!(
                    "{} = {:.4e} is beyond the workspace [{:.3e}, {:.3e}] by more than {:.3e}",
                    AXIS_NAMES[i], y[i], lo[i], hi[i], p.divergence_error[i]
                )
            })
    }

    /// The set-point `v` (x, y, z [m], roll, pitch, yaw [rad] from home), or why it is refused;
    /// `margin` is `setpoint_margin(p)` (kept free inside the box).
    pub fn check_setpoint(
        &self,
        p: &ControllerParams,
        margin: &[f64; 6],
        v: [f64; 6],
    ) -> Result<[f64; 6], Refusal> {
        let (lo, hi) = workspace(p);
        let lo: [f64; 6] = std::array::from_fn(|i| lo[i] + margin[i]);
        let hi: [f64; 6] = std::array::from_fn(|i| hi[i] - margin[i]);
        let soft = SoftLimits::new(&AXIS_NAMES, &lo, &hi, &hi).map_err(|e| ("soft_limit", e))?;
        let limits = SetpointLimits {
            hard_lo: lo.to_vec(),
            hard_hi: hi.to_vec(),
            soft,
        };
        let reach = |v: &[f64]| self.reach.check(v, p.travel_margin_pa);
        limits.check(&v, reach)?;
        Ok(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stages::contract::Stage;

    #[test]
    fn hostile_gains_a_widened_box_and_set_points_beyond_the_legs_are_refused() {
        let s = crate::stages::hexapod_6dof::Hexapod6dof::embedded().unwrap();
        let p = s.params.controller.clone();
        let l = HexapodLimits::new(&s, &p).unwrap();
        let m = l.setpoint_margin(&p).unwrap();
        println!("set-point margin {m:?}, noise band {:?}", l.noise);
        // About a tenth of the box: the integral winds up while the leg loops lag the slewed
        // reference across the box and overshoots by ~0.5 µm, 5 µrad; the probe noise band
        // adds 45-80 nm, 0.4-0.9 µrad.
        for i in 0..6 {
            let (_, hi) = workspace(&p);
            assert!(m[i] > 0.05 * hi[i] && m[i] < 0.15 * hi[i], "{i}: {m:?}");
        }
        let edge = |i: usize, f: f64| {
            let mut v = [0.0; 6];
            v[i] = f * workspace(&p).1[i];
            v
        };
        assert_eq!(
            l.check_setpoint(&p, &m, edge(0, 1.0)).unwrap_err().0,
            "workspace"
        );
        assert!(l.check_setpoint(&p, &m, edge(0, 0.85)).is_ok());
        assert_eq!(
            l.check_setpoint(&p, &m, edge(5, -1.0)).unwrap_err().0,
            "workspace"
        );
        // A faster slew overshoots more: a wider margin.
        let mut fast = p.clone();
        fast.slew_rate = [1.0; 6];
        let mf = l.setpoint_margin(&fast).unwrap();
        assert!(mf[0] > m[0], "{mf:?} vs {m:?}");
        // The command clamp keeps the legs in their usable strokes.
        assert!(l.clamp_command(&p, &edge(2, 0.5)).is_none());
        let c = l.clamp_command(&p, &edge(2, 8.0)).unwrap();
        assert!(c[2] > 0.0 && c[2] < 8.0 * 5e-6);
        let v = l
            .check_setpoint(&p, &m, [1e-6, 0.0, 3e-6, 5e-6, 0.0, 0.0])
            .unwrap();
        assert!((v[2] - 3e-6).abs() < 1e-18);
        // Inside the box and its margin, beyond leg 3 (hexapod_reach's test: pitch and yaw at
        // 50 µrad ask it for 21.97 µm; at 44 µrad with a 4 µm lift, for ≈ 23 µm).
        let (kind, why) = l
            .check_setpoint(&p, &m, [0.0, 0.0, 4e-6, 0.0, 4.4e-5, 4.4e-5])
            .unwrap_err();
        assert!(kind == "unreachable" && why.contains("leg_3"), "{why}");
        let out = l.check_setpoint(&p, &m, [50e-6, 0.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!(out.unwrap_err().0, "workspace");
        let nan = l.check_setpoint(&p, &m, [f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!(nan.unwrap_err().0, "non_finite");
        let with = |f: &dyn Fn(&mut ControllerParams)| {
            let mut q = p.clone();
            f(&mut q);
            l.live_check(&p, &q)
        };
        let e = with(&|q| q.max_translation_m = 1.0).unwrap_err();
        assert!(
            e.contains("max_translation_m") && e.contains("may not exceed"),
            "{e}"
        );
        assert!(with(&|q| q.max_rotation_rad = 1.0).is_err());
        assert!(with(&|q| q.max_translation_m = 2e-6).is_ok());
        // The model's ultimate pose gain at 10 periods is ≈ 9.9 1/s (hexapod_loop's test):
        // 10 1/s is unstable, 9 1/s stable under the required 1.2, 5 1/s accepted.
        let e = with(&|q| q.pose_gain_per_s = 10.0).unwrap_err();
        assert!(e.contains("unstable"), "{e}");
        let e = with(&|q| q.pose_gain_per_s = 9.0).unwrap_err();
        assert!(e.contains("below the required"), "{e}");
        assert!(with(&|q| q.pose_gain_per_s = 5.0).is_ok());
        // The margin of the file's 2 1/s is the ultimate gain over 2.
        let gm = l.margin(&p).unwrap();
        assert!(gm > 4.5 && gm < 5.5, "{gm}");
        assert!(with(&|q| q.min_gain_margin = 1.0).is_err());
        assert!(with(&|q| q.assumed_delay_periods = 0).is_err());
        assert!(with(&|q| q.travel_margin_pa = 0.0).is_err());
        let e = with(&|q| q.crossover_rad_s = 1e6).unwrap_err();
        assert!(e.contains("fixed at start"), "{e}");
        assert!(with(&|q| q.slew_rate = [1e-6; 6]).is_ok());
        // The guards may trip sooner, never later.
        let e = with(&|q| q.saturation_periods = 1001).unwrap_err();
        assert!(
            e.contains("saturation_periods") && e.contains("weaken"),
            "{e}"
        );
        assert!(with(&|q| q.divergence_periods = 201).is_err());
        let e = with(&|q| q.divergence_error[4] = 60e-6).unwrap_err();
        assert!(e.contains("divergence_error[pitch]"), "{e}");
        assert!(with(&|q| q.saturation_error[2] = 2e-6).is_err());
        assert!(with(&|q| q.saturation_periods = 500).is_ok());
        // The guard's hard limit: the box widened by the divergence error.
        let mut y = [0.0; 6];
        y[0] = 9.9e-6;
        assert!(HexapodLimits::outside(&p, &y).is_none());
        y[0] = 10.1e-6;
        assert!(HexapodLimits::outside(&p, &y).unwrap().contains("x ="));
    }
}
