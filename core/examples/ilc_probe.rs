//! The figures of docs/ilc.md: learning control on paper 000's circle, trial by trial.
//! `cargo run --release -p flexstage-core --example ilc_probe -- SPEED_UM_S GAIN Q_HZ KP KI KD
//! ITERATIONS AVERAGE_LAST`, e.g. `-- 8 0.9 5 0 6 0 10 5` (quiet loop) or
//! `-- 8 0.5 5 1.2 100 0.005 10 5` (paper gains). Seeds: calibration 3, trials 3, 4, …
use flexstage_core::stages::planar_3dof::circle_ilc::{run_circle_ilc, IlcCircleConfig};
use flexstage_core::stages::planar_3dof::circle_run::LoopMode;
use flexstage_core::stages::planar_3dof::setup::PlanarSetup;
fn main() {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .map(|x| x.parse().unwrap())
        .collect();
    let (v, gain, qc, kp, ki, kd, iters) =
        (a[0] * 1e-6, a[1], a[2], a[3], a[4], a[5], a[6] as usize);
    let s = PlanarSetup::embedded().unwrap();
    let cal = s.calibrate(3).unwrap();
    let mut circle = s.circle_config(LoopMode::Closed, v, Some(cal));
    circle.pid.kp = kp;
    circle.pid.ki = ki;
    circle.pid.kd = kd;
    let cfg = IlcCircleConfig {
        circle,
        gain,
        q_cutoff_hz: qc,
        iterations: iters,
        lead: None,
        model_servo_hz: 200.0,
        average_last: a[7] as usize,
    };
    {
        use flexstage_core::control::ilc::{IlcLaw, IlcSettings};
        use flexstage_core::control::ilc_lifted::Lifted;
        let h = flexstage_core::stages::planar_3dof::circle_ilc::design_impulse(&cfg.circle, 200.0)
            .unwrap();
        println!(
            "h len {} peak at {:?} sum {}",
            h.len(),
            h.iter()
                .enumerate()
                .fold((0, 0.0), |b, (i, &v)| if v > b.1 { (i, v) } else { b }),
            h.iter().sum::<f64>()
        );
        for l in [0usize, 2, 5, 10, 20, 40] {
            let law = IlcLaw::new(&IlcSettings {
                gain,
                lead: l,
                q_cutoff_hz: Some(qc),
                dt: 1.0 / 1240.0,
            })
            .unwrap();
            let lf = Lifted::new(&h, &law, 800).unwrap();
            println!("lead {l}: {:?}", lf.convergence());
        }
    }
    let t0 = std::time::Instant::now();
    let r = run_circle_ilc(&s, Some(cal), &cfg, 3).unwrap();
    println!(
        "wall {:.1}s lead {} conv {:?}",
        t0.elapsed().as_secs_f64(),
        r.law.lead(),
        r.convergence
    );
    for (j, t) in r.trials.iter().enumerate() {
        println!("{j:2} meas acc {:8.4} prec {:7.3} | truth acc {:8.4} prec {:7.3} | filt err {:8.3} truth err {:8.3}",
          t.measured.tracking_accuracy_m*1e9, t.measured.tracking_precision_m*1e9, t.truth.tracking_accuracy_m*1e9, t.truth.tracking_precision_m*1e9, t.filtered_error_rms_m*1e9, t.truth_error_rms_m*1e9);
    }
    println!("averaged {:?}", r.averaged);
}
