//! Per-iteration cost of learning control on paper 000's circle at 8 µm/s: the table update
//! between two trials (three axes over the whole 32.6 s run, 40 455 samples each — the work a
//! controller does between repeats), the lifted-system check of the law on its design model,
//! and one whole simulated learning iteration of a shortened circle (trial + update).

use criterion::{criterion_group, criterion_main, Criterion};
use flexstage_core::control::ilc::{IlcLaw, IlcSettings};
use flexstage_core::control::ilc_lifted::Lifted;
use flexstage_core::stages::planar_3dof::circle_ilc::{
    design_impulse, run_circle_ilc, IlcCircleConfig,
};
use flexstage_core::stages::planar_3dof::circle_run::LoopMode;
use flexstage_core::stages::planar_3dof::setup::PlanarSetup;

fn bench(c: &mut Criterion) {
    let s = PlanarSetup::embedded().expect("stage");
    let circle = s.circle_config(LoopMode::Closed, 8e-6, None);
    let law = IlcLaw::new(&IlcSettings {
        gain: 0.5,
        lead: 49,
        q_cutoff_hz: Some(5.0),
        dt: 1.0 / circle.control_rate_hz,
    })
    .expect("law");
    let n = 40_455;
    let u: Vec<f64> = (0..n).map(|k| 1e-9 * (k as f64 * 1e-3).sin()).collect();
    let e: Vec<f64> = (0..n).map(|k| 1e-8 * (k as f64 * 2e-3).cos()).collect();
    let h = design_impulse(&circle, 200.0).expect("model");
    let mut g = c.benchmark_group("ilc");
    g.sample_size(10);
    g.bench_function("table_update_3_axes_8um_s", |b| {
        b.iter(|| {
            (0..3)
                .map(|_| law.update(&u, &e).expect("update")[n / 2])
                .sum::<f64>()
        })
    });
    g.bench_function("lifted_norm_3000_samples", |b| {
        b.iter(|| Lifted::new(&h, &law, 3000).expect("lifted").norm(200))
    });
    // One learning iteration of a short circle (0.2 s approach, 0.4 s dwells, 1.57 s
    // revolution): two trials and one update, as the closed_loop bench shortens its run.
    let mut short = circle.clone();
    short.approach_s = 0.2;
    short.dwell_s = 0.4;
    short.homing_window_s = 0.2;
    short.diameter = 2.0 * 8e-6 * 0.2 / (2.0 * std::f64::consts::PI) * 10.0;
    let cfg = IlcCircleConfig {
        circle: short,
        gain: 0.5,
        q_cutoff_hz: 5.0,
        iterations: 1,
        lead: Some(49),
        model_servo_hz: 200.0,
        average_last: 1,
    };
    g.bench_function("learning_iteration_short_circle", |b| {
        b.iter(|| run_circle_ilc(&s, None, &cfg, 1).expect("run").trials.len())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
