//! What a soak reads from its bag besides the circle: the /diagnostics statuses classified
//! (watchdog trips, stale holds, the recorder's loss reports), the end of the warm-up on the
//! stamps' clock, the gaps in the pose stamps and stage_sim's lockstep misses.

use flexstage_msgs::DiagnosticStatus;
use flexstage_rosbag::Decoded;

/// Pose gaps listed by stamp in the figures (the count is complete).
pub const MAX_GAPS_LISTED: usize = 20;

/// The /diagnostics statuses of `bag`, classified.
pub struct Diagnostics {
    /// Watchdog trips (`watchdog:` WARN/ERROR statuses).
    pub trips: u64,
    /// Stale-input holds.
    pub stale: u64,
    /// The recorder's loss reports: (log time since the bag's first message [s], message).
    pub losses: Vec<(f64, String)>,
    /// Other WARN/ERROR statuses: ("node: message", count).
    pub other: Vec<(String, u64)>,
}

/// Classify the /diagnostics statuses of `bag`.
pub fn diagnostics(bag: &flexstage_rosbag::Bag) -> Diagnostics {
    let (mut trips, mut stale) = (0, 0);
    let mut other: Vec<(String, u64)> = Vec::new();
    let mut losses = Vec::new();
    let t0 = bag.messages.first().map_or(0, |m| m.log_time_ns);
    for m in &bag.messages {
        let Decoded::Diagnostics(d) = &m.msg else {
            continue;
        };
        for st in d
            .status
            .iter()
            .filter(|s| s.level >= DiagnosticStatus::WARN)
        {
            if st.message.starts_with("watchdog:") {
                trips += 1;
            } else if st.message.contains("stale") {
                stale += 1;
            } else if st.name.ends_with("/recorder") && st.message.starts_with("lost ") {
                let t = m.log_time_ns.saturating_sub(t0) as f64 * 1e-9;
                losses.push((t, st.message.clone()));
            } else {
                let key = format!("{}: {}", st.name, st.message);
                match other.iter_mut().find(|(k, _)| *k == key) {
                    Some((_, n)) => *n += 1,
                    None => other.push((key, 1)),
                }
            }
        }
    }
    Diagnostics {
        trips,
        stale,
        losses,
        other,
    }
}

/// Stamp [s] of the first pose logged `warmup_s` of wall (log) time after the bag's first
/// message: the warm-up's end on the stamps' clock. None if the bag is shorter.
pub fn warmup_stamp(bag: &flexstage_rosbag::Bag, warmup_s: f64) -> Option<f64> {
    let topic = bag.topics.iter().position(|t| t.name.ends_with("/pose"))?;
    let end = bag.messages.first()?.log_time_ns + (warmup_s * 1e9) as u64;
    bag.messages
        .iter()
        .find(|m| m.topic == topic && m.log_time_ns >= end)
        .and_then(|m| m.msg.stamp_s())
}

/// Pose samples missing after stamp `from_s`: Σ (round(Δt / period) − 1) over the stamp
/// steps, the period the median step; and the stamps before the first
/// [`MAX_GAPS_LISTED`] gaps [s].
pub fn pose_gaps(bag: &flexstage_rosbag::Bag, from_s: f64) -> (u64, Vec<f64>) {
    let Some(topic) = bag.topics.iter().position(|t| t.name.ends_with("/pose")) else {
        return (0, Vec::new());
    };
    let stamps: Vec<f64> = bag
        .messages
        .iter()
        .filter(|m| m.topic == topic)
        .filter_map(|m| m.msg.stamp_s())
        .collect();
    let mut steps: Vec<f64> = stamps.windows(2).map(|w| w[1] - w[0]).collect();
    if steps.is_empty() {
        return (0, Vec::new());
    }
    steps.sort_by(f64::total_cmp);
    let period = steps[steps.len() / 2];
    let (mut n, mut at) = (0, Vec::new());
    for w in stamps.windows(2).filter(|w| w[0] >= from_s && period > 0.0) {
        let missing = (((w[1] - w[0]) / period).round() as u64).saturating_sub(1);
        if missing > 0 && at.len() < MAX_GAPS_LISTED {
            at.push(w[0]);
        }
        n += missing;
    }
    (n, at)
}

/// stage_sim's `lockstep_misses` (a running count on its /diagnostics status) from the first
/// report stamped at or after `from_s` to the last [-]; None without two such reports.
pub fn lockstep_misses(bag: &flexstage_rosbag::Bag, from_s: f64) -> Option<u64> {
    let counts: Vec<u64> = bag
        .messages
        .iter()
        .filter_map(|m| match &m.msg {
            Decoded::Diagnostics(d) if d.header.stamp.as_secs() >= from_s => Some(d),
            _ => None,
        })
        .flat_map(|d| d.status.iter())
        .filter(|s| s.name.ends_with("/stage_sim"))
        .filter_map(|s| s.values.iter().find(|v| v.key == "lockstep_misses"))
        .filter_map(|v| v.value.parse().ok())
        .collect();
    match (counts.first(), counts.last()) {
        (Some(a), Some(b)) if counts.len() >= 2 => Some(b.saturating_sub(*a)),
        _ => None,
    }
}
