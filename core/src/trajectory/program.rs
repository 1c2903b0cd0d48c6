//! A set-point program from parameters (the `trajectory` node's block): the paper
//! trajectories by name, mapped onto a stage's task axes, with a smooth approach from home.
//!
//! Kinds: `hold` (a fixed offset), `circle` (paper 000: diameter, speed), `sine` (paper 003:
//! amplitude, frequency, periods, on `axis_a`), `tanh_pyramid` (paper 001: peak on `axis_a`
//! and `axis_b`, steps, duration), `ellipse` (paper 002 shape: radii on `axis_a`/`axis_b`,
//! tangential speed), `random` (paper 001 §5.3: band-limited random multisine of RMS
//! `amplitude` in `band_hz` on `axis_a`, and on `axis_b` too if `random_axes` is 2, for
//! `duration_s`, seeded by `seed`). Offsets are relative to the stage's home.

use serde::{Deserialize, Serialize};

use super::circle::CircleTrajectory;
use super::multisine::{MultisineSpec, RandomMultisine};
use super::sine_scan::SineScan;
use super::tanh_steps::TanhSteps;
use super::{Trajectory, TrajectoryError};

/// Parameters of a set-point program.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ProgramParams {
    /// hold | circle | sine | tanh_pyramid | ellipse | random.
    pub kind: String,
    /// Index of the first task axis the program drives [-].
    pub axis_a: usize,
    /// Index of the second task axis (2-D programs) [-].
    pub axis_b: usize,
    /// Offsets held by `hold`, per task axis [m or rad].
    pub hold: Vec<f64>,
    /// Circle diameter [m].
    pub diameter_m: f64,
    /// Tangential speed of circle/ellipse [m/s].
    pub speed_m_per_s: f64,
    /// Ellipse semi-axes along axis_a, axis_b [m].
    pub radii_m: Vec<f64>,
    /// Sine amplitude; RMS of `random` [m or rad].
    pub amplitude: f64,
    /// Sine frequency [Hz].
    pub frequency_hz: f64,
    /// Sine periods [-].
    pub periods: f64,
    /// Pyramid peaks on axis_a, axis_b [m or rad].
    pub peaks: Vec<f64>,
    /// Pyramid steps up [-].
    pub steps_up: usize,
    /// Pyramid and `random` duration [s].
    pub duration_s: f64,
    /// tanh slope λ [1/s].
    pub lambda_per_s: f64,
    /// Cosine approach from home to the program's start [s].
    pub approach_s: f64,
    /// Dwell on the start point after the approach and on the end point after the program
    /// [s] (paper 000's homing windows need it: 6 s).
    pub dwell_s: f64,
    /// `random`: lowest and highest component [Hz] (grid step = lowest).
    pub band_hz: Vec<f64>,
    /// `random`: number of axes driven, 1 (axis_a) or 2 (axis_a, axis_b) [-].
    pub random_axes: usize,
    /// `random`: noise seed.
    pub seed: u64,
}

impl Default for ProgramParams {
    fn default() -> Self {
        ProgramParams {
            kind: "hold".into(),
            axis_a: 0,
            axis_b: 1,
            hold: vec![],
            diameter_m: 50e-6,
            speed_m_per_s: 8e-6,
            radii_m: vec![25e-6, 15e-6],
            amplitude: 10e-6,
            frequency_hz: 1.0,
            periods: 3.0,
            peaks: vec![20e-6, 20e-6],
            steps_up: 3,
            duration_s: 7.0,
            lambda_per_s: 20.0,
            approach_s: 1.0,
            dwell_s: 0.0,
            band_hz: vec![0.5, 20.0],
            random_axes: 1,
            seed: 1,
        }
    }
}

/// An elliptical path: a = radii[0] on axis_a, b on axis_b, constant angular rate chosen so
/// the mean tangential speed equals `speed` [m/s]; starts at (a, 0).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Ellipse {
    a: f64,
    b: f64,
    omega: f64,
}

impl Trajectory for Ellipse {
    fn dim(&self) -> usize {
        2
    }
    fn duration_s(&self) -> f64 {
        2.0 * std::f64::consts::PI / self.omega
    }
    fn setpoint(&self, t: f64) -> Vec<f64> {
        let p = self.omega * t.clamp(0.0, self.duration_s());
        vec![self.a * p.cos(), self.b * p.sin()]
    }
}

/// A constant set-point of dimension n.
#[derive(Debug, Clone, PartialEq)]
struct Hold(Vec<f64>);

impl Trajectory for Hold {
    fn dim(&self) -> usize {
        self.0.len()
    }
    fn duration_s(&self) -> f64 {
        0.0
    }
    fn setpoint(&self, _t: f64) -> Vec<f64> {
        self.0.clone()
    }
}

/// A program running on `dof` task axes.
pub struct Program {
    inner: Box<dyn Trajectory + Send>,
    axes: Vec<usize>,
    dof: usize,
    approach_s: f64,
    dwell_s: f64,
}

