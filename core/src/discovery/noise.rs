//! The measurement noise of a channel estimated from the record itself.
//!
//! Differences of order k remove a polynomial of degree k − 1: the third difference of a
//! slowly moving signal is almost pure noise, and for white noise of RMS σ it has RMS
//! σ·√C(2k, k) = σ·√20. Differences beyond five robust scales (1.4826 × the median absolute
//! deviation) are left out: steps and spikes of the motion, not noise. Two such estimates are taken — on the raw reading and on the
//! nominal replay's residual (which has the motion removed, but may carry fast model errors) —
//! and the smaller is used: each can only be inflated by what is not noise.
//!
//! Quantised sensors (an encoder, a DAQ's ADC) read on a lattice of step q. Where the motion
//! crosses several steps per sample the quantisation error is white with RMS q/√12; where it
//! is slow the third differences are mostly zero and the robust scale says nothing. The floor
//! of a quantised channel is therefore at least q/√12, and the lattice step is reported.

/// Noise of one measured channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseEstimate {
    /// Estimated noise RMS per sample [sensor unit].
    pub rms: f64,
    /// Quantisation step of the reading when it lies on a lattice [sensor unit].
    pub lsb: Option<f64>,
}

/// √C(6, 3): RMS of the third difference of unit white noise.
const THIRD_DIFF_GAIN: f64 = 4.472_135_954_999_58;

/// Third differences per window of [`third_difference_scale`] [samples].
const WINDOW: usize = 64;

/// RMS of the noise in `x` from its third differences (0 for fewer than 8 samples): the RMS
/// (exact in variance for white noise of any distribution, e.g. a quantisation error) of the
/// differences within five robust scales (1.4826 × MAD) of zero, so that the few large ones a
/// step of the motion makes are left out, over the windows of [`WINDOW`] differences whose own
/// RMS is at most 1.5 × the windows' median, so that a stretch of fast motion is left out too.
///
/// Why the windows: noise is stationary, a transient is not. A set-point step rings a planar
/// node set's plate modes (≈ 280 Hz at a 1.24 kHz loop, where a third difference passes a sine
/// at 2.2 × its amplitude) for ~0.2 s: in a 0.5 s dump that stretch read 250–300 nm against the
/// quiet windows' 33–46 nm, within five robust scales, and the probe's noise came out at 87 nm
/// for its 40 nm. On stationary noise the windows' RMS spread is a few tens of percent, none
/// is left out and the estimate is the plain trimmed RMS; where most windows read zero (a
/// slow quantised reading) all are kept.
pub fn third_difference_scale(x: &[f64]) -> f64 {
    if x.len() < 8 {
        return 0.0;
    }
    let d: Vec<f64> = x
        .windows(4)
        .map(|w| w[3] - 3.0 * w[2] + 3.0 * w[1] - w[0])
        .collect();
    let mut a: Vec<f64> = d.iter().map(|v| v.abs()).collect();
    let mid = a.len() / 2;
    let (_, m, _) = a.select_nth_unstable_by(mid, |p, q| p.total_cmp(q));
    let cut = 5.0 * 1.4826 * *m;
    // Per window: (sum of squares, count) of the differences within the cut.
    let windows: Vec<(f64, usize)> = d
        .chunks(WINDOW)
        .map(|w| {
            w.iter()
                .filter(|v| cut == 0.0 || v.abs() <= cut)
                .fold((0.0, 0usize), |(s, n), v| (s + v * v, n + 1))
        })
        .collect();
    let ms = |&(s, n): &(f64, usize)| s / n.max(1) as f64;
    let mut levels: Vec<f64> = windows.iter().map(ms).collect();
    let half = levels.len() / 2;
    let median = *levels.select_nth_unstable_by(half, |p, q| p.total_cmp(q)).1;
    // 1.5 × the median RMS (2.25 × its mean square): on white noise a window's RMS of 64 third
    // differences (≈ 28 independent) spreads by ≈ 13 %, so a window of noise alone is left
    // out about once in 10⁴.
    let keep = |w: &&(f64, usize)| median == 0.0 || ms(w) <= 2.25 * median;
    let (sum, n) = windows
        .iter()
        .filter(keep)
        .fold((0.0, 0usize), |(s, n), w| (s + w.0, n + w.1));
    (sum / n.max(1) as f64).sqrt() / THIRD_DIFF_GAIN
}

/// The lattice step of `x`, if at least 99 % of its sample-to-sample changes are whole
/// multiples of the smallest change (and there are changes at all).
pub fn lattice_step(x: &[f64]) -> Option<f64> {
    let steps: Vec<f64> = x
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .filter(|d| *d > 0.0)
        .collect();
    if steps.len() < 20 {
        return None;
    }
    let scale = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    // Rounding of values stored as decimal text or as products of counts and a step.
    let tol = |q: f64| 1e-6 * q + 1e-12 * scale;
    let q = steps.iter().copied().fold(f64::INFINITY, f64::min);
    if !(q > 16.0 * 1e-12 * scale) {
        return None;
    }
    let whole = steps
        .iter()
        .filter(|d| {
            let k = (*d / q).round();
            (*d - k * q).abs() <= tol(q) * k.max(1.0)
        })
        .count();
    // A lattice a continuous reading happens to show once or twice is no lattice: the
    // smallest change must also be common.
    let ones = steps.iter().filter(|d| (*d - q).abs() <= tol(q)).count();
    (whole as f64 >= 0.99 * steps.len() as f64 && ones * 20 >= steps.len()).then_some(q)
}

