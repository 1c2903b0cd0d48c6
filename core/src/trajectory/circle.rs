//! Paper 000's circle-tracking test (docs/papers.md §1(c), Tables 7–8): a 50 µm-diameter circle
//! traversed once at constant tangential speed v ∈ {1, 2, 4, 8} µm/s, setpoints at 1.24 kHz.
//!
//! The paper starts *on* the circle (the stage is first positioned at the start point), so no
//! smooth approach is added: at t = 0 the setpoint is already c + R·(cos a0, sin a0) and the
//! speed jumps from 0 to v. Before t = 0 and after one period the start/end point is held.

use super::{Trajectory, TrajectoryError};

/// Circle diameter of paper 000's tracking test [m].
pub const PAPER_000_DIAMETER_M: f64 = 50e-6;
/// Tangential speeds of paper 000's tracking test (Tables 7–8) [m/s].
pub const PAPER_000_SPEEDS_M_PER_S: [f64; 4] = [1e-6, 2e-6, 4e-6, 8e-6];
/// Setpoint / controller sampling rate of paper 000 (dSPACE DS1104) [Hz].
pub const PAPER_000_SAMPLE_RATE_HZ: f64 = 1240.0;

/// One counter-clockwise revolution of a circle at constant tangential speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CircleTrajectory {
    /// Centre (x, y) [m].
    pub centre: [f64; 2],
    /// Radius [m].
    pub radius_m: f64,
    /// Tangential speed [m/s].
    pub speed_m_per_s: f64,
    /// Polar angle of the start point about the centre [rad].
    pub start_angle_rad: f64,
}

impl CircleTrajectory {
    /// A validated circle: finite centre and start angle, radius and speed finite and > 0.
    pub fn new(
        centre: [f64; 2],
        radius_m: f64,
        speed_m_per_s: f64,
        start_angle_rad: f64,
    ) -> Result<Self, TrajectoryError> {
        let bad = |field, value, reason| {
            Err(TrajectoryError::InvalidParam {
                trajectory: "circle",
                field,
                value,
                reason,
            })
        };
        for (field, value) in [
            ("centre.x", centre[0]),
            ("centre.y", centre[1]),
            ("start_angle_rad", start_angle_rad),
        ] {
            if !value.is_finite() {
                return bad(field, value, "must be finite");
            }
        }
        if !(radius_m.is_finite() && radius_m > 0.0) {
            return bad("radius_m", radius_m, "must be finite and > 0");
        }
        if !(speed_m_per_s.is_finite() && speed_m_per_s > 0.0) {
            return bad("speed_m_per_s", speed_m_per_s, "must be finite and > 0");
        }
        Ok(CircleTrajectory {
            centre,
            radius_m,
            speed_m_per_s,
            start_angle_rad,
        })
    }

    /// Paper 000's circle (diameter 50 µm) about `centre` [m] at `speed_m_per_s` [m/s],
    /// starting at angle 0 (the +x side of the centre; the paper does not state the start).
    pub fn paper_000(centre: [f64; 2], speed_m_per_s: f64) -> Result<Self, TrajectoryError> {
        CircleTrajectory::new(centre, PAPER_000_DIAMETER_M / 2.0, speed_m_per_s, 0.0)
    }

    /// Time for one revolution, 2πR/v [s].
    pub fn period_s(&self) -> f64 {
        2.0 * std::f64::consts::PI * self.radius_m / self.speed_m_per_s
    }

    /// Angle travelled at time `t_s`, clamped to [0, 2π] [rad].
    fn swept_rad(&self, t_s: f64) -> f64 {
        (t_s.clamp(0.0, self.period_s()) * self.speed_m_per_s / self.radius_m)
            .min(2.0 * std::f64::consts::PI)
    }

    /// Setpoint at `t_s` [s]: c + R·(cos φ, sin φ) with φ = a0 + v·t/R, held at the start
    /// before 0 and at the end (= start) after one period [m]. A NaN time gives the start.
    pub fn position(&self, t_s: f64) -> [f64; 2] {
        let t = if t_s.is_nan() { 0.0 } else { t_s };
        let (s, c) = (self.start_angle_rad + self.swept_rad(t)).sin_cos();
        [
            self.centre[0] + self.radius_m * c,
            self.centre[1] + self.radius_m * s,
        ]
    }

    /// Setpoint velocity at `t_s` [s], v·(−sin φ, cos φ) during the revolution and 0 outside
    /// it [m/s] (for velocity feed-forward).
    pub fn velocity(&self, t_s: f64) -> [f64; 2] {
        if !(t_s >= 0.0 && t_s < self.period_s()) {
            return [0.0, 0.0];
        }
        let (s, c) = (self.start_angle_rad + self.swept_rad(t_s)).sin_cos();
        [-self.speed_m_per_s * s, self.speed_m_per_s * c]
    }
}

