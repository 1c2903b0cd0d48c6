//! Sample-by-sample building blocks of the replay simulator: the exact zero-order-hold
//! response of an actuator line's linear modes, a fractional delay, the play and Preisach
//! operators and a first-order lag.
//!
//! Sampling convention (the one a DAQ has): a command written at t_i is held until t_{i+1},
//! and the measurement sampled at t_i reflects the commands up to t_{i−1}. The filters here
//! take their input already on that footing — `x[i]` is the value held over (t_{i−1}, t_i] —
//! so a linear block driven by it is exact (no Tustin warping, no half-sample phase error).

use std::f64::consts::PI;

use nalgebra::DMatrix;

use crate::linear_dynamics::DiscreteMechanics;

/// One second-order mode ω²/(s² + 2ζωs + ω²): natural frequency [Hz] and damping ratio [-].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mode {
    /// Natural frequency [Hz].
    pub freq_hz: f64,
    /// Damping ratio [-].
    pub zeta: f64,
}

/// An added mode of a line: y = q + w·(H_r q − q), H_r driven by the line's own response q.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AddedMode {
    /// The mode.
    pub mode: Mode,
    /// Weight w of its contribution [-].
    pub weight: f64,
}

/// Response of an actuator line to the held input `x` (see the module's convention): the
/// line's own mode (`None` = quasi-static) in series with added modes that it drives, as
/// one linear system discretised exactly for a zero-order-hold input (Van Loan, through
/// [`DiscreteMechanics`]). The added modes are driven by the line's continuous response, not
/// by a held signal, which is why they are part of the same state space rather than filters
/// applied afterwards. Started at rest at the first sample's static equilibrium (DC gain 1).
/// Modes at or above the Nyquist frequency are outside the record's band and are left out
/// (quasi-static). Returns `None` for a non-finite or non-positive mode.
pub fn line_response(
    x: &[f64],
    line: Option<Mode>,
    added: &[AddedMode],
    dt_s: f64,
) -> Option<Vec<f64>> {
    let nyquist_hz = 0.5 / dt_s;
    let in_band = |m: &Mode| -> Option<bool> {
        if !(m.freq_hz > 0.0 && m.zeta > 0.0 && m.freq_hz.is_finite() && m.zeta.is_finite()) {
            return None;
        }
        Some(m.freq_hz < nyquist_hz)
    };
    let line = match line {
        Some(m) if in_band(&m)? => Some(m),
        _ => None,
    };
    let mut kept = Vec::with_capacity(added.len());
    for a in added {
        if !a.weight.is_finite() {
            return None;
        }
        if in_band(&a.mode)? {
            kept.push(*a);
        }
    }
    if x.is_empty() || (line.is_none() && kept.is_empty()) {
        return Some(x.to_vec());
    }
    // Coordinates: q_0 the line mode (when it has one), then one per added mode.
    let off = usize::from(line.is_some());
    let n = off + kept.len();
    let w = |m: &Mode| 2.0 * PI * m.freq_hz;
    let mut c = DMatrix::zeros(n, n);
    let mut k = DMatrix::zeros(n, n);
    let mut b = DMatrix::zeros(n, 1);
    if let Some(m) = &line {
        c[(0, 0)] = 2.0 * m.zeta * w(m);
        k[(0, 0)] = w(m).powi(2);
        b[(0, 0)] = w(m).powi(2);
    }
    for (j, a) in kept.iter().enumerate() {
        let (r, wr) = (off + j, w(&a.mode));
        c[(r, r)] = 2.0 * a.mode.zeta * wr;
        k[(r, r)] = wr * wr;
        if line.is_some() {
            k[(r, 0)] = -wr * wr;
        } else {
            b[(r, 0)] = wr * wr;
        }
    }
    let sys = DiscreteMechanics::new(&DMatrix::identity(n, n), &c, &k, &b, dt_s).ok()?;
    // Flat copies: the loop below runs a million samples per line.
    let dim = 2 * n;
    let ad: Vec<f64> = (0..dim * dim).map(|i| sys.ad[(i / dim, i % dim)]).collect();
    let bd: Vec<f64> = (0..dim).map(|i| sys.bd[(i, 0)]).collect();
    let mut s = vec![0.0; dim];
    s[..n].iter_mut().for_each(|v| *v = x[0]);
    let mut next = vec![0.0; dim];
    let out = |s: &[f64], xi: f64| -> f64 {
        let q0 = if line.is_some() { s[0] } else { xi };
        q0 + kept
            .iter()
            .enumerate()
            .map(|(j, a)| a.weight * (s[off + j] - q0))
            .sum::<f64>()
    };
    if dim == 2 && kept.is_empty() {
        // The line's mode alone (the common case, a million samples per candidate): the same
        // sums as below, in the same order, on scalars.
        let (a00, a01, a10, a11, b0, b1) = (ad[0], ad[1], ad[2], ad[3], bd[0], bd[1]);
        let (mut q, mut v) = (s[0], s[1]);
        return Some(
            x.iter()
                .map(|&xi| {
                    let q1 = (a00 * q + a01 * v) + b0 * xi;
                    v = (a10 * q + a11 * v) + b1 * xi;
                    q = q1;
                    q
                })
                .collect(),
        );
    }
    Some(
        x.iter()
            .map(|&xi| {
                for (r, nr) in next.iter_mut().enumerate() {
                    let row = &ad[r * dim..(r + 1) * dim];
                    *nr = row.iter().zip(&s).map(|(a, v)| a * v).sum::<f64>() + bd[r] * xi;
                }
                std::mem::swap(&mut s, &mut next);
                out(&s, xi)
            })
            .collect(),
    )
}

