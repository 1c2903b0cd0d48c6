//! Paper 003: the single-DOF double flexural manipulator (DFM) driven by a voice-coil motor
//! (VCM) behind a linear current amplifier, read by an optical encoder, PID-controlled on a
//! dSPACE DS1104 and tuned by Ziegler–Nichols (docs/papers.md §4).
//!
//! The pieces, one concept per file:
//! - [`model`]: URDF → the two-mass chain (secondary stage, motion head) M, C, K; beam
//!   stiffness 12EI/L³ per fixed-guided beam, two beams per parallelogram, two parallelograms
//!   in series through the secondary stage.
//! - [`vcm`]: DAC ×10 (16 bit) → LCAM 2 A/V with current limit and finite output resistance
//!   (back-EMF damping) → VCM 68.9 N/A.
//! - [`encoder`]: optical linear encoder quantisation.
//! - [`plant`]: the fixed-step simulator (exact ZOH mechanics + chain + encoder + loop delay).
//! - [`identify`]: signal-only estimators: peaks, logarithmic decrement, lock-in FRF,
//!   second-order transfer-function fit.
//! - [`experiments`]: the paper's tests run on the simulator: static stiffness (Table 1), free
//!   decay (Fig. 8), swept sine (Fig. 9).
//! - [`ziegler_nichols`]: ultimate gain and period found on the simulated P-loop; ZN gains.
//! - [`controller`], [`feedforward`]: ZN-PID and PID + inverse-model feedforward.
//! - [`scan`]: sinusoidal scans (Figs. 11, 12) and the tracking metric.
//! - [`reproduce`]: everything above → `Vec<Row>` (paper | ours).
//!
//! Modelling decisions and the resolution of docs/papers.md §4(g) are in docs/dfm_1dof.md.

pub mod controller;
pub mod encoder;
pub mod experiments;
pub mod feedforward;
pub mod identify;
pub mod model;
pub mod motion_law;
pub mod params;
mod params_check;
pub mod plant;
pub mod reference;
pub mod reproduce;
pub mod rows;
pub mod scan;
pub mod stage;
pub mod vcm;
pub mod ziegler_nichols;

use thiserror::Error;

use crate::linear_dynamics::DynamicsError;
use crate::modal::ModalError;
use crate::params::ParamsError;
use crate::reproduce::Row;
use crate::rules::BadParam;
use crate::urdf::{StageUrdf, UrdfError};

pub use model::DfmModel;
pub use params::DfmParams;
pub use plant::DfmPlant;

crate::stages::contract::stage_files!("dfm_1dof");

pub use stage::Dfm1dof;

