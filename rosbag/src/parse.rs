//! MCAP records parsed from bytes that may be damaged: every length read from the file is
//! checked against the bytes actually left before anything is sliced, and a chunk is
//! decompressed into a buffer that grows with what the decompressor really produces, never
//! preallocated from the chunk's own `uncompressed_size` (a flipped bit there asked for
//! 378 PB). Errors are text naming the offset; nothing here panics on any input.

use std::collections::BTreeMap;
use std::io::Read;

/// The 8 bytes that open and close an MCAP file.
pub(crate) const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";

/// Largest uncompressed chunk accepted [bytes]: rosbag2 writes 4 MiB chunks, our recorder at
/// most 64 MiB (plus one message); anything past this is a damaged size field or a
/// decompression bomb. The buffer then grows by doubling to at most 256 MiB.
pub(crate) const MAX_CHUNK_BYTES: u64 = 128 << 20;

/// What a decompression buffer may reserve up front [bytes]; past it, it grows as data comes.
const RESERVE_CAP: u64 = 16 << 20;

/// A read position in a byte slice; every read is bounds-checked.
pub(crate) struct Cur<'a> {
    b: &'a [u8],
    p: usize,
}

impl<'a> Cur<'a> {
    pub fn new(b: &'a [u8]) -> Self {
        Cur { b, p: 0 }
    }

    pub fn left(&self) -> usize {
        self.b.len() - self.p
    }

    /// The next `n` bytes; `n` comes from the file, so it is checked before any use.
    pub fn take(&mut self, n: u64) -> Result<&'a [u8], String> {
        if n > self.left() as u64 {
            return Err(format!(
                "length {n} exceeds the {} bytes left of its record",
                self.left()
            ));
        }
        let s = &self.b[self.p..self.p + n as usize];
        self.p += n as usize;
        Ok(s)
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N], String> {
        let mut a = [0u8; N];
        a.copy_from_slice(self.take(N as u64)?);
        Ok(a)
    }

    pub fn u8(&mut self) -> Result<u8, String> {
        Ok(self.array::<1>()?[0])
    }
    pub fn u16(&mut self) -> Result<u16, String> {
        Ok(u16::from_le_bytes(self.array()?))
    }
    pub fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.array()?))
    }
    pub fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.array()?))
    }

    /// u32 length-prefixed bytes.
    pub fn bytes32(&mut self) -> Result<&'a [u8], String> {
        let n = self.u32()?;
        self.take(n.into())
    }

    /// u32 length-prefixed UTF-8.
    pub fn str(&mut self) -> Result<&'a str, String> {
        std::str::from_utf8(self.bytes32()?).map_err(|e| format!("string: {e}"))
    }

    /// u32 byte-length-prefixed map of strings.
    pub fn map(&mut self) -> Result<BTreeMap<String, String>, String> {
        let mut c = Cur::new(self.bytes32()?);
        let mut m = BTreeMap::new();
        while c.left() > 0 {
            let k = c.str()?;
            let v = c.str()?;
            m.insert(k.to_string(), v.to_string());
        }
        Ok(m)
    }
}

/// A chunk record: its messages compressed as one block.
#[derive(Debug)]
pub(crate) struct Chunk<'a> {
    pub start_ns: u64,
    pub end_ns: u64,
    pub uncompressed_size: u64,
    pub crc: u32,
    pub compression: &'a str,
    pub data: &'a [u8],
}

/// One MCAP record (the kinds flexstage uses; the rest are `Other`).
#[derive(Debug)]
pub(crate) enum Record<'a> {
    Header {
        profile: &'a str,
    },
    Footer {
        summary_start: u64,
    },
    Schema {
        id: u16,
        name: &'a str,
        encoding: &'a str,
        data: &'a [u8],
    },
    Channel {
        id: u16,
        schema_id: u16,
        topic: &'a str,
        message_encoding: &'a str,
        metadata: BTreeMap<String, String>,
    },
    Message {
        channel_id: u16,
        sequence: u32,
        log_time: u64,
        publish_time: u64,
        data: &'a [u8],
    },
    Chunk(Chunk<'a>),
    MessageIndex {
        channel_id: u16,
        /// Messages the index lists (16 bytes each).
        entries: u64,
    },
    ChunkIndex {
        offset: u64,
    },
    Metadata {
        name: &'a str,
        metadata: BTreeMap<String, String>,
    },
    DataEnd,
    /// A record of another opcode (attachments, statistics, summary offsets…).
    Other(u8),
}

/// Opcodes the MCAP specification defines (0x01–0x0F).
pub(crate) fn known_opcode(op: u8) -> bool {
    (0x01..=0x0F).contains(&op)
}

