//! Reading a bag: a rosbag2 directory (`metadata.yaml` + one or more `.mcap`, split bags in
//! `relative_file_paths` order; without metadata.yaml — a killed recorder — every `*.mcap` in
//! split-index order) or a single `.mcap` file.
//!
//! Each file is read linearly, record by record, never through the summary, so a file whose
//! recorder died (no summary, no footer) still gives every complete chunk. A chunk is taken
//! whole or not at all: its records are decompressed and CRC-checked before any of its
//! messages is kept. A corrupted chunk is skipped with a warning and reading goes on; a cut or
//! unparsable record ends the file with a warning (partial result). Messages of types the
//! decoder does not know are skipped and counted per topic, with one warning per topic.
//! A bag with no readable message at all is an error.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::decode::{decode, is_known, Decoded};

/// A bag that cannot be read at all, naming the path.
#[derive(Debug, Error)]
pub enum ReadError {
    /// File-system failure or no bag at the path.
    #[error("bag {path}: {message}")]
    Io {
        /// Path.
        path: String,
        /// What failed.
        message: String,
    },
    /// metadata.yaml is unreadable.
    #[error("bag {path}: metadata.yaml: {message}")]
    Metadata {
        /// Path of metadata.yaml.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// Nothing readable in the bag (empty, or not MCAP).
    #[error("bag {path}: no readable messages ({detail})")]
    Empty {
        /// Bag path.
        path: String,
        /// Why (warnings collected while reading).
        detail: String,
    },
}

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

/// Split index of `name_<N>.mcap` (files without one sort first, by name).
fn split_index(p: &Path) -> (u64, String) {
    let stem = p.file_stem().and_then(|s| s.to_str()).unwrap_or("");
    let n = stem
        .rsplit('_')
        .next()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    (n, stem.to_string())
}

/// The .mcap files of a bag directory, and metadata.yaml's custom_data.
fn bag_files(
    dir: &Path,
    warnings: &mut Vec<String>,
) -> Result<(Vec<PathBuf>, BTreeMap<String, String>), ReadError> {
    let meta = dir.join("metadata.yaml");
    let mut custom = BTreeMap::new();
    if meta.exists() {
        let text = std::fs::read_to_string(&meta).map_err(|e| io(&meta, e))?;
        let v: serde_yaml::Value =
            serde_yaml::from_str(&text).map_err(|e| ReadError::Metadata {
                path: meta.display().to_string(),
                message: e.to_string(),
            })?;
        let info = &v["rosbag2_bagfile_information"];
        if let Some(m) = info["custom_data"].as_mapping() {
            for (k, v) in m {
                if let (Some(k), Some(v)) = (k.as_str(), v.as_str()) {
                    custom.insert(k.to_string(), v.to_string());
                }
            }
        }
        if let Some(paths) = info["relative_file_paths"].as_sequence() {
            let files: Vec<PathBuf> = paths
                .iter()
                .filter_map(|p| p.as_str())
                .map(|p| dir.join(p))
                .collect();
            let missing: Vec<String> = files
                .iter()
                .filter(|p| !p.exists())
                .map(|p| p.display().to_string())
                .collect();
            if missing.is_empty() && !files.is_empty() {
                return Ok((files, custom));
            }
            warnings.push(format!(
                "{}: listed files missing ({}); reading every .mcap in the directory",
                meta.display(),
                missing.join(", ")
            ));
        }
    } else {
        warnings.push(format!(
            "{}: no metadata.yaml (recorder killed?); reading every .mcap in the directory",
            dir.display()
        ));
    }
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| io(dir, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "mcap"))
        .collect();
    files.sort_by_key(|p| split_index(p));
    if files.is_empty() {
        return Err(io(dir, "no .mcap file in the bag directory"));
    }
    Ok((files, custom))
}

