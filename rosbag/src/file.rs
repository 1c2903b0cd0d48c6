//! One `.mcap` file of a bag: the MCAP writer over a [`Durable`] output (the file on disk is a
//! complete MCAP file after every completed chunk), its size (for splitting by size) and the
//! per-file statistics rosbag2 lists in metadata.yaml (`files:`).

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use crate::durable::Durable;
use crate::error::BagError;

/// Chunk compression.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Compression {
    /// zstd (rosbag2's default for MCAP).
    Zstd,
    /// lz4 (faster, larger).
    Lz4,
    /// Uncompressed chunks.
    None,
}

impl std::str::FromStr for Compression {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "zstd" => Ok(Compression::Zstd),
            "lz4" => Ok(Compression::Lz4),
            "none" => Ok(Compression::None),
            o => Err(format!("compression {o:?}: expected zstd, lz4 or none")),
        }
    }
}

/// The MCAP writer's output: the shared [`Durable`] file (in memory until a commit).
struct Out {
    durable: Arc<Mutex<Durable>>,
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

impl Write for Out {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        lock(&self.durable).write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl Seek for Out {
    fn seek(&mut self, pos: SeekFrom) -> std::io::Result<u64> {
        lock(&self.durable).seek(pos)
    }
}

/// Statistics of one file: what metadata.yaml's `files:` entry says.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FileStats {
    /// File name relative to the bag directory.
    pub name: String,
    /// Log time of the first message [ns] (None: no message).
    pub first_ns: Option<u64>,
    /// Log time of the last message [ns].
    pub last_ns: u64,
    /// Messages in the file.
    pub count: u64,
}

/// An open `.mcap` file.
pub(crate) struct McapFile {
    pub stats: FileStats,
    /// Statistics of the messages in completed chunks (what a crash cannot take away).
    pub durable: FileStats,
    chunk_size: u64,
    /// Message bytes in the open chunk [bytes].
    pending_bytes: u64,
    path: PathBuf,
    mcap: Option<mcap::Writer<Out>>,
    durable_out: Arc<Mutex<Durable>>,
    /// The first I/O error the file gave (full disk, file too large): the MCAP writer may
    /// report a later, less telling error for the same failure.
    first_error: Arc<Mutex<Option<String>>>,
}

pub(crate) fn io_err(path: &Path, e: impl std::fmt::Display) -> BagError {
    BagError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// MCAP errors wrapping an I/O error (full disk, file too large) are reported as I/O errors.
fn mcap_err(path: &Path, e: mcap::McapError) -> BagError {
    match e {
        mcap::McapError::Io(io) => io_err(path, io),
        other => BagError::Mcap {
            path: path.display().to_string(),
            message: other.to_string(),
        },
    }
}

impl McapFile {
    /// Create `dir/name` with the ros2 profile and the provenance metadata record.
    pub fn create(
        dir: &Path,
        name: String,
        chunk_size: u64,
        compression: Compression,
        level: u32,
        provenance: &BTreeMap<String, String>,
    ) -> Result<Self, BagError> {
        let path = dir.join(&name);
        let file = File::create_new(&path).map_err(|e| io_err(&path, e))?;
        let durable = Arc::new(Mutex::new(Durable::new(file)));
        let first_error = Arc::new(Mutex::new(None));
        let out = Out {
            durable: durable.clone(),
        };
        let compression = match compression {
            Compression::Zstd => Some(mcap::Compression::Zstd),
            Compression::Lz4 => Some(mcap::Compression::Lz4),
            Compression::None => None,
        };
        let mut mcap = mcap::WriteOptions::new()
            .profile("ros2")
            .library("flexstage-rosbag")
            .compression(compression)
            .compression_level(level)
            // Chunks are closed here (see `write`), so we know which messages are on disk.
            .chunk_size(None)
            // One thread: the recorder shares the machine with the stage it records.
            .compression_threads(0)
            .create(out)
            .map_err(|e| mcap_err(&path, e))?;
        if !provenance.is_empty() {
            mcap.write_metadata(&mcap::records::Metadata {
                name: "flexstage_provenance".into(),
                metadata: provenance.clone(),
            })
            .map_err(|e| mcap_err(&path, e))?;
        }
        let stats = FileStats {
            name,
            first_ns: None,
            last_ns: 0,
            count: 0,
        };
        let mut f = McapFile {
            durable: stats.clone(),
            stats,
            chunk_size,
            pending_bytes: 0,
            path,
            mcap: Some(mcap),
            durable_out: durable,
            first_error,
        };
        // The file is a complete (empty) MCAP file from its creation on.
        f.commit()?;
        Ok(f)
    }

    /// Put what the MCAP writer produced on disk, with a summary and footer.
    fn commit(&mut self) -> Result<(), BagError> {
        let r = lock(&self.durable_out).commit();
        r.map_err(|e| {
            lock(&self.first_error).get_or_insert_with(|| e.to_string());
            let e = io_err(&self.path, e);
            self.fail(e)
        })
    }

    /// The path of the file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Bytes the file holds so far, the open chunk's compressed part included [bytes].
    pub fn bytes_written(&self) -> u64 {
        lock(&self.durable_out).len()
    }

    fn writer(&mut self) -> Result<&mut mcap::Writer<Out>, BagError> {
        let path = self.path.clone();
        self.mcap
            .as_mut()
            .ok_or_else(|| io_err(&path, "an earlier write failed; the file is closed"))
    }

    /// A failed writer is dropped without its summary (whose write would fail again): the
    /// completed chunks stay readable by streaming readers. The file's first I/O error, if
    /// any, is the one reported (it says why: full disk, file too large).
    fn fail(&mut self, e: BagError) -> BagError {
        let first = lock(&self.first_error).clone();
        let e = match first {
            Some(io) => io_err(&self.path, io),
            None => e,
        };
        if let Some(w) = self.mcap.take() {
            std::mem::forget(w);
        }
        e
    }

    /// Register a schema + channel; returns the channel id in this file.
    pub fn add_channel(
        &mut self,
        topic: &str,
        type_name: &str,
        schema_text: &str,
        meta: &BTreeMap<String, String>,
    ) -> Result<u16, BagError> {
        let path = self.path.clone();
        let w = self.writer()?;
        let r = w
            .add_schema(type_name, "ros2msg", schema_text.as_bytes())
            .and_then(|s| Ok((s, w.add_channel(s, topic, "cdr", meta)?)));
        match r {
            Ok((schema, channel)) => {
                let mut d = lock(&self.durable_out);
                d.add_schema(schema, type_name, "ros2msg", schema_text.as_bytes());
                d.add_channel(channel, schema, topic, "cdr", meta);
                Ok(channel)
            }
            Err(e) => {
                let e = mcap_err(&path, e);
                Err(self.fail(e))
            }
        }
    }

    /// Write one serialised message (4-byte encapsulation header + CDR). Returns true when
    /// this completed the chunk (every message so far is on disk).
    pub fn write(
        &mut self,
        channel: u16,
        sequence: u32,
        time_ns: u64,
        data: &[u8],
    ) -> Result<bool, BagError> {
        let path = self.path.clone();
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence,
            log_time: time_ns,
            publish_time: time_ns,
        };
        let r = self.writer()?.write_to_known_channel(&header, data);
        if let Err(e) = r {
            let e = mcap_err(&path, e);
            return Err(self.fail(e));
        }
        let s = &mut self.stats;
        s.first_ns = Some(s.first_ns.map_or(time_ns, |f| f.min(time_ns)));
        s.last_ns = s.last_ns.max(time_ns);
        s.count += 1;
        // 31 bytes of Message record header per message.
        self.pending_bytes += data.len() as u64 + 31;
        if self.pending_bytes >= self.chunk_size {
            self.flush()?;
            return Ok(true);
        }
        Ok(false)
    }

    /// Close the current chunk and put it on disk with a summary and footer, so a crash loses
    /// nothing before now and the file stays readable by indexed readers.
    pub fn flush(&mut self) -> Result<(), BagError> {
        let path = self.path.clone();
        let r = self.writer()?.flush();
        match r {
            Ok(()) => {
                self.commit()?;
                self.pending_bytes = 0;
                self.durable = self.stats.clone();
                Ok(())
            }
            Err(e) => {
                let e = mcap_err(&path, e);
                Err(self.fail(e))
            }
        }
    }

    /// Write the summary and footer, and push everything to the file.
    pub fn finish(mut self) -> Result<FileStats, BagError> {
        let path = self.path.clone();
        let r = self.writer()?.finish();
        if let Err(e) = r {
            let e = mcap_err(&path, e);
            return Err(self.fail(e));
        }
        if let Some(w) = self.mcap.take() {
            drop(w.into_inner());
        }
        let r = lock(&self.durable_out).finalize();
        r.map_err(|e| io_err(&path, e))?;
        Ok(self.stats.clone())
    }

    /// Give up on the file after an error: a last try to complete the open chunk, then the
    /// statistics of what reached the file and whether the open chunk made it.
    pub fn abandon(mut self) -> (FileStats, bool) {
        let flushed = self.mcap.is_some() && self.flush().is_ok();
        self.fail(io_err(Path::new(""), ""));
        (self.durable.clone(), flushed)
    }
}
