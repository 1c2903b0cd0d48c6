//! The output of one `.mcap` file, kept readable by indexed readers at every moment: what the
//! MCAP writer produces is held in memory until [`Durable::commit`], which writes it together
//! with a summary (schemas, channels, statistics, chunk index) and footer in one positioned
//! write at the end of the data on disk. The next commit writes its data over that summary
//! and appends a new one. So after a SIGKILL the file on disk is a complete MCAP file up to
//! the last commit (the recorder commits at every completed chunk and flush), read by the
//! Python `mcap` indexed reader and `rosbags` as it is. The MCAP writer's own summary replaces
//! ours at `finish`.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{Seek, SeekFrom, Write};
use std::os::unix::fs::FileExt;

use crate::parse::{record_at, Record, MAGIC};

/// A chunk as the summary indexes it.
struct ChunkEntry {
    start_ns: u64,
    end_ns: u64,
    offset: u64,
    length: u64,
    index_offsets: BTreeMap<u16, u64>,
    index_length: u64,
    compression: String,
    compressed: u64,
    uncompressed: u64,
}

/// The file and the index of what is on disk.
pub(crate) struct Durable {
    file: File,
    /// Bytes of the data section on disk [bytes].
    committed: u64,
    /// Length of the file on disk (data + our summary) [bytes].
    disk_len: u64,
    /// Bytes the writer produced after `committed`.
    buf: Vec<u8>,
    /// The writer's position (absolute) [bytes].
    cursor: u64,
    /// Schema records by id (topics of one type share one).
    schemas: BTreeMap<u16, Vec<u8>>,
    channels: Vec<Vec<u8>>,
    /// Chunk index records of the chunks before the last, as the summary holds them: a long
    /// recording has thousands of chunks, and ~100 bytes each instead of a structure with its
    /// own map and string keeps the writer's memory from growing with the run.
    sealed: Vec<u8>,
    /// Chunks in `sealed`.
    sealed_count: u32,
    /// (first, last) message time of the sealed chunks with messages [ns].
    sealed_bounds: Option<(u64, u64)>,
    /// The last chunk: its message indexes follow it, so it is sealed when the next begins.
    open: Option<ChunkEntry>,
    counts: BTreeMap<u16, u64>,
    metadata_records: u32,
}

fn put_str(v: &mut Vec<u8>, s: &str) {
    v.extend((s.len() as u32).to_le_bytes());
    v.extend(s.as_bytes());
}

fn put_record(out: &mut Vec<u8>, op: u8, body: &[u8]) {
    out.push(op);
    out.extend((body.len() as u64).to_le_bytes());
    out.extend(body);
}

fn put_map<K, V>(v: &mut Vec<u8>, m: &BTreeMap<K, V>, f: impl Fn(&mut Vec<u8>, &K, &V)) {
    let mut body = Vec::new();
    for (k, val) in m {
        f(&mut body, k, val);
    }
    v.extend((body.len() as u32).to_le_bytes());
    v.extend(body);
}

/// The Chunk Index record (op 0x08) of `c`.
fn put_chunk_index(out: &mut Vec<u8>, c: &ChunkEntry) {
    let mut b = Vec::with_capacity(96);
    for x in [c.start_ns, c.end_ns, c.offset, c.length] {
        b.extend(x.to_le_bytes());
    }
    put_map(&mut b, &c.index_offsets, |v, k, o| {
        v.extend(k.to_le_bytes());
        v.extend(o.to_le_bytes());
    });
    b.extend(c.index_length.to_le_bytes());
    put_str(&mut b, &c.compression);
    b.extend(c.compressed.to_le_bytes());
    b.extend(c.uncompressed.to_le_bytes());
    put_record(out, 0x08, &b);
}

