//! Writing a rosbag2 directory. Messages are CDR-encoded exactly as on the wire (4-byte
//! encapsulation header + XCDR1 little endian), chunked (zstd or lz4); after every completed
//! chunk and every `flush` (the recorder flushes periodically, bounding what a SIGKILL loses)
//! each file on disk is a complete MCAP file with summary and footer (see `durable`) and
//! `metadata.yaml` (written at creation, at each split, chunk and flush, through a rename)
//! lists what is on disk: a killed recorder leaves a bag rosbag2 readers open as it is. The
//! bag splits into `<name>_0.mcap`, `<name>_1.mcap`… by size or duration on request. `finish`
//! writes the final summaries and `metadata.yaml`. Nothing is dropped silently: a failed write is an error naming the file or
//! topic, and messages the caller could not record are counted into `custom_data`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use flexstage_msgs::RosMessage;
use serde::Serialize;

pub use crate::error::BagError;
pub use crate::file::Compression;
use crate::file::{io_err, FileStats, McapFile};
use crate::metadata::{metadata_yaml, TopicMeta};
use crate::qos::{offered_qos_yaml, Reliability};

/// When to start the next `.mcap` file (rosbag2's `max_bag_size` / `max_bag_duration`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Split {
    /// Start a new file once this many bytes reached the current one [bytes].
    pub max_bytes: Option<u64>,
    /// Start a new file once a message is this much later than the file's first [ns].
    pub max_duration_ns: Option<u64>,
}

/// Writer options.
#[derive(Debug, Clone, PartialEq)]
pub struct WriterOptions {
    /// Chunk size before compression [bytes] (smaller = less lost on a crash).
    pub chunk_size: u64,
    /// Compress chunks (else none); `lz4` picks lz4 instead of zstd.
    pub compress: bool,
    /// lz4 rather than zstd when `compress`.
    pub lz4: bool,
    /// Compressor level (0 = the library default; zstd 1–22, higher = smaller and slower).
    pub compression_level: u32,
    /// File splitting (none by default).
    pub split: Split,
    /// Run provenance (URDF, params, seed, git revision…) stored as MCAP metadata
    /// `flexstage_provenance` in every file and in metadata.yaml `custom_data`.
    pub provenance: BTreeMap<String, String>,
}

impl Default for WriterOptions {
    fn default() -> Self {
        WriterOptions {
            chunk_size: 256 * 1024,
            compress: true,
            lz4: false,
            compression_level: 0,
            split: Split::default(),
            provenance: BTreeMap::new(),
        }
    }
}

impl WriterOptions {
    /// The chunk compression these options select.
    pub fn compression(&self) -> Compression {
        match (self.compress, self.lz4) {
            (false, _) => Compression::None,
            (true, false) => Compression::Zstd,
            (true, true) => Compression::Lz4,
        }
    }
}

/// A topic registered in the bag.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TopicId(usize);

struct TopicInfo {
    name: String,
    type_name: String,
    schema: String,
    qos: String,
    /// Channel id in the current file.
    channel: u16,
    count: u64,
    /// Messages in the open chunk (lost if the file fails before the chunk completes).
    pending: u64,
}

/// An open bag.
pub struct BagWriter {
    dir: PathBuf,
    stem: String,
    opts: WriterOptions,
    file: Option<McapFile>,
    closed: Vec<FileStats>,
    topics: Vec<TopicInfo>,
    sequence: u32,
    dropped: u64,
    custom: BTreeMap<String, String>,
}

impl BagWriter {
    /// Create the bag directory `dir` (must not exist) with `<name>_0.mcap` inside.
    pub fn create(dir: &Path, opts: WriterOptions) -> Result<Self, BagError> {
        if dir.exists() {
            return Err(io_err(
                dir,
                "already exists (a bag directory is never overwritten)",
            ));
        }
        std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
        let stem = dir
            .file_name()
            .and_then(|s| s.to_str())
            .unwrap_or("bag")
            .to_string();
        let mut b = BagWriter {
            dir: dir.to_path_buf(),
            stem,
            opts,
            file: None,
            closed: Vec::new(),
            topics: Vec::new(),
            sequence: 0,
            dropped: 0,
            custom: BTreeMap::new(),
        };
        b.file = Some(b.open_file()?);
        b.write_metadata_now()?;
        Ok(b)
    }

    fn open_file(&mut self) -> Result<McapFile, BagError> {
        let name = format!("{}_{}.mcap", self.stem, self.closed.len());
        let mut f = McapFile::create(
            &self.dir,
            name,
            self.opts.chunk_size,
            self.opts.compression(),
            self.opts.compression_level,
            &self.opts.provenance,
        )?;
        for t in &mut self.topics {
            let meta = channel_meta(&t.type_name, &t.schema, &t.qos);
            t.channel = f.add_channel(&t.name, &t.type_name, &t.schema, &meta)?;
        }
        Ok(f)
    }

