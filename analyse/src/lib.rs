//! flexstage-analyse: recorded runs (rosbag2/MCAP bags) → typed time series → the papers'
//! metrics and figures. No ROS here: bags are read by flexstage-rosbag, metrics come from
//! flexstage-core, plots are drawn with `plotters` (SVG and PNG, embedded DejaVu Sans font).
//!
//! - [`series`]: bag → [`flexstage_core::timeseries::TimeSeries`] (naming table there);
//! - [`circle`]: paper 000's circle metrics with the live run's windows;
//! - [`revolutions`]: the same, revolution by revolution, for repeated circles (soak runs);
//! - [`steps`]: overshoot, settling to a window, on-target time;
//! - [`scan`]: the DFM's scan error max |r − y| over the steady periodic part;
//! - [`plot`]: a small generic plot module (line chart, polar chart, Bode) and the figures;
//! - [`tables`]: text and Markdown layout of the paper-reproduction rows.

pub mod circle;
pub mod figures;
pub mod plot;
pub mod report;
pub mod revolutions;
pub mod roundness;
pub mod scan;
pub mod series;
pub mod steps;
pub mod tables;
pub mod tripod_fig16;

use flexstage_rosbag::{Bag, ReadError};
use thiserror::Error;

pub use circle::{analyse_circle, CircleAnalysis, CircleOptions};
pub use scan::{analyse_scans, ScanMetrics, ScanOptions};
pub use series::{bag_to_series, BagSeries};
pub use steps::{analyse_steps, StepMetrics, StepOptions};

/// Errors of the analysis, naming the bag, channel or metric.
#[derive(Debug, Error)]
pub enum AnalyseError {
    /// The bag cannot be read.
    #[error(transparent)]
    Bag(#[from] ReadError),
    /// The bag has no usable samples.
    #[error("{0}")]
    NoData(String),
    /// A metric cannot be computed.
    #[error("{0}")]
    Metric(String),
    /// A plot cannot be drawn or written.
    #[error("plot {0}")]
    Plot(String),
}

/// All settings.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Options {
    /// Circle test.
    pub circle: CircleOptions,
    /// Steps.
    pub steps: StepOptions,
    /// Scans.
    pub scan: ScanOptions,
}

/// What a bag contains, analysed.
#[derive(Debug, Clone)]
pub struct Analysis {
    /// The series the metrics were computed on.
    pub series: BagSeries,
    /// The circle test, if the set-points trace one.
    pub circle: Option<CircleAnalysis>,
    /// Steps of every commanded axis.
    pub steps: Vec<StepMetrics>,
    /// Sinusoidal scans.
    pub scans: Vec<ScanMetrics>,
    /// k_s/k_pr used for the 1st-DLM variation [-].
    pub preload_ratio: Option<f64>,
}

/// k_s/k_pr of the planar stage (1st-DLM variation from recorded outputs and ports): from the
/// bag's provenance URDF + params when it has them, else the embedded planar_3dof model. None
/// for a bag without `/planar_3dof/` topics.
pub fn preload_ratio(bag: &Bag) -> Option<f64> {
    use flexstage_core::stages::planar_3dof::setup::PlanarSetup;
    if !bag
        .topics
        .iter()
        .any(|t| t.name.starts_with("/planar_3dof/"))
    {
        return None;
    }
    let from_bag = match (bag.provenance.get("urdf"), bag.provenance.get("params")) {
        (Some(u), Some(p)) => {
            PlanarSetup::load(u, "bag provenance urdf", p, "bag provenance params").ok()
        }
        _ => None,
    };
    let setup = from_bag.or_else(|| PlanarSetup::embedded().ok())?;
    Some(setup.springs.actuator_stiffness() / setup.springs.k_pr)
}

/// Analyse a converted series.
pub fn analyse_series(series: BagSeries, opts: &Options) -> Result<Analysis, AnalyseError> {
    let circle = analyse_circle(&series.series, &opts.circle)?;
    let steps = analyse_steps(&series.series, &opts.steps);
    let scans = analyse_scans(&series.series, &opts.scan);
    Ok(Analysis {
        series,
        circle,
        steps,
        scans,
        preload_ratio: opts.circle.preload_ratio,
    })
}

/// Read, convert and analyse the bag at `path` (the 1st-DLM ratio from [`preload_ratio`]).
pub fn analyse_bag(bag: &Bag, opts: &Options) -> Result<Analysis, AnalyseError> {
    let mut o = *opts;
    if o.circle.preload_ratio.is_none() {
        o.circle.preload_ratio = preload_ratio(bag);
    }
    analyse_series(bag_to_series(bag)?, &o)
}
