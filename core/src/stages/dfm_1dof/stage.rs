//! The DFM stage under the stage contract ([`crate::stages::contract`]).

use super::plant::DfmPlant;
use super::vcm::DriveOutput;
use super::{DfmError, DfmSetup, STAGE_ID};
pub use super::{PARAMS, URDF};
use crate::stages::contract::{
    check, whole_steps, Plant, PlantError, Sample, Stage, StageDescriptor, StageError,
};

/// The DFM stage (paper 001).
#[derive(Debug, Clone, Copy)]
pub struct Dfm1dof;

/// The descriptor of [`Dfm1dof`].
pub const DESCRIPTOR: StageDescriptor = StageDescriptor {
    id: STAGE_ID,
    title: "DFM 1-DOF flexure stage with a voice-coil motor (paper 001)",
    urdf: URDF,
    params: PARAMS,
    check: check::<Dfm1dof>,
    tables: |_circles| {
        super::reproduce(URDF.text, URDF.path, PARAMS.text, PARAMS.path)
            .map_err(|e| StageError::new(STAGE_ID, e))
    },
};

impl Stage for Dfm1dof {
    type Setup = DfmSetup;
    type Plant = DfmPlant;
    type Error = DfmError;
    const DESCRIPTOR: StageDescriptor = DESCRIPTOR;

    fn load(u: &str, un: &str, p: &str, pn: &str) -> Result<DfmSetup, DfmError> {
        DfmSetup::load(u, un, p, pn)
    }

    fn plant(setup: &DfmSetup, seed: u64) -> Result<DfmPlant, DfmError> {
        setup.plant(seed)
    }
}

/// The DFM simulator's true state after a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DfmState {
    /// Motion-head position x_p [m].
    pub position_m: f64,
    /// Motion-head velocity [m/s].
    pub velocity_m_s: f64,
    /// Secondary-stage position x_s [m].
    pub secondary_position_m: f64,
    /// What the drive chain applied in the last sample.
    pub drive: DriveOutput,
}

impl Plant for DfmPlant {
    /// The GUI command [V], entering the loop-delay line.
    type Input = f64;
    /// The encoder reading of the motion head [m].
    type Measured = f64;
    type Truth = DfmState;
    type Error = DfmError;

    fn fixed_step(&self) -> f64 {
        self.sample_time()
    }

    fn step(
        &mut self,
        dt: f64,
        volts: &f64,
    ) -> Result<Sample<f64, DfmState>, PlantError<DfmError>> {
        let n = whole_steps(STAGE_ID, dt, self.sample_time())?;
        for _ in 0..n {
            DfmPlant::step(self, *volts);
        }
        Ok(Sample {
            measured: self.measure(),
            truth: DfmState {
                position_m: self.position(),
                velocity_m_s: self.velocity(),
                secondary_position_m: self.secondary_position(),
                drive: self.last_drive(),
            },
        })
    }
}
