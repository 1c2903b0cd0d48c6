//! Reading a bag: a rosbag2 directory (`metadata.yaml` + one or more `.mcap`, split bags in
//! `relative_file_paths` order; without metadata.yaml — a killed recorder — every `*.mcap` in
//! split-index order) or a single `.mcap` file.
//!
//! Each file is read by [`crate::scan`]: record by record, with the summary's schemas,
//! channels and chunk index when the footer is intact, so a file whose recorder died (no
//! summary, no footer) still gives every complete chunk, and a damaged chunk (even the first,
//! which holds the channel records) costs only its own messages. A chunk is taken whole or not
//! at all. What was skipped is a warning naming the file and offset. metadata.yaml is checked
//! by [`crate::bag_dir`]; counts that differ from the files are warnings. Messages of types the
//! decoder does not know are skipped and counted per topic, with one warning per topic.
//! A bag with no readable message at all is an error.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::{Path, PathBuf};

use crate::bag_dir::{every_mcap, read_metadata, BagMeta};
use crate::decode::{decode, is_known, Decoded};
pub use crate::error::ReadError;
use crate::scan::{scan, Sink};

/// One topic of the bag (merged over split files).
#[derive(Debug, Clone, PartialEq)]
pub struct TopicSummary {
    /// Topic name.
    pub name: String,
    /// Schema name, e.g. "geometry_msgs/msg/PoseStamped".
    pub type_name: String,
    /// Message encoding ("cdr").
    pub message_encoding: String,
    /// Schema encoding ("ros2msg").
    pub schema_encoding: String,
    /// Messages decoded.
    pub count: u64,
    /// Messages skipped (unknown type, other encoding, undecodable).
    pub skipped: u64,
    /// First and last log time [ns] of any message on the topic.
    pub first_ns: Option<u64>,
    /// Last log time [ns].
    pub last_ns: Option<u64>,
    /// `offered_qos_profiles` channel metadata, if present.
    pub qos: Option<String>,
}

/// One `.mcap` file of the bag.
#[derive(Debug, Clone, PartialEq)]
pub struct FileSummary {
    /// Path.
    pub path: PathBuf,
    /// Size [bytes].
    pub bytes: u64,
    /// MCAP profile of the header ("ros2").
    pub profile: String,
    /// Messages kept from this file.
    pub messages: u64,
    /// Chunks read whole.
    pub chunks: u64,
    /// Chunk compressions seen ("zstd", "lz4", "" = none).
    pub compression: BTreeSet<String>,
    /// Whether the file ended with a footer (complete file).
    pub complete: bool,
}

/// A decoded message.
#[derive(Debug, Clone, PartialEq)]
pub struct BagMessage {
    /// Index into [`Bag::topics`].
    pub topic: usize,
    /// Log time [ns].
    pub log_time_ns: u64,
    /// The message.
    pub msg: Decoded,
}

/// Everything read from a bag.
#[derive(Debug, Clone, Default)]
pub struct Bag {
    /// The path given.
    pub path: PathBuf,
    /// Files in reading order.
    pub files: Vec<FileSummary>,
    /// Topics in order of first appearance.
    pub topics: Vec<TopicSummary>,
    /// Decoded messages, sorted by log time (stable).
    pub messages: Vec<BagMessage>,
    /// What was skipped or cut, in reading order.
    pub warnings: Vec<String>,
    /// Provenance: the MCAP `flexstage_provenance` metadata, else metadata.yaml `custom_data`.
    pub provenance: BTreeMap<String, String>,
}

impl Bag {
    /// The topic summary of `name`.
    pub fn topic(&self, name: &str) -> Option<&TopicSummary> {
        self.topics.iter().find(|t| t.name == name)
    }

    /// Log-time span of the kept messages [s].
    pub fn duration_s(&self) -> f64 {
        match (self.messages.first(), self.messages.last()) {
            (Some(a), Some(b)) => (b.log_time_ns - a.log_time_ns) as f64 * 1e-9,
            _ => 0.0,
        }
    }
}

