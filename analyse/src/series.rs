//! A bag → one [`TimeSeries`] (core::timeseries), the common input of `analyse` and `discover`.
//!
//! Channel naming (the topic's last path segment decides the kind):
//!
//! | topic, type | channels | unit |
//! |---|---|---|
//! | `…/pose` PoseStamped | `meas:x`, `meas:y`, `meas:z`, `meas:theta_x`, `meas:theta_y`, `meas:theta_z` | m, rad |
//! | `…/setpoint` PoseStamped | `cmd:x` … `cmd:theta_z` | m, rad |
//! | other PoseStamped `…/<t>` | `aux:<t>.x` … | m, rad |
//! | JointState | `meas:<joint>` (+ `aux:<joint>.velocity`, `aux:<joint>.effort` if sent) | m (prismatic) or rad (revolute) from the bag's URDF |
//! | ActuatorCommand | `cmd:<actuator>` | m (ppca, leg), V (apa), A (vcm) |
//! | ActuatorState | `aux:<actuator>.output`, `meas:<actuator>.sensor`, `aux:<actuator>.drive`, `aux:<actuator>.status` | m, V, A or N; m; V, A or Pa; – |
//! | SensorReadings | `meas:<sensor>` | Pa (gauge…), m/s² (accel…), else m |
//! | TaskCommand | `aux:task.<axis>` | m, rad |
//!
//! Pose components that are exactly zero on every pose topic (a planar stage's z, θx, θy) are
//! left out. Rotations are the roll–pitch–yaw of the quaternion (REP 103). Clock and
//! diagnostics carry no samples.
//!
//! Times: the header stamp (the sample instant, sim time for a simulated run) unless a
//! topic's stamps are all zero, then the log time; t = 0 at the earliest sample. Samples not
//! after their predecessor are dropped (counted in `warnings`). The time base is the `…/pose`
//! topic (else the topic with the most samples), cut to the span every channel covers;
//! measurements are interpolated linearly, commands held (zero-order hold, as a DAC does).

use std::collections::BTreeMap;

use flexstage_core::timeseries::{Channel, ChannelKind, TimeSeries};
use flexstage_rosbag::{Bag, Decoded};

use crate::AnalyseError;

/// A series and what the conversion dropped.
#[derive(Debug, Clone)]
pub struct BagSeries {
    /// The series (validated).
    pub series: TimeSeries,
    /// Bag time of t = 0 [ns] (log time or stamp, see module doc).
    pub t0_ns: i128,
    /// Conversion warnings (dropped samples, name clashes).
    pub warnings: Vec<String>,
}

struct Track {
    kind: ChannelKind,
    name: String,
    unit: String,
    topic: String,
    samples: Vec<(i128, f64)>,
}

/// Units of an actuator's (command, output, drive) by its name.
/// (command, state output, state drive) units of an actuator, as the node suite publishes
/// them (docs/nodes.md topic tables): PPCA SGS set-point [m]; APA voltage [V] (the state's output
/// and drive are the applied voltage); hexapod leg elongation [m] (output the valve coil
/// current [A], drive the pressure demand [Pa]); VCM coil current [A] (output the force [N]).
fn actuator_units(name: &str) -> (&'static str, &'static str, &'static str) {
    if name.starts_with("vcm") {
        ("A", "N", "A")
    } else if name.starts_with("ppca") {
        ("m", "m", "V")
    } else if name.starts_with("apa") {
        ("V", "V", "V")
    } else if name.starts_with("leg") {
        ("m", "A", "Pa")
    } else {
        ("SI", "SI", "SI")
    }
}

/// Unit of a `SensorReadings` channel from its name: pressure gauges [Pa], accelerometers
/// [m/s²], the rest (probes, LVDTs, strain gauges, encoders) displacement [m].
fn sensor_unit(name: &str) -> &'static str {
    if name.starts_with("gauge") {
        "Pa"
    } else if name.starts_with("accel") {
        "m/s²"
    } else {
        "m"
    }
}

/// Joint units from the provenance URDF: prismatic → m, revolute/continuous → rad.
fn joint_units(bag: &Bag) -> BTreeMap<String, &'static str> {
    let mut out = BTreeMap::new();
    if let Some(urdf) = bag.provenance.get("urdf") {
        if let Ok(doc) = roxmltree::Document::parse(urdf) {
            for j in doc.descendants().filter(|n| n.has_tag_name("joint")) {
                let unit = match j.attribute("type") {
                    Some("prismatic") => "m",
                    Some("revolute") | Some("continuous") => "rad",
                    _ => continue,
                };
                if let Some(n) = j.attribute("name") {
                    out.insert(n.to_string(), unit);
                }
            }
        }
    }
    out
}

