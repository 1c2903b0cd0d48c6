//! One segment of a wave table, built on the trajectory module's shapes: a sine
//! ([`SineScan`]), a linear ramp, paper 001's tanh step ([`TanhStep`], Eq. 43), paper 002's
//! ellipse ([`ProgrammedPath`] with one ellipse arc at constant feed) and paper 001's
//! band-limited random ([`RandomMultisine`]). Every segment is an increment: it starts at 0
//! and adds to where the previous segment ended, so a table is always continuous in value.

use crate::trajectory::ellipse::{PathSegment, ProgrammedPath};
use crate::trajectory::multisine::{MultisineSpec, RandomMultisine};
use crate::trajectory::sine_scan::SineScan;
use crate::trajectory::tanh_steps::TanhStep;

use super::WaveError;

/// A segment's shape.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A·sin(2πft) on one component.
    Sine(SineScan),
    /// Linear from 0 to `rise` over the segment [component unit].
    Ramp {
        /// Total change [component unit].
        rise: f64,
    },
    /// One tanh step of height `2·a_gain` centred in the segment.
    Tanh(TanhStep),
    /// One full ellipse on two components, from its start point, at constant feed.
    Ellipse(ProgrammedPath),
    /// A random-phase multisine periodic over the segment on one component.
    Random(RandomMultisine),
}

/// A segment: shape, duration and the wave component(s) it drives.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// Shape.
    pub shape: Shape,
    /// Duration [s of table time].
    pub duration_s: f64,
    /// Component driven (for the ellipse, the first of two) [-].
    pub component: usize,
}

/// Value and derivatives of a segment at a local time, per component it drives:
/// [x, ẋ, ẍ, x⃛]; `order` is the highest derivative the shape gives analytically (the
/// others are NaN).
#[derive(Debug, Clone, PartialEq)]
pub struct Local {
    /// Derivatives of each driven component, in order from `Segment::component`.
    pub d: Vec<[f64; 4]>,
    /// Highest analytic derivative [-].
    pub order: usize,
}

impl Segment {
    /// Sine of amplitude `a` and frequency `f_hz` for `duration_s` on `component`.
    pub fn sine(a: f64, f_hz: f64, duration_s: f64, component: usize) -> Result<Self, WaveError> {
        let s = SineScan::new(a, f_hz, (duration_s * f_hz).max(f64::MIN_POSITIVE))?;
        Self::checked(Shape::Sine(s), duration_s, component)
    }

    /// Ramp by `rise` over `duration_s`.
    pub fn ramp(rise: f64, duration_s: f64, component: usize) -> Result<Self, WaveError> {
        if !rise.is_finite() {
            return Err(WaveError::Segment(format!(
                "ramp rise {rise} must be finite"
            )));
        }
        Self::checked(Shape::Ramp { rise }, duration_s, component)
    }

    /// tanh step of height `height` and slope `lambda_per_s` [1/s], centred in the segment.
    pub fn tanh_step(
        height: f64,
        lambda_per_s: f64,
        duration_s: f64,
        component: usize,
    ) -> Result<Self, WaveError> {
        if !(height.is_finite() && lambda_per_s.is_finite() && lambda_per_s > 0.0) {
            return Err(WaveError::Segment(format!(
                "tanh step: height {height} must be finite and λ {lambda_per_s} 1/s positive"
            )));
        }
        let step = TanhStep {
            t0_s: duration_s / 2.0,
            a_gain: height / 2.0,
            lambda_per_s,
        };
        Self::checked(Shape::Tanh(step), duration_s, component)
    }

    /// Full ellipse of semi-axes `a`, `b` [m] (a along `component`) in `duration_s`.
    pub fn ellipse(a: f64, b: f64, duration_s: f64, component: usize) -> Result<Self, WaveError> {
        let arc = PathSegment::Ellipse {
            centre: [0.0; 3],
            semi_major_m: a,
            semi_minor_m: b,
            rotation_rad: 0.0,
            start_param_rad: 0.0,
            sweep_rad: std::f64::consts::TAU,
        };
        let unit = ProgrammedPath::new(vec![arc], 1.0)?;
        if !(duration_s.is_finite() && duration_s > 0.0) {
            return Err(WaveError::Segment(format!(
                "ellipse duration {duration_s} s must be positive"
            )));
        }
        let path = ProgrammedPath::new(vec![arc], unit.length_m() / duration_s)?;
        Self::checked(Shape::Ellipse(path), duration_s, component)
    }

    /// Random multisine of RMS `rms` with components from 1/`duration_s` to `f_max_hz`.
    pub fn random(
        rms: f64,
        f_max_hz: f64,
        duration_s: f64,
        seed: u64,
        component: usize,
    ) -> Result<Self, WaveError> {
        let m = RandomMultisine::new(&MultisineSpec {
            seed,
            f_min_hz: 1.0 / duration_s,
            f_max_hz,
            f_step_hz: 1.0 / duration_s,
            rolloff_hz: f_max_hz,
            rms: vec![rms],
            duration_s,
        })?;
        Self::checked(Shape::Random(m), duration_s, component)
    }

    fn checked(shape: Shape, duration_s: f64, component: usize) -> Result<Self, WaveError> {
        if !(duration_s.is_finite() && duration_s > 0.0) {
            return Err(WaveError::Segment(format!(
                "duration {duration_s} s must be positive"
            )));
        }
        Ok(Segment {
            shape,
            duration_s,
            component,
        })
    }

    /// Number of components driven (2 for the ellipse, else 1).
    pub fn width(&self) -> usize {
        match self.shape {
            Shape::Ellipse(_) => 2,
            _ => 1,
        }
    }

    /// Value and derivatives at local time `t` ∈ [0, duration] [s], minus the value at 0.
    pub fn local(&self, t: f64) -> Local {
        let t = t.clamp(0.0, self.duration_s);
        let nan = f64::NAN;
        match &self.shape {
            Shape::Sine(s) => {
                let w = std::f64::consts::TAU * s.frequency_hz;
                let (sn, cs) = (w * t).sin_cos();
                let a = s.amplitude;
                Local {
                    d: vec![[a * sn, a * w * cs, -a * w * w * sn, -a * w * w * w * cs]],
                    order: 3,
                }
            }
            Shape::Ramp { rise } => {
                let v = rise / self.duration_s;
                Local {
                    d: vec![[v * t, v, 0.0, 0.0]],
                    order: 3,
                }
            }
            Shape::Tanh(step) => {
                let (mut d, d0) = (step.derivatives(t), step.derivatives(0.0));
                d[0] -= d0[0];
                Local {
                    d: vec![d],
                    order: 3,
                }
            }
            Shape::Random(m) => {
                let (mut d, d0) = (m.derivatives(0, t), m.derivatives(0, 0.0));
                d[0] -= d0[0];
                Local {
                    d: vec![d],
                    order: 3,
                }
            }
            Shape::Ellipse(path) => {
                // Arc-length timing from a table: position and velocity only.
                // The path's velocity drops to 0 at its end; a segment's end is the limit
                // from inside, and a full ellipse ends moving as it started.
                let tv = if t >= self.duration_s { 0.0 } else { t };
                let (p, p0, v) = (path.position(t), path.position(0.0), path.velocity(tv));
                Local {
                    d: (0..2).map(|i| [p[i] - p0[i], v[i], nan, nan]).collect(),
                    order: 1,
                }
            }
        }
    }
}
