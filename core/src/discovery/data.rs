//! A recorded [`TimeSeries`] on a model's channel order: the commands as [`Signals`], the
//! measured channels, the auxiliary channels, the noise floors and the train/held-out split.

use std::collections::BTreeMap;

use super::model::ReplayModel;
use super::simulate::Signals;
use super::DiscoveryError;
use crate::timeseries::{ChannelKind, TimeSeries};

/// The data of one discovery run.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// Commands in actuator order.
    pub sig: Signals,
    /// Measured channels in sensor order [sensor unit].
    pub meas: Vec<Vec<f64>>,
    /// Auxiliary channels by name [SI].
    pub aux: BTreeMap<String, Vec<f64>>,
    /// Noise floor per sensor [sensor unit] (params, or estimated from the data).
    pub sigma: Vec<f64>,
    /// Whether each σ came from the params (else estimated).
    pub sigma_from_params: Vec<bool>,
    /// Training sample range [start, end).
    pub train: (usize, usize),
}

/// σ from the sample-to-sample differences of a residual, robust (MAD): for white noise on a
/// slowly varying error, diff has σ√2.
pub fn noise_from_differences(r: &[f64]) -> f64 {
    if r.len() < 4 {
        return 0.0;
    }
    let mut d: Vec<f64> = r.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
    d.sort_by(|a, b| a.total_cmp(b));
    d[d.len() / 2] * 1.4826 / std::f64::consts::SQRT_2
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
        let dt = (ts.time[n - 1] - ts.time[0]) / (n - 1) as f64;
        if let Some(i) = (1..n).find(|&i| ((ts.time[i] - ts.time[i - 1]) - dt).abs() > 0.01 * dt) {
            return Err(DiscoveryError::Data(format!(
                "time sample {i}: interval {} s differs from the mean {dt} s by more than 1 % (resample the record uniformly)",
                ts.time[i] - ts.time[i - 1]
            )));
        }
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
        let sigma_from_params: Vec<bool> =
            model.sensors.iter().map(|s| s.noise_rms > 0.0).collect();
        let sigma = model.sensors.iter().map(|s| s.noise_rms).collect();
        Ok(Prepared {
            sig,
            meas,
            aux,
            sigma,
            sigma_from_params,
            train,
        })
    }

    /// Fill in the σ's the params did not give, from the nominal residual's differences.
    pub fn estimate_missing_sigma(&mut self, residual: &[Vec<f64>]) {
        for (s, r) in residual.iter().enumerate() {
            if !self.sigma_from_params[s] {
                self.sigma[s] = noise_from_differences(r).max(1e-300);
            }
        }
    }
}
