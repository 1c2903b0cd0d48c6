//! Circular notch flexure hinge of rectangular section (paper 000's 21 hinges; its ref. [22]
//! is a Lobontiu/Wu–Zhou-type compliance model).
//!
//! Geometry: two circular cut-outs of radius R leave a ligament of minimum thickness t; the
//! hinge spans L = 2R along its local x axis; its thickness is
//! h(x) = t + 2R − 2·√(R² − (x − R)²), x ∈ [0, 2R]; out-of-plane width b.
//!
//! Compliances follow Castigliano's theorem on the variable-thickness Euler–Bernoulli beam
//! (the derivation behind Lobontiu 2002, "Compliant Mechanisms: Design of Flexure Hinges",
//! ch. 2, and Wu & Zhou 2002, Rev. Sci. Instrum. 73, 3101), plus Timoshenko shear in C_yF:
//! ```text
//! C_xF = ∫ dx / (E b h),   C_θM = ∫ 12 dx / (E b h³),
//! C_yM = ∫ 12 (L − x) dx / (E b h³),   C_yF = ∫ 12 (L − x)² dx / (E b h³) + ∫ dx / (κ G b h)
//! ```
//! The integrals are evaluated with the substitution x − R = R·sin φ, which removes the
//! steep peak at the notch, and composite Simpson quadrature. [`paros_weisbord_c_theta`]
//! gives the exact closed form of C_θM (Paros & Weisbord 1965, as restated by Yong, Lu &
//! Handley 2008, Precis. Eng. 32, 63) and is used to test the quadrature.

use super::SegmentCompliance;
use crate::material::Material;
use crate::rules::Rule;

/// Shear correction factor κ of a rectangular section [-].
const KAPPA_RECT: f64 = 5.0 / 6.0;
/// Simpson intervals over φ ∈ [−π/2, π/2] (even); 2000 gives < 1e-9 relative error.
const INTERVALS: usize = 2000;

/// A circular notch hinge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CircularHinge {
    /// Notch radius R [m].
    pub radius: f64,
    /// Minimum ligament thickness t [m].
    pub thickness: f64,
    /// Out-of-plane width b [m].
    pub width: f64,
    /// Material.
    pub material: Material,
}

/// Paros–Weisbord exact rotational compliance C_θM [rad/(N·m)] of a full circular notch hinge,
/// with s = R/t:
/// C_θM = 12/(E b R²) · [ 2s³(6s² + 4s + 1) / ((2s + 1)(4s + 1)²)
///                       + 12 s⁴ (2s + 1) / (4s + 1)^{5/2} · arctan √(4s + 1) ].
pub fn paros_weisbord_c_theta(radius: f64, thickness: f64, width: f64, youngs_modulus: f64) -> f64 {
    let s = radius / thickness;
    let q = 4.0 * s + 1.0;
    let a = 2.0 * s.powi(3) * (6.0 * s * s + 4.0 * s + 1.0) / ((2.0 * s + 1.0) * q * q);
    let b = 12.0 * s.powi(4) * (2.0 * s + 1.0) / q.powf(2.5) * q.sqrt().atan();
    12.0 / (youngs_modulus * width * radius * radius) * (a + b)
}

impl CircularHinge {
    /// Hinge length along its axis, L = 2R [m].
    pub fn length(&self) -> f64 {
        2.0 * self.radius
    }

    /// Thickness profile h(x) [m] at position x ∈ [0, 2R] [m].
    pub fn thickness_at(&self, x: f64) -> f64 {
        let r = self.radius;
        let d = (x - r).clamp(-r, r);
        self.thickness + 2.0 * r - 2.0 * (r * r - d * d).sqrt()
    }

    /// Composite Simpson of f(x, h(x)) dx over the hinge, in the φ variable.
    fn integrate(&self, f: impl Fn(f64, f64) -> f64) -> f64 {
        let r = self.radius;
        let (a, b) = (-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2);
        let step = (b - a) / INTERVALS as f64;
        let g = |phi: f64| {
            let x = r + r * phi.sin();
            let h = self.thickness + 2.0 * r * (1.0 - phi.cos());
            f(x, h) * r * phi.cos()
        };
        let mut s = g(a) + g(b);
        for k in 1..INTERVALS {
            let w = if k % 2 == 1 { 4.0 } else { 2.0 };
            s += w * g(a + k as f64 * step);
        }
        s * step / 3.0
    }

    /// Free-end compliance of the hinge (start of the notch clamped).
    pub fn compliance(&self) -> SegmentCompliance {
        let e = self.material.youngs_modulus;
        let g = self.material.shear_modulus();
        let b = self.width;
        let l = self.length();
        SegmentCompliance {
            length: l,
            c_x_f: self.integrate(|_, h| 1.0 / (e * b * h)),
            c_y_f: self.integrate(|x, h| {
                12.0 * (l - x).powi(2) / (e * b * h.powi(3)) + 1.0 / (KAPPA_RECT * g * b * h)
            }),
            c_y_m: self.integrate(|x, h| 12.0 * (l - x) / (e * b * h.powi(3))),
            c_theta_m: self.integrate(|_, h| 12.0 / (e * b * h.powi(3))),
        }
    }

