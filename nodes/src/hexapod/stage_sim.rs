//! `stage_sim`: the real hexapod ([`flexstage_core::stages::hexapod_6dof::plant`]: valves W1
//! with their characteristic errors, hysteretic legs, welded-leg platform dynamics, LVDTs,
//! probes, pressure gauges), stepped every T0 with the valve coil currents from
//! `actuator_state`; the readings on `sensors`, every movable URDF joint (leg lengths and weld
//! angles from the true pose, [`flexstage_core::stages::hexapod_6dof::joints`]) on
//! `joint_states`. The fault case `valve_wiring` may be set live (the only parameter that may).

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use flexstage_core::stages::hexapod_6dof::geometry::LEGS;
use flexstage_core::stages::hexapod_6dof::joints::HexapodJoints;
use flexstage_core::stages::hexapod_6dof::params::StageSimParams;
use flexstage_core::stages::hexapod_6dof::HexapodError;
use flexstage_core::urdf::StageUrdf;
use flexstage_msgs::{ActuatorState, Clock, DiagnosticStatus, JointState, SensorReadings, Time};

use crate::flag_span::FlagSpan;
use crate::loop_stats::LoopStats;
use crate::shell::{header, reliable_qos, sensor_qos, take_last, Rate, Shell};
use crate::stage_sim_fault::LiveFault;
use crate::NodeError;

pub(crate) fn validate(p: &StageSimParams) -> Result<(), String> {
    super::validate_in(|h| h.stage_sim = p.clone())
}

/// Run until `stop`.
pub fn run(argv: &[String], stop: Arc<AtomicBool>) -> Result<(), NodeError> {
    let (mut sh, params) =
        Shell::start::<StageSimParams>("stage_sim", super::NAMESPACE, argv, validate, stop)?;
    let p = params.get().0;
    let mut s = super::setup()?;
    s.params.stage_sim = p.clone();
    let mut plant = s.plant(0)?;
    let mut live_fault = LiveFault::new(&params, "valve_wiring", |to, from| {
        to.valve_wiring = from.valve_wiring
    });
    let mut wiring = p.valve_wiring;
    let rate_hz = 1.0 / s.dt_s();
    let sub = sh.subscription::<ActuatorState>("actuator_state", &sensor_qos())?;
    let sensors = sh.publisher::<SensorReadings>("sensors", &sensor_qos())?;
    let joints = sh.publisher::<JointState>("joint_states", &sensor_qos())?;
    let clock_pub = if p.publish_clock {
        Some(sh.publisher::<Clock>("/clock", &reliable_qos())?)
    } else {
        None
    };
    let mut names = Vec::new();
    for kind in ["lvdt", "probe", "gauge"] {
        names.extend((1..=LEGS).map(|i| format!("{kind}_{i}")));
    }
    let urdf =
        StageUrdf::parse(super::URDF, "urdf/hexapod_6dof.urdf").map_err(HexapodError::from)?;
    let leg_joints = HexapodJoints::from_urdf(&urdf)?;
    let joint_names = leg_joints.names().to_vec();
    let mut current = [0.0; LEGS];
    let mut rate = Rate::new(rate_hz * p.real_time_factor);
    let mut stats = LoopStats::new(rate_hz * p.real_time_factor);
    let (mut k, mut fault) = (0u64, false);
    let mut span = FlagSpan::default();
    while !sh.stopping() {
        if let Some(np) = live_fault.changed() {
            wiring = np.valve_wiring;
            let msg = format!("valve_wiring now {wiring:?}");
            sh.diagnose(sh.now(), DiagnosticStatus::OK, &msg, &[]);
        }
        if let Some(m) = take_last(&sub) {
            if m.output.len() == LEGS && m.output.iter().all(|v| v.is_finite()) {
                // `valve_wiring`: a fault case's swapped or open leads (1 as designed).
                for (c, (o, w)) in current.iter_mut().zip(m.output.iter().zip(wiring)) {
                    *c = o * w;
                }
            }
        }
        let t = plant.t_s() + s.dt_s();
        // Stamps: the simulated time when this node owns /clock, else ROS time.
        let stamp = if clock_pub.is_some() { t } else { sh.now() };
        match plant.step(&current) {
            Ok(smp) => {
                let mut value: Vec<f64> = smp
                    .lvdt_m
                    .iter()
                    .chain(smp.probes_m.iter())
                    .copied()
                    .collect();
                value.extend(smp.gauge_pa);
                // A sensor out of range reads ±∞ and is still published (fusion holds the
                // pose); said when it starts and when it ends, not per sample.
                span.readings(&sh, stamp, "sensor", &value);
                sh.sent(sensors.publish(SensorReadings {
                    header: header(stamp, "base"),
                    name: names.clone(),
                    value,
                }));
                if k % 10 == 0 {
                    sh.sent(joints.publish(JointState {
                        header: header(stamp, ""),
                        name: joint_names.clone(),
                        position: leg_joints.positions(&smp.pose),
                        velocity: vec![],
                        effort: vec![],
                    }));
                }
                fault = false;
            }
            Err(e) if !fault => {
                fault = true;
                sh.diagnose(
                    stamp,
                    DiagnosticStatus::ERROR,
                    &format!("sensor or leg fault: {e}"),
                    &[],
                );
            }
            Err(_) => {}
        }
        if let Some(c) = &clock_pub {
            sh.sent(c.publish(Clock {
                clock: Time::from_secs(plant.t_s()),
            }));
        }
        if let Some(mut values) = stats.record(rate.wait()) {
            values.push(("sim_time_s", format!("{:.3}", plant.t_s())));
            sh.diagnose(stamp, DiagnosticStatus::OK, "running", &values);
        }
        k += 1;
    }
    Ok(())
}