impl Durable {
    pub fn new(file: File) -> Self {
        Durable {
            file,
            committed: 0,
            disk_len: 0,
            buf: Vec::new(),
            cursor: 0,
            schemas: BTreeMap::new(),
            channels: Vec::new(),
            sealed: Vec::new(),
            sealed_count: 0,
            sealed_bounds: None,
            open: None,
            counts: BTreeMap::new(),
            metadata_records: 0,
        }
    }

    /// Bytes the writer produced so far [bytes].
    pub fn len(&self) -> u64 {
        self.committed + self.buf.len() as u64
    }

    /// A schema the writer registered, for the summary.
    pub fn add_schema(&mut self, id: u16, name: &str, encoding: &str, data: &[u8]) {
        let mut b = id.to_le_bytes().to_vec();
        put_str(&mut b, name);
        put_str(&mut b, encoding);
        b.extend((data.len() as u32).to_le_bytes());
        b.extend(data);
        self.schemas.insert(id, b);
    }

    /// A channel the writer registered, for the summary.
    pub fn add_channel(
        &mut self,
        id: u16,
        schema_id: u16,
        topic: &str,
        encoding: &str,
        meta: &BTreeMap<String, String>,
    ) {
        let mut b = id.to_le_bytes().to_vec();
        b.extend(schema_id.to_le_bytes());
        put_str(&mut b, topic);
        put_str(&mut b, encoding);
        put_map(&mut b, meta, |v, k, val| {
            put_str(v, k);
            put_str(v, val);
        });
        self.channels.push(b);
    }

    /// Index the complete records in the buffer (chunks, their message indexes, metadata).
    fn index_buffer(&mut self) -> Result<(), String> {
        // The file's opening magic is the one thing before the first record.
        let mut pos = if self.committed == 0 && self.buf.starts_with(MAGIC) {
            8
        } else {
            0
        };
        while pos < self.buf.len() {
            let (rec, next) = record_at(&self.buf, pos)?;
            let at = self.committed + pos as u64;
            let len = (next - pos) as u64;
            match rec {
                Record::Chunk(c) => self.seal_and_open(ChunkEntry {
                    start_ns: c.start_ns,
                    end_ns: c.end_ns,
                    offset: at,
                    length: len,
                    index_offsets: BTreeMap::new(),
                    index_length: 0,
                    compression: c.compression.to_string(),
                    compressed: c.data.len() as u64,
                    uncompressed: c.uncompressed_size,
                }),
                Record::MessageIndex {
                    channel_id,
                    entries,
                } => {
                    *self.counts.entry(channel_id).or_insert(0) += entries;
                    if let Some(c) = self.open.as_mut() {
                        c.index_offsets.insert(channel_id, at);
                        c.index_length += len;
                    }
                }
                Record::Metadata { .. } => self.metadata_records += 1,
                _ => {}
            }
            pos = next;
        }
        Ok(())
    }

    /// Move the open chunk's index into `sealed` and make `next` the open one.
    fn seal_and_open(&mut self, next: ChunkEntry) {
        if let Some(c) = self.open.replace(next) {
            put_chunk_index(&mut self.sealed, &c);
            self.sealed_count += 1;
            if !c.index_offsets.is_empty() {
                let (a, b) = self.sealed_bounds.unwrap_or((c.start_ns, c.end_ns));
                self.sealed_bounds = Some((a.min(c.start_ns), b.max(c.end_ns)));
            }
        }
    }

