//! `reindex` (as `ros2 bag reindex`): rebuild a bag directory's index from its files. Every
//! `.mcap` of the directory is read by [`crate::scan`] (so a file cut by a crash, or with
//! damaged chunks, gives what is intact); a file that lacks its footer or had unreadable bytes
//! is rewritten whole with a fresh summary and footer (the original is kept as `<file>.orig`
//! when bytes were unreadable, so nothing is destroyed); then metadata.yaml is written anew
//! from what the files hold.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::bag_dir::{every_mcap, read_metadata};
use crate::file::{io_err, FileStats};
use crate::metadata::{metadata_yaml, TopicMeta};
use crate::scan::{scan, Sink};
use crate::writer::{write_atomic, BagError};

/// What reindexing did to one file.
#[derive(Debug, Clone, PartialEq)]
pub struct ReindexedFile {
    /// The file.
    pub path: PathBuf,
    /// Messages it holds now.
    pub messages: u64,
    /// Whether it was rewritten (no footer, or damaged).
    pub rewritten: bool,
    /// Where the damaged original was kept, if it was.
    pub original_kept: Option<PathBuf>,
    /// What could not be read.
    pub warnings: Vec<String>,
}

struct Channel {
    schema_id: u16,
    topic: String,
    encoding: String,
    metadata: BTreeMap<String, String>,
}

/// Every record of a file, kept as read.
#[derive(Default)]
struct Raw {
    profile: String,
    schemas: BTreeMap<u16, (String, String, Vec<u8>)>,
    channels: BTreeMap<u16, Channel>,
    metadata: Vec<(String, BTreeMap<String, String>)>,
    messages: Vec<(u16, u32, u64, u64, Vec<u8>)>,
}

impl Sink for Raw {
    fn header(&mut self, profile: &str) {
        self.profile = profile.to_string();
    }
    fn schema(&mut self, id: u16, name: &str, encoding: &str, data: &[u8]) {
        self.schemas
            .insert(id, (name.into(), encoding.into(), data.to_vec()));
    }
    fn channel(
        &mut self,
        id: u16,
        schema_id: u16,
        topic: &str,
        message_encoding: &str,
        metadata: &BTreeMap<String, String>,
    ) {
        let c = Channel {
            schema_id,
            topic: topic.into(),
            encoding: message_encoding.into(),
            metadata: metadata.clone(),
        };
        self.channels.insert(id, c);
    }
    fn metadata(&mut self, name: &str, metadata: &BTreeMap<String, String>) {
        if !self.metadata.iter().any(|m| m.0 == name) {
            self.metadata.push((name.into(), metadata.clone()));
        }
    }
    fn message(
        &mut self,
        channel_id: u16,
        sequence: u32,
        log_time: u64,
        publish: u64,
        data: &[u8],
    ) {
        self.messages
            .push((channel_id, sequence, log_time, publish, data.to_vec()));
    }
}

