//! Paper 001 (Rodriguez-Fortun et al. 2012): the three-axis (z, θx, θy) tripod platform with
//! three lever actuation lines driven by Cedrat APA 120ML amplified piezo actuators, strain
//! gauges and accelerometers, controlled by differential flatness with a capacitance-based
//! hysteresis compensator (docs/papers.md §2).
//!
//! The pieces, one concept per file:
//! - [`geometry`]: urdf/tripod_3axis.urdf → line geometry (a, b, ã, L1, L3, r, azimuths),
//!   Table 2 flexure stiffness, line and platform masses.
//! - [`actuation_line`]: one line as an elastic element and a force actuator in parallel
//!   (Eqs. 1–9, Appendix B: k_e1, k_e3, A1, A2, B1, B2), Eq. 18, Eq. 42, stroke loss.
//! - [`transform`]: T_f between line and platform coordinates (Eqs. 10–11, Appendix A).
//! - [`dynamics`]: the Lagrangian mechanical model (Eqs. 12–17): M, T_f A2⁻¹T_fᵀ + D, C_v.
//! - [`line_network`]: a 3-D lumped-flexure network of the lines (every flexure with its six
//!   stiffnesses) — the compliance model that replaces the lost closed form of k_t (Eq. 24).
//! - [`restricted`]: restricted-DOF stiffness (Eqs. 20–22) and resonances; sizing rules.
//! - [`electromech`]: the electromechanical model (Eqs. 25–27, H0…H7) and its poles.
//! - [`flatness`]: flat outputs, K_m1…K_m4, feedforward/feedback (Eqs. 28–35).
//! - [`hysteresis_comp`]: the capacitance-based compensator (Eqs. 36–40).
//! - [`accelerometer`], [`fusion`]: the three accelerometers; strain gauges + accelerometers
//!   → platform position, velocity, acceleration.
//! - [`reference`], [`random_reference`]: C³ references for the flatness controller (tanh
//!   steps, band-limited random) and the guard for references that are not C³.
//! - [`plant`]: the fixed-step simulator (exact discretisation + APA hysteresis + sensors).
//! - [`spectrum`]: Welch spectra and peak picking (the simulated OMA).
//! - [`experiments`]: OMA, the pyramid (Figs. 12/13), tracking versus frequency (Fig. 16).
//! - [`reproduce`]: everything above evaluated into one report; [`rows`]: the report →
//!   `Vec<Row>`, one function per paper table (the Fig. 16 table and plot are drawn by
//!   `flexstage_analyse::tripod_fig16`).
//!
//! Modelling decisions and the answer to docs/papers.md §2(g) are in docs/tripod_3axis.md.

pub mod accelerometer;
pub mod actuation_line;
pub mod dynamics;
pub mod electromech;
pub mod experiments;
pub mod flatness;
pub mod fusion;
pub mod geometry;
pub mod hysteresis_comp;
pub mod joints;
pub mod line_network;
pub mod motion_law;
pub mod params;
mod params_check;
pub mod plant;
pub mod random_reference;
pub mod reference;
pub mod reproduce;
pub mod restricted;
pub mod rows;
mod rows_experiments;
mod rows_model;
pub mod spectrum;
pub mod stage;
pub mod transform;

use thiserror::Error;

use crate::actuator::apa::ApaParams;
use crate::actuator::ActuatorError;
use crate::modal::ModalError;
use crate::params::ParamsError;
use crate::reproduce::Row;
use crate::rules::BadParam;
use crate::trajectory::TrajectoryError;
use crate::urdf::UrdfError;

pub use dynamics::MechanicalModel;
pub use electromech::ElectromechModel;
pub use geometry::TripodGeometry;
pub use params::TripodParams;
pub use plant::TripodPlant;

crate::stages::contract::stage_files!("tripod_3axis");

pub use stage::Tripod3axis;

/// Names of the three actuation lines, in the column order of T_f (Appendix A).
pub const LINES: [&str; 3] = ["a", "b", "c"];

