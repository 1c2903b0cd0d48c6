//! The stage contract's test stage: one carriage on one leaf-beam parallelogram, 1 DOF.
//!
//! It exists to prove docs/adding_a_stage.md: a folder, `urdf/flexure_1dof.urdf` and
//! `params/flexure_1dof.yaml`, enumerated in [`crate::stages::STAGES`] like the papers'
//! stages (compiled in unit tests and with the `test-stage` feature only).

pub mod plant;
pub mod stage;

use serde::Deserialize;
use thiserror::Error;

use crate::linear_dynamics::DynamicsError;
use crate::params::{node_params, ParamsError};
use crate::urdf::{StageUrdf, UrdfError};

pub use plant::FlexurePlant;
pub use stage::Flexure1dof;

crate::stages::contract::stage_files!("flexure_1dof");

/// Errors of the test stage; each names the file and the element or parameter.
#[derive(Debug, Error, PartialEq)]
pub enum FlexureError {
    /// The URDF could not be read.
    #[error(transparent)]
    Urdf(#[from] UrdfError),
    /// The params file could not be read.
    #[error(transparent)]
    Params(#[from] ParamsError),
    /// A value is readable but not usable.
    #[error("{place}: {message}")]
    Invalid { place: String, message: String },
    /// The mechanics could not be discretised.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
}

/// `stage_sim` parameters.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimParams {
    /// Modal damping ratio [-].
    pub damping_ratio: f64,
    /// Fixed simulator step [s].
    pub sample_time: f64,
}

/// The loaded test stage.
#[derive(Debug, Clone, PartialEq)]
pub struct FlexureSetup {
    /// Parallelogram stiffness k = n·12·E·I/L³ [N/m].
    pub stiffness_n_per_m: f64,
    /// Carriage mass [kg].
    pub mass_kg: f64,
    /// Simulator parameters.
    pub sim: SimParams,
}

impl FlexureSetup {
    /// Parse the URDF and the params file (texts; the names appear in errors).
    pub fn load(
        urdf_text: &str,
        urdf_name: &str,
        params_text: &str,
        params_name: &str,
    ) -> Result<Self, FlexureError> {
        let u = StageUrdf::parse(urdf_text, urdf_name)?;
        let f = u.flexure("carriage_slide")?;
        let get = |key: &str| -> Result<f64, FlexureError> {
            match f.params.get(key) {
                Some(v) if v.is_finite() && *v > 0.0 => Ok(*v),
                Some(v) => Err(FlexureError::Invalid {
                    place: f.place.clone(),
                    message: format!("{key} = {v} must be finite and > 0"),
                }),
                None => Err(FlexureError::Invalid {
                    place: f.place.clone(),
                    message: format!("missing attribute {key}"),
                }),
            }
        };
        let beam = crate::flexure::beam::RectBeam {
            length: get("length")?,
            height: get("thickness")?,
            width: get("width")?,
            material: f.material,
        };
        // Fixed-guided beams in parallel: k = n·12·E·I/L³.
        let stiffness = get("beams")? * 12.0 * beam.material.youngs_modulus * beam.second_moment()
            / beam.length.powi(3);
        let mass = u.inertia("carriage")?.mass;
        let sim: SimParams = node_params(params_text, params_name, "stage_sim", "/flexure_1dof")?;
        let bad = |what: &str, v: f64, rule: &str| FlexureError::Invalid {
            place: format!("{params_name}: stage_sim"),
            message: format!("{what} = {v} {rule}"),
        };
        if !(mass.is_finite() && mass > 0.0) {
            return Err(FlexureError::Invalid {
                place: format!("{urdf_name}: link carriage"),
                message: format!("mass = {mass} kg must be finite and > 0"),
            });
        }
        if !(sim.damping_ratio.is_finite() && (0.0..1.0).contains(&sim.damping_ratio)) {
            return Err(bad("damping_ratio", sim.damping_ratio, "must be in [0, 1)"));
        }
        if !(sim.sample_time.is_finite() && sim.sample_time > 0.0) {
            return Err(bad(
                "sample_time",
                sim.sample_time,
                "s must be finite and > 0",
            ));
        }
        Ok(FlexureSetup {
            stiffness_n_per_m: stiffness,
            mass_kg: mass,
            sim,
        })
    }

    /// Undamped natural frequency √(k/m)/2π [Hz].
    pub fn natural_frequency_hz(&self) -> f64 {
        (self.stiffness_n_per_m / self.mass_kg).sqrt() / (2.0 * std::f64::consts::PI)
    }
}