const POSE_AXES: [(&str, &str); 6] = [
    ("x", "m"),
    ("y", "m"),
    ("z", "m"),
    ("theta_x", "rad"),
    ("theta_y", "rad"),
    ("theta_z", "rad"),
];

fn pose_values(p: &flexstage_msgs::PoseStamped) -> [f64; 6] {
    let o = p.pose.orientation.to_rpy();
    let q = p.pose.position;
    [q.x, q.y, q.z, o[0], o[1], o[2]]
}

/// Convert `bag` into one time series.
pub fn bag_to_series(bag: &Bag) -> Result<BagSeries, AnalyseError> {
    let mut warnings = Vec::new();
    let units = joint_units(bag);
    // Per topic: use header stamps unless they are all zero.
    let mut stamped = vec![false; bag.topics.len()];
    for m in &bag.messages {
        if m.msg.stamp_s().is_some_and(|s| s > 0.0) {
            stamped[m.topic] = true;
        }
    }
    // Pose axes present anywhere.
    let mut used_axes = [false; 6];
    for m in &bag.messages {
        if let Decoded::Pose(p) = &m.msg {
            for (u, v) in used_axes.iter_mut().zip(pose_values(p)) {
                *u |= v != 0.0;
            }
        }
    }
    let mut tracks: BTreeMap<String, Track> = BTreeMap::new();
    let mut push = |kind: ChannelKind, name: String, unit: &str, topic: &str, t: i128, v: f64| {
        let key = format!("{}:{name}", kind.prefix());
        let tr = tracks.entry(key).or_insert_with(|| Track {
            kind,
            name,
            unit: unit.to_string(),
            topic: topic.to_string(),
            samples: Vec::new(),
        });
        if tr.topic == topic {
            tr.samples.push((t, v));
        }
    };
    for m in &bag.messages {
        let topic = &bag.topics[m.topic].name;
        let base = topic.rsplit('/').next().unwrap_or(topic);
        let t = if stamped[m.topic] {
            let s = m.msg.stamp_s().unwrap_or(0.0);
            (s * 1e9).round() as i128
        } else {
            m.log_time_ns as i128
        };
        match &m.msg {
            Decoded::Pose(p) => {
                let (kind, prefix) = match base {
                    "pose" => (ChannelKind::Measurement, String::new()),
                    "setpoint" => (ChannelKind::Command, String::new()),
                    other => (ChannelKind::Aux, format!("{other}.")),
                };
                for (i, v) in pose_values(p).into_iter().enumerate() {
                    if used_axes[i] {
                        let (a, u) = POSE_AXES[i];
                        push(kind, format!("{prefix}{a}"), u, topic, t, v);
                    }
                }
            }
            Decoded::JointState(j) => {
                for (i, n) in j.name.iter().enumerate() {
                    let u = units.get(n).copied().unwrap_or("m or rad");
                    if let Some(&v) = j.position.get(i) {
                        push(ChannelKind::Measurement, n.clone(), u, topic, t, v);
                    }
                    if let Some(&v) = j.velocity.get(i) {
                        push(
                            ChannelKind::Aux,
                            format!("{n}.velocity"),
                            &format!("{u}/s"),
                            topic,
                            t,
                            v,
                        );
                    }
                    if let Some(&v) = j.effort.get(i) {
                        push(
                            ChannelKind::Aux,
                            format!("{n}.effort"),
                            "N or N·m",
                            topic,
                            t,
                            v,
                        );
                    }
                }
            }
            Decoded::ActuatorCommand(c) => {
                for (n, &v) in c.name.iter().zip(&c.setpoint) {
                    push(
                        ChannelKind::Command,
                        n.clone(),
                        actuator_units(n).0,
                        topic,
                        t,
                        v,
                    );
                }
            }
            Decoded::ActuatorState(s) => {
                for (i, n) in s.name.iter().enumerate() {
                    let (_, out_u, drive_u) = actuator_units(n);
                    let fields = [
                        (ChannelKind::Aux, "output", out_u, s.output.get(i).copied()),
                        (
                            ChannelKind::Measurement,
                            "sensor",
                            "m",
                            s.sensor.get(i).copied(),
                        ),
                        (ChannelKind::Aux, "drive", drive_u, s.drive.get(i).copied()),
                        (
                            ChannelKind::Aux,
                            "status",
                            "-",
                            s.status.get(i).map(|&x| x as f64),
                        ),
                    ];
                    for (kind, f, u, v) in fields {
                        if let Some(v) = v {
                            push(kind, format!("{n}.{f}"), u, topic, t, v);
                        }
                    }
                }
            }
            Decoded::SensorReadings(s) => {
                for (n, &v) in s.name.iter().zip(&s.value) {
                    push(
                        ChannelKind::Measurement,
                        n.clone(),
                        sensor_unit(n),
                        topic,
                        t,
                        v,
                    );
                }
            }
            Decoded::TaskCommand(c) => {
                for (a, &v) in c.axis.iter().zip(&c.value) {
                    let u = if a.starts_with("theta")
                        || ["roll", "pitch", "yaw"].contains(&a.as_str())
                    {
                        "rad"
                    } else {
                        "m"
                    };
                    push(ChannelKind::Aux, format!("task.{a}"), u, topic, t, v);
                }
            }
            Decoded::Clock(_) | Decoded::Diagnostics(_) => {}
        }
    }
    // Strictly increasing, finite samples per track.
    for tr in tracks.values_mut() {
        let before = tr.samples.len();
        let mut last = i128::MIN;
        tr.samples.retain(|&(t, v)| {
            let ok = t > last && v.is_finite();
            if ok {
                last = t;
            }
            ok
        });
        if tr.samples.len() < before {
            warnings.push(format!(
                "{}:{} ({}): {} samples dropped (time not increasing or value not finite)",
                tr.kind.prefix(),
                tr.name,
                tr.topic,
                before - tr.samples.len()
            ));
        }
    }
    tracks.retain(|_, tr| !tr.samples.is_empty());
    if tracks.is_empty() {
        return Err(AnalyseError::NoData(format!(
            "bag {}: no topic gives time-series samples (pose, setpoint, joint_states, actuator_*, sensors)",
            bag.path.display()
        )));
    }
    // Time base: the pose topic, else the densest topic.
    let base_topic = tracks
        .values()
        .find(|t| t.kind == ChannelKind::Measurement && t.topic.ends_with("/pose"))
        .or_else(|| tracks.values().max_by_key(|t| t.samples.len()))
        .map(|t| t.topic.clone())
        .unwrap_or_default();
    let base = tracks
        .values()
        .find(|t| t.topic == base_topic)
        .map(|t| t.samples.iter().map(|s| s.0).collect::<Vec<_>>())
        .unwrap_or_default();
    let lo = tracks.values().map(|t| t.samples[0].0).max().unwrap_or(0);
    let hi = tracks
        .values()
        .map(|t| t.samples[t.samples.len() - 1].0)
        .min()
        .unwrap_or(0);
    let times: Vec<i128> = base.into_iter().filter(|&t| t >= lo && t <= hi).collect();
    if times.len() < 2 {
        return Err(AnalyseError::NoData(format!(
            "bag {}: the topics do not overlap in time (common span {} samples of {base_topic})",
            bag.path.display(),
            times.len()
        )));
    }
    let t0 = tracks.values().map(|t| t.samples[0].0).min().unwrap_or(0);
    let channels = tracks
        .into_values()
        .map(|tr| {
            let hold = tr.kind == ChannelKind::Command;
            let values = times
                .iter()
                .map(|&t| resample(&tr.samples, t, hold))
                .collect();
            Channel {
                kind: tr.kind,
                name: tr.name,
                unit: tr.unit,
                values,
            }
        })
        .collect();
    let series = TimeSeries {
        time: times.iter().map(|&t| (t - t0) as f64 * 1e-9).collect(),
        channels,
    };
    series
        .validate()
        .map_err(|e| AnalyseError::NoData(format!("bag {}: {e}", bag.path.display())))?;
    Ok(BagSeries {
        series,
        t0_ns: t0,
        warnings,
    })
}

/// Value of `s` at `t` (within its span): exact at a sample, else linear or held.
fn resample(s: &[(i128, f64)], t: i128, hold: bool) -> f64 {
    let k = s.partition_point(|p| p.0 <= t);
    let (ta, va) = s[k.saturating_sub(1)];
    if ta == t || hold || k >= s.len() {
        return va;
    }
    let (tb, vb) = s[k];
    va + (vb - va) * ((t - ta) as f64 / (tb - ta) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The units the node suite's topic tables (docs/nodes.md) give for each stage's actuators/sensors.
    #[test]
    fn units_follow_the_node_suites_topic_tables() {
        assert_eq!(actuator_units("ppca_2").0, "m");
        assert_eq!(actuator_units("apa_b"), ("V", "V", "V"));
        assert_eq!(actuator_units("leg4_actuator"), ("m", "A", "Pa"));
        assert_eq!(actuator_units("vcm"), ("A", "N", "A"));
        assert_eq!(sensor_unit("gauge_3"), "Pa");
        assert_eq!(sensor_unit("accel_a"), "m/s²");
        assert_eq!(sensor_unit("probe_1"), "m");
        assert_eq!(sensor_unit("lvdt_6"), "m");
    }
}
