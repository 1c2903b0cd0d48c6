//! Message helpers of the node shells: drain a subscription, stamp a header.

use flexstage_msgs::{Header, Time};
use ros2_client::Subscription;
use serde::de::DeserializeOwned;

/// Take every message waiting on `sub`, keeping the last.
pub fn take_last<M: DeserializeOwned + 'static>(sub: &Subscription<M>) -> Option<M> {
    let mut last = None;
    while let Ok(Some((m, _))) = sub.take() {
        last = Some(m);
    }
    last
}

/// A header stamped `t` [s].
pub fn header(t: f64, frame: &str) -> Header {
    Header {
        stamp: Time::from_secs(t),
        frame_id: frame.into(),
    }
}

/// The system clock [s since the Unix epoch] (ROS time outside simulated time); a clock set
/// before 1970 reads 0.
pub fn system_time_s() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs_f64())
        .unwrap_or(0.0)
}
