//! `flexstage soak`: the embedded planar_3dof node set for a long run (default 1 h) with the
//! trajectory node cycling the circle program and the recorder on, then the figures of
//! docs/soak.md: resident memory growth, lost messages, watchdog trips and the circle metrics
//! revolution by revolution from the bag. Exits non-zero when a target is missed.
//!
//! By default the set runs on simulated time in lockstep (docs/nodes.md), `--wall-clock` on
//! the wall clock. Everything runs in this process (the node threads and the recorder), so the process's
//! resident set (`VmRSS` of /proc/self/status) is the suite's memory.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::soak_report::{evaluate, Sample, SoakFigures};

/// Arguments of `flexstage soak`.
#[derive(clap::Args)]
pub struct SoakArgs {
    /// Run time [s].
    #[arg(long, default_value_t = 3600.0)]
    pub duration: f64,
    /// Directory to create for the bag, rss.csv and soak.json (must not exist).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Resident memory sampling interval [s].
    #[arg(long, default_value_t = 10.0)]
    pub sample_interval: f64,
    /// Memory baseline taken this long after the start [s] (DDS and the bag writer reach
    /// their working size first); the growth is measured from there to the end.
    #[arg(long, default_value_t = 300.0)]
    pub warmup: f64,
    /// Circle diameter [m].
    #[arg(long, default_value_t = 50e-6)]
    pub diameter: f64,
    /// Tangential speed [m/s].
    #[arg(long, default_value_t = 8e-6)]
    pub speed: f64,
    /// Dwell on the start point before and after each revolution [s] (≥ the homing window).
    #[arg(long, default_value_t = 6.0)]
    pub dwell: f64,
    /// Homing averaging window of the circle metrics [s].
    #[arg(long, default_value_t = 5.0)]
    pub homing_window: f64,
    /// Target: largest resident memory growth after the warm-up [%]. 1 % for the hour; a
    /// minute-long run still sees the ±1–2 % wander of the allocator's working set.
    #[arg(long, default_value_t = 1.0)]
    pub max_rss_growth: f64,
    /// Start the next .mcap file after this much recorded time [s] (the recorder's
    /// `split_max_duration_s`, rosbag2's `--max-bag-duration`). An MCAP writer holds the index
    /// of every chunk of its file until the file is closed (~1.2 chunks/s here): one file for
    /// the hour grows the process by ~3 MB, files of 300 s keep it flat (docs/soak.md).
    #[arg(long, default_value_t = 300.0)]
    pub split_duration: f64,
    /// Run the nodes on the wall clock instead of simulated time. On simulated time (the
    /// default) stage_sim owns /clock and the set runs in lockstep, so a loaded machine slows
    /// the run instead of starving its loops; on the wall clock a machine too busy for the
    /// 1.24 kHz loop trips the watchdogs, rightly, and the soak then measures the machine.
    #[arg(long)]
    pub wall_clock: bool,
}

fn positive(name: &str, v: f64) -> Result<(), String> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(format!("{name} {v} must be finite and > 0"))
    }
}

/// The trajectory node's section: the circle program, enabled at start, repeated.
fn trajectory_params(a: &SoakArgs) -> String {
    format!(
        "trajectory:\n  ros__parameters:\n    enabled: true\n    repeat: true\n    program:\n      \
         kind: circle\n      diameter_m: {:e}\n      speed_m_per_s: {:e}\n      approach_s: 1.0\n      \
         dwell_s: {:?}\n",
        a.diameter, a.speed, a.dwell
    )
}

/// Bytes the allocator has handed out [kB] (glibc's mallinfo2: in-use chunks + mmapped
/// blocks).
fn heap_used_kb() -> u64 {
    // SAFETY: mallinfo2 only reads the allocator's counters.
    let m = unsafe { libc::mallinfo2() };
    ((m.uordblks + m.hblkhd) / 1024) as u64
}

fn sample(t_s: f64) -> Result<Sample, String> {
    Ok(Sample {
        t_s,
        rss_kb: rss_kb()?,
        heap_used_kb: heap_used_kb(),
        load_1min: load_1min()?,
    })
}

/// The 1-minute load average, first field of /proc/loadavg [-].
fn load_1min() -> Result<f64, String> {
    let s = std::fs::read_to_string("/proc/loadavg").map_err(|e| format!("/proc/loadavg: {e}"))?;
    s.split_whitespace()
        .next()
        .and_then(|v| v.parse().ok())
        .ok_or_else(|| format!("/proc/loadavg: no load average in {s:?}"))
}

/// Resident set of this process [kB], from /proc/self/status.
fn rss_kb() -> Result<u64, String> {
    let s = std::fs::read_to_string("/proc/self/status")
        .map_err(|e| format!("/proc/self/status: {e}"))?;
    s.lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .ok_or_else(|| "/proc/self/status: no VmRSS line".to_string())
}

/// The recorder's ROS arguments: the circle test's topics and every node's diagnostics, a
/// new file every `split_s`.
fn recorder_argv(bag: &Path, split_s: f64) -> Vec<String> {
    let out = bag.to_string_lossy().replace('\'', "''");
    [
        "--ros-args",
        "-r",
        "__ns:=/planar_3dof",
        "-p",
        &format!("output:='{out}'"),
        "-p",
        "topics:=['setpoint', 'pose', '/diagnostics']",
        "-p",
        &format!("split_max_duration_s:={split_s:?}"),
    ]
    .map(String::from)
    .to_vec()
}

