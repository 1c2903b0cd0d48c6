//! The closed-loop replay of a rigid axis: at each sample t_k the stated controller reads the
//! simulated position q(t_k) and computes ν_k (no computational delay: the EMPS command
//! matches ν(k) = k_p·k_v·(q_ref(k) − q(k)) − k_v·(q(k) − q(k − 2))/(2Δt) to 3.7 mV RMS on a
//! ±4 V command); ν_k and the external force f_k are held until t_{k+1} (zero-order hold, as a
//! DAC holds them) while the continuous plant M·q̈ = g_τ·ν_k + f_k − R(q̇) is integrated in
//! `substeps` exponential-Euler steps: R is linearised at the step's start velocity and the
//! linear ODE solved exactly over the step, which is exact when R is linear (mass, viscous
//! friction, offset) and second-order accurate with the smoothed Coulomb term, and stable for
//! any stiffness of that term.
//!
//! The replay starts from the record's state (q(0) = q_meas(0), q̇(0) = (q_meas(1) −
//! q_meas(0))/Δt): starting on the reference instead would add the record's initial following
//! error (100 µm on EMPS, 3.9 V of command) as a transient the size of half the residual.

use super::effects::AxisParams;
use super::ClosedLoopSpec;
use crate::discovery::effect::Effect;
use crate::discovery::model::ReplayModel;
use crate::discovery::signals::{Signals, Sim};

/// (φ₁(z), φ₂(z)) = ((eᶻ − 1)/z, (eᶻ − 1 − z)/z²), by series near 0 where the quotients
/// cancel.
fn phi12(z: f64) -> (f64, f64) {
    if z.abs() < 1e-3 {
        (
            1.0 + z / 2.0 + z * z / 6.0 + z * z * z / 24.0,
            0.5 + z / 6.0 + z * z / 24.0 + z * z * z / 120.0,
        )
    } else {
        let e = z.exp_m1();
        (e / z, (e - z) / (z * z))
    }
}

/// One exponential-Euler step of M·v̇ = force − R(v) over `h` [s] from (x [m], v [m/s]).
fn step(p: &AxisParams, force: f64, x: f64, v: f64, h: f64) -> (f64, f64) {
    let a = (force - p.resisting_force(v)) / p.mass_kg;
    let b = p.resisting_slope(v) / p.mass_kg;
    let (f1, f2) = phi12(-b * h);
    (x + v * h + a * h * h * f2, v + a * h * f1)
}

/// Replay `sig` (actuator rows, then the reference [m], the external force [N], the
/// command disturbance [command unit] and the measured position [m]) through
/// the loop with `effects`; the controller output goes to the command sensor, the simulated
/// position to the position sensor if the model lists it and to the actuator row. `None` if the inputs are missing or the replay
/// leaves the finite numbers.
pub fn replay(
    model: &ReplayModel,
    spec: &ClosedLoopSpec,
    effects: &[Effect],
    sig: &Signals,
) -> Option<Sim> {
    let p = AxisParams::new(spec, effects)?;
    let na = model.n_act();
    let [qref, fext, dist, q0] = [0, 1, 2, 3].map(|i| sig.cmd.get(na + i));
    let (qref, fext, dist, q0) = (qref?, fext?, dist?, q0?);
    let n = sig.time.len();
    if [qref, fext, dist, q0].iter().any(|r| r.len() != n) || n < 2 {
        return None;
    }
    let dt = sig.dt_s;
    let c = &spec.controller;
    let taps = &c.velocity_filter;
    let (kpkv, kv) = (c.kp_per_s * c.kv_per_m_per_s, c.kv_per_m_per_s);
    let (mut x, mut v) = (q0[0], (q0[1] - q0[0]) / dt);
    // Position history q(k), q(k − 1), … for the velocity estimate, started as if the axis had
    // moved at v before t_0.
    let mut hist: Vec<f64> = (0..=taps.len()).map(|i| x - v * dt * i as f64).collect();
    let (mut q_out, mut u_out) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let h = dt / spec.substeps as f64;
    for k in 0..n {
        hist.rotate_right(1);
        hist[0] = x;
        let filt = |o: usize| {
            taps.iter()
                .enumerate()
                .map(|(i, t)| t * hist[i + o])
                .sum::<f64>()
        };
        let v_hat = (filt(0) - filt(1)) / dt;
        let u = kpkv * (qref[k] - x) - kv * v_hat + dist[k];
        q_out.push(x);
        u_out.push(u);
        let force = spec.drive_gain_n_per_cmd * u + fext[k];
        for _ in 0..spec.substeps {
            (x, v) = step(&p, force, x, v, h);
        }
        if !(x.is_finite() && v.is_finite()) {
            return None;
        }
    }
    let mut meas = vec![Vec::new(); model.sensors.len()];
    let cmd = model.sensor_index(&model.actuators[0].name)?;
    meas[cmd] = u_out;
    if let Some(pos) = model.sensor_index(&spec.position_sensor) {
        meas[pos] = q_out.clone();
    }
    Some(Sim {
        meas,
        actuator: vec![q_out],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(fc: f64) -> AxisParams {
        AxisParams {
            mass_kg: 95.0,
            fv_n_s_per_m: 200.0,
            fc_n: fc,
            v_s_m_per_s: 1e-3,
            offset_n: -3.0,
        }
    }

    #[test]
    fn linear_step_is_the_exact_solution() {
        // M v̇ = F − F_v v − f_0 from v₀: v(t) = v∞ + (v₀ − v∞)e^{−t/τ}, τ = M/F_v.
        let p = params(0.0);
        let (f, v0, t) = (500.0, 0.02, 0.37);
        let vinf = (f - p.offset_n) / p.fv_n_s_per_m;
        let tau = p.mass_kg / p.fv_n_s_per_m;
        let v_exact = vinf + (v0 - vinf) * (-t / tau).exp();
        let x_exact = vinf * t + (v0 - vinf) * tau * (1.0 - (-t / tau).exp());
        let (x, v) = step(&p, f, 0.0, v0, t);
        assert!((v - v_exact).abs() < 1e-12 * vinf, "{v} vs {v_exact}");
        assert!((x - x_exact).abs() < 1e-12 * vinf, "{x} vs {x_exact}");
    }

    #[test]
    fn coulomb_steps_converge_to_a_fine_reference() {
        // Crossing zero velocity under Coulomb friction: 10 steps per ms agree with 1000 to
        // well under the EMPS encoder's 50 nm resolution.
        let p = params(20.0);
        let run = |sub: usize| {
            let (mut x, mut v) = (0.0, 0.01);
            let h = 1e-3 / sub as f64;
            for k in 0..50 * sub {
                let f = if k < 20 * sub { -300.0 } else { 100.0 };
                (x, v) = step(&p, f, x, v, h);
            }
            x
        };
        let (coarse, fine) = (run(10), run(1000));
        assert!((coarse - fine).abs() < 5e-9, "{coarse} vs {fine}");
    }
}
