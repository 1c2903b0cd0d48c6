//! `flexstage record` (the recorder node) against a real rclpy publisher: every message it
//! published is decoded, with its values, by Python `rosbags` (directory form) and `mcap` +
//! `mcap-ros2-support` — split bags included; a recorder killed with SIGKILL leaves a bag
//! readable up to its last completed chunk; an unwritable path or a full disk is a clear error
//! and a non-zero exit, and what was written stays readable.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

/// One recording at a time: each runs DDS participants in real time on a 2-core machine.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn python() -> PathBuf {
    let p = workspace().join(".venv/bin/python");
    assert!(p.exists(), "{} missing: run scripts/test.sh", p.display());
    p
}

/// A DDS domain per test and process.
fn domain(offset: u32) -> String {
    (20 + (std::process::id() * 11 + offset) % 200).to_string()
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("flexstage-record-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Killed when the test ends, whatever happens.
struct Proc(Option<Child>);

impl Drop for Proc {
    fn drop(&mut self) {
        if let Some(c) = self.0.as_mut() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

impl Proc {
    fn id(&self) -> u32 {
        self.0.as_ref().expect("running").id()
    }
    fn sigkill(&mut self) {
        let c = self.0.as_mut().expect("running");
        c.kill().unwrap();
        c.wait().unwrap();
    }
}

fn record(dom: &str, bag: &Path, extra: &[&str]) -> Proc {
    Proc(Some(
        Command::new(env!("CARGO_BIN_EXE_flexstage"))
            .arg("record")
            .arg("-o")
            .arg(bag)
            .args(["--topics", "setpoint,joint_states"])
            .args(extra)
            .env("ROS_DOMAIN_ID", dom)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start flexstage record"),
    ))
}

fn publisher(dom: &str, n: &str, rate: &str, forever: bool) -> Proc {
    let mut c = Command::new(python());
    c.arg(workspace().join("tests/peer/record_publisher.py"))
        .args(["/planar_3dof", n, rate])
        .env("ROS_DOMAIN_ID", dom)
        .env("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    if forever {
        c.arg("forever");
    }
    Proc(Some(c.spawn().expect("start the rclpy publisher")))
}

fn sigint(p: &Proc) {
    let ok = Command::new("kill")
        .args(["-INT", &p.id().to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
}

/// Wait for the process to exit: (success, stdout, stderr).
fn finish(mut p: Proc) -> (bool, String, String) {
    let out = p.0.take().expect("running").wait_with_output().unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

fn read_bag(bag: &Path, stream: bool) -> Value {
    let mut c = Command::new(python());
    c.arg(workspace().join("tests/peer/record_read.py"))
        .arg(bag);
    if stream {
        c.arg("stream");
    }
    let out = c.output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

const TOPICS: [&str; 2] = ["/planar_3dof/setpoint", "/planar_3dof/joint_states"];

/// Record `n` messages per topic at `rate` [Hz] from rclpy; both readers must see exactly
/// them.
fn rclpy_round_trip(
    name: &str,
    offset: u32,
    (n, rate): (u64, u64),
    extra: &[&str],
) -> (Value, String, PathBuf) {
    let _one = SERIAL.lock().unwrap_or_else(|p| p.into_inner());
    let dom = domain(offset);
    let dir = scratch(name);
    let bag = dir.join("bag");
    let rec = record(&dom, &bag, extra);
    let (ok, out, err) = finish(publisher(&dom, &n.to_string(), &rate.to_string(), false));
    assert!(
        ok && out.contains(&format!("\"published\": {n}")),
        "{out}{err}"
    );
    sigint(&rec);
    let (ok, out, err) = finish(rec);
    assert!(ok, "recorder failed: {out}{err}");
    let v = read_bag(&bag, false);
    for reader in ["rosbags", "mcap"] {
        for t in TOPICS {
            let d = &v[reader][t];
            assert_eq!(d["count"], n, "{reader} {t}: {d}");
            assert_eq!(d["distinct"], n, "{reader} {t}: {d}");
            assert_eq!(
                (d["min"].clone(), d["max"].clone()),
                (0.into(), (n - 1).into())
            );
            assert_eq!(
                d["mismatches"], 0,
                "{reader} {t}: values differ from the published"
            );
        }
    }
    assert_eq!(v["profiles"], serde_json::json!(["ros2"]));
    for t in TOPICS {
        assert_eq!(
            v["channel_metadata_ok"][t], true,
            "{t}: encodings/qos/type hash"
        );
    }
    assert!(
        out.contains(&format!("{} messages", 2 * n)) && out.contains(", 0 lost"),
        "{out}"
    );
    (v, out, bag)
}

fn metadata(bag: &Path) -> String {
    std::fs::read_to_string(bag.join("metadata.yaml")).expect("metadata.yaml")
}

#[test]
fn rclpy_messages_recorded_split_by_size_lz4_are_read_back_exactly() {
    // rosbag2's smallest split, 86 016 bytes, of ~250 kB of lz4 chunks.
    let (v, _, bag) = rclpy_round_trip(
        "size",
        1,
        (2000, 500),
        &[
            "--split-size",
            "86016",
            "--chunk-size",
            "4096",
            "--compression",
            "lz4",
        ],
    );
    let files = v["files"].as_array().unwrap();
    assert!(files.len() >= 2, "86 kB split: {files:?}");
    let meta = metadata(&bag);
    for f in files {
        assert!(
            meta.contains(&format!("    - path: {}\n", f.as_str().unwrap())),
            "{meta}"
        );
    }
    // Every file's chunks are lz4 (read by the Rust mcap crate's summary).
    for f in files {
        let bytes = std::fs::read(bag.join(f.as_str().unwrap())).unwrap();
        let s = mcap::Summary::read(&bytes).unwrap().expect("summary");
        assert!(!s.chunk_indexes.is_empty());
        assert!(s.chunk_indexes.iter().all(|c| c.compression == "lz4"));
        assert_eq!(
            mcap::MessageStream::new(&bytes).unwrap().count() as u64,
            s.stats.as_ref().unwrap().message_count
        );
    }
    // Per-file counts add up; drops are reported as zero, not omitted.
    let per_file: u64 = meta
        .split("  files:\n")
        .nth(1)
        .unwrap()
        .lines()
        .filter_map(|l| l.trim().strip_prefix("message_count: "))
        .map(|n| n.parse::<u64>().unwrap())
        .sum();
    assert_eq!(per_file, 4000);
    assert!(meta.contains("flexstage_dropped_messages: '0'"));
}

#[test]
fn rclpy_messages_recorded_split_by_duration_zstd_keep_provenance() {
    let (v, _, bag) = rclpy_round_trip(
        "duration",
        2,
        (600, 300),
        &[
            "--split-duration",
            "0.5",
            "--seed",
            "42",
            "--urdf",
            "urdf/planar_3dof.urdf",
            "--note",
            "test run",
        ],
    );
    // 600 messages at 300 Hz = 2 s → at least 4 files of 0.5 s.
    let files = v["files"].as_array().unwrap().len();
    assert!(files >= 4, "{files} files");
    let meta = metadata(&bag);
    assert!(meta.contains("    seed: '42'\n") && meta.contains("    run: test run\n"));
    assert!(meta.contains("<robot"), "URDF text in custom_data");
    let bytes = std::fs::read(bag.join("bag_0.mcap")).unwrap();
    let s = mcap::Summary::read(&bytes).unwrap().unwrap();
    assert!(s.chunk_indexes.iter().all(|c| c.compression == "zstd"));
}

fn mcap_files(bag: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(bag)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "mcap"))
        .collect();
    v.sort();
    v
}

/// Messages our mcap crate streams from a file without a summary, until the damaged tail.
fn stream_count(path: &Path) -> usize {
    let bytes = std::fs::read(path).unwrap();
    let mut n = 0;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        match m {
            Ok(_) => n += 1,
            Err(_) => break,
        }
    }
    n
}

fn wait_for_size(path: &Path, bytes: u64, within: Duration) {
    let t0 = Instant::now();
    while std::fs::metadata(path).map(|m| m.len()).unwrap_or(0) < bytes {
        assert!(
            t0.elapsed() < within,
            "{} never reached {bytes} bytes",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// Per-topic counts both Python readers (rosbags, mcap indexed) give, checked for values,
/// duplicates and gaps on the reliable topic; equal between the two readers.
fn full_read_counts(bag: &Path) -> Vec<u64> {
    let v = read_bag(bag, false);
    let mut counts = Vec::new();
    for t in TOPICS {
        let (a, b) = (&v["rosbags"][t], &v["mcap"][t]);
        let n = a["count"].as_u64().unwrap_or(0);
        assert!(n >= 50, "{t}: only {n} messages readable: {v}");
        assert_eq!(a["count"], b["count"], "{t}: rosbags vs mcap: {v}");
        for d in [a, b] {
            assert_eq!(d["mismatches"], 0, "{t}: {d}");
            assert_eq!(d["distinct"], d["count"], "{t}: duplicates");
        }
        counts.push(n);
    }
    // The reliable topic arrives complete and in order: 0..n-1 with no gap.
    let sp = &v["rosbags"][TOPICS[0]];
    assert_eq!(sp["min"], 0);
    assert_eq!(
        sp["max"].as_u64().unwrap() + 1,
        sp["count"].as_u64().unwrap()
    );
    counts
}

fn reindex(bag: &Path) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_flexstage"))
        .args(["bag", "reindex"])
        .arg(bag)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    text
}

/// Messages metadata.yaml lists in its `files:` entries.
fn listed(meta: &str) -> u64 {
    meta.split("  files:\n")
        .nth(1)
        .unwrap()
        .lines()
        .filter_map(|l| l.trim().strip_prefix("message_count: "))
        .map(|n| n.parse::<u64>().unwrap())
        .sum()
}

#[test]
fn sigkill_leaves_a_bag_the_standard_readers_open_before_and_after_reindex() {
    let _one = SERIAL.lock().unwrap_or_else(|p| p.into_inner());
    let dom = domain(3);
    let dir = scratch("kill");
    let bag = dir.join("bag");
    let mut rec = record(
        &dom,
        &bag,
        &["--chunk-size", "4096", "--flush-interval", "0.2"],
    );
    let _pub = publisher(&dom, "0", "300", true);
    wait_for_size(&bag.join("bag_0.mcap"), 30_000, Duration::from_secs(60));
    rec.sigkill(); // no handler runs: the files and metadata.yaml are as of the last flush
    let meta = metadata(&bag);
    assert!(meta.contains("flexstage_recording"), "{meta}");
    // Before reindex: rosbags (through metadata.yaml) and the indexed mcap reader.
    let before = full_read_counts(&bag);
    let total: u64 = before.iter().sum();
    let ours: usize = mcap_files(&bag).iter().map(|p| stream_count(p)).sum();
    assert_eq!(
        ours as u64, total,
        "our mcap stream and Python's see the same messages"
    );
    assert_eq!(
        listed(&meta),
        total,
        "metadata.yaml lists what is on disk: {meta}"
    );
    let text = reindex(&bag);
    assert!(text.contains("metadata.yaml rewritten"), "{text}");
    assert_eq!(full_read_counts(&bag), before);
    let meta = metadata(&bag);
    assert!(!meta.contains("flexstage_recording") && meta.contains("flexstage_reindexed"));
    assert_eq!(listed(&meta), total);
    // A file cut mid-chunk (power loss): no footer; reindex rewrites it and both readers open
    // it, with every message of the chunks before the cut.
    let file = bag.join("bag_0.mcap");
    let bytes = std::fs::read(&file).unwrap();
    std::fs::write(&file, &bytes[..bytes.len() * 7 / 10]).unwrap();
    let kept = stream_count(&file) as u64;
    assert!(
        kept > 50 && kept < total,
        "{kept} of {total} before the cut"
    );
    let text = reindex(&bag);
    assert!(text.contains("rewritten"), "{text}");
    let after: u64 = full_read_counts(&bag).iter().sum();
    assert_eq!(after, kept, "every message before the cut, no more");
    assert_eq!(listed(&metadata(&bag)), kept);
}

#[test]
fn unwritable_path_is_a_clear_error() {
    let dir = scratch("unwritable");
    let file = dir.join("not_a_dir");
    std::fs::write(&file, "x").unwrap();
    let bag = file.join("bag");
    let out = Command::new(env!("CARGO_BIN_EXE_flexstage"))
        .args(["record", "--duration", "1", "-o"])
        .arg(&bag)
        .env("ROS_DOMAIN_ID", domain(4))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains(&bag.display().to_string()) && err.contains("Not a directory"),
        "{err}"
    );
}

#[test]
fn full_disk_is_a_clear_error_and_what_was_written_stays_readable() {
    let _one = SERIAL.lock().unwrap_or_else(|p| p.into_inner());
    let dom = domain(5);
    let dir = scratch("full");
    let bag = dir.join("bag");
    // RLIMIT_FSIZE of 48 KiB with SIGXFSZ ignored: writes past it fail with EFBIG, as on a
    // full disk (ENOSPC takes the same path).
    let script = format!(
        "trap '' XFSZ; ulimit -f 48; exec '{}' record -o '{}' --topics setpoint,joint_states --chunk-size 4096",
        env!("CARGO_BIN_EXE_flexstage"),
        bag.display()
    );
    let rec = Proc(Some(
        Command::new("bash")
            .args(["-c", &script])
            .env("ROS_DOMAIN_ID", &dom)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap(),
    ));
    let _pub = publisher(&dom, "0", "300", true);
    let (ok, _, err) = finish(rec);
    assert!(!ok, "the recorder must exit non-zero");
    let file = bag.join("bag_0.mcap");
    assert!(
        err.contains(&file.display().to_string()) && err.contains("File too large"),
        "{err}"
    );
    assert!(err.contains("what was written is kept in"), "{err}");
    let v = read_bag(&bag, true);
    let streamed: usize = stream_count(&file);
    let mut total = 0;
    for t in TOPICS {
        let d = &v["mcap"][t];
        assert!(d["count"].as_u64().unwrap() >= 50, "{t}: {v}");
        assert_eq!(d["mismatches"], 0);
        total += d["count"].as_u64().unwrap() as usize;
    }
    assert_eq!(streamed, total);
    // metadata.yaml (small, under the limit) lists exactly what is readable and the loss.
    let meta = metadata(&bag);
    assert!(meta.contains("flexstage_incomplete"), "{meta}");
    let listed: usize = meta
        .split("  files:\n")
        .nth(1)
        .unwrap()
        .lines()
        .filter_map(|l| l.trim().strip_prefix("message_count: "))
        .map(|n| n.parse::<usize>().unwrap())
        .sum();
    // Never claims what cannot be read. It may list fewer: when the limit hits just after a
    // chunk's bytes landed (in the index records that follow), that chunk is readable but was
    // counted as lost.
    assert!(
        listed <= total && listed + 200 >= total,
        "{listed} listed, {total} readable: {meta}"
    );
    let dropped: u64 = meta
        .lines()
        .find_map(|l| l.trim().strip_prefix("flexstage_dropped_messages: "))
        .map(|s| s.trim_matches('\'').parse().unwrap())
        .unwrap();
    assert!(
        dropped >= 1,
        "the messages of the failed chunk are counted: {meta}"
    );
}