impl Trajectory for CircleTrajectory {
    fn dim(&self) -> usize {
        2
    }

    fn duration_s(&self) -> f64 {
        self.period_s()
    }

    fn setpoint(&self, t_s: f64) -> Vec<f64> {
        self.position(t_s).to_vec()
    }
}

#[cfg(test)]
mod tests {
    use super::super::{distance, sample_times};
    use super::*;

    #[test]
    fn periods_match_the_paper() {
        // docs/papers.md §1(c): 157.1, 78.5, 39.3, 19.6 s for 1, 2, 4, 8 µm/s (rounded to 0.1 s).
        let paper = [157.1, 78.5, 39.3, 19.6];
        for (&v, &p) in PAPER_000_SPEEDS_M_PER_S.iter().zip(&paper) {
            let c = CircleTrajectory::paper_000([0.0, 0.0], v).unwrap();
            assert!(
                (c.period_s() - p).abs() <= 0.05 + 1e-9,
                "v {v}: {} s",
                c.period_s()
            );
        }
        let c = CircleTrajectory::paper_000([0.0, 0.0], 2e-6).unwrap();
        assert!((c.period_s() - 78.54).abs() < 0.005);
    }

    #[test]
    fn radius_and_speed_are_constant() {
        let c = CircleTrajectory::new([10e-6, -4e-6], 25e-6, 8e-6, 0.7).unwrap();
        let times = sample_times(c.period_s(), PAPER_000_SAMPLE_RATE_HZ);
        let dt = 1.0 / PAPER_000_SAMPLE_RATE_HZ;
        for &t in &times {
            let p = c.position(t);
            assert!((distance(&p, &c.centre) - 25e-6).abs() < 1e-18, "t {t}");
        }
        // Central differences inside the revolution: chord/time = v·sinc, ≈ v to 1e-6.
        for &t in times.iter().skip(1).take(times.len() - 3) {
            let (a, b) = (c.position(t - dt), c.position(t + dt));
            let speed = distance(&a, &b) / (2.0 * dt);
            assert!((speed / 8e-6 - 1.0).abs() < 1e-6, "t {t}: speed {speed:e}");
            let v = c.velocity(t);
            assert!(((v[0] * v[0] + v[1] * v[1]).sqrt() / 8e-6 - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn starts_on_the_circle_turns_counter_clockwise_and_holds_the_end() {
        let a0 = 1.1_f64;
        let c = CircleTrajectory::new([1e-6, 2e-6], 25e-6, 2e-6, a0).unwrap();
        let start = c.position(0.0);
        assert_eq!(start, [1e-6 + 25e-6 * a0.cos(), 2e-6 + 25e-6 * a0.sin()]);
        assert_eq!(c.position(-5.0), start);
        // Counter-clockwise: (p − c) × v > 0 (z component).
        let p = c.position(10.0);
        let v = c.velocity(10.0);
        assert!((p[0] - c.centre[0]) * v[1] - (p[1] - c.centre[1]) * v[0] > 0.0);
        // Quarter period: the radius vector turned by +π/2.
        let q = c.position(c.period_s() / 4.0);
        let expect = [
            1e-6 + 25e-6 * (a0 + std::f64::consts::FRAC_PI_2).cos(),
            2e-6 + 25e-6 * (a0 + std::f64::consts::FRAC_PI_2).sin(),
        ];
        assert!(distance(&q, &expect) < 1e-18);
        // End of the revolution = start, then held.
        let end = c.position(c.period_s());
        assert!(distance(&end, &start) < 1e-18);
        assert_eq!(c.position(c.period_s() + 100.0), end);
        assert_eq!(c.velocity(c.period_s() + 1.0), [0.0, 0.0]);
        assert_eq!(c.setpoint(3.0), c.position(3.0).to_vec());
    }

    #[test]
    fn invalid_parameters_are_named() {
        let e = CircleTrajectory::new([0.0, 0.0], -1e-6, 1e-6, 0.0).unwrap_err();
        assert!(e.to_string().contains("`radius_m` = -0.000001"), "{e}");
        assert!(CircleTrajectory::new([f64::NAN, 0.0], 1e-6, 1e-6, 0.0)
            .unwrap_err()
            .to_string()
            .contains("centre.x"));
        assert!(CircleTrajectory::paper_000([0.0, 0.0], 0.0).is_err());
    }
}
