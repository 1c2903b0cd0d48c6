//! `stage_sim`: the DFM's two-mass mechanics driven by the VCM force from `actuator_state`,
//! the back-EMF damping of the driven coil, and the optical encoder on `sensors`; both stages
//! on `joint_states` (the URDF joints `secondary_slide`, `motion_head_slide`). The physics
//! substeps at the in-process sample time (100 µs) inside each node period. `guide_friction_n`
//! injects a Coulomb friction on the head (a guide or cable drag the paper's stage does not
//! have), so a node-suite bag carries an effect `discover` should name (docs/discovery.md).

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use flexstage_core::stages::dfm_1dof::params::StageSimParams;
use flexstage_msgs::{ActuatorState, Clock, DiagnosticStatus, JointState, SensorReadings, Time};

use crate::lockstep::{wait_for, SimLoop, WAIT_S};
use crate::shell::{header, reliable_qos, sensor_qos, take_last, Rate, Shell};
use crate::NodeError;

/// Run until `stop`.
pub fn run(argv: &[String], stop: Arc<AtomicBool>) -> Result<(), NodeError> {
    let (mut sh, params) = Shell::start::<StageSimParams>(
        "stage_sim",
        super::NAMESPACE,
        argv,
        |p| super::check_section(|all| all.stage_sim = p.clone()),
        stop,
    )?;
    let p = params.get().0;
    let mut s = super::setup()?;
    // Damping, encoder and seed from this node's own section (params file + -p overrides).
    s.params.stage_sim = p.clone();
    let mut plant = s.plant(0)?;
    let chain = s.chain();
    let substeps = ((1.0 / p.rate_hz) / plant.sample_time()).round().max(1.0) as usize;
    let sub = sh.subscription::<ActuatorState>("actuator_state", &sensor_qos())?;
    let sensors = sh.publisher::<SensorReadings>("sensors", &sensor_qos())?;
    let joints = sh.publisher::<JointState>("joint_states", &sensor_qos())?;
    let mut force = 0.0;
    let clock_pub = if p.publish_clock {
        Some(sh.publisher::<Clock>("/clock", &reliable_qos())?)
    } else {
        None
    };
    let mut rate = Rate::new(p.rate_hz * p.real_time_factor);
    let mut k = 0u64;
    let mut stats = SimLoop::new(p.rate_hz, p.real_time_factor);
    let mut warned = false;
    // Owning /clock = lockstep (crate::lockstep): step k + 1 waits for the actuator state
    // answering step k; real_time_factor is then a cap.
    let lockstep = p.publish_clock;
    while !sh.stopping() {
        let state = if lockstep && k > 0 {
            // 1 µs tolerance: stamps pass through Time (ns) and back.
            let t_prev = plant.time() - 1e-6;
            stats.waited(wait_for(
                &sh,
                &sub,
                |m| m.header.stamp.as_secs() >= t_prev,
                WAIT_S,
            ))
        } else {
            take_last(&sub)
        };
        if let Some(m) = state {
            if m.output.len() == 1 && m.output[0].is_finite() {
                force = m.output[0];
            }
        }
        for _ in 0..substeps {
            // Back-EMF through the amplifier's output resistance: −K_f·K_b·v/R_out.
            let v = plant.velocity();
            let emf = -chain.force_constant * chain.back_emf_constant * v / chain.output_resistance;
            let friction = -p.guide_friction_n * (v / p.guide_friction_velocity).tanh();
            plant.step_force(force + emf + friction);
        }
        let t = plant.time();
        // Stamps: the simulated time when this node owns /clock, else ROS time.
        let stamp = if clock_pub.is_some() { t } else { sh.now() };
        if let Some(c) = &clock_pub {
            sh.sent(c.publish(Clock {
                clock: Time::from_secs(t),
            }));
        }
        if plant.travel_exceeded() && !warned {
            warned = true;
            sh.diagnose(
                stamp,
                DiagnosticStatus::ERROR,
                "motion head left its ±10 mm travel",
                &[],
            );
        }
        sh.sent(sensors.publish(SensorReadings {
            header: header(stamp, "base"),
            name: vec!["encoder".into()],
            value: vec![plant.measure()],
        }));
        if k % 10 == 0 {
            let (xs, vs) = (plant.secondary_position(), plant.secondary_velocity());
            sh.sent(joints.publish(JointState {
                header: header(stamp, ""),
                // The URDF's joints are relative: secondary_slide = x_s,
                // motion_head_slide = x_p − x_s.
                name: vec!["secondary_slide".into(), "motion_head_slide".into()],
                position: vec![xs, plant.position() - xs],
                velocity: vec![vs, plant.velocity() - vs],
                effort: vec![],
            }));
        }
        stats.end_step(&sh, &mut rate, (stamp, t), &[]);
        k += 1;
    }
    Ok(())
}
