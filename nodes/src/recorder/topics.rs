//! Which topics the recorder subscribes to, as rosbag2 chooses them: the ROS topics DDS
//! discovery reports publishers for (with each publisher's offered QoS), narrowed by the
//! `topics` list, the `regex` and the `exclude` regex.

use std::collections::BTreeMap;

use super::qos::Offered;
use super::RecorderParams;
use crate::shell::Shell;
use crate::NodeError;

/// The recorder's topic filter.
pub struct Selection {
    /// Resolved names (empty = every topic).
    names: Vec<String>,
    regex: regex::Regex,
    exclude: Option<regex::Regex>,
}

impl Selection {
    /// From the `topics`, `regex` and `exclude` parameters (names resolved by `sh`).
    pub fn new(sh: &Shell, p: &RecorderParams) -> Result<Self, NodeError> {
        let re = |key: &str, s: &str| {
            regex::Regex::new(s).map_err(|e| NodeError::Params(format!("recorder {key}: {e}")))
        };
        Ok(Selection {
            names: p.topics.iter().map(|t| sh.resolve(t)).collect(),
            regex: re("regex", &p.regex)?,
            exclude: if p.exclude.is_empty() {
                None
            } else {
                Some(re("exclude", &p.exclude)?)
            },
        })
    }

    /// Is `name` (absolute) to be recorded?
    pub fn wants(&self, name: &str) -> bool {
        (self.names.is_empty() || self.names.iter().any(|n| n == name))
            && self.regex.is_match(name)
            && !self.exclude.as_ref().is_some_and(|x| x.is_match(name))
    }
}

/// ROS 2's DDS type name `pkg::msg::dds_::Name_` as `pkg/msg/Name`.
pub fn ros_type(dds: &str) -> Option<String> {
    let mut it = dds.split("::");
    match (it.next(), it.next(), it.next(), it.next(), it.next()) {
        (Some(pkg), Some("msg"), Some("dds_"), Some(name), None) => {
            let name = name.strip_suffix('_')?;
            (!pkg.is_empty() && !name.is_empty()).then(|| format!("{pkg}/msg/{name}"))
        }
        _ => None,
    }
}

/// A discovered ROS topic: its type and what each of its publishers offers.
#[derive(Debug, Clone, PartialEq)]
pub struct Discovered {
    /// `pkg/msg/Name`.
    pub type_name: String,
    /// One entry per publisher.
    pub offered: Vec<Offered>,
}

/// The ROS topics (DDS topics `rt/…` of a ROS message type) discovery knows publishers of,
/// by absolute name. A publisher of another type than the topic's first is left out.
pub fn discovered(dp: &rustdds::DomainParticipant) -> BTreeMap<String, Discovered> {
    let mut out: BTreeMap<String, Discovered> = BTreeMap::new();
    for w in dp.discovered_writers() {
        let d = &w.publication_topic_data;
        let (Some(rest), Some(ty)) = (d.topic_name.strip_prefix("rt/"), ros_type(&d.type_name))
        else {
            continue;
        };
        let e = out.entry(format!("/{rest}")).or_insert(Discovered {
            type_name: ty.clone(),
            offered: vec![],
        });
        if e.type_name == ty {
            e.offered.push(Offered::from_discovery(&w));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dds_type_names_map_to_ros_ones() {
        assert_eq!(
            ros_type("geometry_msgs::msg::dds_::PoseStamped_").as_deref(),
            Some("geometry_msgs/msg/PoseStamped")
        );
        assert_eq!(ros_type("std_srvs::srv::dds_::Trigger_Request_"), None);
        assert_eq!(ros_type("ParticipantEntitiesInfo"), None);
        assert_eq!(ros_type("a::msg::dds_::B"), None);
    }
}
