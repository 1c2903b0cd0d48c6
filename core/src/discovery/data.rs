//! A recorded [`TimeSeries`] on a model's channel order: the commands as [`Signals`], the
//! measured channels, the auxiliary channels, the noise floors and the train/held-out split.

use std::collections::BTreeMap;

use super::diagnostics::rms;
use super::library::DataStats;
use super::model::ReplayModel;
use super::noise::{estimate, estimate_with, NoiseEstimate};
use super::report::NoiseFloor;
use super::resample::{jitter, to_uniform};
use super::simulate::{Signals, Sim};
use super::DiscoveryError;
use crate::timeseries::{ChannelKind, TimeSeries};

/// A channel's floor is lowered after an accepted cause only where the new estimate is below
/// this fraction of the one in use [-] ([`Prepared::refine_noise`]).
pub const REFINE_RATIO: f64 = 0.5;

/// The data of one discovery run.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// Commands in actuator order.
    pub sig: Signals,
    /// Measured channels in sensor order [sensor unit].
    pub meas: Vec<Vec<f64>>,
    /// Auxiliary channels by name [SI].
    pub aux: BTreeMap<String, Vec<f64>>,
    /// Noise floor per sensor the residuals are judged against [sensor unit]: the data's own
    /// estimate once [`Prepared::set_noise_from_data`] ran, the params' value before.
    pub sigma: Vec<f64>,
    /// The params' noise RMS per sensor [sensor unit] (0 = the params give none).
    pub sigma_params: Vec<f64>,
    /// The noise estimated from the record per sensor (empty before the estimate).
    pub noise: Vec<NoiseEstimate>,
    /// Per sensor, the noise of the reading's own samples when the record was resampled
    /// (None otherwise): what the report gives as the sensor's noise. Linear interpolation
    /// onto the uniform grid averages neighbouring samples, so the resampled record — which
    /// the residuals are judged against — carries less (a planar dump's 40 nm probes read
    /// 18–24 nm after resampling, 36–37 nm on their own samples).
    pub sensor_noise: Vec<Option<NoiseEstimate>>,
    /// What was done to the record or looks wrong in it (resampling, implausible magnitudes).
    pub warnings: Vec<String>,
    /// Training sample range [start, end).
    pub train: (usize, usize),
}

