//! Stability margin of a sampled SISO loop from its model: the controller, filters and plant as
//! rational functions of q = z⁻¹, the closed loop's characteristic polynomial
//! D(q) + g·N(q) = 0, and the Schur–Cohn test (all roots in z inside the unit circle).
//!
//! The gain margin is the largest factor g by which the whole loop gain may be multiplied with
//! the loop still stable (bisection on g ∈ [1, 10⁶]); a set of gains is accepted live only if
//! the loop is stable at g = 1 and its gain margin is at least the stated minimum. This is the
//! check a motion controller applies before it enables a servo with new parameters.

/// A polynomial in q = z⁻¹: `c[k]` is the coefficient of q^k.
#[derive(Debug, Clone, PartialEq)]
pub struct Poly(pub Vec<f64>);

impl Poly {
    /// The product of two polynomials.
    pub fn mul(&self, o: &Poly) -> Poly {
        if self.0.is_empty() || o.0.is_empty() {
            return Poly(vec![]);
        }
        let mut c = vec![0.0; self.0.len() + o.0.len() - 1];
        for (i, a) in self.0.iter().enumerate() {
            for (j, b) in o.0.iter().enumerate() {
                c[i + j] += a * b;
            }
        }
        Poly(c)
    }

    /// The sum of two polynomials, `o` scaled by `g`.
    pub fn add_scaled(&self, o: &Poly, g: f64) -> Poly {
        let n = self.0.len().max(o.0.len());
        Poly(
            (0..n)
                .map(|k| self.0.get(k).unwrap_or(&0.0) + g * o.0.get(k).unwrap_or(&0.0))
                .collect(),
        )
    }
}

/// A transfer function N(q)/D(q) in q = z⁻¹.
#[derive(Debug, Clone, PartialEq)]
pub struct Tf {
    /// Numerator.
    pub num: Poly,
    /// Denominator (constant term non-zero for a causal, proper block).
    pub den: Poly,
}

impl Tf {
    /// The series connection of two blocks.
    pub fn series(&self, o: &Tf) -> Tf {
        Tf {
            num: self.num.mul(&o.num),
            den: self.den.mul(&o.den),
        }
    }

    /// A pure delay of `d` samples.
    pub fn delay(d: usize) -> Tf {
        let mut num = vec![0.0; d + 1];
        num[d] = 1.0;
        Tf {
            num: Poly(num),
            den: Poly(vec![1.0]),
        }
    }

    /// The discrete PID of `control::pid` (parallel form, integral k_i·Σe·dt, derivative
    /// (1 − q)/dt through the first-order filter a = dt/(τ + dt)); gains in the units of the
    /// loop, period `dt` [s], derivative filter time constant `tau` [s].
    pub fn pid(kp: f64, ki: f64, kd: f64, tau: f64, dt: f64) -> Tf {
        let a = if tau > 0.0 { dt / (tau + dt) } else { 1.0 };
        let diff = Poly(vec![1.0, -1.0]);
        let filt = Poly(vec![1.0, -(1.0 - a)]);
        if ki == 0.0 {
            // No integral action: the integrator's state is constant and not part of the
            // loop (leaving its pole at z = 1 in would read as marginal instability).
            let num = Poly(vec![])
                .add_scaled(&filt, kp)
                .add_scaled(&diff, kd * a / dt);
            return Tf { num, den: filt };
        }
        let den = diff.mul(&filt);
        let num = Poly(vec![])
            .add_scaled(&den, kp)
            .add_scaled(&filt, ki * dt)
            .add_scaled(&diff.mul(&diff), kd * a / dt);
        Tf { num, den }
    }

    /// A first-order lag of bandwidth `f_hz` [Hz] sampled with a zero-order hold at `dt` [s]
    /// (unit static gain): (1 − p)·q / (1 − p·q), p = e^{−2π·f·dt}.
    pub fn first_order(f_hz: f64, dt: f64) -> Tf {
        let p = (-2.0 * std::f64::consts::PI * f_hz * dt).exp();
        Tf {
            num: Poly(vec![0.0, 1.0 - p]),
            den: Poly(vec![1.0, -p]),
        }
    }

    /// A biquad b₀ + b₁q + b₂q² over 1 + a₁q + a₂q².
    pub fn biquad(b: [f64; 3], a: [f64; 2]) -> Tf {
        Tf {
            num: Poly(b.to_vec()),
            den: Poly(vec![1.0, a[0], a[1]]),
        }
    }
}

/// Whether every root z of the characteristic polynomial `p(q)` (q = z⁻¹) lies strictly inside
/// the unit circle (Schur–Cohn step-down: every reflection coefficient |k| < 1). A polynomial
/// with a zero or non-finite leading term is not stable.
pub fn schur_stable(p: &Poly) -> bool {
    let mut c: Vec<f64> = p.0.clone();
    while c.len() > 1 && c.last() == Some(&0.0) {
        c.pop();
    }
    if c.is_empty() || !c.iter().all(|v| v.is_finite()) || c[0] == 0.0 {
        return false;
    }
    let c0 = c[0];
    let mut c: Vec<f64> = c.iter().map(|v| v / c0).collect();
    while c.len() > 1 {
        let n = c.len() - 1;
        let k = c[n];
        if !(k.abs() < 1.0) {
            return false;
        }
        let s = 1.0 - k * k;
        c = (0..n).map(|i| (c[i] - k * c[n - i]) / s).collect();
    }
    true
}

