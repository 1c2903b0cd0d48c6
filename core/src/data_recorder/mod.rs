//! Data recorder, as digital piezo controllers offer it: chosen signals sampled at the servo
//! rate into a ring buffer of N points, with a trigger (an external event such as a wave
//! start, a step of a signal, a threshold crossing) and a pre-trigger part; dumped as a
//! [`TimeSeries`] whose channels follow the `cmd:`/`meas:`/`aux:` convention, so the dump
//! written as CSV (`discovery::csv::write`) is what `flexstage discover` reads.
//!
//! Semantics: while armed, the buffer keeps the last `pre_trigger` samples (all N if there is
//! no trigger: a rolling record). The trigger sample and the samples after it fill the rest;
//! then the record is complete and holds still until re-armed. Samples offered after that
//! are counted, never silently dropped.

pub mod params;
pub mod trigger;

use std::collections::VecDeque;

use thiserror::Error;

pub use params::RecorderParams;
pub use trigger::Trigger;

use crate::timeseries::{Channel, ChannelKind, TimeSeries};

/// Most points in one record (E-727: 262 144).
pub const MAX_POINTS: usize = 262_144;
/// Most signals in one record.
pub const MAX_SIGNALS: usize = 64;

/// Errors of the recorder, naming the place.
#[derive(Debug, Error, PartialEq)]
pub enum RecorderError {
    /// A setting the recorder cannot take.
    #[error("data recorder: {key} = {value} {reason}")]
    Config {
        /// The setting, e.g. `recorder.points`.
        key: String,
        /// Its value as given.
        value: String,
        /// The rule it breaks.
        reason: String,
    },
    /// A sample that cannot be recorded.
    #[error("data recorder sample at t = {t} s: {why}")]
    Sample {
        /// Its time [s].
        t: f64,
        /// Why.
        why: String,
    },
}

impl RecorderError {
    /// A [`RecorderError::Config`].
    pub fn config(key: &str, value: impl Into<String>, reason: impl Into<String>) -> Self {
        RecorderError::Config {
            key: key.into(),
            value: value.into(),
            reason: reason.into(),
        }
    }
}

/// One recorded signal.
#[derive(Debug, Clone, PartialEq)]
pub struct Signal {
    /// cmd (what drives the stage), meas (a sensor) or aux.
    pub kind: ChannelKind,
    /// Name without prefix, e.g. `ppca_1`, `probe_2`, `setpoint_x`.
    pub name: String,
    /// SI unit of its values, e.g. `m`, `rad`.
    pub unit: String,
}

/// Where the record stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    /// Waiting for the trigger (or rolling, with no trigger).
    Armed,
    /// Triggered, filling the post-trigger part.
    Recording,
    /// Full after a trigger; holds still until re-armed.
    Complete,
}

impl State {
    /// The state in words: `armed`, `recording`, `complete`.
    pub fn label(self) -> &'static str {
        match self {
            State::Armed => "armed",
            State::Recording => "recording",
            State::Complete => "complete",
        }
    }
}

/// The recorder.
#[derive(Debug, Clone)]
pub struct DataRecorder {
    signals: Vec<Signal>,
    points: usize,
    pre_trigger: usize,
    trigger: Trigger,
    /// Samples, each `1 + signals` values (time first).
    buf: VecDeque<f64>,
    state: State,
    trigger_time: Option<f64>,
    last: Option<Vec<f64>>,
    /// Samples offered while complete, not recorded [-].
    pub not_recorded: u64,
    /// Samples refused (non-finite, time not increasing) [-].
    pub refused: u64,
}

impl DataRecorder {
    /// Record `signals`, `points` samples (1..=MAX_POINTS), `pre_trigger` of them before the
    /// trigger (< points).
    pub fn new(
        signals: Vec<Signal>,
        points: usize,
        pre_trigger: usize,
        trigger: Trigger,
    ) -> Result<Self, RecorderError> {
        let cfg = |key: &str, value: String, reason: String| {
            Err(RecorderError::config(key, value, reason))
        };
        if signals.is_empty() || signals.len() > MAX_SIGNALS {
            return cfg(
                "recorder.signals",
                format!("{} signals", signals.len()),
                format!("must be 1..={MAX_SIGNALS}"),
            );
        }
        if !(1..=MAX_POINTS).contains(&points) {
            return cfg(
                "recorder.points",
                points.to_string(),
                format!("must be in 1..={MAX_POINTS}"),
            );
        }
        if pre_trigger >= points {
            return cfg(
                "recorder.pre_trigger",
                pre_trigger.to_string(),
                format!("must be below recorder.points = {points}"),
            );
        }
        trigger.check(signals.len())?;
        let mut keys: Vec<String> = signals
            .iter()
            .map(|s| format!("{}:{}", s.kind.prefix(), s.name))
            .collect();
        keys.sort();
        if let Some(w) = keys.windows(2).find(|w| w[0] == w[1]) {
            return cfg("recorder.signals", w[0].clone(), "is chosen twice".into());
        }
        Ok(DataRecorder {
            signals,
            points,
            pre_trigger,
            trigger,
            buf: VecDeque::new(),
            state: State::Armed,
            trigger_time: None,
            last: None,
            not_recorded: 0,
            refused: 0,
        })
    }

