//! The sensor as the truth records read it, at the sample instants t_i = i·dt: scale and zero
//! errors and thermal drift of the sensor, white noise of its electronics, and the
//! quantisation of its counter or conditioner (the DFM encoder's 0.5 µm count) applied last,
//! as a counter reports whole counts.

use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use super::inject::Injection;

/// How a clean sensor reads: white noise RMS [unit] and count [unit] (0 = none).
#[derive(Debug, Clone, Copy)]
pub struct SensorSpec {
    /// White noise per sample, RMS [sensor unit].
    pub noise_rms: f64,
    /// One count of the reading (0 = continuous) [sensor unit].
    pub count: f64,
}

/// Readings of the true positions `x` [sensor unit] sampled every `dt_s` [s].
pub fn read(
    x: &[f64],
    dt_s: f64,
    spec: SensorSpec,
    inj: &[Injection],
    rng: &mut ChaCha8Rng,
) -> Vec<f64> {
    let nd = Normal::new(0.0, spec.noise_rms.max(0.0)).expect("noise rms >= 0");
    let mut count = spec.count;
    let (mut gain, mut offset, mut drift) = (0.0, 0.0, None);
    for e in inj {
        match e {
            Injection::SensorGain(g) => gain = *g,
            Injection::SensorOffset(c) => offset = *c,
            Injection::SensorStep(q) => count = *q,
            Injection::Drift { amplitude, tau_s } => drift = Some((*amplitude, *tau_s)),
            _ => {}
        }
    }
    x.iter()
        .enumerate()
        .map(|(i, &v)| {
            let t = i as f64 * dt_s;
            let d = drift.map_or(0.0, |(a, tau)| -a * (-t / tau).exp_m1());
            let noise = if spec.noise_rms > 0.0 {
                nd.sample(rng)
            } else {
                0.0
            };
            let y = v * (1.0 + gain) + offset + d + noise;
            if count > 0.0 {
                (y / count).round() * count
            } else {
                y
            }
        })
        .collect()
}
