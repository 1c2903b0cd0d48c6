//! `flexstage launch`: SIGINT stops the node set cleanly (exit 0); process mode runs
//! `flexstage node <role>` from the launcher's own path (no other binary needed); a node that
//! dies is reported and respawned (`--respawn`) or takes the set down (`--shutdown-on-exit`,
//! non-zero exit). The default, the other nodes running on, is tests/launch_safe_state.rs.

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Kills the launcher when a test ends (its nodes then stop: they watch their parent).
struct Guard(std::process::Child);

impl Drop for Guard {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn domain(offset: u32) -> String {
    (20 + (std::process::id() * 11 + offset) % 200).to_string()
}

fn wait(child: &mut std::process::Child, secs: u64) -> Option<std::process::ExitStatus> {
    let end = Instant::now() + Duration::from_secs(secs);
    while Instant::now() < end {
        if let Ok(Some(s)) = child.try_wait() {
            return Some(s);
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    None
}

/// The node processes of `role` the launcher `launcher` started.
fn node_pids(launcher: u32, role: &str) -> Vec<u32> {
    let out = Command::new("pgrep")
        .args([
            "-P",
            &launcher.to_string(),
            "-f",
            &format!("flexstage node {role} --stage planar_3dof"),
        ])
        .output()
        .expect("pgrep");
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| l.trim().parse().ok())
        .collect()
}

#[test]
fn sigint_stops_the_embedded_node_set_cleanly() {
    let mut g = Guard(
        Command::new(env!("CARGO_BIN_EXE_flexstage"))
            .args(["launch", "planar_3dof", "--embedded"])
            .env("ROS_DOMAIN_ID", domain(1))
            .stderr(Stdio::piped())
            .spawn()
            .unwrap(),
    );
    let c = &mut g.0;
    std::thread::sleep(Duration::from_secs(3));
    assert!(c.try_wait().unwrap().is_none(), "launcher ended early");
    Command::new("kill")
        .args(["-INT", &c.id().to_string()])
        .status()
        .unwrap();
    let st = wait(c, 10).expect("launcher did not stop within 10 s of SIGINT");
    assert!(st.success(), "exit status {st}");
}

#[test]
fn a_dying_node_with_shutdown_on_exit_takes_the_set_down_and_the_launcher_exits_non_zero() {
    let mut g = Guard(
        Command::new(env!("CARGO_BIN_EXE_flexstage"))
            .args(["launch", "planar_3dof", "--shutdown-on-exit", "kinematics"])
            .env("ROS_DOMAIN_ID", domain(2))
            .stderr(Stdio::piped())
            .stdout(Stdio::null())
            .spawn()
            .unwrap(),
    );
    let c = &mut g.0;
    std::thread::sleep(Duration::from_secs(3));
    let pids = node_pids(c.id(), "kinematics");
    assert!(!pids.is_empty(), "kinematics process not found");
    let others: Vec<u32> = [
        node_pids(c.id(), "controller"),
        node_pids(c.id(), "stage_sim"),
    ]
    .concat();
    assert_eq!(
        others.len(),
        2,
        "controller and stage_sim processes {others:?}"
    );
    for p in &pids {
        Command::new("kill")
            .args(["-KILL", &p.to_string()])
            .status()
            .unwrap();
    }
    let st = wait(c, 10).expect("launcher did not notice the dead node");
    assert!(!st.success(), "launcher exited 0 after a node died");
    let mut err = String::new();
    use std::io::Read;
    c.stderr.take().unwrap().read_to_string(&mut err).unwrap();
    assert!(
        err.contains("kinematics"),
        "the dead node is not named: {err}"
    );
    // The other nodes were stopped with it.
    std::thread::sleep(Duration::from_millis(500));
    assert!(
        others
            .iter()
            .all(|p| !std::path::Path::new(&format!("/proc/{p}")).exists()),
        "nodes left running"
    );
}

#[test]
fn a_node_named_by_respawn_is_started_again() {
    let mut g = Guard(
        Command::new(env!("CARGO_BIN_EXE_flexstage"))
            .args([
                "launch",
                "planar_3dof",
                "--respawn",
                "kinematics",
                "--respawn-delay",
                "0.2",
            ])
            .env("ROS_DOMAIN_ID", domain(3))
            .stderr(Stdio::null())
            .stdout(Stdio::null())
            .spawn()
            .unwrap(),
    );
    std::thread::sleep(Duration::from_secs(3));
    let launcher = g.0.id();
    let first = node_pids(launcher, "kinematics");
    assert_eq!(first.len(), 1, "kinematics processes {first:?}");
    Command::new("kill")
        .args(["-KILL", &first[0].to_string()])
        .status()
        .unwrap();
    let end = Instant::now() + Duration::from_secs(5);
    let again = loop {
        let p = node_pids(launcher, "kinematics");
        if !p.is_empty() && p != first {
            break p;
        }
        assert!(Instant::now() < end, "kinematics not respawned within 5 s");
        std::thread::sleep(Duration::from_millis(50));
    };
    assert_eq!(again.len(), 1);
    assert!(g.0.try_wait().unwrap().is_none(), "launcher ended");
}
