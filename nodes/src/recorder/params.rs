//! The recorder node's parameters, their validation, and the writer options they give.

use std::collections::BTreeMap;

use flexstage_rosbag::{Compression, Split, WriterOptions};
use serde::{Deserialize, Serialize};

use crate::NodeError;

/// Parameters of the recorder node.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RecorderParams {
    /// Bag directory to create (must not exist).
    pub output: String,
    /// Topics to record (relative names resolve in the stage namespace); empty = every topic
    /// discovery finds a publisher of.
    pub topics: Vec<String>,
    /// Only the topics whose resolved name matches this regex (empty = no filter).
    pub regex: String,
    /// Topics whose resolved name matches this regex are not recorded (empty = none).
    pub exclude: String,
    /// Directories of `<pkg>/msg/<Name>.msg` definitions, searched before AMENT_PREFIX_PATH.
    pub msg_path: Vec<String>,
    /// rosbag2 QoS override file (`/topic: {reliability: …, durability: …, history: …,
    /// depth: …}`); empty = none.
    pub qos_profile_overrides_path: String,
    /// Chunk compression: zstd | lz4 | none.
    pub compression: String,
    /// Compressor level (0 = default; zstd 1–22).
    pub compression_level: u32,
    /// Uncompressed chunk size [bytes].
    pub chunk_size_bytes: u64,
    /// Start the next .mcap file at this size [bytes] (0 = never).
    pub split_max_bytes: u64,
    /// Start the next .mcap file after this much recorded time [s] (0 = never).
    pub split_max_duration_s: f64,
    /// Complete the open chunk at least this often [s]: the most a SIGKILL loses.
    pub flush_interval_s: f64,
    /// Reader queue per topic [messages] (overflow is counted as lost).
    pub queue_depth: u32,
    /// Snapshot mode: buffer in memory, write to the bag only when `~/snapshot` is called.
    pub snapshot_mode: bool,
    /// Bound of the message cache between the DDS readers and the disk writer [bytes of CDR]
    /// (samples it refuses are counted lost), and of the snapshot buffer in snapshot mode.
    pub max_cache_size: u64,
    /// Snapshot buffer bound: span of reception times it keeps [s] (0 = size bound only).
    pub snapshot_duration_s: f64,
    /// Provenance: URDF file stored in the bag (empty = none).
    pub urdf_file: String,
    /// Provenance: params file stored in the bag (empty = none).
    pub params_file: String,
    /// Provenance: the run's noise seed (-1 = unknown).
    pub seed: i64,
    /// Provenance: free text describing the run.
    pub note: String,
}

impl Default for RecorderParams {
    fn default() -> Self {
        RecorderParams {
            output: String::new(),
            topics: vec![],
            regex: String::new(),
            exclude: String::new(),
            msg_path: vec![],
            qos_profile_overrides_path: String::new(),
            compression: "zstd".into(),
            compression_level: 0,
            chunk_size_bytes: 256 * 1024,
            split_max_bytes: 0,
            split_max_duration_s: 0.0,
            flush_interval_s: 1.0,
            queue_depth: 1000,
            snapshot_mode: false,
            max_cache_size: 100 * 1024 * 1024,
            snapshot_duration_s: 0.0,
            urdf_file: String::new(),
            params_file: String::new(),
            seed: -1,
            note: String::new(),
        }
    }
}

/// Smallest split size [bytes]: rosbag2's minimum (`max_bag_size` below it is refused there).
pub const MIN_SPLIT_BYTES: u64 = 86_016;

/// Shortest split duration [s]: shorter would write a file per message (rosbag2 has none, but
/// a file per 0.1 s is already 36 000 files an hour).
pub const MIN_SPLIT_DURATION_S: f64 = 0.1;

pub(super) fn validate(p: &RecorderParams) -> Result<(), String> {
    if p.output.trim().is_empty() {
        return Err("output must name the bag directory to create".into());
    }
    p.compression.parse::<Compression>()?;
    if p.compression_level > 22 {
        return Err(format!(
            "compression_level = {} must be in [0, 22]",
            p.compression_level
        ));
    }
    if !(1024..=64 * 1024 * 1024).contains(&p.chunk_size_bytes) {
        return Err(format!(
            "chunk_size_bytes = {} must be in [1024, 64 MiB]",
            p.chunk_size_bytes
        ));
    }
    if p.split_max_bytes != 0 && p.split_max_bytes < MIN_SPLIT_BYTES {
        return Err(format!(
            "split_max_bytes = {} is below rosbag2's minimum split size of {MIN_SPLIT_BYTES} bytes (0 = no split by size)",
            p.split_max_bytes
        ));
    }
    let d = p.split_max_duration_s;
    if !(d == 0.0 || (d >= MIN_SPLIT_DURATION_S && d.is_finite())) {
        return Err(format!(
            "split_max_duration_s = {d} must be 0 (no split by time) or in [{MIN_SPLIT_DURATION_S} s, ∞)"
        ));
    }
    if !(p.flush_interval_s > 0.0 && p.flush_interval_s <= 3600.0) {
        return Err(format!(
            "flush_interval_s = {} must be in (0, 3600]",
            p.flush_interval_s
        ));
    }
    // rosbag2's 0 (no cache, writes on the reading thread) is not offered: a stalled disk
    // would then stall the DDS readers, whose queues overflow in under a second.
    if !(1..=1 << 40).contains(&p.max_cache_size) {
        return Err(format!(
            "max_cache_size = {} must be in [1, 1 TiB] bytes",
            p.max_cache_size
        ));
    }
    if !(p.snapshot_duration_s >= 0.0 && p.snapshot_duration_s.is_finite()) {
        return Err(format!(
            "snapshot_duration_s = {} must be ≥ 0",
            p.snapshot_duration_s
        ));
    }
    if p.queue_depth == 0 {
        return Err("queue_depth must be ≥ 1".into());
    }
    regex::Regex::new(&p.regex).map_err(|e| format!("regex {:?}: {e}", p.regex))?;
    regex::Regex::new(&p.exclude).map_err(|e| format!("exclude {:?}: {e}", p.exclude))?;
    if !p.qos_profile_overrides_path.is_empty() {
        super::qos::load_overrides(&p.qos_profile_overrides_path)?;
    }
    Ok(())
}

/// The bag writer's options for `p`, with the run's `provenance`.
pub(super) fn writer_options(
    p: &RecorderParams,
    provenance: BTreeMap<String, String>,
) -> Result<WriterOptions, NodeError> {
    let compression: Compression = p.compression.parse().map_err(NodeError::Params)?;
    Ok(WriterOptions {
        chunk_size: p.chunk_size_bytes,
        compress: compression != Compression::None,
        lz4: compression == Compression::Lz4,
        compression_level: p.compression_level,
        split: Split {
            max_bytes: (p.split_max_bytes > 0).then_some(p.split_max_bytes),
            max_duration_ns: (p.split_max_duration_s > 0.0)
                .then(|| (p.split_max_duration_s * 1e9).round() as u64),
        },
        provenance,
    })
}
