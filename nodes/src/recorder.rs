//! `recorder`: subscribes, as rosbag2 does, to the topics discovery finds publishers of (all,
//! a list, those matching a regex, minus those matching `exclude`), each with a QoS
//! compatible with its publishers' offered QoS (stored in the bag) or the topic's override,
//! and writes a rosbag2 directory through [`flexstage_rosbag::BagWriter`]:
//! the publisher's CDR bytes as received (no decode/re-encode), zstd/lz4 chunks completed every
//! `flush_interval_s` (what a SIGKILL can lose), optional split by size or duration, the run's
//! provenance in the metadata. SIGINT/SIGTERM → complete bag; SIGKILL → the bag as of the last
//! completed chunk or flush, every file with summary and footer and metadata.yaml current. A write error (unwritable path,
//! full disk) stops the node with an error naming the file, after writing a metadata.yaml
//! that lists what reached the disk. Lost samples are counted and reported, never hidden.

mod cache;
mod definitions;
mod params;
mod provenance;
mod qos;
mod raw;
mod snapshot;
mod subscribe;
mod topics;

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use flexstage_msgs::DiagnosticStatus;
use flexstage_rosbag::BagWriter;

use crate::shell::Shell;
use crate::NodeError;
use cache::BagCache;
use definitions::Definitions;
use params::{validate, writer_options};
pub use params::{RecorderParams, MIN_SPLIT_BYTES, MIN_SPLIT_DURATION_S};
use provenance::provenance;
use qos::load_overrides;
use snapshot::{Buffered, Ring, SnapshotServer, TriggerResponse};
use subscribe::{Recording, Subscribing};
use topics::Selection;

fn wall_ns() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_nanos() as u64)
        .unwrap_or(0)
}

/// What a finished recording reports.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordSummary {
    /// Bag directory.
    pub dir: PathBuf,
    /// Messages written per topic.
    pub counts: Vec<(String, u64)>,
    /// Samples lost before they reached the bag.
    pub lost: u64,
    /// .mcap files.
    pub files: usize,
    /// The most the message cache between the readers and the disk held at once [bytes].
    pub cache_peak_bytes: u64,
}

/// Run until `stop`; `default_ns` is the stage namespace.
pub fn run_in(default_ns: &str, argv: &[String], stop: Arc<AtomicBool>) -> Result<(), NodeError> {
    let s = record(default_ns, argv, stop)?;
    let total: u64 = s.counts.iter().map(|c| c.1).sum();
    println!(
        "recorder: {} messages in {} file(s) at {}, {} lost",
        total,
        s.files,
        s.dir.display(),
        s.lost
    );
    for (t, n) in &s.counts {
        println!("  {t}: {n}");
    }
    Ok(())
}

