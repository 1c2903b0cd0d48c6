//! The hydraulic valve chain of one leg (paper 002 Sec. 5, Eqs. 23–27): DAC W0, driver W3,
//! proportional pressure-limiting valve W1, actuator W2, LVDT W4; open loop Φ0 = Ψ·W0W1W2W3,
//! closed loop Φ1 = Ψ·W0W1W2W3/(1 + W0W1W2W3W4).
//!
//! - W0 = (1 − e^{−sT0})/s: the DAC's zero-order hold, normalised here by T0 (unit DC gain):
//!   [`zoh_response`]. In simulation it is exact: the valve is discretised with a ZOH.
//! - W1 = 1/(T1²s² + T2·s + 1): the valve as an oscillating link, [`SecondOrderLink`].
//! - W3 = 10 A/V (driver), W4 = 3.0·10⁵ V/m (LVDT) as printed. W2 = 7.8·10⁻¹⁴ "m³/N" is 12×
//!   smaller than the actuator's own k_p (Eq. 1) and W1 is dimensionless as printed, so the
//!   printed chain does not close in units (docs/papers.md §3(h) items 2, and §3(g)). We keep the
//!   physical chain instead: DAC volts → W3 → valve gain G_v [Pa/A] (chosen so the DAC's full
//!   scale is the relief pressure) → W1 → pressure → leg k_p (Eq. 1) → LVDT; the loop gain of
//!   the PC's controller is then a dimensionless K_L = k_c·k_p (k_c [Pa/m]).
//!
//! T1, T2 from the paper's fitted step Φ0(t) = 1 − e^{−αt} + a·e^{−βt}·sin ωt: a bare
//! second-order step cannot match Φ0 (it has a zero and a fast pole besides the oscillation).
//! [`fit_step_least_squares`] gives the best bare fit (ω_n ≈ 45 rad/s, ζ ≈ 0.70, 4.6 %
//! overshoot), which misses both the ≈ 20 % overshoot and the paper's Bode numbers;
//! [`fit_oscillatory_poles`] identifies the oscillatory pole pair of the measured response
//! (Prony) — T1 = 0.134 s, T2 = 0.144 s — which keeps the ≈ 1 s transient and reproduces the
//! Bode diagram (0 dB at 11 rad/s, ≈ 50° margin). The stage uses the pole-pair fit; see
//! docs/hexapod_6dof.md.

use std::f64::consts::PI;

use nalgebra::{Complex, DMatrix, Matrix2, Matrix3, Vector2};

use super::lsq::levenberg_marquardt;
use super::HexapodError;
use crate::linear_dynamics::DiscreteMechanics;
pub use crate::metrics::step::StepMetrics;

/// The paper's step-response approximation Φ0(t) = 1 − e^{−αt} + a·e^{−βt}·sin ωt.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperStepFit {
    /// a [-].
    pub a: f64,
    /// α [1/s].
    pub alpha: f64,
    /// β [1/s].
    pub beta: f64,
    /// ω [rad/s].
    pub omega: f64,
}

/// The paper's values: a = 0.6, α = 20 s⁻¹, β = 4 s⁻¹, ω = 6.28 s⁻¹ (as printed, not 2π).
#[allow(clippy::approx_constant)]
pub const PAPER_STEP: PaperStepFit = PaperStepFit {
    a: 0.6,
    alpha: 20.0,
    beta: 4.0,
    omega: 6.28,
};

impl PaperStepFit {
    /// Φ0(t) at `t_s` [s] (0 before the step) [-].
    pub fn phi0(&self, t_s: f64) -> f64 {
        if t_s < 0.0 {
            return 0.0;
        }
        1.0 - (-self.alpha * t_s).exp()
            + self.a * (-self.beta * t_s).exp() * (self.omega * t_s).sin()
    }
}

/// W1 = 1/(T1²s² + T2·s + 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SecondOrderLink {
    /// T1 [s].
    pub t1_s: f64,
    /// T2 [s].
    pub t2_s: f64,
}

