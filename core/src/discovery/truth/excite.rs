//! Excitations of the independent-truth records, of the same kinds as the replay-truth
//! generator's (circle, steps, sweep, band-limited random, each with a 15 % broadband
//! dither), written here again so that the truth shares no code with the replay: the
//! band-limited noise is white noise through two cascaded first-order smoothers (a critically
//! damped second-order low-pass), not the replay's Tustin filter.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// Excitation kinds.
pub const KINDS: [&str; 4] = ["circle", "steps", "sweep", "band_limited"];

/// White noise through two first-order smoothers of corner `fc_hz` [Hz], scaled to a peak
/// of 1 [-].
pub fn band_limited(rng: &mut ChaCha8Rng, n: usize, fc_hz: f64, dt_s: f64) -> Vec<f64> {
    let nd = Normal::new(0.0, 1.0).expect("unit normal");
    // Each pole at fc·1.55 puts the cascade's −3 dB point at fc.
    let a = -(-2.0 * std::f64::consts::PI * 1.554 * fc_hz * dt_s).exp_m1();
    let (mut y1, mut y2) = (0.0, 0.0);
    let mut out = Vec::with_capacity(n);
    // A lead-in of 2000 samples so the record starts in the filter's steady state.
    for i in 0..n + 2000 {
        let w: f64 = nd.sample(rng);
        y1 += a * (w - y1);
        y2 += a * (y1 - y2);
        if i >= 2000 {
            out.push(y2);
        }
    }
    let m = out.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    out.iter().map(|v| v / m).collect()
}

/// Shapes of peak about 1 for `channels` actuators: `kind` plus the 15 % dither (300 Hz).
pub fn shapes(
    kind: &str,
    channels: usize,
    n: usize,
    dt_s: f64,
    rng: &mut ChaCha8Rng,
) -> Vec<Vec<f64>> {
    use std::f64::consts::PI;
    let duration = n as f64 * dt_s;
    let f0 = rng.gen_range(0.5..2.0);
    (0..channels)
        .map(|a| {
            let s: Vec<f64> = match kind {
                "circle" => {
                    let ph = 2.0 * PI * a as f64 / channels as f64;
                    (0..n)
                        .map(|i| (2.0 * PI * f0 * i as f64 * dt_s + ph).sin())
                        .collect()
                }
                "steps" => {
                    let mut out = Vec::with_capacity(n);
                    let (mut level, mut next) = (0.0, 0usize);
                    for i in 0..n {
                        if i == next {
                            level = rng.gen_range(-1.0..1.0);
                            next = i + (rng.gen_range(0.3..1.5) / dt_s) as usize;
                        }
                        out.push(level);
                    }
                    out
                }
                "sweep" => {
                    let (fa, fb) = (0.5, 80.0f64);
                    let k = (fb / fa).ln() / duration;
                    let ph = a as f64 * 1.3;
                    (0..n)
                        .map(|i| {
                            let t = i as f64 * dt_s;
                            (2.0 * PI * fa * ((k * t).exp() - 1.0) / k + ph).sin()
                        })
                        .collect()
                }
                _ => {
                    let fc = rng.gen_range(3.0..30.0);
                    band_limited(rng, n, fc, dt_s)
                }
            };
            let d = band_limited(rng, n, 300.0, dt_s);
            s.iter().zip(&d).map(|(s, d)| 0.85 * s + 0.15 * d).collect()
        })
        .collect()
}
