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
    let mut bag = BagWriter::create(std::path::Path::new(&p.output), opts).map_err(bag_err)?;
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
            report_losses(&sh, &mut readers);
            last_loss_report = Instant::now();
        }
        if last_flush.elapsed() >= flush_every {
            if let Err(e) = bag.flush() {
                result = Err(bag_err(e));
                break;
            }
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
    bag: &mut BagWriter,
    mut ring: Option<&mut Ring>,
) -> Result<bool, NodeError> {
    let mut any = false;
    for Recording {
        id,
        name,
        reader: r,
    } in readers.iter_mut()
    {
        while let Some(bytes) = r
            .take()
            .map_err(|e| NodeError::Ros(format!("recorder reading {name}: {e}")))?
        {
            any = true;
            if let Some(ring) = ring.as_mut() {
                ring.push(Buffered {
                    topic: *id,
                    time_ns: wall_ns(),
                    data: bytes,
                });
            } else if let Err(e) = bag.write_cdr(*id, wall_ns(), &bytes) {
                bag.count_drop();
                return Err(NodeError::Core(format!("recorder: {e}")));
            }
        }
    }
    Ok(any)
}

/// A WARN on /diagnostics for each topic that lost samples since the last report.
fn report_losses(sh: &Shell, readers: &mut [Recording]) {
    for r in readers.iter_mut().filter(|r| r.reader.unreported > 0) {
        let n = std::mem::take(&mut r.reader.unreported);
        sh.diagnose(
            sh.now(),
            DiagnosticStatus::WARN,
            &format!("lost {n} samples of {} (DDS sequence gaps)", r.name),
            &[
                ("topic", r.name.clone()),
                ("lost", n.to_string()),
                ("lost_total", r.reader.lost.to_string()),
            ],
        );
    }
}

/// Count the losses into the bag and complete it (or, after `result`'s error, keep what
/// reached the disk readable and say where).
fn close(
    mut bag: BagWriter,
    readers: &[Recording],
    result: Result<(), NodeError>,
    dir: PathBuf,
) -> Result<RecordSummary, NodeError> {
    let bag_err = |e: flexstage_rosbag::BagError| NodeError::Core(format!("recorder: {e}"));
    let lost: u64 = readers.iter().map(|r| r.reader.lost).sum();
    bag.count_drops(lost);
    for Recording {
        name, reader: r, ..
    } in readers
    {
        if r.lost > 0 {
            bag.set_custom(
                &format!("flexstage_lost{}", name.replace('/', "_")),
                r.lost.to_string(),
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
    bag: &mut BagWriter,
) -> Result<(), NodeError> {
    let Ok(Some((id, _))) = server.receive_request() else {
        return Ok(());
    };
    let bytes = ring.bytes();
    let msgs = ring.take();
    let n = msgs.len();
    let mut written: Result<(), flexstage_rosbag::BagError> = Ok(());
    for m in msgs {
        written = bag.write_cdr(m.topic, m.time_ns, &m.data);
        if written.is_err() {
            break;
        }
    }
    let written = written.and_then(|()| bag.flush());
    let response = match &written {
        Ok(()) => TriggerResponse {
            success: true,
            message: format!("{n} messages ({bytes} bytes) written"),
        },
        Err(e) => TriggerResponse {
            success: false,
            message: e.to_string(),
        },
    };
    let _ = server.send_response(id, response);
    written.map_err(|e| NodeError::Core(format!("recorder snapshot: {e}")))
}

/// Entry point of the recorder (namespace from `__ns`, default /planar_3dof).
pub fn run(argv: &[String], stop: Arc<AtomicBool>) -> Result<(), NodeError> {
    run_in("/planar_3dof", argv, stop)
}
