//! The planar 3-DOF nanopositioner of paper 000: three two-level lever amplifiers driven by
//! PI P-841.30 PPCAs, a 3RRR parallel mechanism with 21 circular hinges, three capacitive
//! probes, semi-closed-loop (SGS + DLM-compensated kinematics) and closed-loop PID control.
//!
//! Only this module knows that the stage has x, y, θz; the blocks it uses are generic.

pub mod calibration;
pub mod circle_ilc;
pub mod circle_run;
pub mod compensator;
pub mod controller;
pub mod dlm;
pub mod dynamics;
pub mod fusion;
pub mod kinematics;
pub mod lever_model;
pub mod levers;
pub mod model;
pub mod motion_law;
mod params_check;
pub mod plant;
pub mod recorder_signals;
pub mod reproduce;
pub mod setup;
pub mod stage;
pub mod static_calibration;
pub mod step_run;

pub use model::{PlanarError, PlanarModel, CHAINS};
pub use stage::Planar3dof;

crate::stages::contract::stage_files!("planar_3dof");