/// Errors of the tripod stage; each names the place (file, element, parameter, experiment).
#[derive(Debug, Error, PartialEq)]
pub enum TripodError {
    /// The URDF could not be read.
    #[error(transparent)]
    Urdf(#[from] UrdfError),
    /// The params file could not be read.
    #[error(transparent)]
    Params(#[from] ParamsError),
    /// The URDF is readable but does not describe a tripod the model understands.
    #[error("{source_name}: {element}: {message}")]
    Model {
        /// File.
        source_name: String,
        /// Element (joint, link).
        element: String,
        /// What is wrong.
        message: String,
    },
    /// A parameter is out of its range.
    #[error(transparent)]
    BadParam(#[from] BadParam),
    /// An APA parameter is out of range.
    #[error("apa_driver: {0}")]
    Actuator(#[from] ActuatorError),
    /// A trajectory could not be built.
    #[error(transparent)]
    Trajectory(#[from] TrajectoryError),
    /// A reference refused by the flatness controller (not C³, not finite, wrong size).
    #[error("flatness reference: {0}")]
    Reference(String),
    /// Modal analysis failed.
    #[error("tripod_3axis modal analysis: {0}")]
    Modal(#[from] ModalError),
    /// A matrix that must be invertible is not (the element says which).
    #[error("tripod_3axis model: {0} is singular")]
    Singular(String),
    /// A simulated sensor refused a sample (out of range, not finite).
    #[error("tripod_3axis sensor {0}")]
    Sensor(String),
    /// A signal-only estimator could not produce an estimate.
    #[error("tripod_3axis identification, {what}: {message}")]
    Identification {
        /// Which estimate.
        what: String,
        /// Why.
        message: String,
    },
}

/// `flexstage reproduce tripod_3axis`: the paper's tables side by side with ours.
pub fn reproduce(
    urdf_text: &str,
    urdf_source: &str,
    params_text: &str,
    params_source: &str,
) -> Result<Vec<Row>, TripodError> {
    let setup = TripodSetup::load(urdf_text, urdf_source, params_text, params_source)?;
    let report = reproduce::run(&setup)?;
    rows::rows(&setup, &report)
}

/// The stage as loaded: geometry from the URDF, parameters, and the nominal model (27).
#[derive(Debug, Clone)]
pub struct TripodSetup {
    /// Geometry, flexure stiffness and masses (URDF).
    pub geometry: TripodGeometry,
    /// Parameters (params file).
    pub params: TripodParams,
    /// The nominal electromechanical model: the paper's construction, k_p the APA's
    /// constant-charge stiffness.
    pub model: ElectromechModel,
}

impl TripodSetup {
    /// Parse the URDF and the params file (texts; the source names appear in errors).
    pub fn load(
        urdf_text: &str,
        urdf_source: &str,
        params_text: &str,
        params_source: &str,
    ) -> Result<Self, TripodError> {
        let geometry = TripodGeometry::from_urdf(urdf_text, urdf_source)?;
        let params = TripodParams::load(params_text, params_source)?;
        TripodSetup::new(geometry, params)
    }

    /// From parsed geometry and parameters.
    pub fn new(geometry: TripodGeometry, params: TripodParams) -> Result<Self, TripodError> {
        let model = TripodSetup::model_for(&geometry, &params, &params.apa_driver)?;
        Ok(TripodSetup {
            geometry,
            params,
            model,
        })
    }

    fn model_for(
        g: &TripodGeometry,
        p: &TripodParams,
        apa: &ApaParams,
    ) -> Result<ElectromechModel, TripodError> {
        let mech = MechanicalModel::new(
            g,
            apa.stiffness_n_per_m,
            p.stage_sim.flexure5_coupling_nm_per_rad,
            p.stage_sim.mechanical_damping_ratio,
        )?;
        ElectromechModel::new(mech, apa)
    }

    /// The model (27) of the same stage with other APA parameters.
    pub fn model_with(&self, apa: &ApaParams) -> Result<ElectromechModel, TripodError> {
        apa.validate()?;
        TripodSetup::model_for(&self.geometry, &self.params, apa)
    }

    /// A simulator at rest integrating `model` (normally [`TripodSetup::model`]); its noise
    /// stream is the params seed combined with `stream`.
    pub fn plant_of(
        &self,
        model: ElectromechModel,
        stream: u64,
        hysteresis: bool,
    ) -> Result<TripodPlant, TripodError> {
        let s = &self.params.stage_sim;
        TripodPlant::new(
            model,
            &self.params.apa_driver,
            &s.accelerometer,
            plant::PlantConfig {
                dt_s: self.params.controller.sample_time_s,
                substeps: s.physics_substeps as usize,
                hysteresis,
                seed: s.seed.wrapping_mul(1_000_003).wrapping_add(stream),
            },
        )
    }

    /// The nominal simulator, hysteresis as in the params.
    pub fn plant(&self, stream: u64) -> Result<TripodPlant, TripodError> {
        self.plant_of(self.model.clone(), stream, self.params.stage_sim.hysteresis)
    }

    /// The flatness controller for the nominal model.
    pub fn controller(&self) -> Result<flatness::FlatnessController, TripodError> {
        flatness::FlatnessController::new(
            flatness::FlatnessGains::new(&self.model)?,
            self.params.controller.k_fl_per_s,
        )
    }

    /// The sensor fusion for the nominal model.
    pub fn fusion(&self) -> Result<fusion::SensorFusion, TripodError> {
        fusion::SensorFusion::new(&self.model, self.params.sensor_fusion.observer_bandwidth_hz)
    }

    /// The hysteresis compensator for the nominal model, with the params' filter.
    pub fn compensator(&self) -> hysteresis_comp::HysteresisCompensator {
        let c = &self.params.controller;
        hysteresis_comp::HysteresisCompensator::new(&self.model)
            .with_filter(c.compensator_filter_hz, c.sample_time_s)
    }
}