impl SecondOrderLink {
    /// A link with T1, T2 finite and > 0.
    pub fn new(t1_s: f64, t2_s: f64) -> Result<Self, HexapodError> {
        if !(t1_s.is_finite() && t1_s > 0.0 && t2_s.is_finite() && t2_s > 0.0) {
            return Err(HexapodError::Estimation {
                what: "valve link W1".into(),
                message: format!("T1 = {t1_s} s and T2 = {t2_s} s must be finite and > 0"),
            });
        }
        Ok(SecondOrderLink { t1_s, t2_s })
    }

    /// From natural frequency ω_n [rad/s] and damping ratio ζ [-]: T1 = 1/ω_n, T2 = 2ζ/ω_n.
    pub fn from_modal(omega_n: f64, zeta: f64) -> Result<Self, HexapodError> {
        SecondOrderLink::new(1.0 / omega_n, 2.0 * zeta / omega_n)
    }

    /// Natural frequency ω_n = 1/T1 [rad/s].
    pub fn omega_n(&self) -> f64 {
        1.0 / self.t1_s
    }

    /// Damping ratio ζ = T2/(2·T1) [-].
    pub fn zeta(&self) -> f64 {
        self.t2_s / (2.0 * self.t1_s)
    }

    /// W1(jω) at `omega` [rad/s].
    pub fn response(&self, omega: f64) -> Complex<f64> {
        Complex::new(1.0 - (self.t1_s * omega).powi(2), self.t2_s * omega).inv()
    }

    /// Unit-step response at `t_s` [s] [-].
    pub fn step(&self, t_s: f64) -> f64 {
        if t_s <= 0.0 {
            return 0.0;
        }
        let (wn, z) = (self.omega_n(), self.zeta());
        if z < 1.0 {
            let wd = wn * (1.0 - z * z).sqrt();
            1.0 - (-z * wn * t_s).exp() * ((wd * t_s).cos() + z * wn / wd * (wd * t_s).sin())
        } else if z == 1.0 {
            1.0 - (-wn * t_s).exp() * (1.0 + wn * t_s)
        } else {
            let r = (z * z - 1.0).sqrt();
            let (p1, p2) = (wn * (z - r), wn * (z + r));
            1.0 - (p2 * (-p1 * t_s).exp() - p1 * (-p2 * t_s).exp()) / (p2 - p1)
        }
    }
}

/// Metrics of a unit step (0 → 1) sampled at `t` [s] with values `y` [-], 2 % settling band.
pub fn step_metrics(t: &[f64], y: &[f64]) -> StepMetrics {
    crate::metrics::step::step_metrics(t, y, 0.0, 1.0, 0.02)
}

/// The oscillatory pole pair of a sampled unit-step response `y` (uniform step `dt_s` [s],
/// final value 1), identified by Prony's method of order 3 (one real mode plus one
/// oscillatory pair, the structure of the paper's Φ0), as the link W1 with those poles.
pub fn fit_oscillatory_poles(y: &[f64], dt_s: f64) -> Result<SecondOrderLink, HexapodError> {
    let fail = |m: &str| HexapodError::Estimation {
        what: "valve pole fit (Prony)".into(),
        message: m.into(),
    };
    if y.len() < 10 || dt_s.is_nan() || dt_s <= 0.0 {
        return Err(fail("needs ≥ 10 uniformly spaced samples"));
    }
    let r: Vec<f64> = y.iter().map(|v| v - 1.0).collect();
    // Linear prediction r[k+3] = c0 r[k+2] + c1 r[k+1] + c2 r[k], least squares.
    let rows = r.len() - 3;
    let a = DMatrix::from_fn(rows, 3, |k, j| r[k + 2 - j]);
    let b = nalgebra::DVector::from_fn(rows, |k, _| r[k + 3]);
    // SVD, not normal equations: the fast mode spans many decades and would be squared.
    let c = a
        .svd(true, true)
        .solve(&b, 1e-14)
        .map_err(|_| fail("singular prediction equations"))?;
    let companion = Matrix3::new(c[0], c[1], c[2], 1.0, 0.0, 0.0, 0.0, 1.0, 0.0);
    let z = companion
        .complex_eigenvalues()
        .iter()
        .copied()
        .filter(|z| z.im > 1e-9)
        .max_by(|p, q| p.norm().total_cmp(&q.norm()))
        .ok_or_else(|| fail("no oscillatory pole pair in the response"))?;
    let s = z.ln() / dt_s;
    SecondOrderLink::from_modal(s.norm(), -s.re / s.norm())
}