fn io(path: &Path, e: impl std::fmt::Display) -> ReadError {
    ReadError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// The files of a bag directory and its checked metadata.yaml (None: there is none).
fn bag_files(
    dir: &Path,
    warnings: &mut Vec<String>,
) -> Result<(Vec<PathBuf>, Option<BagMeta>), ReadError> {
    let Some(meta) = read_metadata(dir)? else {
        warnings.push(format!(
            "{}: no metadata.yaml (recorder killed?); reading every .mcap in the directory",
            dir.display()
        ));
        return Ok((every_mcap(dir)?, None));
    };
    let missing: Vec<String> = meta
        .files
        .iter()
        .filter(|p| !p.exists())
        .map(|p| p.display().to_string())
        .collect();
    if missing.is_empty() && !meta.files.is_empty() {
        return Ok((meta.files.clone(), Some(meta)));
    }
    warnings.push(format!(
        "{}: listed files missing ({}); reading every .mcap in the directory",
        dir.join("metadata.yaml").display(),
        missing.join(", ")
    ));
    Ok((every_mcap(dir)?, Some(meta)))
}

/// Warnings where metadata.yaml's counts differ from what the files hold.
fn check_counts(meta: &BagMeta, bag: &mut Bag, seen: &BTreeMap<PathBuf, u64>) {
    for (file, &listed) in &meta.file_counts {
        if let Some(&n) = seen.get(file) {
            if n != listed {
                bag.warnings.push(format!(
                    "{}: metadata.yaml lists {listed} messages, the file holds {n} readable",
                    file.display()
                ));
            }
        }
    }
    for t in &bag.topics {
        if let Some(&listed) = meta.topic_counts.get(&t.name) {
            let n = t.count + t.skipped;
            if n != listed {
                bag.warnings.push(format!(
                    "topic {}: metadata.yaml lists {listed} messages, the files hold {n} readable",
                    t.name
                ));
            }
        }
    }
}

/// Read the bag at `path` (rosbag2 directory or .mcap file).
pub fn read_bag(path: &Path) -> Result<Bag, ReadError> {
    let mut bag = Bag {
        path: path.to_path_buf(),
        ..Default::default()
    };
    let (files, meta) = if path.is_dir() {
        bag_files(path, &mut bag.warnings)?
    } else if path.is_file() {
        (vec![path.to_path_buf()], None)
    } else {
        return Err(io(path, "no such bag directory or .mcap file"));
    };
    let mut state = State::default();
    let mut seen = BTreeMap::new();
    for f in &files {
        let (summary, n) = read_file(f, &mut bag, &mut state)?;
        seen.insert(f.clone(), n);
        bag.files.push(summary);
    }
    if let Some(meta) = meta {
        check_counts(&meta, &mut bag, &seen);
        if bag.provenance.is_empty() {
            bag.provenance = meta.custom;
        }
    }
    finish(bag)
}

/// Read one `.mcap` file given as bytes (named `name` in warnings), as [`read_bag`] reads a
/// file of a bag.
pub fn read_mcap_bytes(bytes: &[u8], name: &str) -> Result<Bag, ReadError> {
    let mut bag = Bag {
        path: PathBuf::from(name),
        ..Default::default()
    };
    let (summary, _) = read_bytes(bytes, Path::new(name), &mut bag, &mut State::default());
    bag.files.push(summary);
    finish(bag)
}

/// Messages in log-time order; no message at all is an error.
fn finish(mut bag: Bag) -> Result<Bag, ReadError> {
    bag.messages.sort_by_key(|m| m.log_time_ns);
    if bag.messages.is_empty() {
        return Err(ReadError::Empty {
            path: bag.path.display().to_string(),
            detail: if bag.warnings.is_empty() {
                "the bag holds no messages".into()
            } else {
                bag.warnings.join("; ")
            },
        });
    }
    Ok(bag)
}

/// Cross-file state: topic indices by name and the unknown-type warnings already given.
#[derive(Default)]
struct State {
    topic_index: HashMap<String, usize>,
    warned: BTreeSet<String>,
}

/// Per-file state: schemas and channels by id (ids are per file).
#[derive(Default)]
struct FileState {
    schemas: HashMap<u16, (String, String)>,
    channels: HashMap<u16, usize>,
}

/// Read one file; returns its summary and the message records it held.
fn read_file(path: &Path, bag: &mut Bag, st: &mut State) -> Result<(FileSummary, u64), ReadError> {
    let bytes = std::fs::read(path).map_err(|e| io(path, e))?;
    Ok(read_bytes(&bytes, path, bag, st))
}

fn read_bytes(bytes: &[u8], path: &Path, bag: &mut Bag, st: &mut State) -> (FileSummary, u64) {
    let mut sink = BagSink {
        where_: path.display().to_string(),
        bag,
        st,
        fs: FileState::default(),
        messages: 0,
        profile: String::new(),
        unknown_channels: BTreeMap::new(),
    };
    let rep = scan(bytes, &sink.where_.clone(), &mut sink);
    let (messages, profile, unknown) = (sink.messages, sink.profile, sink.unknown_channels);
    for (ch, n) in unknown {
        bag.warnings.push(format!(
            "{}: {n} messages on channel {ch} skipped: the channel is defined nowhere readable in the file",
            path.display()
        ));
    }
    bag.warnings.extend(rep.warnings);
    let summary = FileSummary {
        path: path.to_path_buf(),
        bytes: bytes.len() as u64,
        profile,
        messages,
        chunks: rep.chunks,
        compression: rep.compression,
        complete: rep.complete,
    };
    (summary, rep.messages)
}

/// Decodes one file's records into the bag.
struct BagSink<'b> {
    where_: String,
    bag: &'b mut Bag,
    st: &'b mut State,
    fs: FileState,
    /// Messages kept from this file.
    messages: u64,
    profile: String,
    /// Messages on channel ids no channel record defines, by id.
    unknown_channels: BTreeMap<u16, u64>,
}