/// Sample the resident set every `interval` until `deadline` or `stop`, appending to `csv`.
fn sample_memory(
    csv: &Path,
    interval: Duration,
    deadline: Instant,
    stop: &AtomicBool,
) -> Result<Vec<Sample>, String> {
    let mut f = std::fs::File::create(csv).map_err(|e| format!("{}: {e}", csv.display()))?;
    writeln!(f, "t_s,rss_kb,heap_used_kb,load_1min")
        .map_err(|e| format!("{}: {e}", csv.display()))?;
    let start = Instant::now();
    let mut next = start;
    let mut samples = Vec::new();
    while !stop.load(Ordering::Relaxed) && Instant::now() < deadline {
        if Instant::now() >= next {
            let s = sample(start.elapsed().as_secs_f64())?;
            writeln!(
                f,
                "{:.1},{},{},{}",
                s.t_s, s.rss_kb, s.heap_used_kb, s.load_1min
            )
            .map_err(|e| format!("{}: {e}", csv.display()))?;
            samples.push(s);
            next += interval;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    samples.push(sample(start.elapsed().as_secs_f64())?);
    Ok(samples)
}

/// Run the soak and report; Err when it cannot run or a target is missed.
pub fn run(a: SoakArgs) -> Result<(), String> {
    for (n, v) in [
        ("--duration", a.duration),
        ("--sample-interval", a.sample_interval),
        ("--diameter", a.diameter),
        ("--speed", a.speed),
        ("--homing-window", a.homing_window),
        ("--max-rss-growth", a.max_rss_growth),
        ("--split-duration", a.split_duration),
    ] {
        positive(n, v)?;
    }
    if !(a.warmup.is_finite() && a.warmup >= 0.0 && a.warmup < a.duration) {
        return Err(format!(
            "--warmup {} s must be ≥ 0 and shorter than --duration {} s",
            a.warmup, a.duration
        ));
    }
    if !(a.dwell.is_finite() && a.dwell >= a.homing_window) {
        return Err(format!(
            "--dwell {} s must be at least --homing-window {} s",
            a.dwell, a.homing_window
        ));
    }
    std::fs::create_dir(&a.output).map_err(|e| format!("--output {}: {e}", a.output.display()))?;
    let traj = a.output.join("trajectory.yaml");
    std::fs::write(&traj, trajectory_params(&a)).map_err(|e| format!("{}: {e}", traj.display()))?;
    let bag = a.output.join("bag");
    // The recorder stops before the node set: taking the set down deactivates the drivers
    // (safe state, drives ramped to zero), and that ramp is not part of any revolution.
    let stop = Arc::new(AtomicBool::new(false));
    let stop_recorder = Arc::new(AtomicBool::new(false));
    let stop_suite = Arc::new(AtomicBool::new(false));
    let all = [stop.clone(), stop_recorder.clone(), stop_suite.clone()];
    ctrlc::set_handler(move || all.iter().for_each(|s| s.store(true, Ordering::Relaxed)))
        .map_err(|e| format!("signal handler: {e}"))?;
    let started = Instant::now();
    let deadline = started + Duration::from_secs_f64(a.duration);
    let traj_arg = traj.to_string_lossy().into_owned();
    let wall_clock = a.wall_clock;
    let args_of = move |role: &str| -> Vec<String> {
        let mut v: Vec<String> = ["--ros-args", "--params-file", &traj_arg]
            .map(String::from)
            .to_vec();
        if !wall_clock {
            v.push("-p".into());
            v.push(match role {
                "stage_sim" => "publish_clock:=true".into(),
                _ => "use_sim_time:=true".into(),
            });
        }
        v
    };
    let st = stop_suite.clone();
    let suite = std::thread::spawn(move || {
        flexstage_nodes::launch::embedded_with("planar_3dof", args_of, st)
    });
    let (st, argv) = (stop_recorder.clone(), recorder_argv(&bag, a.split_duration));
    let recorder =
        std::thread::spawn(move || flexstage_nodes::recorder::record("/planar_3dof", &argv, st));
    let interval = Duration::from_secs_f64(a.sample_interval);
    let sampled = sample_memory(&a.output.join("rss.csv"), interval, deadline, &stop);
    let interrupted = stop.swap(true, Ordering::Relaxed);
    stop_recorder.store(true, Ordering::Relaxed);
    let summary = recorder
        .join()
        .map_err(|_| "the recorder panicked".to_string())?;
    stop_suite.store(true, Ordering::Relaxed);
    let suite = suite
        .join()
        .map_err(|_| "the node set panicked".to_string())?;
    let samples = sampled?;
    suite.map_err(|e| format!("node set: {e}"))?;
    let summary = summary.map_err(|e| format!("recorder: {e}"))?;
    if interrupted {
        return Err(format!(
            "interrupted after {:.0} s; the bag is in {}",
            started.elapsed().as_secs_f64(),
            bag.display()
        ));
    }
    let figures: SoakFigures = evaluate(
        &bag,
        &summary,
        &samples,
        a.warmup,
        a.homing_window,
        !a.wall_clock,
        a.max_rss_growth,
        a.split_duration,
    )?;
    let json = a.output.join("soak.json");
    std::fs::write(&json, figures.to_json()).map_err(|e| format!("{}: {e}", json.display()))?;
    print!("{}", figures.to_text());
    println!("figures: {}", json.display());
    let missed = figures.missed_targets();
    if missed.is_empty() {
        Ok(())
    } else {
        Err(format!("soak targets missed: {}", missed.join("; ")))
    }
}