/// The bare second-order step that best fits `y` sampled at `t` in least squares, from the
/// start `initial`; with the RMS misfit.
pub fn fit_step_least_squares(
    t: &[f64],
    y: &[f64],
    initial: SecondOrderLink,
) -> Result<(SecondOrderLink, f64), HexapodError> {
    // Parameters ln ω_n and ζ keep the search positive and well scaled.
    let model = |p: &[f64]| SecondOrderLink {
        t1_s: (-p[0]).exp(),
        t2_s: 2.0 * p[1] * (-p[0]).exp(),
    };
    let f = |p: &[f64]| -> Vec<f64> {
        let m = model(p);
        t.iter().zip(y).map(|(t, y)| m.step(*t) - y).collect()
    };
    let p0 = [initial.omega_n().ln(), initial.zeta()];
    let fit = levenberg_marquardt("valve step fit", f, &p0, 200)?;
    Ok((model(&fit.params), fit.rms()))
}

/// W0(jω)/T0 = (1 − e^{−jωT0})/(jωT0): the DAC's hold with unit DC gain, at `omega` [rad/s]
/// for sample time `t0_s` [s].
pub fn zoh_response(omega: f64, t0_s: f64) -> Complex<f64> {
    let x = omega * t0_s;
    if x.abs() < 1e-9 {
        return Complex::new(1.0, 0.0);
    }
    (Complex::new(1.0, 0.0) - Complex::new(0.0, -x).exp()) / Complex::new(0.0, x)
}

/// A leg loop controller C(s) = K_L·(1 + 1/(T_i·s)) in loop-gain form (the PC's PI on the
/// LVDT error; K_L dimensionless, see the module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegLoopDesign {
    /// Loop gain K_L [-].
    pub loop_gain: f64,
    /// Integral time T_i [s] (infinite: proportional only, the paper's Eq. 24).
    pub integral_time_s: f64,
}

impl LegLoopDesign {
    /// Loop transfer L(jω) = C(jω)·W0(jω)·W1(jω) at `omega` [rad/s].
    pub fn open_loop(&self, link: &SecondOrderLink, t0_s: f64, omega: f64) -> Complex<f64> {
        let pi = Complex::new(1.0, -1.0 / (omega * self.integral_time_s));
        pi * self.loop_gain * link.response(omega) * zoh_response(omega, t0_s)
    }

    /// Gain crossover ω_c [rad/s] (the highest |L| = 1) and phase margin [deg].
    pub fn crossover_and_margin(
        &self,
        link: &SecondOrderLink,
        t0_s: f64,
    ) -> Result<(f64, f64), HexapodError> {
        let mag = |w: f64| self.open_loop(link, t0_s, w).norm();
        let (mut lo, mut hi) = (1e-3 * link.omega_n(), 1e3 * link.omega_n());
        if mag(lo) < 1.0 || mag(hi) > 1.0 {
            return Err(HexapodError::Estimation {
                what: "leg loop margins".into(),
                message: "loop gain does not cross 0 dB".into(),
            });
        }
        // Scan down from the top for the last crossing, then bisect.
        let n = 4000;
        for k in (0..n).rev() {
            let w = lo * (hi / lo).powf(k as f64 / n as f64);
            if mag(w) >= 1.0 {
                lo = w;
                hi = w * (1e6f64).powf(1.0 / n as f64);
                break;
            }
        }
        for _ in 0..100 {
            let m = (lo * hi).sqrt();
            if mag(m) >= 1.0 {
                lo = m;
            } else {
                hi = m;
            }
        }
        let wc = (lo * hi).sqrt();
        let phase = self.open_loop(link, t0_s, wc).arg().to_degrees();
        Ok((wc, 180.0 + phase))
    }

