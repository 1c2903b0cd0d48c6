//! The data recorder configured by parameters (a node's `recorder.*`): which of the node's
//! recordable signals, how many points, the trigger, and where to dump. The node offers a
//! catalogue of what it can record; [`RecorderParams::build`] picks from it by name. The
//! default signal list is never empty (an empty list has no ROS parameter type of its own);
//! `enabled` switches the recorder on.

use serde::{Deserialize, Serialize};

use super::{DataRecorder, RecorderError, Signal, Trigger, MAX_POINTS};

/// `recorder.*` parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RecorderParams {
    /// Record (a change of any field but `dump_path` re-arms).
    pub enabled: bool,
    /// Names of the signals to record, from the node's catalogue.
    pub signals: Vec<String>,
    /// Samples in one record (1..=262 144) [-].
    pub points: u32,
    /// Samples of the record kept from before the trigger (< points) [-].
    pub pre_trigger: u32,
    /// "none" (rolling), "wave" (the wave generator's cycle start), "step" or "threshold".
    pub trigger: String,
    /// Signal the step or threshold trigger watches (one of `signals`).
    pub trigger_signal: String,
    /// Step trigger: smallest change between two samples; threshold trigger: the level
    /// [the signal's unit].
    pub trigger_level: f64,
    /// Threshold trigger: an upward crossing (else downward).
    pub trigger_rising: bool,
    /// Set to a file path to write the record there as CSV (`flexstage discover --data`);
    /// each new value writes once. Empty = no dump.
    pub dump_path: String,
}

impl Default for RecorderParams {
    fn default() -> Self {
        RecorderParams {
            enabled: false,
            signals: ["setpoint", "pose"]
                .iter()
                .flat_map(|g| ["x", "y", "theta"].map(|a| format!("{g}_{a}")))
                .chain((1..=3).map(|i| format!("ppca_{i}")))
                .chain((1..=3).map(|i| format!("probe_{i}")))
                .collect(),
            points: 1240,
            pre_trigger: 0,
            trigger: "none".into(),
            trigger_signal: String::new(),
            trigger_level: 0.0,
            trigger_rising: true,
            dump_path: String::new(),
        }
    }
}

impl RecorderParams {
    /// Whether the recorder is on.
    pub fn is_on(&self) -> bool {
        self.enabled
    }

    /// Everything but the dump path (a change of it re-arms the recorder).
    pub fn same_record(&self, other: &RecorderParams) -> bool {
        RecorderParams {
            dump_path: String::new(),
            ..self.clone()
        } == RecorderParams {
            dump_path: String::new(),
            ..other.clone()
        }
    }

    /// The recorder these parameters ask for, its signals picked by name from `catalogue`
    /// (None when off); the message names the parameter.
    pub fn build(&self, catalogue: &[Signal]) -> Result<Option<DataRecorder>, RecorderError> {
        if !self.is_on() {
            return Ok(None);
        }
        let index_of = |name: &str, field: &str| {
            catalogue
                .iter()
                .position(|s| s.name == name)
                .ok_or_else(|| {
                    let names: Vec<&str> = catalogue.iter().map(|s| s.name.as_str()).collect();
                    RecorderError::config(
                        &format!("recorder.{field}"),
                        format!("{name:?}"),
                        format!("is not a recordable signal ({})", names.join(", ")),
                    )
                })
        };
        let mut signals = Vec::with_capacity(self.signals.len().min(catalogue.len()));
        for n in &self.signals {
            signals.push(catalogue[index_of(n, "signals")?].clone());
        }
        let watched = || -> Result<usize, RecorderError> {
            index_of(&self.trigger_signal, "trigger_signal")?;
            Ok(self
                .signals
                .iter()
                .position(|n| *n == self.trigger_signal)
                .ok_or_else(|| {
                    RecorderError::config(
                        "recorder.trigger_signal",
                        format!("{:?}", self.trigger_signal),
                        "must be one of recorder.signals",
                    )
                })?)
        };
        let trigger = match self.trigger.as_str() {
            "none" => Trigger::None,
            "wave" => Trigger::external(),
            "step" => Trigger::Step {
                signal: watched()?,
                min_step: self.trigger_level,
            },
            "threshold" => Trigger::Threshold {
                signal: watched()?,
                level: self.trigger_level,
                rising: self.trigger_rising,
            },
            other => {
                return Err(RecorderError::config(
                    "recorder.trigger",
                    format!("{other:?}"),
                    "must be none, wave, step or threshold",
                ))
            }
        };
        if self.points as usize > MAX_POINTS {
            return Err(RecorderError::config(
                "recorder.points",
                self.points.to_string(),
                format!("must be in 1..={MAX_POINTS}"),
            ));
        }
        DataRecorder::new(
            signals,
            self.points as usize,
            self.pre_trigger as usize,
            trigger,
        )
        .map(Some)
    }
}
