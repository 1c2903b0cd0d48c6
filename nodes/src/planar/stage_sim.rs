//! `stage_sim`: flexure mechanics + probe models. Integrates the condensed FE model at its
//! fine step (`substeps` per period), takes the PPCAs' nominal displacements from
//! `actuator_state`, publishes the probes on `sensors` (a probe out of its range reads ±∞, the
//! message is still sent) and the joints on `joint_states`.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use flexstage_core::stages::planar_3dof::setup::StageSimParams;
use flexstage_msgs::{ActuatorState, Clock, JointState, SensorReadings, Time};

use crate::flag_span::FlagSpan;
use crate::lockstep::{wait_for, SimLoop, WAIT_S};
use crate::shell::{header, reliable_qos, sensor_qos, take_last, Rate, Shell};
use crate::NodeError;

fn validate(p: &StageSimParams) -> Result<(), String> {
    if !(p.k_pr.is_finite() && p.k_pr > 0.0) {
        return Err(format!("k_pr = {} N/m must be positive", p.k_pr));
    }
    if !(1..=1000).contains(&p.substeps) {
        return Err(format!("substeps = {} must be in 1..=1000", p.substeps));
    }
    if !(0.0..1.0).contains(&p.modal_damping) {
        return Err(format!(
            "modal_damping = {} must be in [0, 1)",
            p.modal_damping
        ));
    }
    if !(p.real_time_factor.is_finite() && p.real_time_factor > 0.0 && p.real_time_factor <= 100.0)
    {
        return Err(format!(
            "real_time_factor = {} must be in (0, 100]",
            p.real_time_factor
        ));
    }
    p.ppca.validate().map_err(|e| e.to_string())?;
    p.probe.validate().map_err(|e| e.to_string())
}

/// Run until `stop`.
pub fn run(argv: &[String], stop: Arc<AtomicBool>) -> Result<(), NodeError> {
    let (mut sh, params) =
        Shell::start::<StageSimParams>("stage_sim", super::NAMESPACE, argv, validate, stop)?;
    let mut s = super::setup()?;
    s.sim = params.get().0;
    let home = super::calibration(&s)?.p0;
    let mut plant = s.plant(s.sim.seed)?;
    plant.zero_probes_at(home);
    let zero = plant.probe_zero();
    let rate_hz = s.controller.rate_hz;
    let state_sub = sh.subscription::<ActuatorState>("actuator_state", &sensor_qos())?;
    let sensors_pub = sh.publisher::<SensorReadings>("sensors", &sensor_qos())?;
    let joints_pub = sh.publisher::<JointState>("joint_states", &sensor_qos())?;
    let names = vec!["probe_1".to_string(), "probe_2".into(), "probe_3".into()];
    let mut nominal = [0.0; 3];
    // stage_sim owns the clock: it paces itself on the wall clock at real_time_factor and, if
    // asked, publishes /clock for the nodes started with use_sim_time.
    let clock_pub = if s.sim.publish_clock {
        Some(sh.publisher::<Clock>("/clock", &reliable_qos())?)
    } else {
        None
    };
    let mut rate = Rate::new(rate_hz * s.sim.real_time_factor);
    // Owning /clock = lockstep (crate::lockstep): step k + 1 waits for the actuator state
    // answering step k; real_time_factor is then a cap.
    let lockstep = s.sim.publish_clock;
    let mut k = 0u64;
    let mut stats = SimLoop::new(rate_hz, s.sim.real_time_factor);
    let mut span = FlagSpan::default();
    while !sh.stopping() {
        let state = if lockstep && k > 0 {
            // 1 µs tolerance: stamps pass through Time (ns) and back.
            let t_prev = plant.time() - 1e-6;
            stats.waited(wait_for(
                &sh,
                &state_sub,
                |m| m.header.stamp.as_secs() >= t_prev,
                WAIT_S,
            ))
        } else {
            take_last(&state_sub)
        };
        if let Some(m) = state {
            if m.output.len() == 3 && m.output.iter().all(|v| v.is_finite()) {
                nominal.copy_from_slice(&m.output);
            }
        }
        for _ in 0..s.sim.substeps {
            plant.step_mechanics(nominal);
        }
        let t = plant.time();
        // Stamps: the simulated time when this node owns /clock, else ROS time.
        let stamp = if clock_pub.is_some() { t } else { sh.now() };
        if let Some(c) = &clock_pub {
            sh.sent(c.publish(Clock {
                clock: Time::from_secs(t),
            }));
        }
        // Out of range: the probe's reading is flagged ±∞ and still published (the others
        // are valid); the event and the return into range are reported once each.
        let r = plant.sample_probes_flagged(1.0 / rate_hz);
        span.readings(&sh, stamp, "probe", &r);
        let value = (0..3).map(|i| r[i] + zero[i]).collect();
        sh.sent(sensors_pub.publish(SensorReadings {
            header: header(stamp, "base"),
            name: names.clone(),
            value,
        }));
        if k % 10 == 0 {
            let (hn, ha) = plant.hinge_angles();
            let ports = plant.ports();
            let mut name: Vec<String> = (1..=3).map(|i| format!("ppca_{i}")).collect();
            name.extend(hn.iter().cloned());
            let mut position = ports.to_vec();
            position.extend(ha);
            sh.sent(joints_pub.publish(JointState {
                header: header(stamp, ""),
                name,
                position,
                velocity: vec![],
                effort: vec![],
            }));
        }
        let extra = [("probe_out_of_range_samples", span.total.to_string())];
        stats.end_step(&sh, &mut rate, (stamp, t), &extra);
        k += 1;
    }
    Ok(())
}