impl Prepared {
    /// Map `ts` onto `model`; `train` is the training fraction range of the duration.
    pub fn new(
        model: &ReplayModel,
        ts: &TimeSeries,
        train: (f64, f64),
    ) -> Result<Self, DiscoveryError> {
        ts.validate()
            .map_err(|e| DiscoveryError::Data(e.to_string()))?;
        let n = ts.len();
        if n < 50 {
            return Err(DiscoveryError::Data(format!(
                "{n} samples; discover needs at least 50"
            )));
        }
        let mut warnings = Vec::new();
        // Jittered sample times (a wall-clock bag) go onto a uniform grid, with a warning.
        let uniform;
        let raw = ts;
        let resampled = jitter(&ts.time) > 0.01;
        let ts = if resampled {
            let (u, note) = to_uniform(ts);
            warnings.push(note);
            uniform = u;
            &uniform
        } else {
            ts
        };
        let sensor_noise = model
            .sensors
            .iter()
            .map(|s| {
                let kind = super::closed_loop::sensor_channel_kind(model, &s.name);
                raw.get(kind, &s.name)
                    .filter(|_| resampled)
                    .map(|c| estimate(&c.values, &c.values))
            })
            .collect();
        let n = ts.len();
        let dt = (ts.time[n - 1] - ts.time[0]) / (n - 1) as f64;
        let get = |kind: ChannelKind, name: &str, unit: &str| -> Result<Vec<f64>, DiscoveryError> {
            let c = ts.get(kind, name).ok_or_else(|| {
                DiscoveryError::Data(format!(
                    "channel {}:{name} missing (model {} needs it)",
                    kind.prefix(),
                    model.id
                ))
            })?;
            if c.unit != unit {
                return Err(DiscoveryError::Data(format!(
                    "channel {}: unit {} where model {} expects {unit}",
                    c.key(),
                    c.unit,
                    model.id
                )));
            }
            Ok(c.values.clone())
        };
        // A command in one of the actuator's other units is rescaled to the model's unit.
        let cmd = model
            .actuators
            .iter()
            .map(|a| {
                let alt = ts
                    .get(ChannelKind::Command, &a.name)
                    .and_then(|c| a.alt_cmd.iter().find(|u| u.unit == c.unit).map(|u| (c, u)));
                match alt {
                    Some((c, u)) => Ok(c.values.iter().map(|v| v * u.gain / a.gain).collect()),
                    None => get(ChannelKind::Command, &a.name, &a.cmd_unit),
                }
            })
            .collect::<Result<Vec<_>, _>>()?;
        let mut cmd = cmd;
        if let Some(cl) = &model.closed_loop {
            cmd.extend(cl.loop_inputs(ts)?);
        }
        let meas = model
            .sensors
            .iter()
            .map(|s| {
                let kind = super::closed_loop::sensor_channel_kind(model, &s.name);
                get(kind, &s.name, &s.unit)
            })
            .collect::<Result<Vec<_>, _>>()?;
        let aux = ts
            .of_kind(ChannelKind::Aux)
            .map(|c| (c.name.clone(), c.values.clone()))
            .collect();
        let (a, b) = train;
        if !(0.0..1.0).contains(&a) || !(b > a && b <= 1.0) {
            return Err(DiscoveryError::Data(format!(
                "--train {a}..{b}: need 0 <= start < end <= 1"
            )));
        }
        let train = (ts.split_index(a), ts.split_index(b));
        if train.1 - train.0 < 20 || n - (train.1 - train.0) < 20 {
            return Err(DiscoveryError::Data(
                "train or held-out part has fewer than 20 samples".into(),
            ));
        }
        let sig = Signals {
            time: ts.time.clone(),
            dt_s: dt,
            cmd,
        };
        let sigma_params: Vec<f64> = model.sensors.iter().map(|s| s.noise_rms).collect();
        Ok(Prepared {
            sig,
            meas,
            aux,
            sigma: sigma_params.clone(),
            sigma_params,
            noise: Vec::new(),
            sensor_noise,
            warnings,
            train,
        })
    }

    /// Estimate each channel's noise from the record ([`super::noise`]; `residual` is the
    /// nominal replay's, `staircase` the scale of a DAC-rounded replay's residual per sensor,
    /// [`super::staircase`]) and judge against it from now on. A channel whose record gives no
    /// estimate (a constant reading) keeps the params' value.
    pub fn set_noise_from_data(&mut self, residual: &[Vec<f64>], staircase: &[Option<f64>]) {
        self.noise = self
            .meas
            .iter()
            .zip(residual)
            .enumerate()
            .map(|(s, (m, r))| estimate_with(m, r, staircase.get(s).copied().flatten()))
            .collect();
        for (s, e) in self.noise.iter().enumerate() {
            self.sigma[s] = if e.rms > 0.0 {
                e.rms
            } else {
                self.sigma_params[s].max(1e-300)
            };
        }
    }

