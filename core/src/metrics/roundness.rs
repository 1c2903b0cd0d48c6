//! Out-of-roundness the way a roundness instrument (Talyrond, paper 002 Fig. 18) computes it,
//! ISO 12181: the least-squares reference circle (LSC) of the measured profile and the
//! peak-to-valley radial deviation from it (RONt), optionally after the instrument's Gaussian
//! low-pass filter in undulations per revolution (UPR). Paper 002 does not say which filter
//! its Talyrond used; docs/papers.md §3(f) suggests stating one, 1–50 UPR being the usual.
//!
//! Steps, as an instrument does them:
//! 1. LSC of the raw points: algebraic (Kåsa) fit as the start, then Gauss–Newton on the
//!    geometric residuals ‖p − c‖ − R (the true least-squares circle);
//! 2. the polar profile about the LSC centre, averaged into `bins` equal angular cells (cells
//!    without a point are interpolated between their neighbours around the circle);
//! 3. the filter on the profile's Fourier series: harmonic k is weighted by the ISO 12181-2
//!    Gaussian transmission exp(−ln2·(k/λc)²), 50 % at the cut-off λc; harmonics 0 and 1 are
//!    removed, which re-references the filtered profile to its own (limaçon) LSC;
//! 4. RONt = max − min of the profile.
//!
//! The polar chart of these profiles is drawn by `flexstage_analyse::roundness`.

use std::f64::consts::PI;

use super::MetricsError;

/// A least-squares reference circle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LsCircle {
    /// Centre (x, y) [m].
    pub centre: [f64; 2],
    /// Radius [m].
    pub radius_m: f64,
}

/// A polar profile on a uniform angular grid: deviation from the reference circle per angle.
#[derive(Debug, Clone, PartialEq)]
pub struct PolarProfile {
    /// Angles θ_j = 2πj/N about the reference centre [rad].
    pub angles_rad: Vec<f64>,
    /// Radial deviations from the reference circle [m].
    pub deviations_m: Vec<f64>,
}

/// Out-of-roundness of one profile.
#[derive(Debug, Clone, PartialEq)]
pub struct Roundness {
    /// The least-squares reference circle of the raw points.
    pub reference: LsCircle,
    /// Peak-to-valley deviation from the reference (RONt) [m].
    pub peak_to_valley_m: f64,
    /// The (filtered) profile the RONt is taken from.
    pub profile: PolarProfile,
    /// Gaussian low-pass cut-off used [UPR], None = unfiltered.
    pub cutoff_upr: Option<f64>,
}

fn check_points(metric: &'static str, points: &[[f64; 2]]) -> Result<(), MetricsError> {
    if points.len() < 3 {
        return Err(MetricsError::Empty { metric });
    }
    for (k, p) in points.iter().enumerate() {
        for (axis, &v) in ["x", "y"].iter().zip(p) {
            if !v.is_finite() {
                return Err(MetricsError::NotFinite {
                    metric,
                    what: format!("points[{k}].{axis}"),
                    value: v,
                });
            }
        }
    }
    Ok(())
}