    /// Closed-loop tracking error |S(jω)| = |1/(1 + L(jω))| at `omega` [rad/s] [-]: the share
    /// of a sinusoidal command the leg fails to follow.
    pub fn tracking_error(&self, link: &SecondOrderLink, t0_s: f64, omega: f64) -> f64 {
        (Complex::new(1.0, 0.0) + self.open_loop(link, t0_s, omega))
            .inv()
            .norm()
    }

    /// Closed-loop response T(jω) = L/(1 + L) at `omega` [rad/s].
    pub fn closed_loop(&self, link: &SecondOrderLink, t0_s: f64, omega: f64) -> Complex<f64> {
        let l = self.open_loop(link, t0_s, omega);
        l / (Complex::new(1.0, 0.0) + l)
    }

    /// The lowest frequency at which the tracking error reaches `residual` (e.g. 0.5: the
    /// correction removes at most half of the error) [rad/s]: our reading of the paper's
    /// "maximal allowed forced frequency" w_max.
    pub fn omega_max(
        &self,
        link: &SecondOrderLink,
        t0_s: f64,
        residual: f64,
    ) -> Result<f64, HexapodError> {
        let e = |w: f64| self.tracking_error(link, t0_s, w);
        let (mut lo, n) = (1e-4 * link.omega_n(), 6000);
        for k in 1..=n {
            let w = 1e-4 * link.omega_n() * (1e8f64).powf(k as f64 / n as f64);
            if e(w) >= residual {
                let mut hi = w;
                for _ in 0..100 {
                    let m = (lo * hi).sqrt();
                    if e(m) >= residual {
                        hi = m;
                    } else {
                        lo = m;
                    }
                }
                return Ok((lo * hi).sqrt());
            }
            lo = w;
        }
        Err(HexapodError::Estimation {
            what: "leg loop w_max".into(),
            message: format!("tracking error never reaches {residual}"),
        })
    }
}

/// PI design for a gain crossover `wc` [rad/s] with phase margin `pm_deg` [deg] on the link
/// and the DAC hold of `t0_s` [s]: the PI's phase lag makes up the difference to the margin a
/// proportional loop would have, the gain puts |L(jω_c)| = 1. Fails if the target margin is
/// above the proportional loop's (a PI only lowers it).
pub fn design_pi(
    link: &SecondOrderLink,
    t0_s: f64,
    wc: f64,
    pm_deg: f64,
) -> Result<LegLoopDesign, HexapodError> {
    let plant = link.response(wc) * zoh_response(wc, t0_s);
    let p_margin = 180.0 + plant.arg().to_degrees();
    let lag = p_margin - pm_deg;
    if !(0.0..89.0).contains(&lag) {
        return Err(HexapodError::Estimation {
            what: "leg loop PI design".into(),
            message: format!(
                "a proportional loop has {p_margin:.1}° margin at {wc} rad/s; a PI cannot give {pm_deg}°"
            ),
        });
    }
    let integral_time_s = if lag < 1e-9 {
        f64::INFINITY
    } else {
        1.0 / (wc * lag.to_radians().tan())
    };
    let pi_mag = (1.0 + (1.0 / (wc * integral_time_s)).powi(2)).sqrt();
    Ok(LegLoopDesign {
        loop_gain: 1.0 / (plant.norm() * pi_mag),
        integral_time_s,
    })
}

/// The paper's minimal profile segment s_min = (π/30)·f/w_max (Sec. 7) with f in mm/min and
/// w_max in rad/s → mm.
pub fn s_min_paper_mm(f_mm_per_min: f64, w_max_rad_s: f64) -> f64 {
    PI / 30.0 * f_mm_per_min / w_max_rad_s
}

