//! The recorder's QoS, as rosbag2's: each topic's publishers' offered QoS (from discovery) is
//! stored in the bag, the subscription is made compatible with all of them (reliable only if
//! every publisher is, transient-local only if every publisher is), and a
//! `--qos-profile-overrides-path` YAML file (rosbag2's format) replaces that choice per topic.

use std::collections::BTreeMap;

use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::QosProfile;
use rustdds::policy;
use serde::Deserialize;

/// What one discovered publisher offers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Offered {
    /// RELIABLE (else BEST_EFFORT).
    pub reliable: bool,
    /// TRANSIENT_LOCAL or stronger (else VOLATILE).
    pub transient_local: bool,
    /// Deadline period [ns] (None = infinite).
    pub deadline_ns: Option<u64>,
    /// Lifespan [ns] (None = infinite).
    pub lifespan_ns: Option<u64>,
}

impl Offered {
    /// From a writer's SEDP data; absent policies take the DDS defaults (writers: RELIABLE,
    /// VOLATILE).
    pub fn from_discovery(w: &rustdds::discovery::DiscoveredWriterData) -> Self {
        let d = &w.publication_topic_data;
        let ns = |t: rustdds::Duration| {
            let n = t.to_nanoseconds();
            (n >= 0 && t != rustdds::Duration::INFINITE).then_some(n as u64)
        };
        Offered {
            reliable: !matches!(d.reliability, Some(policy::Reliability::BestEffort)),
            transient_local: !matches!(d.durability, None | Some(policy::Durability::Volatile)),
            deadline_ns: d.deadline.and_then(|x| ns(x.0)),
            lifespan_ns: d.lifespan.and_then(|x| ns(x.duration)),
        }
    }
}

/// rosbag2's `offered_qos_profiles` YAML (rmw enum numbers) for these publishers. SEDP does
/// not carry history and depth, so, as rosbag2 writes for discovered publishers, they are
/// "unknown" (3) and 0.
pub fn offered_yaml(offered: &[Offered]) -> String {
    let dur = |d: Option<u64>| match d {
        None => "\n    sec: 2147483647\n    nsec: 4294967295".to_string(),
        Some(n) => format!(
            "\n    sec: {}\n    nsec: {}",
            n / 1_000_000_000,
            n % 1_000_000_000
        ),
    };
    let inf = dur(None);
    let items: Vec<String> = offered
        .iter()
        .map(|o| {
            format!(
                "- history: 3\n  depth: 0\n  reliability: {}\n  durability: {}\n  deadline:{}\n  lifespan:{}\n  liveliness: 1\n  liveliness_lease_duration:{inf}\n  avoid_ros_namespace_conventions: false",
                if o.reliable { 1 } else { 2 },
                if o.transient_local { 1 } else { 2 },
                dur(o.deadline_ns),
                dur(o.lifespan_ns),
            )
        })
        .collect();
    items.join("\n")
}

/// The subscription's QoS: what every offered profile is compatible with, `depth` deep.
pub fn adapted(offered: &[Offered], depth: u32) -> Requested {
    Requested {
        reliable: !offered.is_empty() && offered.iter().all(|o| o.reliable),
        transient_local: !offered.is_empty() && offered.iter().all(|o| o.transient_local),
        keep_all: false,
        depth,
    }
}

/// The QoS a recorder subscription requests.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Requested {
    /// RELIABLE (else BEST_EFFORT).
    pub reliable: bool,
    /// TRANSIENT_LOCAL (else VOLATILE).
    pub transient_local: bool,
    /// KEEP_ALL (else KEEP_LAST `depth`).
    pub keep_all: bool,
    /// Queue depth [messages].
    pub depth: u32,
}

impl Requested {
    /// As a ros2-client profile.
    pub fn profile(&self) -> QosProfile {
        let p = QosProfile::subscription_default();
        let p = if self.reliable {
            p.reliability_reliable(WhenFull::DEFAULT)
        } else {
            p.reliability_best_effort()
        };
        p.durability(if self.transient_local {
            Durability::TransientLocal
        } else {
            Durability::Volatile
        })
        .history(if self.keep_all {
            History::KeepAll
        } else {
            History::KeepLast {
                depth: self.depth as usize,
            }
        })
    }
}

/// One topic's entry in a rosbag2 QoS override file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct OverrideEntry {
    reliability: Option<String>,
    durability: Option<String>,
    history: Option<String>,
    depth: Option<i64>,
}

