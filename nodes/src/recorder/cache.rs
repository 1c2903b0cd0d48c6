//! The message cache between the recorder's DDS readers and the disk, as rosbag2's
//! (`--max-cache-size` and its cache-consumer thread): the reading thread hands each sample to
//! a writer thread that owns the [`BagWriter`] and does the compression, the file writes and
//! the metadata updates. A `write()` that the kernel blocks (dirty-page throttling while other
//! processes write gigabytes: measured, a 0.86 s stall of both recorded topics during a
//! concurrent 6 GB `dd`, docs/soak.md) then delays only the writer; the readers keep draining
//! their DDS queues, which overflow in under a second at 1.24 kHz. The cache is bounded in
//! bytes: a sample that would take it over is refused, and the caller counts it as lost.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use flexstage_rosbag::{BagError, BagWriter, TopicId};

enum Command {
    AddTopic {
        name: String,
        type_name: String,
        schema: String,
        qos: String,
    },
    Write {
        topic: usize,
        time_ns: u64,
        data: Vec<u8>,
    },
    /// Complete the open chunk; `done` (if any) gets the outcome once it is on disk.
    Flush {
        done: Option<Sender<Result<(), String>>>,
    },
}

/// The reading side of the cache; the [`BagWriter`] lives on the writer thread until
/// [`BagCache::close`].
pub struct BagCache {
    tx: Option<Sender<Command>>,
    thread: Option<JoinHandle<BagWriter>>,
    /// Bytes handed over and not yet written [bytes].
    queued: Arc<AtomicU64>,
    /// The bound of `queued` [bytes].
    max_bytes: u64,
    /// The largest `queued` seen [bytes]: how far the disk fell behind.
    peak: AtomicU64,
    /// The writer thread's first error (it stops there).
    failed: Arc<Mutex<Option<String>>>,
    topics: usize,
}

impl BagCache {
    /// Start the writer thread on `bag`, the cache bounded to `max_bytes` [bytes].
    pub fn start(bag: BagWriter, max_bytes: u64) -> std::io::Result<Self> {
        let (tx, rx) = channel();
        let queued = Arc::new(AtomicU64::new(0));
        let failed = Arc::new(Mutex::new(None));
        let (q, f) = (queued.clone(), failed.clone());
        let thread = std::thread::Builder::new()
            .name("recorder-writer".into())
            .spawn(move || consume(bag, rx, &q, &f))?;
        Ok(BagCache {
            tx: Some(tx),
            thread: Some(thread),
            queued,
            max_bytes,
            peak: AtomicU64::new(0),
            failed,
            topics: 0,
        })
    }

    fn send(&self, c: Command) {
        // A closed channel means the writer stopped on an error, which `error()` reports.
        if let Some(tx) = &self.tx {
            let _ = tx.send(c);
        }
    }

    /// Register a topic (as [`BagWriter::add_topic_raw`]); returns its cache index.
    pub fn add_topic(&mut self, name: &str, type_name: &str, schema: &str, qos: &str) -> usize {
        self.send(Command::AddTopic {
            name: name.into(),
            type_name: type_name.into(),
            schema: schema.into(),
            qos: qos.into(),
        });
        self.topics += 1;
        self.topics - 1
    }

    /// Hand one sample (encapsulation header + CDR) over; `Err` gives it back when the cache
    /// is full (not recorded: the caller waits or counts it as lost).
    pub fn write(&self, topic: usize, time_ns: u64, data: Vec<u8>) -> Result<(), Vec<u8>> {
        let n = data.len() as u64;
        if self.queued.load(Ordering::Acquire) + n > self.max_bytes {
            return Err(data);
        }
        let now = self.queued.fetch_add(n, Ordering::AcqRel) + n;
        self.peak.fetch_max(now, Ordering::AcqRel);
        self.send(Command::Write {
            topic,
            time_ns,
            data,
        });
        Ok(())
    }

    /// Ask for the open chunk to be completed (does not wait).
    pub fn flush(&self) {
        self.send(Command::Flush { done: None });
    }

