//! Spectra for the simulated Operational Modal Analysis (paper 001 §5.2 step 3, Table 3): a
//! radix-2 FFT, Welch's averaged periodogram with a Hann window, and peak picking with a
//! parabolic refinement on the log-spectrum (exact for a Gaussian-shaped peak, within a few
//! hundredths of a bin for a windowed resonance).

use nalgebra::Complex;

use super::TripodError;

pub use crate::fft::fft;

/// One-sided power spectral density by Welch's method.
#[derive(Debug, Clone, PartialEq)]
pub struct Psd {
    /// Bin frequencies [Hz].
    pub f_hz: Vec<f64>,
    /// PSD [signal unit²/Hz].
    pub psd: Vec<f64>,
}

/// Welch PSD of `x` sampled every `dt_s` [s], Hann-windowed segments of `segment` samples
/// (a power of two) with 50 % overlap, mean removed per segment.
pub fn welch(x: &[f64], dt_s: f64, segment: usize) -> Result<Psd, TripodError> {
    if !segment.is_power_of_two() || segment < 16 || x.len() < segment {
        return Err(TripodError::Identification {
            what: "Welch spectrum".into(),
            message: format!(
                "segment {segment} must be a power of two ≥ 16 and ≤ the record ({} samples)",
                x.len()
            ),
        });
    }
    let w: Vec<f64> = (0..segment)
        .map(|k| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * k as f64 / segment as f64).cos())
        .collect();
    let u: f64 = w.iter().map(|v| v * v).sum();
    let mut acc = vec![0.0; segment / 2 + 1];
    let mut count = 0;
    let mut start = 0;
    let mut buf = vec![Complex::new(0.0, 0.0); segment];
    while start + segment <= x.len() {
        let seg = &x[start..start + segment];
        let mean = seg.iter().sum::<f64>() / segment as f64;
        for (b, (s, wk)) in buf.iter_mut().zip(seg.iter().zip(&w)) {
            *b = Complex::new((s - mean) * wk, 0.0);
        }
        fft(&mut buf);
        for (a, b) in acc.iter_mut().zip(&buf) {
            *a += b.norm_sqr();
        }
        count += 1;
        start += segment / 2;
    }
    let fs = 1.0 / dt_s;
    let psd = acc
        .iter()
        .enumerate()
        .map(|(k, a)| {
            let one_sided = if k == 0 || k == segment / 2 { 1.0 } else { 2.0 };
            one_sided * a / (count as f64 * fs * u)
        })
        .collect();
    let f_hz = (0..=segment / 2)
        .map(|k| k as f64 * fs / segment as f64)
        .collect();
    Ok(Psd { f_hz, psd })
}

impl Psd {
    /// Frequency of the largest PSD value within [f_lo, f_hi] [Hz], refined by a parabola
    /// through the log-PSD of the peak bin and its neighbours.
    pub fn peak_hz(&self, f_lo: f64, f_hi: f64) -> Result<f64, TripodError> {
        let k = (1..self.psd.len() - 1)
            .filter(|&k| self.f_hz[k] >= f_lo && self.f_hz[k] <= f_hi)
            .max_by(|&a, &b| self.psd[a].total_cmp(&self.psd[b]))
            .ok_or_else(|| TripodError::Identification {
                what: "spectral peak".into(),
                message: format!("no bin between {f_lo} and {f_hi} Hz"),
            })?;
        let (a, b, c) = (self.psd[k - 1].ln(), self.psd[k].ln(), self.psd[k + 1].ln());
        let den = a - 2.0 * b + c;
        let delta = if den < 0.0 { 0.5 * (a - c) / den } else { 0.0 };
        let df = self.f_hz[1] - self.f_hz[0];
        Ok(self.f_hz[k] + delta.clamp(-0.5, 0.5) * df)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn welch_finds_a_sine_between_bins_and_integrates_to_its_power() {
        let dt = 1e-4;
        let f0 = 187.37;
        let x: Vec<f64> = (0..200_000)
            .map(|k| 0.3 * (2.0 * std::f64::consts::PI * f0 * k as f64 * dt).sin())
            .collect();
        let p = welch(&x, dt, 1 << 14).unwrap();
        let f = p.peak_hz(150.0, 250.0).unwrap();
        let df = p.f_hz[1];
        assert!((f - f0).abs() < 0.1 * df, "{f} vs {f0} (bin {df})");
        let power: f64 = p.psd.iter().sum::<f64>() * df;
        assert!((power / (0.3 * 0.3 / 2.0) - 1.0).abs() < 0.01, "{power}");
        assert!(welch(&x, dt, 1000).is_err());
    }
}
