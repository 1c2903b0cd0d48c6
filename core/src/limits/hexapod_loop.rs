//! The hydraulic hexapod's (paper 002) pose loop as a sampled model, for the check of its
//! `controller` node's live `pose_gain_per_s`. One task axis, the pose maps taken as exact (the
//! kinematics map and the probe fusion cancel; what they get wrong is what the integral
//! removes, not what decides stability):
//!
//! - inside, each leg loop as `hydraulic_valve_driver` runs it: the PI of
//!   `leg_control` (K_L, T_i from `valve::design_pi` for Fig. 13's 11 rad/s and 50°) on the
//!   LVDT, the pressure demand held over each period into the valve W1 = 1/(T1²s² + T2·s + 1)
//!   (ZOH, the exact discretisation `valve::ValveHydraulics` steps), the leg's k_p (in K_L), the
//!   LVDT's first-order bandwidth and `leg_hops` periods of node-chain delay in the leg loop
//!   (actuator_state to stage_sim, sensors back);
//! - outside, the controller's integral Δ_cmd = Δ_sp + k_i·Σ(Δ_sp − Δ_meas)·T0 through
//!   `delay` periods of node-chain delay and the probes' first-order bandwidth.
//!
//! The loop is the integral k_i·T0/(1 − q) around the closed leg loop; its gain margin is the
//! factor by which k_i may grow. Relief, DAC quantisation and leg hysteresis bound signals, not
//! the loop's linear stability, and are left out.

use nalgebra::{DMatrix, DVector};

use super::stability::{check_margin, gain_margin, Tf};
use super::state_space::transfer_function;
use crate::linear_dynamics::DiscreteMechanics;
use crate::stages::hexapod_6dof::valve::LegLoopDesign;
use crate::stages::hexapod_6dof::HexapodSetup;

/// Node-chain delay inside each leg loop [periods]: actuator_state (driver → stage_sim) and
/// sensors (stage_sim → driver), one period each.
pub const LEG_HOPS: usize = 2;

/// The pose loop of one axis with the integral gain left out: the plant the integral sees.
#[derive(Debug, Clone, PartialEq)]
pub struct HexapodLoop {
    /// Closed leg loop and probes, pose command → measured pose (no outer delay).
    plant: Tf,
    /// Control period T0 [s].
    dt: f64,
}

/// The closed loop C·G / (1 + C·G·H) of forward C·G and feedback H.
fn closed(fwd: &Tf, h: &Tf) -> Tf {
    let open = fwd.series(h);
    Tf {
        num: fwd.num.mul(&h.den),
        den: open.den.add_scaled(&open.num, 1.0),
    }
}

/// The valve W1 held over `dt` [s]: pressure demand → pressure (unit static gain).
fn valve(t1_s: f64, t2_s: f64, dt: f64) -> Result<Tf, String> {
    let one = |v: f64| DMatrix::from_element(1, 1, v);
    let d = DiscreteMechanics::new(&one(t1_s * t1_s), &one(t2_s), &one(1.0), &one(1.0), dt)
        .map_err(|e| e.to_string())?;
    let b = DVector::from_vec(vec![d.bd[(0, 0)], d.bd[(1, 0)]]);
    transfer_function(&d.ad, &b, &DVector::from_vec(vec![1.0, 0.0]))
}

impl HexapodLoop {
    /// The loop of `s` (its valve, leg loop design, LVDT and probe bandwidths, T0) with
    /// `leg_hops` periods of delay inside each leg loop.
    pub fn new(s: &HexapodSetup, leg_hops: usize) -> Result<Self, String> {
        let dt = s.dt_s();
        let LegLoopDesign {
            loop_gain,
            integral_time_s,
        } = s.paper_loop.design;
        let link = s.paper_loop.link;
        // The PI in loop-gain form (k_c·k_p = K_L), as leg_control runs it with the integral
        // summed over each period.
        let ki = if integral_time_s.is_finite() {
            loop_gain / integral_time_s
        } else {
            0.0
        };
        let pi = Tf::pid(loop_gain, ki, 0.0, 0.0, dt);
        let sim = &s.params.stage_sim;
        let lvdt = Tf::first_order(sim.lvdt_bandwidth_hz, dt).series(&Tf::delay(leg_hops));
        let legs = closed(&pi.series(&valve(link.t1_s, link.t2_s, dt)?), &lvdt);
        let plant = legs.series(&Tf::first_order(sim.probe_bandwidth_hz, dt));
        if !(plant.num.0.iter().chain(&plant.den.0)).all(|c| c.is_finite()) {
            return Err("hexapod loop model: non-finite leg loop".into());
        }
        Ok(HexapodLoop { plant, dt })
    }