/// The same rule in SI: s_min = 2π·v/w_max for feed `feed_m_per_s` [m/s] → [m] (the shortest
/// profile wavelength the fine stage can still correct).
pub fn s_min_m(feed_m_per_s: f64, w_max_rad_s: f64) -> f64 {
    2.0 * PI * feed_m_per_s / w_max_rad_s
}

/// The electrical side of one valve channel: PC pressure demand → DAC (W0, clamped to its
/// range, quantised) → driver W3 → valve coil current; and the valve's static gain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ValveDriver {
    /// DAC resolution [bit].
    pub dac_bits: u32,
    /// DAC output range 0..this [V].
    pub dac_range_v: f64,
    /// Driver transconductance W3 [A/V].
    pub driver_gain_a_per_v: f64,
    /// Valve pressure per coil current (static gain of the PMV42 link) [Pa/A].
    pub valve_gain_pa_per_a: f64,
}

impl ValveDriver {
    /// Nominal pressure per DAC volt W3·G_v [Pa/V].
    pub fn pa_per_volt(&self) -> f64 {
        self.driver_gain_a_per_v * self.valve_gain_pa_per_a
    }

    /// Highest pressure the DAC can demand [Pa].
    pub fn max_demand_pa(&self) -> f64 {
        self.pa_per_volt() * self.dac_range_v
    }

    /// Coil current [A] for a pressure demand `p_pa` [Pa]: the demand is clamped to the DAC
    /// range (a NaN demand gives 0 V) and quantised to the DAC's steps. Returns (current,
    /// clamped?).
    pub fn current_for(&self, p_pa: f64) -> (f64, bool) {
        let v_raw = p_pa / self.pa_per_volt();
        let v = if v_raw.is_nan() {
            0.0
        } else {
            v_raw.clamp(0.0, self.dac_range_v)
        };
        let steps = 2f64.powi(self.dac_bits as i32) - 1.0;
        let q = (v / self.dac_range_v * steps).round() / steps * self.dac_range_v;
        (q * self.driver_gain_a_per_v, v != v_raw)
    }
}

/// The valve's hydraulic side (W1 with its pressure limit): target pressure G_v·i → pressure,
/// exact zero-order-hold discretisation of T1²p̈ + T2ṗ + p = p_target, and the
/// pressure-limiting function: the pressure stays in [0, relief] (at a limit its rate is cut).
#[derive(Debug, Clone)]
pub struct ValveHydraulics {
    ad: Matrix2<f64>,
    bd: Vector2<f64>,
    x: Vector2<f64>,
    relief_pa: f64,
}

impl ValveHydraulics {
    /// A valve at zero pressure, stepped every `dt_s` [s], limited to `relief_pa` [Pa].
    pub fn new(link: &SecondOrderLink, dt_s: f64, relief_pa: f64) -> Result<Self, HexapodError> {
        let one = |v: f64| DMatrix::from_element(1, 1, v);
        let d = DiscreteMechanics::new(
            &one(link.t1_s.powi(2)),
            &one(link.t2_s),
            &one(1.0),
            &one(1.0),
            dt_s,
        )?;
        Ok(ValveHydraulics {
            ad: Matrix2::new(d.ad[(0, 0)], d.ad[(0, 1)], d.ad[(1, 0)], d.ad[(1, 1)]),
            bd: Vector2::new(d.bd[(0, 0)], d.bd[(1, 0)]),
            x: Vector2::zeros(),
            relief_pa,
        })
    }

    /// Present pressure [Pa].
    pub fn pressure_pa(&self) -> f64 {
        self.x[0]
    }

    /// One step with target pressure `target_pa` [Pa] held over it → pressure [Pa].
    pub fn step(&mut self, target_pa: f64) -> f64 {
        self.x = self.ad * self.x + self.bd * target_pa;
        if self.x[0] > self.relief_pa {
            self.x = Vector2::new(self.relief_pa, self.x[1].min(0.0));
        } else if self.x[0] < 0.0 {
            self.x = Vector2::new(0.0, self.x[1].max(0.0));
        }
        self.x[0]
    }
}

#[cfg(test)]
mod tests;
