//! Single-electrode capacitive probe, PI D-E20.200 class (paper 000: three of them measure the
//! moving plate; docs/papers.md §1(a), §1(f)), read by the 16-bit ADC of the dSPACE DS1104.
//!
//! Per sample: the true displacement passes a first-order low-pass (the probe electronics'
//! bandwidth, exact for an input held since the previous sample), white Gaussian noise is
//! added, and the sum is quantised to `adc_bits` over the measuring range (the conditioner
//! maps the range onto the ADC's full scale). The noise is added *after* the filter because a
//! probe's noise figure is specified at its output, at its bandwidth: so the per-sample RMS
//! equals the setting whatever the sampling step.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use super::SensorError;
use crate::rules::Rule;

/// Parameters of one capacitive probe; unknown keys are rejected.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CapacitiveParams {
    /// Probe name used in error messages, e.g. "probe 2".
    pub name: String,
    /// Measuring range [m]. Default 200 µm: assumed from the designation D-E20.200 (not
    /// verified, docs/papers.md §1(f)).
    pub range_m: f64,
    /// Where displacement 0 (the stage's working point) sits in the range, measured from the
    /// range's near end [m]. Default: the middle, 100 µm, so the stage can move ±100 µm.
    pub zero_offset_m: f64,
    /// First-order bandwidth of the probe electronics [Hz]. Default 3 kHz (assumption [S]).
    pub bandwidth_hz: f64,
    /// White Gaussian noise of the reading, RMS per sample [m]. Default 40 nm: chosen so that a
    /// noise-limited closed-loop tracking precision matches paper 000 Table 8's ≈ 40 nm (the
    /// paper gives no probe noise; docs/papers.md §1(f) suggests 1–2 nm for the probe alone, so
    /// this lumps the whole measurement chain). The stage model may override it.
    pub noise_rms_m: f64,
    /// ADC resolution over the measuring range [bit]. Default 16, the DS1104's ADC.
    pub adc_bits: u32,
}

impl Default for CapacitiveParams {
    fn default() -> Self {
        CapacitiveParams {
            name: "D-E20.200".into(),
            range_m: 200e-6,
            zero_offset_m: 100e-6,
            bandwidth_hz: 3000.0,
            noise_rms_m: 40e-9,
            adc_bits: 16,
        }
    }
}

impl CapacitiveParams {
    /// Check every field's range; the error names the probe and the field.
    pub fn validate(&self) -> Result<(), SensorError> {
        let bad = |field: &'static str, value: f64, reason: &str| {
            Err(SensorError::InvalidParam {
                probe: self.name.clone(),
                field,
                value,
                reason: reason.into(),
            })
        };
        let ranges = [
            ("range_m", self.range_m, Rule::Positive, "m"),
            (
                "zero_offset_m",
                self.zero_offset_m,
                Rule::closed(0.0, self.range_m),
                "m",
            ),
            ("bandwidth_hz", self.bandwidth_hz, Rule::Positive, "Hz"),
            ("noise_rms_m", self.noise_rms_m, Rule::NonNegative, "m"),
        ];
        for (field, value, rule, unit) in ranges {
            if !rule.holds(value) {
                return bad(field, value, &rule.describe(unit));
            }
        }
        if !(1..=32).contains(&self.adc_bits) {
            return bad("adc_bits", self.adc_bits as f64, "must be 1..=32");
        }
        Ok(())
    }
}

/// One capacitive probe with its filter state and noise stream.
#[derive(Debug, Clone)]
pub struct CapacitiveProbe {
    params: CapacitiveParams,
    seed: u64,
    rng: ChaCha8Rng,
    /// Filtered displacement; None until the first sample [m].
    filtered_m: Option<f64>,
}

impl CapacitiveProbe {
    /// A probe with validated parameters and noise from ChaCha8 seeded by `seed`.
    pub fn new(params: CapacitiveParams, seed: u64) -> Result<Self, SensorError> {
        params.validate()?;
        Ok(CapacitiveProbe {
            params,
            seed,
            rng: ChaCha8Rng::seed_from_u64(seed),
            filtered_m: None,
        })
    }

    /// Back to the state after `new` (filter empty, noise stream re-seeded).
    pub fn reset(&mut self) {
        self.rng = ChaCha8Rng::seed_from_u64(self.seed);
        self.filtered_m = None;
    }

    /// The parameters.
    pub fn params(&self) -> &CapacitiveParams {
        &self.params
    }

    /// Lowest and highest measurable displacement [m].
    pub fn limits_m(&self) -> (f64, f64) {
        (
            -self.params.zero_offset_m,
            self.params.range_m - self.params.zero_offset_m,
        )
    }

    /// ADC step: range / 2^bits [m].
    pub fn quantisation_step_m(&self) -> f64 {
        self.params.range_m / 2f64.powi(self.params.adc_bits as i32)
    }