/// Forces on a line's moving part inside its mode, in displacement units (force over the
/// line's static stiffness): Coulomb friction F·tanh(q̇/v_s) of a guide, cable or seal, and a
/// cubic spring term β·q³/x_ref² (β > 0 adds displacement, as the static cubic correction).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ModeForces {
    /// Coulomb friction over stiffness F [m] and its smoothing velocity v_s [m/s].
    pub friction: Option<(f64, f64)>,
    /// Cubic coefficient β/x_ref² [1/m²].
    pub cubic_per_m2: f64,
    /// A current drive's output limit L [m] (displacement units) and the back-EMF part ζ_e of
    /// the mode's damping [-], which acts inside the limit: the drive's force is
    /// ω²·clamp(x − (2ζ_e/ω)·q̇, ±L).
    pub drive_limit: Option<(f64, f64)>,
}

/// The line's mode q̈ + 2ζ_mωq̇ + ω²(q − c·q³) = ω²(sat(x − (2ζ_e/ω)q̇) − F·tanh(q̇/v_s))
/// driven by the held input `x`, with ζ = ζ_m + ζ_e and sat the drive's limit (the identity
/// without one, which makes it the linear mode), RK4 with four substeps per sample (the
/// friction term is the stiffest, ω²F/v_s), started at rest at the first sample. Used instead of [`line_response`]'s exact linear update when
/// the line carries a force inside its mode (the DFM head's guide friction or flexure
/// stiffening act on the moving mass, not on the commanded displacement). `None` for a
/// non-finite result.
pub fn nonlinear_mode(x: &[f64], mode: Mode, forces: ModeForces, dt_s: f64) -> Option<Vec<f64>> {
    let w = 2.0 * PI * mode.freq_hz;
    let (f, vs) = forces.friction.unwrap_or((0.0, 1.0));
    let k3 = forces.cubic_per_m2;
    let (lim, ze) = forces.drive_limit.unwrap_or((f64::INFINITY, 0.0));
    // A fitted damping below the back-EMF part leaves no mechanical part (not a negative one).
    let ze = ze.min(mode.zeta);
    let (w2, c, de) = (w * w, 2.0 * (mode.zeta - ze) * w, 2.0 * ze / w);
    let acc = |q: f64, v: f64, u: f64| {
        let drive = (u - de * v).clamp(-lim, lim);
        w2 * (drive - f * (v / vs).tanh() - q + k3 * q * q * q) - c * v
    };
    let n_sub = 4;
    let h = dt_s / n_sub as f64;
    let (mut q, mut v) = (x.first().copied().unwrap_or(0.0), 0.0);
    let mut out = Vec::with_capacity(x.len());
    for &u in x {
        for _ in 0..n_sub {
            let (k1q, k1v) = (v, acc(q, v, u));
            let (k2q, k2v) = (
                v + 0.5 * h * k1v,
                acc(q + 0.5 * h * k1q, v + 0.5 * h * k1v, u),
            );
            let (k3q, k3v) = (
                v + 0.5 * h * k2v,
                acc(q + 0.5 * h * k2q, v + 0.5 * h * k2v, u),
            );
            let (k4q, k4v) = (v + h * k3v, acc(q + h * k3q, v + h * k3v, u));
            q += h / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
            v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        }
        if !q.is_finite() {
            return None;
        }
        out.push(q);
    }
    Some(out)
}

