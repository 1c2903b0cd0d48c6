//! Issue 17 part 1: do notches at the plate's f₁,₂ let the planar loop's gains rise? Measured
//! in-process on the full simulator (FE plate modes at 280.4 and 379.6 Hz, PPCA servos,
//! 40 nm probe noise) with `step_run`: the largest gain factor at which a 5 µm step still
//! settles, and the step response, with and without notches; beside it the Schur–Cohn gain
//! margin of the sampled loop model, which has no plate modes. The figures are printed with
//! `--nocapture` and quoted in docs/servo.md.

use flexstage_core::control::pid::PidGains;
use flexstage_core::control::servo_filter::{ServoFilterParams, ServoFilters};
use flexstage_core::limits::planar_loop::PlanarLoop;
use flexstage_core::limits::stability::{gain_margin, Tf};
use flexstage_core::stages::planar_3dof::circle_run::{CircleConfig, LoopMode};
use flexstage_core::stages::planar_3dof::setup::PlanarSetup;
use flexstage_core::stages::planar_3dof::step_run::{
    gain_limit, run_step, settle_band, StepResponse,
};

const STEP_M: f64 = 5e-6;
/// Plate modes of the shipped model [Hz] (docs/planar_3dof.md: f₁ 280.38, f₃ 379.56).
const F1_HZ: f64 = 280.38;
const F3_HZ: f64 = 379.56;

fn notches(freqs: &[f64], width_hz: f64, rejection: f64) -> ServoFilterParams {
    let mut p = ServoFilterParams::default();
    for (n, f) in [&mut p.notch1, &mut p.notch2].into_iter().zip(freqs) {
        n.frequency_hz = vec![*f];
        n.width_hz = vec![width_hz];
        n.rejection = vec![rejection];
    }
    p
}

/// The loop model's gain margin (no plate modes) with `servo`'s x filters in series and
/// `delay_periods` of transport delay. The in-process loop applies each command in the period
/// after its sample, which the model's servo holds, so 0 periods bounds the real loop's
/// limit from above and 1 period from below.
fn model_margin(cfg: &CircleConfig, servo: &ServoFilterParams, delay_periods: usize) -> f64 {
    let g = cfg.pid;
    let l = PlanarLoop {
        kp: g.kp,
        ki: g.ki,
        kd: g.kd,
        derivative_filter_hz: 1.0 / (2.0 * std::f64::consts::PI * g.derivative_filter_s),
        output_lowpass_hz: cfg.output_lowpass_hz,
        rate_hz: cfg.control_rate_hz,
        servo_bandwidth_hz: 200.0,
        delay_periods,
    };
    let f = ServoFilters::new(servo, 3, cfg.control_rate_hz).unwrap();
    let ol = f
        .sections(0)
        .into_iter()
        .fold(l.open_loop().unwrap(), |a, (b, c)| {
            a.series(&Tf::biquad(b, c))
        });
    gain_margin(&ol)
}

struct Case {
    limit: f64,
    /// The loop model's margin without and with one period of delay.
    model: f64,
    model_delayed: f64,
    step: StepResponse,
}

fn measure(s: &PlanarSetup, cfg: &CircleConfig, servo: &ServoFilterParams, name: &str) -> Case {
    let g = gain_limit(&|| s.plant(7), &s.kin, cfg, servo, STEP_M, 20.0).unwrap();
    let run = run_step(
        &mut s.plant(7).unwrap(),
        &s.kin,
        cfg,
        cfg.pid,
        servo,
        STEP_M,
    )
    .unwrap();
    let band = settle_band(STEP_M, run.dwell_noise_m);
    let step = run.figures(band);
    let model = model_margin(cfg, servo, 0);
    let model_delayed = model_margin(cfg, servo, 1);
    println!(
        "{name}: measured gain limit {:.3} (band {:.0} nm), model margin {model:.3} ({model_delayed:.3} with one period of delay); at factor 1: overshoot {:.1} %, rise {:.1} ms, settle {:?} ms, dwell noise {:.1} nm, diverged {}",
        g.scale,
        g.band_m * 1e9,
        100.0 * step.overshoot,
        1e3 * step.rise_s,
        step.settling_s.map(|t| (1e3 * t).round()),
        run.dwell_noise_m * 1e9,
        step.diverged
    );
    Case {
        limit: g.scale,
        model,
        model_delayed,
        step,
    }
}

