//! Hydraulic microactuator leg of paper 002 (Portman et al. 2001, Fig. 4, Eq. 1;
//! docs/papers.md §3(b), §3(c)): a thin-walled steel cylinder closed by a base, elongated
//! axially by the pressure p of the liquid inside it.
//!
//! Static model (the actuator has no moving mass and no flow; its own dynamics, > 4·10³ rad/s,
//! are two orders above the valve's, so a static map of pressure to elongation is the model):
//!
//! - Eq. 1: Δl = p·l_p·D_in² / ((D_out² − D_in²)·E) = k_p·p, see [`transfer_factor_eq1`];
//! - two branches, as measured for leg 1 (paper Sec. 6): rising Δl = k_r·p + o_r, falling
//!   Δl = k_f·p + o_f with k_f = k_r·(1 − h). The paper's hysteresis figure 2.24 % is the
//!   relative slope difference h = (k_r − k_f)/k_r, so that is what the parameter is;
//! - which branch the leg is on is a play (backlash) operator on the pressure, of half-width
//!   r = p_t/2 (the Prandtl–Ishlinskii play of [`crate::hysteresis`]): after a reversal the
//!   output moves linearly from one branch to the other over a pressure travel p_t, then
//!   follows the new line. Being a play, it is rate-independent and has closed minor loops
//!   with return-point memory: a small pressure ripple inside the play does not drift the
//!   leg between the branches;
//! - the negative intercepts (−0.82 µm, −0.80 µm) of the regression lines mean that the first
//!   few bar produce no elongation (seating of the end cap): the output is max(0, ·), so the
//!   leg never contracts below its rest length.
//!
//! Note the leg-1 branches as printed put the *falling* line below the rising one (0.30 µm at
//! 100 bar): the loop is traversed clockwise. The model keeps that as measured.
//!
//! Pressures outside 0..`pressure_max_pa` are refused with an error naming the leg (the valve
//! driver upstream clamps its demand, so a correct caller never sees it).

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::hysteresis::PrandtlIshlinskii;

/// Pascal per bar: the paper's pressure unit, for the edges (tables, docs) only.
pub const PA_PER_BAR: f64 = 1.0e5;

/// Errors of the hydraulic leg; each names the leg.
#[derive(Debug, Error, PartialEq)]
pub enum HydraulicLegError {
    /// A parameter outside its valid range; `field` is the params key.
    #[error("hydraulic leg `{leg}`: parameter `{field}` = {value}: {reason}")]
    InvalidParam {
        /// Leg name.
        leg: String,
        /// Parameter (serde key) name.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// The rule it breaks.
        reason: &'static str,
    },
    /// A pressure outside the leg's range 0..p_max.
    #[error(
        "hydraulic leg `{leg}`: pressure {:.3} bar is outside the range 0–{:.1} bar",
        pressure_pa / PA_PER_BAR,
        max_pa / PA_PER_BAR
    )]
    PressureOutOfRange {
        /// Leg name.
        leg: String,
        /// The rejected pressure [Pa].
        pressure_pa: f64,
        /// Upper end of the range [Pa].
        max_pa: f64,
    },
    /// A NaN or infinite pressure (an upstream fault).
    #[error("hydraulic leg `{leg}`: pressure {value} is not finite")]
    NotFinite {
        /// Leg name.
        leg: String,
        /// The value given [Pa].
        value: f64,
    },
}

/// Eq. 1: transfer factor k_p = l_p·D_in² / ((D_out² − D_in²)·E) [m/Pa] of a closed thin-walled
/// cylinder of length `l_p` [m], outer and inner diameters `d_out`, `d_in` [m] and Young's
/// modulus `e` [Pa]. (Poisson coupling is ignored, as in the paper; docs/papers.md §3(b).)
/// Returns NaN for a non-physical geometry (d_in ≥ d_out or a non-positive argument).
pub fn transfer_factor_eq1(l_p: f64, d_out: f64, d_in: f64, e: f64) -> f64 {
    if !(l_p > 0.0 && d_in > 0.0 && d_out > d_in && e > 0.0) {
        return f64::NAN;
    }
    l_p * d_in * d_in / ((d_out * d_out - d_in * d_in) * e)
}