/// Per-topic overrides from a rosbag2 `--qos-profile-overrides-path` file
/// (`/topic: {reliability: reliable, durability: volatile, history: keep_last, depth: 10}`);
/// policies an entry leaves out keep the adapted value. Errors name the file and the topic.
pub fn load_overrides(path: &str) -> Result<BTreeMap<String, Override>, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("qos_profile_overrides_path {path}: cannot read: {e}"))?;
    parse_overrides(path, &text)
}

/// A topic's override: each `Some` replaces the adapted policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Override {
    /// Reliable?
    pub reliable: Option<bool>,
    /// Transient local?
    pub transient_local: Option<bool>,
    /// Keep all?
    pub keep_all: Option<bool>,
    /// Depth [messages].
    pub depth: Option<u32>,
}

impl Override {
    /// `base` with this override applied.
    pub fn apply(&self, base: Requested) -> Requested {
        Requested {
            reliable: self.reliable.unwrap_or(base.reliable),
            transient_local: self.transient_local.unwrap_or(base.transient_local),
            keep_all: self.keep_all.unwrap_or(base.keep_all),
            depth: self.depth.unwrap_or(base.depth),
        }
    }
}

fn choice(
    file: &str,
    topic: &str,
    key: &str,
    v: &str,
    yes: &str,
    no: &str,
) -> Result<bool, String> {
    match v {
        _ if v == yes => Ok(true),
        _ if v == no || v == "system_default" => Ok(false),
        _ => Err(format!(
            "{file}: {topic}: {key} {v:?} must be {yes}, {no} or system_default"
        )),
    }
}

/// [`load_overrides`] of the text `text` of file `file`.
pub fn parse_overrides(file: &str, text: &str) -> Result<BTreeMap<String, Override>, String> {
    let raw: BTreeMap<String, OverrideEntry> =
        serde_yaml::from_str(text).map_err(|e| format!("{file}: {e}"))?;
    let mut out = BTreeMap::new();
    for (topic, e) in raw {
        if !topic.starts_with('/') {
            return Err(format!(
                "{file}: topic {topic:?} must be an absolute name (/…)"
            ));
        }
        let c = |key: &str, v: &Option<String>, yes: &str, no: &str| {
            v.as_deref()
                .map(|v| choice(file, &topic, key, v, yes, no))
                .transpose()
        };
        let depth = match e.depth {
            None => None,
            Some(d) if (1..=1_000_000).contains(&d) => Some(d as u32),
            Some(d) => return Err(format!("{file}: {topic}: depth {d} must be in [1, 1e6]")),
        };
        let o = Override {
            reliable: c("reliability", &e.reliability, "reliable", "best_effort")?,
            transient_local: c("durability", &e.durability, "transient_local", "volatile")?,
            keep_all: c("history", &e.history, "keep_all", "keep_last")?,
            depth,
        };
        out.insert(topic, o);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overrides_parse_and_bad_values_name_file_and_topic() {
        let m = parse_overrides(
            "o.yaml",
            "/a: {reliability: reliable, durability: volatile, history: keep_last, depth: 10}\n/b: {reliability: best_effort}\n",
        )
        .unwrap();
        let base = adapted(&[], 1000);
        assert_eq!(
            m["/a"].apply(base),
            Requested {
                reliable: true,
                transient_local: false,
                keep_all: false,
                depth: 10
            }
        );
        let both = Offered {
            reliable: true,
            transient_local: true,
            deadline_ns: None,
            lifespan_ns: None,
        };
        let b = m["/b"].apply(adapted(&[both], 5));
        assert!(!b.reliable && b.transient_local && b.depth == 5, "{b:?}");
        let e = parse_overrides("o.yaml", "/a: {reliability: sometimes}").unwrap_err();
        assert!(
            e.contains("o.yaml") && e.contains("/a") && e.contains("sometimes"),
            "{e}"
        );
        let e = parse_overrides("o.yaml", "/a: {depth: 0}").unwrap_err();
        assert!(e.contains("depth 0"), "{e}");
        let e = parse_overrides("o.yaml", "/a: {deepth: 3}").unwrap_err();
        assert!(e.contains("o.yaml") && e.contains("deepth"), "{e}");
        assert!(parse_overrides("o.yaml", "a: {depth: 3}")
            .unwrap_err()
            .contains("absolute"));
    }

    #[test]
    fn subscription_is_reliable_only_if_every_publisher_is() {
        let o = |r, t| Offered {
            reliable: r,
            transient_local: t,
            deadline_ns: None,
            lifespan_ns: None,
        };
        assert!(adapted(&[o(true, false), o(true, true)], 1).reliable);
        assert!(!adapted(&[o(true, false), o(false, false)], 1).reliable);
        assert!(!adapted(&[o(true, false), o(true, true)], 1).transient_local);
        assert!(adapted(&[o(true, true)], 1).transient_local);
    }
}
