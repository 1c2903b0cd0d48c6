//! Model-discrepancy identification ("what does the simulation get wrong?", docs/discovery.md):
//! replay the recorded commands through the nominal model, diagnose the residual, fit the
//! effect library's candidate extensions on a training part, score them on a held-out part,
//! accept the best significant one and repeat; report the named causes and the gain.

use thiserror::Error;

pub mod candidate;
pub mod closed_loop;
pub mod csv;
pub mod data;
pub mod diagnostics;
pub mod effect;
pub mod eval;
pub mod evidence;
pub mod filters;
pub mod fit;
mod fit_context;
pub mod generator;
pub mod library;
pub mod markdown;
pub mod model;
pub mod model_file;
pub mod node_bag;
pub mod noise;
pub mod nominal;
pub mod paper_cases;
mod parallel;
pub mod report;
pub mod resample;
mod round;
pub mod select;
pub mod signals;
pub mod simulate;
pub mod staircase;
pub mod summary;
mod support;
pub mod truth;

/// A discovery input that cannot be used, naming the place.
#[derive(Debug, Error, PartialEq)]
pub enum DiscoveryError {
    /// Bad model (shape, names, unknown id).
    #[error("model {model}: {what}")]
    Model {
        /// Model id.
        model: String,
        /// What is wrong.
        what: String,
    },
    /// Bad discovery params file.
    #[error("{source_name}: {message}")]
    Params {
        /// File name.
        source_name: String,
        /// Where and what.
        message: String,
    },
    /// Bad CSV.
    #[error("{source_name}: {message}")]
    Csv {
        /// File name.
        source_name: String,
        /// Line/column and what.
        message: String,
    },
    /// Data that do not fit the model (missing channel, unit, timing).
    #[error("data: {0}")]
    Data(String),
}
