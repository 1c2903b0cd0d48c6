//! Residual diagnostics: whiteness (Ljung–Box), correlation with inputs, rates, signs, time and
//! time since the last step, loop area against an input, spectral peaks (radix-2 FFT) and lag.
//! They become evidence strings and starting values; the decision is made on held-out scores.

use std::f64::consts::PI;

/// Mean.
pub fn mean(x: &[f64]) -> f64 {
    if x.is_empty() {
        0.0
    } else {
        x.iter().sum::<f64>() / x.len() as f64
    }
}

/// RMS.
pub fn rms(x: &[f64]) -> f64 {
    if x.is_empty() {
        0.0
    } else {
        (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
    }
}

/// Pearson correlation (0 when either is constant).
pub fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let (ma, mb) = (mean(a), mean(b));
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma).powi(2);
        sbb += (y - mb).powi(2);
    }
    if saa <= 0.0 || sbb <= 0.0 {
        0.0
    } else {
        sab / (saa * sbb).sqrt()
    }
}

/// Backward-difference rate [unit/s].
pub fn rate(x: &[f64], dt_s: f64) -> Vec<f64> {
    (0..x.len())
        .map(|i| {
            if i == 0 {
                0.0
            } else {
                (x[i] - x[i - 1]) / dt_s
            }
        })
        .collect()
}

/// Time since the last command step (a jump larger than 5 % of the range in one sample) [s].
pub fn time_since_step(u: &[f64], dt_s: f64) -> Vec<f64> {
    let range = u.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - u.iter().cloned().fold(f64::INFINITY, f64::min);
    let mut since = 0.0;
    (0..u.len())
        .map(|i| {
            if i > 0 && (u[i] - u[i - 1]).abs() > 0.05 * range {
                since = 0.0;
            } else {
                since += dt_s;
            }
            since
        })
        .collect()
}

/// Upper tail of χ²(k) at q (Wilson–Hilferty normal approximation).
pub fn chi2_sf(q: f64, k: f64) -> f64 {
    let z = ((q / k).powf(1.0 / 3.0) - (1.0 - 2.0 / (9.0 * k))) / (2.0 / (9.0 * k)).sqrt();
    0.5 * erfc(z / std::f64::consts::SQRT_2)
}

fn erfc(x: f64) -> f64 {
    // Numerical Recipes' erfc (fractional error < 1.2e-7).
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let r = t
        * (-z * z - 1.26551223
            + t * (1.00002368
                + t * (0.37409196
                    + t * (0.09678418
                        + t * (-0.18628806
                            + t * (0.27886807
                                + t * (-1.13520398
                                    + t * (1.48851587 + t * (-0.82215223 + t * 0.17087277)))))))))
            .exp();
    if x >= 0.0 {
        r
    } else {
        2.0 - r
    }
}

/// Ljung–Box Q over `lags` lags and its p-value.
pub fn ljung_box(r: &[f64], lags: usize) -> (f64, f64) {
    let n = r.len();
    if n <= lags + 1 {
        return (0.0, 1.0);
    }
    let m = mean(r);
    let d: Vec<f64> = r.iter().map(|v| v - m).collect();
    let c0: f64 = d.iter().map(|v| v * v).sum();
    if c0 <= 0.0 {
        return (0.0, 1.0);
    }
    let mut q = 0.0;
    for k in 1..=lags {
        let ck: f64 = (k..n).map(|i| d[i] * d[i - k]).sum::<f64>() / c0;
        q += ck * ck / (n - k) as f64;
    }
    q *= n as f64 * (n as f64 + 2.0);
    (q, chi2_sf(q, lags as f64))
}

/// Signed area enclosed by the residual against an input, ∮ r du, normalised by
/// rms(r)·range(u)·(number of half-cycles ≈ sign changes of du) — about ±1 for a full loop.
pub fn loop_area(r: &[f64], u: &[f64]) -> f64 {
    let mut area = 0.0;
    let mut reversals = 0usize;
    let mut last = 0.0;
    for i in 1..r.len().min(u.len()) {
        let du = u[i] - u[i - 1];
        area += 0.5 * (r[i] + r[i - 1]) * du;
        if du * last < 0.0 {
            reversals += 1;
        }
        if du != 0.0 {
            last = du;
        }
    }
    let range = u.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - u.iter().cloned().fold(f64::INFINITY, f64::min);
    let norm = rms(r) * range * (reversals.max(1) as f64 / 2.0).max(1.0);
    if norm > 0.0 {
        area / norm
    } else {
        0.0
    }
}

