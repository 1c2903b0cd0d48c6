//! `ppca_driver`: the three simulated PI P-841.30 PPCAs with their SGS servos. Takes
//! set-points on `actuator_command`, enforces the stroke and voltage limits whatever it is
//! sent, publishes nominal displacement, SGS reading and voltage on `actuator_state`.
//! Watchdog: no command for `watchdog_periods` → safe state (hold `hold_s`, then ramp to 0 over
//! `ramp_s`), reported in `actuator_state.status` and on `/diagnostics`.
//! `servo` switches the SGS loop (PI's SVO): off is open loop, each set-point driven as the
//! voltage of the datasheet scale (closed-loop stroke over the nominal span, 45 µm ↔ 100 V), so the stack's
//! hysteresis and creep reach the output; the switch is bumpless both ways and may be made
//! live. The other parameters are the hardware and are refused live (restart to change them).

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use flexstage_core::actuator::ppca::{Ppca, PpcaParams};
use flexstage_msgs::{ActuatorCommand, ActuatorState, DiagnosticStatus};
use serde::{Deserialize, Serialize};

use crate::lockstep::next_input;
use crate::shell::{header, reliable_qos, sensor_qos, Rate, Shell};
use crate::watchdog::Watchdog;
use crate::NodeError;

/// Parameters of the driver node.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PpcaDriverParams {
    /// PPCA model.
    pub ppca: PpcaParams,
    /// Command/state rate [Hz].
    pub rate_hz: f64,
    /// Servo steps per period [-].
    pub substeps: usize,
    /// Periods without a command before the safe state [-].
    pub watchdog_periods: u32,
    /// Hold time of the safe state before ramping down [s].
    pub hold_s: f64,
    /// Ramp-to-zero time [s].
    pub ramp_s: f64,
    /// Noise seed.
    pub seed: u64,
    /// SGS servo on (semi-closed loop); off: open loop on the datasheet scale [-].
    pub servo: bool,
}

impl Default for PpcaDriverParams {
    fn default() -> Self {
        PpcaDriverParams {
            ppca: PpcaParams::default(),
            rate_hz: 1240.0,
            substeps: 10,
            watchdog_periods: 25,
            hold_s: 0.5,
            ramp_s: 2.0,
            seed: 7,
            servo: true,
        }
    }
}

fn validate(p: &PpcaDriverParams) -> Result<(), String> {
    p.ppca.validate().map_err(|e| e.to_string())?;
    if !(p.rate_hz > 0.0 && p.rate_hz <= 20_000.0) {
        return Err(format!("rate_hz = {} must be in (0, 20000]", p.rate_hz));
    }
    if !(1..=100).contains(&p.substeps) || p.watchdog_periods == 0 {
        return Err("substeps must be 1..=100 and watchdog_periods > 0".into());
    }
    if !(p.hold_s >= 0.0 && p.ramp_s > 0.0) {
        return Err(format!(
            "hold_s = {} must be ≥ 0 and ramp_s = {} > 0",
            p.hold_s, p.ramp_s
        ));
    }
    Ok(())
}

/// Run until `stop`.
pub fn run(argv: &[String], stop: Arc<AtomicBool>) -> Result<(), NodeError> {
    let (mut sh, params) =
        Shell::start::<PpcaDriverParams>("ppca_driver", super::NAMESPACE, argv, validate, stop)?;
    sh.manage()?;
    let (p, mut version) = params.get();
    let hardware = p.clone();
    params.set_rule(Box::new(move |q: &PpcaDriverParams| {
        let mut same = q.clone();
        same.servo = hardware.servo;
        if same == hardware {
            Ok(())
        } else {
            Err("only servo may change while running (the rest is the hardware: restart)".into())
        }
    }));
    let mut servo = p.servo;
    // Datasheet scale of the open loop [m/V]: the closed-loop stroke over the nominal span
    // from 0 V (45 µm ↔ 100 V).
    let open_loop_m_per_v = p.ppca.closed_loop_stroke_m / p.ppca.hysteresis_span_v;
    let mut ppcas: Vec<Ppca> = (0..3)
        .map(|i| Ppca::new(p.ppca.clone(), p.seed + i))
        .collect::<Result<_, _>>()?;
    let cmd_sub = sh.subscription::<ActuatorCommand>("actuator_command", &reliable_qos())?;
    let state_pub = sh.publisher::<ActuatorState>("actuator_state", &sensor_qos())?;
    let names: Vec<String> = (1..=3).map(|i| format!("ppca_{i}")).collect();
    let dt = 1.0 / (p.rate_hz * p.substeps as f64);
    let stroke = p.ppca.closed_loop_stroke_m;
    let mut setpoint = [0.0; 3];
    let mut watchdog = Watchdog::new(p.watchdog_periods, p.hold_s, p.ramp_s);
    let mut rate = Rate::new(p.rate_hz);
    while !sh.stopping() {
        let (cmd, _) = next_input(&sh, &cmd_sub, &mut rate);
        let (q, v) = params.get();
        if v != version && q.servo != servo {
            servo = q.servo;
            let what = if servo {
                "servo on (SGS loop)"
            } else {
                "servo off: open loop"
            };
            sh.diagnose(sh.now(), DiagnosticStatus::OK, what, &[]);
        }
        version = v;
        // Not active (lifecycle): commands are ignored and the watchdog trips at once.
        let cmd = cmd.filter(|_| sh.active());
        // Under lockstep the state answers the command's step: same stamp.
        let t = match (&cmd, sh.use_sim_time()) {
            (Some(m), true) => m.header.stamp.as_secs(),
            _ => sh.now(),
        };
        let mut clamped = [false; 3];
        match cmd {
            Some(m) if m.setpoint.len() == 3 && m.setpoint.iter().all(|v| v.is_finite()) => {
                for i in 0..3 {
                    setpoint[i] = m.setpoint[i].clamp(0.0, stroke);
                    clamped[i] = setpoint[i] != m.setpoint[i];
                }
                if watchdog.fed() {
                    sh.diagnose(
                        t,
                        DiagnosticStatus::OK,
                        "commands resumed; safe state left",
                        &[],
                    );
                }
            }
            Some(m) => {
                sh.diagnose(
                    t,
                    DiagnosticStatus::WARN,
                    &format!(
                        "rejected actuator command {:?}: needs 3 finite set-points; holding",
                        m.setpoint
                    ),
                    &[],
                );
            }
            None => watchdog.starve_reported(&sh, t, &setpoint),
        }
        if let Some(safe) = watchdog.output(t) {
            setpoint.copy_from_slice(&safe);
        }
        let mut out = Vec::with_capacity(3);
        for _ in 0..p.substeps {
            out = (0..3)
                .map(|i| match servo {
                    true => ppcas[i].step_servo(dt, setpoint[i]),
                    false => ppcas[i].step_open_loop(dt, setpoint[i] / open_loop_m_per_v),
                })
                .collect();
        }
        let status = (0..3)
            .map(|i| {
                if watchdog.safe() {
                    ActuatorState::SAFE_STATE
                } else if clamped[i] || out[i].saturated {
                    ActuatorState::CLAMPED
                } else {
                    ActuatorState::OK
                }
            })
            .collect();
        sh.sent(state_pub.publish(ActuatorState {
            header: header(t, ""),
            name: names.clone(),
            output: out.iter().map(|o| o.nominal_displacement_m).collect(),
            sensor: out.iter().map(|o| o.sgs_reading_m).collect(),
            drive: out.iter().map(|o| o.voltage_v).collect(),
            status,
        }));
    }
    Ok(())
}
