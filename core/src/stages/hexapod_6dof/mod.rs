//! Paper 002 (Portman, Sandler & Zahavi 2001): the rigid 6-DOF parallel platform with welded
//! (elastic) leg joints and hydraulic microactuator legs, and its use as a fine-feed secondary
//! table beside a CNC coarse axis (docs/papers.md §3).
//!
//! The pieces, one concept per file:
//! - [`geometry`]: Table 1 (leg ends, y_M2 corrected) and Table 2 (probes), or the same read
//!   from the URDF.
//! - [`plucker`]: Plücker rows and the Jacobian R_d (Eqs. 2–9).
//! - [`probes`]: probe matrix R_m (Eqs. 10–12, row-4 correction), R_tr = R_m·R_d⁻¹, Eq. 31.
//! - [`influence`]: the influence matrix K (Eq. 17) and R_d,real = K⁻¹·R_d (Eq. 18).
//! - [`mechanics`]: platform on six welded pipe legs: stiffness, actuation, natural
//!   frequencies, and the influence matrix this physical model implies.
//! - [`valve`]: the valve chain W0..W4 (Eqs. 23–27), the T1/T2 fits to the paper's step, the
//!   leg loop design (crossover, margin, w_max), s_min, and the valve's simulation.
//! - [`lsq`]: small Levenberg–Marquardt fits.
//! - [`model`]: URDF → geometry, legs (pipe, welds, Eq. 1 cylinder), platform inertia.
//! - [`params`]: the params file, one section per node.
//! - [`plant`]: the simulated platform (`stage_sim`) with its hidden truth.
//! - [`leg_control`]: the six leg loops (open, PI, inverse-model feedforward).
//! - [`setup`]: URDF + params → the blocks of a run.
//! - [`identification`]: single-leg experiments → R_tr,real (Eqs. 19–22), leg calibration.
//! - [`prediction`]: the Fig. 16 prediction test by Eq. 31.
//! - [`rtr_real`]: the paper's matrix (30) against nominal, and the extensions that explain it.
//! - [`cnc`]: the `cnc_coarse_axis` simulator and its error model.
//! - [`fine_feed`]: the platform as secondary table: correction, travel diagnostics.
//! - [`accuracy`]: static open- vs closed-loop positioning accuracy.
//! - [`reproduce`]: everything above → `Vec<Row>` (paper | ours), polar charts.
//!
//! Modelling decisions, sources and every paper value against ours: docs/hexapod_6dof.md.
//! Nothing here assumes a planar stage: poses are 6-vectors (dx, dy, dz, α, β, γ).

pub mod accuracy;
pub mod cnc;
pub mod fine_feed;
pub mod geometry;
pub mod identification;
pub mod influence;
pub mod joints;
pub mod leg_control;
pub mod lsq;
pub mod mechanics;
pub mod model;
pub mod params;
mod params_check;
pub mod plant;
pub mod plucker;
pub mod pose_loop;
pub mod prediction;
pub mod probes;
pub mod reproduce;
pub mod rows;
mod rows_experiments;
mod rows_model;
pub mod rtr_real;
pub mod setup;
pub mod stage;
pub mod valve;

use thiserror::Error;

pub use setup::HexapodSetup;

use crate::actuator::hydraulic_leg::HydraulicLegError;
use crate::linear_dynamics::DynamicsError;
use crate::metrics::MetricsError;
use crate::modal::ModalError;
use crate::params::ParamsError;
use crate::reproduce::Row;
use crate::rules::BadParam;
use crate::sensor::SensorError;
use crate::trajectory::TrajectoryError;
use crate::urdf::UrdfError;

crate::stages::contract::stage_files!("hexapod_6dof");

pub use stage::Hexapod6dof;

/// Errors of the hexapod stage; each names the place (file, element, parameter, leg, probe).
#[derive(Debug, Error, PartialEq)]
pub enum HexapodError {
    /// The URDF could not be read.
    #[error(transparent)]
    Urdf(#[from] UrdfError),
    /// The params file could not be read.
    #[error(transparent)]
    Params(#[from] ParamsError),
    /// The URDF is readable but does not describe the platform this model understands.
    #[error("{source_name}: {element}: {message}")]
    Model {
        /// File.
        source_name: String,
        /// Element (joint, link, leg).
        element: String,
        /// What is wrong.
        message: String,
    },
    /// A parameter out of its valid range.
    #[error(transparent)]
    BadParam(#[from] BadParam),
    /// A leg refused its pressure or parameters.
    #[error(transparent)]
    Leg(#[from] HydraulicLegError),
    /// A probe or LVDT refused a reading.
    #[error(transparent)]
    Sensor(#[from] SensorError),
    /// A programmed path could not be built.
    #[error(transparent)]
    Trajectory(#[from] TrajectoryError),
    /// A metric could not be computed.
    #[error(transparent)]
    Metrics(#[from] MetricsError),
    /// The linear dynamics could not be built.
    #[error("hexapod_6dof dynamics: {0}")]
    Dynamics(#[from] DynamicsError),
    /// The modal analysis failed.
    #[error("hexapod_6dof modal analysis: {0}")]
    Modal(#[from] ModalError),
    /// A matrix that must be inverted is singular.
    #[error("hexapod_6dof: {what} is singular")]
    Singular {
        /// Which matrix.
        what: String,
    },
    /// An estimation or design step could not produce a result from its data.
    #[error("hexapod_6dof {what}: {message}")]
    Estimation {
        /// Which step.
        what: String,
        /// Why.
        message: String,
    },
}

/// `flexstage reproduce hexapod_6dof`: the paper's numbers side by side with ours.
pub fn reproduce(
    urdf_text: &str,
    urdf_source: &str,
    params_text: &str,
    params_source: &str,
) -> Result<Vec<Row>, HexapodError> {
    let setup = HexapodSetup::load(urdf_text, urdf_source, params_text, params_source)?;
    let report = reproduce::run(&setup)?;
    Ok(rows::rows(&setup, &report))
}