    fn current(&mut self) -> Result<&mut McapFile, BagError> {
        let dir = self.dir.clone();
        self.file
            .as_mut()
            .ok_or_else(|| io_err(&dir, "the bag was closed after an error"))
    }

    /// Register `topic` of message type `M` with its offered QoS.
    pub fn add_topic<M: RosMessage>(
        &mut self,
        topic: &str,
        reliability: Reliability,
        depth: u32,
    ) -> Result<TopicId, BagError> {
        self.add_topic_raw(
            topic,
            &M::type_name(),
            &M::schema_text(),
            &offered_qos_yaml(reliability, depth),
        )
    }

    /// Register `topic` by type name (`pkg/msg/Name`), its full `ros2msg` schema text and
    /// rosbag2's offered-QoS YAML (see [`crate::qos`]).
    pub fn add_topic_raw(
        &mut self,
        topic: &str,
        type_name: &str,
        schema_text: &str,
        qos_yaml: &str,
    ) -> Result<TopicId, BagError> {
        let meta = channel_meta(type_name, schema_text, qos_yaml);
        let channel = self
            .current()?
            .add_channel(topic, type_name, schema_text, &meta)?;
        self.topics.push(TopicInfo {
            name: topic.into(),
            type_name: type_name.into(),
            schema: schema_text.into(),
            qos: qos_yaml.into(),
            channel,
            count: 0,
            pending: 0,
        });
        Ok(TopicId(self.topics.len() - 1))
    }

    /// Write one message at `time_ns` [ns since the epoch or since the run's start].
    pub fn write<M: Serialize>(
        &mut self,
        topic: TopicId,
        time_ns: u64,
        msg: &M,
    ) -> Result<(), BagError> {
        let mut data = vec![0u8, 1, 0, 0];
        let body = cdr_encoding::to_vec::<M, byteorder::LittleEndian>(msg).map_err(|e| {
            BagError::Message {
                topic: self.topic_name(topic),
                message: e.to_string(),
            }
        })?;
        data.extend(body);
        self.write_cdr(topic, time_ns, &data)
    }

    fn topic_name(&self, topic: TopicId) -> String {
        self.topics
            .get(topic.0)
            .map(|t| t.name.clone())
            .unwrap_or_else(|| format!("#{}", topic.0))
    }

    /// Write one message already serialised as on the wire (4-byte encapsulation header +
    /// CDR body), e.g. received raw from DDS, at `time_ns` [ns].
    pub fn write_cdr(&mut self, topic: TopicId, time_ns: u64, data: &[u8]) -> Result<(), BagError> {
        let Some(t) = self.topics.get(topic.0) else {
            return Err(BagError::Message {
                topic: format!("#{}", topic.0),
                message: "not registered in this bag".into(),
            });
        };
        if data.len() < 4 {
            return Err(BagError::Message {
                topic: t.name.clone(),
                message: format!("{} bytes: no CDR encapsulation header", data.len()),
            });
        }
        self.split_if_due(time_ns)?;
        let channel = self.topics[topic.0].channel;
        let seq = self.sequence;
        let chunk_done = self.current()?.write(channel, seq, time_ns, data)?;
        self.sequence = self.sequence.wrapping_add(1);
        self.topics[topic.0].count += 1;
        self.topics[topic.0].pending += 1;
        if chunk_done {
            self.topics.iter_mut().for_each(|t| t.pending = 0);
            self.write_metadata_now()?;
        }
        Ok(())
    }

    fn split_if_due(&mut self, time_ns: u64) -> Result<(), BagError> {
        let split = self.opts.split;
        let f = self.current()?;
        let by_size = split.max_bytes.is_some_and(|m| f.bytes_written() >= m);
        let by_time = match (split.max_duration_ns, f.stats.first_ns) {
            (Some(d), Some(first)) => time_ns.saturating_sub(first) >= d,
            _ => false,
        };
        if (by_size || by_time) && f.stats.count > 0 {
            let old = self.file.take().expect("current file");
            self.closed.push(old.finish()?);
            self.topics.iter_mut().for_each(|t| t.pending = 0);
            self.file = Some(self.open_file()?);
            self.write_metadata_now()?;
        }
        Ok(())
    }

    /// Complete the open chunk and push it to the file: a crash after this loses nothing
    /// written before.
    pub fn flush(&mut self) -> Result<(), BagError> {
        self.current()?.flush()?;
        self.topics.iter_mut().for_each(|t| t.pending = 0);
        self.write_metadata_now()
    }

    /// metadata.yaml as of now: what reached the disk (so a SIGKILL leaves a bag that
    /// rosbag2 readers open as it is), marked as still recording.
    fn write_metadata_now(&mut self) -> Result<(), BagError> {
        let mut files = self.closed.clone();
        files.extend(self.file.as_ref().map(|f| f.durable.clone()));
        self.write_metadata(&files, State::Recording)
    }