/// The recorder node's work; returns the summary once the bag is complete.
pub fn record(
    default_ns: &str,
    argv: &[String],
    stop: Arc<AtomicBool>,
) -> Result<RecordSummary, NodeError> {
    let (mut sh, params) =
        Shell::start::<RecorderParams>("recorder", default_ns, argv, validate, stop)?;
    let (p, _) = params.get();
    let opts = writer_options(&p, provenance(&sh, &p)?)?;
    let bag_err = |e: flexstage_rosbag::BagError| NodeError::Core(format!("recorder: {e}"));
    let bag = BagWriter::create(std::path::Path::new(&p.output), opts).map_err(bag_err)?;
    let mut bag = BagCache::start(bag, p.max_cache_size)
        .map_err(|e| NodeError::Core(format!("recorder: writer thread: {e}")))?;
    // The raw readers live on their own participant: ros2-client's node keeps its own private.
    let ctx = crate::dds::context()?;
    let subscriber = ctx
        .domain_participant()
        .create_subscriber(&rustdds::QosPolicyBuilder::new().build())
        .map_err(|e| NodeError::Ros(format!("DDS subscriber: {e:?}")))?;
    let overrides = if p.qos_profile_overrides_path.is_empty() {
        Default::default()
    } else {
        load_overrides(&p.qos_profile_overrides_path).map_err(NodeError::Params)?
    };
    let mut subs = Subscribing {
        ctx: &ctx,
        subscriber: &subscriber,
        selection: Selection::new(&sh, &p)?,
        definitions: Definitions::new(&p.msg_path).map_err(NodeError::Params)?,
        overrides,
        depth: p.queue_depth,
        seen: Default::default(),
    };
    let mut readers: Vec<Recording> = Vec::new();
    let mut snap = if p.snapshot_mode {
        let span = (p.snapshot_duration_s > 0.0).then_some((p.snapshot_duration_s * 1e9) as u64);
        Some((
            snapshot::server(&mut sh)?,
            Ring::new(p.max_cache_size, span),
        ))
    } else {
        None
    };
    sh.diagnose(
        sh.now(),
        DiagnosticStatus::OK,
        &format!("recording to {}", p.output),
        &[],
    );
    // rosbag2 polls the graph every 100 ms for new topics.
    let poll_every = Duration::from_millis(100);
    let mut last_poll: Option<Instant> = None;
    let flush_every = Duration::from_secs_f64(p.flush_interval_s);
    let mut last_loss_report = Instant::now();
    let mut last_flush = Instant::now();
    let mut result: Result<(), NodeError> = Ok(());
    loop {
        let stopping = sh.stopping();
        if last_poll.is_none_or(|t| t.elapsed() >= poll_every) {
            if let Err(e) = subs.poll(&sh, &mut bag, &mut readers) {
                result = Err(e);
                break;
            }
            last_poll = Some(Instant::now());
        }
        let any = match drain(&mut readers, &mut bag, snap.as_mut().map(|s| &mut s.1)) {
            Ok(any) => any,
            Err(e) => {
                result = Err(e);
                break;
            }
        };
        if let Some((server, ring)) = snap.as_mut() {
            if let Err(e) = serve_snapshot(server, ring, &mut bag) {
                result = Err(e);
                break;
            }
        }
        // Losses go to /diagnostics as they happen (so a long run says when), at most once a
        // second per topic with the count since the last report: rate-limited, never dropped.
        if stopping || last_loss_report.elapsed() >= Duration::from_secs(1) {
            report_losses(&sh, &mut readers, p.max_cache_size);
            last_loss_report = Instant::now();
        }
        if let Some(e) = bag.error() {
            result = Err(NodeError::Core(format!("recorder: {e}")));
            break;
        }
        if last_flush.elapsed() >= flush_every {
            bag.flush();
            last_flush = Instant::now();
        }
        if stopping {
            break;
        }
        if !any {
            std::thread::sleep(Duration::from_micros(500));
        }
    }
    close(bag, &readers, result, PathBuf::from(&p.output))
}

/// Take every waiting sample of every reader (so a SIGINT still writes what already arrived)
/// into the bag, or into `ring` in snapshot mode; whether there was any.
fn drain(
    readers: &mut [Recording],
    bag: &mut BagCache,
    mut ring: Option<&mut Ring>,
) -> Result<bool, NodeError> {
    let mut any = false;
    for rec in readers.iter_mut() {
        while let Some(bytes) = rec
            .reader
            .take()
            .map_err(|e| NodeError::Ros(format!("recorder reading {}: {e}", rec.name)))?
        {
            any = true;
            if let Some(ring) = ring.as_mut() {
                ring.push(Buffered {
                    topic: rec.id,
                    time_ns: wall_ns(),
                    data: bytes,
                });
            } else if bag.write(rec.id, wall_ns(), bytes).is_err() {
                rec.refused += 1;
                rec.refused_unreported += 1;
            }
        }
    }
    Ok(any)
}