/// Parameters of one leg; unknown keys are rejected. Defaults: the paper's nominal transfer
/// factor with the hysteresis and offsets measured on leg 1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HydraulicLegParams {
    /// Leg name used in messages, e.g. "leg 3".
    pub name: String,
    /// Rising-branch slope k_r = k_p [m/Pa]. Default: the paper's nominal k_p, 0.09187 µm/bar
    /// (Eq. 1). The slope measured on leg 1 is 0.1430 µm/bar: a real model-vs-test gap that
    /// the nominal model keeps (see [`HydraulicLegParams::measured_leg1`]).
    pub kp_m_per_pa: f64,
    /// Relative slope deficit of the falling branch h = (k_r − k_f)/k_r [-]. Leg 1: 2.24 %.
    pub hysteresis_fraction: f64,
    /// Intercept o_r of the rising-branch line [m]. Leg 1: −0.82 µm.
    pub rising_offset_m: f64,
    /// Intercept o_f of the falling-branch line [m]. Leg 1: −0.80 µm.
    pub falling_offset_m: f64,
    /// Pressure travel p_t over which the output moves fully onto the other branch after a
    /// reversal (twice the play's half-width) [Pa]. Default 5 bar (assumption [S]: the paper
    /// shows only the branches).
    pub transition_pa: f64,
    /// Highest admissible pressure [Pa]. Paper: 0–200 bar in service, 250 bar in identification.
    pub pressure_max_pa: f64,
}

impl Default for HydraulicLegParams {
    fn default() -> Self {
        HydraulicLegParams {
            name: "leg".into(),
            kp_m_per_pa: 0.09187e-6 / PA_PER_BAR,
            hysteresis_fraction: 1.0 - 0.1398 / 0.1430,
            rising_offset_m: -0.82e-6,
            falling_offset_m: -0.80e-6,
            transition_pa: 5.0 * PA_PER_BAR,
            pressure_max_pa: 250.0 * PA_PER_BAR,
        }
    }
}

impl HydraulicLegParams {
    /// Leg 1 as measured (paper Sec. 6): rising 0.1430·p − 0.82 µm, falling 0.1398·p − 0.80 µm
    /// (p in bar). The model-vs-test reference for the discovery work; not the nominal model.
    pub fn measured_leg1() -> Self {
        HydraulicLegParams {
            name: "leg 1 (measured)".into(),
            kp_m_per_pa: 0.1430e-6 / PA_PER_BAR,
            ..Default::default()
        }
    }

    /// Falling-branch slope k_f = k_r·(1 − h) [m/Pa].
    pub fn falling_slope_m_per_pa(&self) -> f64 {
        self.kp_m_per_pa * (1.0 - self.hysteresis_fraction)
    }

    /// Check every field's range; the error names the leg and the field.
    pub fn validate(&self) -> Result<(), HydraulicLegError> {
        let bad = |field: &'static str, value: f64, reason: &'static str| {
            Err(HydraulicLegError::InvalidParam {
                leg: self.name.clone(),
                field,
                value,
                reason,
            })
        };
        for (field, value) in [
            ("kp_m_per_pa", self.kp_m_per_pa),
            ("transition_pa", self.transition_pa),
            ("pressure_max_pa", self.pressure_max_pa),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return bad(field, value, "must be finite and > 0");
            }
        }
        if !(self.hysteresis_fraction.is_finite() && (0.0..0.5).contains(&self.hysteresis_fraction))
        {
            return bad(
                "hysteresis_fraction",
                self.hysteresis_fraction,
                "must be in [0, 0.5) (the paper's legs show < 2.5 %)",
            );
        }
        for (field, value) in [
            ("rising_offset_m", self.rising_offset_m),
            ("falling_offset_m", self.falling_offset_m),
        ] {
            // An intercept beyond the elongation at full pressure would leave no stroke.
            if !(value.is_finite() && value.abs() < 0.5 * self.kp_m_per_pa * self.pressure_max_pa) {
                return bad(
                    field,
                    value,
                    "must be finite and smaller in magnitude than half the stroke",
                );
            }
        }
        Ok(())
    }
}