/// The record at `pos` of `buf` and the offset of the next record.
pub(crate) fn record_at(buf: &[u8], pos: usize) -> Result<(Record<'_>, usize), String> {
    let mut c = Cur::new(buf.get(pos..).unwrap_or(&[]));
    let op = c
        .u8()
        .map_err(|e| format!("offset {pos}: record opcode: {e}"))?;
    let len = c
        .u64()
        .map_err(|e| format!("offset {pos}: record length: {e}"))?;
    let body = c
        .take(len)
        .map_err(|e| format!("offset {pos}: record 0x{op:02x}: {e}"))?;
    let rec = parse_body(op, body).map_err(|e| format!("offset {pos}: record 0x{op:02x}: {e}"))?;
    Ok((rec, pos + 9 + len as usize))
}

fn parse_body(op: u8, body: &[u8]) -> Result<Record<'_>, String> {
    let mut c = Cur::new(body);
    Ok(match op {
        0x01 => Record::Header { profile: c.str()? },
        0x02 => Record::Footer {
            summary_start: c.u64()?,
        },
        0x03 => Record::Schema {
            id: c.u16()?,
            name: c.str()?,
            encoding: c.str()?,
            data: c.bytes32()?,
        },
        0x04 => Record::Channel {
            id: c.u16()?,
            schema_id: c.u16()?,
            topic: c.str()?,
            message_encoding: c.str()?,
            metadata: c.map()?,
        },
        0x05 => Record::Message {
            channel_id: c.u16()?,
            sequence: c.u32()?,
            log_time: c.u64()?,
            publish_time: c.u64()?,
            data: c.take(c.left() as u64)?,
        },
        0x06 => {
            let start_ns = c.u64()?;
            let end_ns = c.u64()?;
            let uncompressed_size = c.u64()?;
            let crc = c.u32()?;
            let compression = c.str()?;
            let n = c.u64()?;
            Record::Chunk(Chunk {
                start_ns,
                end_ns,
                uncompressed_size,
                crc,
                compression,
                data: c.take(n)?,
            })
        }
        0x07 => {
            let channel_id = c.u16()?;
            let n = c.u32()?;
            c.take(n.into())?;
            Record::MessageIndex {
                channel_id,
                entries: u64::from(n) / 16,
            }
        }
        0x08 => {
            c.u64()?;
            c.u64()?;
            Record::ChunkIndex { offset: c.u64()? }
        }
        0x0C => Record::Metadata {
            name: c.str()?,
            metadata: c.map()?,
        },
        0x0F => Record::DataEnd,
        o => Record::Other(o),
    })
}

impl Chunk<'_> {
    /// The chunk's records, decompressed and CRC-checked (a CRC of 0 means none was written).
    pub fn records(&self) -> Result<Vec<u8>, String> {
        let size = self.uncompressed_size;
        if size > MAX_CHUNK_BYTES {
            return Err(format!(
                "uncompressed size {size} bytes exceeds the {MAX_CHUNK_BYTES}-byte limit"
            ));
        }
        let mut out = Vec::with_capacity(size.min(RESERVE_CAP) as usize);
        // One byte more than announced is read, so a chunk larger than it says is caught.
        let got = match self.compression {
            "" => (&self.data[..]).take(size + 1).read_to_end(&mut out),
            "zstd" => zstd::stream::read::Decoder::new(self.data)
                .and_then(|d| d.take(size + 1).read_to_end(&mut out)),
            "lz4" => {
                lz4::Decoder::new(self.data).and_then(|d| d.take(size + 1).read_to_end(&mut out))
            }
            other => return Err(format!("compression {other:?} is not zstd, lz4 or none")),
        };
        got.map_err(|e| format!("{} decompression: {e}", self.compression))?;
        if out.len() as u64 != size {
            return Err(format!(
                "{} bytes after decompression, the chunk says {size}",
                out.len()
            ));
        }
        if self.crc != 0 {
            let crc = crc32fast::hash(&out);
            if crc != self.crc {
                return Err(format!(
                    "CRC 0x{crc:08x} of the records, the chunk says 0x{:08x}",
                    self.crc
                ));
            }
        }
        Ok(out)
    }
}

/// Every record of a decompressed chunk, or the first error (a chunk is taken whole or not
/// at all).
pub(crate) fn chunk_records(buf: &[u8]) -> Result<Vec<Record<'_>>, String> {
    let mut v = Vec::new();
    let mut pos = 0;
    while pos < buf.len() {
        let (r, next) = record_at(buf, pos)?;
        if matches!(r, Record::Chunk(_)) {
            return Err(format!("offset {pos}: a chunk inside a chunk"));
        }
        v.push(r);
        pos = next;
    }
    Ok(v)
}
