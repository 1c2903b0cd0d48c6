//! Wave generator, as digital piezo controllers offer it: wave tables built from segments
//! (sine, linear ramp, paper 001's tanh steps, paper 002's ellipse, paper 001's band-limited
//! random), played with an amplitude, offset, table rate and number of cycles, with trigger
//! events at chosen points; and a check that a table is C³ where a flatness controller needs
//! it. Pure: time enters as the servo tick index.

pub mod generator;
pub mod params;
pub mod segment;
pub mod table;

pub use generator::{TriggerEvent, TriggerKind, WaveGenerator, WaveSample};
pub use segment::Segment;
pub use table::WaveTable;

use thiserror::Error;

use crate::trajectory::TrajectoryError;

/// Errors building a wave.
#[derive(Debug, Error, PartialEq)]
pub enum WaveError {
    /// A segment's parameters.
    #[error("wave segment: {0}")]
    Segment(String),
    /// A shape from the trajectory module refused its parameters.
    #[error("wave segment: {0}")]
    Shape(#[from] TrajectoryError),
    /// The generator's parameters.
    #[error("wave generator: {0}")]
    Generator(String),
    /// The table is not smooth enough.
    #[error("wave table: {0}")]
    Continuity(String),
}
