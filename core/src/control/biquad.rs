//! One second-order section (biquad) on one channel, obtained from a continuous-time
//! prototype H(s) = (b₂s² + b₁s + b₀)/(a₂s² + a₁s + a₀) by the bilinear transform with the
//! prototype's characteristic frequency pre-warped, so the discrete filter has exactly the
//! prototype's response at that frequency (a notch's rejection lands on its frequency, a
//! low-pass's −3 dB on its cut-off) however close it is to Nyquist.

use nalgebra::Complex;

use super::filter_error::FilterError;

/// A continuous-time second-order prototype: numerator and denominator coefficients of
/// s², s¹, s⁰, with s in [rad/s].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prototype {
    /// Numerator [s², s, 1].
    pub num: [f64; 3],
    /// Denominator [s², s, 1].
    pub den: [f64; 3],
}

impl Prototype {
    /// Second-order low-pass ω²/(s² + 2ζωs + ω²) at `omega` [rad/s], damping `zeta` [-].
    pub fn lowpass(omega: f64, zeta: f64) -> Self {
        Prototype {
            num: [0.0, 0.0, omega * omega],
            den: [1.0, 2.0 * zeta * omega, omega * omega],
        }
    }

    /// Notch (s² + 2·r·ζωs + ω²)/(s² + 2ζωs + ω²): gain `r` [-] at `omega` [rad/s], pole
    /// damping `zeta` [-], gain 1 at DC and at high frequency.
    pub fn notch(omega: f64, zeta: f64, r: f64) -> Self {
        Prototype {
            num: [1.0, 2.0 * r * zeta * omega, omega * omega],
            den: [1.0, 2.0 * zeta * omega, omega * omega],
        }
    }

    /// H(jΩ) at angular frequency `omega` [rad/s].
    pub fn response(&self, omega: f64) -> Complex<f64> {
        let s = Complex::new(0.0, omega);
        let p = |c: &[f64; 3]| s * s * c[0] + s * c[1] + c[2];
        p(&self.num) / p(&self.den)
    }
}

/// Continuous frequency Ω [rad/s] that the bilinear transform at period `dt` [s], pre-warped
/// at `warp_omega` [rad/s], maps onto the discrete frequency `omega` [rad/s]:
/// Ω = ω₀·tan(ωT/2)/tan(ω₀T/2). The discrete response at ω equals the prototype's at Ω.
pub fn warped(omega: f64, warp_omega: f64, dt: f64) -> f64 {
    warp_omega * (omega * dt / 2.0).tan() / (warp_omega * dt / 2.0).tan()
}

/// A discrete biquad (direct form II transposed) with its state.
#[derive(Debug, Clone, PartialEq)]
pub struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
    z1: f64,
    z2: f64,
}

impl Biquad {
    /// Discretise `proto` at period `dt` [s], pre-warped at `warp_omega` [rad/s], which must
    /// lie in (0, π/dt) (below Nyquist).
    pub fn from_prototype(
        proto: &Prototype,
        warp_omega: f64,
        dt: f64,
    ) -> Result<Self, FilterError> {
        if !(dt > 0.0
            && dt.is_finite()
            && warp_omega > 0.0
            && warp_omega * dt < std::f64::consts::PI)
        {
            return Err(FilterError::Frequency {
                filter: "biquad",
                frequency_hz: warp_omega / (2.0 * std::f64::consts::PI),
                nyquist_hz: 0.5 / dt,
                period_s: dt,
            });
        }
        // s = c·(1 − z⁻¹)/(1 + z⁻¹) with c chosen so that Ω = warp_omega ↦ ω = warp_omega.
        let c = warp_omega / (warp_omega * dt / 2.0).tan();
        let expand = |k: &[f64; 3]| {
            let (k2, k1, k0) = (k[0] * c * c, k[1] * c, k[2]);
            [k2 + k1 + k0, 2.0 * (k0 - k2), k2 - k1 + k0]
        };
        let (n, d) = (expand(&proto.num), expand(&proto.den));
        if !(d[0].abs() > 0.0 && d.iter().chain(&n).all(|v| v.is_finite())) {
            return Err(FilterError::Degenerate);
        }
        Ok(Biquad {
            b: [n[0] / d[0], n[1] / d[0], n[2] / d[0]],
            a: [d[1] / d[0], d[2] / d[0]],
            z1: 0.0,
            z2: 0.0,
        })
    }

    /// Discrete response H(e^{jωT}) at angular frequency `omega` [rad/s], period `dt` [s].
    pub fn response(&self, omega: f64, dt: f64) -> Complex<f64> {
        let zi = Complex::new(0.0, -omega * dt).exp();
        let (b, a) = (&self.b, &self.a);
        (zi * zi * b[2] + zi * b[1] + b[0]) / (zi * zi * a[1] + zi * a[0] + 1.0)
    }

    /// Coefficients (b₀, b₁, b₂) and (a₁, a₂) of b(q)/(1 + a₁q + a₂q²), q = z⁻¹ (for loop
    /// models).
    pub fn coefficients(&self) -> ([f64; 3], [f64; 2]) {
        (self.b, self.a)
    }

    /// Gain at DC, b(1)/a(1) [-].
    pub fn dc_gain(&self) -> f64 {
        (self.b[0] + self.b[1] + self.b[2]) / (1.0 + self.a[0] + self.a[1])
    }

    /// Set the state to the steady state of a constant input `x`, so that the filter starts
    /// without a transient (output x·dc_gain).
    pub fn preset(&mut self, x: f64) {
        let y = x * self.dc_gain();
        // DF2T at rest: z2 = b2·x − a2·y, z1 = b1·x − a1·y + z2.
        self.z2 = self.b[2] * x - self.a[1] * y;
        self.z1 = self.b[1] * x - self.a[0] * y + self.z2;
    }

    /// Filter one sample.
    pub fn update(&mut self, x: f64) -> f64 {
        let y = self.b[0] * x + self.z1;
        self.z1 = self.b[1] * x - self.a[0] * y + self.z2;
        self.z2 = self.b[2] * x - self.a[1] * y;
        y
    }
}
