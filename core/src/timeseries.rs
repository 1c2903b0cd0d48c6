//! A recorded run as typed, uniformly named time series: the common input of `analyse` and
//! `discover`, whatever the source (a rosbag2/MCAP bag, a lab CSV, an in-process run).
//!
//! Channel names follow the CSV convention of docs/discovery.md: `cmd:<actuator>` for what drove the
//! stage, `meas:<sensor>` for what was measured, `aux:<name>` for anything else. Names match
//! the URDF/params (joint names, sensor ids). Values are SI (the unit string says which SI
//! unit, e.g. `m`, `rad`, `V`, `Pa`); converting from µm, bar, … happens at the edges.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// What a channel is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ChannelKind {
    /// What drove the stage (actuator command, set-point).
    Command,
    /// What a sensor measured.
    Measurement,
    /// Anything else (temperature, controller state, …).
    Aux,
}

impl ChannelKind {
    /// The CSV/channel prefix: `cmd`, `meas`, `aux`.
    pub fn prefix(self) -> &'static str {
        match self {
            ChannelKind::Command => "cmd",
            ChannelKind::Measurement => "meas",
            ChannelKind::Aux => "aux",
        }
    }
}

/// One channel, sampled at the series' time stamps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Channel {
    /// Command, measurement or auxiliary.
    pub kind: ChannelKind,
    /// Name without prefix, matching the URDF/params (e.g. `ppca_1`, `probe_2`).
    pub name: String,
    /// SI unit of `values` (e.g. `m`, `rad`, `V`, `A`, `Pa`, `N`).
    pub unit: String,
    /// Samples, one per time stamp [unit].
    pub values: Vec<f64>,
}

/// Samples of several channels on one common time base.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TimeSeries {
    /// Sample times, strictly increasing [s].
    pub time: Vec<f64>,
    /// Channels, each with `time.len()` values.
    pub channels: Vec<Channel>,
}

/// A series that cannot be used, naming the place.
#[derive(Debug, Error, PartialEq)]
pub enum SeriesError {
    /// Channel length differs from the time base.
    #[error("channel {channel}: {got} samples, the time base has {want}")]
    Length {
        /// `prefix:name` of the channel.
        channel: String,
        /// Its sample count.
        got: usize,
        /// The time base's sample count.
        want: usize,
    },
    /// Time not strictly increasing or not finite.
    #[error("time sample {index}: {value} s is not finite or not after the previous sample")]
    Time {
        /// Sample index.
        index: usize,
        /// The offending value [s].
        value: f64,
    },
    /// A non-finite value in a channel.
    #[error("channel {channel}, sample {index}: value {value} is not finite")]
    Value {
        /// `prefix:name` of the channel.
        channel: String,
        /// Sample index.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// Two channels with the same kind and name.
    #[error("channel {0} appears twice")]
    Duplicate(String),
}

impl Channel {
    /// `prefix:name`, as in the CSV header.
    pub fn key(&self) -> String {
        format!("{}:{}", self.kind.prefix(), self.name)
    }
}

impl TimeSeries {
    /// Checks lengths, time monotonicity, finiteness and unique names.
    pub fn validate(&self) -> Result<(), SeriesError> {
        let mut prev = f64::NEG_INFINITY;
        for (index, &t) in self.time.iter().enumerate() {
            if !t.is_finite() || t <= prev {
                return Err(SeriesError::Time { index, value: t });
            }
            prev = t;
        }
        for (i, c) in self.channels.iter().enumerate() {
            if c.values.len() != self.time.len() {
                return Err(SeriesError::Length {
                    channel: c.key(),
                    got: c.values.len(),
                    want: self.time.len(),
                });
            }
            if let Some((index, &value)) = c.values.iter().enumerate().find(|(_, v)| !v.is_finite())
            {
                return Err(SeriesError::Value {
                    channel: c.key(),
                    index,
                    value,
                });
            }
            if self.channels[..i]
                .iter()
                .any(|o| o.kind == c.kind && o.name == c.name)
            {
                return Err(SeriesError::Duplicate(c.key()));
            }
        }
        Ok(())
    }

    /// The channel of this kind and name.
    pub fn get(&self, kind: ChannelKind, name: &str) -> Option<&Channel> {
        self.channels
            .iter()
            .find(|c| c.kind == kind && c.name == name)
    }

    /// All channels of one kind, in order.
    pub fn of_kind(&self, kind: ChannelKind) -> impl Iterator<Item = &Channel> {
        self.channels.iter().filter(move |c| c.kind == kind)
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// No samples.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// Index of the first sample at or after `fraction` of the duration (0..=1): the
    /// train/held-out split of `discover --train 0..0.6`.
    pub fn split_index(&self, fraction: f64) -> usize {
        match (self.time.first(), self.time.last()) {
            (Some(&t0), Some(&t1)) => {
                let t = t0 + fraction.clamp(0.0, 1.0) * (t1 - t0);
                self.time.partition_point(|&s| s < t)
            }
            _ => 0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn series() -> TimeSeries {
        TimeSeries {
            time: vec![0.0, 0.1, 0.2, 0.3, 0.4],
            channels: vec![
                Channel {
                    kind: ChannelKind::Command,
                    name: "ppca_1".into(),
                    unit: "m".into(),
                    values: vec![0.0; 5],
                },
                Channel {
                    kind: ChannelKind::Measurement,
                    name: "probe_1".into(),
                    unit: "m".into(),
                    values: vec![1e-6; 5],
                },
            ],
        }
    }

    #[test]
    fn valid_series_passes_and_splits_by_time() {
        let s = series();
        assert_eq!(s.validate(), Ok(()));
        assert_eq!(s.split_index(0.6), 3); // 0.24 s → first sample at or after is 0.3 s
        assert_eq!(s.split_index(0.0), 0);
        assert_eq!(s.split_index(1.0), 4);
        assert_eq!(
            s.get(ChannelKind::Measurement, "probe_1").unwrap().key(),
            "meas:probe_1"
        );
    }

    #[test]
    fn bad_series_name_the_place() {
        let mut s = series();
        s.channels[1].values[3] = f64::NAN;
        assert!(matches!(
            s.validate(),
            Err(SeriesError::Value { index: 3, .. })
        ));
        let mut s = series();
        s.time[2] = 0.1;
        assert_eq!(
            s.validate(),
            Err(SeriesError::Time {
                index: 2,
                value: 0.1
            })
        );
        let mut s = series();
        s.channels[0].values.pop();
        assert!(matches!(
            s.validate(),
            Err(SeriesError::Length {
                got: 4,
                want: 5,
                ..
            })
        ));
        let mut s = series();
        let dup = s.channels[0].clone();
        s.channels.push(dup);
        assert_eq!(
            s.validate(),
            Err(SeriesError::Duplicate("cmd:ppca_1".into()))
        );
    }
}