    /// Maximum bending stress [Pa] at the ligament for a hinge rotation `theta` [rad] (pure
    /// moment M = θ/C_θM) plus an axial force `axial_force` [N], with the stress-concentration
    /// factor K_t = (1 + t/(2R))^{9/20} of Yong, Lu & Handley 2008 (their Eq. for circular
    /// notches, fitted to FEA): σ = K_t·(6M/(b t²)) + |F|/(b t).
    pub fn max_stress(&self, theta: f64, axial_force: f64) -> f64 {
        let (t, b) = (self.thickness, self.width);
        let m = theta.abs() / self.compliance().c_theta_m;
        let kt = (1.0 + t / (2.0 * self.radius)).powf(0.45);
        kt * 6.0 * m / (b * t * t) + axial_force.abs() / (b * t)
    }

    /// Check the geometry is physical; the error names the parameter.
    pub fn validate(&self) -> Result<(), HingeError> {
        for (parameter, value) in [
            ("radius", self.radius),
            ("thickness", self.thickness),
            ("width", self.width),
        ] {
            if !Rule::Positive.holds(value) {
                return Err(HingeError {
                    parameter,
                    value,
                    reason: Rule::Positive.describe("m"),
                });
            }
        }
        Ok(())
    }
}

/// A hinge dimension that is not physical.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("hinge {parameter} = {value} {reason}")]
pub struct HingeError {
    /// The dimension: radius, thickness or width.
    pub parameter: &'static str,
    /// Its value [m].
    pub value: f64,
    /// The rule it breaks, with the unit.
    pub reason: String,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::Material;

    fn hinge(r: f64, t: f64) -> CircularHinge {
        CircularHinge {
            radius: r,
            thickness: t,
            width: 12e-3,
            material: Material::AA7075_T651,
        }
    }

    #[test]
    fn quadrature_matches_paros_weisbord_closed_form() {
        for (r, t) in [
            (2e-3, 0.5e-3),
            (2.5e-3, 0.8e-3),
            (3e-3, 1.2e-3),
            (1e-3, 1e-3),
        ] {
            let h = hinge(r, t);
            let exact = paros_weisbord_c_theta(r, t, h.width, h.material.youngs_modulus);
            let num = h.compliance().c_theta_m;
            assert!(
                ((num - exact) / exact).abs() < 1e-7,
                "R={r} t={t}: {num} vs {exact}"
            );
        }
    }

    #[test]
    fn thin_hinge_tends_to_the_simplified_paros_weisbord_law() {
        // For t ≪ R: C_θM → 9π √R / (2 E b t^{5/2}) (Paros & Weisbord's simplified equation).
        let h = hinge(5e-3, 0.02e-3);
        let simple = 9.0 * std::f64::consts::PI * h.radius.sqrt()
            / (2.0 * h.material.youngs_modulus * h.width * h.thickness.powf(2.5));
        let c = h.compliance().c_theta_m;
        assert!(((c - simple) / simple).abs() < 0.01, "{c} vs {simple}");
    }

    #[test]
    fn axial_compliance_matches_closed_form_and_limits() {
        // ∫dx/h closed form: (1/(E b))·[−π/2 + 2(2s+1)/√(4s+1)·arctan √(4s+1)], s = R/t.
        let h = hinge(2.5e-3, 0.8e-3);
        let s = h.radius / h.thickness;
        let q = (4.0 * s + 1.0).sqrt();
        let exact = (-std::f64::consts::FRAC_PI_2 + 2.0 * (2.0 * s + 1.0) / q * q.atan())
            / (h.material.youngs_modulus * h.width);
        let c = h.compliance().c_x_f;
        assert!(((c - exact) / exact).abs() < 1e-7, "{c} vs {exact}");
        // Bounded by a uniform bar of thickness t (upper) and of t + 2R (lower).
        let e = h.material.youngs_modulus;
        assert!(c < 2.0 * h.radius / (e * h.width * h.thickness));
        assert!(c > 2.0 * h.radius / (e * h.width * (h.thickness + 2.0 * h.radius)));
    }

    #[test]
    fn compliance_matrix_is_symmetric_positive_definite() {
        let m = hinge(2.5e-3, 0.8e-3).compliance().matrix();
        assert_eq!(m, m.transpose());
        assert!(m.cholesky().is_some());
    }

    #[test]
    fn stress_grows_with_rotation_and_validate_names_the_parameter() {
        let h = hinge(2.5e-3, 0.8e-3);
        assert!(h.max_stress(2e-3, 0.0) > h.max_stress(1e-3, 0.0));
        assert!((h.max_stress(2e-3, 0.0) / h.max_stress(1e-3, 0.0) - 2.0).abs() < 1e-12);
        let bad = CircularHinge {
            thickness: -1e-3,
            ..h
        };
        assert_eq!(bad.validate().unwrap_err().parameter, "thickness");
    }
}
