//! How far inside the hydraulic hexapod's (paper 002) workspace box an accepted set-point must
//! lie so that the *measured* pose stays inside the box [m, rad per axis]: what the pose loop
//! overshoots past a target it slews to, plus the band of the probe noise in the fused pose.
//!
//! - Overshoot: the closed pose loop of `super::hexapod_loop` (the controller's feed-forward
//!   plus integral, Δ_cmd = Δ_ref + k_i·T0·Σ(Δ_ref − Δ_meas), around the leg loops, the probes
//!   and the node-chain delay) driven from rest by the reference the controller's slew-rate
//!   limit makes of a move: a ramp at `slew_rate` to the span, then held. The largest excess of
//!   the pose over the final value, over spans from the whole box down to 1/1024 of it (the
//!   excess is not proportional to the span once the ramp is longer than the loop's lag).
//! - Noise: each probe's noise (`probe_noise_rms_m`, white, added after its filter) and half an
//!   ADC step, mapped into the pose by the fusion's R_m⁻¹; the band is `NOISE_SIGMAS` standard
//!   deviations plus the quantisation's worst case.

use nalgebra::Matrix6;

use super::hexapod_loop::HexapodLoop;
use super::stability::Tf;

/// Standard deviations of the fused pose's noise kept free: a 5σ sample comes once in
/// ≈ 1.7·10⁶, i.e. once in half an hour at the 1 kHz pose rate.
pub const NOISE_SIGMAS: f64 = 5.0;

/// Time the held reference is followed after the ramp [s]: ten times the integral's time
/// constant 1/k_i at the 2 1/s of the params file, and well past the leg loops' settling.
const HOLD_S: f64 = 5.0;

/// The response of `t` to `u` from rest (direct form: D·y = N·u).
fn response(t: &Tf, u: &[f64]) -> Vec<f64> {
    let (n, d) = (&t.num.0, &t.den.0);
    let mut y = vec![0.0; u.len()];
    for k in 0..u.len() {
        let mut acc = 0.0;
        for (j, b) in n.iter().enumerate().take(k + 1) {
            acc += b * u[k - j];
        }
        for (j, a) in d.iter().enumerate().skip(1).take(k) {
            acc -= a * y[k - j];
        }
        y[k] = acc / d[0];
    }
    y
}

/// The reference → measured pose loop of one axis: P·(1 + C) / (1 + P·C), with P the plant
/// through `delay` periods and C the integral k_i·T0/(1 − q).
fn closed_pose_loop(l: &HexapodLoop, k_i: f64, delay: usize) -> Tf {
    let p = l.plant_delayed(delay);
    let c = Tf::pid(0.0, k_i, 0.0, 0.0, l.dt());
    Tf {
        num: p.num.mul(&c.den.add_scaled(&c.num, 1.0)),
        den: p.den.mul(&c.den).add_scaled(&p.num.mul(&c.num), 1.0),
    }
}

/// The largest overshoot [axis unit] of the measured pose past a target reached through the
/// slew-rate limit `slew` [unit/s], for moves from rest up to `span` [unit].
pub fn overshoot(l: &HexapodLoop, k_i: f64, delay: usize, slew: f64, span: f64) -> f64 {
    let t = closed_pose_loop(l, k_i, delay);
    let dt = l.dt();
    let mut worst = 0.0f64;
    for k in 0..=10 {
        let a = span / f64::from(1 << k);
        let ramp = (a / (slew * dt)).ceil().clamp(1.0, 1e6) as usize;
        let hold = (HOLD_S / dt).ceil() as usize;
        let u: Vec<f64> = (0..ramp + hold)
            .map(|i| (a * (i + 1) as f64 / ramp as f64).min(a))
            .collect();
        let y = response(&t, &u);
        let peak = y.iter().fold(f64::NEG_INFINITY, |m, v| m.max(*v));
        worst = worst.max(peak - a);
    }
    worst
}

/// The noise band of each fused pose axis [m, rad]: `NOISE_SIGMAS`·σ plus the quantisation,
/// for probe noise `noise_rms_m` [m] and ADC step `step_m` [m] through `rm_inv` (R_m⁻¹).
pub fn noise_band(rm_inv: &Matrix6<f64>, noise_rms_m: f64, step_m: f64) -> [f64; 6] {
    std::array::from_fn(|i| {
        let row = rm_inv.row(i);
        NOISE_SIGMAS * noise_rms_m * row.norm() + 0.5 * step_m * row.abs().sum()
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::limits::hexapod_loop::LEG_HOPS;
    use crate::stages::contract::Stage;
    use crate::stages::hexapod_6dof::Hexapod6dof;

    #[test]
    fn the_loop_overshoots_a_slewed_move_by_little_and_the_noise_band_is_the_probes() {
        let s = Hexapod6dof::embedded().unwrap();
        let c = &s.params.controller;
        let l = HexapodLoop::new(&s, LEG_HOPS).unwrap();
        let delay = c.assumed_delay_periods as usize;
        // Static gain 1: a held reference is reached (the integral).
        let t = closed_pose_loop(&l, c.pose_gain_per_s, delay);
        let y = response(&t, &vec![1.0; 20_000]);
        assert!((y[19_999] - 1.0).abs() < 1e-4, "{}", y[19_999]);
        // A step (no slew limit) overshoots more than the slewed move of the same span.
        let slewed = overshoot(&l, c.pose_gain_per_s, delay, c.slew_rate[0], 10e-6);
        let step = overshoot(&l, c.pose_gain_per_s, delay, 1e3, 10e-6);
        println!("overshoot of a 10 µm move: slewed {slewed:.3e} m, step {step:.3e} m");
        assert!(slewed >= 0.0 && slewed < step, "{slewed} {step}");
        // Linear below the ramp's lag: doubling the slew and the span doubles it.
        let a = overshoot(&l, c.pose_gain_per_s, delay, 1e3, 1e-6);
        let b = overshoot(&l, c.pose_gain_per_s, delay, 2e3, 2e-6);
        assert!((b / a - 2.0).abs() < 1e-6, "{a} {b}");
        // Noise: an identity map gives 5σ plus half a step per axis.
        let band = noise_band(&Matrix6::identity(), 15e-9, 3e-9);
        assert!(band.iter().all(|v| (v - 76.5e-9).abs() < 1e-15), "{band:?}");
    }
}