    /// DataEnd, summary, footer and magic for a data section ending at `data_end`, appended
    /// to `out`.
    fn summary(&self, data_end: u64, out: &mut Vec<u8>) {
        let base = out.len();
        put_record(out, 0x0F, &0u32.to_le_bytes());
        let summary_start = out.len();
        for s in self.schemas.values() {
            put_record(out, 0x03, s);
        }
        for c in &self.channels {
            put_record(out, 0x04, c);
        }
        let open = self.open.as_ref().filter(|c| !c.index_offsets.is_empty());
        let (start, end) = match (self.sealed_bounds, open) {
            (Some((a, b)), Some(c)) => (a.min(c.start_ns), b.max(c.end_ns)),
            (Some(x), None) => x,
            (None, Some(c)) => (c.start_ns, c.end_ns),
            (None, None) => (0, 0),
        };
        let chunk_count = self.sealed_count + u32::from(self.open.is_some());
        let mut st = self.counts.values().sum::<u64>().to_le_bytes().to_vec();
        st.extend((self.schemas.len() as u16).to_le_bytes());
        st.extend((self.channels.len() as u32).to_le_bytes());
        st.extend(0u32.to_le_bytes());
        st.extend(self.metadata_records.to_le_bytes());
        st.extend(chunk_count.to_le_bytes());
        st.extend(start.to_le_bytes());
        st.extend(end.to_le_bytes());
        put_map(&mut st, &self.counts, |v, k, n| {
            v.extend(k.to_le_bytes());
            v.extend(n.to_le_bytes());
        });
        put_record(out, 0x0B, &st);
        out.extend_from_slice(&self.sealed);
        if let Some(c) = &self.open {
            put_chunk_index(out, c);
        }
        let summary_start_abs = data_end + (summary_start - base) as u64;
        out.push(0x02);
        out.extend(20u64.to_le_bytes());
        out.extend(summary_start_abs.to_le_bytes());
        out.extend(0u64.to_le_bytes());
        let crc = crc32fast::hash(&out[summary_start..]);
        out.extend(crc.to_le_bytes());
        out.extend(MAGIC);
    }

    fn write_at(&mut self, bytes: &[u8], at: u64) -> std::io::Result<()> {
        self.file.write_all_at(bytes, at)?;
        let end = at + bytes.len() as u64;
        if end < self.disk_len {
            self.file.set_len(end)?;
        }
        self.disk_len = end;
        Ok(())
    }

    /// Put what the writer produced on disk, followed by a summary and footer: the file is a
    /// complete MCAP file from here on.
    pub fn commit(&mut self) -> std::io::Result<()> {
        self.index_buffer().map_err(std::io::Error::other)?;
        let data_end = self.len();
        let mut bytes = std::mem::take(&mut self.buf);
        let n = bytes.len() as u64;
        self.summary(data_end, &mut bytes);
        let r = self.write_at(&bytes, self.committed);
        if r.is_ok() {
            self.committed += n;
            // Keep the allocation: the next commit needs as much, and a new one each time
            // leaves the allocator a trail of ever larger holes.
            bytes.clear();
        } else {
            bytes.truncate(n as usize);
        }
        self.buf = bytes;
        r
    }

    /// Put the rest on disk as the writer left it (after its own summary and footer).
    pub fn finalize(&mut self) -> std::io::Result<()> {
        let bytes = std::mem::take(&mut self.buf);
        self.write_at(&bytes, self.committed)?;
        self.committed += bytes.len() as u64;
        Ok(())
    }
}

impl Write for Durable {
    fn write(&mut self, data: &[u8]) -> std::io::Result<usize> {
        let Some(off) = self.cursor.checked_sub(self.committed) else {
            return Err(std::io::Error::other(
                "the MCAP writer went back before the committed data",
            ));
        };
        let off = off as usize;
        let end = off + data.len();
        if end > self.buf.len() {
            self.buf.resize(end, 0);
        }
        self.buf[off..end].copy_from_slice(data);
        self.cursor += data.len() as u64;
        Ok(data.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl Seek for Durable {
    fn seek(&mut self, pos: SeekFrom) -> std::io::Result<u64> {
        let target = match pos {
            SeekFrom::Start(n) => Some(n),
            SeekFrom::End(d) => self.len().checked_add_signed(d),
            SeekFrom::Current(d) => self.cursor.checked_add_signed(d),
        };
        match target {
            Some(t) if t <= self.len() => {
                self.cursor = t;
                Ok(t)
            }
            _ => Err(std::io::Error::other(format!(
                "seek {pos:?} outside the file"
            ))),
        }
    }
}
