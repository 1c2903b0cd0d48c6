//! Stage models, one module per seed paper, each under the stage contract ([`contract`]).
//!
//! [`STAGES`] is the one list of stages: the CLI, the launcher, the nodes and discovery
//! enumerate it (or name a stage by its descriptor's id) rather than writing stage ids out.
//! docs/adding_a_stage.md says how to add one.
pub mod contract;
pub mod dfm_1dof;
pub mod hexapod_6dof;
pub mod planar_3dof;
pub mod tripod_3axis;

#[cfg(any(test, feature = "test-stage"))]
pub mod flexure_1dof;

pub use contract::{Plant, Sample, Stage, StageDescriptor, StageError};

/// Every stage, in the order the papers are numbered (000 planar … 003 tripod).
#[cfg(not(any(test, feature = "test-stage")))]
pub const STAGES: &[StageDescriptor] = &[
    planar_3dof::stage::DESCRIPTOR,
    dfm_1dof::stage::DESCRIPTOR,
    hexapod_6dof::stage::DESCRIPTOR,
    tripod_3axis::stage::DESCRIPTOR,
];

/// Every stage, in the order the papers are numbered, and the test stage of the contract.
#[cfg(any(test, feature = "test-stage"))]
pub const STAGES: &[StageDescriptor] = &[
    planar_3dof::stage::DESCRIPTOR,
    dfm_1dof::stage::DESCRIPTOR,
    hexapod_6dof::stage::DESCRIPTOR,
    tripod_3axis::stage::DESCRIPTOR,
    flexure_1dof::stage::DESCRIPTOR,
];

/// The stage with id `id`.
pub fn by_id(id: &str) -> Option<&'static StageDescriptor> {
    STAGES.iter().find(|d| d.id == id)
}

/// The stage ids, in [`STAGES`] order.
pub fn ids() -> Vec<&'static str> {
    STAGES.iter().map(|d| d.id).collect()
}
