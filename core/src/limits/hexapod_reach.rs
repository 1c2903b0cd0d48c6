//! Reachability of a hydraulic hexapod (paper 002) set-point: the pose Δ from home (x, y, z
//! [m], roll, pitch, yaw [rad]) needs the leg elongations d = d_bias + R·Δ that the
//! `kinematics` node sends (R = R_d,real = K⁻¹·R_d of Eq. 18 with the FE influence factors, or
//! the nominal R_d of Eq. 9, whichever mapping it runs: both are checked). Each leg's stroke
//! is what `hydraulic_valve_driver` clamps its reference to, the nominal rising branch from 0
//! to p_max; the usable stroke keeps `travel_margin_pa`·k_p free at both ends, the headroom
//! the leg and pose loops need to correct model error about the set-point.

use nalgebra::{Matrix6, Vector6};

use super::reach::within_strokes;
use crate::stages::hexapod_6dof::HexapodSetup;

/// Leg names in the order of the URDF's legs.
const LEGS: [&str; 6] = ["leg_1", "leg_2", "leg_3", "leg_4", "leg_5", "leg_6"];

/// Leg elongation at the operating pressure `bias_pressure_pa` [Pa] on the nominal leg's rising
/// branch [m]: home, where every leg stands.
pub fn bias_elongation(s: &HexapodSetup, bias_pressure_pa: f64) -> f64 {
    let leg = &s.params.valve_driver.leg;
    leg.rising_offset_m + leg.kp_m_per_pa * bias_pressure_pa
}

/// The pose → leg maps of the kinematics node and the legs' strokes.
#[derive(Debug, Clone, PartialEq)]
pub struct HexapodReach {
    /// (mapping name, pose → leg elongation [m/m, m/rad]).
    maps: Vec<(&'static str, Matrix6<f64>)>,
    /// Elongation at home [m].
    d_bias: f64,
    /// Stroke ends: the nominal rising branch at 0 and at p_max [m].
    stroke: (f64, f64),
    /// Leg compliance k_p [m/Pa]: converts the pressure margin into a stroke margin.
    kp_m_per_pa: f64,
}

impl HexapodReach {
    /// From the stage (geometry, FE factors, leg, relief and DAC range) with home at
    /// `bias_pressure_pa` [Pa]; errors name the cause.
    pub fn new(s: &HexapodSetup, bias_pressure_pa: f64) -> Result<Self, String> {
        let fe = s.rd_real_fe().map_err(|e| e.to_string())?;
        let leg = &s.params.valve_driver.leg;
        let (lo, hi) = (
            leg.rising_offset_m,
            leg.rising_offset_m + leg.kp_m_per_pa * s.p_max_pa(),
        );
        let d_bias = bias_elongation(s, bias_pressure_pa);
        if !(lo < d_bias && d_bias < hi) {
            return Err(format!(
                "hexapod reach: home elongation {d_bias:.3e} m lies outside the leg stroke [{lo:.3e}, {hi:.3e}] m"
            ));
        }
        Ok(HexapodReach {
            maps: vec![("fe", fe), ("nominal", s.rd())],
            d_bias,
            stroke: (lo, hi),
            kp_m_per_pa: leg.kp_m_per_pa,
        })
    }

    /// The leg elongations [m] that hold the pose `v` (from home) with `mapping`'s map.
    pub fn elongations(&self, mapping: usize, v: &[f64; 6]) -> Vector6<f64> {
        Vector6::repeat(self.d_bias) + self.maps[mapping].1 * Vector6::from(*v)
    }

    /// Ok if `v` (six values) is held with every leg `travel_margin_pa`·k_p inside its stroke
    /// under every mapping; else the mapping, the leg, the elongation and the usable stroke.
    pub fn check(&self, v: &[f64], travel_margin_pa: f64) -> Result<(), String> {
        let v: [f64; 6] = v.try_into().map_err(|_| {
            format!(
                "hexapod reach: {} values for (x, y, z, roll, pitch, yaw)",
                v.len()
            )
        })?;
        let (lo, hi) = self.stroke;
        let margin = travel_margin_pa * self.kp_m_per_pa;
        for (k, (name, _)) in self.maps.iter().enumerate() {
            let d = self.elongations(k, &v);
            within_strokes(d.as_slice(), &[lo; 6], &[hi; 6], margin, &LEGS)
                .map_err(|e| format!("{e} (mapping {name})"))?;
        }
        Ok(())
    }

