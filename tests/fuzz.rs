//! A short fixed-seed run of every fuzz target (examples/fuzz: the long run and its figures
//! are in docs/fuzzing.md): no panic, no allocation over the cap (that aborts this binary).

#[path = "../examples/fuzz/engine.rs"]
mod engine;
#[path = "../examples/fuzz/targets.rs"]
mod targets;

#[global_allocator]
static ALLOC: engine::CappedAlloc = engine::CappedAlloc;

/// One target at a time: the panic hook is process-wide.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn run(name: &str, iters: u64) {
    let _one = SERIAL.lock().unwrap_or_else(|p| p.into_inner());
    let (t, _) = targets::targets()
        .into_iter()
        .find(|t| t.0.name == name)
        .unwrap();
    let st = engine::fuzz(&t, 20_261_217, iters, |_| {});
    assert_eq!(st.execs, iters);
    assert!(st.panics.is_empty(), "{name}: {:?}", st.panics);
    assert!(st.corpus > 1, "{name}: no input reached a new outcome");
}

#[test]
fn fuzz_mcap_reader() {
    run("mcap", 3000);
}

#[test]
fn fuzz_metadata_yaml() {
    run("metadata", 1500);
}

#[test]
fn fuzz_cdr_decoders() {
    run("cdr", 20_000);
}

#[test]
fn fuzz_ros_args() {
    run("ros_args", 20_000);
}

#[test]
fn fuzz_params_yaml() {
    run("params", 3000);
}

#[test]
fn fuzz_urdf() {
    run("urdf", 3000);
}

#[test]
fn fuzz_discovery_csv_report_only() {
    run("discovery_csv", 5000);
}
