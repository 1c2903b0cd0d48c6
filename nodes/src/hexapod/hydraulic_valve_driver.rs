//! `hydraulic_valve_driver`: the six servo valves with their leg loops — the PI on each leg's
//! LVDT (paper 002 Eq. 24 with the integral, Fig. 13's 11 rad/s and 50°,
//! [`flexstage_core::stages::hexapod_6dof::leg_control`]), the DAC and driver W3
//! ([`flexstage_core::stages::hexapod_6dof::valve::ValveDriver`]). Leg elongation references on
//! `actuator_command` are clamped to the leg stroke (0…p_max on the nominal rising branch) and
//! pressure demands to 0…p_max (250 bar relief) whatever is sent; LVDTs from `sensors`; coil
//! currents, LVDT and pressure demand on `actuator_state`. Watchdog: no reference for
//! `watchdog_periods` → safe state (pressure demand held `hold_s`, then ramped to 0 bar over
//! `ramp_s`), in `actuator_state.status`, on `/diagnostics` and, as the legs relax, in
//! `joint_states`.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use flexstage_core::stages::hexapod_6dof::geometry::LEGS;
use flexstage_core::stages::hexapod_6dof::leg_control::{LegLoopMode, LegReference};
use flexstage_core::stages::hexapod_6dof::params::ValveDriverParams;
use flexstage_msgs::{ActuatorCommand, ActuatorState, DiagnosticStatus, SensorReadings};
use nalgebra::Vector6;

use crate::shell::{header, reliable_qos, sensor_qos, take_last, Rate, Shell};
use crate::watchdog::Watchdog;
use crate::NodeError;

pub(crate) fn validate(p: &ValveDriverParams) -> Result<(), String> {
    super::validate_in(|h| h.valve_driver = p.clone())
}

/// Run until `stop`.
pub fn run(argv: &[String], stop: Arc<AtomicBool>) -> Result<(), NodeError> {
    let (mut sh, params) = Shell::start::<ValveDriverParams>(
        "hydraulic_valve_driver",
        super::NAMESPACE,
        argv,
        validate,
        stop,
    )?;
    sh.manage()?;
    let p = params.get().0;
    let mut s = super::setup()?;
    s.params.valve_driver = p.clone();
    let s = flexstage_core::stages::hexapod_6dof::HexapodSetup::from_parts(s.model, s.params)?;
    let mut legs = s.leg_controller(LegLoopMode::Closed, &s.paper_loop, false);
    let p_max = s.p_max_pa();
    let leg = &s.params.valve_driver.leg;
    let (d_lo, d_hi) = (
        leg.rising_offset_m,
        leg.rising_offset_m + leg.kp_m_per_pa * p_max,
    );
    let cmd_sub = sh.subscription::<ActuatorCommand>("actuator_command", &reliable_qos())?;
    let sens_sub = sh.subscription::<SensorReadings>("sensors", &sensor_qos())?;
    let state = sh.publisher::<ActuatorState>("actuator_state", &sensor_qos())?;
    let names: Vec<String> = (0..LEGS).map(super::leg_joint).collect();
    let mut dog = Watchdog::new(p.watchdog_periods, p.hold_s, p.ramp_s);
    let mut reference: Option<Vector6<f64>> = None;
    let mut lvdt = Vector6::zeros();
    let mut demand = [0.0; LEGS];
    let mut was_clamped = false;
    // Whether each held reference is a clamped one: a period without a new command holds it,
    // and so its clamp (the controller's saturation guard counts it).
    let mut clamped = [false; LEGS];
    let mut rate = Rate::new(1.0 / s.dt_s());
    while !sh.stopping() {
        let t = sh.now();
        if let Some(m) = take_last(&sens_sub) {
            if m.value.len() >= LEGS && m.value[..LEGS].iter().all(|v| v.is_finite()) {
                lvdt = Vector6::from_fn(|i, _| m.value[i]);
            }
        }
        match take_last(&cmd_sub).filter(|_| sh.active()) {
            Some(m) if m.setpoint.len() == LEGS && m.setpoint.iter().all(|v| v.is_finite()) => {
                let r = Vector6::from_fn(|i, _| m.setpoint[i].clamp(d_lo, d_hi));
                for i in 0..LEGS {
                    clamped[i] = r[i] != m.setpoint[i];
                }
                reference = Some(r);
                if dog.fed() {
                    sh.diagnose(
                        t,
                        DiagnosticStatus::OK,
                        "leg references resumed; safe state left",
                        &[],
                    );
                }
                let any = clamped.iter().any(|c| *c);
                if any && !was_clamped {
                    sh.diagnose(t, DiagnosticStatus::WARN, &format!("leg references {:?} m clamped to the stroke [{d_lo:.3e}, {d_hi:.3e}] m", m.setpoint), &[]);
                }
                was_clamped = any;
            }
            Some(m) => sh.diagnose(
                t,
                DiagnosticStatus::WARN,
                &format!(
                    "rejected leg references {:?}: need 6 finite values; holding",
                    m.setpoint
                ),
                &[],
            ),
            None => dog.starve_reported(&sh, t, &demand),
        }
        if let Some(v) = dog.output(t) {
            demand.copy_from_slice(&v);
        } else if let Some(r) = reference {
            let u = legs.update(&LegReference::constant(r), &lvdt);
            for i in 0..LEGS {
                demand[i] = u[i].clamp(0.0, p_max);
            }
        }
        let currents: Vec<f64> = demand.iter().map(|d| s.driver.current_for(*d).0).collect();
        let status = (0..LEGS)
            .map(|i| {
                if dog.safe() {
                    ActuatorState::SAFE_STATE
                } else if clamped[i] || demand[i] <= 0.0 || demand[i] >= p_max {
                    ActuatorState::CLAMPED
                } else {
                    ActuatorState::OK
                }
            })
            .collect();
        sh.sent(state.publish(ActuatorState {
            header: header(t, ""),
            name: names.clone(),
            output: currents,
            sensor: lvdt.iter().copied().collect(),
            drive: demand.to_vec(),
            status,
        }));
        sh.tick(&mut rate);
    }
    Ok(())
}
