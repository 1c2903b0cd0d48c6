//! The figures of a soak run (`flexstage soak`, docs/soak.md) and its targets: resident
//! memory growth after the warm-up ≤ 1 % (the hour's target; settable for short runs), no lost message (DDS sequence gaps at the recorder,
//! writer drops, bag counts = recorder counts), no watchdog trip and no stale-input hold on
//! /diagnostics, and the same circle metrics revolution after revolution.

use crate::soak_bag::{diagnostics, lockstep_misses, pose_gaps, warmup_stamp};
use crate::soak_memory::memory_windows;
use std::path::Path;

use flexstage_analyse::revolutions::analyse_revolutions;
use flexstage_analyse::{bag_to_series, CircleOptions};
use flexstage_nodes::recorder::RecordSummary;
use flexstage_rosbag::read_bag;
use serde_json::json;

/// Largest spread of one metric over the revolutions after the warm-up, (max − min) as a
/// fraction of the median [-]: the run is stationary when the revolutions differ by noise only.
pub const MAX_METRIC_SPREAD: f64 = 0.5;
/// Spread floor [m]: below a nanometre the metrics are the probes' noise, not the stage.
pub const METRIC_SPREAD_FLOOR_M: f64 = 1e-9;

/// One resident-memory sample.
#[derive(Debug, Clone, Copy)]
pub struct Sample {
    /// Time since the start [s].
    pub t_s: f64,
    /// Resident set [kB].
    pub rss_kb: u64,
    /// Of it, what the allocator has handed out and not had back [kB] (glibc's mallinfo2:
    /// small chunks in use + mmapped blocks). Flat while the resident set grows means the
    /// growth is the allocator's free space (fragmentation), not data kept.
    pub heap_used_kb: u64,
    /// The machine's 1-minute load average [-] (/proc/loadavg), beside the memory because a
    /// loaded machine holds samples longer in the DDS queues.
    pub load_1min: f64,
}

/// One revolution's paper metrics [m] and start [s, bag series time].
#[derive(Debug, Clone, Copy)]
pub struct Revolution {
    /// Start of the revolution [s].
    pub start_s: f64,
    /// |mean radial error| [m].
    pub accuracy_m: f64,
    /// RMS radial error [m].
    pub precision_m: f64,
    /// Homing accuracy [m].
    pub homing_m: f64,
}

/// Everything a soak measured.
#[derive(Debug, Clone)]
pub struct SoakFigures {
    /// Recorded span [s].
    pub duration_s: f64,
    /// Messages per topic as the recorder wrote them.
    pub counts: Vec<(String, u64)>,
    /// Topics whose count read back differs from the recorder's: (topic, written, read).
    pub count_mismatches: Vec<(String, u64, u64)>,
    /// Samples lost before the bag (the recorder's count: sequence gaps, writer drops).
    pub lost: u64,
    /// Pose samples missing after the warm-up: gaps in the pose stamps, which under lockstep
    /// advance by exactly one period per step (None on the wall clock, where they need not).
    pub pose_gaps_after_warmup: Option<u64>,
    /// Where the pose stamps skip after the warm-up: the stamp before each gap [s] (the
    /// first [`crate::soak_bag::MAX_GAPS_LISTED`]).
    pub pose_gap_stamps_s: Vec<f64>,
    /// Steps stage_sim took after the warm-up without the answer to the previous one, after
    /// waiting the lockstep's 50 ms (its `lockstep_misses` on /diagnostics, last report after
    /// the warm-up minus the first; None without such reports). A sample lost anywhere in the
    /// loop's chain shows here, so it tells a loss inside the node set from one at the
    /// recorder.
    pub lockstep_misses_after_warmup: Option<u64>,
    /// The most the recorder's message cache held at once [bytes]: how far the disk fell
    /// behind the topics.
    pub cache_peak_bytes: u64,
    /// Reader warnings (skipped or cut data).
    pub bag_warnings: Vec<String>,
    /// Watchdog trips reported on /diagnostics.
    pub watchdog_trips: u64,
    /// Stale-input holds reported on /diagnostics.
    pub stale_holds: u64,
    /// The recorder's loss reports on /diagnostics: (log time since the bag's first message
    /// [s], message).
    pub loss_reports: Vec<(f64, String)>,
    /// Other WARN/ERROR statuses: (message, count).
    pub other_warnings: Vec<(String, u64)>,
    /// Resident set after the warm-up: median over the first of [`memory_windows`] [kB].
    pub rss_baseline_kb: u64,
    /// Resident set at the end: median over the last of [`memory_windows`] [kB].
    pub rss_end_kb: u64,
    /// The stretches compared, first and last [s since the sampling started].
    pub memory_windows_s: (std::ops::Range<f64>, std::ops::Range<f64>),
    /// Largest resident set after the warm-up [kB].
    pub rss_max_kb: u64,
    /// Heap in use (see [`Sample::heap_used_kb`]), medians over the same stretches as the
    /// resident set [kB].
    pub heap_used_kb: (u64, u64),
    /// Warm-up [s] (memory baseline, and revolutions starting earlier are not compared).
    pub warmup_s: f64,
    /// End of the warm-up on the bag series' time base [s]: the series runs on simulated
    /// time, which a loaded machine slows below the wall clock the warm-up is counted in.
    pub warmup_series_s: f64,
    /// Every revolution found.
    pub revolutions: Vec<Revolution>,
    /// Revolutions that could not be analysed and stretches without samples: (time [s, bag
    /// series time], reason).
    pub revolution_gaps: Vec<(f64, String)>,
    /// Target: largest resident memory growth [%].
    pub max_rss_growth_percent: f64,
    /// Pose samples in one homing window [-] (window × pose rate).
    pub homing_window_samples: f64,
}

