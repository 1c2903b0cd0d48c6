//! The result of `flexstage discover`: what the nominal model gets wrong, the named causes,
//! their parameters and the gain. Serialises to the JSON the issue fixes:
//! `discrepancy_detected`, `causes[] {id, component, parameters {name: {value, ci95}},
//! gain {heldout_rms_before, heldout_rms_after}}`, `residual_after`.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// A fitted parameter with its 95 % confidence interval, in SI units (the name carries the
/// unit, e.g. `gain` [-], `delay_s` [s], `omega_n_rad_s` [rad/s]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// Point estimate [unit in the parameter name].
    pub value: f64,
    /// 95 % interval `[low, high]` [same unit]; ±∞ where the data do not bound it.
    pub ci95: [f64; 2],
    /// Said where the interval needs a word: the value sits at a bound of its fit, or the
    /// interval comes from a profile of the fit rather than its curvature.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

impl Estimate {
    /// A value with its interval and no note.
    pub fn new(value: f64, ci95: [f64; 2]) -> Self {
        Estimate {
            value,
            ci95,
            note: None,
        }
    }
}

/// Held-out residual RMS before and after adding a cause [unit of the measured channel(s), SI].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Gain {
    /// Held-out RMS of measured − simulated with the model before this cause [SI unit].
    pub heldout_rms_before: f64,
    /// … and after adding it [SI unit].
    pub heldout_rms_after: f64,
}

/// One named physical cause.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cause {
    /// Stable effect id from the effect library (`hysteresis`, `creep`, `gain_loss`, …).
    pub id: String,
    /// Where: which actuator/leg/axis/sensor (URDF/params names), or `stage`.
    pub component: String,
    /// Finer attribution when the signals allow it (e.g. `dlm_preload`), or a sentence saying
    /// that the recorded signals cannot tell the candidates apart.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub attribution: Option<String>,
    /// Fitted parameters by name.
    pub parameters: BTreeMap<String, Estimate>,
    /// The evidence that singled it out, one sentence per item.
    pub evidence: Vec<String>,
    /// Held-out RMS before → after.
    pub gain: Gain,
}

/// Residual diagnostics summary (before or after the extensions).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ResidualSummary {
    /// RMS of measured − simulated over the held-out part, all measured channels [SI unit].
    pub heldout_rms: f64,
    /// Sensor noise floor RMS the residual is compared against [SI unit].
    pub noise_floor_rms: f64,
    /// Ljung–Box p-value of the residual (whiteness; small = structure left).
    pub ljung_box_p: f64,
    /// Free-form named diagnostics (cross-correlation peaks, loop area, spectral peak, lag).
    pub diagnostics: BTreeMap<String, f64>,
}

/// One measured channel's noise floor: the params' value beside the record's own.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NoiseFloor {
    /// Sensor name.
    pub sensor: String,
    /// The params' noise RMS, if they give one [sensor unit, SI].
    pub params_rms: Option<f64>,
    /// Estimated from the record (third differences; at least q/√12 on a lattice), on the
    /// reading's own samples when the record was resampled [SI].
    pub data_rms: f64,
    /// Quantisation step of the reading, when it lies on a lattice [SI].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lsb: Option<f64>,
    /// The floor the residual is judged against [SI].
    pub used_rms: f64,
    /// A finding when params and data disagree by more than 2 ×.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub finding: Option<String>,
}

/// The whole report.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct DiscoveryReport {
    /// Stage or single-actuator model id the data were compared against.
    pub model: String,
    /// Is the nominal model wrong beyond the noise floor?
    pub discrepancy_detected: bool,
    /// Accepted causes, in the order they were accepted.
    pub causes: Vec<Cause>,
    /// Residual of the nominal model.
    pub residual_before: ResidualSummary,
    /// Residual of the extended model.
    pub residual_after: ResidualSummary,
    /// Noise floor per measured channel: params vs the record's own estimate.
    #[serde(default)]
    pub noise: Vec<NoiseFloor>,
    /// Causes the selection had accepted and then dropped as unsupported, with the reason.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub dropped: Vec<String>,
    /// What was done to the record or looks wrong in it (resampling, implausible magnitudes).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
}
