//! One `.mcap` file read so that damage costs only the damaged bytes: the summary (when the
//! footer is intact) gives the schemas, channels and chunk offsets; the data section is then
//! read record by record, and at a record that does not parse (a flipped length, a cut) the
//! reader resynchronises on the next intact chunk, found from the summary's chunk index or by
//! scanning for a chunk header whose every field is consistent. A chunk is taken whole or not
//! at all (decompressed and CRC-checked first). Schemas and channels are collected from the
//! whole file before any message is handed on, so messages of a chunk whose channel records
//! sat in a damaged chunk are still resolved when the summary or a later chunk names them.

use std::collections::{BTreeMap, BTreeSet};

use crate::parse::{chunk_records, known_opcode, record_at, Chunk, Record, MAGIC, MAX_CHUNK_BYTES};

/// Receives the records of a file: first every header, schema, channel and metadata record,
/// then the messages in file order.
pub(crate) trait Sink {
    fn header(&mut self, profile: &str);
    fn schema(&mut self, id: u16, name: &str, encoding: &str, data: &[u8]);
    fn channel(
        &mut self,
        id: u16,
        schema_id: u16,
        topic: &str,
        message_encoding: &str,
        metadata: &BTreeMap<String, String>,
    );
    fn metadata(&mut self, name: &str, metadata: &BTreeMap<String, String>);
    fn message(
        &mut self,
        channel_id: u16,
        sequence: u32,
        log_time: u64,
        publish_time: u64,
        data: &[u8],
    );
}

/// What reading one file found.
#[derive(Debug, Default)]
pub(crate) struct ScanReport {
    /// Chunks read whole.
    pub chunks: u64,
    /// Chunk compressions seen ("" = none).
    pub compression: BTreeSet<String>,
    /// Whether the file ends with a valid footer.
    pub complete: bool,
    /// Message records handed to the sink.
    pub messages: u64,
    /// What was skipped, each naming the file and offset.
    pub warnings: Vec<String>,
}

/// Where records were found: top-level records of the file by offset, or a chunk's
/// decompressed records.
enum Item {
    Top(usize),
    Chunk(Vec<u8>),
}

/// The footer's summary start, if the file ends with a valid footer and magic.
fn footer(bytes: &[u8]) -> Option<u64> {
    let n = bytes.len();
    if n < 8 + 8 + 29 || &bytes[n - 8..] != MAGIC {
        return None;
    }
    match record_at(bytes, n - 8 - 29) {
        Ok((Record::Footer { summary_start }, end)) if end == n - 8 => Some(summary_start),
        _ => None,
    }
}

/// Whether a chunk record at `p` has a consistent header and decompresses whole.
fn intact_chunk(bytes: &[u8], p: usize) -> Option<(Vec<u8>, String, usize)> {
    match record_at(bytes, p) {
        Ok((Record::Chunk(c), next)) => take(&c).ok().map(|r| (r, c.compression.to_string(), next)),
        _ => None,
    }
}

/// The chunk's records if its header is consistent, it decompresses whole, its CRC matches
/// and every record inside parses.
fn take(c: &Chunk) -> Result<Vec<u8>, String> {
    if !matches!(c.compression, "" | "zstd" | "lz4") || c.uncompressed_size > MAX_CHUNK_BYTES {
        return Err(format!(
            "implausible chunk header (compression {:?}, {} bytes uncompressed)",
            c.compression, c.uncompressed_size
        ));
    }
    let records = c.records()?;
    chunk_records(&records)?;
    Ok(records)
}

/// The next offset in `from..end` holding an intact chunk.
fn resync(bytes: &[u8], from: usize, end: usize, indexed: &BTreeSet<usize>) -> Option<usize> {
    let by_index = indexed.range(from..end).next().copied();
    let limit = by_index.unwrap_or(end);
    let scanned = (from..limit).find(|&p| bytes[p] == 0x06 && intact_chunk(bytes, p).is_some());
    scanned.or(by_index)
}