/// Second-order low-pass ω²/(s² + 2ζωs + ω²) of a *continuous* signal given by its samples
/// (Tustin with prewarping, DC gain 1, started at steady state): used only to shape
/// excitations, where the signal being filtered is not a held command.
pub fn second_order_lowpass(x: &[f64], freq_hz: f64, zeta: f64, dt_s: f64) -> Vec<f64> {
    let w = 2.0 * PI * freq_hz;
    if !(w > 0.0) || !(w * dt_s / 2.0 < 0.49 * PI) || x.is_empty() {
        // At or above Nyquist the mode is outside the record's band: quasi-static.
        return x.to_vec();
    }
    let k = w / (w * dt_s / 2.0).tan();
    let a0 = k * k + 2.0 * zeta * w * k + w * w;
    let b0 = w * w / a0;
    let (b1, b2) = (2.0 * b0, b0);
    let a1 = 2.0 * (w * w - k * k) / a0;
    let a2 = (k * k - 2.0 * zeta * w * k + w * w) / a0;
    let x0 = x[0];
    let mut s2 = (b2 - a2) * x0;
    let mut s1 = (b1 - a1) * x0 + s2;
    x.iter()
        .map(|&xi| {
            let y = b0 * xi + s1;
            s1 = b1 * xi - a1 * y + s2;
            s2 = b2 * xi - a2 * y;
            y
        })
        .collect()
}

/// The held-input footing of the convention: `x` delayed by one sample (the command written
/// at t_{i−1} is what acts over (t_{i−1}, t_i]); the first sample is held before the start.
pub fn held(x: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(x.len());
    if let Some(&first) = x.first() {
        out.push(first);
        out.extend_from_slice(&x[..x.len() - 1]);
    }
    out
}

/// x delayed by `delay_s` [s] with linear interpolation; before the start the first sample is
/// held.
pub fn fractional_delay(x: &[f64], delay_s: f64, dt_s: f64) -> Vec<f64> {
    let d = (delay_s / dt_s).max(0.0);
    let (whole, frac) = (d.floor() as usize, d - d.floor());
    (0..x.len())
        .map(|n| {
            if n < whole {
                return x[0];
            }
            let i = n - whole;
            let a = x[i];
            let b = if i >= 1 { x[i - 1] } else { x[0] };
            a + frac * (b - a)
        })
        .collect()
}

/// Play operator F_r of half-width `r` [m], memory starting centred on the first sample.
pub fn play(x: &[f64], r: f64) -> Vec<f64> {
    play_from(x, r, x.first().copied().unwrap_or(0.0))
}

/// Play operator F_r of half-width `r` [m] with its memory starting at `z0` [m] (clamped
/// into the band [x₀ − r, x₀ + r] at the first sample).
pub fn play_from(x: &[f64], r: f64, z0: f64) -> Vec<f64> {
    let mut z = z0;
    x.iter()
        .map(|&xi| {
            z = (xi - r).max((xi + r).min(z));
            z
        })
        .collect()
}

