//! `stage_sim`: the tripod simulator (model (27) integrated exactly, APA hysteresis, strain
//! gauges, accelerometers; [`flexstage_core::stages::tripod_3axis::TripodPlant`]). Takes the
//! applied APA voltages from `actuator_state`, publishes the sensors on `sensors` every node
//! period and every movable URDF joint on `joint_states` (the core's
//! [`flexstage_core::stages::tripod_3axis::joints`] from the true state). The physics keeps the in-process
//! step (controller.sample_time_s / physics_substeps of the params file, 50 µs) by substepping.
//! The fault case `apa_wiring` may be set live (the only parameter that may).

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use flexstage_core::stages::tripod_3axis::joints::{joint_positions, TripodJoints};
use flexstage_core::stages::tripod_3axis::params::StageSimParams;
use flexstage_msgs::{ActuatorState, Clock, DiagnosticStatus, JointState, SensorReadings, Time};
use nalgebra::Vector3;

use crate::flag_span::FlagSpan;
use crate::loop_stats::LoopStats;
use crate::shell::{header, reliable_qos, sensor_qos, take_last, Rate, Shell};
use crate::stage_sim_fault::LiveFault;
use crate::NodeError;

pub(crate) fn validate(p: &StageSimParams) -> Result<(), String> {
    super::checked("stage_sim", |n| p.validate(n))
}

/// Run until `stop`.
pub fn run(argv: &[String], stop: Arc<AtomicBool>) -> Result<(), NodeError> {
    let (mut sh, params) =
        Shell::start::<StageSimParams>("stage_sim", super::NAMESPACE, argv, validate, stop)?;
    let p = params.get().0;
    let mut s = super::setup()?;
    // The in-process physics step, kept at the node's longer period by more substeps.
    let h = s.params.controller.sample_time_s / s.params.stage_sim.physics_substeps as f64;
    let dt = 1.0 / p.rate_hz;
    s.params.stage_sim = StageSimParams {
        physics_substeps: (dt / h).round().max(1.0) as u32,
        ..p.clone()
    };
    s.params.controller.sample_time_s = dt;
    let mut plant = s.plant(0)?;
    let mut fault = LiveFault::new(&params, "apa_wiring", |to, from| {
        to.apa_wiring = from.apa_wiring
    });
    let mut wiring = p.apa_wiring;
    let sub = sh.subscription::<ActuatorState>("actuator_state", &sensor_qos())?;
    let sensors = sh.publisher::<SensorReadings>("sensors", &sensor_qos())?;
    let joints = sh.publisher::<JointState>("joint_states", &sensor_qos())?;
    let clock_pub = if p.publish_clock {
        Some(sh.publisher::<Clock>("/clock", &reliable_qos())?)
    } else {
        None
    };
    let names: Vec<String> = ["sg_a", "sg_b", "sg_c", "accel_a", "accel_b", "accel_c"]
        .map(String::from)
        .to_vec();
    let joint_names = TripodJoints::names();
    let mut v = Vector3::zeros();
    let mut rate = Rate::new(p.rate_hz * p.real_time_factor);
    let mut stats = LoopStats::new(p.rate_hz * p.real_time_factor);
    let (mut k, mut sensor_fault) = (0u64, false);
    let mut span = FlagSpan::default();
    while !sh.stopping() {
        if let Some(np) = fault.changed() {
            wiring = np.apa_wiring;
            let msg = format!("apa_wiring now {wiring:?}");
            sh.diagnose(sh.now(), DiagnosticStatus::OK, &msg, &[]);
        }
        if let Some(m) = take_last(&sub) {
            if m.output.len() == 3 && m.output.iter().all(|x| x.is_finite()) {
                // `apa_wiring`: a fault case's swapped or open leads (1 as designed).
                let w = wiring;
                v = Vector3::new(w[0] * m.output[0], w[1] * m.output[1], w[2] * m.output[2]);
            }
        }
        plant.step(&v, &Vector3::zeros());
        let t = plant.time_s();
        // Stamps: the simulated time when this node owns /clock, else ROS time.
        let stamp = if clock_pub.is_some() { t } else { sh.now() };
        if let Some(c) = &clock_pub {
            sh.sent(c.publish(Clock {
                clock: Time::from_secs(t),
            }));
        }
        match plant.measure() {
            Ok(m) => {
                let value: Vec<f64> = m.sg.iter().chain(m.accel.iter()).copied().collect();
                // A sensor out of range reads ±∞ and is still published; said when it starts
                // and when it ends, not per sample.
                span.readings(&sh, stamp, "sensor", &value);
                sh.sent(sensors.publish(SensorReadings {
                    header: header(stamp, "base"),
                    name: names.clone(),
                    value,
                }));
                sensor_fault = false;
            }
            Err(e) if !sensor_fault => {
                sensor_fault = true;
                sh.diagnose(stamp, DiagnosticStatus::ERROR, &e.to_string(), &[]);
            }
            Err(_) => {}
        }
        if k % 10 == 0 {
            let truth = plant.truth();
            let position = joint_positions(&s.geometry, plant.model(), &truth.x, &truth.q);
            sh.sent(joints.publish(JointState {
                header: header(stamp, ""),
                name: joint_names.clone(),
                position: position.positions(),
                velocity: vec![],
                effort: vec![],
            }));
        }
        if let Some(values) = stats.record(rate.wait()) {
            let mut values = values;
            values.push(("sim_time_s", format!("{t:.3}")));
            sh.diagnose(stamp, DiagnosticStatus::OK, "running", &values);
        }
        k += 1;
    }
    Ok(())
}
