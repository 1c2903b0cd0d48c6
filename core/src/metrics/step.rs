//! Overshoot, peak and settling of one step response — the one step-metrics type, used by the
//! hexapod's valve steps (paper 002) and by `analyse` on recorded command/measurement steps.

/// Metrics of a response `y` stepping from `from` to `to` (Δ = to − from), time from the
/// step's start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepMetrics {
    /// Largest excursion past `to` in the direction of Δ, as a fraction of |Δ| (negative when
    /// the response never reaches `to`) [-].
    pub overshoot: f64,
    /// Time of that excursion [s].
    pub peak_time_s: f64,
    /// Half-width of the settling band around `to` [unit of y].
    pub band: f64,
    /// Time until `y` last enters the band; None when it is outside at the last sample [s].
    pub settling_s: Option<f64>,
}

/// The metrics of `y` sampled at `t` [s] (the step starts at `t[0]`), stepping from `from` to
/// `to` with the settling band ±`band` [unit of y]. `t` and `y` have the same length ≥ 1.
pub fn step_metrics(t: &[f64], y: &[f64], from: f64, to: f64, band: f64) -> StepMetrics {
    let delta = to - from;
    let n = t.len().min(y.len());
    let (mut k_peak, mut peak) = (0, f64::NEG_INFINITY);
    for (k, v) in y[..n].iter().enumerate() {
        let past = delta.signum() * (v - to);
        if past > peak {
            (k_peak, peak) = (k, past);
        }
    }
    let settling_s = match y[..n].iter().rposition(|v| (v - to).abs() > band) {
        None => Some(0.0),
        Some(k) if k + 1 < n => Some(t[k + 1] - t[0]),
        Some(_) => None,
    };
    StepMetrics {
        overshoot: peak / delta.abs(),
        peak_time_s: t.get(k_peak).map_or(0.0, |tk| tk - t[0]),
        band,
        settling_s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sampled_second_order_step_has_its_textbook_overshoot_and_settling() {
        // ζ = 0.2, ω_n = 10 rad/s: overshoot exp(−πζ/√(1−ζ²)) = 52.66 %, peak at π/ω_d.
        let (z, wn) = (0.2f64, 10.0f64);
        let wd = wn * (1.0 - z * z).sqrt();
        let t: Vec<f64> = (0..20_000).map(|k| k as f64 * 1e-4).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&t| {
                3.0 - 2.0 * (-z * wn * t).exp() * ((wd * t).cos() + z * wn / wd * (wd * t).sin())
            })
            .collect();
        let m = step_metrics(&t, &y, 1.0, 3.0, 0.04);
        let os = (-std::f64::consts::PI * z / (1.0 - z * z).sqrt()).exp();
        assert!((m.overshoot - os).abs() < 1e-4, "{m:?}");
        assert!(
            (m.peak_time_s - std::f64::consts::PI / wd).abs() < 2e-4,
            "{m:?}"
        );
        // The 2 % envelope bound 4/(ζω_n) = 2 s is an upper bound on the settling time.
        let ts = m.settling_s.unwrap();
        assert!(ts > 1.0 && ts < 2.0, "{m:?}");
        let m = step_metrics(&t[..2000], &y[..2000], 1.0, 3.0, 0.04);
        assert_eq!(m.settling_s, None);
    }
}