/// Classical Preisach operator on a grid of `n` × `n` relay hysterons (switch-up α ≥
/// switch-down β, both on [lo, hi] [m]) with weights `density(r, c)` [m] of each relay's
/// half-width r = (α − β)/2 and centre c = (α + β)/2 [m]: Σ μ·γ(x) [m]. Started demagnetised
/// at x[0] (relays centred below x[0] up, above down), so minor loops close (wiping-out and
/// congruency, what piezo stacks show).
pub fn preisach(
    x: &[f64],
    lo: f64,
    hi: f64,
    n: usize,
    density: impl Fn(f64, f64) -> f64,
) -> Vec<f64> {
    let step = (hi - lo) / n.max(1) as f64;
    let x0 = x.first().copied().unwrap_or(0.0);
    // (α, β, μ, state)
    let mut relays: Vec<(f64, f64, f64, f64)> = Vec::new();
    for i in 0..n {
        // j < i: no zero-width relays (those would be a reversible staircase, not a loop).
        for j in 0..i {
            let (a, b) = (lo + (i as f64 + 0.5) * step, lo + (j as f64 + 0.5) * step);
            let c = 0.5 * (a + b);
            let s = if c <= x0 { 1.0 } else { -1.0 };
            relays.push((a, b, density(0.5 * (a - b), c), s));
        }
    }
    x.iter()
        .map(|&xi| {
            relays
                .iter_mut()
                .map(|(a, b, mu, s)| {
                    if xi >= *a {
                        *s = 1.0;
                    } else if xi <= *b {
                        *s = -1.0;
                    }
                    *mu * *s
                })
                .sum()
        })
        .collect()
}

