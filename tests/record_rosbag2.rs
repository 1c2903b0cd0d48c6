//! `flexstage record` like rosbag2's, against real rclpy publishers and the Python bag readers:
//! each topic's offered QoS from discovery in the bag and a compatible subscription (as the
//! ROS graph reports it), schemas and RIHS01 hashes of types found through AMENT_PREFIX_PATH
//! and `--msg-path` (hash checked against the rosidl generator's own output), a type without a
//! definition recorded as raw CDR with a warning, `--exclude`, and a QoS override file (good
//! and bad).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use serde_json::Value;

fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn python() -> PathBuf {
    let p = workspace().join(".venv/bin/python");
    assert!(p.exists(), "{} missing: run scripts/test.sh", p.display());
    p
}

fn peer() -> PathBuf {
    workspace().join("tests/peer/record_rosbag2_peer.py")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("flexstage-rb2-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The generator's RIHS01 of a venv type (`share/<pkg>/msg/<Name>.json`).
fn generator_hash(pkg: &str, name: &str) -> String {
    let f = workspace().join(format!(".venv/share/{pkg}/msg/{name}.json"));
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&f).unwrap()).unwrap();
    v["type_hashes"][0]["hash_string"]
        .as_str()
        .unwrap()
        .to_string()
}

/// Copy the venv's `<pkg>/msg/<name>.msg` to `dir/<pkg>/msg/`.
fn copy_msg(dir: &Path, pkg: &str, name: &str) {
    let to = dir.join(pkg).join("msg");
    std::fs::create_dir_all(&to).unwrap();
    let from = workspace().join(format!(".venv/share/{pkg}/msg/{name}.msg"));
    std::fs::copy(from, to.join(format!("{name}.msg"))).unwrap();
}

