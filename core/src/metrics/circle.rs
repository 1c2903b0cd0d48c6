//! Paper 000's circle-tracking metrics (Tables 7–8), in the implementable form of
//! docs/papers.md §1(e). With measured plate positions p_k [m], commanded centre c and radius
//! R_d, the radial error is e_k = ‖p_k − c‖ − R_d and
//! - tracking accuracy  = |mean_k e_k|  ("mean error of the actual tracked radius");
//! - tracking precision = RMS(e_k)      ("mean square error", reported in nm, hence a root);
//!   std(e_k) is returned too, the other possible reading (precision² = accuracy² + std²);
//! - homing accuracy    = ‖mean(p over the last W samples) − mean(p over the first W)‖.
//!   Averaging windows rather than single samples, because Table 8's 0.05 nm homing is far
//!   below any single-sample noise floor (≈ 40 nm precision): the paper must have averaged.
//! - 1st DLM (nm)       = max(δ_pr) − min(δ_pr) over the run, per chain, worst chain reported.

use super::MetricsError;

/// Circle-tracking metrics of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CircleMetrics {
    /// |mean radial error| [m].
    pub tracking_accuracy_m: f64,
    /// RMS radial error [m].
    pub tracking_precision_m: f64,
    /// Standard deviation of the radial error (population, 1/N) [m].
    pub radial_std_m: f64,
    /// Distance between the mean end and mean start positions over the window [m].
    pub homing_accuracy_m: f64,
}

/// Circle metrics of sampled positions [m] against the commanded `centre` [m] and `radius`
/// [m], homing averaged over `window` samples at each end (1 ≤ window ≤ samples/2).
pub fn circle_metrics(
    positions: &[[f64; 2]],
    centre: [f64; 2],
    radius: f64,
    window: usize,
) -> Result<CircleMetrics, MetricsError> {
    const METRIC: &str = "circle metrics";
    let not_finite = |what: String, value: f64| {
        Err(MetricsError::NotFinite {
            metric: METRIC,
            what,
            value,
        })
    };
    if positions.is_empty() {
        return Err(MetricsError::Empty { metric: METRIC });
    }
    for (name, v) in [
        ("centre.x", centre[0]),
        ("centre.y", centre[1]),
        ("radius", radius),
    ] {
        if !v.is_finite() {
            return not_finite(name.into(), v);
        }
    }
    for (k, p) in positions.iter().enumerate() {
        for (axis, &v) in ["x", "y"].iter().zip(p) {
            if !v.is_finite() {
                return not_finite(format!("positions[{k}].{axis}"), v);
            }
        }
    }
    let n = positions.len();
    if window == 0 || window > n / 2 {
        return Err(MetricsError::BadWindow {
            metric: METRIC,
            window,
            samples: n,
        });
    }
    let errors: Vec<f64> = positions
        .iter()
        .map(|p| (p[0] - centre[0]).hypot(p[1] - centre[1]) - radius)
        .collect();
    let mean = errors.iter().sum::<f64>() / n as f64;
    let mean_sq = errors.iter().map(|e| e * e).sum::<f64>() / n as f64;
    // Two-pass variance: exact-circle runs must give 0, not a cancellation residue.
    let var = errors.iter().map(|e| (e - mean) * (e - mean)).sum::<f64>() / n as f64;
    let mean_of = |ps: &[[f64; 2]]| {
        let s = ps
            .iter()
            .fold([0.0, 0.0], |a, p| [a[0] + p[0], a[1] + p[1]]);
        [s[0] / ps.len() as f64, s[1] / ps.len() as f64]
    };
    let start = mean_of(&positions[..window]);
    let end = mean_of(&positions[n - window..]);
    Ok(CircleMetrics {
        tracking_accuracy_m: mean.abs(),
        tracking_precision_m: mean_sq.sqrt(),
        radial_std_m: var.sqrt(),
        homing_accuracy_m: (end[0] - start[0]).hypot(end[1] - start[1]),
    })
}

