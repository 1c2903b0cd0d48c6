//! The three accelerometers on the upper platform at the attachment points a, b, c (paper
//! 001 §2, §5.3: they give ÿ and, integrated, ẏ for the flatness feedback and for the
//! hysteresis compensator's force estimate, Eq. 19).
//!
//! Model of one IEPE (piezoelectric, AC-coupled) accelerometer along z: true vertical
//! acceleration → first-order high-pass at `highpass_hz` (the IEPE coupling: no DC, so
//! gravity and static tilt are invisible) → + white noise → ADC quantisation over ±range.
//! The sensor is sampled at the control rate; its own resonance (tens of kHz) is ignored.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use super::TripodError;
use crate::sensor::SensorError;

/// Parameters of one accelerometer channel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AccelerometerParams {
    /// White noise of one sample, RMS [m/s²]. Default 2e-3 m/s² ≈ 0.2 mg: the broadband
    /// (1 Hz–10 kHz) resolution of a 100 mV/g IEPE accelerometer (assumption [S]).
    pub noise_rms_m_per_s2: f64,
    /// IEPE high-pass corner [Hz]. Default 0.5 Hz (assumption [S]).
    pub highpass_hz: f64,
    /// Measuring range ± [m/s²]. Default 50 g ≈ 490 m/s².
    pub range_m_per_s2: f64,
    /// ADC resolution over the range [bit].
    pub adc_bits: u32,
}

impl Default for AccelerometerParams {
    fn default() -> Self {
        AccelerometerParams {
            noise_rms_m_per_s2: 2e-3,
            highpass_hz: 0.5,
            range_m_per_s2: 490.0,
            adc_bits: 24,
        }
    }
}

impl AccelerometerParams {
    /// Check the ranges; the error names the sensor and field.
    pub fn validate(&self, probe: &str) -> Result<(), SensorError> {
        let bad = |field: &'static str, value: f64, reason: &'static str| {
            Err(SensorError::InvalidParam {
                probe: probe.into(),
                field,
                value,
                reason: reason.into(),
            })
        };
        if !(self.noise_rms_m_per_s2.is_finite() && self.noise_rms_m_per_s2 >= 0.0) {
            return bad(
                "noise_rms_m_per_s2",
                self.noise_rms_m_per_s2,
                "must be finite and ≥ 0",
            );
        }
        if !(self.highpass_hz.is_finite() && self.highpass_hz >= 0.0) {
            return bad("highpass_hz", self.highpass_hz, "must be finite and ≥ 0");
        }
        if !(self.range_m_per_s2.is_finite() && self.range_m_per_s2 > 0.0) {
            return bad(
                "range_m_per_s2",
                self.range_m_per_s2,
                "must be finite and > 0",
            );
        }
        if !(8..=32).contains(&self.adc_bits) {
            return bad("adc_bits", self.adc_bits as f64, "must be 8…32");
        }
        Ok(())
    }
}

/// One accelerometer channel with explicit state.
#[derive(Debug, Clone)]
pub struct Accelerometer {
    name: String,
    params: AccelerometerParams,
    seed: u64,
    rng: ChaCha8Rng,
    /// Previous true acceleration (high-pass input) [m/s²].
    last_in: f64,
    /// High-pass output [m/s²].
    last_out: f64,
}

impl Accelerometer {
    /// An accelerometer named `name` (used in errors), noise seeded by `seed`.
    pub fn new(name: &str, params: AccelerometerParams, seed: u64) -> Result<Self, SensorError> {
        params.validate(name)?;
        Ok(Accelerometer {
            name: name.into(),
            params,
            seed,
            rng: ChaCha8Rng::seed_from_u64(seed),
            last_in: 0.0,
            last_out: 0.0,
        })
    }

    /// Back to rest, noise stream re-seeded.
    pub fn reset(&mut self) {
        self.rng = ChaCha8Rng::seed_from_u64(self.seed);
        self.last_in = 0.0;
        self.last_out = 0.0;
    }

    /// One ADC step [m/s²].
    pub fn lsb(&self) -> f64 {
        2.0 * self.params.range_m_per_s2 / 2f64.powi(self.params.adc_bits as i32)
    }

