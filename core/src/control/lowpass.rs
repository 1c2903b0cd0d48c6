//! Second-order Butterworth low-pass (bilinear transform with pre-warping), multi-channel.
//!
//! Used after a PID whose derivative and proportional action would otherwise feed a lightly
//! damped flexure mode (paper 000's 280 Hz plate modes, Q ≈ 25) at full gain.

use nalgebra::DVector;

use super::biquad::{Biquad, Prototype};
use super::filter_error::FilterError;

/// A biquad low-pass over n channels (direct form II transposed).
#[derive(Debug, Clone)]
pub struct Lowpass2 {
    channels: Vec<Biquad>,
}

impl Lowpass2 {
    /// Cut-off `fc` [Hz] at sample period `dt` [s]; `fc` must be below Nyquist.
    pub fn new(channels: usize, fc: f64, dt: f64) -> Result<Self, FilterError> {
        if !(fc > 0.0 && dt > 0.0 && fc < 0.5 / dt) {
            return Err(FilterError::Frequency {
                filter: "low-pass cut-off",
                frequency_hz: fc,
                nyquist_hz: 0.5 / dt,
                period_s: dt,
            });
        }
        let omega = 2.0 * std::f64::consts::PI * fc;
        let one = Biquad::from_prototype(
            &Prototype::lowpass(omega, std::f64::consts::FRAC_1_SQRT_2),
            omega,
            dt,
        )?;
        Ok(Lowpass2 {
            channels: vec![one; channels],
        })
    }

    /// Coefficients (b₀, b₁, b₂) and (a₁, a₂) of b(q)/(1 + a₁q + a₂q²), q = z⁻¹, of every
    /// channel (for loop models).
    pub fn coefficients(&self) -> ([f64; 3], [f64; 2]) {
        self.channels
            .first()
            .map_or(([1.0, 0.0, 0.0], [0.0, 0.0]), |c| c.coefficients())
    }

    /// Set the state so that a constant input `x` passes unchanged (no start transient).
    pub fn preset(&mut self, x: &DVector<f64>) {
        self.channels
            .iter_mut()
            .zip(x.iter())
            .for_each(|(c, v)| c.preset(*v));
    }

    /// Filter one sample.
    pub fn update(&mut self, x: &DVector<f64>) -> DVector<f64> {
        DVector::from_iterator(
            x.len(),
            self.channels
                .iter_mut()
                .zip(x.iter())
                .map(|(c, v)| c.update(*v)),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gain_at(f: f64) -> f64 {
        let dt = 1.0 / 1240.0;
        let mut lp = Lowpass2::new(1, 40.0, dt).unwrap();
        let mut peak: f64 = 0.0;
        let n = (20.0 / f / dt) as usize;
        for i in 0..n {
            let y = lp.update(&DVector::from_element(
                1,
                (2.0 * std::f64::consts::PI * f * i as f64 * dt).sin(),
            ));
            if i > n / 2 {
                peak = peak.max(y[0].abs());
            }
        }
        peak
    }

    #[test]
    fn butterworth_magnitude_at_dc_cutoff_and_above() {
        assert!((gain_at(2.0) - 1.0).abs() < 0.01);
        assert!((gain_at(40.0) - std::f64::consts::FRAC_1_SQRT_2).abs() < 0.01);
        // Two poles: ≈ (fc/f)² well above the cut-off (bilinear warping makes it a bit lower).
        let g = gain_at(280.0);
        assert!(g < (40.0f64 / 280.0).powi(2) * 1.05 && g > 0.01, "{g}");
    }

    #[test]
    fn preset_passes_a_constant_without_transient() {
        let mut lp = Lowpass2::new(2, 40.0, 1e-3).unwrap();
        let x = DVector::from_vec(vec![3.0, -1.0]);
        lp.preset(&x);
        let y = lp.update(&x);
        assert!((y - x).norm() < 1e-12);
    }
}