/// Read `bytes` (one file, named `where_` in warnings) into `sink`.
pub(crate) fn scan(bytes: &[u8], where_: &str, sink: &mut impl Sink) -> ScanReport {
    let mut rep = ScanReport::default();
    if bytes.len() < 8 || &bytes[..8] != MAGIC {
        rep.warnings.push(format!(
            "{where_}: not an MCAP file (no MCAP magic at its start)"
        ));
        return rep;
    }
    let mut items: Vec<(usize, Item)> = Vec::new();
    let mut indexed = BTreeSet::new();
    let mut data_end = bytes.len();
    if let Some(start) = footer(bytes) {
        rep.complete = true;
        data_end = bytes.len() - 8 - 29;
        if start != 0 {
            if (8..data_end as u64).contains(&start) {
                data_end = start as usize;
                summary(
                    bytes,
                    start as usize,
                    bytes.len() - 37,
                    &mut items,
                    &mut indexed,
                    &mut rep,
                    where_,
                );
            } else {
                rep.warnings.push(format!(
                    "{where_}: footer's summary offset {start} is outside the file; read without the summary"
                ));
            }
        }
    }
    let mut done = BTreeSet::new();
    let mut pos = 8;
    while pos < data_end {
        let err = match record_at(&bytes[..data_end], pos) {
            Ok((Record::Footer { .. }, _)) => break,
            Ok((Record::Chunk(c), next)) => match take(&c) {
                Ok(records) => {
                    rep.chunks += 1;
                    rep.compression.insert(c.compression.to_string());
                    items.push((pos, Item::Chunk(records)));
                    done.insert(pos);
                    pos = next;
                    continue;
                }
                Err(e) => format!("chunk at offset {pos}: {e}"),
            },
            Ok((Record::Other(op), _)) if !known_opcode(op) && op < 0x80 => {
                format!("offset {pos}: opcode 0x{op:02x} is not an MCAP record")
            }
            Ok((_, next)) => {
                items.push((pos, Item::Top(pos)));
                pos = next;
                continue;
            }
            Err(e) => e,
        };
        match resync(bytes, pos + 1, data_end, &indexed) {
            Some(next) => {
                rep.warnings.push(format!(
                    "{where_}: bytes {pos}..{next} skipped: {err} (corrupted bytes; the next intact chunk is read)"
                ));
                pos = next;
            }
            None => {
                rep.warnings.push(format!(
                    "{where_}: reading stopped at offset {pos}: {err} (truncated or corrupted file; the records before are kept)"
                ));
                break;
            }
        }
    }
    // Chunks the summary indexes that the pass above did not reach.
    for &p in indexed.difference(&done) {
        if let Some((records, compression, _)) = intact_chunk(bytes, p) {
            rep.chunks += 1;
            rep.compression.insert(compression);
            items.push((p, Item::Chunk(records)));
        }
    }
    items.sort_by_key(|i| i.0);
    deliver(bytes, &items, sink, &mut rep);
    if !rep.complete {
        rep.warnings.push(format!(
            "{where_}: no footer (file not closed); read up to its last complete record"
        ));
    }
    rep
}

/// The summary section's schemas and channels (kept as items) and chunk offsets.
fn summary(
    bytes: &[u8],
    start: usize,
    end: usize,
    items: &mut Vec<(usize, Item)>,
    indexed: &mut BTreeSet<usize>,
    rep: &mut ScanReport,
    where_: &str,
) {
    let mut pos = start;
    while pos < end {
        match record_at(&bytes[..end], pos) {
            Ok((Record::Schema { .. } | Record::Channel { .. }, next)) => {
                items.push((pos, Item::Top(pos)));
                pos = next;
            }
            Ok((Record::ChunkIndex { offset }, next)) => {
                if offset < start as u64 {
                    indexed.insert(offset as usize);
                }
                pos = next;
            }
            Ok((_, next)) => pos = next,
            Err(e) => {
                rep.warnings.push(format!(
                    "{where_}: summary: {e}; the rest of the summary is not used"
                ));
                return;
            }
        }
    }
}

fn item_records<'a>(bytes: &'a [u8], item: &'a Item) -> Vec<Record<'a>> {
    match item {
        Item::Top(p) => record_at(bytes, *p).map(|r| vec![r.0]).unwrap_or_default(),
        // Checked when the chunk was taken.
        Item::Chunk(buf) => chunk_records(buf).unwrap_or_default(),
    }
}

/// Hand the records to the sink in three sweeps over every item: schemas (and header and
/// metadata), then channels, then messages; so each finds what it refers to wherever in the
/// file that was written.
fn deliver(bytes: &[u8], items: &[(usize, Item)], sink: &mut impl Sink, rep: &mut ScanReport) {
    for sweep in 0..3 {
        for (_, item) in items {
            for r in item_records(bytes, item) {
                match (sweep, r) {
                    (0, Record::Header { profile }) => sink.header(profile),
                    (
                        0,
                        Record::Schema {
                            id,
                            name,
                            encoding,
                            data,
                        },
                    ) => sink.schema(id, name, encoding, data),
                    (0, Record::Metadata { name, metadata }) => sink.metadata(name, &metadata),
                    (
                        1,
                        Record::Channel {
                            id,
                            schema_id,
                            topic,
                            message_encoding,
                            metadata,
                        },
                    ) => sink.channel(id, schema_id, topic, message_encoding, &metadata),
                    (
                        2,
                        Record::Message {
                            channel_id,
                            sequence,
                            log_time,
                            publish_time,
                            data,
                        },
                    ) => {
                        rep.messages += 1;
                        sink.message(channel_id, sequence, log_time, publish_time, data);
                    }
                    _ => {}
                }
            }
        }
    }
}