    /// Estimate the floor again on `residual`, the replay with the causes accepted so far
    /// (`after`, named in the warning; `model` names the sensors), and lower a channel's floor
    /// where the new estimate is below [`REFINE_RATIO`] × the one in use. The first estimate takes the nominal replay's
    /// residual, and a model error fast enough to survive third differences (a delay of the
    /// dither, a quantised command) passes for noise there: once its cause is in the model the
    /// floor falls by far more than the estimate's scatter (a delayed dither left a 10 nm LVDT
    /// judged at 234–276 nm). A small fall is the leftover of a cause whose form matches the
    /// physics only in part, not noise: lowering the floor for it would make that leftover
    /// look significant and name causes that are not there.
    pub fn refine_noise(&mut self, model: &ReplayModel, residual: &[Vec<f64>], after: &str) {
        for (s, (m, r)) in self.meas.iter().zip(residual).enumerate() {
            let e = estimate_with(m, r, None);
            if e.rms > 0.0 && e.rms < REFINE_RATIO * self.sigma[s] {
                self.warnings.push(format!(
                    "meas:{}: noise floor {:.3e} from the nominal replay's residual, {:.3e} once {after} is in the model: the first estimate held model error, not noise; judged against the second",
                    model.sensors[s].name, self.sigma[s], e.rms
                ));
                self.sigma[s] = e.rms;
                if let Some(n) = self.noise.get_mut(s) {
                    *n = e;
                }
            }
        }
    }

    /// The noise floors for the report (after [`Prepared::set_noise_from_data`]), with a
    /// finding where the params' sensor model and the record disagree by more than 2 ×: the
    /// sensor's noise on its own samples ([`Prepared::sensor_noise`]) for a resampled record.
    pub fn noise_floors(&self, model: &ReplayModel) -> Vec<NoiseFloor> {
        model
            .sensors
            .iter()
            .enumerate()
            .map(|(s, spec)| {
                let e = self
                    .sensor_noise
                    .get(s)
                    .copied()
                    .flatten()
                    .or_else(|| self.noise.get(s).copied())
                    .unwrap_or(NoiseEstimate { rms: 0.0, lsb: None });
                let p = self.sigma_params[s];
                let finding = (p > 0.0 && e.rms > 0.0 && (e.rms / p > 2.0 || p / e.rms > 2.0))
                    .then(|| {
                        format!(
                            "{}: the record's noise ({:.3e} {u}) is {:.1} × the params' {:.3e} {u}: the sensor is {} than its model says",
                            spec.name,
                            e.rms,
                            e.rms / p,
                            p,
                            if e.rms > p { "noisier" } else { "quieter" },
                            u = spec.unit
                        )
                    });
                NoiseFloor {
                    sensor: spec.name.clone(),
                    params_rms: (p > 0.0).then_some(p),
                    data_rms: e.rms,
                    lsb: e.lsb,
                    used_rms: self.sigma[s],
                    finding,
                }
            })
            .collect()
    }

    /// Warnings about magnitudes no stage of this kind produces (µm values labelled `[m]`),
    /// judged against the nominal replay `sim` of the same commands.
    pub fn check_magnitudes(&mut self, model: &ReplayModel, sim: &[Vec<f64>]) {
        let peak = |x: &[f64]| x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let rms = |x: &[f64]| (x.iter().map(|v| v * v).sum::<f64>() / x.len().max(1) as f64).sqrt();
        for (s, spec) in model.sensors.iter().enumerate() {
            let m = &self.meas[s];
            // A precision stage moves by well under a metre, and turns by well under a radian.
            if peak(m) > 1.0 && (spec.unit == "m" || spec.unit == "rad") {
                self.warnings.push(format!(
                    "meas:{} reaches {:.3e} {}: implausible for this stage (a value in µm or mm labelled [{}]?)",
                    spec.name,
                    peak(m),
                    spec.unit,
                    spec.unit
                ));
            }
            let (rm, rs) = (rms(m), rms(&sim[s]));
            if rs > 0.0 && rm > 0.0 && (rm / rs > 100.0 || rs / rm > 100.0) {
                self.warnings.push(format!(
                    "meas:{}: the measured RMS {:.3e} {} is {:.3e} × what the nominal model predicts for the recorded commands: check the units of the command and measured channels",
                    spec.name,
                    rm,
                    spec.unit,
                    rm / rs
                ));
            }
        }
        for (a, spec) in model.actuators.iter().enumerate() {
            let x = peak(&self.sig.cmd[a]) * spec.gain.abs();
            if x > 1.0 {
                self.warnings.push(format!(
                    "cmd:{} asks for {:.3e} m of actuator displacement: implausible (check its unit, {})",
                    spec.name, x, spec.cmd_unit
                ));
            }
        }
    }
}

