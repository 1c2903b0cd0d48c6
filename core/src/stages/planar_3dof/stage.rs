//! The planar stage under the stage contract ([`crate::stages::contract`]).

use super::plant::PlanarPlant;
use super::setup::PlanarSetup;
use super::{PlanarError, CHAINS, STAGE_ID};
pub use super::{PARAMS, URDF};
use crate::stages::contract::{
    check, whole_steps, Plant, PlantError, Sample, Stage, StageDescriptor, StageError,
};

/// The planar stage (paper 000).
#[derive(Debug, Clone, Copy)]
pub struct Planar3dof;

/// The descriptor of [`Planar3dof`].
pub const DESCRIPTOR: StageDescriptor = StageDescriptor {
    id: STAGE_ID,
    title: "Planar 3-DOF nanopositioner with lever-amplified piezo actuators (paper 000)",
    urdf: URDF,
    params: PARAMS,
    check: check::<Planar3dof>,
    tables: |circles| {
        let s = Planar3dof::embedded().map_err(|e| StageError::new(STAGE_ID, e))?;
        super::reproduce::reproduce(&s, circles).map_err(|e| StageError::new(STAGE_ID, e))
    },
};

impl Stage for Planar3dof {
    type Setup = PlanarSetup;
    type Plant = PlanarPlant;
    type Error = PlanarError;
    const DESCRIPTOR: StageDescriptor = DESCRIPTOR;

    fn load(u: &str, un: &str, p: &str, pn: &str) -> Result<PlanarSetup, PlanarError> {
        PlanarSetup::load(u, un, p, pn)
    }

    fn plant(setup: &PlanarSetup, seed: u64) -> Result<PlanarPlant, PlanarError> {
        setup.plant(seed)
    }
}

impl Plant for PlanarPlant {
    /// PPCA servo set-points δ_SGS of the three chains [m].
    type Input = [f64; CHAINS];
    /// The three capacitive probes' readings, gap changes from their zero [m].
    type Measured = [f64; 3];
    /// The plate's true pose (x [m], y [m], θ [rad]), elastic motion plus thermal drift.
    type Truth = [f64; 3];
    type Error = PlanarError;

    fn fixed_step(&self) -> f64 {
        self.dt()
    }

    fn step(
        &mut self,
        dt: f64,
        cmd: &[f64; CHAINS],
    ) -> Result<Sample<[f64; 3], [f64; 3]>, PlantError<PlanarError>> {
        let n = whole_steps(STAGE_ID, dt, self.dt())?;
        for _ in 0..n {
            PlanarPlant::step(self, *cmd);
        }
        Ok(Sample {
            measured: self.sample_probes(dt)?,
            truth: self.pose(),
        })
    }
}
