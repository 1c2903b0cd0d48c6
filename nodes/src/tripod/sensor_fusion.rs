//! `sensor_fusion`: strain gauges + accelerometers → platform position, velocity and
//! acceleration (paper 001 §5.3, [`flexstage_core::stages::tripod_3axis::fusion`]), from
//! `sensors` to `pose` (z, θx, θy) and `state_estimate` (all nine, for the controller). The
//! observer steps by the time between two sensor stamps, so a dropped sample costs accuracy,
//! not consistency. While a reading is flagged (out of range, ±∞) the observer is not
//! stepped and `pose` and `state_estimate` carry NaN in every value (REP 117's "no valid
//! measurement"): the controller then knows the estimate is not measurable, not merely late.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use flexstage_core::stages::tripod_3axis::params::FusionParams;
use flexstage_msgs::{PoseStamped, SensorReadings};
use nalgebra::Vector3;

use crate::flag_span::FlagSpan;
use crate::pose_axes::to_pose;
use crate::shell::{header, sensor_qos, take_last, Rate, Shell};
use crate::NodeError;

/// Names of the `state_estimate` values, in order.
pub const STATE_NAMES: [&str; 9] = [
    "z",
    "theta_x",
    "theta_y",
    "z_dot",
    "theta_x_dot",
    "theta_y_dot",
    "z_ddot",
    "theta_x_ddot",
    "theta_y_ddot",
];

pub(crate) fn validate(p: &FusionParams) -> Result<(), String> {
    super::checked("sensor_fusion", |n| p.validate(n))
}

/// Run until `stop`.
pub fn run(argv: &[String], stop: Arc<AtomicBool>) -> Result<(), NodeError> {
    let (mut sh, params) =
        Shell::start::<FusionParams>("sensor_fusion", super::NAMESPACE, argv, validate, stop)?;
    let p = params.get().0;
    let s = super::setup()?;
    let mut fusion = flexstage_core::stages::tripod_3axis::fusion::SensorFusion::new(
        &s.model,
        p.observer_bandwidth_hz,
    )?;
    let sub = sh.subscription::<SensorReadings>("sensors", &sensor_qos())?;
    let pose = sh.publisher::<PoseStamped>("pose", &sensor_qos())?;
    let state = sh.publisher::<SensorReadings>("state_estimate", &sensor_qos())?;
    let names: Vec<String> = STATE_NAMES.iter().map(|n| n.to_string()).collect();
    let mut last_stamp: Option<f64> = None;
    let mut span = FlagSpan::default();
    let mut rate = Rate::new(p.rate_hz);
    while !sh.stopping() {
        if let Some(m) = take_last(&sub) {
            let ts = m.header.stamp.as_secs();
            let ok = m.value.len() == 6 && m.value.iter().all(|v| v.is_finite());
            span.update(
                &sh,
                ts,
                !ok,
                || format!("sensor readings flagged or malformed ({:?}; need 3 gauges + 3 accelerometers, finite); estimate not updated and published as NaN, the controller trips to rest", m.value),
                "sensor readings valid again",
            );
            let value: Vec<f64> = match ok {
                true => {
                    let sg = Vector3::new(m.value[0], m.value[1], m.value[2]);
                    let acc = Vector3::new(m.value[3], m.value[4], m.value[5]);
                    let dt = last_stamp.map(|t0| ts - t0).unwrap_or(0.0);
                    last_stamp = Some(ts);
                    let est = fusion.update(dt, &sg, &acc);
                    let (x, xd, xdd) = (est.x.iter(), est.xd.iter(), est.xdd.iter());
                    x.chain(xd).chain(xdd).copied().collect()
                }
                false => vec![f64::NAN; STATE_NAMES.len()],
            };
            let mut out = PoseStamped {
                header: header(ts, super::FRAME),
                pose: to_pose(&super::AXES, &value[..3]),
            };
            out.header.stamp = m.header.stamp;
            sh.sent(pose.publish(out));
            let mut st = SensorReadings {
                header: header(ts, super::FRAME),
                name: names.clone(),
                value,
            };
            st.header.stamp = m.header.stamp;
            sh.sent(state.publish(st));
        }
        sh.tick(&mut rate);
    }
    Ok(())
}