    /// The plant the integral sees through `delay` periods of node-chain delay: pose command →
    /// measured pose.
    pub fn plant_delayed(&self, delay: usize) -> Tf {
        Tf::delay(delay.min(1000)).series(&self.plant)
    }

    /// Control period T0 [s].
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The open loop k_i·T0/(1 − q) · delay · plant for `k_i` [1/s], `delay` periods.
    pub fn open_loop(&self, k_i: f64, delay: usize) -> Tf {
        Tf::pid(0.0, k_i, 0.0, 0.0, self.dt).series(&self.plant_delayed(delay))
    }

    /// The gain margin of `k_i` [1/s] with `delay` periods (0 = unstable).
    pub fn gain_margin(&self, k_i: f64, delay: usize) -> f64 {
        gain_margin(&self.open_loop(k_i, delay))
    }

    /// Ok(margin) if `k_i` [1/s] keeps the loop stable with at least `min_gain_margin`, else
    /// the reason, naming the gain and the model.
    pub fn check(&self, k_i: f64, delay: usize, min_gain_margin: f64) -> Result<f64, String> {
        if !(k_i.is_finite() && k_i >= 0.0) {
            return Err(format!("pose_gain_per_s {k_i} must be finite and ≥ 0"));
        }
        check_margin(&self.open_loop(k_i, delay), min_gain_margin).map_err(|e| {
            format!(
                "pose_gain_per_s {k_i} 1/s refused: {e} (hexapod loop model: integral around the PI leg loops, valve W1 held over {:.0} µs, {LEG_HOPS} periods in the leg loop, {delay} periods delay)",
                self.dt * 1e6
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stages::contract::Stage;
    use crate::stages::hexapod_6dof::Hexapod6dof;
    use nalgebra::Complex;

    /// |T(e^{jωT0})| of `t` at `w` [rad/s] with period `dt` [s].
    fn response(t: &Tf, w: f64, dt: f64) -> Complex<f64> {
        let q = Complex::from_polar(1.0, -w * dt);
        let ev = |c: &[f64]| {
            c.iter()
                .rev()
                .fold(Complex::new(0.0, 0.0), |acc, v| acc * q + *v)
        };
        ev(&t.num.0) / ev(&t.den.0)
    }

    #[test]
    fn the_leg_loop_is_the_papers_and_the_pose_gain_has_a_margin_a_huge_one_has_none() {
        let s = Hexapod6dof::embedded().unwrap();
        let dt = s.dt_s();
        let l = HexapodLoop::new(&s, 0).unwrap();
        // Without node-chain delay the sampled leg loop is the design's continuous one: its
        // closed-loop response at the 11 rad/s crossover matches valve::closed_loop (the DAC
        // hold's half period included) within 2 % (the 300 Hz probe and LVDT lags are the rest).
        let d = &s.paper_loop.design;
        let want = d.closed_loop(&s.paper_loop.link, dt, 11.0);
        let got = response(&l.plant, 11.0, dt);
        assert!(
            (got.norm() / want.norm() - 1.0).abs() < 0.02,
            "{got} vs {want}"
        );
        // Static gain 1: the integral in the PI.
        assert!((response(&l.plant, 1e-6, dt).norm() - 1.0).abs() < 1e-6);
        let node = HexapodLoop::new(&s, LEG_HOPS).unwrap();
        let c = &s.params.controller;
        for delay in [0, 5, 10, 20] {
            let g = node.gain_margin(c.pose_gain_per_s, delay);
            println!(
                "pose_gain_per_s {} 1/s, {delay} periods: gain margin {g:.3}, ultimate {:.2} 1/s",
                c.pose_gain_per_s,
                g * c.pose_gain_per_s
            );
        }
        let gm = node
            .check(c.pose_gain_per_s, c.assumed_delay_periods as usize, 1.2)
            .unwrap();
        assert!(gm > 1.2, "{gm}");
        let e = node.check(1e9, 10, 1.2).unwrap_err();
        assert!(
            e.contains("unstable") && e.contains("pose_gain_per_s"),
            "{e}"
        );
        assert!(node.check(f64::NAN, 10, 1.2).is_err());
    }
}