/// A WARN on /diagnostics for each topic that lost samples since the last report: DDS
/// sequence gaps, and samples refused by a full bag cache (the disk slower than the topics for
/// longer than `max_cache_size` lasts).
fn report_losses(sh: &Shell, readers: &mut [Recording], max_cache_size: u64) {
    for r in readers.iter_mut() {
        let gaps = std::mem::take(&mut r.reader.unreported);
        let refused = std::mem::take(&mut r.refused_unreported);
        for (n, why) in [
            (gaps, "DDS sequence gaps".to_string()),
            (
                refused,
                format!("the bag cache of {max_cache_size} bytes was full"),
            ),
        ] {
            if n == 0 {
                continue;
            }
            sh.diagnose(
                sh.now(),
                DiagnosticStatus::WARN,
                &format!("lost {n} samples of {} ({why})", r.name),
                &[
                    ("topic", r.name.clone()),
                    ("lost", n.to_string()),
                    ("lost_total", (r.reader.lost + r.refused).to_string()),
                ],
            );
        }
    }
}

/// Count the losses into the bag and complete it (or, after `result`'s error, keep what
/// reached the disk readable and say where).
fn close(
    cache: BagCache,
    readers: &[Recording],
    mut result: Result<(), NodeError>,
    dir: PathBuf,
) -> Result<RecordSummary, NodeError> {
    let bag_err = |e: flexstage_rosbag::BagError| NodeError::Core(format!("recorder: {e}"));
    let peak = cache.peak_bytes();
    let (mut bag, failed) = cache.close().map_err(NodeError::Core)?;
    bag.set_custom("flexstage_cache_peak_bytes", peak.to_string());
    if let (Ok(()), Some(e)) = (&result, failed) {
        result = Err(NodeError::Core(format!("recorder: {e}")));
    }
    let lost: u64 = readers.iter().map(|r| r.reader.lost + r.refused).sum();
    bag.count_drops(lost);
    for r in readers {
        let n = r.reader.lost + r.refused;
        if n > 0 {
            bag.set_custom(
                &format!("flexstage_lost{}", r.name.replace('/', "_")),
                n.to_string(),
            );
        }
    }
    let counts = bag.counts();
    let files = bag.files().len();
    match result {
        Ok(()) => {
            bag.finish().map_err(bag_err)?;
            Ok(RecordSummary {
                dir,
                counts,
                lost,
                files,
                cache_peak_bytes: peak,
            })
        }
        Err(e) => {
            // Keep what reached the disk readable and say where it is.
            let kept = match bag.abort() {
                Ok(d) => format!("what was written is kept in {}", d.display()),
                Err(e2) => format!("metadata.yaml not written either ({e2})"),
            };
            Err(NodeError::Core(format!("{e}; {kept}")))
        }
    }
}

/// Answer a waiting `~/snapshot` request: write the buffer to the bag, completed on disk.
fn serve_snapshot(
    server: &SnapshotServer,
    ring: &mut Ring,
    bag: &mut BagCache,
) -> Result<(), NodeError> {
    let Ok(Some((id, _))) = server.receive_request() else {
        return Ok(());
    };
    let bytes = ring.bytes();
    let msgs = ring.take();
    let n = msgs.len();
    // The snapshot is the buffer's own bound in bytes, not the cache's: wait as it drains.
    for m in msgs {
        let mut data = m.data;
        while let Err(back) = bag.write(m.topic, m.time_ns, data) {
            if bag.error().is_some() {
                break;
            }
            data = back;
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
    }
    let written = bag.flush_and_wait();
    let response = match &written {
        Ok(()) => TriggerResponse {
            success: true,
            message: format!("{n} messages ({bytes} bytes) written"),
        },
        Err(e) => TriggerResponse {
            success: false,
            message: e.clone(),
        },
    };
    if let Err(e) = server.send_response(id, response) {
        eprintln!("recorder: snapshot answer not sent (the caller will time out): {e:?}");
    }
    written.map_err(|e| NodeError::Core(format!("recorder snapshot: {e}")))
}

/// Entry point of the recorder (namespace from `__ns`, default /planar_3dof).
pub fn run(argv: &[String], stop: Arc<AtomicBool>) -> Result<(), NodeError> {
    run_in("/planar_3dof", argv, stop)
}