    /// The chosen signals.
    pub fn signals(&self) -> &[Signal] {
        &self.signals
    }

    /// Where the record stands.
    pub fn state(&self) -> State {
        self.state
    }

    /// The trigger time [s] with 9 decimals, or `none`.
    pub fn trigger_time_text(&self) -> String {
        self.trigger_time()
            .map_or("none".into(), |t| format!("{t:.9}"))
    }

    /// One line saying what the record of `node` holds, as a dump's header carries it: samples,
    /// the trigger (kind `trigger`, time [s]), state and the counts of samples not taken.
    pub fn summary(&self, node: &str, trigger: &str) -> String {
        format!(
            "flexstage data recorder, {node}: {} samples, trigger {trigger} at t = {} s, state {}, {} samples offered after completion, {} refused",
            self.len(),
            self.trigger_time_text(),
            self.state().label(),
            self.not_recorded,
            self.refused,
        )
    }

    /// Time of the trigger sample [s], once triggered.
    pub fn trigger_time(&self) -> Option<f64> {
        self.trigger_time
    }

    /// Number of samples held.
    pub fn len(&self) -> usize {
        self.buf.len() / (1 + self.signals.len())
    }

    /// Whether nothing is held.
    pub fn is_empty(&self) -> bool {
        self.buf.is_empty()
    }

    /// An external trigger event (e.g. the wave generator's start): the next sample is the
    /// trigger sample if the trigger is external.
    pub fn fire(&mut self) {
        self.trigger.fire();
    }

    /// Empty the buffer and wait for the trigger again.
    pub fn rearm(&mut self) {
        self.buf.clear();
        self.state = State::Armed;
        self.trigger_time = None;
        self.last = None;
        self.trigger.reset();
    }

    /// Offer one servo-period sample: time `t` [s] and one value per signal [its unit].
    pub fn push(&mut self, t: f64, values: &[f64]) -> Result<(), RecorderError> {
        let refuse = |s: &mut Self, why: String| {
            s.refused += 1;
            Err(RecorderError::Sample { t, why })
        };
        if values.len() != self.signals.len() {
            return refuse(
                self,
                format!("{} values for {} signals", values.len(), self.signals.len()),
            );
        }
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return refuse(
                self,
                format!("signal {} is {}", self.signals[i].name, values[i]),
            );
        }
        if !(t.is_finite() && self.last.as_ref().map_or(true, |l| t > l[0])) {
            return refuse(
                self,
                "time is not finite or not after the previous sample".into(),
            );
        }
        if self.state == State::Complete {
            self.not_recorded += 1;
            return Ok(());
        }
        let prev = self.last.as_ref().map(|l| &l[1..]);
        if self.state == State::Armed && self.trigger.hit(prev, values) {
            self.state = State::Recording;
            self.trigger_time = Some(t);
            // Keep only the pre-trigger part of what rolled in while armed.
            let stride = 1 + self.signals.len();
            while self.len() > self.pre_trigger {
                self.buf.drain(..stride);
            }
        }
        let mut row = Vec::with_capacity(1 + values.len());
        row.push(t);
        row.extend_from_slice(values);
        self.buf.extend(row.iter().copied());
        self.last = Some(row);
        self.bound();
        Ok(())
    }

    /// Keep the buffer within its size: while armed, the last `pre_trigger` samples (all
    /// `points` when rolling without a trigger); after a trigger, complete at `points`.
    fn bound(&mut self) {
        let stride = 1 + self.signals.len();
        let keep = match (self.state, self.trigger.is_none()) {
            (State::Armed, true) => self.points,
            (State::Armed, false) => self.pre_trigger,
            _ => self.points,
        };
        while self.len() > keep {
            self.buf.drain(..stride);
        }
        if self.state == State::Recording && self.len() == self.points {
            self.state = State::Complete;
        }
    }

    /// What the buffer holds, oldest first, as a series of the chosen signals.
    pub fn dump(&self) -> TimeSeries {
        let stride = 1 + self.signals.len();
        let n = self.len();
        let col = |j: usize| {
            (0..n)
                .map(|i| self.buf[i * stride + j])
                .collect::<Vec<f64>>()
        };
        TimeSeries {
            time: col(0),
            channels: self
                .signals
                .iter()
                .enumerate()
                .map(|(j, s)| Channel {
                    kind: s.kind,
                    name: s.name.clone(),
                    unit: s.unit.clone(),
                    values: col(j + 1),
                })
                .collect(),
        }
    }
}