/// The measured limit lies between the loop model's margins with one period of delay and
/// without (the model is independent of the simulator the limit is measured on).
fn bracketed(c: &Case) -> bool {
    c.model_delayed <= c.limit && c.limit <= c.model
}

#[test]
fn notches_at_the_plate_modes_raise_the_gain_only_where_the_plate_mode_is_the_limit() {
    let s = PlanarSetup::embedded().unwrap();
    let paper = s.circle_config(LoopMode::Closed, 8e-6, Some(s.calibrate(3).unwrap()));
    let plain = ServoFilterParams::default();
    let n1 = notches(&[F1_HZ], 60.0, 0.05);
    let n13 = notches(&[F1_HZ, F3_HZ], 100.0, 0.02);

    // 1. Paper 000's loop (PID, 40 Hz output low-pass): the limit is the phase at the
    // ≈ 30 Hz crossover (low-pass, PPCA servo, sample delay), which the model without plate
    // modes reproduces; a notch only adds lag there, and the gains fall.
    let a = measure(&s, &paper, &plain, "paper loop");
    let an = measure(&s, &paper, &n1, "paper loop + 280 Hz notch");
    for c in [&a, &an] {
        assert!(
            bracketed(c),
            "limit {} outside the model's [{}, {}]",
            c.limit,
            c.model_delayed,
            c.model
        );
    }
    assert!(an.limit < a.limit, "{} vs {}", an.limit, a.limit);
    assert!(an.model < a.model);
    assert!(a.step.settles() && !a.step.diverged);
    assert!(
        an.step.overshoot > a.step.overshoot,
        "notch lag: more overshoot"
    );

    // 2. A PI loop whose output low-pass is raised to 300 Hz to gain phase: now the plate
    // modes are the limit (the model, blind to them, allows far more), and notches at f₁, f₃
    // let the gains rise.
    let pi = |lp: f64| CircleConfig {
        pid: PidGains {
            kp: 0.3,
            ki: 100.0,
            kd: 0.0,
            ..paper.pid
        },
        output_lowpass_hz: lp,
        ..paper.clone()
    };
    let b = measure(&s, &pi(300.0), &plain, "PI, 300 Hz low-pass");
    let bn = measure(
        &s,
        &pi(300.0),
        &n13,
        "PI, 300 Hz low-pass + notches 280, 380 Hz",
    );
    assert!(
        bn.limit > 1.5 * b.limit,
        "notches let the gain rise: {} vs {}",
        bn.limit,
        b.limit
    );
    assert!(
        b.model > 2.0 * b.limit,
        "the plate mode, not the modelled loop, limits"
    );
    assert!(
        bn.step.overshoot < b.step.overshoot,
        "notches damp the ringing"
    );

    // 3. Without the low-pass (550 Hz) the PI loop runs away on the plate modes; notches
    // alone make it stable.
    let c = measure(&s, &pi(550.0), &plain, "PI, 550 Hz low-pass");
    let cn = measure(
        &s,
        &pi(550.0),
        &n13,
        "PI, 550 Hz low-pass + notches 280, 380 Hz",
    );
    assert!(c.limit == 0.0 && c.step.diverged);
    assert!(cn.limit >= 1.0 && cn.step.settles(), "{}", cn.limit);

    // What a user gains in absolute gain: the paper's structure still allows the most.
    let kp_paper = a.limit * paper.pid.kp;
    let kp_notched = bn.limit * 0.3;
    println!("largest settling kp: paper loop {kp_paper:.2}, PI + 300 Hz low-pass + notches {kp_notched:.2}");
    assert!(kp_paper > kp_notched);
}
