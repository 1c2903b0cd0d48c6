//! DDS plumbing of the node shells: QoS profiles, the domain from `ROS_DOMAIN_ID`, and a
//! loopback-only participant per node (`FLEXSTAGE_DDS_ALL_NETWORKS=1` lifts the restriction).

use std::net::{IpAddr, Ipv4Addr};

use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{Context, QosProfile};

use crate::NodeError;

/// Sensor streams: best effort, keep last 5 (the sensor-data profile).
pub fn sensor_qos() -> QosProfile {
    QosProfile::subscription_default().history(History::KeepLast { depth: 5 })
}

/// Commands, set-points, diagnostics: reliable, keep last 10.
pub fn reliable_qos() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::DEFAULT)
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 10 })
}

/// Set-points: reliable, keep last 10 000, so that a burst (10 000 set-points in a second, a
/// flood of bad ones) is taken and checked one by one, none overwritten before it is counted.
pub fn setpoint_qos() -> QosProfile {
    reliable_qos().history(History::KeepLast { depth: 10_000 })
}

/// DDS domain from `ROS_DOMAIN_ID` (0 if unset).
pub fn domain_id() -> Result<u16, NodeError> {
    match std::env::var("ROS_DOMAIN_ID") {
        Err(_) => Ok(0),
        Ok(s) if s.trim().is_empty() => Ok(0),
        Ok(s) => s
            .trim()
            .parse::<u16>()
            .ok()
            .filter(|d| *d <= 232)
            .ok_or_else(|| {
                NodeError::Ros(format!("ROS_DOMAIN_ID={s:?} is not a domain id 0..=232"))
            }),
    }
}

/// A DDS context for one node: loopback only unless FLEXSTAGE_DDS_ALL_NETWORKS=1.
pub fn context() -> Result<Context, NodeError> {
    let mut b = rustdds::DomainParticipantBuilder::new(domain_id()?);
    if std::env::var("FLEXSTAGE_DDS_ALL_NETWORKS").as_deref() != Ok("1") {
        b = b.with_only_networks([IpAddr::V4(Ipv4Addr::LOCALHOST)]);
    }
    let dp = b
        .build()
        .map_err(|e| NodeError::Ros(format!("DDS participant: {e:?}")))?;
    Context::from_domain_participant(dp).map_err(|e| NodeError::Ros(format!("ROS context: {e:?}")))
}
