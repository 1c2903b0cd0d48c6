//! Sample-by-sample building blocks of the replay simulator: a second-order low-pass
//! (bilinear, prewarped at its natural frequency), a fractional delay and the play operator.

use std::f64::consts::PI;

/// Second-order low-pass ω²/(s² + 2ζωs + ω²), Tustin with prewarping, DC gain 1, started at
/// steady state on the first sample (the record is assumed to start at rest).
pub fn second_order_lowpass(x: &[f64], freq_hz: f64, zeta: f64, dt_s: f64) -> Vec<f64> {
    let w = 2.0 * PI * freq_hz;
    if !(w > 0.0) || !(w * dt_s / 2.0 < 0.49 * PI) || x.is_empty() {
        // At or above Nyquist the mode is outside the record's band: quasi-static.
        return x.to_vec();
    }
    let k = w / (w * dt_s / 2.0).tan();
    let a0 = k * k + 2.0 * zeta * w * k + w * w;
    let b0 = w * w / a0;
    let (b1, b2) = (2.0 * b0, b0);
    let a1 = 2.0 * (w * w - k * k) / a0;
    let a2 = (k * k - 2.0 * zeta * w * k + w * w) / a0;
    let x0 = x[0];
    let mut s2 = (b2 - a2) * x0;
    let mut s1 = (b1 - a1) * x0 + s2;
    x.iter()
        .map(|&xi| {
            let y = b0 * xi + s1;
            s1 = b1 * xi - a1 * y + s2;
            s2 = b2 * xi - a2 * y;
            y
        })
        .collect()
}

/// x delayed by `delay_s` [s] with linear interpolation; before the start the first sample is
/// held.
pub fn fractional_delay(x: &[f64], delay_s: f64, dt_s: f64) -> Vec<f64> {
    let d = (delay_s / dt_s).max(0.0);
    let (whole, frac) = (d.floor() as usize, d - d.floor());
    (0..x.len())
        .map(|n| {
            if n < whole {
                return x[0];
            }
            let i = n - whole;
            let a = x[i];
            let b = if i >= 1 { x[i - 1] } else { x[0] };
            a + frac * (b - a)
        })
        .collect()
}

/// Play operator F_r of half-width `r` [m], memory starting centred on the first sample.
pub fn play(x: &[f64], r: f64) -> Vec<f64> {
    let mut z = x.first().copied().unwrap_or(0.0);
    x.iter()
        .map(|&xi| {
            z = (xi - r).max((xi + r).min(z));
            z
        })
        .collect()
}

/// Classical Preisach operator on a grid of `n` × `n` relay hysterons (switch-up α ≥
/// switch-down β, both on [lo, hi] [m]) with weights `density(r, c)` [m] of each relay's
/// half-width r = (α − β)/2 and centre c = (α + β)/2 [m]: Σ μ·γ(x) [m]. Started demagnetised
/// at x[0] (relays centred below x[0] up, above down), so minor loops close (wiping-out and
/// congruency, what piezo stacks show).
pub fn preisach(
    x: &[f64],
    lo: f64,
    hi: f64,
    n: usize,
    density: impl Fn(f64, f64) -> f64,
) -> Vec<f64> {
    let step = (hi - lo) / n.max(1) as f64;
    let x0 = x.first().copied().unwrap_or(0.0);
    // (α, β, μ, state)
    let mut relays: Vec<(f64, f64, f64, f64)> = Vec::new();
    for i in 0..n {
        // j < i: no zero-width relays (those would be a reversible staircase, not a loop).
        for j in 0..i {
            let (a, b) = (lo + (i as f64 + 0.5) * step, lo + (j as f64 + 0.5) * step);
            let c = 0.5 * (a + b);
            let s = if c <= x0 { 1.0 } else { -1.0 };
            relays.push((a, b, density(0.5 * (a - b), c), s));
        }
    }
    x.iter()
        .map(|&xi| {
            relays
                .iter_mut()
                .map(|(a, b, mu, s)| {
                    if xi >= *a {
                        *s = 1.0;
                    } else if xi <= *b {
                        *s = -1.0;
                    }
                    *mu * *s
                })
                .sum()
        })
        .collect()
}

/// First-order lag τż + z = x (exact step response for a held input), started at x[0].
pub fn first_order_lag(x: &[f64], tau_s: f64, dt_s: f64) -> Vec<f64> {
    let d = -(-dt_s / tau_s.max(1e-12)).exp_m1();
    let mut z = x.first().copied().unwrap_or(0.0);
    x.iter()
        .map(|&xi| {
            z += (xi - z) * d;
            z
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lowpass_has_unit_dc_gain_and_resonant_peak() {
        let dt = 1e-4;
        let step: Vec<f64> = (0..20000).map(|n| if n < 10 { 0.0 } else { 1.0 }).collect();
        let y = second_order_lowpass(&step, 100.0, 0.05, dt);
        assert!((y.last().unwrap() - 1.0).abs() < 1e-3);
        // Overshoot of a ζ = 0.05 second-order step: exp(−ζπ/√(1−ζ²)) = 0.854.
        let peak = y.iter().cloned().fold(0.0, f64::max) - 1.0;
        assert!((peak - 0.854).abs() < 0.01, "overshoot {peak}");
    }

    #[test]
    fn delay_and_play_behave() {
        let x: Vec<f64> = (0..10).map(|n| n as f64).collect();
        let d = fractional_delay(&x, 2.5e-3, 1e-3);
        assert!((d[5] - 2.5).abs() < 1e-12);
        let p = play(&[0.0, 1.0, 2.0, 1.5, 0.0], 0.5);
        assert_eq!(p, vec![0.0, 0.5, 1.5, 1.5, 0.5]);
    }
}
