//! Which truth simulator stands for which model id, built from the same loaders and defaults
//! the nominal model reads (params/dfm_1dof.yaml through `DfmSetup`, `PpcaParams::default()`,
//! `ApaParams::default()`, `HydraulicLegParams::default()`), never from the replay model.

use super::dfm::Dfm;
use super::inject::Injection;
use super::line::Line;
use super::sensor::SensorSpec;
use crate::actuator::apa::ApaParams;
use crate::actuator::hydraulic_leg::HydraulicLegParams;
use crate::actuator::ppca::PpcaParams;
use crate::discovery::nominal::StageFiles;
use crate::stages::dfm_1dof::DfmSetup;

/// Model ids with an independent truth.
pub const TRUTH_MODELS: [&str; 5] = ["dfm_1dof", "vcm", "ppca", "apa", "hydraulic_leg"];

/// The simulated hardware of one model id.
#[derive(Debug, Clone)]
pub enum Plant {
    /// DFM / VCM drive and mechanics.
    Dfm(Dfm),
    /// A single actuator line.
    Line(Line),
}

/// A truth simulator with its actuator and sensor.
#[derive(Debug, Clone)]
pub struct TruthPlant {
    /// Model id.
    pub id: String,
    /// The hardware.
    pub plant: Plant,
    /// Actuator name and command unit.
    pub actuator: (String, String),
    /// Sensor name and unit.
    pub sensor: (String, String),
    /// The sensor's white noise and count.
    pub spec: SensorSpec,
    /// Displacement amplitude of the excitation [m], and whether the drive is unipolar.
    pub amplitude: (f64, bool),
}

impl TruthPlant {
    /// The plant as the record of the hidden classes `ids` drives it: a coarse DAC is only
    /// visible, and only told from a clipped drive, on a motion spanning many of its codes.
    /// The DFM's 16-bit code step is already ≈ 64 µm at the head (42 mN over k), so its
    /// quantisation records use a long-stroke motion of 3 mm (≈ 30 % of the travel the params
    /// state: 6.5 N) instead of 200 µm.
    pub fn for_classes(mut self, ids: &[&str]) -> Self {
        if matches!(self.plant, Plant::Dfm(_)) && ids.contains(&"quantization") {
            self.amplitude.0 = 3e-3;
        }
        self
    }

    /// The truth simulator of `id` (one of [`TRUTH_MODELS`]).
    pub fn new(id: &str, files: &StageFiles) -> Result<Self, String> {
        let s = |a: &str, b: &str| (a.to_string(), b.to_string());
        Ok(match id {
            "dfm_1dof" | "vcm" => {
                let setup = DfmSetup::load(
                    files.dfm_urdf,
                    "dfm_1dof.urdf",
                    files.dfm_params,
                    "dfm_1dof.yaml",
                )
                .map_err(|e| e.to_string())?;
                let count = setup.params.stage_sim.encoder_resolution;
                let current = id == "vcm";
                TruthPlant {
                    id: id.into(),
                    plant: Plant::Dfm(Dfm::new(&setup, current)?),
                    actuator: s("vcm", if current { "A" } else { "V" }),
                    sensor: s("encoder", "m"),
                    // The encoder is a counter: its count is its whole noise.
                    spec: SensorSpec {
                        noise_rms: 0.0,
                        count,
                    },
                    amplitude: (200e-6, false),
                }
            }
            "ppca" => {
                let p = PpcaParams::default();
                TruthPlant {
                    id: id.into(),
                    // The SGS servo's closed loop as the nominal model states it: unit gain,
                    // a second-order line at the servo bandwidth with ζ 0.7.
                    plant: Plant::Line(Line {
                        gain: 1.0,
                        mode: Some((p.servo_bandwidth_hz, 0.7)),
                    }),
                    actuator: s("ppca", "m"),
                    sensor: s("probe", "m"),
                    spec: SensorSpec {
                        noise_rms: 40e-9,
                        count: 0.0,
                    },
                    amplitude: (10e-6, true),
                }
            }
            "apa" => {
                let p = ApaParams::default();
                TruthPlant {
                    id: id.into(),
                    plant: Plant::Line(Line {
                        gain: p.free_stroke_m() / (p.voltage_max_v - p.voltage_min_v),
                        mode: None,
                    }),
                    actuator: s("apa", "V"),
                    sensor: s("probe", "m"),
                    spec: SensorSpec {
                        noise_rms: p.sg_noise_rms_m,
                        count: 0.0,
                    },
                    amplitude: (20e-6, true),
                }
            }
            "hydraulic_leg" => TruthPlant {
                id: id.into(),
                plant: Plant::Line(Line {
                    gain: HydraulicLegParams::default().kp_m_per_pa,
                    mode: None,
                }),
                actuator: s("leg", "Pa"),
                sensor: s("lvdt", "m"),
                spec: SensorSpec {
                    noise_rms: 10e-9,
                    count: 0.0,
                },
                amplitude: (10e-6, true),
            },
            _ => {
                return Err(format!(
                    "no independent truth for model id {id}; have {}",
                    TRUTH_MODELS.join(", ")
                ))
            }
        })
    }

    /// Static displacement per command unit [m per cmd unit].
    pub fn gain(&self) -> f64 {
        match &self.plant {
            Plant::Dfm(d) => d.gain(),
            Plant::Line(l) => l.gain,
        }
    }

    /// RMS of the sensor's clean reading noise (white noise, or a count's q/√12) [unit].
    pub fn noise_rms(&self) -> f64 {
        (self.spec.noise_rms.powi(2) + self.spec.count.powi(2) / 12.0).sqrt()
    }

    /// True positions at the sample instants [m] (sample i reflects commands 0..i−1).
    pub fn run(&self, cmd: &[f64], dt_s: f64, inj: &[Injection]) -> Vec<f64> {
        match &self.plant {
            Plant::Dfm(d) => d.run(cmd, dt_s, inj),
            Plant::Line(l) => l.run(cmd, dt_s, inj),
        }
    }
}
