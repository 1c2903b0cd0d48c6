//! The DFM loop's references: trajectories with analytic derivatives, which the feedback loop
//! tracks and the inverse-model feedforward differentiates.

use std::f64::consts::PI;

/// A reference trajectory with analytic derivatives (time in [s], values in [m], [m/s], [m/s²]).
pub trait Reference {
    /// Position r(t) [m].
    fn r(&self, t: f64) -> f64;
    /// Velocity ṙ(t) [m/s].
    fn rd(&self, t: f64) -> f64;
    /// Acceleration r̈(t) [m/s²].
    fn rdd(&self, t: f64) -> f64;
}

/// r(t) = A·sin(2πft): the paper's scans (Figs. 11, 12).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sine {
    /// Amplitude A [m].
    pub amplitude: f64,
    /// Frequency f [Hz].
    pub frequency: f64,
}

impl Reference for Sine {
    fn r(&self, t: f64) -> f64 {
        self.amplitude * (2.0 * PI * self.frequency * t).sin()
    }
    fn rd(&self, t: f64) -> f64 {
        let w = 2.0 * PI * self.frequency;
        self.amplitude * w * (w * t).cos()
    }
    fn rdd(&self, t: f64) -> f64 {
        let w = 2.0 * PI * self.frequency;
        -self.amplitude * w * w * (w * t).sin()
    }
}

/// A constant setpoint from t = 0 (a step).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step(pub f64);

impl Reference for Step {
    fn r(&self, _t: f64) -> f64 {
        self.0
    }
    fn rd(&self, _t: f64) -> f64 {
        0.0
    }
    fn rdd(&self, _t: f64) -> f64 {
        0.0
    }
}
