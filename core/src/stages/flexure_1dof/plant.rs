//! The test stage's simulator: m·ẍ + c·ẋ + k·x = F, exact ZOH steps.

use nalgebra::DMatrix;

use super::{FlexureError, FlexureSetup};
use crate::linear_dynamics::DiscreteMechanics;

/// The simulated carriage.
#[derive(Debug, Clone)]
pub struct FlexurePlant {
    mech: DiscreteMechanics,
}

impl FlexurePlant {
    /// A carriage at rest.
    pub fn new(s: &FlexureSetup) -> Result<Self, FlexureError> {
        let (m, k) = (s.mass_kg, s.stiffness_n_per_m);
        let c = 2.0 * s.sim.damping_ratio * (k * m).sqrt();
        let one = |v: f64| DMatrix::from_element(1, 1, v);
        let mech = DiscreteMechanics::new(&one(m), &one(c), &one(k), &one(1.0), s.sim.sample_time)?;
        Ok(FlexurePlant { mech })
    }

    /// Fixed step [s].
    pub fn dt(&self) -> f64 {
        self.mech.dt
    }

    /// One fixed step with the force `force_n` [N] held.
    pub fn step_force(&mut self, force_n: f64) {
        self.mech.step(&nalgebra::DVector::from_element(1, force_n));
    }

    /// Position [m] and velocity [m/s].
    pub fn state(&self) -> (f64, f64) {
        (self.mech.q()[0], self.mech.qdot()[0])
    }
}
