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
use flexstage_msgs::{ActuatorCommand, PoseStamped, SensorReadings, TaskCommand};
use flexstage_rosbag::qos::Reliability;
use flexstage_rosbag::{BagError, BagWriter, WriterOptions};

use crate::messages::header;
use crate::pose_axes::{parse_axes, to_pose, Axis};

/// The pose axis a recorded `pose_<axis>` signal is (the planar catalogue's `theta` is θz).
fn pose_axis(name: &str) -> Option<Axis> {
    let a = name.strip_prefix("pose_")?;
    let a = if a == "theta" { "theta_z" } else { a };
    parse_axes(&[a.to_string()]).ok().map(|v| v[0])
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
    let of = |kind: ChannelKind, pose: bool| -> Vec<usize> {
        let chans = ts.channels.iter().enumerate();
        chans
            .filter(|(_, c)| c.kind == kind && pose_axis(&c.name).is_some() == pose)
            .map(|(i, _)| i)
            .collect()
    };
    let (cmd, meas) = (
        of(ChannelKind::Command, false),
        of(ChannelKind::Measurement, false),
    );
    let pose = of(ChannelKind::Measurement, true);
    let axes: Vec<Axis> = pose
        .iter()
        .filter_map(|&i| pose_axis(&ts.channels[i].name))
        .collect();
    let depth = 1000;
    let t_cmd = (!cmd.is_empty())
        .then(|| {
            bag.add_topic::<ActuatorCommand>(
                &format!("{ns}/actuator_command"),
                Reliability::Reliable,
                depth,
            )
        })
        .transpose();
    let t_meas = (!meas.is_empty())
        .then(|| {
            bag.add_topic::<SensorReadings>(
                &format!("{ns}/sensors"),
                Reliability::BestEffort,
                depth,
            )
        })
        .transpose();
    let t_pose = (!pose.is_empty())
        .then(|| {
            bag.add_topic::<PoseStamped>(&format!("{ns}/pose"), Reliability::BestEffort, depth)
        })
        .transpose();
    let all = bag.add_topic::<TaskCommand>(
        &format!("{ns}/{node}/recorder"),
        Reliability::Reliable,
        depth,
    );
    let (t_cmd, t_meas, t_pose, all) = match (t_cmd, t_meas, t_pose, all) {
        (Ok(a), Ok(b), Ok(c), Ok(d)) => (a, b, c, d),
        (a, b, c, d) => {
            let e = [a.err(), b.err(), c.err(), d.err()]
                .into_iter()
                .flatten()
                .next();
            return Err(e.map_or("adding topics".into(), |e| e.to_string()));
        }
    };
    let names = |idx: &[usize]| -> Vec<String> {
        idx.iter().map(|&i| ts.channels[i].name.clone()).collect()
    };
    let (cmd_names, meas_names) = (names(&cmd), names(&meas));
    let all_names: Vec<String> = ts
        .channels
        .iter()
        .map(|c| format!("{}:{}", c.kind.prefix(), c.name))
        .collect();
    let frame = format!("{}/{node}", ns.trim_start_matches('/'));
    for (k, &t) in ts.time.iter().enumerate() {
        let values =
            |idx: &[usize]| -> Vec<f64> { idx.iter().map(|&i| ts.channels[i].values[k]).collect() };
        // Log time = the sample's time, as the node set's bags on simulated time have it.
        let ns_t = (t.max(0.0) * 1e9).round() as u64;
        let h = header(t, &frame);
        let put = |r: Result<(), BagError>| r.map_err(|e| e.to_string());
        if let Some(id) = t_cmd {
            let m = ActuatorCommand {
                header: h.clone(),
                name: cmd_names.clone(),
                setpoint: values(&cmd),
            };
            put(bag.write(id, ns_t, &m))?;
        }
        if let Some(id) = t_meas {
            let m = SensorReadings {
                header: h.clone(),
                name: meas_names.clone(),
                value: values(&meas),
            };
            put(bag.write(id, ns_t, &m))?;
        }
        if let Some(id) = t_pose {
            let m = PoseStamped {
                header: h.clone(),
                pose: to_pose(&axes, &values(&pose)),
            };
            put(bag.write(id, ns_t, &m))?;
        }
        let every: Vec<usize> = (0..ts.channels.len()).collect();
        let m = TaskCommand {
            header: h,
            axis: all_names.clone(),
            value: values(&every),
        };
        put(bag.write(all, ns_t, &m))?;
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