/// (min, median, max) of `v` (non-empty).
fn spread(mut v: Vec<f64>) -> (f64, f64, f64) {
    v.sort_by(f64::total_cmp);
    (v[0], v[v.len() / 2], v[v.len() - 1])
}

impl SoakFigures {
    /// Resident memory growth from the warm-up to the end [%].
    pub fn rss_growth_percent(&self) -> f64 {
        (self.rss_end_kb as f64 - self.rss_baseline_kb as f64) / self.rss_baseline_kb as f64 * 100.0
    }

    /// The revolutions compared: those starting after the warm-up (its end mapped onto the
    /// series' simulated time through the pose log times). The recording stops before the
    /// drivers are deactivated, so the last whole revolution is as good as the others.
    pub fn compared(&self) -> Vec<Revolution> {
        self.revolutions
            .iter()
            .copied()
            .filter(|r| r.start_s >= self.warmup_series_s)
            .collect()
    }

    /// (name, min, median, max) of each metric over the compared revolutions [m].
    pub fn metric_spreads(&self) -> Vec<(&'static str, f64, f64, f64)> {
        let c = self.compared();
        if c.is_empty() {
            return Vec::new();
        }
        let of = |f: fn(&Revolution) -> f64| spread(c.iter().map(f).collect());
        let mut out = Vec::new();
        for (name, f) in [
            (
                "tracking accuracy",
                (|r: &Revolution| r.accuracy_m) as fn(&Revolution) -> f64,
            ),
            ("tracking precision", |r| r.precision_m),
            ("homing accuracy", |r| r.homing_m),
        ] {
            let (lo, med, hi) = of(f);
            out.push((name, lo, med, hi));
        }
        out
    }

    /// The targets missed, each said with its figure.
    pub fn missed_targets(&self) -> Vec<String> {
        let mut m = Vec::new();
        let g = self.rss_growth_percent();
        if g > self.max_rss_growth_percent {
            m.push(format!(
                "resident memory grew {g:.2} % (target ≤ {} %)",
                self.max_rss_growth_percent
            ));
        }
        if self.pose_gaps_after_warmup.unwrap_or(self.lost) > 0 || !self.count_mismatches.is_empty()
        {
            m.push(format!(
                "{} lost ({:?} pose samples after the warm-up), {} topics read back with other counts",
                self.lost,
                self.pose_gaps_after_warmup,
                self.count_mismatches.len()
            ));
        }
        if !self.bag_warnings.is_empty() {
            m.push(format!("bag read with warnings: {:?}", self.bag_warnings));
        }
        if self.watchdog_trips > 0 || self.stale_holds > 0 {
            m.push(format!(
                "{} watchdog trips, {} stale holds (target 0)",
                self.watchdog_trips, self.stale_holds
            ));
        }
        if !self.revolution_gaps.is_empty() {
            let first = &self.revolution_gaps[0];
            m.push(format!(
                "{} gaps in the revolutions (first at {:.3} s: {})",
                self.revolution_gaps.len(),
                first.0,
                first.1
            ));
        }
        if self.compared().len() < 2 {
            m.push(format!(
                "{} revolutions after the warm-up (need ≥ 2 to compare)",
                self.compared().len()
            ));
        }
        let precision = self
            .metric_spreads()
            .iter()
            .find(|m| m.0 == "tracking precision")
            .map_or(0.0, |m| m.2);
        for (name, lo, med, hi) in self.metric_spreads() {
            // The homing accuracy is a mean over one homing window: its noise is the tracking
            // precision (the probes' noise) over √(samples in the window), and a handful of
            // revolutions' values range over up to ~6 of those standard errors.
            let noise = match name {
                "homing accuracy" => 6.0 * precision / self.homing_window_samples.max(1.0).sqrt(),
                _ => 0.0,
            };
            let allowed = (MAX_METRIC_SPREAD * med)
                .max(METRIC_SPREAD_FLOOR_M)
                .max(noise);
            if hi - lo > allowed {
                m.push(format!(
                    "{name} spread {:.2} nm over the revolutions (median {:.2} nm, allowed {:.2} nm)",
                    (hi - lo) * 1e9,
                    med * 1e9,
                    allowed * 1e9
                ));
            }
        }
        m
    }