/// The closed loop 1 + g·L = 0 of the open loop `l`.
pub fn closed_loop_stable(l: &Tf, g: f64) -> bool {
    schur_stable(&l.den.add_scaled(&l.num, g))
}

/// Largest factor g ∈ [1, 10⁶] of the loop gain with the loop still stable (bisection to 0.1 %);
/// 0 if the loop is unstable as it is, 10⁶ if stable up to there.
pub fn gain_margin(l: &Tf) -> f64 {
    const G_MAX: f64 = 1e6;
    if l.num.0.iter().all(|c| *c == 0.0) && schur_stable(&l.den) {
        // No feedback at all: any multiple of zero is still zero.
        return G_MAX;
    }
    if !closed_loop_stable(l, 1.0) {
        return 0.0;
    }
    if closed_loop_stable(l, G_MAX) {
        return G_MAX;
    }
    let (mut lo, mut hi) = (1.0f64, G_MAX);
    while hi / lo > 1.001 {
        let mid = (lo * hi).sqrt();
        if closed_loop_stable(l, mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Accept a loop only if it is stable with gain margin ≥ `min_gain_margin` [-]; else the reason.
pub fn check_margin(l: &Tf, min_gain_margin: f64) -> Result<f64, String> {
    let gm = gain_margin(l);
    if gm == 0.0 {
        return Err("the closed loop is unstable with these gains".into());
    }
    if gm < min_gain_margin {
        return Err(format!(
            "gain margin {gm:.3} ({:.1} dB) is below the required {min_gain_margin:.3} ({:.1} dB)",
            20.0 * gm.log10(),
            20.0 * min_gain_margin.log10()
        ));
    }
    Ok(gm)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schur_cohn_matches_known_roots() {
        // (1 − 0.5q)(1 + 0.9q): roots z = 0.5, −0.9 → stable; (1 − 1.1q) → unstable.
        let p = Poly(vec![1.0, -0.5]).mul(&Poly(vec![1.0, 0.9]));
        assert!(schur_stable(&p));
        assert!(!schur_stable(&Poly(vec![1.0, -1.1])));
        assert!(!schur_stable(&Poly(vec![1.0, -1.0])));
        // Complex pair at radius 0.99 (stable) and 1.01 (unstable): 1 − 2r cosφ q + r² q².
        for (r, ok) in [(0.99, true), (1.01, false)] {
            let p = Poly(vec![1.0, -2.0 * r * 0.3f64.cos(), r * r]);
            assert_eq!(schur_stable(&p), ok, "r = {r}");
        }
    }

    #[test]
    fn integrator_with_delay_has_the_analytic_gain_margin() {
        // L = k·q/(1 − q): closed-loop root z = 1 − k, stable for 0 < k < 2 → margin 2/k.
        let l = Tf {
            num: Poly(vec![0.0, 0.5]),
            den: Poly(vec![1.0, -1.0]),
        };
        let gm = gain_margin(&l);
        assert!((gm - 4.0).abs() < 0.01, "{gm}");
        // With one more sample of delay, L = k q²/(1 − q): z² − z + k, stable for k < 1.
        let gm2 = gain_margin(&l.series(&Tf::delay(1)));
        assert!((gm2 - 2.0).abs() < 0.005, "{gm2}");
        assert!(check_margin(&l, 5.0).unwrap_err().contains("below"));
    }

    fn response(l: &Tf, u: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; u.len()];
        for k in 0..u.len() {
            let mut acc = 0.0;
            for (i, b) in l.num.0.iter().enumerate().filter(|(i, _)| k >= *i) {
                acc += b * u[k - i];
            }
            for (i, a) in l.den.0.iter().enumerate().skip(1).filter(|(i, _)| k >= *i) {
                acc -= a * y[k - i];
            }
            y[k] = acc / l.den.0[0];
        }
        y
    }

    #[test]
    fn pid_and_biquad_polynomials_reproduce_the_core_blocks() {
        use crate::control::lowpass::Lowpass2;
        use crate::control::pid::{Pid, PidGains};
        use nalgebra::DVector;
        let (kp, ki, kd, tau, dt) = (1.2, 100.0, 0.005, 0.0053, 1.0 / 1240.0);
        let gains = PidGains {
            kp,
            ki,
            kd,
            derivative_filter_s: tau,
        };
        let mut pid = Pid::new(
            gains,
            DVector::from_element(1, -1e9),
            DVector::from_element(1, 1e9),
        );
        let mut lp = Lowpass2::new(1, 40.0, dt).unwrap();
        let (b, a) = lp.coefficients();
        let chain = Tf::pid(kp, ki, kd, tau, dt).series(&Tf::biquad(b, a));
        // The core PID starts with no previous error: a leading zero sample makes it LTI.
        let u: Vec<f64> = (0..40)
            .map(|k| if k == 0 { 0.0 } else { (k as f64 * 0.3).sin() })
            .collect();
        let model = response(&chain, &u);
        for (k, uk) in u.iter().enumerate() {
            let e = DVector::from_element(1, *uk);
            let y = lp.update(&pid.update(dt, &e, &DVector::zeros(1)))[0];
            assert!(
                (y - model[k]).abs() < 1e-9 * (1.0 + y.abs()),
                "sample {k}: {y} vs {}",
                model[k]
            );
        }
    }
}