/// First-order lag τż + z = x (exact step response for a held input), started at x[0].
pub fn first_order_lag(x: &[f64], tau_s: f64, dt_s: f64) -> Vec<f64> {
    let d = -(-dt_s / tau_s.max(1e-12)).exp_m1();
    let mut z = x.first().copied().unwrap_or(0.0);
    x.iter()
        .map(|&xi| {
            z += (xi - z) * d;
            z
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lowpass_has_unit_dc_gain_and_resonant_peak() {
        let dt = 1e-4;
        let step: Vec<f64> = (0..20000).map(|n| if n < 10 { 0.0 } else { 1.0 }).collect();
        let y = second_order_lowpass(&step, 100.0, 0.05, dt);
        assert!((y.last().unwrap() - 1.0).abs() < 1e-3);
        // Overshoot of a ζ = 0.05 second-order step: exp(−ζπ/√(1−ζ²)) = 0.854.
        let peak = y.iter().cloned().fold(0.0, f64::max) - 1.0;
        assert!((peak - 0.854).abs() < 0.01, "overshoot {peak}");
    }

    /// A step held from t = 0: the sampled response of ω²/(s² + 2ζωs + ω²) is the analytic
    /// step response at the sample instants, to rounding, at a step of a fifth of the period.
    #[test]
    fn line_response_is_exact_for_held_steps() {
        let (f, zeta, dt) = (200.0, 0.05, 1e-3);
        let x: Vec<f64> = (0..400).map(|n| if n == 0 { 0.0 } else { 1.0 }).collect();
        let y = line_response(&x, Some(Mode { freq_hz: f, zeta }), &[], dt).unwrap();
        let w = 2.0 * PI * f;
        let wd = w * (1.0 - zeta * zeta).sqrt();
        for (n, yn) in y.iter().enumerate().skip(1) {
            // x[1] is held over (t_0, t_1]: at sample n the step has acted for n·dt.
            let t = n as f64 * dt;
            let exact =
                1.0 - (-zeta * w * t).exp() * ((wd * t).cos() + zeta * w / wd * (wd * t).sin());
            assert!((yn - exact).abs() < 1e-9, "n={n}: {yn} vs {exact}");
        }
    }

    /// An added mode driven by a quasi-static line is that mode alone (weight 1), and its
    /// DC gain is 1 either way.
    #[test]
    fn added_modes_keep_unit_dc_gain() {
        let x = vec![2.0; 3000];
        let m = Mode {
            freq_hz: 50.0,
            zeta: 0.1,
        };
        let y = line_response(
            &x,
            Some(Mode {
                freq_hz: 30.0,
                zeta: 0.7,
            }),
            &[AddedMode {
                mode: m,
                weight: 0.3,
            }],
            1e-3,
        )
        .unwrap();
        assert!(y.iter().all(|v| (v - 2.0).abs() < 1e-12));
        let mut step = vec![0.0; 3000];
        step[1..].iter_mut().for_each(|v| *v = 1.0);
        let a = line_response(
            &step,
            None,
            &[AddedMode {
                mode: m,
                weight: 1.0,
            }],
            1e-3,
        )
        .unwrap();
        let b = line_response(&step, Some(m), &[], 1e-3).unwrap();
        for (p, q) in a.iter().zip(&b) {
            assert!((p - q).abs() < 1e-12);
        }
        assert!((a[2999] - 1.0).abs() < 1e-6);
    }

    /// Without forces the RK4 mode is the exact one to integration error (1e-9 of the step).
    #[test]
    fn nonlinear_mode_without_forces_is_the_linear_mode() {
        let x: Vec<f64> = (0..3000).map(|n| if n < 5 { 0.0 } else { 1e-3 }).collect();
        let m = Mode {
            freq_hz: 3.8,
            zeta: 0.035,
        };
        let a = nonlinear_mode(&x, m, ModeForces::default(), 1e-3).unwrap();
        let b = line_response(&x, Some(m), &[], 1e-3).unwrap();
        for (p, q) in a.iter().zip(&b) {
            assert!((p - q).abs() < 1e-9 * 1e-3, "{p} vs {q}");
        }
        // On a ramp at speed v the mass lags by the viscous 2ζv/ω plus the friction F.
        let ramp: Vec<f64> = (0..20000).map(|n| 1e-3 * (n as f64 / 20000.0)).collect();
        let f = ModeForces {
            friction: Some((2e-6, 1e-6)),
            cubic_per_m2: 0.0,
            drive_limit: None,
        };
        let m = Mode {
            freq_hz: 3.8,
            zeta: 0.7,
        };
        let y = nonlinear_mode(&ramp, m, f, 1e-3).unwrap();
        let viscous = 2.0 * 0.7 / (2.0 * PI * 3.8) * (1e-3 / 20.0);
        let lag = ramp[19000] - y[19000];
        assert!(
            ((lag - viscous) / 2e-6 - 1.0).abs() < 0.02,
            "lag {lag}, viscous {viscous}"
        );
    }

    /// A drive held at its limit loses the back-EMF damping: a step far beyond the limit is
    /// the step of the limit through the mode with the mechanical damping alone; within the
    /// limit the mode is the linear one with the whole damping.
    #[test]
    fn a_saturated_current_drive_loses_its_back_emf_damping() {
        let (zeta, ze, lim) = (0.05, 0.03, 1e-4);
        let m = Mode { freq_hz: 3.8, zeta };
        let f = ModeForces {
            drive_limit: Some((lim, ze)),
            ..ModeForces::default()
        };
        let big: Vec<f64> = (0..400)
            .map(|n| if n < 1 { 0.0 } else { 100.0 * lim })
            .collect();
        let y = nonlinear_mode(&big, m, f, 1e-3).unwrap();
        let step: Vec<f64> = big.iter().map(|v| v.min(lim)).collect();
        let mech = Mode {
            freq_hz: 3.8,
            zeta: zeta - ze,
        };
        let exact = line_response(&step, Some(mech), &[], 1e-3).unwrap();
        for (p, q) in y.iter().zip(&exact) {
            assert!((p - q).abs() < 1e-9 * lim, "{p} vs {q}");
        }
        let small: Vec<f64> = big.iter().map(|v| v * 1e-3).collect();
        let y = nonlinear_mode(&small, m, f, 1e-3).unwrap();
        let lin = line_response(&small, Some(m), &[], 1e-3).unwrap();
        for (p, q) in y.iter().zip(&lin) {
            assert!((p - q).abs() < 1e-9 * lim, "{p} vs {q}");
        }
    }

    #[test]
    fn delay_and_play_behave() {
        let x: Vec<f64> = (0..10).map(|n| n as f64).collect();
        let d = fractional_delay(&x, 2.5e-3, 1e-3);
        assert!((d[5] - 2.5).abs() < 1e-12);
        let p = play(&[0.0, 1.0, 2.0, 1.5, 0.0], 0.5);
        assert_eq!(p, vec![0.0, 0.5, 1.5, 1.5, 0.5]);
    }
}