    /// Measure `displacement_m` [m], `dt_s` [s] after the previous sample (ignored for the
    /// first sample, which initialises the filter at the input: a probe that has been on
    /// shows no start-up transient). Errors, without changing the state, if the displacement is
    /// not finite or outside the range, or if `dt_s` is negative or not finite.
    pub fn sample(&mut self, dt_s: f64, displacement_m: f64) -> Result<f64, SensorError> {
        self.sample_checked(dt_s, displacement_m)
    }

    /// As [`Self::sample`], but a reading the probe cannot give is a flag instead of an error,
    /// as a controller's ADC input shows it: +∞ above the range, −∞ below it, NaN for a
    /// non-finite displacement or time step [m]. The state is unchanged on a flag, so the
    /// probe reads on when the target is back in range.
    pub fn sample_flagged(&mut self, dt_s: f64, displacement_m: f64) -> f64 {
        let (lo, hi) = self.limits_m();
        match self.sample_checked(dt_s, displacement_m) {
            Ok(v) => v,
            Err(_) if displacement_m > hi => f64::INFINITY,
            Err(_) if displacement_m < lo => f64::NEG_INFINITY,
            Err(_) => f64::NAN,
        }
    }

    fn sample_checked(&mut self, dt_s: f64, displacement_m: f64) -> Result<f64, SensorError> {
        let probe = || self.params.name.clone();
        if !displacement_m.is_finite() {
            return Err(SensorError::NotFinite {
                probe: probe(),
                value: displacement_m,
            });
        }
        let (min_m, max_m) = self.limits_m();
        if !(min_m..=max_m).contains(&displacement_m) {
            return Err(SensorError::OutOfRange {
                probe: probe(),
                displacement_m,
                min_m,
                max_m,
            });
        }
        if !(dt_s.is_finite() && dt_s >= 0.0) {
            return Err(SensorError::BadTimeStep {
                probe: probe(),
                dt_s,
            });
        }
        let y = match self.filtered_m {
            None => displacement_m,
            Some(y) => {
                let alpha =
                    -(-2.0 * std::f64::consts::PI * self.params.bandwidth_hz * dt_s).exp_m1();
                y + (displacement_m - y) * alpha
            }
        };
        self.filtered_m = Some(y);
        let n: f64 = self.rng.sample(StandardNormal);
        let noisy = y + self.params.noise_rms_m * n;
        // ADC: codes 0 ..= 2^bits − 1 over the range, saturating (noise can reach past an end).
        let step = self.quantisation_step_m();
        let max_code = 2f64.powi(self.params.adc_bits as i32) - 1.0;
        let code = ((noisy + self.params.zero_offset_m) / step)
            .round()
            .clamp(0.0, max_code);
        Ok(code * step - self.params.zero_offset_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn quiet() -> CapacitiveParams {
        CapacitiveParams {
            noise_rms_m: 0.0,
            ..Default::default()
        }
    }

    #[test]
    fn noise_rms_matches_setting() {
        let mut p = CapacitiveProbe::new(CapacitiveParams::default(), 5).unwrap();
        let x = 12.3e-6;
        let n = 100_000;
        let r: Vec<f64> = (0..n).map(|_| p.sample(1.0 / 1240.0, x).unwrap()).collect();
        let mean = r.iter().sum::<f64>() / n as f64;
        let std = (r.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
        assert!((std / 40e-9 - 1.0).abs() < 0.02, "noise std {std:e}");
        // Noise dithers the ADC, so the mean is unbiased: within 3σ/√n ≈ 0.4 nm (+ margin).
        assert!((mean - x).abs() < 1e-9, "mean {mean:e}");
    }

    #[test]
    fn out_of_range_is_flagged_by_side_and_the_probe_reads_on_when_back() {
        let mut p = CapacitiveProbe::new(quiet(), 0).unwrap();
        let (lo, hi) = p.limits_m();
        let inside = 0.5 * (lo + hi);
        let before = p.sample_flagged(1e-3, inside);
        assert!((before - inside).abs() <= p.quantisation_step_m());
        assert_eq!(p.sample_flagged(1e-3, hi + 1e-6), f64::INFINITY);
        assert_eq!(p.sample_flagged(1e-3, lo - 1e-6), f64::NEG_INFINITY);
        assert!(p.sample_flagged(1e-3, f64::NAN).is_nan());
        // The flags left the filter where it was: back in range, the reading is the target's.
        let after = p.sample_flagged(1e-3, inside);
        assert!(
            (after - inside).abs() <= p.quantisation_step_m(),
            "{after:e}"
        );
    }

    #[test]
    fn dc_gain_is_one() {
        let mut p = CapacitiveProbe::new(quiet(), 0).unwrap();
        let step = p.quantisation_step_m();
        p.sample(0.0, 0.0).unwrap();
        for &x in &[37.3e-6, -81.7e-6, 1.234e-6, 99.0e-6] {
            // 2 ms ≫ τ = 1/(2π·3 kHz) = 53 µs.
            let mut r = 0.0;
            for _ in 0..2000 {
                r = p.sample(1e-6, x).unwrap();
            }
            assert!(
                (r - x).abs() <= 0.5 * step + 1e-18,
                "x {x:e}: reading {r:e}"
            );
        }
    }

    #[test]
    fn minus_3_db_at_the_bandwidth() {
        let lockin_gain = |f: f64| {
            let mut p = CapacitiveProbe::new(quiet(), 0).unwrap();
            let dt = 1e-6; // 1 MHz sampling: the discrete filter behaves as the analog one
            let a = 50e-6;
            let periods = 40.0;
            let n = (periods / (f * dt)).round() as usize;
            let (mut s, mut c, mut m) = (0.0, 0.0, 0usize);
            p.sample(0.0, 0.0).unwrap();
            for k in 1..=n {
                let t = k as f64 * dt;
                let r = p.sample(dt, a * (2.0 * PI * f * t).sin()).unwrap();
                if k > n / 4 {
                    // skip the start-up transient; the rest is 30 whole periods
                    s += r * (2.0 * PI * f * t).sin();
                    c += r * (2.0 * PI * f * t).cos();
                    m += 1;
                }
            }
            2.0 * (s * s + c * c).sqrt() / m as f64 / a
        };
        let g = lockin_gain(3000.0);
        assert!((g - 0.5f64.sqrt()).abs() < 0.01, "gain at bandwidth {g}");
        let g_low = lockin_gain(30.0);
        assert!((g_low - 1.0).abs() < 0.01, "gain at 30 Hz {g_low}");
    }

    #[test]
    fn quantisation_step_is_range_over_2_pow_16() {
        let mut p = CapacitiveProbe::new(quiet(), 0).unwrap();
        let step = p.quantisation_step_m();
        assert_eq!(step, 3.0517578125e-9); // 200 µm / 65536, exact in binary
        let mut readings: Vec<f64> = (0..2000)
            .map(|k| p.sample(1e-3, 10e-6 + 0.05e-9 * k as f64).unwrap())
            .collect();
        readings.dedup();
        assert!(readings.len() >= 30, "{} distinct readings", readings.len());
        for w in readings.windows(2) {
            assert!(
                (w[1] - w[0] - step).abs() < 1e-6 * step,
                "jump {:e}",
                w[1] - w[0]
            );
        }
    }

    #[test]
    fn out_of_range_names_the_probe() {
        let params = CapacitiveParams {
            name: "probe 2".into(),
            ..quiet()
        };
        let mut p = CapacitiveProbe::new(params, 0).unwrap();
        assert!(p.sample(0.0, 99.9e-6).is_ok());
        let e = p.sample(1e-3, 150e-6).unwrap_err();
        assert!(matches!(e, SensorError::OutOfRange { .. }));
        let msg = e.to_string();
        assert!(msg.contains("`probe 2`") && msg.contains("1.5e-4"), "{msg}");
        assert!(p.sample(1e-3, -100.1e-6).is_err());
        assert!(p
            .sample(1e-3, f64::NAN)
            .unwrap_err()
            .to_string()
            .contains("probe 2"));
        assert!(p.sample(-1.0, 0.0).is_err());
        let e = CapacitiveProbe::new(
            CapacitiveParams {
                zero_offset_m: 3e-4,
                ..Default::default()
            },
            0,
        )
        .unwrap_err();
        assert!(e.to_string().contains("zero_offset_m"), "{e}");
        let e = serde_json::from_str::<CapacitiveParams>(r#"{"range": 1}"#).unwrap_err();
        assert!(e.to_string().contains("unknown field `range`"), "{e}");
    }

    #[test]
    fn same_seed_same_readings_and_reset_replays() {
        let mut a = CapacitiveProbe::new(CapacitiveParams::default(), 9).unwrap();
        let mut b = CapacitiveProbe::new(CapacitiveParams::default(), 9).unwrap();
        let ra: Vec<u64> = (0..1000)
            .map(|k| a.sample(1e-4, k as f64 * 1e-9).unwrap().to_bits())
            .collect();
        let rb: Vec<u64> = (0..1000)
            .map(|k| b.sample(1e-4, k as f64 * 1e-9).unwrap().to_bits())
            .collect();
        assert_eq!(ra, rb);
        a.reset();
        let rc: Vec<u64> = (0..1000)
            .map(|k| a.sample(1e-4, k as f64 * 1e-9).unwrap().to_bits())
            .collect();
        assert_eq!(ra, rc);
    }
}