    /// The figures as JSON (soak.json).
    pub fn to_json(&self) -> String {
        let revs: Vec<_> = self
            .revolutions
            .iter()
            .map(|r| {
                json!({"start_s": r.start_s, "tracking_accuracy_m": r.accuracy_m,
                       "tracking_precision_m": r.precision_m, "homing_accuracy_m": r.homing_m})
            })
            .collect();
        let v = json!({
            "duration_s": self.duration_s,
            "counts": self.counts.iter().map(|(t, n)| json!({"topic": t, "messages": n})).collect::<Vec<_>>(),
            "count_mismatches": self.count_mismatches.len(),
            "lost": self.lost,
            "recorder_cache_peak_bytes": self.cache_peak_bytes,
            "pose_gaps_after_warmup": self.pose_gaps_after_warmup,
            "pose_gap_stamps_s": self.pose_gap_stamps_s,
            "lockstep_misses_after_warmup": self.lockstep_misses_after_warmup,
            "bag_warnings": self.bag_warnings,
            "watchdog_trips": self.watchdog_trips,
            "stale_holds": self.stale_holds,
            "loss_reports": self.loss_reports.iter().map(|(t, w)| json!({"log_time_s": t, "message": w})).collect::<Vec<_>>(),
            "other_warnings": self.other_warnings.iter().map(|(w, n)| json!({"message": w, "count": n})).collect::<Vec<_>>(),
            "warmup_s": self.warmup_s,
            "warmup_series_s": self.warmup_series_s,
            "rss_baseline_kb": self.rss_baseline_kb,
            "memory_windows_s": [
                [self.memory_windows_s.0.start, self.memory_windows_s.0.end],
                [self.memory_windows_s.1.start, self.memory_windows_s.1.end]
            ],
            "rss_end_kb": self.rss_end_kb,
            "rss_max_kb": self.rss_max_kb,
            "heap_used_baseline_kb": self.heap_used_kb.0,
            "heap_used_end_kb": self.heap_used_kb.1,
            "rss_growth_percent": self.rss_growth_percent(),
            "revolutions": revs,
            "revolution_gaps": self.revolution_gaps.iter().map(|(t, r)| json!({"time_s": t, "reason": r})).collect::<Vec<_>>(),
            "revolutions_compared": self.compared().len(),
            "missed_targets": self.missed_targets(),
        });
        serde_json::to_string_pretty(&v).unwrap_or_default()
    }

    /// The figures for a person.
    pub fn to_text(&self) -> String {
        let mut s = format!(
            "soak: {:.0} s recorded, {} messages, {} lost ({:?} pose samples after the warm-up, {:?} lockstep misses; recorder cache peak {} kB), {} watchdog trips, {} stale holds\n",
            self.duration_s,
            self.counts.iter().map(|c| c.1).sum::<u64>(),
            self.lost,
            self.pose_gaps_after_warmup,
            self.lockstep_misses_after_warmup,
            self.cache_peak_bytes / 1024,
            self.watchdog_trips,
            self.stale_holds
        );
        s += &format!(
            "resident memory (medians over {:.0}–{:.0} s and {:.0}–{:.0} s, after the {:.0} s warm-up): {} kB, {} kB ({:+.2} %), max {} kB; heap in use {} kB, {} kB\n",
            self.memory_windows_s.0.start,
            self.memory_windows_s.0.end,
            self.memory_windows_s.1.start,
            self.memory_windows_s.1.end,
            self.warmup_s,
            self.rss_baseline_kb,
            self.rss_end_kb,
            self.rss_growth_percent(),
            self.rss_max_kb,
            self.heap_used_kb.0,
            self.heap_used_kb.1
        );
        s += &format!(
            "revolutions: {} found, {} compared\n",
            self.revolutions.len(),
            self.compared().len()
        );
        for (name, lo, med, hi) in self.metric_spreads() {
            s += &format!(
                "  {name}: min {:.2} nm, median {:.2} nm, max {:.2} nm\n",
                lo * 1e9,
                med * 1e9,
                hi * 1e9
            );
        }
        for t in &self.pose_gap_stamps_s {
            s += &format!("  pose stamps skip after {t:.6} s\n");
        }
        for (t, w) in &self.loss_reports {
            s += &format!("  recorder at {t:.1} s (log time): {w}\n");
        }
        for (t, r) in &self.revolution_gaps {
            s += &format!("  gap at {t:.3} s: {r}\n");
        }
        for (w, n) in &self.other_warnings {
            s += &format!("  other warning ×{n}: {w}\n");
        }
        for m in self.missed_targets() {
            s += &format!("MISSED: {m}\n");
        }
        s
    }
}