    /// Complete the open chunk and wait until it, and everything handed over before, is on
    /// disk.
    pub fn flush_and_wait(&self) -> Result<(), String> {
        let (tx, rx) = channel();
        self.send(Command::Flush { done: Some(tx) });
        rx.recv()
            .unwrap_or_else(|_| Err(self.error().unwrap_or_default()))
    }

    /// The most the cache held at once [bytes].
    pub fn peak_bytes(&self) -> u64 {
        self.peak.load(Ordering::Acquire)
    }

    /// The writer thread's error, if it stopped on one.
    pub fn error(&self) -> Option<String> {
        self.failed.lock().ok().and_then(|f| f.clone())
    }

    /// Let the writer write everything handed over, stop it and take the bag back, with the
    /// error the writer stopped on, if any.
    pub fn close(mut self) -> Result<(BagWriter, Option<String>), String> {
        drop(self.tx.take());
        let thread = self.thread.take().expect("writer thread until close");
        let bag = thread
            .join()
            .map_err(|_| "the recorder's writer thread panicked".to_string())?;
        Ok((bag, self.error()))
    }
}

/// The writer thread: write what arrives in order until the channel closes or a write fails.
fn consume(
    mut bag: BagWriter,
    rx: Receiver<Command>,
    queued: &AtomicU64,
    failed: &Mutex<Option<String>>,
) -> BagWriter {
    let mut ids: Vec<TopicId> = Vec::new();
    let fail = |e: BagError| {
        if let Ok(mut f) = failed.lock() {
            f.get_or_insert(e.to_string());
        }
    };
    for c in rx {
        match c {
            Command::AddTopic {
                name,
                type_name,
                schema,
                qos,
            } => match bag.add_topic_raw(&name, &type_name, &schema, &qos) {
                Ok(id) => ids.push(id),
                Err(e) => {
                    fail(e);
                    break;
                }
            },
            Command::Write {
                topic,
                time_ns,
                data,
            } => {
                queued.fetch_sub(data.len() as u64, Ordering::AcqRel);
                // Indices come from `add_topic`, whose commands precede their writes.
                let id = ids[topic];
                if let Err(e) = bag.write_cdr(id, time_ns, &data) {
                    bag.count_drop();
                    fail(e);
                    break;
                }
            }
            Command::Flush { done } => {
                let r = bag.flush();
                let outcome = r.as_ref().map(|_| ()).map_err(|e| e.to_string());
                if let Some(d) = done {
                    let _ = d.send(outcome);
                }
                if let Err(e) = r {
                    fail(e);
                    break;
                }
            }
        }
    }
    bag
}

#[cfg(test)]
mod tests {
    use super::*;
    use flexstage_rosbag::WriterOptions;

    fn cache(dir: &std::path::Path, max: u64) -> BagCache {
        let bag = BagWriter::create(dir, WriterOptions::default()).unwrap();
        BagCache::start(bag, max).unwrap()
    }

    #[test]
    fn what_is_handed_over_is_written_in_order_and_a_full_cache_refuses() {
        let dir = std::env::temp_dir().join(format!("flexstage-cache-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let mut c = cache(&dir, 1000);
        let t = c.add_topic("/a", "std_msgs/msg/String", "string data", "");
        for i in 0..50u64 {
            assert!(c.write(t, i, vec![0, 1, 0, 0, i as u8]).is_ok());
        }
        c.flush_and_wait().unwrap();
        assert_eq!(c.queued.load(Ordering::Acquire), 0);
        // With 700 bytes held back, a 1000-byte cache refuses a 400-byte sample and takes a
        // 200-byte one.
        c.queued.fetch_add(700, Ordering::AcqRel);
        assert_eq!(c.write(t, 60, vec![0u8; 400]), Err(vec![0u8; 400]));
        assert!(c.write(t, 61, vec![0u8; 200]).is_ok());
        c.queued.fetch_sub(700, Ordering::AcqRel);
        let (bag, err) = c.close().unwrap();
        assert_eq!(err, None);
        assert_eq!(bag.counts(), vec![("/a".to_string(), 51)]);
        bag.finish().unwrap();
        let _ = std::fs::remove_dir_all(&dir);
    }
}
