//! The tripod stage under the stage contract ([`crate::stages::contract`]).

use nalgebra::Vector3;

use super::plant::{Measurements, StepReport, TripodPlant, Truth};
use super::{TripodError, TripodSetup, STAGE_ID};
pub use super::{PARAMS, URDF};
use crate::stages::contract::{
    check, whole_steps, Plant, PlantError, Sample, Stage, StageDescriptor, StageError,
};

/// The tripod stage (paper 003).
#[derive(Debug, Clone, Copy)]
pub struct Tripod3axis;

/// The descriptor of [`Tripod3axis`].
pub const DESCRIPTOR: StageDescriptor = StageDescriptor {
    id: STAGE_ID,
    title: "Tripod 3-axis piezo stage with amplified actuators (paper 003)",
    urdf: URDF,
    params: PARAMS,
    check: check::<Tripod3axis>,
    tables: |_circles| {
        super::reproduce(URDF.text, URDF.path, PARAMS.text, PARAMS.path)
            .map_err(|e| StageError::new(STAGE_ID, e))
    },
};

impl Stage for Tripod3axis {
    type Setup = TripodSetup;
    type Plant = TripodPlant;
    type Error = TripodError;
    const DESCRIPTOR: StageDescriptor = DESCRIPTOR;

    fn load(u: &str, un: &str, p: &str, pn: &str) -> Result<TripodSetup, TripodError> {
        TripodSetup::load(u, un, p, pn)
    }

    fn plant(setup: &TripodSetup, seed: u64) -> Result<TripodPlant, TripodError> {
        setup.plant(seed)
    }
}

/// What the tripod is given over a step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TripodInput {
    /// APA voltage demands (a, b, c) [V] (clamped by the amplifier).
    pub volts: Vector3<f64>,
    /// External generalised force on the platform (F_z [N], M_x, M_y [N·m]).
    pub external: Vector3<f64>,
}

/// The tripod's true state after a step and what the last step applied.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TripodState {
    /// The simulator's state.
    pub state: Truth,
    /// The voltages applied in the last control period and whether the clamp acted.
    pub applied: StepReport,
}

impl Plant for TripodPlant {
    type Input = TripodInput;
    type Measured = Measurements;
    type Truth = TripodState;
    type Error = TripodError;

    fn fixed_step(&self) -> f64 {
        self.config().dt_s
    }

    fn step(
        &mut self,
        dt: f64,
        input: &TripodInput,
    ) -> Result<Sample<Measurements, TripodState>, PlantError<TripodError>> {
        let n = whole_steps(STAGE_ID, dt, self.config().dt_s)?;
        let mut applied = StepReport {
            v_applied: Vector3::zeros(),
            saturated: false,
        };
        for _ in 0..n {
            let r = TripodPlant::step(self, &input.volts, &input.external);
            applied = StepReport {
                v_applied: r.v_applied,
                saturated: applied.saturated || r.saturated,
            };
        }
        Ok(Sample {
            measured: self.measure()?,
            truth: TripodState {
                state: self.truth(),
                applied,
            },
        })
    }
}
