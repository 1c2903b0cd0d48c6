//! `apa_driver`: the three APA 120ML amplifiers. Takes the voltage demands on
//! `actuator_command`, enforces the APA range (−20…150 V) whatever it is sent (a non-finite
//! demand holds the last voltage), publishes the applied voltages on `actuator_state`.
//! Watchdog: no command for `watchdog_periods` → safe state (hold `hold_s`, then ramp to 0 V
//! over `ramp_s`), in `actuator_state.status`, on `/diagnostics`, and — as the ramp empties the
//! APAs — in `joint_states`.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use flexstage_core::actuator::apa::Apa;
use flexstage_core::stages::tripod_3axis::params::ApaDriverParams;
use flexstage_msgs::{ActuatorCommand, ActuatorState, DiagnosticStatus};

use crate::shell::{header, reliable_qos, sensor_qos, take_last, Rate, Shell};
use crate::watchdog::Watchdog;
use crate::NodeError;

pub(crate) fn validate(p: &ApaDriverParams) -> Result<(), String> {
    p.apa.validate().map_err(|e| e.to_string())?;
    super::checked("apa_driver", |n| p.validate_node(n))
}

/// Run until `stop`.
pub fn run(argv: &[String], stop: Arc<AtomicBool>) -> Result<(), NodeError> {
    let (mut sh, params) =
        Shell::start::<ApaDriverParams>("apa_driver", super::NAMESPACE, argv, validate, stop)?;
    sh.manage()?;
    let (mut p, mut version) = params.get();
    let mut apa = Apa::new(p.apa.clone(), 0)?;
    let sub = sh.subscription::<ActuatorCommand>("actuator_command", &reliable_qos())?;
    let state = sh.publisher::<ActuatorState>("actuator_state", &sensor_qos())?;
    let names: Vec<String> = super::APA_JOINTS.iter().map(|n| n.to_string()).collect();
    let mut dog = Watchdog::new(p.watchdog_periods, p.hold_s, p.ramp_s);
    let mut applied = [0.0; 3];
    let mut was_clamped = false;
    // Whether each held output is a clamped demand: a period without a new command holds it,
    // and so its clamp (the controller's saturation guard counts it).
    let mut clamped = [false; 3];
    let mut rate = Rate::new(p.rate_hz);
    while !sh.stopping() {
        let t = sh.now();
        let (np, nv) = params.get();
        if nv != version {
            // Live limit or watchdog change: a new amplifier model with the new range.
            apa = Apa::new(np.apa.clone(), 0)?;
            dog = Watchdog::new(np.watchdog_periods, np.hold_s, np.ramp_s);
            (p, version) = (np, nv);
        }
        match take_last(&sub).filter(|_| sh.active()) {
            Some(m) if m.setpoint.len() == 3 => {
                for i in 0..3 {
                    let (v, c) = apa.clamp_voltage(m.setpoint[i], applied[i]);
                    applied[i] = v;
                    clamped[i] = c;
                }
                if dog.fed() {
                    sh.diagnose(
                        t,
                        DiagnosticStatus::OK,
                        "commands resumed; safe state left",
                        &[],
                    );
                }
                let any = clamped.iter().any(|c| *c);
                if any && !was_clamped {
                    sh.diagnose(
                        t,
                        DiagnosticStatus::WARN,
                        &format!(
                            "voltage demand {:?} V clamped to the APA range [{}, {}] V",
                            m.setpoint, p.apa.voltage_min_v, p.apa.voltage_max_v
                        ),
                        &[],
                    );
                }
                was_clamped = any;
            }
            Some(m) => sh.diagnose(
                t,
                DiagnosticStatus::WARN,
                &format!(
                    "rejected voltage command {:?}: needs 3 values; holding",
                    m.setpoint
                ),
                &[],
            ),
            None => dog.starve_reported(&sh, t, &applied),
        }
        if let Some(v) = dog.output(t) {
            applied.copy_from_slice(&v);
        }
        let status = (0..3)
            .map(|i| {
                if dog.safe() {
                    ActuatorState::SAFE_STATE
                } else if clamped[i] {
                    ActuatorState::CLAMPED
                } else {
                    ActuatorState::OK
                }
            })
            .collect();
        sh.sent(state.publish(ActuatorState {
            header: header(t, ""),
            name: names.clone(),
            output: applied.to_vec(),
            sensor: vec![],
            drive: applied.to_vec(),
            status,
        }));
        sh.tick(&mut rate);
    }
    Ok(())
}
