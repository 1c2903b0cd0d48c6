//! The stage contract: what every stage gives the rest of the suite.
//!
//! A stage is one folder under `core/src/stages/` with one URDF (`urdf/<id>.urdf`) and one
//! params file (`params/<id>.yaml`). It exposes
//! - a [`StageDescriptor`] (its id, the embedded URDF and params texts, and its paper tables),
//!   listed once in [`super::STAGES`], which the CLI, the launcher, the nodes and discovery
//!   enumerate instead of writing stage ids out;
//! - a type implementing [`Stage`]: texts → a typed setup → a [`Plant`];
//! - a plant implementing [`Plant`]: one `step(dt, input) → Sample { measured, truth }`, all
//!   state inside the plant and all of the outside world in the arguments (as a physics
//!   pipeline's `step` takes everything it needs).
//!
//! docs/adding_a_stage.md is the how-to.

use std::error::Error as StdError;
use std::fmt;

use crate::reproduce::Row;

/// A file embedded in the binary, with the repository path it came from (named in errors).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EmbeddedFile {
    /// Path relative to the repository root, e.g. "urdf/dfm_1dof.urdf".
    pub path: &'static str,
    /// The file's text.
    pub text: &'static str,
}

/// Declares a stage's id and its two embedded files in the stage's `mod.rs`:
/// `stage_files!("dfm_1dof");` gives `STAGE_ID`, `URDF` (`urdf/<id>.urdf`) and `PARAMS`
/// (`params/<id>.yaml`), the only `include_str!` of those files in the binary, so that a
/// stage's files are named once, by its id.
macro_rules! stage_files {
    ($id:literal) => {
        /// The stage id, also its ROS namespace (`/<id>`) and the stem of its file names.
        pub const STAGE_ID: &str = $id;
        /// The embedded URDF (the only copy of the file in the binary).
        pub const URDF: $crate::stages::contract::EmbeddedFile =
            $crate::stages::contract::EmbeddedFile {
                path: concat!("urdf/", $id, ".urdf"),
                text: include_str!(concat!(
                    env!("CARGO_MANIFEST_DIR"),
                    "/../urdf/",
                    $id,
                    ".urdf"
                )),
            };
        /// The embedded params.
        pub const PARAMS: $crate::stages::contract::EmbeddedFile =
            $crate::stages::contract::EmbeddedFile {
                path: concat!("params/", $id, ".yaml"),
                text: include_str!(concat!(
                    env!("CARGO_MANIFEST_DIR"),
                    "/../params/",
                    $id,
                    ".yaml"
                )),
            };
    };
}
pub(crate) use stage_files;

/// One stage as the rest of the suite sees it, without its types.
#[derive(Debug, Clone, Copy)]
pub struct StageDescriptor {
    /// Stage id, also its ROS namespace (`/<id>`) and its file names, e.g. "dfm_1dof".
    pub id: &'static str,
    /// One line: the stage and its paper.
    pub title: &'static str,
    /// The URDF (geometry, masses, flexures).
    pub urdf: EmbeddedFile,
    /// The params file (one section per node).
    pub params: EmbeddedFile,
    /// Load and validate the embedded texts (what `load` of the typed stage does, untyped).
    pub check: fn() -> Result<(), StageError>,
    /// The stage's own paper tables on the embedded texts, as rows. `circles` false skips
    /// time-domain runs of minutes of stage time where a stage has them.
    pub tables: fn(circles: bool) -> Result<Vec<Row>, StageError>,
}

impl StageDescriptor {
    /// The ROS namespace of the stage's nodes, e.g. "/dfm_1dof".
    pub fn namespace(&self) -> String {
        format!("/{}", self.id)
    }
}

/// A stage with its types: texts → setup → plant.
pub trait Stage {
    /// The loaded stage: model from the URDF and validated parameters.
    type Setup;
    /// The simulated stage.
    type Plant: Plant;
    /// The stage's error (names the file, element or parameter).
    type Error: StdError + Send + Sync + 'static;
    /// The stage's descriptor (the entry of [`super::STAGES`]).
    const DESCRIPTOR: StageDescriptor;

    /// Parse a URDF and a params text (the names appear in errors).
    fn load(
        urdf_text: &str,
        urdf_name: &str,
        params_text: &str,
        params_name: &str,
    ) -> Result<Self::Setup, Self::Error>;

