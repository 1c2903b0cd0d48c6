//! The effect library: each effect is a parametric extension the replay simulator runs
//! ([`super::simulate`]), with a stable id, an insertion point and a component named as in the
//! URDF/params. `Form` carries the fixed structure (thresholds, time constants); `params` the
//! fitted values. The `Truth*` forms exist only for the test generator, where the truth form
//! should differ from the fitted one (Preisach vs Prandtl–Ishlinskii, a distributed mode vs one
//! added mode, a stiffening spring vs a cubic correction).

use serde::{Deserialize, Serialize};

/// The stable effect ids, in the order the library tries them.
pub const EFFECT_IDS: [&str; 16] = [
    "hysteresis",
    "creep",
    "gain_loss",
    "coupling",
    "geometry_error",
    "resonance",
    "damping",
    "delay",
    "sensor_gain",
    "sensor_offset",
    "sensor_misalignment",
    "drift",
    "nonlinear_stiffness",
    "saturation",
    "friction",
    "quantization",
];

/// Where an effect enters the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Insertion {
    /// On an actuator's command path (before the nominal gain or on the actuator output).
    CommandPath,
    /// In the mechanics (modes, coupling, geometry).
    Mechanics,
    /// In a sensor.
    Sensor,
}

/// Structure of an effect (fixed while fitting).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "form", rename_all = "snake_case")]
pub enum Form {
    /// Pure delay of the command; params `[delay_s]` [s].
    Delay,
    /// Upper limit of the command (a unipolar stack's or valve's saturation); params
    /// `[limit]` [cmd unit].
    Saturation,
    /// Symmetric limit ±limit of a bipolar drive (an amplifier's current limit); params
    /// `[limit]` [cmd unit].
    SymmetricSaturation,
    /// The command rounded to a step (a DAC's least significant bit, mid-tread); params
    /// `[lsb]` [cmd unit].
    Quantization,
    /// Prandtl–Ishlinskii hysteresis on the actuator displacement: x + Σ wᵢ(F_rᵢ(x) − x);
    /// params `[w_1..w_n]` [-].
    PlayHysteresis {
        /// Play thresholds rᵢ [m].
        thresholds_m: Vec<f64>,
    },
    /// Kelvin–Voigt creep: x + Σ gᵢ zᵢ, τᵢ żᵢ + zᵢ = x; params `[g_1..g_n]` [-].
    KvCreep {
        /// Element time constants τᵢ [s].
        taus_s: Vec<f64>,
    },
    /// Coulomb friction on the actuator; params `[friction_m]` [m] (friction force over
    /// stiffness, F/k). On a line with a mode in the record's band a force F·tanh(q̇/v_s) on
    /// the moving part; on a quasi-static line the stick band it leaves, a play operator of
    /// half-width |F/k| (rate independent, `v_s` unused).
    Friction {
        /// Smoothing velocity v_s [m/s].
        v_s_m_per_s: f64,
    },
    /// Cubic stiffness correction x + β x³/x_ref²; params `[beta]` [-].
    CubicStiffness {
        /// Reference displacement x_ref [m].
        x_ref_m: f64,
    },
    /// Displacement loss x·(1 − λ) downstream of the actuator (DLM); params `[loss]` [-].
    GainLoss,
    /// Damping ratio of the actuator line's nominal mode; params `[zeta]` [-].
    Damping,
    /// Added mode x + a(H_r x − x); params `[freq_hz, zeta, weight]` [Hz, -, -].
    Resonance,
    /// Actuator line `component` picks up c·x_from; params `[c]` [-].
    Coupling {
        /// The influencing actuator.
        from: String,
    },
    /// Jacobian row of `component` perturbed by δ along its geometry direction; params
    /// `[delta]` [unit of the model's geometry parameter].
    GeometryError,
    /// Sensor gain error y(1 + g); params `[gain_error]` [-].
    SensorGain,
    /// Sensor offset y + c; params `[offset]` [sensor unit].
    SensorOffset,
    /// Sensor axis turned by φ: y + φ·(∂S/∂φ)·pose; params `[angle_rad]` [rad].
    SensorMisalignment,
    /// Thermal drift D(1 − e^{−t/τ}); params `[amplitude, tau_s]` [sensor unit, s].
    Drift,
    /// Truth only: Preisach hysteresis h (relay plane on [lo, hi], density
    /// exp(−r/r₀)·exp(−(c − c̄)²/2s²) normalised to Σμ = h_max), output x − h; params
    /// `[h_max_m, r0_m, spread_m]` [m]. Its density depends on the relay centre, which no
    /// Prandtl–Ishlinskii operator can represent. (Not Bouc–Wen: its minor loops do not close,
    /// so under the records' dither it drifts like creep, which piezo stacks do not do.)
    TruthPreisach {
        /// Lower end of the relay plane [m].
        lo_m: f64,
        /// Upper end [m].
        hi_m: f64,
    },
    /// Truth only: two close modes (a distributed second mode), each weight a/2, the second at
    /// `split`·f; params `[freq_hz, zeta, weight]`.
    TruthTwoModes {
        /// Frequency ratio of the second mode [-].
        split: f64,
    },
    /// Truth only: stiffening spring x_s + κ x_s³/x_ref² = x solved per sample; params `[kappa]`.
    TruthStiffening {
        /// Reference displacement [m].
        x_ref_m: f64,
    },
    /// Closed-loop axis ([`super::closed_loop`]): error of the nominal moving mass, M + ΔM;
    /// params `[delta_mass_kg]` [kg].
    AxisMass,
    /// Closed-loop axis: viscous friction force F_v·q̇; params `[fv_n_s_per_m]` [N·s/m].
    AxisViscous,
    /// Closed-loop axis: Coulomb friction force F_c·tanh(q̇/v_s) (the smoothing keeps the
    /// replay differentiable for the fit); params `[fc_n]` [N].
    AxisCoulomb {
        /// Smoothing velocity v_s [m/s].
        v_s_m_per_s: f64,
    },
    /// Closed-loop axis: constant force opposing the drive (amplifier offset, gravity
    /// component, cable pull); params `[offset_n]` [N].
    AxisOffset,
}

