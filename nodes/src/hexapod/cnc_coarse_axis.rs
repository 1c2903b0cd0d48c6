//! `cnc_coarse_axis`: the machine's X/Y/Z coarse feed beside the hexapod (paper 002 Sec. 7,
//! [`flexstage_core::stages::hexapod_6dof::cnc`]): runs the fine-feed circle (params section
//! `fine_feed`: R0, feed, start angle) over and over and publishes on `coarse_axis` the
//! programmed position, its true error and the error as its scales measure it (after the
//! scale latency) — the disturbance the fine stage corrects (`controller`
//! `coarse_correction`).

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use flexstage_core::stages::hexapod_6dof::cnc::CncCoarseAxis;
use flexstage_core::stages::hexapod_6dof::params::CncParams;
use flexstage_core::trajectory::ellipse::ProgrammedPath;
use flexstage_core::trajectory::Trajectory;
use flexstage_msgs::SensorReadings;

use crate::shell::{header, sensor_qos, Rate, Shell};
use crate::NodeError;

/// Names of the `coarse_axis` values, in order.
pub const NAMES: [&str; 9] = [
    "x",
    "y",
    "z",
    "error_x",
    "error_y",
    "error_z",
    "measured_error_x",
    "measured_error_y",
    "measured_error_z",
];

pub(crate) fn validate(p: &CncParams) -> Result<(), String> {
    super::validate_in(|h| h.cnc = p.clone())
}

/// Run until `stop`.
pub fn run(argv: &[String], stop: Arc<AtomicBool>) -> Result<(), NodeError> {
    let (mut sh, params) =
        Shell::start::<CncParams>("cnc_coarse_axis", super::NAMESPACE, argv, validate, stop)?;
    let p = params.get().0;
    let s = super::setup()?;
    let f = &s.params.fine_feed;
    let dt = s.dt_s();
    let path = || {
        ProgrammedPath::circle([0.0; 3], f.radius_m, f.feed_m_per_s, f.start_angle_rad, 1.0)
            .map_err(NodeError::from)
    };
    let (mut stream, mut cnc) = (0u64, CncCoarseAxis::new(path()?, &p, dt, 0)?);
    let out = sh.publisher::<SensorReadings>("coarse_axis", &sensor_qos())?;
    let names: Vec<String> = NAMES.iter().map(|n| n.to_string()).collect();
    let mut rate = Rate::new(1.0 / dt);
    let (mut k, mut t_run) = (0u64, 0.0);
    while !sh.stopping() {
        let enabled = params.get().0.enabled;
        let value = if enabled {
            let c = cnc.step();
            t_run += dt;
            if t_run > cnc.path().duration_s() {
                // Next pass over the same program: a fresh noise stream.
                stream += 1;
                t_run = 0.0;
                cnc = CncCoarseAxis::new(path()?, &p, dt, stream)?;
            }
            c.programmed
                .iter()
                .chain(&c.error)
                .chain(&c.measured_error)
                .copied()
                .collect()
        } else {
            vec![0.0; 9]
        };
        if k % p.publish_every as u64 == 0 {
            sh.sent(out.publish(SensorReadings {
                header: header(sh.now(), "machine"),
                name: names.clone(),
                value,
            }));
        }
        sh.tick(&mut rate);
        k += 1;
    }
    Ok(())
}
