//! `flexstage record`: the recorder node (flexstage_nodes::recorder) run in this process —
//! subscribes to a stage's topics over DDS and writes a rosbag2 directory until SIGINT or
//! `--duration`. Exits non-zero with the recorder's error (unwritable path, full disk).

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Arguments of `flexstage record`.
#[derive(clap::Args)]
pub struct RecordArgs {
    /// Bag directory to create (must not exist).
    #[arg(short, long)]
    output: PathBuf,
    /// Stage id (namespace of the topics).
    #[arg(long, default_value = "planar_3dof")]
    stage: String,
    /// Topics to record, comma separated (relative to the stage namespace or absolute);
    /// default: every topic discovery finds a publisher of.
    #[arg(long, value_delimiter = ',')]
    topics: Vec<String>,
    /// Only the topics whose full name matches this regex.
    #[arg(long)]
    regex: Option<String>,
    /// Topics whose full name matches this regex are not recorded.
    #[arg(long)]
    exclude: Option<String>,
    /// Directory of `<pkg>/msg/<Name>.msg` definitions (repeatable), searched before the
    /// interface packages under AMENT_PREFIX_PATH.
    #[arg(long)]
    msg_path: Vec<PathBuf>,
    /// rosbag2 QoS override YAML (`/topic: {reliability: reliable, durability: volatile,
    /// history: keep_last, depth: 10}`).
    #[arg(long)]
    qos_profile_overrides_path: Option<PathBuf>,
    /// Snapshot mode: keep messages in a ring buffer and write it to the bag when the
    /// recorder's `~/snapshot` service (std_srvs/srv/Trigger) is called.
    #[arg(long)]
    snapshot_mode: bool,
    /// Message cache between the DDS readers and the disk writer [bytes], as rosbag2's:
    /// disk stalls up to this much data lose nothing. Also the snapshot ring buffer's bound.
    #[arg(long, default_value_t = 100 * 1024 * 1024)]
    max_cache_size: u64,
    /// Snapshot ring buffer bound: the last this many seconds (0 = size bound only).
    #[arg(long, default_value_t = 0.0)]
    snapshot_duration: f64,
    /// Chunk compression: zstd, lz4 or none.
    #[arg(long, default_value = "zstd")]
    compression: String,
    /// Compressor level (0 = default; zstd 1–22).
    #[arg(long, default_value_t = 0)]
    compression_level: u32,
    /// Uncompressed chunk size [bytes].
    #[arg(long, default_value_t = 262_144)]
    chunk_size: u64,
    /// Split into a new .mcap file at this size [bytes] (at least 86 016, rosbag2's minimum).
    #[arg(long)]
    split_size: Option<u64>,
    /// Split into a new .mcap file after this much recorded time [s] (at least 0.1).
    #[arg(long)]
    split_duration: Option<f64>,
    /// Complete the open chunk at least this often [s] (the most a crash loses).
    #[arg(long, default_value_t = 1.0)]
    flush_interval: f64,
    /// Stop after this many seconds (0 = until SIGINT).
    #[arg(long, default_value_t = 0.0)]
    duration: f64,
    /// Provenance: the URDF file of the run.
    #[arg(long)]
    urdf: Option<PathBuf>,
    /// Provenance: the params file of the run.
    #[arg(long)]
    params: Option<PathBuf>,
    /// Provenance: the run's noise seed.
    #[arg(long)]
    seed: Option<u64>,
    /// Provenance: free text describing the run.
    #[arg(long)]
    note: Option<String>,
    /// Further ROS arguments for the recorder node (`--ros-args …`).
    #[arg(last = true)]
    ros_args: Vec<String>,
}

/// A YAML single-quoted string, so `-p key:=value` keeps any text a string.
fn quoted(s: &str) -> String {
    format!("'{}'", s.replace('\'', "''"))
}