/// One effect instance (no `deny_unknown_fields`: serde cannot combine it with the flattened
/// `form` tag).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Effect {
    /// Library id (one of [`EFFECT_IDS`]).
    pub id: String,
    /// Actuator or sensor name (URDF/params).
    pub component: String,
    /// Structure.
    #[serde(flatten)]
    pub form: Form,
    /// Fitted parameter values (see [`Form`] for the names and units).
    pub params: Vec<f64>,
}

impl Form {
    /// Insertion point.
    pub fn insertion(&self) -> Insertion {
        match self {
            Form::Delay
            | Form::Saturation
            | Form::SymmetricSaturation
            | Form::Quantization
            | Form::PlayHysteresis { .. }
            | Form::KvCreep { .. }
            | Form::Friction { .. }
            | Form::CubicStiffness { .. }
            | Form::TruthPreisach { .. }
            | Form::TruthStiffening { .. }
            | Form::GainLoss => Insertion::CommandPath,
            Form::Damping
            | Form::Resonance
            | Form::TruthTwoModes { .. }
            | Form::Coupling { .. }
            | Form::GeometryError => Insertion::Mechanics,
            Form::AxisMass | Form::AxisViscous | Form::AxisCoulomb { .. } | Form::AxisOffset => {
                Insertion::Mechanics
            }
            Form::SensorGain | Form::SensorOffset | Form::SensorMisalignment | Form::Drift => {
                Insertion::Sensor
            }
        }
    }