fn bad(field: &'static str, value: f64, reason: &'static str) -> TrajectoryError {
    TrajectoryError::InvalidParam {
        trajectory: "program",
        field,
        value,
        reason,
    }
}

impl Program {
    /// Build for a stage with `dof` task axes.
    pub fn new(p: &ProgramParams, dof: usize) -> Result<Self, TrajectoryError> {
        let two_d = matches!(p.kind.as_str(), "circle" | "ellipse")
            || (p.kind == "tanh_pyramid" && p.peaks.len() > 1)
            || (p.kind == "random" && p.random_axes == 2);
        if p.axis_a >= dof || (two_d && (p.axis_b >= dof || p.axis_b == p.axis_a)) {
            return Err(bad(
                "axis_a/axis_b",
                p.axis_a.max(p.axis_b) as f64,
                "is not a (distinct) task axis of this stage",
            ));
        }
        if !(p.approach_s.is_finite() && p.approach_s >= 0.0) {
            return Err(bad("approach_s", p.approach_s, "must be ≥ 0"));
        }
        if !(p.dwell_s.is_finite() && p.dwell_s >= 0.0) {
            return Err(bad("dwell_s", p.dwell_s, "must be ≥ 0"));
        }
        let two = vec![p.axis_a, p.axis_b];
        let (inner, axes): (Box<dyn Trajectory + Send>, Vec<usize>) = match p.kind.as_str() {
            "hold" => {
                let mut v = p.hold.clone();
                v.resize(dof, 0.0);
                if v.iter().any(|x| !x.is_finite()) {
                    return Err(bad("hold", f64::NAN, "must be finite"));
                }
                (Box::new(Hold(v)), (0..dof).collect())
            }
            "circle" => {
                let c =
                    CircleTrajectory::new([0.0, 0.0], p.diameter_m / 2.0, p.speed_m_per_s, 0.0)?;
                (Box::new(c), two)
            }
            "sine" => (
                Box::new(SineScan::new(p.amplitude, p.frequency_hz, p.periods)?),
                vec![p.axis_a],
            ),
            "tanh_pyramid" => {
                let peaks: Vec<f64> = p.peaks.iter().copied().take(2).collect();
                let axes = two[..peaks.len()].to_vec();
                (
                    Box::new(TanhSteps::pyramid(
                        &peaks,
                        p.steps_up,
                        p.duration_s,
                        p.lambda_per_s,
                    )?),
                    axes,
                )
            }
            "ellipse" => {
                if p.radii_m.len() != 2 || p.radii_m.iter().any(|r| !(r.is_finite() && *r > 0.0)) {
                    return Err(bad("radii_m", f64::NAN, "needs two positive semi-axes"));
                }
                if !(p.speed_m_per_s.is_finite() && p.speed_m_per_s > 0.0) {
                    return Err(bad("speed_m_per_s", p.speed_m_per_s, "must be positive"));
                }
                let (a, b) = (p.radii_m[0], p.radii_m[1]);
                // Ramanujan's perimeter approximation for the mean speed.
                let h = ((a - b) / (a + b)).powi(2);
                let perimeter = std::f64::consts::PI
                    * (a + b)
                    * (1.0 + 3.0 * h / (10.0 + (4.0 - 3.0 * h).sqrt()));
                let omega = 2.0 * std::f64::consts::PI * p.speed_m_per_s / perimeter;
                (Box::new(Ellipse { a, b, omega }), two)
            }
            "random" => {
                if !(1..=2).contains(&p.random_axes) {
                    return Err(bad("random_axes", p.random_axes as f64, "must be 1 or 2"));
                }
                if p.band_hz.len() != 2 {
                    return Err(bad("band_hz", f64::NAN, "needs [lowest, highest] in Hz"));
                }
                let r = RandomMultisine::new(&MultisineSpec {
                    seed: p.seed,
                    f_min_hz: p.band_hz[0],
                    f_max_hz: p.band_hz[1],
                    f_step_hz: p.band_hz[0],
                    rolloff_hz: p.band_hz[1],
                    rms: vec![p.amplitude; p.random_axes],
                    duration_s: p.duration_s,
                })?;
                (Box::new(r), two[..p.random_axes].to_vec())
            }
            _ => {
                return Err(bad(
                    "kind",
                    f64::NAN,
                    "must be hold, circle, sine, tanh_pyramid, ellipse or random",
                ));
            }
        };
        Ok(Program {
            inner,
            axes,
            dof,
            approach_s: p.approach_s,
            dwell_s: p.dwell_s,
        })
    }

    /// Total duration: approach, dwell, the program, dwell [s].
    pub fn duration_s(&self) -> f64 {
        self.approach_s + 2.0 * self.dwell_s + self.inner.duration_s()
    }