    /// The pose command `v` scaled towards home until every leg, under every mapping, lies
    /// `travel_margin_pa`·k_p inside its stroke (the legs are linear in the pose, so the
    /// command keeps its direction): None if `v` is already inside, else the clamped command.
    pub fn clamp(&self, v: &[f64; 6], travel_margin_pa: f64) -> Option<[f64; 6]> {
        let (lo, hi) = self.stroke;
        let m = travel_margin_pa * self.kp_m_per_pa;
        let mut scale = 1.0f64;
        for (map_k, _) in self.maps.iter().enumerate() {
            let d = self.elongations(map_k, v);
            for di in d.iter() {
                let dev = di - self.d_bias;
                let room = if dev > 0.0 {
                    hi - m - self.d_bias
                } else {
                    lo + m - self.d_bias
                };
                if dev != 0.0 && room / dev < scale {
                    scale = (room / dev).max(0.0);
                }
            }
        }
        (scale < 1.0).then(|| v.map(|x| x * scale))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stages::contract::Stage;

    #[test]
    fn home_is_mid_stroke_a_lift_uses_every_leg_and_a_tilted_corner_runs_out_of_stroke() {
        let s = crate::stages::hexapod_6dof::Hexapod6dof::embedded().unwrap();
        let c = &s.params.controller;
        let r = HexapodReach::new(&s, c.bias_pressure_pa).unwrap();
        let leg = &s.params.valve_driver.leg;
        // Home: every leg at 125 bar on the rising branch, 0.09187 µm/bar − 0.82 µm.
        let home = r.elongations(0, &[0.0; 6]);
        let want = -0.82e-6 + 0.09187e-6 * 125.0;
        assert!(home.iter().all(|d| (d - want).abs() < 1e-12), "{home}");
        // Stroke 0 … 250 bar: 22.97 µm; the 15 bar margin keeps 1.378 µm free at each end.
        let (lo, hi) = r.stroke;
        assert!((hi - lo - 250e5 * leg.kp_m_per_pa).abs() < 1e-12);
        let margin = c.travel_margin_pa * leg.kp_m_per_pa;
        assert!((margin - 1.378e-6).abs() < 1e-9, "{margin}");
        // A pure z lift moves the six legs alike (the platform's circular symmetry).
        for k in 0..2 {
            let d = r.elongations(k, &[0.0, 0.0, 1e-6, 0.0, 0.0, 0.0]) - home;
            assert!(
                d.iter()
                    .all(|x| (x - d[0]).abs() < 0.01 * d[0].abs() && *x > 0.0),
                "{d}"
            );
        }
        // Linear in the pose: the lift at which a leg reaches the end of its usable stroke.
        let d1 = (r.elongations(0, &[0.0, 0.0, 1e-6, 0.0, 0.0, 0.0]) - home)[0];
        let z_top = (hi - margin - want) / d1 * 1e-6;
        println!(
            "pure lift to the usable stroke's top: {:.2} µm",
            z_top * 1e6
        );
        let mut box_corner = [5e-6, 5e-6, 5e-6, 5e-5, 5e-5, 5e-5];
        let q = r.elongations(0, &box_corner);
        println!(
            "box corner (5, 5, 5) µm, (50, 50, 50) µrad: legs {:.2?} µm, usable [{:.2}, {:.2}] µm",
            (q * 1e6).as_slice(),
            (lo + margin) * 1e6,
            (hi - margin) * 1e6
        );
        assert!(r
            .check(&[0.0, 0.0, 0.99 * z_top, 0.0, 0.0, 0.0], c.travel_margin_pa)
            .is_ok());
        let e = r
            .check(&[0.0, 0.0, 1.01 * z_top, 0.0, 0.0, 0.0], c.travel_margin_pa)
            .unwrap_err();
        assert!(e.contains("leg_") && e.contains("unreachable"), "{e}");
        assert!(r.check(&box_corner, c.travel_margin_pa).is_err());
        // Inside the box on two axes only: pitch and yaw at 50 µrad ask leg 3 for 21.97 µm
        // and leg 6 for −0.64 µm of a usable 0.56 … 20.77 µm.
        let e = r
            .check(&[0.0, 0.0, 0.0, 0.0, 5e-5, 5e-5], c.travel_margin_pa)
            .unwrap_err();
        assert!(e.contains("leg_3") && e.contains("mapping fe"), "{e}");
        box_corner = [0.0, 0.0, 5e-6, 0.0, 0.0, 5e-5];
        assert!(r.check(&box_corner, c.travel_margin_pa).is_ok());
        // The clamp: inside untouched; beyond, scaled to the usable stroke's end.
        assert!(r.clamp(&box_corner, c.travel_margin_pa).is_none());
        let far = [0.0, 0.0, 2.0 * z_top, 0.0, 0.0, 0.0];
        let cl = r.clamp(&far, c.travel_margin_pa).unwrap();
        // z_top is the FE mapping's; the nominal one may stop the lift a little earlier.
        assert!(cl[2] <= z_top && cl[2] > 0.99 * z_top, "{cl:?} vs {z_top}");
        assert!(r.check(&cl, c.travel_margin_pa * 0.999).is_ok());
        let tilt = r
            .clamp(&[0.0, 0.0, 0.0, 0.0, 5e-5, 5e-5], c.travel_margin_pa)
            .unwrap();
        assert!((tilt[4] - tilt[5]).abs() < 1e-18 && tilt[4] < 5e-5);
        assert!(r.check(&tilt, c.travel_margin_pa * 0.999).is_ok());
        assert!(r.check(&[f64::NAN; 6], 0.0).is_err());
        assert!(r.check(&[0.0; 5], 0.0).is_err());
    }
}
