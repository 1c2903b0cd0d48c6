//! Issue 17 part 1 from a real ROS 2 peer: the planar `controller` applies its `servo.*`
//! filters live. The trajectory node plays a 10 Hz sine on x; a notch at 10 Hz set by
//! parameter must cut the stage's 5 Hz motion by what the loop model predicts, without a
//! bump, and switching it off must restore it (tests/peer/servo_peer.py).

mod harness;

use flexstage_core::control::servo_filter::{ServoFilterParams, ServoFilters};
use flexstage_core::limits::stability::{Poly, Tf};
use flexstage_core::stages::planar_3dof::setup::ControllerParams;
use flexstage_nodes::planar::limits;
use harness::*;
use nalgebra::Complex;

/// Frequency of the injected sine and of the notch [Hz]: inside the loop's bandwidth, where
/// the notch's effect is large.
const F_HZ: f64 = 10.0;
/// Notch rejection [-] and width [Hz]. Inside the bandwidth the closed loop gets poles near
/// the notch's zeros, whose decay time is 1/(π·rejection·width): 0.05 and 1 Hz would take
/// ~2 s to settle (a 5 Hz trial measured 0.57 instead of the settled 0.17); these settle in
/// 0.15 s (loop model).
const REJECTION: f64 = 0.1;
const WIDTH_HZ: f64 = 8.0;

fn at(p: &Poly, q: Complex<f64>) -> Complex<f64> {
    p.0.iter()
        .rev()
        .fold(Complex::new(0.0, 0.0), |acc, c| acc * q + c)
}

/// |T| = |L/(1 + L)| of the loop model at `f_hz` [Hz].
fn closed_loop_gain(l: &Tf, f_hz: f64, dt: f64) -> f64 {
    let q = Complex::new(0.0, -2.0 * std::f64::consts::PI * f_hz * dt).exp();
    let (n, d) = (at(&l.num, q), at(&l.den, q));
    (n / (d + n)).norm()
}

/// The loop model's prediction of pose amplitude with the notch over without it [-].
fn predicted_ratio() -> f64 {
    let p = ControllerParams::default();
    let limits = limits::new(&p).expect("limits");
    let plain = limits.loop_model(&p).open_loop().expect("loop");
    let mut servo = ServoFilterParams::default();
    servo.notch1.frequency_hz = vec![F_HZ];
    servo.notch1.rejection = vec![REJECTION];
    servo.notch1.width_hz = vec![WIDTH_HZ];
    let f = ServoFilters::new(&servo, 3, p.rate_hz).expect("filters");
    let notched = f
        .sections(0)
        .into_iter()
        .fold(plain.clone(), |l, (b, a)| l.series(&Tf::biquad(b, a)));
    let dt = 1.0 / p.rate_hz;
    closed_loop_gain(&notched, F_HZ, dt) / closed_loop_gain(&plain, F_HZ, dt)
}

#[test]
fn a_live_notch_cuts_an_injected_sine_as_the_loop_model_predicts() {
    let _one_at_a_time = serial();
    let env = interfaces_env();
    let dom = domain(23);
    let roles: Vec<&str> = PLANAR.iter().copied().chain(["trajectory"]).collect();
    let mut nodes = start(&dom, &roles, |_| vec![]);
    let ratio = predicted_ratio();
    println!("loop model: {F_HZ} Hz notch scales the {F_HZ} Hz pose amplitude by {ratio:.3}");
    assert!(ratio > 0.01 && ratio < 0.5, "{ratio}");
    let mut env = env;
    env.push(("FLEXSTAGE_NOTCH_PREDICTED", format!("{ratio}")));
    env.push(("FLEXSTAGE_SINE_HZ", format!("{F_HZ}")));
    env.push(("FLEXSTAGE_NOTCH", format!("{REJECTION},{WIDTH_HZ}")));
    peer(&dom, "servo_peer.py", &env);
    assert_alive(&mut nodes, "");
}

/// The PPCA driver's `servo` switch (tests/peer/ppca_servo_peer.py): open loop shows the
/// stack's hysteresis and creep at the output, the live switch to the SGS loop removes them,
/// and the hardware parameters are refused live.
#[test]
fn ppca_driver_open_loop_shows_the_stack_and_the_live_servo_switch_removes_it() {
    let _one_at_a_time = serial();
    let env = interfaces_env();
    let dom = domain(31);
    let mut nodes = start(&dom, &["ppca_driver"], |_| {
        // 200 Hz commands from Python: a 0.5 s watchdog rides out its scheduling gaps.
        [
            "--ros-args",
            "-p",
            "servo:=false",
            "-p",
            "watchdog_periods:=620",
        ]
        .map(String::from)
        .to_vec()
    });
    peer(&dom, "ppca_servo_peer.py", &env);
    assert_alive(&mut nodes, "");
}
