//! Uniform beam of rectangular section (Timoshenko shear correction included), the elastic
//! body of a lever, link or bar.

use super::SegmentCompliance;
use crate::material::Material;

/// Shear correction factor κ of a rectangular section (Cowper, ν-independent approximation) [-].
const KAPPA_RECT: f64 = 5.0 / 6.0;

/// Second moment of area I = w·t³/12 [m⁴] of a rectangular section `width` w [m] across the
/// bending plane and `thickness` t [m] in it (the DFM paper's "I = wt³/12").
pub fn rect_second_moment(width: f64, thickness: f64) -> f64 {
    width * thickness.powi(3) / 12.0
}

/// A straight beam of rectangular section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RectBeam {
    /// Length [m].
    pub length: f64,
    /// Section height in the plane of motion [m].
    pub height: f64,
    /// Section width out of the plane (plate thickness) [m].
    pub width: f64,
    /// Material.
    pub material: Material,
}

impl RectBeam {
    /// Cross-section area [m²].
    pub fn area(&self) -> f64 {
        self.height * self.width
    }

    /// In-plane second moment of area I = w·h³/12 [m⁴].
    pub fn second_moment(&self) -> f64 {
        rect_second_moment(self.width, self.height)
    }

    /// Mass [kg].
    pub fn mass(&self) -> f64 {
        self.material.density * self.area() * self.length
    }

    /// Cantilever end compliance: L/EA, L³/3EI + L/κGA, L²/2EI, L/EI.
    pub fn compliance(&self) -> SegmentCompliance {
        let e = self.material.youngs_modulus;
        let g = self.material.shear_modulus();
        let (l, a, i) = (self.length, self.area(), self.second_moment());
        SegmentCompliance {
            length: l,
            c_x_f: l / (e * a),
            c_y_f: l.powi(3) / (3.0 * e * i) + l / (KAPPA_RECT * g * a),
            c_y_m: l * l / (2.0 * e * i),
            c_theta_m: l / (e * i),
        }
    }
}