/// max − min of `values` [their unit]; 0 for an empty slice, NaN if any value is NaN (so a
/// corrupted record cannot pass as a small variation).
pub fn peak_to_peak(values: &[f64]) -> f64 {
    if values.iter().any(|v| v.is_nan()) {
        return f64::NAN;
    }
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    if values.is_empty() {
        0.0
    } else {
        hi - lo
    }
}

/// Paper 000's "1st DLM (nm)" column: the preload-displacement variation max(δ_pr) − min(δ_pr)
/// over the run of each chain [m], reported as the largest over the chains [m].
pub fn first_dlm_variation<S: AsRef<[f64]>>(chains: &[S]) -> Result<f64, MetricsError> {
    const METRIC: &str = "first-DLM variation";
    if chains.is_empty() {
        return Err(MetricsError::Empty { metric: METRIC });
    }
    let mut worst = 0.0_f64;
    for (i, chain) in chains.iter().enumerate() {
        let values = chain.as_ref();
        if values.is_empty() {
            return Err(MetricsError::Empty { metric: METRIC });
        }
        if let Some(k) = values.iter().position(|v| !v.is_finite()) {
            return Err(MetricsError::NotFinite {
                metric: METRIC,
                what: format!("chain {i} δ_pr[{k}]"),
                value: values[k],
            });
        }
        worst = worst.max(peak_to_peak(values));
    }
    Ok(worst)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, Normal};
    use std::f64::consts::PI;

    const R: f64 = 25e-6;
    const C: [f64; 2] = [3e-6, -7e-6];

    /// n points on a circle of radius `r` about C, radius perturbed per sample by `dr(k)`.
    fn circle(n: usize, r: f64, mut dr: impl FnMut(usize) -> f64) -> Vec<[f64; 2]> {
        (0..n)
            .map(|k| {
                let a = 2.0 * PI * k as f64 / n as f64;
                let rk = r + dr(k);
                [C[0] + rk * a.cos(), C[1] + rk * a.sin()]
            })
            .collect()
    }

    #[test]
    fn exact_circle_gives_zero() {
        let p = circle(10_000, R, |_| 0.0);
        let m = circle_metrics(&p, C, R, 10).unwrap();
        assert!(
            m.tracking_accuracy_m < 1e-18
                && m.tracking_precision_m < 1e-18
                && m.radial_std_m < 1e-18,
            "{m:?}"
        );
        // Windows at both ends straddle the start point symmetrically only to O(window/n):
        // mean of 10 samples at angle 0..9·Δ vs the 10 before 2π, ≈ R·(10·Δ) = R·2π·10/n.
        assert!(
            m.homing_accuracy_m < R * 2.0 * PI * 10.0 / 10_000.0 * 1.01,
            "{}",
            m.homing_accuracy_m
        );
    }

    #[test]
    fn radius_offset_gives_accuracy_and_precision_epsilon() {
        let eps = 7.5e-9; // Table 7's 7.5 nm at 2 µm/s
        let p = circle(20_000, R + eps, |_| 0.0);
        let m = circle_metrics(&p, C, R, 1).unwrap();
        assert!((m.tracking_accuracy_m - eps).abs() < 1e-15, "{m:?}");
        assert!((m.tracking_precision_m - eps).abs() < 1e-15);
        assert!(m.radial_std_m < 1e-15);
        // Too small a circle: accuracy is the magnitude.
        let m = circle_metrics(&circle(1000, R - eps, |_| 0.0), C, R, 1).unwrap();
        assert!((m.tracking_accuracy_m - eps).abs() < 1e-15);
    }

    #[test]
    fn radial_noise_sigma_gives_precision_sigma() {
        let sigma = 40e-9;
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let normal = Normal::new(0.0, sigma).unwrap();
        let p = circle(100_000, R, |_| normal.sample(&mut rng));
        let m = circle_metrics(&p, C, R, 1000).unwrap();
        assert!((m.tracking_precision_m / sigma - 1.0).abs() < 0.02, "{m:?}");
        assert!((m.radial_std_m / sigma - 1.0).abs() < 0.02);
        assert!(m.tracking_accuracy_m < 4.0 * sigma / (100_000f64).sqrt());
        // precision² = accuracy² + std² (an identity of the definitions).
        let lhs = m.tracking_precision_m.powi(2);
        let rhs = m.tracking_accuracy_m.powi(2) + m.radial_std_m.powi(2);
        assert!((lhs - rhs).abs() < 1e-12 * lhs);
    }

    #[test]
    fn homing_detects_a_shifted_end_segment() {
        // Start and end parked at the same nominal point; the end segment is displaced.
        let (dx, dy) = (3e-9, -4e-9);
        let mut p = vec![[C[0] + R, C[1]]; 50];
        p.extend(circle(1000, R, |_| 0.0));
        p.extend(vec![[C[0] + R + dx, C[1] + dy]; 50]);
        let m = circle_metrics(&p, C, R, 50).unwrap();
        assert!(
            (m.homing_accuracy_m - 5e-9).abs() < 1e-15,
            "{}",
            m.homing_accuracy_m
        );
        // Only the end windows count: disturbing the middle of the run changes nothing.
        for q in &mut p[50..1050] {
            q[0] += 1e-6;
        }
        let m2 = circle_metrics(&p, C, R, 50).unwrap();
        assert_eq!(m2.homing_accuracy_m, m.homing_accuracy_m);
        // Averaging matters: parked noise of σ = 40 nm at both ends, 5 nm shift at the end.
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let normal = Normal::new(0.0, 40e-9).unwrap();
        let mut noisy = Vec::new();
        for k in 0..40_000 {
            let shift = if k >= 20_000 { [dx, dy] } else { [0.0, 0.0] };
            noisy.push([
                C[0] + R + shift[0] + normal.sample(&mut rng),
                C[1] + shift[1] + normal.sample(&mut rng),
            ]);
        }
        let single = circle_metrics(&noisy, C, R, 1).unwrap().homing_accuracy_m;
        let averaged = circle_metrics(&noisy, C, R, 20_000)
            .unwrap()
            .homing_accuracy_m;
        // Averaging 20 000 samples per end: noise on the difference ≈ 40 nm·√(2/20 000) = 0.4 nm.
        assert!((averaged - 5e-9).abs() < 1.5e-9, "averaged {averaged:e}");
        assert!(
            single > 10e-9,
            "single-sample homing {single:e} should be noise-dominated"
        );
    }

    #[test]
    fn bad_input_is_rejected() {
        let p = circle(100, R, |_| 0.0);
        assert_eq!(
            circle_metrics(&[], C, R, 1).unwrap_err(),
            MetricsError::Empty {
                metric: "circle metrics"
            }
        );
        let mut q = p.clone();
        q[17][1] = f64::NAN;
        let e = circle_metrics(&q, C, R, 1).unwrap_err();
        assert!(e.to_string().contains("positions[17].y"), "{e}");
        assert!(circle_metrics(&p, C, f64::NAN, 1).is_err());
        let e = circle_metrics(&p, C, R, 51).unwrap_err();
        assert_eq!(
            e,
            MetricsError::BadWindow {
                metric: "circle metrics",
                window: 51,
                samples: 100
            }
        );
        assert!(circle_metrics(&p, C, R, 0).is_err());
        assert!(circle_metrics(&p, C, R, 50).is_ok());
    }

    #[test]
    fn peak_to_peak_and_first_dlm() {
        assert_eq!(peak_to_peak(&[3.0, -1.0, 2.0]), 4.0);
        assert_eq!(peak_to_peak(&[]), 0.0);
        assert!(peak_to_peak(&[1.0, f64::NAN]).is_nan());
        // Three chains, worst is chain 1 with 793 nm (Table 7's value at 1 µm/s).
        let chains = vec![vec![0.0, 740e-9, 10e-9], vec![-3e-9, 790e-9], vec![5e-9]];
        assert!((first_dlm_variation(&chains).unwrap() - 793e-9).abs() < 1e-20);
        assert!(first_dlm_variation::<Vec<f64>>(&[]).is_err());
        let e = first_dlm_variation(&[vec![0.0], vec![1.0, f64::INFINITY]]).unwrap_err();
        assert!(e.to_string().contains("chain 1 δ_pr[1]"), "{e}");
    }
}
