//! Validation of a model on a record it was not fitted on: the replay's residual RMS per
//! sensor over the whole record and, for a closed-loop axis, the relative drive-force error
//! ‖τ_meas − τ_sim‖/‖τ_meas‖ with τ = g_τ·ν (the closed-loop counterpart of the published
//! inverse-model error, which is computed from the measured, filtered acceleration instead of
//! a replay; both say how much of the drive force the model does not explain).

use crate::discovery::data::Prepared;
use crate::discovery::diagnostics::rms;
use crate::discovery::model::ReplayModel;
use crate::discovery::simulate::simulate;
use crate::discovery::DiscoveryError;
use crate::timeseries::TimeSeries;

/// Residual of one sensor over a whole record.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorScore {
    /// Sensor name.
    pub sensor: String,
    /// SI unit of the reading.
    pub unit: String,
    /// RMS of measured − replayed [unit].
    pub rms: f64,
}

/// How well a model replays a record.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayScore {
    /// Per sensor, in model order.
    pub sensors: Vec<SensorScore>,
    /// Closed-loop axis only: RMS of the measured − replayed position [m].
    pub position_rms_m: Option<f64>,
    /// Closed-loop axis only: ‖ν_meas − ν_sim‖/‖ν_meas‖ of the controller output, which is the
    /// relative drive-force error since τ = g_τ·ν [-].
    pub relative_force_error: Option<f64>,
}

/// Replay `model` with its own effects over the whole of `ts` and score it.
pub fn replay_score(model: &ReplayModel, ts: &TimeSeries) -> Result<ReplayScore, DiscoveryError> {
    model.validate()?;
    let data = Prepared::new(model, ts, (0.0, 0.5))?;
    let sim = simulate(model, &model.effects, &data.sig).ok_or_else(|| DiscoveryError::Model {
        model: model.id.clone(),
        what: "the model with its effects cannot be simulated on this record".into(),
    })?;
    let res: Vec<Vec<f64>> = data
        .meas
        .iter()
        .zip(&sim.meas)
        .map(|(m, s)| m.iter().zip(s).map(|(a, b)| a - b).collect())
        .collect();
    let sensors = model
        .sensors
        .iter()
        .zip(&res)
        .map(|(s, r)| SensorScore {
            sensor: s.name.clone(),
            unit: s.unit.clone(),
            rms: rms(r),
        })
        .collect();
    let relative_force_error = model.closed_loop.as_ref().and_then(|_| {
        let c = model.sensor_index(&model.actuators[0].name)?;
        let den = rms(&data.meas[c]);
        (den > 0.0).then(|| rms(&res[c]) / den)
    });
    // The measured position is the last loop-input row ([`super::ClosedLoopSpec::loop_inputs`]).
    let position_rms_m = model.closed_loop.as_ref().and_then(|_| {
        let q = data.sig.cmd.last()?;
        let d: Vec<f64> = q
            .iter()
            .zip(sim.actuator.first()?)
            .map(|(a, b)| a - b)
            .collect();
        Some(rms(&d))
    });
    Ok(ReplayScore {
        sensors,
        position_rms_m,
        relative_force_error,
    })
}