/// Errors of the DFM stage; each names the place (file, element, parameter or experiment).
#[derive(Debug, Error, PartialEq)]
pub enum DfmError {
    /// The URDF could not be read.
    #[error(transparent)]
    Urdf(#[from] UrdfError),
    /// The params file could not be read.
    #[error(transparent)]
    Params(#[from] ParamsError),
    /// The URDF is readable but does not describe a DFM the model understands.
    #[error("{source_name}: {element}: {message}")]
    Model {
        source_name: String,
        element: String,
        message: String,
    },
    /// A parameter is out of its physical range.
    #[error(transparent)]
    BadParam(#[from] BadParam),
    /// The linear dynamics could not be built.
    #[error("dfm_1dof dynamics: {0}")]
    Dynamics(#[from] DynamicsError),
    /// The modal analysis failed.
    #[error("dfm_1dof modal analysis: {0}")]
    Modal(#[from] ModalError),
    /// A setpoint or trajectory leaves the motion head's travel.
    #[error("{what}: {value_mm:.3} mm is beyond the motion head's travel of ±{limit_mm:.3} mm")]
    BeyondTravel {
        what: String,
        value_mm: f64,
        limit_mm: f64,
    },
    /// A trajectory needs more VCM current than the amplifier's limit.
    #[error(
        "{what}: needs a VCM current of {required_a:.3} A ({required_n:.2} N), beyond the amplifier's \
         current limit of {limit_a:.3} A ({limit_n:.2} N)"
    )]
    BeyondCurrentLimit {
        what: String,
        required_a: f64,
        required_n: f64,
        limit_a: f64,
        limit_n: f64,
    },
    /// An identification step could not produce an estimate from the signals.
    #[error("dfm_1dof identification, {what}: {message}")]
    Identification { what: String, message: String },
}

/// The stage as loaded: the mechanical model from the URDF and the parameters.
#[derive(Debug, Clone)]
pub struct DfmSetup {
    /// Two-mass chain from the URDF.
    pub model: DfmModel,
    /// Driver, sensor, controller and experiment parameters.
    pub params: DfmParams,
}

impl DfmSetup {
    /// Parse the URDF and the params file (texts; the source names appear in errors).
    pub fn load(
        urdf_text: &str,
        urdf_source: &str,
        params_text: &str,
        params_source: &str,
    ) -> Result<Self, DfmError> {
        let urdf = StageUrdf::parse(urdf_text, urdf_source)?;
        let model = DfmModel::from_urdf(&urdf, urdf_text)?;
        let params = DfmParams::load(params_text, params_source)?;
        Ok(DfmSetup { model, params })
    }

    /// The DAC → amplifier → VCM chain.
    pub fn chain(&self) -> vcm::VcmChain {
        self.params.vcm_driver.chain()
    }

    /// A fresh simulator (state at rest, amplifier enabled) whose noise stream is the params
    /// seed combined with `stream` (so that separate experiments draw independent noise).
    pub fn plant(&self, stream: u64) -> Result<DfmPlant, DfmError> {
        DfmPlant::new(
            &self.model,
            self.params.stage_sim.mechanical_damping_ratio,
            self.chain(),
            encoder::Encoder::new(self.params.stage_sim.encoder_resolution),
            self.params.controller.sample_time,
            self.params.controller.loop_delay_samples as usize,
            self.params
                .stage_sim
                .seed
                .wrapping_mul(1_000_003)
                .wrapping_add(stream),
        )
    }
}

/// `flexstage reproduce dfm_1dof`: the paper's tables side by side with ours.
pub fn reproduce(
    urdf_text: &str,
    urdf_source: &str,
    params_text: &str,
    params_source: &str,
) -> Result<Vec<Row>, DfmError> {
    let setup = DfmSetup::load(urdf_text, urdf_source, params_text, params_source)?;
    let report = reproduce::run(&setup)?;
    Ok(rows::rows(&setup, &report))
}

/// The simulator's own parameters seen as modal quantities — the "truth" an identification
/// must recover (never fed to an estimator).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantTruth {
    /// Static stiffness at the motion head [N/m].
    pub static_stiffness: f64,
    /// Undamped natural frequencies of the primary and secondary-stage modes [rad/s].
    pub omega_undamped: [f64; 2],
    /// |λ| of the two modes with the amplifier driving the coil [rad/s].
    pub omega_driven: [f64; 2],
    /// Damping ratios −Re λ/|λ| with the amplifier driving the coil [-].
    pub zeta_driven: [f64; 2],
    /// Damping ratios with the coil open (mechanical only) [-].
    pub zeta_open: [f64; 2],
    /// Back-EMF damping while driven [N·s/m].
    pub electrical_damping: f64,
    /// Effective (Rayleigh) mass of the primary mode at the motion head, k/ω₁² [kg].
    pub effective_mass: f64,
}

impl DfmSetup {
    /// Modal truth of the simulator.
    pub fn truth(&self) -> Result<PlantTruth, DfmError> {
        let zeta = self.params.stage_sim.mechanical_damping_ratio;
        let ce = self.chain().electrical_damping();
        let md = self.model.modes()?;
        let pd = self.model.poles(&self.model.total_damping(zeta, ce)?);
        let po = self.model.poles(&self.model.mechanical_damping(zeta)?);
        if pd.len() != 2 || po.len() != 2 {
            return Err(DfmError::Model {
                source_name: self.model.source_name.clone(),
                element: "dynamics".into(),
                message: "expected two underdamped modes".into(),
            });
        }
        let z = |p: &nalgebra::Complex<f64>| -p.re / p.norm();
        let k = self.model.static_stiffness();
        Ok(PlantTruth {
            static_stiffness: k,
            omega_undamped: [md.omega[0], md.omega[1]],
            omega_driven: [pd[0].norm(), pd[1].norm()],
            zeta_driven: [z(&pd[0]), z(&pd[1])],
            zeta_open: [z(&po[0]), z(&po[1])],
            electrical_damping: ce,
            effective_mass: k / (md.omega[0] * md.omega[0]),
        })
    }
}