/// Power spectrum of `x` (mean removed, Hann window, zero-padded to a power of two, at most
/// 2¹⁸ samples from the start): (frequencies [Hz], power).
pub fn spectrum(x: &[f64], dt_s: f64) -> (Vec<f64>, Vec<f64>) {
    let n = x.len().min(1 << 18);
    if n < 8 {
        return (vec![], vec![]);
    }
    let size = n.next_power_of_two();
    let m = mean(&x[..n]);
    let mut buf = vec![nalgebra::Complex::new(0.0, 0.0); size];
    for (i, b) in buf.iter_mut().take(n).enumerate() {
        let w = 0.5 - 0.5 * (2.0 * PI * i as f64 / n as f64).cos();
        b.re = (x[i] - m) * w;
    }
    crate::fft::fft(&mut buf);
    let half = size / 2;
    let f: Vec<f64> = (0..half).map(|k| k as f64 / (size as f64 * dt_s)).collect();
    let p: Vec<f64> = buf[..half].iter().map(|c| c.norm_sqr()).collect();
    (f, p)
}

/// The `count` largest local maxima of the power spectrum above 2 bins: (freq [Hz], power /
/// median power).
pub fn spectral_peaks(x: &[f64], dt_s: f64, count: usize) -> Vec<(f64, f64)> {
    let (f, p) = spectrum(x, dt_s);
    if p.len() < 8 {
        return vec![];
    }
    let mut sorted = p.clone();
    sorted.sort_by(|a, b| a.total_cmp(b));
    let median = sorted[sorted.len() / 2].max(1e-300);
    let mut peaks: Vec<(f64, f64)> = (3..p.len() - 1)
        .filter(|&k| p[k] >= p[k - 1] && p[k] >= p[k + 1])
        .map(|k| (f[k], p[k] / median))
        .collect();
    peaks.sort_by(|a, b| b.1.total_cmp(&a.1));
    // Keep peaks at least 5 % apart in frequency.
    let mut out: Vec<(f64, f64)> = Vec::new();
    for pk in peaks {
        if out.iter().all(|o| (o.0 - pk.0).abs() > 0.05 * o.0) {
            out.push(pk);
        }
        if out.len() == count {
            break;
        }
    }
    out
}

/// Lag [samples] in −max..=max maximising the correlation of `a[i]` with `b[i − lag]`.
pub fn best_lag(a: &[f64], b: &[f64], max: usize) -> i64 {
    let n = a.len().min(b.len());
    let mut best = (0i64, f64::NEG_INFINITY);
    for lag in -(max as i64)..=(max as i64) {
        let (mut s, mut cnt) = (0.0, 0usize);
        for i in 0..n {
            let j = i as i64 - lag;
            if j >= 0 && (j as usize) < n {
                s += a[i] * b[j as usize];
                cnt += 1;
            }
        }
        if cnt > 0 && s / cnt as f64 > best.1 {
            best = (lag, s / cnt as f64);
        }
    }
    best.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peak_lag_and_whiteness() {
        let dt = 1e-3;
        let x: Vec<f64> = (0..4096)
            .map(|i| (2.0 * PI * 50.0 * i as f64 * dt).sin())
            .collect();
        let pk = spectral_peaks(&x, dt, 1);
        assert!((pk[0].0 - 50.0).abs() < 0.5, "{pk:?}");
        let y: Vec<f64> = (0..4096)
            .map(|i| if i >= 3 { x[i - 3] } else { 0.0 })
            .collect();
        assert_eq!(best_lag(&y, &x, 10), 3);
        // A sine is anything but white; χ² tail sanity: P(χ²(20) > 31.41) = 0.05.
        assert!(ljung_box(&x, 20).1 < 1e-6);
        assert!((chi2_sf(31.41, 20.0) - 0.05).abs() < 0.003);
    }
}
