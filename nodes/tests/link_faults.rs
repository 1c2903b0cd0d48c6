//! The planar node set split across two network namespaces, the way a stage's electronics and
//! its control computer are split across hosts: stage_sim and ppca_driver (with an rclpy
//! observer of their actuator outputs) in namespace A, sensor_fusion, kinematics, controller
//! and the rclpy user in namespace B. The only path between them is a third namespace M
//! holding a lossy, jittering Ethernet relay (tests/peer/link_relay.py; the kernel here has no
//! `tc netem`), joined to A and B by veth pairs. Every DDS participant is on its namespace's
//! veth address (FLEXSTAGE_DDS_ADDRESS; Fast DDS peers on UDP only, so its shared-memory
//! transport cannot bypass the link). The namespaces have no route out of this machine.
//!
//! The checks (tests/peer/link_fault_peer.py): link cut → every PPCA in SAFE_STATE within
//! 50 ms at the driver; restored → commanded again without a restart; 10 % loss + 20 ms
//! jitter → inside the limits and a degraded status on /diagnostics.
//!
//! Needs root (network namespaces); as any other user it says so and does not run.

use std::process::{Child, Command, Stdio};

mod harness;

use harness::*;

/// The namespaces and the processes in them; everything is removed on drop.
struct Link {
    names: [String; 3],
    procs: Vec<Child>,
}

impl Drop for Link {
    fn drop(&mut self) {
        for c in self.procs.iter_mut() {
            let _ = c.kill();
            let _ = c.wait();
        }
        for n in &self.names {
            let _ = Command::new("ip").args(["netns", "del", n]).status();
        }
    }
}

fn ip(args: &[&str]) {
    let out = Command::new("ip").args(args).output().expect("run ip");
    assert!(
        out.status.success(),
        "ip {}: {}",
        args.join(" "),
        String::from_utf8_lossy(&out.stderr)
    );
}

fn is_root() -> bool {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("Uid:"))
                .and_then(|v| v.split_whitespace().next().map(|u| u == "0"))
        })
        .unwrap_or(false)
}

/// Namespaces A (10.216.0.1), B (10.216.0.2) and the relay's M between them.
fn build_link(tag: &str) -> Link {
    let names = ["a", "b", "m"].map(|n| format!("fs{n}{tag}"));
    let link = Link {
        names: names.clone(),
        procs: Vec::new(),
    };
    let [a, b, m] = &names;
    for n in &names {
        ip(&["netns", "add", n]);
        ip(&["-n", n, "link", "set", "dev", "lo", "up"]);
    }
    for (ns, addr, side) in [(a, "10.216.0.1/24", "ma"), (b, "10.216.0.2/24", "mb")] {
        ip(&[
            "-n", m, "link", "add", "name", side, "type", "veth", "peer", "name", "v0",
        ]);
        ip(&["-n", m, "link", "set", "dev", "v0", "netns", ns]);
        ip(&["-n", m, "link", "set", "dev", side, "up"]);
        ip(&["-n", ns, "addr", "add", addr, "dev", "v0"]);
        ip(&["-n", ns, "link", "set", "dev", "v0", "up"]);
        // Multicast discovery goes out of v0: the namespaces have no other route.
        ip(&["-n", ns, "route", "add", "224.0.0.0/4", "dev", "v0"]);
    }
    link
}

fn in_ns(ns: &str, exe: &std::path::Path, args: &[String], env: &[(&str, String)]) -> Child {
    let mut c = Command::new("ip");
    c.args(["netns", "exec", ns]).arg(exe).args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    c.stdout(Stdio::null()).spawn().expect("start in namespace")
}

#[test]
fn cut_restored_and_lossy_link_between_drivers_and_controller() {
    if !is_root() {
        // Network namespaces and veth pairs need CAP_NET_ADMIN; CI here runs as root.
        println!("link_faults: skipped, not root (ip netns needs CAP_NET_ADMIN)");
        return;
    }
    let _one_at_a_time = serial();
    let dom = domain(16);
    let tag = std::process::id().to_string();
    let mut link = build_link(&tag);
    let [a, b, m] = link.names.clone();
    let dir = std::env::temp_dir().join(format!("flexstage-link-{tag}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("work directory");
    let (control, relay_log, observed) = (
        dir.join("mode"),
        dir.join("relay.log"),
        dir.join("observed.log"),
    );
    std::fs::write(&control, "pass\n").unwrap();
    std::fs::write(&relay_log, "").unwrap();
    let path = |p: &std::path::Path| p.to_string_lossy().into_owned();
    let relay = workspace().join("tests/peer/link_relay.py");
    let relay_args = ["ma", "mb", &path(&control), &path(&relay_log)].map(String::from);
    let py = python();
    link.procs.push(in_ns(
        &m,
        &py,
        &[&[path(&relay)], &relay_args[..]].concat(),
        &[],
    ));
    let params = workspace().join("params/planar_3dof.yaml");
    let node_args = vec!["--ros-args".into(), "--params-file".into(), path(&params)];
    let py_env = |addr: &str| {
        let mut e = interfaces_env();
        e.extend([
            ("ROS_DOMAIN_ID", dom.clone()),
            ("FASTDDS_BUILTIN_TRANSPORTS", "UDPv4".into()),
            ("FLEXSTAGE_DDS_ADDRESS", addr.into()),
        ]);
        e
    };
    for (ns, addr, roles) in [
        (&a, "10.216.0.1", &["stage_sim", "ppca_driver"][..]),
        (
            &b,
            "10.216.0.2",
            &["sensor_fusion", "kinematics", "controller"][..],
        ),
    ] {
        for r in roles {
            let env = [
                ("ROS_DOMAIN_ID", dom.clone()),
                ("FLEXSTAGE_DDS_ADDRESS", addr.to_string()),
            ];
            let mut args = node_args.clone();
            if *r == "controller" {
                // The paper's gains assume a loop of one 0.8 ms period; through the relay (a
                // Python process) the loop's delay is milliseconds, which they do not survive.
                // A 4 Hz integral crossover keeps ~90° of phase margin at 10 ms of delay.
                args.extend(["-p", "kp:=0.4", "-p", "ki:=30.0", "-p", "kd:=0.0"].map(String::from));
            }
            link.procs
                .push(in_ns(ns, std::path::Path::new(bin(r)), &args, &env));
        }
    }
    let observer = workspace().join("tests/peer/link_observer.py");
    link.procs.push(in_ns(
        &a,
        &py,
        &[path(&observer), path(&observed)],
        &py_env("10.216.0.1"),
    ));
    let mut peer = Command::new("ip");
    peer.args(["netns", "exec", &b])
        .arg(&py)
        .arg(workspace().join("tests/peer/link_fault_peer.py"))
        .env("FLEXSTAGE_LINK_CONTROL", path(&control))
        .env("FLEXSTAGE_LINK_LOG", path(&relay_log))
        .env("FLEXSTAGE_OBSERVER_LOG", path(&observed));
    for (k, v) in py_env("10.216.0.2") {
        peer.env(k, v);
    }
    let out = peer.output().expect("run the link fault peer");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    println!("link_fault_peer.py:\n{text}");
    for c in link.procs.iter_mut() {
        assert!(
            c.try_wait().expect("status").is_none(),
            "a node, the relay or the observer died during the test:\n{text}"
        );
    }
    assert!(
        out.status.success() && text.contains("peer: all checks passed"),
        "link fault peer failed:\n{text}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