#[test]
fn discovered_qos_installed_definitions_raw_fallback_exclude_and_overrides() {
    let n = 200;
    let dom = (30 + std::process::id() % 150).to_string();
    let dir = scratch("all");
    let bag = dir.join("bag");
    // std_msgs/String only through an ament prefix, Twist (+ Vector3) only through
    // --msg-path, std_msgs/Int32 nowhere.
    copy_msg(&dir.join("prefix/share"), "std_msgs", "String");
    copy_msg(&dir.join("msgs"), "geometry_msgs", "Twist");
    copy_msg(&dir.join("msgs"), "geometry_msgs", "Vector3");
    let overrides = dir.join("overrides.yaml");
    std::fs::write(
        &overrides,
        "/rq/overridden: {reliability: best_effort, durability: volatile, history: keep_last, depth: 3}\n",
    )
    .unwrap();
    let rec = Command::new(env!("CARGO_BIN_EXE_flexstage"))
        .args(["record", "--regex", "^/rq/", "--exclude", "excluded$", "-o"])
        .arg(&bag)
        .arg("--msg-path")
        .arg(dir.join("msgs"))
        .arg("--qos-profile-overrides-path")
        .arg(&overrides)
        .env("ROS_DOMAIN_ID", &dom)
        .env("AMENT_PREFIX_PATH", dir.join("prefix"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let out = Command::new(python())
        .arg(peer())
        .args(["publish", "/rq", &n.to_string()])
        .env("ROS_DOMAIN_ID", &dom)
        .env("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        .output()
        .unwrap();
    let _ = Command::new("kill")
        .args(["-INT", &rec.id().to_string()])
        .status();
    let rec = rec.wait_with_output().unwrap();
    let (rout, rerr) = (
        String::from_utf8_lossy(&rec.stdout),
        String::from_utf8_lossy(&rec.stderr),
    );
    let pubout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{pubout}{}\nrecorder: {rout}{rerr}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(rec.status.success(), "{rout}{rerr}");
    let p: Value = serde_json::from_str(pubout.lines().last().unwrap()).unwrap();
    // The recorder's readers as the ROS graph sees them.
    let r = &p["readers"];
    assert_eq!(r["reliable"][0][0], "RELIABLE", "{r}");
    assert_eq!(r["best_effort"][0][0], "BEST_EFFORT", "{r}");
    assert_eq!(r["latched"][0][0], "RELIABLE", "{r}");
    assert_eq!(r["latched"][0][1], "TRANSIENT_LOCAL", "{r}");
    assert_eq!(r["reliable"][0][1], "VOLATILE", "{r}");
    assert_eq!(r["overridden"][0][0], "BEST_EFFORT", "{r}");
    assert_eq!(p["excluded_subscribers"], 0, "--exclude: {p}");
    // Raw fallback said so, naming topic and type.
    assert!(
        rerr.contains("warning: recording /rq/int (std_msgs/msg/Int32) as raw CDR"),
        "{rerr}"
    );

    let out = Command::new(python())
        .arg(peer())
        .arg("read")
        .arg(&bag)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let meta = &v["meta"];
    assert!(meta.get("/rq/excluded").is_none(), "{meta}");
    assert_eq!(
        meta["/rq/reliable"]["hash"],
        generator_hash("std_msgs", "String")
    );
    assert_eq!(
        meta["/rq/twist"]["hash"],
        generator_hash("geometry_msgs", "Twist")
    );
    assert!(
        meta["/rq/twist"]["schema"]
            .as_str()
            .unwrap()
            .contains("MSG: geometry_msgs/Vector3\n"),
        "{meta}"
    );
    assert_eq!(meta["/rq/int"]["schema"], "", "raw: no schema");
    let qos = |t: &str| meta[t]["qos"].as_str().unwrap().to_string();
    assert!(
        qos("/rq/reliable").contains("reliability: 1\n  durability: 2"),
        "{meta}"
    );
    assert!(
        qos("/rq/best_effort").contains("reliability: 2\n  durability: 2"),
        "{meta}"
    );
    assert!(
        qos("/rq/latched").contains("reliability: 1\n  durability: 1"),
        "{meta}"
    );
    // The offered (publisher's) QoS is stored, not the override.
    assert!(qos("/rq/overridden").contains("reliability: 1"), "{meta}");
    let yaml = std::fs::read_to_string(bag.join("metadata.yaml")).unwrap();
    assert!(yaml.contains("reliability: 2"), "{yaml}");
    let vals = |reader: &str, t: &str| v[reader][t]["values"].as_array().cloned().unwrap();
    let strings: Vec<Value> = (0..n).map(|i| format!("reliable {i}").into()).collect();
    assert_eq!(vals("mcap", "/rq/reliable"), strings);
    let ints: Vec<Value> = (0..n).map(|i| (-7 * i).into()).collect();
    assert_eq!(vals("mcap", "/rq/int"), ints, "raw CDR bytes as published");
    let twists: Vec<Value> = (0..n).map(|i| (0.5 * i as f64).into()).collect();
    assert_eq!(vals("mcap", "/rq/twist"), twists);
    let latched = vals("mcap", "/rq/latched").len();
    assert_eq!(latched, n as usize);
    let be = vals("mcap", "/rq/best_effort").len();
    assert!(
        be >= n as usize * 9 / 10 && be <= n as usize,
        "{be} best effort"
    );
    // rosbags reads the bag too (the raw topic's bytes as they are: rosbags would take its
    // empty schema for an empty message).
    assert!(v.get("rosbags_error").is_none(), "{}", v["rosbags_error"]);
    assert_eq!(vals("rosbags", "/rq/reliable"), strings);
    assert_eq!(vals("rosbags", "/rq/twist"), twists);
    assert_eq!(vals("rosbags", "/rq/int"), ints);
}

#[test]
fn bad_qos_override_file_is_a_clear_error() {
    let dir = scratch("badqos");
    let f = dir.join("o.yaml");
    std::fs::write(&f, "/a/b: {reliability: sometimes, depth: 10}\n").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_flexstage"))
        .args(["record", "--duration", "1", "-o"])
        .arg(dir.join("bag"))
        .arg("--qos-profile-overrides-path")
        .arg(&f)
        .env(
            "ROS_DOMAIN_ID",
            (30 + std::process::id() % 150 + 1).to_string(),
        )
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains(&f.display().to_string()) && err.contains("/a/b") && err.contains("sometimes"),
        "{err}"
    );
    assert!(!dir.join("bag").exists(), "no bag for a bad configuration");
}

/// Snapshot-mode recording of /dfm_1dof/data (a stage namespace: `record` refuses an unknown
/// stage; no node set runs in the test's domain) with `extra` bounds; (peer's report, mcap rows
/// [index, log time ns, bytes], rosbags indices).
fn snapshot_run(name: &str, offset: u32, extra: &[&str]) -> (Value, Vec<[u64; 3]>, Vec<u64>) {
    let dom = (30 + (std::process::id() + offset) % 150).to_string();
    let dir = scratch(name);
    let bag = dir.join("bag");
    let rec = Command::new(env!("CARGO_BIN_EXE_flexstage"))
        .args([
            "record",
            "--stage",
            "dfm_1dof",
            "--topics",
            "data",
            "--snapshot-mode",
            "-o",
        ])
        .arg(&bag)
        .args(extra)
        .env("ROS_DOMAIN_ID", &dom)
        .env("AMENT_PREFIX_PATH", workspace().join(".venv"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let out = Command::new(python())
        .arg(workspace().join("tests/peer/record_snapshot_peer.py"))
        .args(["publish", "/dfm_1dof", "2.5"])
        .env("ROS_DOMAIN_ID", &dom)
        .env("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        .output()
        .unwrap();
    let _ = Command::new("kill")
        .args(["-INT", &rec.id().to_string()])
        .status();
    let rec = rec.wait_with_output().unwrap();
    let pubout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && rec.status.success(),
        "{pubout}{}\nrecorder: {}{}",
        String::from_utf8_lossy(&out.stderr),
        String::from_utf8_lossy(&rec.stdout),
        String::from_utf8_lossy(&rec.stderr)
    );
    let p: Value = serde_json::from_str(pubout.lines().last().unwrap()).unwrap();
    let out = Command::new(python())
        .arg(workspace().join("tests/peer/record_snapshot_peer.py"))
        .arg("read")
        .arg(&bag)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let rows: Vec<[u64; 3]> = serde_json::from_value(v["mcap"].clone()).unwrap();
    let rb: Vec<u64> = serde_json::from_value(v["rosbags"].clone()).unwrap();
    (p, rows, rb)
}

/// The snapshot is the newest messages up to the call, without a gap, read alike by both
/// readers.
fn check_snapshot(p: &Value, rows: &[[u64; 3]], rb: &[u64]) {
    assert_eq!(p["success"], true, "{p}");
    let idx: Vec<u64> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(idx, rb, "mcap and rosbags read the same messages");
    let last = p["last_before_call"].as_u64().unwrap();
    assert_eq!(
        *idx.last().unwrap(),
        last,
        "the snapshot ends at the call: {p}"
    );
    let first = idx[0];
    assert_eq!(idx, (first..=last).collect::<Vec<_>>(), "no gap");
    assert!(
        p["message"]
            .as_str()
            .unwrap()
            .starts_with(&format!("{} messages", idx.len())),
        "{p}"
    );
}

#[test]
fn snapshot_mode_dumps_the_last_seconds_on_the_service_call() {
    let (p, rows, rb) = snapshot_run("snapdur", 7, &["--snapshot-duration", "1.0"]);
    check_snapshot(&p, &rows, &rb);
    let span_s = (rows.last().unwrap()[1] - rows[0][1]) as f64 * 1e-9;
    // 2.5 s were published at 200 Hz: the buffer kept 1 s of them (one period of slack).
    assert!((0.99..=1.0).contains(&span_s), "span {span_s} s");
    assert!((190..=202).contains(&rows.len()), "{} messages", rows.len());
}

#[test]
fn snapshot_mode_dumps_the_last_bytes_on_the_service_call() {
    let max = 3000u64;
    let (p, rows, rb) = snapshot_run("snapsize", 9, &["--max-cache-size", "3000"]);
    check_snapshot(&p, &rows, &rb);
    let bytes: u64 = rows.iter().map(|r| r[2]).sum();
    let biggest = rows.iter().map(|r| r[2]).max().unwrap();
    assert!(
        bytes <= max && bytes + biggest > max,
        "{bytes} bytes held, bound {max}"
    );
}