/// The least-squares circle through `points` [m] (≥ 3, not collinear).
pub fn least_squares_circle(points: &[[f64; 2]]) -> Result<LsCircle, MetricsError> {
    const METRIC: &str = "least-squares circle (needs ≥ 3 points)";
    check_points(METRIC, points)?;
    let n = points.len() as f64;
    // Centre the data: the algebraic fit's normal equations are then well conditioned.
    let m = points
        .iter()
        .fold([0.0, 0.0], |a, p| [a[0] + p[0] / n, a[1] + p[1] / n]);
    // Kåsa: x² + y² + D·x + E·y + F = 0 in least squares.
    let mut ata = nalgebra::Matrix3::<f64>::zeros();
    let mut atb = nalgebra::Vector3::<f64>::zeros();
    for p in points {
        let (x, y) = (p[0] - m[0], p[1] - m[1]);
        let row = nalgebra::Vector3::new(x, y, 1.0);
        ata += row * row.transpose();
        atb += row * (-(x * x + y * y));
    }
    let collinear = || MetricsError::NotFinite {
        metric: METRIC,
        what: "circle fit (points collinear or coincident?)".into(),
        value: f64::NAN,
    };
    let sol = ata.lu().solve(&atb).ok_or_else(collinear)?;
    let (mut cx, mut cy) = (-sol[0] / 2.0, -sol[1] / 2.0);
    let r2 = cx * cx + cy * cy - sol[2];
    if !(r2.is_finite() && r2 > 0.0) {
        return Err(collinear());
    }
    let mut r = r2.sqrt();
    // Gauss–Newton on d_i = ‖p_i − c‖ − R; converges in a few steps from the Kåsa start.
    for _ in 0..50 {
        let mut jtj = nalgebra::Matrix3::<f64>::zeros();
        let mut jtr = nalgebra::Vector3::<f64>::zeros();
        for p in points {
            let (dx, dy) = (p[0] - m[0] - cx, p[1] - m[1] - cy);
            let rho = (dx * dx + dy * dy).sqrt();
            if rho == 0.0 {
                continue;
            }
            let j = nalgebra::Vector3::new(-dx / rho, -dy / rho, -1.0);
            jtj += j * j.transpose();
            jtr += j * (rho - r);
        }
        let Some(step) = jtj.lu().solve(&(-jtr)) else {
            break;
        };
        cx += step[0];
        cy += step[1];
        r += step[2];
        if step.norm() <= 1e-15 * r.max(1e-300) {
            break;
        }
    }
    if !(r.is_finite() && r > 0.0) {
        return Err(collinear());
    }
    Ok(LsCircle {
        centre: [cx + m[0], cy + m[1]],
        radius_m: r,
    })
}

/// Out-of-roundness of the closed profile `points` [m] with `bins` angular cells (≥ 16) and an
/// optional Gaussian low-pass cut-off `cutoff_upr` [UPR] (> 0, finite).
pub fn roundness(
    points: &[[f64; 2]],
    bins: usize,
    cutoff_upr: Option<f64>,
) -> Result<Roundness, MetricsError> {
    const METRIC: &str = "out-of-roundness";
    check_points(METRIC, points)?;
    if bins < 16 {
        return Err(MetricsError::BadWindow {
            metric: "out-of-roundness angular cells (need ≥ 16)",
            window: bins,
            samples: points.len(),
        });
    }
    if let Some(c) = cutoff_upr {
        if !(c.is_finite() && c > 0.0) {
            return Err(MetricsError::NotFinite {
                metric: METRIC,
                what: "cutoff_upr (must be finite and > 0)".into(),
                value: c,
            });
        }
    }
    let reference = least_squares_circle(points)?;
    let [cx, cy] = reference.centre;
    let mut sum = vec![0.0; bins];
    let mut count = vec![0usize; bins];
    for p in points {
        let th = (p[1] - cy).atan2(p[0] - cx).rem_euclid(2.0 * PI);
        let j = ((th / (2.0 * PI) * bins as f64) as usize).min(bins - 1);
        sum[j] += (p[0] - cx).hypot(p[1] - cy) - reference.radius_m;
        count[j] += 1;
    }
    let filled: Vec<usize> = (0..bins).filter(|&j| count[j] > 0).collect();
    let mut dev = vec![0.0; bins];
    for j in 0..bins {
        if count[j] > 0 {
            dev[j] = sum[j] / count[j] as f64;
        }
    }
    // Empty cells: linear interpolation between the nearest filled cells, around the circle.
    for j in (0..bins).filter(|&j| count[j] == 0) {
        let k = filled.partition_point(|&f| f < j);
        let (a, b) = (
            filled[(k + filled.len() - 1) % filled.len()],
            filled[k % filled.len()],
        );
        let span = (b + bins - a) % bins;
        let w = if span == 0 {
            0.0
        } else {
            ((j + bins - a) % bins) as f64 / span as f64
        };
        dev[j] = dev[a] + (dev[b] - dev[a]) * w;
    }
    let deviations_m = filter_profile(&dev, cutoff_upr);
    let angles_rad: Vec<f64> = (0..bins)
        .map(|j| 2.0 * PI * (j as f64 + 0.5) / bins as f64)
        .collect();
    let profile = PolarProfile {
        angles_rad,
        deviations_m,
    };
    let peak_to_valley_m = super::circle::peak_to_peak(&profile.deviations_m);
    Ok(Roundness {
        reference,
        peak_to_valley_m,
        profile,
        cutoff_upr,
    })
}

