//! Reachability of an APA tripod (paper 001) set-point: the pose (z, θx, θy) held at rest needs
//! the APA voltages V = K_m4·y (the model inversion of Eq. 30 with every derivative zero, as
//! the `kinematics` node computes it). Each APA's free displacement α·C̄·V [m] must then lie in
//! its stroke α·C̄·[V_min, V_max] less the control margin. Expressed in metres so the margin
//! reads as headroom of the actuator; the check itself is the amplifier's voltage range.

use nalgebra::{Matrix3, Vector3};

use super::reach::within_strokes;
use crate::actuator::apa::ApaParams;
use crate::stages::tripod_3axis::electromech::ElectromechModel;
use crate::stages::tripod_3axis::flatness::FlatnessGains;

/// APA names in the order of the lines a, b, c.
const APAS: [&str; 3] = ["apa_a", "apa_b", "apa_c"];

/// The static inverse kinematics of the tripod and its APA strokes.
#[derive(Debug, Clone, PartialEq)]
pub struct TripodReach {
    /// K_m4 of Eq. 30 [V/m, V/rad].
    km4: Matrix3<f64>,
    /// Free displacement per volt, α_pzt·C̄ [m/V].
    m_per_v: f64,
    /// Stroke ends, free displacement at V_min and V_max [m].
    stroke: (f64, f64),
}

impl TripodReach {
    /// From the model (K_m4, α, C̄) and the APA's voltage range; errors name the cause.
    pub fn new(model: &ElectromechModel, apa: &ApaParams) -> Result<Self, String> {
        let km4 = FlatnessGains::new(model).map_err(|e| e.to_string())?.km[3];
        let m_per_v = model.alpha * model.c_bar;
        if !(m_per_v.is_finite() && m_per_v > 0.0) {
            return Err(format!("tripod reach: α·C̄ = {m_per_v:e} m/V must be > 0"));
        }
        Ok(TripodReach {
            km4,
            m_per_v,
            stroke: (m_per_v * apa.voltage_min_v, m_per_v * apa.voltage_max_v),
        })
    }

    /// The APA free displacements [m] that hold the pose `y` (z [m], θx, θy [rad]).
    pub fn displacements(&self, y: &[f64; 3]) -> Vector3<f64> {
        self.km4 * Vector3::from(*y) * self.m_per_v
    }

    /// Ok if `y` (three values) is held with every APA at least `margin_m` [m] inside its
    /// stroke; else the APA, the displacement and the usable stroke.
    pub fn check(&self, y: &[f64], margin_m: f64) -> Result<(), String> {
        let y: [f64; 3] = y
            .try_into()
            .map_err(|_| format!("tripod reach: {} values for (z, θx, θy)", y.len()))?;
        let q = self.displacements(&y);
        let (lo, hi) = self.stroke;
        within_strokes(q.as_slice(), &[lo; 3], &[hi; 3], margin_m, &APAS)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stages::tripod_3axis::{stage, TripodSetup};

    #[test]
    fn a_pure_lift_uses_every_apa_alike_and_a_tilted_lift_runs_out_of_stroke() {
        let s = TripodSetup::load(stage::URDF.text, "urdf", stage::PARAMS.text, "params").unwrap();
        let apa = &s.params.apa_driver;
        let r = TripodReach::new(&s.model, apa).unwrap();
        // At rest no voltage: no displacement.
        assert!(r.displacements(&[0.0; 3]).norm() < 1e-18);
        // A pure lift is symmetric: the three APAs alike, positive for +z.
        let q = r.displacements(&[20e-6, 0.0, 0.0]);
        assert!(
            q.iter()
                .all(|v| (v - q[0]).abs() < 1e-9 * q[0].abs() && *v > 0.0),
            "{q}"
        );
        // Linear: the check is exact at the stroke's end, found by scaling the pose.
        let top = r.m_per_v * apa.voltage_max_v;
        let z_max = 20e-6 * top / q[0];
        println!(
            "z at the top of the stroke (pure lift): {:.2} µm",
            z_max * 1e6
        );
        assert!(r.check(&[0.99 * z_max, 0.0, 0.0], 0.0).is_ok());
        let e = r.check(&[1.01 * z_max, 0.0, 0.0], 0.0).unwrap_err();
        assert!(e.contains("apa_a") && e.contains("unreachable"), "{e}");
        // The margin shrinks the stroke by its width at both ends.
        let m = 0.05 * top;
        assert!(r.check(&[0.97 * z_max, 0.0, 0.0], m).is_err());
        // A tilt spreads the APAs: inside the workspace box (80 µm, ±1 mrad) a lift of 75 µm
        // with 1 mrad of tilt asks one APA for more than a lift alone.
        let qt = r.displacements(&[75e-6, 1e-3, 0.0]);
        let ql = r.displacements(&[75e-6, 0.0, 0.0]);
        assert!(qt.max() > ql.max(), "{qt} vs {ql}");
        println!(
            "(75 µm, 1 mrad, 0): APA displacements {:.1?} µm of stroke [{:.1}, {:.1}] µm",
            (qt * 1e6).as_slice(),
            r.stroke.0 * 1e6,
            r.stroke.1 * 1e6
        );
        assert!(r.check(&[f64::NAN, 0.0, 0.0], 0.0).is_err());
        assert!(r.check(&[0.0, 0.0], 0.0).is_err());
    }
}