/// The recorder node's ROS arguments for these options.
fn ros_argv(a: &RecordArgs) -> Vec<String> {
    let mut p: Vec<(String, String)> = vec![
        ("output".into(), quoted(&a.output.to_string_lossy())),
        ("compression".into(), quoted(&a.compression)),
        ("chunk_size_bytes".into(), a.chunk_size.to_string()),
        ("compression_level".into(), a.compression_level.to_string()),
        ("flush_interval_s".into(), format!("{:?}", a.flush_interval)),
        ("max_cache_size".into(), a.max_cache_size.to_string()),
    ];
    if !a.topics.is_empty() {
        let list: Vec<String> = a.topics.iter().map(|t| quoted(t)).collect();
        p.push(("topics".into(), format!("[{}]", list.join(", "))));
    }
    if let Some(r) = &a.regex {
        p.push(("regex".into(), quoted(r)));
    }
    if a.snapshot_mode {
        p.push(("snapshot_mode".into(), "true".into()));
        p.push((
            "snapshot_duration_s".into(),
            format!("{:?}", a.snapshot_duration),
        ));
    }
    if let Some(x) = &a.exclude {
        p.push(("exclude".into(), quoted(x)));
    }
    if !a.msg_path.is_empty() {
        let list: Vec<String> = a
            .msg_path
            .iter()
            .map(|d| quoted(&d.to_string_lossy()))
            .collect();
        p.push(("msg_path".into(), format!("[{}]", list.join(", "))));
    }
    if let Some(f) = &a.qos_profile_overrides_path {
        p.push((
            "qos_profile_overrides_path".into(),
            quoted(&f.to_string_lossy()),
        ));
    }
    if let Some(s) = a.split_size {
        p.push(("split_max_bytes".into(), s.to_string()));
    }
    if let Some(d) = a.split_duration {
        p.push(("split_max_duration_s".into(), format!("{d:?}")));
    }
    if let Some(u) = &a.urdf {
        p.push(("urdf_file".into(), quoted(&u.to_string_lossy())));
    }
    if let Some(f) = &a.params {
        p.push(("params_file".into(), quoted(&f.to_string_lossy())));
    }
    if let Some(s) = a.seed {
        p.push(("seed".into(), s.to_string()));
    }
    if let Some(n) = &a.note {
        p.push(("note".into(), quoted(n)));
    }
    let mut argv: Vec<String> = vec![
        "--ros-args".into(),
        "-r".into(),
        format!("__ns:=/{}", a.stage),
    ];
    for (k, v) in p {
        argv.push("-p".into());
        argv.push(format!("{k}:={v}"));
    }
    argv.push("--".into());
    argv.extend(a.ros_args.iter().cloned());
    argv
}

/// Run the recorder until SIGINT/SIGTERM or `--duration`.
pub fn run(a: RecordArgs) -> Result<(), String> {
    if !(a.duration >= 0.0 && a.duration.is_finite()) {
        return Err(format!("--duration {} s must be ≥ 0", a.duration));
    }
    // An unknown stage would record nothing: its namespace has no publisher.
    flexstage_nodes::launch::stage_nodes(&a.stage).map_err(|e| format!("--stage: {e}"))?;
    // Given explicitly, a split option must split: 0 is not "never" here.
    use flexstage_nodes::recorder::{MIN_SPLIT_BYTES, MIN_SPLIT_DURATION_S};
    if let Some(s) = a.split_size.filter(|&s| s < MIN_SPLIT_BYTES) {
        return Err(format!(
            "--split-size {s}: below rosbag2's minimum split size of {MIN_SPLIT_BYTES} bytes"
        ));
    }
    if let Some(d) = a
        .split_duration
        .filter(|&d| !(d >= MIN_SPLIT_DURATION_S && d.is_finite()))
    {
        return Err(format!(
            "--split-duration {d}: must be at least {MIN_SPLIT_DURATION_S} s"
        ));
    }
    let stop = Arc::new(AtomicBool::new(false));
    let s = stop.clone();
    ctrlc::set_handler(move || s.store(true, Ordering::Relaxed))
        .map_err(|e| format!("signal handler: {e}"))?;
    if a.duration > 0.0 {
        let (s, d) = (stop.clone(), a.duration);
        std::thread::spawn(move || {
            std::thread::sleep(std::time::Duration::from_secs_f64(d));
            s.store(true, Ordering::Relaxed);
        });
    }
    let ns = format!("/{}", a.stage);
    flexstage_nodes::recorder::run_in(&ns, &ros_argv(&a), stop).map_err(|e| e.to_string())
}
