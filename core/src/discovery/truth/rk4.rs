//! Classical fourth-order Runge–Kutta over one held-command interval, in fixed substeps. The
//! truth simulators integrate continuous-time physics with it, a method unrelated to the
//! replay's discrete filters: the command is a constant over each piece (as a DAQ's
//! zero-order hold keeps it), so the right-hand side is smooth inside a piece and RK4's
//! local error is O(h⁵) there.

/// Right-hand side ẋ = f(x) of an autonomous system over a piece (the held command is
/// captured by the closure); writes ẋ into the second argument.
pub type Rhs<'a> = dyn FnMut(&[f64], &mut [f64]) + 'a;

/// Integrate `x` over `duration_s` [s] in `substeps` equal RK4 steps; `after` is called with
/// the state after each substep (rate-independent elements such as a relay plane follow the
/// continuous state there).
pub fn integrate(
    x: &mut [f64],
    duration_s: f64,
    substeps: usize,
    f: &mut Rhs<'_>,
    after: &mut dyn FnMut(&[f64]),
) {
    if !(duration_s > 0.0) || substeps == 0 {
        return;
    }
    let n = x.len();
    let h = duration_s / substeps as f64;
    let (mut k1, mut k2, mut k3, mut k4) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut y = vec![0.0; n];
    for _ in 0..substeps {
        f(x, &mut k1);
        for i in 0..n {
            y[i] = x[i] + 0.5 * h * k1[i];
        }
        f(&y, &mut k2);
        for i in 0..n {
            y[i] = x[i] + 0.5 * h * k2[i];
        }
        f(&y, &mut k3);
        for i in 0..n {
            y[i] = x[i] + h * k3[i];
        }
        f(&y, &mut k4);
        for i in 0..n {
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        after(x);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn damped_oscillator_matches_the_closed_form() {
        // ẍ + 2ζωẋ + ω²x = ω²u, u = 1 held, from rest: the textbook step response (ωh = 0.02:
        // RK4 global error ~1e-9 of the unit step).
        let (w, z) = (2.0 * std::f64::consts::PI * 30.0, 0.05);
        let mut x = vec![0.0, 0.0];
        let t = 0.02;
        integrate(
            &mut x,
            t,
            200,
            &mut |s: &[f64], d: &mut [f64]| {
                d[0] = s[1];
                d[1] = w * w * (1.0 - s[0]) - 2.0 * z * w * s[1];
            },
            &mut |_| {},
        );
        let wd = w * (1.0 - z * z).sqrt();
        let exact = 1.0 - (-z * w * t).exp() * ((wd * t).cos() + z * w / wd * (wd * t).sin());
        assert!((x[0] - exact).abs() < 1e-8, "{} vs {exact}", x[0]);
    }
}
