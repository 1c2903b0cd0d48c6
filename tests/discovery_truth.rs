//! Discovery on records it did not make (issue 13, part 2): the records come from the
//! independent truth (`discovery::truth`: continuous-time simulators of the hardware, RK4
//! with the commands held between samples, the sensor sampled at the sample instants; no
//! code shared with the replay). Clean records must replay to the noise floor; hidden effects
//! injected physically must be named with their component and parameter.
//!
//! Release only (`cargo test --release --test discovery_truth`).

use flexstage_core::discovery::eval::{run_case_with, truth_pair, CaseResult, Truth};
use flexstage_core::discovery::nominal::StageFiles;
use flexstage_core::discovery::truth::draw::physical;
use flexstage_core::discovery::truth::plant::TRUTH_MODELS;

fn files() -> StageFiles<'static> {
    StageFiles {
        planar_urdf: include_str!("../urdf/planar_3dof.urdf"),
        planar_params: include_str!("../params/planar_3dof.yaml"),
        tripod_urdf: include_str!("../urdf/tripod_3axis.urdf"),
        dfm_urdf: include_str!("../urdf/dfm_1dof.urdf"),
        dfm_params: include_str!("../params/dfm_1dof.yaml"),
    }
}

type Case = (String, Vec<&'static str>, u64);

/// Run the cases on two threads (the machine's cores), in order.
fn run_all(cases: Vec<Case>) -> Vec<CaseResult> {
    let half = cases.len().div_ceil(2);
    let (a, b) = cases.split_at(half);
    let run = |part: &[Case]| -> Vec<CaseResult> {
        part.iter()
            .map(|(m, ids, seed)| {
                run_case_with(Truth::Independent, &files(), m, ids, *seed)
                    .unwrap_or_else(|e| panic!("{m} {ids:?} seed {seed}: {e}"))
            })
            .collect()
    };
    std::thread::scope(|s| {
        let h = s.spawn(|| run(b));
        let mut out = run(a);
        out.extend(h.join().expect("worker"));
        out
    })
}

fn rate(ok: usize, n: usize) -> f64 {
    ok as f64 / n.max(1) as f64
}

fn z_before(r: &CaseResult) -> f64 {
    r.report
        .residual_before
        .diagnostics
        .get("heldout_rms_over_noise")
        .copied()
        .unwrap_or(f64::NAN)
}

#[test]
fn clean_independent_records_replay_to_the_noise_floor_and_are_quiet() {
    // Four seeds per model id (the seed draws the excitation).
    let cases: Vec<Case> = TRUTH_MODELS
        .iter()
        .enumerate()
        .flat_map(|(k, m)| {
            (0..4u64).map(move |s| (m.to_string(), vec![], 7000 + 10 * k as u64 + s))
        })
        .collect();
    let n = cases.len();
    let res = run_all(cases);
    let mut worst: Vec<(String, f64)> = Vec::new();
    for r in &res {
        let z = z_before(r);
        eprintln!(
            "clean {:>14} {:>12}: held-out RMS / noise {:.3}, discrepancy {}, found {:?}",
            r.model, r.excitation, z, r.report.discrepancy_detected, r.found
        );
        match worst.iter_mut().find(|w| w.0 == r.model) {
            Some(w) => w.1 = w.1.max(z),
            None => worst.push((r.model.clone(), z)),
        }
    }
    let quiet = res
        .iter()
        .filter(|r| !r.report.discrepancy_detected)
        .count();
    eprintln!("worst held-out RMS / noise per model: {worst:?}; quiet {quiet}/{n}");
    for (m, z) in &worst {
        assert!(
            *z <= 1.1,
            "{m}: a clean record replays to {z:.3} × its noise floor"
        );
    }
    assert!(rate(quiet, n) >= 0.95, "clean records quiet in {quiet}/{n}");
}
