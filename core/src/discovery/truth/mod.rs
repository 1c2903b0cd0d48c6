//! Independent truth for the evaluation of `discover`: hidden-effect records made by code that
//! shares nothing with the replay (no call into [`super::simulate`], [`super::filters`] or
//! [`super::generator`]). Each model id has a continuous-time simulator of its hardware
//! ([`plant`]): the DFM/VCM drive chain and mechanics, the PPCA servo line, the APA and the
//! hydraulic leg, with the nominal parameters read by the same loaders the nominal model uses,
//! integrated by RK4 in substeps with each command held over its sample interval as a DAQ
//! holds it, and the sensor sampled at the sample instants (sample i reads the state at t_i,
//! which reflects commands 0..i−1). Hidden effects are injected physically ([`inject`]) and
//! labelled with the library id and component `discover` should name ([`draw`]).
//! docs/discovery_evaluation.md describes each simulator and injection.

pub mod dfm;
pub mod draw;
pub mod excite;
pub mod inject;
pub mod line;
pub mod plant;
pub mod preisach;
pub mod rk4;
pub mod sensor;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::generator::{Generated, MIN_VISIBILITY};
use super::nominal::{build, StageFiles};
use super::select::Options;
use super::DiscoveryError;
use crate::timeseries::{Channel, ChannelKind, TimeSeries};
use inject::Injection;
use plant::TruthPlant;
use sensor::SensorSpec;

/// Sample interval of the truth records [s] (1 kHz, as the replay-truth generator's).
pub const DT_S: f64 = 1e-3;
/// Duration of the truth records [s].
pub const DURATION_S: f64 = 10.0;

fn model_err(id: &str, what: impl std::fmt::Display) -> DiscoveryError {
    DiscoveryError::Model {
        model: id.into(),
        what: what.to_string(),
    }
}

/// Commands of one excitation `kind` [cmd unit]: the shape scaled to the model's amplitude
/// (unipolar drives about 1.2 × the amplitude, so the command stays positive).
pub fn commands(plant: &TruthPlant, kind: &str, n: usize, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let (x_amp, unipolar) = plant.amplitude;
    let u_amp = x_amp / plant.gain();
    let centre = if unipolar { 1.2 * u_amp } else { 0.0 };
    excite::shapes(kind, 1, n, DT_S, rng)
        .remove(0)
        .iter()
        .map(|s| centre + u_amp * s)
        .collect()
}

/// Noise-free sensor reading of the plant under `inj`.
fn noise_free(plant: &TruthPlant, cmd: &[f64], inj: &[Injection]) -> Vec<f64> {
    let x = plant.run(cmd, DT_S, inj);
    let quiet = SensorSpec {
        noise_rms: 0.0,
        count: 0.0,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    sensor::read(&x, DT_S, quiet, inj, &mut rng)
}

/// How visible the injections `with` are over `base` (smaller of the training and held-out
/// parts' RMS difference over the noise RMS) [-].
fn visibility(plant: &TruthPlant, cmd: &[f64], base: &[Injection], with: &[Injection]) -> f64 {
    let (a, b) = (noise_free(plant, cmd, base), noise_free(plant, cmd, with));
    let n = a.len();
    let cut = ((n as f64 * Options::default().train.1) as usize).clamp(1, n - 1);
    let part = |r: std::ops::Range<usize>| {
        let len = r.len().max(1) as f64;
        (r.map(|i| (a[i] - b[i]).powi(2)).sum::<f64>() / len).sqrt()
    };
    part(0..cut).min(part(cut..n)) / plant.noise_rms().max(1e-300)
}

/// An independent-truth record of `model_id` with the hidden effects `ids` (empty = clean)
/// for `seed`, `n` samples at [`DT_S`]; the nominal model is the one `discover` replays.
pub fn generate(
    files: &StageFiles,
    model_id: &str,
    ids: &[&str],
    seed: u64,
    n: usize,
) -> Result<Generated, DiscoveryError> {
    let model = build(model_id, files)?;
    let plant = TruthPlant::new(model_id, files)
        .map_err(|e| model_err(model_id, e))?
        .for_classes(ids);
    for id in ids {
        if !draw::physical(model_id).contains(id) {
            return Err(model_err(
                model_id,
                format!("no independent truth of {id} on this model"),
            ));
        }
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // An effect under the noise floor cannot be found by any method: redraw its magnitude,
    // and after a few tries the excitation too.
    for _attempt in 0..8 {
        let kind = excite::KINDS[rng.gen_range(0..excite::KINDS.len())];
        let cmd = commands(&plant, kind, n, &mut rng);
        let clean = plant.run(&cmd, DT_S, &[]);
        let (mut inj, mut hidden) = (Vec::new(), Vec::new());
        for id in ids {
            for _ in 0..6 {
                let Some(d) = draw::draw(&plant, id, &cmd, &clean, DT_S, &mut rng) else {
                    break;
                };
                let mut with = inj.clone();
                with.push(d.injection.clone());
                if visibility(&plant, &cmd, &inj, &with) >= MIN_VISIBILITY {
                    inj = with;
                    hidden.push(d.hidden);
                    break;
                }
            }
        }
        if hidden.len() == ids.len() {
            let x = plant.run(&cmd, DT_S, &inj);
            let meas = sensor::read(&x, DT_S, plant.spec, &inj, &mut rng);
            let ts = record(&plant, cmd, meas);
            return Ok(Generated {
                model,
                hidden,
                excitation: kind.into(),
                ts,
            });
        }
    }
    Err(model_err(
        model_id,
        format!("the independent truth cannot hide a visible {ids:?} (seed {seed})"),
    ))
}

/// The record as a lab would write it: `cmd:<actuator> [unit]`, `meas:<sensor> [unit]`.
fn record(plant: &TruthPlant, cmd: Vec<f64>, meas: Vec<f64>) -> TimeSeries {
    TimeSeries {
        time: (0..cmd.len()).map(|i| i as f64 * DT_S).collect(),
        channels: vec![
            Channel {
                kind: ChannelKind::Command,
                name: plant.actuator.0.clone(),
                unit: plant.actuator.1.clone(),
                values: cmd,
            },
            Channel {
                kind: ChannelKind::Measurement,
                name: plant.sensor.0.clone(),
                unit: plant.sensor.1.clone(),
                values: meas,
            },
        ],
    }
}
