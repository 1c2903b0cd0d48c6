//! Performance metrics computed from recorded runs, as the papers define them (docs/papers.md
//! §1(e) for paper 000's circle test). Pure functions of sampled data.

pub mod circle;
pub mod roundness;
pub mod step;

pub use circle::{circle_metrics, first_dlm_variation, peak_to_peak, CircleMetrics};

use thiserror::Error;

/// Errors computing metrics from recorded data.
#[derive(Debug, Error, PartialEq)]
pub enum MetricsError {
    /// No samples at all.
    #[error("{metric}: no samples")]
    Empty {
        /// Metric being computed.
        metric: &'static str,
    },
    /// A NaN or infinite value in the data or the arguments.
    #[error("{metric}: {what} is not finite (value {value})")]
    NotFinite {
        /// Metric being computed.
        metric: &'static str,
        /// Which value, e.g. "positions[17].y".
        what: String,
        /// The value.
        value: f64,
    },
    /// The averaging window does not fit the run.
    #[error("{metric}: averaging window of {window} samples must be ≥ 1 and ≤ half the run ({samples} samples)")]
    BadWindow {
        /// Metric being computed.
        metric: &'static str,
        /// Window length given.
        window: usize,
        /// Number of samples in the run.
        samples: usize,
    },
}
