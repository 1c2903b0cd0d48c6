//! The planar controller's limits: what a set-point's task values must pass (inside the hard
//! workspace and the soft limits, reachable by every PPCA through the DLM compensator with a
//! stroke margin), the live check of parameters (hard limits never above the params file's
//! values, gains and servo filters only with the loop model's stability margin), and the clamp
//! of the task command to the hard workspace. The node shell adds the message's finiteness.

use super::planar_loop::PlanarLoop;
use super::reach::within_strokes;
use super::setpoint::Refusal;
use super::soft::SoftLimits;
use super::stability::{check_margin, gain_margin, Tf};
use crate::stages::planar_3dof::compensator::DlmCompensator;
use crate::stages::planar_3dof::setup::{ControllerParams, PlanarSetup};
use crate::stages::planar_3dof::static_calibration::StaticCalibration;

/// Axis names of the task space.
pub const AXES: [&str; 3] = ["x", "y", "theta_z"];

/// Built once at start from the stage model and the params file.
#[derive(Debug, Clone)]
pub struct PlanarLimits {
    comp: DlmCompensator,
    /// The params file's hard limits: max_offset_m [m], max_rotation_rad [rad].
    hardware: (f64, f64),
    servo_bandwidth_hz: f64,
}

impl PlanarLimits {
    /// Limits of the stage `s` with its calibration `cal` and the start-up parameters `file`
    /// (its hardware values); the file's own gains and filters must pass the margin check.
    pub fn new(
        s: &PlanarSetup,
        cal: &StaticCalibration,
        file: &ControllerParams,
    ) -> Result<Self, String> {
        let comp = DlmCompensator::new(s.kin.clone(), s.sim.ppca.closed_loop_stroke_m, Some(cal))
            .map_err(|e| e.to_string())?;
        let l = PlanarLimits {
            comp,
            hardware: (file.max_offset_m, file.max_rotation_rad),
            servo_bandwidth_hz: s.sim.ppca.servo_bandwidth_hz,
        };
        l.gains_ok(file)?;
        Ok(l)
    }

    /// The loop model of `p`'s gains.
    pub fn loop_model(&self, p: &ControllerParams) -> PlanarLoop {
        PlanarLoop {
            kp: p.kp,
            ki: p.ki,
            kd: p.kd,
            derivative_filter_hz: p.derivative_filter_hz,
            output_lowpass_hz: p.output_lowpass_hz,
            rate_hz: p.rate_hz,
            servo_bandwidth_hz: self.servo_bandwidth_hz,
            delay_periods: p.model_delay_periods as usize,
        }
    }

    /// The open loop of each axis: the loop model with that axis's servo filters in series
    /// (a notch or sensor low-pass changes the phase near the crossover, so a filter set is
    /// checked like a gain set).
    fn open_loops(&self, p: &ControllerParams) -> Result<Vec<Tf>, String> {
        let base = self.loop_model(p).open_loop()?;
        let Some(f) = p.servo_filters()? else {
            return Ok(vec![base]);
        };
        Ok((0..f.axes())
            .map(|i| {
                f.sections(i)
                    .into_iter()
                    .fold(base.clone(), |l, (b, a)| l.series(&Tf::biquad(b, a)))
            })
            .collect())
    }

    fn gains_ok(&self, p: &ControllerParams) -> Result<f64, String> {
        let gm = self.loop_model(p).check(p.min_gain_margin)?;
        let mut worst = gm;
        for (i, l) in self.open_loops(p)?.iter().enumerate() {
            let g = check_margin(l, p.min_gain_margin).map_err(|e| {
                format!(
                    "servo filters on {} refused: {e} (planar loop model with the filters in series)",
                    AXES.get(i).unwrap_or(&"?")
                )
            })?;
            worst = worst.min(g);
        }
        Ok(worst)
    }

    /// The live check of `p` against the params file's `file`: hard limits not above the
    /// file's, gains and filters with margin, the margin settings and the model's delay not
    /// weakened below the file's either.
    pub fn live_check(&self, file: &ControllerParams, p: &ControllerParams) -> Result<(), String> {
        let (o, r) = self.hardware;
        if p.max_offset_m > o || p.max_rotation_rad > r {
            return Err(format!(
                "hard limits max_offset_m {:.3e} m / max_rotation_rad {:.3e} rad may not exceed the params file's {o:.3e} m / {r:.3e} rad",
                p.max_offset_m, p.max_rotation_rad
            ));
        }
        let (gm0, d0, sm0, cm0) = (
            file.min_gain_margin,
            file.model_delay_periods,
            file.stroke_margin_m,
            file.command_margin_m,
        );
        if p.min_gain_margin < gm0
            || p.model_delay_periods < d0
            || p.stroke_margin_m < sm0
            || p.command_margin_m < cm0
        {
            return Err(format!(
                "min_gain_margin, model_delay_periods, stroke_margin_m and command_margin_m may not be lowered below the params file's {gm0}, {d0}, {sm0:e}, {cm0:e}"
            ));
        }
        self.gains_ok(p).map(|_| ())
    }

    /// The smallest gain margin over the axes of `p`'s gains and servo filters in the loop
    /// model (0 = unstable).
    pub fn margin(&self, p: &ControllerParams) -> f64 {
        self.open_loops(p).map_or(0.0, |ls| {
            ls.iter().map(gain_margin).fold(f64::INFINITY, f64::min)
        })
    }

    /// Hard workspace: None inside, else the reason.
    pub fn outside(p: &ControllerParams, v: [f64; 3]) -> Option<String> {
        if v[0].hypot(v[1]) > p.max_offset_m || v[2].abs() > p.max_rotation_rad {
            return Some(format!(
                "({:.3e} m, {:.3e} m, {:.3e} rad) is outside the workspace (|xy| ≤ {:.1e} m, |θ| ≤ {:.1e} rad from home)",
                v[0], v[1], v[2], p.max_offset_m, p.max_rotation_rad
            ));
        }
        None
    }