    /// Count a message the caller could not record (reported in metadata and on finish).
    pub fn count_drop(&mut self) {
        self.dropped += 1;
    }

    /// Count `n` messages the caller could not record.
    pub fn count_drops(&mut self, n: u64) {
        self.dropped += n;
    }

    /// Messages counted as dropped.
    pub fn dropped(&self) -> u64 {
        self.dropped
    }

    /// An extra `custom_data` entry of metadata.yaml (e.g. per-topic loss counts).
    pub fn set_custom(&mut self, key: &str, value: String) {
        self.custom.insert(key.into(), value);
    }

    /// Messages written per topic.
    pub fn counts(&self) -> Vec<(String, u64)> {
        self.topics
            .iter()
            .map(|t| (t.name.clone(), t.count))
            .collect()
    }

    /// The `.mcap` files so far (closed ones and the open one).
    pub fn files(&self) -> Vec<PathBuf> {
        let mut v: Vec<PathBuf> = self.closed.iter().map(|f| self.dir.join(&f.name)).collect();
        if let Some(f) = &self.file {
            v.push(f.path().to_path_buf());
        }
        v
    }

    fn write_metadata(&self, files: &[FileStats], state: State) -> Result<(), BagError> {
        // What reached the disk: the messages of the open chunk are not counted yet.
        let topics: Vec<TopicMeta> = self
            .topics
            .iter()
            .map(|t| TopicMeta {
                name: &t.name,
                type_name: &t.type_name,
                qos: &t.qos,
                count: t.count - t.pending,
            })
            .collect();
        let mut custom = self.opts.provenance.clone();
        custom.extend(self.custom.clone());
        custom.insert(
            "flexstage_dropped_messages".into(),
            self.dropped.to_string(),
        );
        match state {
            State::Complete => {}
            State::Recording => {
                custom.insert(
                    "flexstage_recording".into(),
                    "the recorder had not finished: this lists what reached the disk at its last flush".into(),
                );
            }
            State::Failed => {
                custom.insert(
                    "flexstage_incomplete".into(),
                    "the last file has no summary (write error); it is readable up to its last completed chunk".into(),
                );
            }
        }
        write_atomic(
            &self.dir.join("metadata.yaml"),
            &metadata_yaml(&topics, files, &custom),
        )
    }

    /// Close the MCAP files (summary, footer) and write metadata.yaml (rosbag2 version 6).
    pub fn finish(mut self) -> Result<PathBuf, BagError> {
        let f = self.file.take();
        if let Some(f) = f {
            self.closed.push(f.finish()?);
        }
        self.topics.iter_mut().for_each(|t| t.pending = 0);
        self.write_metadata(&self.closed, State::Complete)?;
        Ok(self.dir.clone())
    }

    /// After a write error: keep what reached the disk, count the messages of the chunk that
    /// did not as dropped, and try to write a metadata.yaml that lists what is readable
    /// (marked incomplete). Returns the bag directory.
    pub fn abort(mut self) -> Result<PathBuf, BagError> {
        let mut files = self.closed.clone();
        let mut flushed = true;
        if let Some(f) = self.file.take() {
            let (stats, ok) = f.abandon();
            files.push(stats);
            flushed = ok;
        }
        for t in self.topics.iter_mut() {
            if !flushed {
                t.count -= t.pending;
                self.dropped += t.pending;
            }
            t.pending = 0;
        }
        self.write_metadata(&files, State::Failed)?;
        Ok(self.dir.clone())
    }
}

/// What metadata.yaml describes.
#[derive(Clone, Copy)]
enum State {
    /// A closed bag.
    Complete,
    /// A bag being recorded (what reached the disk so far).
    Recording,
    /// A bag given up after a write error.
    Failed,
}

/// Write `path` through a temporary file and a rename, so a crash never leaves half a file.
pub(crate) fn write_atomic(path: &Path, text: &str) -> Result<(), BagError> {
    let tmp = path.with_extension("yaml.tmp");
    std::fs::write(&tmp, text).map_err(|e| io_err(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| io_err(path, e))
}

fn channel_meta(type_name: &str, schema: &str, qos: &str) -> BTreeMap<String, String> {
    // rosbag2 ≥ Iron stores the RIHS01 type hash here; a schema we cannot parse leaves it
    // empty, which its readers accept (the type is still recorded, with its schema).
    let hash = flexstage_msgs::type_hash::schema_type_hash(type_name, schema).unwrap_or_default();
    BTreeMap::from([
        ("offered_qos_profiles".to_string(), qos.to_string()),
        ("topic_type_hash".to_string(), hash),
    ])
}