/// Fourier-series filter of a uniformly sampled closed profile: harmonics 0 and 1 removed,
/// the others weighted by the Gaussian transmission (all kept at weight 1 if no cut-off).
fn filter_profile(dev: &[f64], cutoff_upr: Option<f64>) -> Vec<f64> {
    let n = dev.len();
    let kmax = n / 2;
    let mut out = vec![0.0; n];
    for k in 2..=kmax {
        let w = cutoff_upr.map_or(1.0, |c| (-(2f64.ln()) * (k as f64 / c).powi(2)).exp());
        if w < 1e-12 {
            break;
        }
        let (mut a, mut b) = (0.0, 0.0);
        for (j, d) in dev.iter().enumerate() {
            let (s, c) = (2.0 * PI * (k * j) as f64 / n as f64).sin_cos();
            a += d * c;
            b += d * s;
        }
        // Nyquist harmonic (k = n/2 for even n) has no sine part and half the weight.
        let scale = if 2 * k == n { 1.0 } else { 2.0 } / n as f64;
        for (j, o) in out.iter_mut().enumerate() {
            let (s, c) = (2.0 * PI * (k * j) as f64 / n as f64).sin_cos();
            *o += w * scale * (a * c + b * s);
        }
    }
    out
}

/// Harmonic `k` of a profile as d(θ) ≈ A·sin(kθ + φ): (A [m], φ [rad]).
pub fn harmonic(profile: &PolarProfile, k: u32) -> (f64, f64) {
    let n = profile.deviations_m.len() as f64;
    let (mut c, mut s) = (0.0, 0.0);
    for (th, d) in profile.angles_rad.iter().zip(&profile.deviations_m) {
        c += 2.0 / n * d * (k as f64 * th).cos();
        s += 2.0 / n * d * (k as f64 * th).sin();
    }
    (c.hypot(s), c.atan2(s))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, Normal};

    /// `n` points of r(θ) = R + dr(θ) about `c`.
    fn profile(n: usize, c: [f64; 2], r: f64, dr: impl Fn(f64) -> f64) -> Vec<[f64; 2]> {
        (0..n)
            .map(|k| {
                let th = 2.0 * PI * k as f64 / n as f64;
                let rr = r + dr(th);
                [c[0] + rr * th.cos(), c[1] + rr * th.sin()]
            })
            .collect()
    }

    #[test]
    fn exact_circle_is_recovered_and_perfectly_round() {
        let p = profile(1000, [3e-3, -2e-3], 0.025, |_| 0.0);
        let r = roundness(&p, 360, None).unwrap();
        assert!((r.reference.radius_m - 0.025).abs() < 1e-15);
        assert!((r.reference.centre[0] - 3e-3).abs() < 1e-15);
        assert!(r.peak_to_valley_m < 1e-15, "{}", r.peak_to_valley_m);
    }

    #[test]
    fn eccentric_noisy_arc_fit_is_geometric_least_squares() {
        // Half circle with noise: the Kåsa start is biased, Gauss–Newton is not.
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let nrm = Normal::new(0.0, 1e-6).unwrap();
        let pts: Vec<[f64; 2]> = (0..2000)
            .map(|k| {
                let th = PI * k as f64 / 2000.0;
                let r = 0.01 + nrm.sample(&mut rng);
                [1.0 + r * th.cos(), 2.0 + r * th.sin()]
            })
            .collect();
        let c = least_squares_circle(&pts).unwrap();
        assert!((c.radius_m - 0.01).abs() < 2e-7, "{c:?}");
        // At the LS optimum the residuals sum to zero (∂/∂R of the cost).
        let s: f64 = pts
            .iter()
            .map(|p| (p[0] - c.centre[0]).hypot(p[1] - c.centre[1]) - c.radius_m)
            .sum();
        assert!(s.abs() < 1e-12, "{s}");
    }

    #[test]
    fn ellipse_and_lobing_give_their_peak_to_valley_and_harmonics() {
        // Two-lobed (elliptical) 2.5 µm amplitude + 5-lobed 1 µm, centre offset 40 µm.
        let p = profile(7200, [40e-6, 0.0], 0.025, |t| {
            2.5e-6 * (2.0 * t + 0.4).sin() + 1e-6 * (5.0 * t).cos()
        });
        let r = roundness(&p, 720, None).unwrap();
        let truth = super::super::circle::peak_to_peak(
            &(0..100_000)
                .map(|k| {
                    let t = 2.0 * PI * k as f64 / 1e5;
                    2.5e-6 * (2.0 * t + 0.4).sin() + 1e-6 * (5.0 * t).cos()
                })
                .collect::<Vec<_>>(),
        );
        assert!(
            (r.peak_to_valley_m - truth).abs() < 0.01e-6,
            "{} vs {truth}",
            r.peak_to_valley_m
        );
        let (a2, ph2) = harmonic(&r.profile, 2);
        assert!(
            (a2 - 2.5e-6).abs() < 0.01e-6 && (ph2 - 0.4).abs() < 0.01,
            "{a2} {ph2}"
        );
        // A 50 UPR Gaussian passes 2 and 5 UPR almost fully (≥ 99.3 %) and kills 150 UPR.
        let q = profile(7200, [0.0, 0.0], 0.025, |t| {
            2.5e-6 * (2.0 * t).sin() + 1e-6 * (150.0 * t).sin()
        });
        let rf = roundness(&q, 720, Some(50.0)).unwrap();
        assert!(
            (rf.peak_to_valley_m - 5e-6).abs() < 0.02e-6,
            "{}",
            rf.peak_to_valley_m
        );
        let ru = roundness(&q, 720, None).unwrap();
        assert!(ru.peak_to_valley_m > 6.5e-6, "{}", ru.peak_to_valley_m);
        // Transmission at the cut-off is 50 %.
        let c = profile(7200, [0.0, 0.0], 0.025, |t| 1e-6 * (50.0 * t).sin());
        let (a50, _) = harmonic(&roundness(&c, 720, Some(50.0)).unwrap().profile, 50);
        assert!((a50 - 0.5e-6).abs() < 0.01e-6, "{a50}");
    }

    #[test]
    fn sparse_points_are_interpolated_and_bad_input_is_named() {
        // 100 points into 360 cells: interpolation keeps a smooth 2-lobe profile's PV.
        let p = profile(100, [0.0, 0.0], 0.02, |t| 1e-6 * (2.0 * t).cos());
        let r = roundness(&p, 360, None).unwrap();
        assert!(
            (r.peak_to_valley_m - 2e-6).abs() < 0.01e-6,
            "{}",
            r.peak_to_valley_m
        );
        let mut q = p.clone();
        q[7][1] = f64::NAN;
        let e = roundness(&q, 360, None).unwrap_err().to_string();
        assert!(e.contains("points[7].y"), "{e}");
        assert!(roundness(&p[..2], 360, None).is_err());
        assert!(roundness(&p, 8, None).is_err());
        assert!(roundness(&p, 360, Some(-1.0)).is_err());
        let line: Vec<[f64; 2]> = (0..10).map(|k| [k as f64, 2.0 * k as f64]).collect();
        assert!(least_squares_circle(&line).is_err());
    }
}