/// Median step of the time base [s] (the pose period; 1 s if there are fewer than two samples).
fn pose_period_s(s: &flexstage_core::timeseries::TimeSeries) -> f64 {
    let mut d: Vec<f64> = s.time.windows(2).map(|w| w[1] - w[0]).collect();
    if d.is_empty() {
        return 1.0;
    }
    d.sort_by(f64::total_cmp);
    d[d.len() / 2].max(1e-9)
}

/// Read the bag back and compute the figures (`lockstep`: the set ran on simulated time).
pub fn evaluate(
    bag_dir: &Path,
    summary: &RecordSummary,
    samples: &[Sample],
    warmup_s: f64,
    homing_window_s: f64,
    lockstep: bool,
    max_rss_growth_percent: f64,
    cycle_s: f64,
) -> Result<SoakFigures, String> {
    let bag = read_bag(bag_dir).map_err(|e| e.to_string())?;
    let count_mismatches = summary
        .counts
        .iter()
        .filter_map(|(t, n)| {
            let read = bag.topic(t).map_or(0, |s| s.count);
            (read != *n).then(|| (t.clone(), *n, read))
        })
        .collect();
    let diag = diagnostics(&bag);
    let series = bag_to_series(&bag).map_err(|e| e.to_string())?;
    // Infinite when the bag is shorter than the warm-up: nothing after it to compare.
    let warm_stamp = warmup_stamp(&bag, warmup_s).unwrap_or(f64::INFINITY);
    let warmup_series_s = warm_stamp - series.t0_ns as f64 * 1e-9;
    let opts = CircleOptions {
        homing_window_s,
        preload_ratio: None,
    };
    let found = analyse_revolutions(&series.series, &opts).map_err(|e| e.to_string())?;
    let revolution_gaps = found
        .gaps
        .into_iter()
        .map(|g| (g.time_s, g.reason))
        .collect();
    let revolutions = found
        .analysed
        .into_iter()
        .map(|a| Revolution {
            start_s: a.start_s,
            accuracy_m: a.metrics.tracking_accuracy_m,
            precision_m: a.metrics.tracking_precision_m,
            homing_m: a.metrics.homing_accuracy_m,
        })
        .collect();
    let after: Vec<&Sample> = samples.iter().filter(|s| s.t_s >= warmup_s).collect();
    let (Some(_), Some(last)) = (after.first(), after.last()) else {
        return Err(format!("no memory sample after the {warmup_s} s warm-up"));
    };
    // From the warm-up itself, not its first sample (a few ms later, which would skip to the
    // next file boundary).
    let (head, tail) = memory_windows(warmup_s, last.t_s, cycle_s);
    let median_in = |w: &std::ops::Range<f64>, of: fn(&Sample) -> u64| -> u64 {
        let mut v: Vec<u64> = after
            .iter()
            .filter(|s| w.contains(&s.t_s))
            .map(|s| of(s))
            .collect();
        v.sort_unstable();
        v.get(v.len() / 2).copied().unwrap_or(0)
    };
    let rss = |s: &Sample| s.rss_kb;
    let heap = |s: &Sample| s.heap_used_kb;
    let heap_used_kb = (median_in(&head, heap), median_in(&tail, heap));
    let gaps = lockstep.then(|| pose_gaps(&bag, warm_stamp));
    Ok(SoakFigures {
        duration_s: bag.duration_s(),
        counts: summary.counts.clone(),
        count_mismatches,
        lost: summary.lost,
        cache_peak_bytes: summary.cache_peak_bytes,
        pose_gaps_after_warmup: gaps.as_ref().map(|g| g.0),
        pose_gap_stamps_s: gaps.map(|g| g.1).unwrap_or_default(),
        lockstep_misses_after_warmup: lockstep_misses(&bag, warm_stamp),
        bag_warnings: bag.warnings.clone(),
        watchdog_trips: diag.trips,
        stale_holds: diag.stale,
        loss_reports: diag.losses,
        other_warnings: diag.other,
        rss_baseline_kb: median_in(&head, rss),
        rss_end_kb: median_in(&tail, rss),
        memory_windows_s: (head, tail),
        rss_max_kb: after.iter().map(|s| s.rss_kb).max().unwrap_or(0),
        heap_used_kb,
        warmup_s,
        warmup_series_s,
        revolutions,
        revolution_gaps,
        max_rss_growth_percent,
        homing_window_samples: homing_window_s / pose_period_s(&series.series),
    })
}
