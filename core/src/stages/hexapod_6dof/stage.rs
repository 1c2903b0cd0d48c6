//! The hexapod stage under the stage contract ([`crate::stages::contract`]).

use nalgebra::Vector6;

use super::geometry::LEGS;
use super::plant::HexapodPlant;
use super::{HexapodError, HexapodSetup, STAGE_ID};
pub use super::{PARAMS, URDF};
use crate::stages::contract::{
    check, whole_steps, Plant, PlantError, Sample, Stage, StageDescriptor, StageError,
};

/// The hexapod stage (paper 002).
#[derive(Debug, Clone, Copy)]
pub struct Hexapod6dof;

/// The descriptor of [`Hexapod6dof`].
pub const DESCRIPTOR: StageDescriptor = StageDescriptor {
    id: STAGE_ID,
    title: "Hexapod 6-DOF platform with hydraulic microactuator legs (paper 002)",
    urdf: URDF,
    params: PARAMS,
    check: check::<Hexapod6dof>,
    tables: |_circles| {
        super::reproduce(URDF.text, URDF.path, PARAMS.text, PARAMS.path)
            .map_err(|e| StageError::new(STAGE_ID, e))
    },
};

impl Stage for Hexapod6dof {
    type Setup = HexapodSetup;
    type Plant = HexapodPlant;
    type Error = HexapodError;
    const DESCRIPTOR: StageDescriptor = DESCRIPTOR;

    fn load(u: &str, un: &str, p: &str, pn: &str) -> Result<HexapodSetup, HexapodError> {
        HexapodSetup::load(u, un, p, pn)
    }

    fn plant(setup: &HexapodSetup, seed: u64) -> Result<HexapodPlant, HexapodError> {
        setup.plant(seed)
    }
}

/// The hexapod's sensors after a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HexapodMeasured {
    /// LVDT readings of the leg elongations [m].
    pub lvdt_m: Vector6<f64>,
    /// Probe readings d_m [m].
    pub probes_m: Vector6<f64>,
    /// Pressure gauge readings [Pa].
    pub gauge_pa: [f64; LEGS],
}

/// The hexapod's true state after a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HexapodState {
    /// Time at the end of the step [s].
    pub t_s: f64,
    /// Platform displacement Δ (dx, dy, dz [m], α, β, γ [rad]).
    pub pose: Vector6<f64>,
    /// Free elongation of each leg δ [m].
    pub elongation_m: Vector6<f64>,
    /// Pressure in each leg [Pa].
    pub pressure_pa: [f64; LEGS],
}

impl Plant for HexapodPlant {
    /// Valve currents of the six legs [A].
    type Input = [f64; LEGS];
    type Measured = HexapodMeasured;
    type Truth = HexapodState;
    type Error = HexapodError;

    fn fixed_step(&self) -> f64 {
        self.dt_s()
    }

    fn step(
        &mut self,
        dt: f64,
        currents: &[f64; LEGS],
    ) -> Result<Sample<HexapodMeasured, HexapodState>, PlantError<HexapodError>> {
        let n = whole_steps(STAGE_ID, dt, self.dt_s())?;
        let mut s = HexapodPlant::step(self, currents)?;
        for _ in 1..n {
            s = HexapodPlant::step(self, currents)?;
        }
        Ok(Sample {
            measured: HexapodMeasured {
                lvdt_m: s.lvdt_m,
                probes_m: s.probes_m,
                gauge_pa: s.gauge_pa,
            },
            truth: HexapodState {
                t_s: s.t_s,
                pose: s.pose,
                elongation_m: s.elongation_m,
                pressure_pa: s.pressure_pa,
            },
        })
    }
}