    /// As [`Self::sample`], but an acceleration outside the range reads as a flag, +∞ above
    /// and −∞ below, and a non-finite input or time step as NaN [m/s²]; the filter state is
    /// unchanged on a flag, so the sensor reads on when the platform is back in range.
    pub fn sample_flagged(&mut self, dt_s: f64, accel: f64) -> f64 {
        let r = self.params.range_m_per_s2;
        match self.sample(dt_s, accel) {
            Ok(v) => v,
            Err(_) if accel > r => f64::INFINITY,
            Err(_) if accel < -r => f64::NEG_INFINITY,
            Err(_) => f64::NAN,
        }
    }

    /// Sample the true vertical acceleration `accel` [m/s²] `dt_s` [s] after the previous
    /// sample. The high-pass is the step-invariant discretisation of s/(s + ω_hp).
    pub fn sample(&mut self, dt_s: f64, accel: f64) -> Result<f64, TripodError> {
        let r = self.params.range_m_per_s2;
        if !(accel.is_finite() && accel.abs() <= r) {
            return Err(TripodError::Sensor(format!(
                "`{}`: acceleration {accel:e} m/s² is outside its range ±{r} m/s² (the platform \
                 oscillates or diverges)",
                self.name
            )));
        }
        if !(dt_s.is_finite() && dt_s >= 0.0) {
            return Err(TripodError::Sensor(format!(
                "`{}`: time step {dt_s} s must be finite and ≥ 0",
                self.name
            )));
        }
        let beta = (-2.0 * std::f64::consts::PI * self.params.highpass_hz * dt_s).exp();
        self.last_out = beta * (self.last_out + accel - self.last_in);
        self.last_in = accel;
        let n: f64 = self.rng.sample(StandardNormal);
        let y = self.last_out + self.params.noise_rms_m_per_s2 * n;
        let q = self.lsb();
        Ok(((y / q).round() * q).clamp(-r, r))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn passes_vibration_blocks_dc_and_has_the_stated_noise() {
        let p = AccelerometerParams::default();
        let mut a = Accelerometer::new("acc_a", p.clone(), 1).unwrap();
        let dt = 1e-4;
        // 0.3 m/s² offset (tilt) plus a 200 Hz vibration of 0.1 m/s².
        let (mut s2, mut n) = (0.0, 0);
        let mut amp: f64 = 0.0;
        for k in 0..200_000 {
            let t = k as f64 * dt;
            let truth = 0.3 + 0.1 * (2.0 * std::f64::consts::PI * 200.0 * t).sin();
            let y = a.sample(dt, truth).unwrap();
            if t > 15.0 {
                amp = amp.max(y.abs());
                s2 += y;
                n += 1;
            }
        }
        let mean = s2 / n as f64;
        assert!(mean.abs() < 1e-3, "DC leaks: {mean}");
        assert!((amp - 0.1).abs() < 0.01, "vibration amplitude {amp}");
        let mut q = Accelerometer::new("acc_b", p, 2).unwrap();
        let x: Vec<f64> = (0..100_000).map(|_| q.sample(dt, 0.0).unwrap()).collect();
        let rms = (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt();
        assert!((rms / 2e-3 - 1.0).abs() < 0.02, "noise {rms}");
    }

    #[test]
    fn out_of_range_and_bad_params_name_the_sensor() {
        let mut a = Accelerometer::new("acc_c", AccelerometerParams::default(), 1).unwrap();
        let e = a.sample(1e-4, 1e4).unwrap_err().to_string();
        assert!(e.contains("acc_c"), "{e}");
        // Flagged instead: by side, and the filter reads on afterwards.
        let r = AccelerometerParams::default().range_m_per_s2;
        assert_eq!(a.sample_flagged(1e-4, 2.0 * r), f64::INFINITY);
        assert_eq!(a.sample_flagged(1e-4, -2.0 * r), f64::NEG_INFINITY);
        assert!(a.sample_flagged(1e-4, f64::NAN).is_nan());
        assert!(a.sample_flagged(1e-4, 0.0).abs() < 0.05);
        let p = AccelerometerParams {
            highpass_hz: -1.0,
            ..Default::default()
        };
        let e = Accelerometer::new("acc_a", p, 0).unwrap_err().to_string();
        assert!(e.contains("acc_a") && e.contains("highpass_hz"), "{e}");
    }
}