/// Read the bag at `path` (rosbag2 directory or .mcap file).
pub fn read_bag(path: &Path) -> Result<Bag, ReadError> {
    let mut bag = Bag {
        path: path.to_path_buf(),
        ..Default::default()
    };
    let (files, custom) = if path.is_dir() {
        bag_files(path, &mut bag.warnings)?
    } else if path.is_file() {
        (vec![path.to_path_buf()], BTreeMap::new())
    } else {
        return Err(io(path, "no such bag directory or .mcap file"));
    };
    let mut state = State::default();
    for f in &files {
        let summary = read_file(f, &mut bag, &mut state)?;
        bag.files.push(summary);
    }
    if bag.provenance.is_empty() {
        bag.provenance = custom;
    }
    bag.messages.sort_by_key(|m| m.log_time_ns);
    if bag.messages.is_empty() {
        return Err(ReadError::Empty {
            path: path.display().to_string(),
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

fn read_file(path: &Path, bag: &mut Bag, st: &mut State) -> Result<FileSummary, ReadError> {
    let bytes = std::fs::read(path).map_err(|e| io(path, e))?;
    let mut summary = FileSummary {
        path: path.to_path_buf(),
        bytes: bytes.len() as u64,
        profile: String::new(),
        messages: 0,
        chunks: 0,
        compression: BTreeSet::new(),
        complete: false,
    };
    let where_ = path.display().to_string();
    let reader = match mcap::read::LinearReader::new(&bytes) {
        Ok(r) => r,
        Err(e) => {
            bag.warnings
                .push(format!("{where_}: not an MCAP file: {e}"));
            return Ok(summary);
        }
    };
    let mut fs = FileState::default();
    for rec in reader {
        let rec = match rec {
            Ok(r) => r,
            Err(e) => {
                bag.warnings.push(format!(
                    "{where_}: reading stopped after {} messages: {e} (truncated or corrupted file; the messages before are kept)",
                    summary.messages
                ));
                return Ok(summary);
            }
        };
        match rec {
            mcap::records::Record::Chunk { header, data } => {
                let compression = header.compression.clone();
                // All or nothing: collect the chunk's records, keep them only if the whole
                // chunk decompresses and its CRC matches.
                let inner: Result<Vec<_>, _> = match mcap::read::ChunkReader::new(header, &data) {
                    Ok(r) => r.collect(),
                    Err(e) => Err(e),
                };
                match inner {
                    Ok(records) => {
                        summary.chunks += 1;
                        summary.compression.insert(compression);
                        for r in records {
                            record(r, &where_, &mut fs, bag, st, &mut summary);
                        }
                    }
                    Err(e) => bag.warnings.push(format!(
                        "{where_}: chunk {} skipped: {e} (corrupted bytes)",
                        summary.chunks + 1
                    )),
                }
            }
            mcap::records::Record::Footer(_) => summary.complete = true,
            r => record(r, &where_, &mut fs, bag, st, &mut summary),
        }
    }
    if !summary.complete {
        bag.warnings.push(format!(
            "{where_}: no footer (file not closed); read up to its last complete record"
        ));
    }
    Ok(summary)
}

fn record(
    rec: mcap::records::Record<'_>,
    where_: &str,
    fs: &mut FileState,
    bag: &mut Bag,
    st: &mut State,
    summary: &mut FileSummary,
) {
    use mcap::records::Record;
    match rec {
        Record::Header(h) => summary.profile = h.profile,
        Record::Schema { header, .. } => {
            fs.schemas.insert(header.id, (header.name, header.encoding));
        }
        Record::Channel(c) => {
            let (type_name, schema_encoding) =
                fs.schemas.get(&c.schema_id).cloned().unwrap_or_default();
            let idx = *st.topic_index.entry(c.topic.clone()).or_insert_with(|| {
                bag.topics.push(TopicSummary {
                    name: c.topic.clone(),
                    type_name,
                    message_encoding: c.message_encoding.clone(),
                    schema_encoding,
                    count: 0,
                    skipped: 0,
                    first_ns: None,
                    last_ns: None,
                    qos: c.metadata.get("offered_qos_profiles").cloned(),
                });
                bag.topics.len() - 1
            });
            fs.channels.insert(c.id, idx);
        }
        Record::Message { header, data } => {
            let Some(&idx) = fs.channels.get(&header.channel_id) else {
                bag.warnings.push(format!(
                    "{where_}: message on unknown channel {} skipped",
                    header.channel_id
                ));
                return;
            };
            let t = &mut bag.topics[idx];
            t.first_ns = Some(
                t.first_ns
                    .map_or(header.log_time, |f| f.min(header.log_time)),
            );
            t.last_ns = Some(
                t.last_ns
                    .map_or(header.log_time, |l| l.max(header.log_time)),
            );
            let result = if t.message_encoding != "cdr" {
                Err(format!(
                    "message encoding {:?} is not cdr",
                    t.message_encoding
                ))
            } else {
                decode(&t.type_name, &data)
            };
            match result {
                Ok(Some(msg)) => {
                    t.count += 1;
                    summary.messages += 1;
                    bag.messages.push(BagMessage {
                        topic: idx,
                        log_time_ns: header.log_time,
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
                    if st.warned.insert(key) {
                        bag.warnings.push(format!(
                            "{where_}: topic {}: messages skipped ({why}); counted in the topic's `skipped`",
                            t.name
                        ));
                    }
                }
            }
        }
        Record::Metadata(m) if m.name == "flexstage_provenance" => {
            bag.provenance.extend(m.metadata);
        }
        _ => {}
    }
}