impl Sink for BagSink<'_> {
    fn header(&mut self, profile: &str) {
        self.profile = profile.to_string();
    }

    fn schema(&mut self, id: u16, name: &str, encoding: &str, _data: &[u8]) {
        self.fs
            .schemas
            .insert(id, (name.to_string(), encoding.to_string()));
    }

    fn channel(
        &mut self,
        id: u16,
        schema_id: u16,
        topic: &str,
        message_encoding: &str,
        metadata: &BTreeMap<String, String>,
    ) {
        let (type_name, schema_encoding) =
            self.fs.schemas.get(&schema_id).cloned().unwrap_or_default();
        let bag = &mut *self.bag;
        let idx = *self
            .st
            .topic_index
            .entry(topic.to_string())
            .or_insert_with(|| {
                bag.topics.push(TopicSummary {
                    name: topic.to_string(),
                    type_name,
                    message_encoding: message_encoding.to_string(),
                    schema_encoding,
                    count: 0,
                    skipped: 0,
                    first_ns: None,
                    last_ns: None,
                    qos: metadata.get("offered_qos_profiles").cloned(),
                });
                bag.topics.len() - 1
            });
        self.fs.channels.insert(id, idx);
    }

    fn metadata(&mut self, name: &str, metadata: &BTreeMap<String, String>) {
        if name == "flexstage_provenance" {
            self.bag.provenance.extend(metadata.clone());
        }
    }

    fn message(
        &mut self,
        channel_id: u16,
        _sequence: u32,
        log_time: u64,
        _publish: u64,
        data: &[u8],
    ) {
        let Some(&idx) = self.fs.channels.get(&channel_id) else {
            *self.unknown_channels.entry(channel_id).or_insert(0) += 1;
            return;
        };
        let bag = &mut *self.bag;
        let t = &mut bag.topics[idx];
        t.first_ns = Some(t.first_ns.map_or(log_time, |f| f.min(log_time)));
        t.last_ns = Some(t.last_ns.map_or(log_time, |l| l.max(log_time)));
        let result = if t.message_encoding != "cdr" {
            Err(format!(
                "message encoding {:?} is not cdr",
                t.message_encoding
            ))
        } else {
            decode(&t.type_name, data)
        };
        match result {
            Ok(Some(msg)) => {
                t.count += 1;
                self.messages += 1;
                bag.messages.push(BagMessage {
                    topic: idx,
                    log_time_ns: log_time,
                    msg,
                });
            }
            Ok(None) | Err(_) => {
                t.skipped += 1;
                let why = match result {
                    Err(e) => e,
                    _ => format!("unknown type {}", t.type_name),
                };
                let key = format!("{}|{}", t.name, is_known(&t.type_name));
                if self.st.warned.insert(key) {
                    bag.warnings.push(format!(
                        "{}: topic {}: messages skipped ({why}); counted in the topic's `skipped`",
                        self.where_, t.name
                    ));
                }
            }
        }
    }
}
