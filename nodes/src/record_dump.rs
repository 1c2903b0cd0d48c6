//! A data recorder's record written as a rosbag2 bag shaped like a recording of the node set
//! itself, so that `flexstage discover --data <bag>` and `flexstage analyse` read it as they read
//! a bag of the live topics: the recorded actuator commands on `<ns>/actuator_command`, the
//! sensor readings on `<ns>/sensors`, the pose on `<ns>/pose`, each at the sample's time, and
//! every recorded signal (auxiliary ones too) by name on `<ns>/<node>/recorder`
//! (flexstage_msgs/TaskCommand, read back as `aux:task.<name>`), so nothing of the record is
//! left out.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use flexstage_core::timeseries::{ChannelKind, TimeSeries};
use flexstage_msgs::{ActuatorCommand, PoseStamped, RosMessage, SensorReadings, TaskCommand};
use flexstage_rosbag::qos::Reliability;
use flexstage_rosbag::{BagError, BagWriter, TopicId, WriterOptions};

use crate::messages::header;
use crate::pose_axes::{parse_axes, to_pose, Axis};

/// The pose axis a recorded `pose_<axis>` signal is (the planar catalogue's `theta` is θz).
fn pose_axis(name: &str) -> Option<Axis> {
    let a = name.strip_prefix("pose_")?;
    let a = if a == "theta" { "theta_z" } else { a };
    parse_axes(&[a.to_string()]).ok().map(|v| v[0])
}

/// One bag topic of the dump and the channels of the record it carries.
struct Stream {
    topic: TopicId,
    channels: Vec<usize>,
    names: Vec<String>,
}

/// The dump's topics in `bag`, each with its channels of `ts`; the node-set topics only where
/// the record has channels for them.
struct Streams {
    actuator_command: Option<Stream>,
    sensors: Option<Stream>,
    pose: Option<(Stream, Vec<Axis>)>,
    every: Stream,
}

/// Topics of the dump are kept like the node set's topics (keep-last depth).
const DEPTH: u32 = 1000;

/// `topic` of type `M` carrying `channels` of `ts` (their names), if there are any.
fn stream<M: RosMessage>(
    bag: &mut BagWriter,
    topic: &str,
    reliability: Reliability,
    ts: &TimeSeries,
    channels: Vec<usize>,
) -> Result<Option<Stream>, BagError> {
    if channels.is_empty() {
        return Ok(None);
    }
    Ok(Some(Stream {
        topic: bag.add_topic::<M>(topic, reliability, DEPTH)?,
        names: channels
            .iter()
            .map(|&i| ts.channels[i].name.clone())
            .collect(),
        channels,
    }))
}

impl Streams {
    fn add(bag: &mut BagWriter, ns: &str, node: &str, ts: &TimeSeries) -> Result<Self, BagError> {
        let of = |kind: ChannelKind, pose: bool| -> Vec<usize> {
            let chans = ts.channels.iter().enumerate();
            chans
                .filter(|(_, c)| c.kind == kind && pose_axis(&c.name).is_some() == pose)
                .map(|(i, _)| i)
                .collect()
        };
        let (best_effort, reliable) = (Reliability::BestEffort, Reliability::Reliable);
        let cmd = of(ChannelKind::Command, false);
        let actuator_command =
            stream::<ActuatorCommand>(bag, &format!("{ns}/actuator_command"), reliable, ts, cmd)?;
        let meas = of(ChannelKind::Measurement, false);
        let sensors =
            stream::<SensorReadings>(bag, &format!("{ns}/sensors"), best_effort, ts, meas)?;
        let pose_ch = of(ChannelKind::Measurement, true);
        let pose = stream::<PoseStamped>(bag, &format!("{ns}/pose"), best_effort, ts, pose_ch)?
            .map(|s| {
                let axes = s.names.iter().filter_map(|n| pose_axis(n)).collect();
                (s, axes)
            });
        let all = (0..ts.channels.len()).collect();
        let topic = format!("{ns}/{node}/recorder");
        let mut every =
            stream::<TaskCommand>(bag, &topic, reliable, ts, all)?.ok_or_else(|| {
                BagError::Message {
                    topic: topic.clone(),
                    message: "the record has no signals".into(),
                }
            })?;
        every.names = ts
            .channels
            .iter()
            .map(|c| format!("{}:{}", c.kind.prefix(), c.name))
            .collect();
        Ok(Streams {
            actuator_command,
            sensors,
            pose,
            every,
        })
    }

    /// Write sample `k` of `ts` on every stream, at its time.
    fn write(
        &self,
        bag: &mut BagWriter,
        ts: &TimeSeries,
        k: usize,
        frame: &str,
    ) -> Result<(), BagError> {
        let values = |s: &Stream| -> Vec<f64> {
            s.channels
                .iter()
                .map(|&i| ts.channels[i].values[k])
                .collect()
        };
        let t = ts.time[k];
        // Log time = the sample's time, as the node set's bags on simulated time have it.
        let log_ns = (t.max(0.0) * 1e9).round() as u64;
        let h = header(t, frame);
        if let Some(s) = &self.actuator_command {
            let m = ActuatorCommand {
                header: h.clone(),
                name: s.names.clone(),
                setpoint: values(s),
            };
            bag.write(s.topic, log_ns, &m)?;
        }
        if let Some(s) = &self.sensors {
            let m = SensorReadings {
                header: h.clone(),
                name: s.names.clone(),
                value: values(s),
            };
            bag.write(s.topic, log_ns, &m)?;
        }
        if let Some((s, axes)) = &self.pose {
            let m = PoseStamped {
                header: h.clone(),
                pose: to_pose(axes, &values(s)),
            };
            bag.write(s.topic, log_ns, &m)?;
        }
        let e = &self.every;
        let m = TaskCommand {
            header: h,
            axis: e.names.clone(),
            value: values(e),
        };
        bag.write(e.topic, log_ns, &m)
    }
}

/// Write `ts` (a data recorder's dump, times [s]) as the bag directory `dir` (must not
/// exist) for the node `<ns>/<node>`, with `custom` in metadata.yaml's custom data.
pub fn write_bag(
    dir: &Path,
    ns: &str,
    node: &str,
    ts: &TimeSeries,
    custom: &BTreeMap<String, String>,
) -> Result<PathBuf, String> {
    let ns = ns.trim_end_matches('/');
    let opts = WriterOptions {
        provenance: custom.clone(),
        ..Default::default()
    };
    let mut bag = BagWriter::create(dir, opts).map_err(|e| e.to_string())?;
    let streams = Streams::add(&mut bag, ns, node, ts).map_err(|e| e.to_string())?;
    let frame = format!("{}/{node}", ns.trim_start_matches('/'));
    for k in 0..ts.time.len() {
        streams
            .write(&mut bag, ts, k, &frame)
            .map_err(|e| e.to_string())?;
    }
    bag.finish().map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pose_signals_name_their_axis() {
        assert_eq!(pose_axis("pose_theta"), Some(Axis::Yaw));
        assert_eq!(pose_axis("pose_x"), Some(Axis::X));
        assert_eq!(pose_axis("probe_1"), None);
        assert_eq!(pose_axis("pose_q"), None);
    }
}