    /// The task set-point `sp` (x [m], y [m], θz [rad] from home), or why it is refused.
    pub fn check_setpoint(&self, p: &ControllerParams, sp: [f64; 3]) -> Result<[f64; 3], Refusal> {
        if let Some(why) = Self::outside(p, sp) {
            return Err(("workspace", format!("set-point rejected: {why}; holding")));
        }
        let soft = SoftLimits::new(
            &AXES,
            &p.soft_min,
            &p.soft_max,
            &[p.max_offset_m, p.max_offset_m, p.max_rotation_rad],
        )
        .and_then(|s| s.check(&sp));
        if let Err(why) = soft {
            return Err(("soft_limit", format!("set-point rejected: {why}; holding")));
        }
        let home = self.comp.working_pose();
        let target = [home[0] + sp[0], home[1] + sp[1], home[2] + sp[2]];
        let q = self
            .comp
            .exact(target)
            .map_err(|e| ("unreachable", format!("set-point rejected: {e}; holding")))?;
        let stroke = self.comp.stroke();
        within_strokes(
            &q.ppca,
            &[0.0; 3],
            &[stroke; 3],
            p.stroke_margin_m,
            &["ppca_1", "ppca_2", "ppca_3"],
        )
        .map_err(|e| {
            (
                "unreachable",
                format!(
                    "set-point rejected: ({:.3e} m, {:.3e} m, {:.3e} rad) {e}; holding",
                    sp[0], sp[1], sp[2]
                ),
            )
        })?;
        Ok(sp)
    }

    /// The task command limited to the hard workspace less `command_margin_m` (radially in x,
    /// y: room for the gain error of the command → pose map and transient overshoot; θ
    /// clamped).
    pub fn clamp_command(p: &ControllerParams, c: [f64; 3]) -> [f64; 3] {
        let r = c[0].hypot(c[1]);
        let limit = p.max_offset_m - p.command_margin_m;
        let s = if r > limit { limit / r } else { 1.0 };
        [
            c[0] * s,
            c[1] * s,
            c[2].clamp(-p.max_rotation_rad, p.max_rotation_rad),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stages::planar_3dof::setup::CALIBRATION_SEED;

    fn limits(p: &ControllerParams) -> PlanarLimits {
        let s = PlanarSetup::embedded().unwrap();
        PlanarLimits::new(&s, &s.calibrate(CALIBRATION_SEED).unwrap(), p).unwrap()
    }

    #[test]
    fn the_issue_s_unreachable_setpoint_is_refused_and_a_near_one_passes() {
        let p = ControllerParams::default();
        let l = limits(&p);
        let r = l.check_setpoint(&p, [63e-6, 63e-6, 2.9e-3]);
        let (kind, why) = r.unwrap_err();
        assert!(
            kind == "unreachable" && why.contains("ppca"),
            "{kind}: {why}"
        );
        assert!(l.check_setpoint(&p, [10e-6, -5e-6, 0.0]).is_ok());
        // Hard limits: not above the file's; gains: the issue's 1e9 refused.
        let rule = |q: &ControllerParams| l.live_check(&p, q);
        assert!(rule(&ControllerParams {
            max_offset_m: 1.0,
            ..p.clone()
        })
        .is_err());
        assert!(rule(&ControllerParams {
            max_offset_m: 50e-6,
            ..p.clone()
        })
        .is_ok());
        assert!(rule(&ControllerParams {
            kp: 1e9,
            ..p.clone()
        })
        .unwrap_err()
        .contains("unstable"));
        assert!(rule(&ControllerParams {
            ki: 1e9,
            ..p.clone()
        })
        .is_err());
        let c = PlanarLimits::clamp_command(&p, [90e-6, 90e-6, -1.0]);
        assert!(
            (c[0].hypot(c[1]) - 85e-6).abs() < 1e-18 && c[2] == -3e-3,
            "{c:?}"
        );
    }

    #[test]
    fn servo_filters_enter_the_live_margin_check() {
        use crate::control::servo_filter::ServoFilterParams;
        let p = ControllerParams::default();
        let l = limits(&p);
        let with = |f: &dyn Fn(&mut ServoFilterParams)| {
            let mut q = p.clone();
            f(&mut q.servo);
            q
        };
        let plain = l.margin(&p);
        // A notch far below the crossover, at the plate modes, and a sensor low-pass at
        // 20 Hz (inside the loop's bandwidth, its lag destabilises the loop).
        let low = with(&|s| s.notch1.frequency_hz = vec![5.0]);
        let plate = with(&|s| s.notch1.frequency_hz = vec![280.0]);
        let lag = with(&|s| s.sensor_lowpass.cutoff_hz = vec![20.0]);
        let (m_low, m_plate, m_lag) = (l.margin(&low), l.margin(&plate), l.margin(&lag));
        println!("model gain margin: plain {plain:.3}, notch 5 Hz {m_low:.3}, notch 280 Hz {m_plate:.3}, sensor low-pass 20 Hz {m_lag:.3}");
        let rule = |q: &ControllerParams| l.live_check(&p, q);
        assert!(rule(&low).is_ok() && rule(&plate).is_ok());
        // Phase lag below a notch lowers the margin (the 280 Hz one, crossover ≈ 30 Hz), the
        // lead above it raises it (the 5 Hz one); the low-pass's lag takes it below 1.2.
        assert!(m_plate < plain && m_low > plain && m_lag < p.min_gain_margin);
        let why = rule(&lag).unwrap_err();
        assert!(why.contains("servo filters on x"), "{why}");
    }
}
