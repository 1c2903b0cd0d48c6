//! The paper's programmed elliptical distortion of a circle (see the `ellipse` module doc
//! on why it is R(θ), not R(t)).

use std::f64::consts::PI;

use super::TrajectoryError;

/// The programmed two-lobed distortion R(θ) = R0·[1 + δ·sin(2θ + φ0)] of a circle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EllipticalDistortion {
    /// Initial polar radius R0 [m].
    pub r0_m: f64,
    /// Programmed relative deviation δ [-].
    pub delta: f64,
    /// Initial phase φ0 [rad].
    pub phi0_rad: f64,
}

impl EllipticalDistortion {
    /// A validated distortion: R0 > 0, |δ| < 0.5, all finite.
    pub fn new(r0_m: f64, delta: f64, phi0_rad: f64) -> Result<Self, TrajectoryError> {
        let bad = |field, value, reason| {
            Err(TrajectoryError::InvalidParam {
                trajectory: "elliptical distortion",
                field,
                value,
                reason,
            })
        };
        if !(r0_m.is_finite() && r0_m > 0.0) {
            return bad("r0_m", r0_m, "must be finite and > 0");
        }
        if !(delta.is_finite() && delta.abs() < 0.5) {
            return bad("delta", delta, "must be finite with |δ| < 0.5");
        }
        if !phi0_rad.is_finite() {
            return bad("phi0_rad", phi0_rad, "must be finite");
        }
        Ok(EllipticalDistortion {
            r0_m,
            delta,
            phi0_rad,
        })
    }

    /// Programmed polar radius R(θ) [m] at polar angle `theta_rad` [rad].
    pub fn radius_m(&self, theta_rad: f64) -> f64 {
        self.r0_m + self.radial_offset_m(theta_rad)
    }

    /// R(θ) − R0 [m].
    pub fn radial_offset_m(&self, theta_rad: f64) -> f64 {
        self.r0_m * self.delta * (2.0 * theta_rad + self.phi0_rad).sin()
    }

    /// Peak-to-valley of the programmed profile about R0, 2·R0·|δ| [m].
    pub fn out_of_roundness_m(&self) -> f64 {
        2.0 * self.r0_m * self.delta.abs()
    }

    /// The paper's Ω = π·f/(30·R0) with f in mm/min and R0 in mm, computed from SI inputs:
    /// `feed_m_per_s` [m/s] and `r0_m` [m] → [rad/s]. It equals 2π·v/R0 (see the module doc).
    pub fn paper_omega_rad_s(feed_m_per_s: f64, r0_m: f64) -> f64 {
        let f_mm_per_min = feed_m_per_s * 1e3 * 60.0;
        PI * f_mm_per_min / (30.0 * r0_m * 1e3)
    }

    /// Angular velocity of the feed about the circle centre, v/R0 [rad/s].
    pub fn feed_angular_velocity_rad_s(feed_m_per_s: f64, r0_m: f64) -> f64 {
        feed_m_per_s / r0_m
    }
}