    /// A plant at rest whose noise is drawn from `seed`.
    fn plant(setup: &Self::Setup, seed: u64) -> Result<Self::Plant, Self::Error>;

    /// [`Stage::load`] on the embedded texts of [`Stage::DESCRIPTOR`].
    fn embedded() -> Result<Self::Setup, Self::Error> {
        let d = Self::DESCRIPTOR;
        Self::load(d.urdf.text, d.urdf.path, d.params.text, d.params.path)
    }
}

/// What one plant step gives back: what the sensors read and what really happened.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample<M, T> {
    /// What a controller may see (sensor readings, with their noise and quantisation).
    pub measured: M,
    /// The simulator's true state (for metrics; never given to a controller).
    pub truth: T,
}

/// A simulated stage advanced by the caller.
pub trait Plant {
    /// The commands held over one step (volts, currents, set-points…).
    type Input;
    /// The sensors' readings.
    type Measured;
    /// The true state.
    type Truth;
    /// The stage's error.
    type Error: StdError + Send + Sync + 'static;

    /// The plant's fixed step [s]: `step` advances by whole multiples of it.
    fn fixed_step(&self) -> f64;

    /// Hold `input` for `dt` [s] (a whole multiple of [`Plant::fixed_step`]), then sample.
    fn step(
        &mut self,
        dt: f64,
        input: &Self::Input,
    ) -> Result<Sample<Self::Measured, Self::Truth>, PlantError<Self::Error>>;
}

/// The number of fixed steps in `dt` [s], or the error naming both steps.
pub fn whole_steps<E>(stage: &'static str, dt: f64, fixed: f64) -> Result<u64, PlantError<E>> {
    let n = (dt / fixed).round();
    if dt.is_finite() && n >= 1.0 && n < 1e12 && (n * fixed - dt).abs() <= 1e-9 * dt {
        Ok(n as u64)
    } else {
        Err(PlantError::Step {
            stage,
            dt_s: dt,
            fixed_step_s: fixed,
        })
    }
}

/// Why a plant step failed.
#[derive(Debug, Clone, PartialEq)]
pub enum PlantError<E> {
    /// `dt` is not a positive whole multiple of the plant's fixed step.
    Step {
        /// Stage id.
        stage: &'static str,
        /// The requested step [s].
        dt_s: f64,
        /// The plant's fixed step [s].
        fixed_step_s: f64,
    },
    /// The stage's own error (a sensor out of range, a solver failure…).
    Stage(E),
}

impl<E: fmt::Display> fmt::Display for PlantError<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlantError::Step {
                stage,
                dt_s,
                fixed_step_s,
            } => write!(
                f,
                "{stage} plant step: dt {dt_s} s is not a positive whole multiple of the \
                 fixed step {fixed_step_s} s"
            ),
            PlantError::Stage(e) => e.fmt(f),
        }
    }
}

impl<E: StdError + 'static> StdError for PlantError<E> {
    fn source(&self) -> Option<&(dyn StdError + 'static)> {
        match self {
            PlantError::Stage(e) => Some(e),
            PlantError::Step { .. } => None,
        }
    }
}

impl<E> From<E> for PlantError<E> {
    fn from(e: E) -> Self {
        PlantError::Stage(e)
    }
}

/// A stage-level failure seen through a descriptor: the stage id and the stage's own error.
#[derive(Debug)]
pub struct StageError {
    /// Stage id.
    pub stage: &'static str,
    /// The stage's error.
    pub source: Box<dyn StdError + Send + Sync>,
}

impl StageError {
    /// Wrap a stage's error.
    pub fn new(stage: &'static str, e: impl StdError + Send + Sync + 'static) -> Self {
        StageError {
            stage,
            source: Box::new(e),
        }
    }
}

impl fmt::Display for StageError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // The stages' errors already start with the file or stage they name.
        self.source.fmt(f)
    }
}

impl StdError for StageError {
    fn source(&self) -> Option<&(dyn StdError + 'static)> {
        Some(&*self.source)
    }
}

/// `check` of a descriptor: load the embedded texts through the typed stage.
pub fn check<S: Stage>() -> Result<(), StageError> {
    S::embedded()
        .map(|_| ())
        .map_err(|e| StageError::new(S::DESCRIPTOR.id, e))
}