    /// Set-point on all task axes at `t` [s] since start (relative to home).
    pub fn setpoint(&self, t: f64) -> Vec<f64> {
        let mut out = vec![0.0; self.dof];
        let (scale, tt) = if t < self.approach_s {
            (
                0.5 - 0.5 * (std::f64::consts::PI * t / self.approach_s).cos(),
                0.0,
            )
        } else {
            (1.0, (t - self.approach_s - self.dwell_s).max(0.0))
        };
        for (v, &ax) in self.inner.setpoint(tt).iter().zip(&self.axes) {
            out[ax] = scale * v;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_program_approaches_then_runs_the_paper_circle() {
        let p = ProgramParams {
            kind: "circle".into(),
            speed_m_per_s: 8e-6,
            ..Default::default()
        };
        let g = Program::new(&p, 3).unwrap();
        assert_eq!(g.setpoint(0.0), vec![0.0, 0.0, 0.0]);
        let s = g.setpoint(1.0);
        assert!((s[0] - 25e-6).abs() < 1e-15 && s[1].abs() < 1e-15 && s[2] == 0.0);
        assert!((g.duration_s() - (1.0 + 2.0 * std::f64::consts::PI * 25e-6 / 8e-6)).abs() < 1e-9);
        let q = g.setpoint(1.0 + 0.25 * (g.duration_s() - 1.0));
        assert!(q[0].abs() < 1e-12 && (q[1] - 25e-6).abs() < 1e-12, "{q:?}");
        // With the paper's dwells: the start point is held 6 s, the end point 6 s more.
        let d = Program::new(&ProgramParams { dwell_s: 6.0, ..p }, 3).unwrap();
        assert!((d.duration_s() - g.duration_s() - 12.0).abs() < 1e-12);
        assert_eq!(d.setpoint(1.0), d.setpoint(6.9));
        assert_eq!(d.setpoint(d.duration_s() - 6.0), d.setpoint(d.duration_s()));
        assert!((d.setpoint(7.0 + 0.25 * (g.duration_s() - 1.0))[1] - 25e-6).abs() < 1e-12);
    }

    #[test]
    fn bad_programs_are_refused_naming_the_field() {
        let e = Program::new(
            &ProgramParams {
                kind: "spiral".into(),
                ..Default::default()
            },
            3,
        )
        .err()
        .unwrap()
        .to_string();
        assert!(e.contains("kind"), "{e}");
        let e = Program::new(
            &ProgramParams {
                axis_a: 5,
                ..Default::default()
            },
            3,
        )
        .err()
        .unwrap()
        .to_string();
        assert!(e.contains("axis"), "{e}");
        let e = Program::new(
            &ProgramParams {
                kind: "sine".into(),
                frequency_hz: 0.0,
                ..Default::default()
            },
            1,
        )
        .err()
        .unwrap()
        .to_string();
        assert!(e.contains("frequency"), "{e}");
    }

    #[test]
    fn random_program_has_its_rms_on_its_axes_only() {
        let p = ProgramParams {
            kind: "random".into(),
            amplitude: 2e-6,
            band_hz: vec![0.5, 10.0],
            duration_s: 8.0,
            axis_a: 1,
            approach_s: 0.5,
            ..Default::default()
        };
        let g = Program::new(&p, 3).unwrap();
        assert_eq!(g.setpoint(0.0), vec![0.0; 3]);
        // One whole period (1 / 0.5 Hz = 2 s) after the approach.
        let n = 20_000;
        let v: Vec<Vec<f64>> = (0..n)
            .map(|k| g.setpoint(0.5 + 2.0 * k as f64 / n as f64))
            .collect();
        let rms = (v.iter().map(|s| s[1] * s[1]).sum::<f64>() / n as f64).sqrt();
        assert!((rms / 2e-6 - 1.0).abs() < 1e-6, "rms {rms}");
        assert!(v.iter().all(|s| s[0] == 0.0 && s[2] == 0.0));
        let e = Program::new(
            &ProgramParams {
                random_axes: 3,
                ..p
            },
            3,
        )
        .err()
        .unwrap()
        .to_string();
        assert!(e.contains("random_axes"), "{e}");
    }

    #[test]
    fn ellipse_mean_speed_and_pyramid_peak() {
        let p = ProgramParams {
            kind: "ellipse".into(),
            approach_s: 0.0,
            ..Default::default()
        };
        let g = Program::new(&p, 2).unwrap();
        let n = 100_000;
        let dt = g.duration_s() / n as f64;
        let mut len = 0.0;
        for k in 0..n {
            let (a, b) = (g.setpoint(k as f64 * dt), g.setpoint((k + 1) as f64 * dt));
            len += (b[0] - a[0]).hypot(b[1] - a[1]);
        }
        assert!(
            (len / g.duration_s() / 8e-6 - 1.0).abs() < 1e-3,
            "mean speed {}",
            len / g.duration_s()
        );
        let p = ProgramParams {
            kind: "tanh_pyramid".into(),
            approach_s: 0.0,
            ..Default::default()
        };
        let g = Program::new(&p, 3).unwrap();
        let mid = g.setpoint(3.5);
        assert!(
            (mid[0] - 20e-6).abs() < 1e-9 && (mid[1] - 20e-6).abs() < 1e-9 && mid[2] == 0.0,
            "{mid:?}"
        );
    }
}