// Here, not in library.rs: the library reads data statistics and knows nothing of how a
// record is prepared (library → data would close an import cycle through the replay).
impl<'a> DataStats<'a> {
    /// The library's view of the training part of `data` with the replay `sim` and its `residual` (per sensor).
    pub fn of_training(data: &'a Prepared, sim: &'a Sim, residual: &'a [Vec<f64>]) -> Self {
        let (a, b) = data.train;
        DataStats {
            dt_s: data.sig.dt_s,
            duration_s: data.sig.time[b - 1] - data.sig.time[a],
            cmd: data.sig.cmd.iter().map(|c| &c[a..b]).collect(),
            actuator: sim.actuator.iter().map(|c| &c[a..b]).collect(),
            residual: residual.iter().map(|c| &c[a..b]).collect(),
            meas_rms: data.meas.iter().map(|m| rms(&m[a..b])).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, Normal};

    const NOMINAL: &str = include_str!("../../../data/emps/emps_nominal.yaml");

    /// One channel: a slow sine with white noise of RMS `sigma` [m], judged against `floor`.
    fn one_channel(sigma: f64, floor: f64) -> (Prepared, Vec<Vec<f64>>) {
        let n = 20_000;
        let mut rng = ChaCha8Rng::seed_from_u64(13);
        let d = Normal::new(0.0, sigma).unwrap();
        let noise: Vec<f64> = (0..n).map(|_| d.sample(&mut rng)).collect();
        let meas: Vec<f64> = (0..n)
            .map(|i| 1e-3 * (i as f64 * 1e-3).sin() + noise[i])
            .collect();
        let p = Prepared {
            sig: Signals {
                time: (0..n).map(|i| i as f64 * 1e-3).collect(),
                dt_s: 1e-3,
                cmd: vec![vec![0.0; n]],
            },
            meas: vec![meas],
            aux: BTreeMap::new(),
            sigma: vec![floor],
            sigma_params: vec![0.0],
            noise: vec![NoiseEstimate {
                rms: floor,
                lsb: None,
            }],
            sensor_noise: vec![None],
            warnings: Vec::new(),
            train: (0, n / 2),
        };
        (p, vec![noise])
    }

    /// A floor 25 × the noise (the nominal replay's residual held model error) is lowered to
    /// the noise within 5 % once a cause is in, with a warning naming the channel; one 1.5 ×
    /// the noise (a small fall: the leftover of a cause that fits in part) is kept.
    #[test]
    fn a_floor_is_lowered_only_where_the_new_estimate_is_under_half_of_it() {
        let model = ReplayModel::from_yaml(NOMINAL, "emps_nominal.yaml").unwrap();
        let sigma = 2e-7;
        let (mut p, residual) = one_channel(sigma, 25.0 * sigma);
        p.refine_noise(&model, &residual, "friction");
        assert!((p.sigma[0] / sigma - 1.0).abs() < 0.05, "{:e}", p.sigma[0]);
        assert_eq!(p.noise[0].rms, p.sigma[0]);
        assert_eq!(p.warnings.len(), 1);
        let name = &model.sensors[0].name;
        assert!(
            p.warnings[0].contains(&format!("meas:{name}")) && p.warnings[0].contains("friction"),
            "{}",
            p.warnings[0]
        );
        let (mut p, residual) = one_channel(sigma, 1.5 * sigma);
        p.refine_noise(&model, &residual, "friction");
        assert_eq!(p.sigma[0], 1.5 * sigma);
        assert!(p.warnings.is_empty(), "{:?}", p.warnings);
    }
}
