//! Issue 17 part 4 from a real ROS 2 peer: the planar `controller`'s data recorder armed,
//! triggered (a set-point step, the trajectory node's wave start) and dumped by parameter
//! (tests/peer/recorder_peer.py checks the CSVs); then `flexstage discover --stage planar_3dof
//! --data step.csv` must read the step dump and replay it.

mod harness;

use std::process::Command;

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

    let json = dir.join("discover.json");
    let out = Command::new(&cli)
        .args(["discover", "--stage", "planar_3dof", "--data"])
        .arg(dir.join("step.csv"))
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
    let report = std::fs::read_to_string(&json).expect("discover's JSON report");
    for probe in ["probe_1", "probe_2", "probe_3"] {
        assert!(report.contains(probe), "{probe} not in the report:\n{report}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
