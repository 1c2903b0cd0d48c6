//! # flexstage-core
//!
//! The pure core of flexstage: flexure mechanics, kinematics, actuator and sensor models,
//! control, trajectories, metrics and identification. No ROS, no threads, no clocks and no
//! file access inside the maths: time enters as an argument, state is explicit, results are
//! data. File *parsing* (URDF, params YAML) lives in [`urdf`] and [`params`], which take text
//! and a source name so that errors can name the place.
//!
//! Units: SI everywhere (m, rad, s, N, V, A, Pa, kg). Every physical quantity's doc comment
//! names its unit. Names and equation numbers follow the seed papers (docs/papers.md).

pub mod actuator;
pub mod control;
pub mod creep;
pub mod data_recorder;
pub mod discovery;
pub mod fe;
pub mod fft;
pub mod flexure;
pub mod hysteresis;
pub mod limits;
pub mod linear_dynamics;
pub mod material;
pub mod metrics;
pub mod modal;
pub mod numeric;
pub mod params;
pub mod reproduce;
pub mod reproduction;
pub mod rules;
pub mod sensor;
pub mod stages;
pub mod timeseries;
pub mod trajectory;
pub mod urdf;
#[cfg(test)]
pub(crate) mod urdf_fk;
pub mod wave;