fn mcap_err(path: &Path, e: mcap::McapError) -> BagError {
    BagError::Mcap {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Write `raw` as a complete MCAP file at `path` (zstd chunks); returns the messages written.
fn rewrite(raw: &Raw, path: &Path, warnings: &mut Vec<String>) -> Result<u64, BagError> {
    let file = std::fs::File::create(path).map_err(|e| io_err(path, e))?;
    let mut w = mcap::WriteOptions::new()
        .profile(&raw.profile)
        .library("flexstage-rosbag reindex")
        .create(std::io::BufWriter::new(file))
        .map_err(|e| mcap_err(path, e))?;
    for (name, m) in &raw.metadata {
        let rec = mcap::records::Metadata {
            name: name.clone(),
            metadata: m.clone(),
        };
        w.write_metadata(&rec).map_err(|e| mcap_err(path, e))?;
    }
    let mut ids = BTreeMap::new();
    for (&id, c) in &raw.channels {
        let schema = match raw.schemas.get(&c.schema_id) {
            Some((name, enc, data)) => w
                .add_schema(name, enc, data)
                .map_err(|e| mcap_err(path, e))?,
            None => 0,
        };
        let new = w
            .add_channel(schema, &c.topic, &c.encoding, &c.metadata)
            .map_err(|e| mcap_err(path, e))?;
        ids.insert(id, new);
    }
    let mut n = 0;
    let mut orphans = 0;
    for (ch, sequence, log_time, publish_time, data) in &raw.messages {
        let Some(&channel_id) = ids.get(ch) else {
            orphans += 1;
            continue;
        };
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: *sequence,
            log_time: *log_time,
            publish_time: *publish_time,
        };
        w.write_to_known_channel(&header, data)
            .map_err(|e| mcap_err(path, e))?;
        n += 1;
    }
    if orphans > 0 {
        warnings.push(format!(
            "{}: {orphans} messages left out: their channel is defined nowhere readable",
            path.display()
        ));
    }
    w.finish().map_err(|e| mcap_err(path, e))?;
    Ok(n)
}

/// Statistics of the messages of `raw` that have a channel, for metadata.yaml.
fn stats(
    raw: &Raw,
    name: String,
    topics: &mut BTreeMap<String, (String, String, u64)>,
) -> FileStats {
    let mut s = FileStats {
        name,
        first_ns: None,
        last_ns: 0,
        count: 0,
    };
    for (ch, _, t, _, _) in &raw.messages {
        let Some(c) = raw.channels.get(ch) else {
            continue;
        };
        s.first_ns = Some(s.first_ns.map_or(*t, |f| f.min(*t)));
        s.last_ns = s.last_ns.max(*t);
        s.count += 1;
        let type_name = raw
            .schemas
            .get(&c.schema_id)
            .map(|s| s.0.clone())
            .unwrap_or_default();
        let qos = c
            .metadata
            .get("offered_qos_profiles")
            .cloned()
            .unwrap_or_default();
        topics
            .entry(c.topic.clone())
            .or_insert((type_name, qos, 0))
            .2 += 1;
    }
    s
}

/// Reindex the bag directory `dir`: rewrite the files that need it, then metadata.yaml.
pub fn reindex(dir: &Path) -> Result<Vec<ReindexedFile>, BagError> {
    let files = every_mcap(dir).map_err(|e| io_err(dir, e))?;
    let mut out = Vec::new();
    let mut file_stats = Vec::new();
    let mut topics = BTreeMap::new();
    // What the old metadata.yaml recorded beyond the files (drop counts, provenance) is kept.
    let mut custom = read_metadata(dir)
        .ok()
        .flatten()
        .map(|m| m.custom)
        .unwrap_or_default();
    custom.remove("flexstage_recording");
    for path in files {
        let bytes = std::fs::read(&path).map_err(|e| io_err(&path, e))?;
        let mut raw = Raw::default();
        let rep = scan(&bytes, &path.display().to_string(), &mut raw);
        drop(bytes);
        let damaged = rep
            .warnings
            .iter()
            .any(|w| w.contains("skipped") || w.contains("stopped"));
        let mut warnings = rep.warnings;
        let mut original_kept = None;
        let rewritten = damaged || !rep.complete;
        if rewritten {
            let tmp = path.with_extension("mcap.reindex");
            rewrite(&raw, &tmp, &mut warnings)?;
            if damaged {
                let orig = path.with_extension("mcap.orig");
                std::fs::rename(&path, &orig).map_err(|e| io_err(&path, e))?;
                original_kept = Some(orig);
            }
            std::fs::rename(&tmp, &path).map_err(|e| io_err(&path, e))?;
        }
        for (name, m) in &raw.metadata {
            if name == "flexstage_provenance" {
                custom.extend(m.clone());
            }
        }
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default()
            .to_string();
        let s = stats(&raw, name, &mut topics);
        out.push(ReindexedFile {
            path: path.clone(),
            messages: s.count,
            rewritten,
            original_kept,
            warnings,
        });
        file_stats.push(s);
    }
    custom.insert(
        "flexstage_reindexed".into(),
        "metadata.yaml rebuilt from the files by `flexstage bag reindex`".into(),
    );
    let topic_meta: Vec<TopicMeta> = topics
        .iter()
        .map(|(name, (type_name, qos, count))| TopicMeta {
            name,
            type_name,
            qos,
            count: *count,
        })
        .collect();
    write_atomic(
        &dir.join("metadata.yaml"),
        &metadata_yaml(&topic_meta, &file_stats, &custom),
    )?;
    Ok(out)
}
