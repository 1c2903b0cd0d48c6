//! Stability margin of a sampled multi-input loop closed by a state feedback u = g·F·x through
//! `d` periods of transport delay: the plant ẋ = A·x + B·u held over each period (zero-order
//! hold, Van Loan's matrix exponential), the delay line as extra states, and the closed loop
//! stable when its spectral radius is below 1. The margin is the largest factor g on the
//! feedback that keeps it so (bisection), as `stability::gain_margin` is for a SISO loop.

use nalgebra::linalg::balancing::balance_parlett_reinsch;
use nalgebra::linalg::Schur;
use nalgebra::DMatrix;

/// The ZOH pair (A_d, B_d) of (A, B) over `dt` [s].
pub fn zoh(a: &DMatrix<f64>, b: &DMatrix<f64>, dt: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let (n, m) = (a.nrows(), b.ncols());
    let mut aug = DMatrix::zeros(n + m, n + m);
    aug.view_mut((0, 0), (n, n)).copy_from(a);
    aug.view_mut((0, n), (n, m)).copy_from(b);
    let e = (aug * dt).exp();
    (
        e.view((0, 0), (n, n)).into_owned(),
        e.view((0, n), (n, m)).into_owned(),
    )
}

/// A sampled plant with a state feedback.
#[derive(Debug, Clone, PartialEq)]
pub struct StateFeedbackLoop {
    /// Discrete state matrix (n×n).
    pub ad: DMatrix<f64>,
    /// Discrete input matrix (n×m).
    pub bd: DMatrix<f64>,
    /// Feedback u = F·x (m×n), in the units of the plant's input per state unit.
    pub f: DMatrix<f64>,
    /// Transport delay [periods].
    pub delay: usize,
}

impl StateFeedbackLoop {
    /// The closed loop's state matrix with the feedback scaled by `g`: state (x_k, u_{k−1}, …,
    /// u_{k−d}).
    pub fn closed(&self, g: f64) -> DMatrix<f64> {
        let (n, m, d) = (self.ad.nrows(), self.bd.ncols(), self.delay.min(100));
        let gf = &self.f * g;
        if d == 0 {
            return &self.ad + &self.bd * gf;
        }
        let size = n + m * d;
        let mut c = DMatrix::zeros(size, size);
        c.view_mut((0, 0), (n, n)).copy_from(&self.ad);
        // x_{k+1} = A_d·x_k + B_d·u_{k−d}; the newest command u_k = g·F·x_k enters the line.
        c.view_mut((0, n + m * (d - 1)), (n, m)).copy_from(&self.bd);
        c.view_mut((n, 0), (m, n)).copy_from(&gf);
        for i in 1..d {
            c.view_mut((n + m * i, n + m * (i - 1)), (m, m))
                .copy_from(&DMatrix::identity(m, m));
        }
        c
    }

    /// Spectral radius of [`Self::closed`] (< 1: stable); +∞ for a non-finite matrix or one
    /// whose Schur decomposition does not converge (balanced first: the states' units differ
    /// by many orders of magnitude; the iterations are bounded, so a check never hangs).
    pub fn radius(&self, g: f64) -> f64 {
        let mut c = self.closed(g);
        if !c.iter().all(|v| v.is_finite()) {
            return f64::INFINITY;
        }
        let _ = balance_parlett_reinsch(&mut c);
        match Schur::try_new(c, 1e-14, 10_000) {
            Some(s) => s
                .complex_eigenvalues()
                .iter()
                .map(|l| l.norm())
                .fold(0.0, f64::max),
            None => f64::INFINITY,
        }
    }

    /// Largest factor g ∈ [1, 10⁶] on the feedback with the loop still stable (bisection to
    /// 0.1 %); 0 if it is unstable as it is.
    pub fn gain_margin(&self) -> f64 {
        const G_MAX: f64 = 1e6;
        let stable = |g: f64| self.radius(g) < 1.0;
        if !stable(1.0) {
            return 0.0;
        }
        if stable(G_MAX) {
            return G_MAX;
        }
        let (mut lo, mut hi) = (1.0f64, G_MAX);
        while hi / lo > 1.001 {
            let mid = (lo * hi).sqrt();
            if stable(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrator_with_delay_matches_the_siso_analysis() {
        // ẋ = u over dt = 1 is x_{k+1} = x_k + u_k; u = −k·x: stable for 0 < k < 2 with no
        // delay, k < 1 with one period (z² − z + k), as stability.rs's SISO test.
        let (ad, bd) = zoh(&DMatrix::zeros(1, 1), &DMatrix::identity(1, 1), 1.0);
        assert!((ad[(0, 0)] - 1.0).abs() < 1e-15 && (bd[(0, 0)] - 1.0).abs() < 1e-15);
        let l = StateFeedbackLoop {
            ad,
            bd,
            f: DMatrix::from_element(1, 1, -0.5),
            delay: 0,
        };
        assert!((l.gain_margin() - 4.0).abs() < 0.01, "{}", l.gain_margin());
        let l1 = StateFeedbackLoop {
            delay: 1,
            ..l.clone()
        };
        assert!(
            (l1.gain_margin() - 2.0).abs() < 0.005,
            "{}",
            l1.gain_margin()
        );
        let l3 = StateFeedbackLoop {
            f: DMatrix::from_element(1, 1, -3.0),
            ..l
        };
        assert_eq!(l3.gain_margin(), 0.0);
    }
}