/// One leg with its branch memory.
#[derive(Debug, Clone)]
pub struct HydraulicLeg {
    params: HydraulicLegParams,
    /// Play of half-width p_t/2 on the pressure: its position w tells the branch.
    play: PrandtlIshlinskii,
    /// Last accepted pressure [Pa].
    pressure_pa: f64,
    /// Elongation at that pressure [m].
    elongation_m: f64,
}

impl HydraulicLeg {
    /// A leg at rest: p = 0 on the rising branch (as a leg that has been cycled before).
    pub fn new(params: HydraulicLegParams) -> Result<Self, HydraulicLegError> {
        params.validate()?;
        let r = 0.5 * params.transition_pa;
        // Memory w = −r at p = 0: the state a descent to 0 leaves, i.e. on the rising side.
        let play = PrandtlIshlinskii::new(vec![r], vec![1.0])
            .and_then(|p| p.with_initial_states(vec![-r]))
            .map_err(|_| HydraulicLegError::InvalidParam {
                leg: params.name.clone(),
                field: "transition_pa",
                value: params.transition_pa,
                reason: "must be finite and > 0",
            })?;
        Ok(HydraulicLeg {
            params,
            play,
            pressure_pa: 0.0,
            elongation_m: 0.0,
        })
    }

    /// Back to the state after `new`.
    pub fn reset(&mut self) {
        self.play.reset();
        self.pressure_pa = 0.0;
        self.elongation_m = 0.0;
    }

    /// The parameters.
    pub fn params(&self) -> &HydraulicLegParams {
        &self.params
    }

    /// Branch state s ∈ [0, 1]: 0 on the rising branch, 1 on the falling one, between in a
    /// transition [-].
    pub fn branch_state(&self) -> f64 {
        let r = 0.5 * self.params.transition_pa;
        let w = self.play.states()[0];
        ((w - (self.pressure_pa - r)) / (2.0 * r)).clamp(0.0, 1.0)
    }

    /// Last accepted pressure [Pa].
    pub fn pressure_pa(&self) -> f64 {
        self.pressure_pa
    }

    /// Present elongation Δl [m] (≥ 0).
    pub fn elongation_m(&self) -> f64 {
        self.elongation_m
    }

    /// The straight line of the rising (`rising` = true) or falling branch at pressure `p_pa`
    /// [Pa] → [m] (without seating or transition).
    pub fn branch_line_m(&self, rising: bool, p_pa: f64) -> f64 {
        if rising {
            self.params.kp_m_per_pa * p_pa + self.params.rising_offset_m
        } else {
            self.params.falling_slope_m_per_pa() * p_pa + self.params.falling_offset_m
        }
    }

    /// Pressure [Pa] at which the rising branch line gives elongation `d_m` [m]: the static
    /// inverse a controller uses as feedforward. Not clamped: the caller checks the range.
    pub fn rising_inverse_pa(&self, d_m: f64) -> f64 {
        (d_m - self.params.rising_offset_m) / self.params.kp_m_per_pa
    }

    /// Elongations at the ends of the pressure range on the rising branch [m]: (0, Δl(p_max)).
    pub fn stroke_m(&self) -> (f64, f64) {
        (
            0.0,
            self.branch_line_m(true, self.params.pressure_max_pa)
                .max(0.0),
        )
    }

