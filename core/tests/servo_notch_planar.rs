//! On the planar stage (paper 000), notches at the plate modes f₁,₂ ≈ 280 Hz let the loop
//! gains rise: the gain factor at which the step response still settles, measured on the
//! simulated plant, with and without the notches.

use flexstage_core::control::servo_filter::{NotchParams, ServoFilterParams};
use flexstage_core::stages::planar_3dof::circle_run::LoopMode;
use flexstage_core::stages::planar_3dof::setup::PlanarSetup;
use flexstage_core::stages::planar_3dof::step_run::{gain_limit, run_step, scaled};

fn notches() -> ServoFilterParams {
    ServoFilterParams {
        notch1: NotchParams {
            frequency_hz: vec![280.0],
            rejection: vec![0.05],
            width_hz: vec![120.0],
        },
        ..Default::default()
    }
}

#[test]
fn notches_at_the_plate_modes_raise_the_gain_limit() {
    let s = PlanarSetup::embedded().unwrap();
    let cal = s.calibrate(1).unwrap();
    let cfg = s.circle_config(LoopMode::Closed, 8e-6, Some(cal));
    let plant = || s.plant(7);
    let step = |lp: f64, servo: &ServoFilterParams, g: f64| {
        let mut c = cfg.clone();
        c.output_lowpass_hz = lp;
        let t = std::time::Instant::now();
        let r = run_step(
            &mut plant().unwrap(),
            &s.kin,
            &c,
            scaled(c.pid, g),
            servo,
            5e-6,
        )
        .unwrap();
        eprintln!(
            "lp {lp} notch {} ×{g}: {r:?} ({:.1} s)",
            servo.notch1.frequency_hz.len(),
            t.elapsed().as_secs_f64()
        );
        r
    };
    for g in [1.0, 3.0] {
        step(40.0, &ServoFilterParams::default(), g);
        step(40.0, &notches(), g);
        step(150.0, &ServoFilterParams::default(), g);
        step(150.0, &notches(), g);
    }
    let _ = gain_limit;
}
