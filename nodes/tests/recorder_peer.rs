//! Issue 17 part 4 from a real ROS 2 peer: the planar `controller`'s data recorder armed,
//! triggered (a set-point step, the trajectory node's wave start) and dumped by parameter
//! (tests/peer/recorder_peer.py checks the CSVs, the `~/recorder/dump` service and the bag
//! dump); then `flexstage discover --stage planar_3dof --data …` must read the step dump, as
//! CSV and as a bag, and replay it.

mod harness;

use std::process::Command;

use flexstage_core::discovery::report::DiscoveryReport;
use harness::*;

/// The `flexstage` CLI of the same build (target/<profile>/flexstage, beside this test's
/// deps directory): the nodes crate cannot name another package's binary.
fn flexstage_cli() -> std::path::PathBuf {
    let exe = std::env::current_exe().expect("test executable");
    let cli = exe
        .parent()
        .and_then(|deps| deps.parent())
        .expect("target directory")
        .join("flexstage");
    assert!(
        cli.exists(),
        "{} missing: build it first (cargo build --release -p flexstage)",
        cli.display()
    );
    cli
}

#[test]
fn the_recorder_dumps_a_triggered_record_that_discover_reads() {
    let _one_at_a_time = serial();
    let cli = flexstage_cli();
    let dir = std::env::temp_dir().join(format!("flexstage-recorder-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dump directory");
    let dom = domain(29);
    let roles: Vec<&str> = PLANAR.iter().copied().chain(["trajectory"]).collect();
    let mut nodes = start(&dom, &roles, |_| vec![]);
    // Standard message types only: no flexstage_msgs interface package needed.
    let env = [("FLEXSTAGE_DUMP_DIR", dir.display().to_string())];
    peer(&dom, "recorder_peer.py", &env);
    assert_alive(&mut nodes, "");

    // The same record as a CSV and as a bag: discover reads both alike.
    discover_reads_the_dump(&cli, &dir, &dir.join("step.csv"), "csv");
    discover_reads_the_dump(&cli, &dir, &dir.join("step_bag"), "bag");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `flexstage discover --stage planar_3dof --data <data>` on the step dump: the probes' noise
/// as the params give it, the nominal replay explaining the probes within 5 % of the step.
fn discover_reads_the_dump(
    cli: &std::path::Path,
    dir: &std::path::Path,
    data: &std::path::Path,
    what: &str,
) {
    let json = dir.join(format!("discover-{}.json", what));
    let out = Command::new(cli)
        .args(["discover", "--stage", "planar_3dof", "--data"])
        .arg(data)
        .arg("--json")
        .arg(&json)
        .output()
        .expect("run flexstage discover");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    println!("flexstage discover on the dump:\n{text}");
    assert!(out.status.success(), "discover failed on the dump:\n{text}");
    // JSON is YAML: the nodes crate reads the report with the YAML parser it already has.
    let text = std::fs::read_to_string(&json).expect("discover's JSON report");
    let report: DiscoveryReport = serde_yaml::from_str(&text).expect("discover's JSON report");
    assert_eq!(report.model, "planar_3dof");
    // The dump's probe columns are the simulator's probes: their noise, estimated from the
    // record, is the 40 nm of the stage's params, within a factor 1.4 below and 1.5 above.
    // The dump's stamps jitter (the wall-clock loop), so discover resamples it, and the
    // sensor's noise is taken on the dump's own samples: linear interpolation averages
    // neighbours (18–24 nm after it in one run). The step rings the plate's modes in
    // probe_1 for ~0.2 s, which the estimate's windows leave out (87 nm with them in, 42 nm
    // without, in a CI run's dump); probes 2, 3: 36–42 nm.
    let probes: Vec<&str> = report.noise.iter().map(|n| n.sensor.as_str()).collect();
    assert_eq!(probes, ["probe_1", "probe_2", "probe_3"], "{text}");
    for n in &report.noise {
        println!("{}: noise from the dump {:.3e} m", n.sensor, n.data_rms);
        assert!(
            (28e-9..60e-9).contains(&n.data_rms),
            "{}: noise {:.3e} m from the dump",
            n.sensor,
            n.data_rms
        );
    }
    // The nominal replay driven by the dump's cmd:ppca_* explains its meas:probe_* to within
    // 5 % of the 5 um step (commands and readings belong together, row by row).
    let before = report.residual_before.heldout_rms;
    println!("nominal replay residual on the dump: {before:.3e} m (step 5e-6 m)");
    assert!(
        before < 0.05 * 5e-6,
        "nominal replay residual {before:.3e} m"
    );
    assert!(report.residual_after.heldout_rms <= before);
}