    /// Apply pressure `p_pa` [Pa] and return the elongation Δl [m]. A pressure outside
    /// [0, p_max] or not finite is refused (error naming the leg) and the state is unchanged.
    pub fn apply(&mut self, p_pa: f64) -> Result<f64, HydraulicLegError> {
        if !p_pa.is_finite() {
            return Err(HydraulicLegError::NotFinite {
                leg: self.params.name.clone(),
                value: p_pa,
            });
        }
        if !(0.0..=self.params.pressure_max_pa).contains(&p_pa) {
            return Err(HydraulicLegError::PressureOutOfRange {
                leg: self.params.name.clone(),
                pressure_pa: p_pa,
                max_pa: self.params.pressure_max_pa,
            });
        }
        self.play.output(p_pa);
        self.pressure_pa = p_pa;
        let s = self.branch_state();
        let p = &self.params;
        let slope = p.kp_m_per_pa * (1.0 - p.hysteresis_fraction * s);
        let offset = p.rising_offset_m + (p.falling_offset_m - p.rising_offset_m) * s;
        self.elongation_m = (slope * p_pa + offset).max(0.0);
        Ok(self.elongation_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Least-squares line y = a·x + b.
    fn line_fit(x: &[f64], y: &[f64]) -> (f64, f64) {
        let n = x.len() as f64;
        let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
        let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
        let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
        let a = sxy / sxx;
        (a, my - a * mx)
    }

    #[test]
    fn eq1_gives_the_nominal_transfer_factor() {
        // docs/papers.md §3(b): 0.09231 µm/bar with E = 2.1e5 MPa; the stated 0.09187 needs E = 2.11e5.
        let k = transfer_factor_eq1(0.070, 0.035, 0.030, 2.1e11) * PA_PER_BAR;
        assert!((k / 0.09231e-6 - 1.0).abs() < 2e-4, "{k:e}");
        let k = transfer_factor_eq1(0.070, 0.035, 0.030, 2.11e11) * PA_PER_BAR;
        assert!((k / 0.09187e-6 - 1.0).abs() < 1e-3, "{k:e}");
        assert!(transfer_factor_eq1(0.07, 0.03, 0.035, 2.1e11).is_nan());
    }

    #[test]
    fn sweep_recovers_branch_lines_and_the_2_24_percent_hysteresis() {
        let mut leg = HydraulicLeg::new(HydraulicLegParams::measured_leg1()).unwrap();
        let (mut up, mut down) = ((vec![], vec![]), (vec![], vec![]));
        for k in 0..=250 {
            let p = k as f64 * PA_PER_BAR;
            let d = leg.apply(p).unwrap();
            if k >= 20 {
                up.0.push(k as f64);
                up.1.push(d * 1e6);
            }
        }
        for k in (0..250).rev() {
            let d = leg.apply(k as f64 * PA_PER_BAR).unwrap();
            // Leave out the transition after the reversal and the seating.
            if (20..=240).contains(&k) {
                down.0.push(k as f64);
                down.1.push(d * 1e6);
            }
        }
        let (kr, or) = line_fit(&up.0, &up.1);
        let (kf, of) = line_fit(&down.0, &down.1);
        assert!(
            (kr - 0.1430).abs() < 1e-9 && (or + 0.82).abs() < 1e-7,
            "{kr} {or}"
        );
        assert!(
            (kf - 0.1398).abs() < 1e-5 && (of + 0.80).abs() < 1e-3,
            "{kf} {of}"
        );
        let h = (kr - kf) / kr;
        assert!((h - 0.0224).abs() < 1e-4, "hysteresis {h}");
        // A ±1 bar ripple (inside the 5 bar play) traces a closed minor loop: after its first
        // cycle the output at 100 bar repeats exactly, and it stays between the branches.
        let ripple = |leg: &mut HydraulicLeg| {
            leg.apply(101.0 * PA_PER_BAR).unwrap();
            leg.apply(99.0 * PA_PER_BAR).unwrap();
            leg.apply(100.0 * PA_PER_BAR).unwrap()
        };
        let first = ripple(&mut leg);
        for _ in 0..100 {
            assert!((ripple(&mut leg) - first).abs() < 1e-15);
        }
        let (lo, hi) = (0.1398 * 100.0 - 0.80, 0.1430 * 100.0 - 0.82);
        assert!(
            first * 1e6 > lo - 1e-9 && first * 1e6 < hi + 1e-9,
            "{first}"
        );
        // The absolute branch gap quoted in docs/papers.md §3(f): 0.30 µm at 100 bar.
        let gap: f64 = (0.1430 - 0.1398) * 100.0 - 0.02;
        assert!((gap - 0.30).abs() < 1e-12);
    }

    #[test]
    fn output_is_continuous_rate_independent_and_never_negative() {
        let mut coarse = HydraulicLeg::new(HydraulicLegParams::default()).unwrap();
        let mut fine = coarse.clone();
        let mut prev = 0.0;
        // Up to 180 bar, down to 60, up to 120: compare at the coarse grid's points.
        let path: Vec<f64> = (0..=180)
            .chain((60..180).rev())
            .chain(61..=120)
            .map(|b| b as f64)
            .collect();
        for w in path.windows(2) {
            for s in 1..=10 {
                let p = w[0] + (w[1] - w[0]) * s as f64 / 10.0;
                fine.apply(p * PA_PER_BAR).unwrap();
            }
            let c = coarse.apply(w[1] * PA_PER_BAR).unwrap();
            assert!(
                (c - fine.elongation_m()).abs() < 1e-15,
                "rate dependence at {}",
                w[1]
            );
            // 1 bar steps move the output by ≤ k_p·1 bar (+ the transition's share).
            assert!((c - prev).abs() <= 2.0 * 0.09187e-6, "jump at {} bar", w[1]);
            assert!(c >= 0.0);
            prev = c;
        }
        coarse.reset();
        assert_eq!(coarse.apply(0.0).unwrap(), 0.0);
        // Seating: no elongation until the rising line crosses zero (0.82/0.09187 = 8.9 bar).
        assert_eq!(coarse.branch_state(), 0.0);
        assert_eq!(coarse.apply(8.0 * PA_PER_BAR).unwrap(), 0.0);
        assert!(coarse.apply(10.0 * PA_PER_BAR).unwrap() > 0.0);
    }

    #[test]
    fn pressure_beyond_range_is_refused_naming_the_leg_and_state_is_kept() {
        let p = HydraulicLegParams {
            name: "leg 4".into(),
            ..Default::default()
        };
        let mut leg = HydraulicLeg::new(p).unwrap();
        let d = leg.apply(100.0 * PA_PER_BAR).unwrap();
        let e = leg.apply(251.0 * PA_PER_BAR).unwrap_err();
        assert!(
            matches!(e, HydraulicLegError::PressureOutOfRange { .. }),
            "{e:?}"
        );
        let msg = e.to_string();
        assert!(
            msg.contains("leg 4") && msg.contains("251.000 bar") && msg.contains("250.0"),
            "{msg}"
        );
        assert!(leg.apply(-1.0).is_err());
        assert!(leg
            .apply(f64::NAN)
            .unwrap_err()
            .to_string()
            .contains("not finite"));
        assert_eq!(leg.elongation_m(), d);
        assert_eq!(leg.pressure_pa(), 100.0 * PA_PER_BAR);
        assert!(leg.apply(250.0 * PA_PER_BAR).is_ok());
    }

    #[test]
    fn bad_params_are_named() {
        let e = HydraulicLeg::new(HydraulicLegParams {
            kp_m_per_pa: -1.0,
            ..Default::default()
        })
        .unwrap_err();
        assert!(e.to_string().contains("kp_m_per_pa"), "{e}");
        let e = HydraulicLeg::new(HydraulicLegParams {
            hysteresis_fraction: 0.7,
            ..Default::default()
        })
        .unwrap_err();
        assert!(e.to_string().contains("hysteresis_fraction"), "{e}");
        let leg = HydraulicLeg::new(HydraulicLegParams::default()).unwrap();
        // Static inverse of the rising branch.
        let p = leg.rising_inverse_pa(10e-6);
        assert!((leg.branch_line_m(true, p) - 10e-6).abs() < 1e-18);
        assert!((leg.stroke_m().1 - (0.09187e-6 * 250.0 - 0.82e-6)).abs() < 1e-15);
    }
}
