//! The planar stage's (paper 000) task-space loop as a sampled SISO model per axis, for the
//! gain check of the `controller` node: the PID of `control::pid`, the second-order output
//! low-pass, each PPCA's semi-closed SGS servo (designed as a first-order loop at
//! `servo_bandwidth_hz`, `actuator::ppca`), and the node chain's transport delay. The DLM
//! compensator inverts the calibrated static kinematics, so the static gain from task command
//! to measured pose is 1 on every axis; the plate's modes (≈ 280 Hz) lie above the output
//! low-pass and are left out — the model is the loop the gains act on, not the structure.

use super::stability::{check_margin, gain_margin, Tf};
use crate::control::lowpass::Lowpass2;

/// What the planar loop model needs (from the controller's and the PPCA's parameters).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarLoop {
    /// Proportional gain [m/m].
    pub kp: f64,
    /// Integral gain [1/s].
    pub ki: f64,
    /// Derivative gain [s].
    pub kd: f64,
    /// Derivative filter cut-off [Hz].
    pub derivative_filter_hz: f64,
    /// Output low-pass cut-off [Hz].
    pub output_lowpass_hz: f64,
    /// Control rate [Hz].
    pub rate_hz: f64,
    /// PPCA servo bandwidth [Hz].
    pub servo_bandwidth_hz: f64,
    /// Transport delay of the node chain, controller → kinematics → driver → stage → fusion →
    /// controller [periods].
    pub delay_periods: usize,
}

impl PlanarLoop {
    /// The open loop L(q) of one axis.
    pub fn open_loop(&self) -> Result<Tf, String> {
        let dt = 1.0 / self.rate_hz;
        let tau = 1.0 / (2.0 * std::f64::consts::PI * self.derivative_filter_hz);
        let lp = Lowpass2::new(1, self.output_lowpass_hz, dt).map_err(|e| e.to_string())?;
        let (b, a) = lp.coefficients();
        Ok(Tf::pid(self.kp, self.ki, self.kd, tau, dt)
            .series(&Tf::biquad(b, a))
            .series(&Tf::first_order(self.servo_bandwidth_hz, dt))
            .series(&Tf::delay(self.delay_periods.min(1000))))
    }

    /// The loop's gain margin [-] (0 = unstable).
    pub fn gain_margin(&self) -> Result<f64, String> {
        Ok(gain_margin(&self.open_loop()?))
    }

    /// Ok(gain margin) if the loop is stable with at least `min_gain_margin`, else the reason.
    pub fn check(&self, min_gain_margin: f64) -> Result<f64, String> {
        check_margin(&self.open_loop()?, min_gain_margin).map_err(|e| {
            format!(
                "kp {} ki {} kd {} refused: {e} (planar loop model: PID, {} Hz low-pass, {} Hz PPCA servo, {} periods delay)",
                self.kp, self.ki, self.kd, self.output_lowpass_hz, self.servo_bandwidth_hz, self.delay_periods
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper() -> PlanarLoop {
        PlanarLoop {
            kp: 1.2,
            ki: 100.0,
            kd: 0.005,
            derivative_filter_hz: 30.0,
            output_lowpass_hz: 40.0,
            rate_hz: 1240.0,
            servo_bandwidth_hz: 200.0,
            delay_periods: 2,
        }
    }

    #[test]
    fn paper_gains_have_margin_and_the_hostile_gains_are_unstable() {
        // The model's figures (printed with --nocapture): gain margin against the delay.
        for d in 0..5 {
            let g = PlanarLoop {
                delay_periods: d,
                ..paper()
            }
            .gain_margin()
            .unwrap();
            println!(
                "paper 000 gains, delay {d} periods: gain margin {g:.3} ({:.1} dB)",
                20.0 * g.log10()
            );
        }
        // At the node chain's 2 periods the paper's gains are stable with little room: a
        // 10 × kp, kd = 1 s or the 1e9 gains are not.
        let gm = paper().gain_margin().unwrap();
        assert!(gm > 1.2 && gm < 2.0, "{gm}");
        for (kp, ki, kd) in [
            (1e9, 100.0, 0.005),
            (1.2, 1e9, 0.005),
            (1.2, 100.0, 1.0),
            (12.0, 100.0, 0.005),
        ] {
            let l = PlanarLoop {
                kp,
                ki,
                kd,
                ..paper()
            };
            assert!(l.check(1.2).is_err(), "kp {kp} ki {ki} kd {kd} accepted");
        }
        // The live sequence of tests/peer/planar_peer.py (one gain at a time to zero and
        // back) stays stable with margin at every step.
        let steps = [
            (0.0, 100.0, 0.005),
            (0.0, 0.0, 0.005),
            (0.0, 0.0, 0.0),
            (1.2, 0.0, 0.0),
            (1.2, 100.0, 0.0),
        ];
        for (kp, ki, kd) in steps {
            let l = PlanarLoop {
                kp,
                ki,
                kd,
                ..paper()
            };
            assert!(l.check(1.2).is_ok(), "{:?}", l.check(1.2));
        }
    }
}
