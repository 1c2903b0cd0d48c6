//! `vcm_driver`: DS1104 DAC → LCAM current amplifier (2 A/V, current limit) → VCM (68.9 N/A).
//! Takes the coil-current set-point on `actuator_command`, quantises it through the DAC,
//! enforces the current limit whatever it is sent, publishes force and current on
//! `actuator_state`. Watchdog: no command for `watchdog_periods` → zero current (safe state).

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use flexstage_core::stages::dfm_1dof::params::VcmDriverParams;
use flexstage_msgs::{ActuatorCommand, ActuatorState, DiagnosticStatus};

use crate::lockstep::next_input;
use crate::shell::{header, reliable_qos, sensor_qos, Rate, Shell};
use crate::NodeError;

fn validate(p: &VcmDriverParams) -> Result<(), String> {
    super::check_section(|all| all.vcm_driver = p.clone())
}

/// Run until `stop`.
pub fn run(argv: &[String], stop: Arc<AtomicBool>) -> Result<(), NodeError> {
    let (mut sh, params) =
        Shell::start::<VcmDriverParams>("vcm_driver", super::NAMESPACE, argv, validate, stop)?;
    sh.manage()?;
    let p = params.get().0;
    // The chain comes from this node's own section (params file + -p overrides).
    let chain = p.chain();
    let sub = sh.subscription::<ActuatorCommand>("actuator_command", &reliable_qos())?;
    let pub_ = sh.publisher::<ActuatorState>("actuator_state", &sensor_qos())?;
    let amps_per_gui_volt = chain.dac_gain * chain.amplifier_gain;
    let (mut gui, mut silent, mut safe) = (0.0, 0u32, false);
    let mut rate = Rate::new(p.rate_hz);
    while !sh.stopping() {
        let (cmd, _) = next_input(&sh, &sub, &mut rate);
        // Not active (lifecycle): commands are ignored and the safe state is taken at once.
        let active = sh.active();
        let cmd = cmd.filter(|_| active);
        // Lockstep: the state answers the command's step, so it carries the command's stamp.
        let t = match (&cmd, sh.use_sim_time()) {
            (Some(m), true) => m.header.stamp.as_secs(),
            _ => sh.now(),
        };
        match cmd {
            Some(m) if m.setpoint.len() == 1 && m.setpoint[0].is_finite() => {
                gui = m.setpoint[0] / amps_per_gui_volt;
                silent = 0;
                if safe {
                    safe = false;
                    sh.diagnose(
                        t,
                        DiagnosticStatus::OK,
                        "commands resumed; safe state left",
                        &[],
                    );
                }
            }
            Some(m) => sh.diagnose(
                t,
                DiagnosticStatus::WARN,
                &format!(
                    "rejected current command {:?}: needs one finite value",
                    m.setpoint
                ),
                &[],
            ),
            None if active => silent += 1,
            None => silent = silent.max(p.watchdog_periods),
        }
        if silent >= p.watchdog_periods && !safe {
            safe = true;
            gui = 0.0;
            sh.diagnose(
                t,
                DiagnosticStatus::WARN,
                &if active {
                    format!("watchdog: no command for {silent} periods; coil current to zero (safe state)")
                } else {
                    "not active (lifecycle): coil current to zero (safe state)".to_string()
                },
                &[],
            );
        }
        // DAC quantisation and the amplifier's current limit; the back-EMF term of the real
        // amplifier needs the coil velocity and is applied in stage_sim.
        let dac = chain.dac(gui);
        let raw = chain.amplifier_gain * dac;
        let current = raw.clamp(-chain.current_limit, chain.current_limit);
        let status = if safe {
            ActuatorState::SAFE_STATE
        } else if current != raw {
            ActuatorState::CLAMPED
        } else {
            ActuatorState::OK
        };
        sh.sent(pub_.publish(ActuatorState {
            header: header(t, ""),
            name: vec!["vcm".into()],
            output: vec![chain.force_constant * current],
            sensor: vec![current],
            drive: vec![current],
            status: vec![status],
        }));
    }
    Ok(())
}