/// The noise of a measured channel from its reading `meas` and the nominal replay's
/// residual `residual` (same length).
pub fn estimate(meas: &[f64], residual: &[f64]) -> NoiseEstimate {
    estimate_with(meas, residual, None)
}

/// [`estimate`] with a further scale `other` [sensor unit] taken on another residual of the
/// same reading (the command rounded to a DAC step, [`super::staircase`]): the smallest
/// positive scale stands, then the lattice floor.
pub fn estimate_with(meas: &[f64], residual: &[f64], other: Option<f64>) -> NoiseEstimate {
    let mut rms = [
        Some(third_difference_scale(meas)),
        Some(third_difference_scale(residual)),
        other,
    ]
    .into_iter()
    .flatten()
    .filter(|v| *v > 0.0)
    .fold(0.0f64, |m, v| if m == 0.0 { v } else { m.min(v) });
    let lsb = lattice_step(meas);
    if let Some(q) = lsb {
        rms = rms.max(q / 12f64.sqrt());
    }
    NoiseEstimate { rms, lsb }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, Normal};

    fn noise(n: usize, sigma: f64, seed: u64) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let d = Normal::new(0.0, sigma).unwrap();
        (0..n).map(|_| d.sample(&mut rng)).collect()
    }

    /// White noise on a slow sine: the estimate is the noise within 3 % (20 000 samples).
    #[test]
    fn white_noise_on_slow_motion() {
        let e = noise(20_000, 1e-8, 1);
        let x: Vec<f64> = e
            .iter()
            .enumerate()
            .map(|(i, v)| 5e-6 * (i as f64 * 1e-3 * 2.0).sin() + v)
            .collect();
        let est = estimate(&x, &x);
        assert!((est.rms / 1e-8 - 1.0).abs() < 0.03, "{}", est.rms);
        assert_eq!(est.lsb, None);
    }

    /// An encoder of 0.5 µm counts on a fast sine: the lattice is found and the floor is the
    /// quantisation error's q/√12 within 5 %, also when the motion is too slow to dither it.
    #[test]
    fn quantised_reading() {
        let q = 0.5e-6;
        let fast: Vec<f64> = (0..20_000)
            .map(|i| (2e-4 * (i as f64 * 1e-3 * 7.0).sin() / q).round() * q)
            .collect();
        let est = estimate(&fast, &fast);
        assert_eq!(est.lsb.map(|s| (s / q * 1e6).round() / 1e6), Some(1.0));
        assert!(
            (est.rms / (q / 12f64.sqrt()) - 1.0).abs() < 0.05,
            "{}",
            est.rms
        );
        let slow: Vec<f64> = (0..20_000)
            .map(|i| (2e-5 * (i as f64 * 1e-3 * 0.3).sin() / q).round() * q)
            .collect();
        let est = estimate(&slow, &slow);
        assert!((est.rms / (q / 12f64.sqrt()) - 1.0).abs() < 1e-9);
    }

    /// A residual with a slow model error and the same noise: the smaller of the two
    /// estimates is the noise; a continuous reading is no lattice.
    #[test]
    fn smaller_estimate_wins() {
        let e = noise(20_000, 2e-9, 3);
        let meas: Vec<f64> = e
            .iter()
            .enumerate()
            .map(|(i, v)| 1e-5 * (2.0 * std::f64::consts::PI * 150.0 * i as f64 * 1e-3).sin() + v)
            .collect();
        let est = estimate(&meas, &e);
        assert!((est.rms / 2e-9 - 1.0).abs() < 0.03, "{}", est.rms);
        assert!(third_difference_scale(&meas) > 10.0 * 2e-9);
    }

    /// White noise with a ringing transient (a plate mode at
    /// 0.23 × the sample rate, 15 × the noise, decaying over 100 samples): the quiet windows
    /// give what the noise alone gives within 5 %, where the RMS over all differences reads it
    /// 1.3 × too high.
    #[test]
    fn a_ringing_transient_is_left_out() {
        let sigma = 40e-9;
        let n = 2000;
        let e = noise(n, sigma, 5);
        let x: Vec<f64> = e
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let ring = if (300..1000).contains(&i) {
                    let k = (i - 300) as f64;
                    600e-9 * (-k / 100.0).exp() * (2.0 * std::f64::consts::PI * 0.226 * k).sin()
                } else {
                    0.0
                };
                ring + v
            })
            .collect();
        let est = third_difference_scale(&x);
        let quiet = third_difference_scale(&e);
        assert!(
            (est / quiet - 1.0).abs() < 0.05,
            "{est:e} (the noise alone: {quiet:e})"
        );
        assert!((quiet / sigma - 1.0).abs() < 0.05, "{quiet:e}");
        // The windows are what does it: all differences within the cut read far more.
        let d: Vec<f64> = x
            .windows(4)
            .map(|w| w[3] - 3.0 * w[2] + 3.0 * w[1] - w[0])
            .collect();
        let all = (d.iter().map(|v| v * v).sum::<f64>() / d.len() as f64).sqrt() / THIRD_DIFF_GAIN;
        assert!(all > 1.3 * sigma, "{all:e}");
    }
}