    /// Parameter names (with the unit in the name where it has one) for `n` parameters.
    pub fn param_names(&self, n: usize, cmd_unit: &str, sensor_unit: &str) -> Vec<String> {
        let fixed = |v: &[&str]| v.iter().map(|s| s.to_string()).collect();
        match self {
            Form::Delay => fixed(&["delay_s"]),
            Form::Saturation | Form::SymmetricSaturation => vec![format!("limit_{cmd_unit}")],
            Form::Quantization => vec![format!("lsb_{cmd_unit}")],
            Form::PlayHysteresis { .. } => (1..=n).map(|i| format!("w_{i}")).collect(),
            Form::KvCreep { .. } => (1..=n).map(|i| format!("g_{i}")).collect(),
            Form::Friction { .. } => fixed(&["friction_m"]),
            Form::CubicStiffness { .. } => fixed(&["beta"]),
            Form::GainLoss => fixed(&["loss"]),
            Form::Damping => fixed(&["zeta"]),
            Form::Resonance | Form::TruthTwoModes { .. } => fixed(&["freq_hz", "zeta", "weight"]),
            Form::Coupling { .. } => fixed(&["c"]),
            Form::GeometryError => fixed(&["delta"]),
            Form::SensorGain => fixed(&["gain_error"]),
            Form::SensorOffset => vec![format!("offset_{sensor_unit}")],
            Form::SensorMisalignment => fixed(&["angle_rad"]),
            Form::Drift => vec![format!("amplitude_{sensor_unit}"), "tau_s".into()],
            Form::TruthPreisach { .. } => fixed(&["h_max_m", "r0_m", "spread_m"]),
            Form::TruthStiffening { .. } => fixed(&["kappa"]),
            Form::AxisMass => fixed(&["delta_mass_kg"]),
            Form::AxisViscous => fixed(&["fv_n_s_per_m"]),
            Form::AxisCoulomb { .. } => fixed(&["fc_n"]),
            Form::AxisOffset => fixed(&["offset_n"]),
        }
    }
}

/// χ²(k) 95 % quantiles for k = 1..=10 degrees of freedom.
const CHI2_95: [f64; 10] = [
    3.841, 5.991, 7.815, 9.488, 11.070, 12.592, 14.067, 15.507, 16.919, 18.307,
];

/// The 95 % quantile of χ² with `k` degrees of freedom (Wilson–Hilferty beyond the table).
pub fn chi2_95(k: usize) -> f64 {
    match k {
        0 => 0.0,
        1..=10 => CHI2_95[k - 1],
        _ => {
            let k = k as f64;
            let z = 1.6449;
            k * (1.0 - 2.0 / (9.0 * k) + z * (2.0 / (9.0 * k)).sqrt()).powi(3)
        }
    }
}

impl Form {
    /// How many parameters the form takes (the variable-length ones: one per threshold or
    /// time constant).
    pub fn param_count(&self) -> usize {
        match self {
            Form::PlayHysteresis { thresholds_m } => thresholds_m.len(),
            Form::KvCreep { taus_s } => taus_s.len(),
            Form::Resonance | Form::TruthTwoModes { .. } | Form::TruthPreisach { .. } => 3,
            Form::Drift => 2,
            _ => 1,
        }
    }

    /// The parameters that say "no effect" and their null values: an interval test of the
    /// cause is made on these (`nominal_zeta` is the line's own damping ratio, the null of
    /// `damping`). Empty where "no effect" is not a parameter value (a limit above the
    /// command, a truth-only form): those are judged on their held-out gain alone.
    pub fn null_params(&self, n: usize, nominal_zeta: f64) -> Vec<(usize, f64)> {
        match self {
            Form::Saturation
            | Form::SymmetricSaturation
            | Form::TruthPreisach { .. }
            | Form::TruthTwoModes { .. }
            | Form::TruthStiffening { .. } => vec![],
            Form::PlayHysteresis { .. } | Form::KvCreep { .. } => {
                (0..n).map(|i| (i, 0.0)).collect()
            }
            Form::Damping => vec![(0, nominal_zeta)],
            Form::Resonance => vec![(2, 0.0)],
            _ => vec![(0, 0.0)],
        }
    }
}

impl Effect {
    /// A new effect.
    pub fn new(id: &str, component: &str, form: Form, params: Vec<f64>) -> Self {
        Effect {
            id: id.into(),
            component: component.into(),
            form,
            params,
        }
    }

    /// The component string of the report: `ppca_2`, or `leg2_actuator<-leg5_actuator`.
    pub fn component_label(&self) -> String {
        match &self.form {
            Form::Coupling { from } => format!("{}<-{}", self.component, from),
            _ => self.component.clone(),
        }
    }
}
