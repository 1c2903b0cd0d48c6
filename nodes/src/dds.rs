//! DDS plumbing of the node shells: QoS profiles, the domain from `ROS_DOMAIN_ID`, and a
//! loopback-only participant per node. `FLEXSTAGE_DDS_ADDRESS=<IPv4 address>` puts the
//! participant on that one interface instead (a node set split across hosts or network
//! namespaces, tests/link_faults.rs); `FLEXSTAGE_DDS_ALL_NETWORKS=1` opens every interface.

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

/// The one interface address DDS uses: `FLEXSTAGE_DDS_ADDRESS` if set, else loopback.
pub fn address() -> Result<IpAddr, NodeError> {
    address_from(std::env::var("FLEXSTAGE_DDS_ADDRESS").ok().as_deref())
}

/// [`address`] from the variable's value (None: unset).
fn address_from(var: Option<&str>) -> Result<IpAddr, NodeError> {
    match var.map(str::trim) {
        None | Some("") => Ok(IpAddr::V4(Ipv4Addr::LOCALHOST)),
        Some(s) => s.parse::<Ipv4Addr>().map(IpAddr::V4).map_err(|e| {
            NodeError::Ros(format!(
                "FLEXSTAGE_DDS_ADDRESS={s:?} is not an IPv4 address: {e}"
            ))
        }),
    }
}

/// A DDS context for one node: on [`address`] only (loopback by default) unless
/// FLEXSTAGE_DDS_ALL_NETWORKS=1.
pub fn context() -> Result<Context, NodeError> {
    let mut b = rustdds::DomainParticipantBuilder::new(domain_id()?);
    if std::env::var("FLEXSTAGE_DDS_ALL_NETWORKS").as_deref() != Ok("1") {
        b = b.with_only_networks([address()?]);
    }
    let dp = b
        .build()
        .map_err(|e| NodeError::Ros(format!("DDS participant: {e:?}")))?;
    Context::from_domain_participant(dp).map_err(|e| NodeError::Ros(format!("ROS context: {e:?}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dds_stays_on_loopback_unless_an_address_is_named() {
        let lo = IpAddr::V4(Ipv4Addr::LOCALHOST);
        assert_eq!(address_from(None).unwrap(), lo);
        assert_eq!(address_from(Some("  ")).unwrap(), lo);
        assert_eq!(
            address_from(Some("10.216.0.1")).unwrap(),
            IpAddr::V4(Ipv4Addr::new(10, 216, 0, 1))
        );
        let e = address_from(Some("eth0")).unwrap_err().to_string();
        assert!(
            e.contains("FLEXSTAGE_DDS_ADDRESS") && e.contains("eth0"),
            "{e}"
        );
    }
}
