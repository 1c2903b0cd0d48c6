//! Helpers shared by the stage integration tests (`mod common;` in each test file).
#![allow(dead_code)] // each test file uses its own subset

/// Relative deviation |a − b| / |b| [-].
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Run urdfdom's `check_urdf` (Debian liburdfdom-tools) on `path`; asserts it accepts the
/// file and returns its report (stdout).
pub fn check_urdf(path: &str) -> String {
    let out = std::process::Command::new("check_urdf")
        .arg(path)
        .output()
        .expect("check_urdf is installed (liburdfdom-tools)");
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("Successfully Parsed XML"), "{text}");
    text
}

/// The stage files the discovery models are built from (the repository's URDFs and params).
pub fn stage_files() -> flexstage_core::discovery::nominal::StageFiles<'static> {
    flexstage_core::discovery::nominal::StageFiles {
        planar_urdf: include_str!("../../urdf/planar_3dof.urdf"),
        planar_params: include_str!("../../params/planar_3dof.yaml"),
        tripod_urdf: include_str!("../../urdf/tripod_3axis.urdf"),
        dfm_urdf: include_str!("../../urdf/dfm_1dof.urdf"),
        dfm_params: include_str!("../../params/dfm_1dof.yaml"),
    }
}

/// One discovery case: model id, hidden effect ids, seed.
pub type Case = (String, Vec<&'static str>, u64);

/// Run discovery cases with records from `truth` on two threads (the machine's cores), in
/// order.
pub fn run_cases(
    truth: flexstage_core::discovery::eval::Truth,
    cases: Vec<Case>,
) -> Vec<flexstage_core::discovery::eval::CaseResult> {
    let half = cases.len().div_ceil(2);
    let (a, b) = cases.split_at(half);
    let run = |part: &[Case]| -> Vec<flexstage_core::discovery::eval::CaseResult> {
        part.iter()
            .map(|(m, ids, seed)| {
                flexstage_core::discovery::eval::run_case_with(truth, &stage_files(), m, ids, *seed)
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

/// ok / n as a fraction (0 for n = 0).
pub fn rate(ok: usize, n: usize) -> f64 {
    ok as f64 / n.max(1) as f64
}
