//! The geometric transform T_f between the line coordinates x_abc = (x_a, x_b, x_c) and the
//! platform coordinates x = (z, θx, θy) — paper 001 Eqs. 10–11, Appendix A.
//!
//! A small rotation moves a platform point p = (p_x, p_y) vertically by θx·p_y − θy·p_x
//! (right-hand rule, REP 103), so line i's attachment moves x_i = z + θx·p_y,i − θy·p_x,i:
//! x_abc = T_fᵀ·x (Eq. 10) with column i of T_f = (1, p_y,i, −p_x,i). Power conservation
//! f·ẋ = f_abc·ẋ_abc then gives f = T_f·f_abc (Eq. 11) for f = (F_z, Γx, Γy).
//!
//! With lines a, b, c at azimuths 180°, 60°, −60° and radius r this is exactly Appendix A:
//!
//! ```text
//! T_f = [ 1        1             1
//!         0    r·cos(π/6)   −r·cos(π/6)
//!         r   −r·sin(π/6)   −r·sin(π/6) ]
//! ```

use nalgebra::{Matrix3, Vector3};

use super::geometry::TripodGeometry;
use super::TripodError;

/// T_f and its inverses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlatformTransform {
    /// T_f (rows z, θx, θy; columns a, b, c) [1, m, m].
    pub t_f: Matrix3<f64>,
    /// T_f⁻¹ [1, 1/m, 1/m].
    pub t_f_inv: Matrix3<f64>,
}

impl PlatformTransform {
    /// From the three attachment points relative to the platform centre [m].
    pub fn from_attachments(points: &[Vector3<f64>; 3]) -> Result<Self, TripodError> {
        let mut t_f = Matrix3::zeros();
        for (i, p) in points.iter().enumerate() {
            t_f[(0, i)] = 1.0;
            t_f[(1, i)] = p.y;
            t_f[(2, i)] = -p.x;
        }
        let t_f_inv = t_f
            .try_inverse()
            .ok_or_else(|| TripodError::Singular("T_f (attachment points collinear)".into()))?;
        Ok(PlatformTransform { t_f, t_f_inv })
    }

    /// From the URDF geometry.
    pub fn from_geometry(g: &TripodGeometry) -> Result<Self, TripodError> {
        PlatformTransform::from_attachments(&[
            g.lines[0].attachment,
            g.lines[1].attachment,
            g.lines[2].attachment,
        ])
    }

    /// Appendix A's T_f for radius `r` [m].
    pub fn appendix_a(r: f64) -> Matrix3<f64> {
        let (c, s) = (
            (std::f64::consts::PI / 6.0).cos(),
            (std::f64::consts::PI / 6.0).sin(),
        );
        Matrix3::new(
            1.0,
            1.0,
            1.0, //
            0.0,
            r * c,
            -r * c, //
            r,
            -r * s,
            -r * s,
        )
    }

    /// Line displacements x_abc = T_fᵀ·x (Eq. 10) [m].
    pub fn lines_from_platform(&self, x: &Vector3<f64>) -> Vector3<f64> {
        self.t_f.transpose() * x
    }

    /// Platform coordinates from line displacements, x = T_f⁻ᵀ·x_abc [m, rad, rad].
    pub fn platform_from_lines(&self, x_abc: &Vector3<f64>) -> Vector3<f64> {
        self.t_f_inv.transpose() * x_abc
    }

    /// Platform loads f = T_f·f_abc (Eq. 11) [N, N·m, N·m].
    pub fn platform_load(&self, f_abc: &Vector3<f64>) -> Vector3<f64> {
        self.t_f * f_abc
    }

    /// Line forces f_abc = T_f⁻¹·f [N].
    pub fn line_forces(&self, f: &Vector3<f64>) -> Vector3<f64> {
        self.t_f_inv * f
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const URDF: &str = include_str!("../../../../urdf/tripod_3axis.urdf");

    #[test]
    fn urdf_attachments_give_appendix_a_and_a_decoupled_line_stiffness() {
        let g = TripodGeometry::from_urdf(URDF, "t.urdf").unwrap();
        let t = PlatformTransform::from_geometry(&g).unwrap();
        assert!(
            (t.t_f - PlatformTransform::appendix_a(0.12)).norm() < 1e-14,
            "{}",
            t.t_f
        );
        // docs/papers.md §2(b) [D]: T_f·T_fᵀ = diag(3, 1.5r², 1.5r²).
        let tt = t.t_f * t.t_f.transpose();
        let want = Matrix3::from_diagonal(&Vector3::new(3.0, 1.5 * 0.0144, 1.5 * 0.0144));
        assert!((tt - want).norm() < 1e-15);
    }

    #[test]
    fn power_is_conserved_and_maps_invert() {
        let t = PlatformTransform::from_attachments(&[
            Vector3::new(-0.05, 0.0, 0.0),
            Vector3::new(0.03, 0.04, 0.0),
            Vector3::new(0.02, -0.05, 0.0),
        ])
        .unwrap();
        let x = Vector3::new(3e-6, 2e-5, -1e-5);
        let f_abc = Vector3::new(1.0, -2.0, 0.5);
        let xa = t.lines_from_platform(&x);
        assert!((t.platform_from_lines(&xa) - x).norm() < 1e-18);
        assert!((t.platform_load(&f_abc).dot(&x) - f_abc.dot(&xa)).abs() < 1e-18);
        assert!((t.line_forces(&t.platform_load(&f_abc)) - f_abc).norm() < 1e-12);
        let collinear = [Vector3::zeros(), Vector3::x(), Vector3::x() * 2.0];
        assert!(PlatformTransform::from_attachments(&collinear).is_err());
    }
}
