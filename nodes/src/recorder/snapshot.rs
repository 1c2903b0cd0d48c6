//! Snapshot mode, as rosbag2's `--snapshot-mode`: messages go to a ring buffer bounded by
//! size (`max_cache_size` bytes of CDR) and by the span of its reception times
//! (`snapshot_duration_s`), and the `~/snapshot` service (std_srvs/srv/Trigger) writes what the
//! buffer holds to the bag and empties it.

use std::collections::VecDeque;

use crate::shell::Shell;
use crate::NodeError;

pub use crate::trigger_service::TriggerResponse;

/// The `~/snapshot` server.
pub type SnapshotServer = crate::trigger_service::TriggerServer;

/// Create the recorder's `~/snapshot` service (std_srvs/srv/Trigger).
pub fn server(sh: &mut Shell) -> Result<SnapshotServer, NodeError> {
    crate::trigger_service::server(sh, "snapshot")
}

/// One buffered message.
pub struct Buffered<T> {
    /// Its bag channel.
    pub topic: T,
    /// Reception time [ns since the epoch].
    pub time_ns: u64,
    /// Encapsulation header + CDR body.
    pub data: Vec<u8>,
}

/// The ring buffer: oldest messages go first when it is over size or over duration.
pub struct Ring<T = usize> {
    max_bytes: u64,
    max_span_ns: Option<u64>,
    q: VecDeque<Buffered<T>>,
    bytes: u64,
    /// Messages pushed out of the buffer (by design in snapshot mode, not a loss).
    pub evicted: u64,
}

impl<T> Ring<T> {
    /// At most `max_bytes` [bytes] of data, spanning at most `max_span_ns` [ns] (None = no
    /// limit).
    pub fn new(max_bytes: u64, max_span_ns: Option<u64>) -> Self {
        Ring {
            max_bytes,
            max_span_ns,
            q: VecDeque::new(),
            bytes: 0,
            evicted: 0,
        }
    }

    /// Add `m` (reception times non-decreasing), dropping the oldest past a bound. A message
    /// larger than the whole buffer is kept alone (the
    /// newest message is never dropped on arrival).
    pub fn push(&mut self, m: Buffered<T>) {
        let newest = m.time_ns;
        self.bytes += m.data.len() as u64;
        self.q.push_back(m);
        while self.q.len() > 1 {
            let old = &self.q[0];
            let too_old = self
                .max_span_ns
                .is_some_and(|s| newest.saturating_sub(old.time_ns) > s);
            if self.bytes <= self.max_bytes && !too_old {
                break;
            }
            let gone = self.q.pop_front().expect("len > 1");
            self.bytes -= gone.data.len() as u64;
            self.evicted += 1;
        }
    }

    /// Everything buffered, oldest first; the buffer is left empty.
    pub fn take(&mut self) -> Vec<Buffered<T>> {
        self.bytes = 0;
        self.q.drain(..).collect()
    }

    /// Bytes of data held [bytes].
    pub fn bytes(&self) -> u64 {
        self.bytes
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ring_of(max_bytes: u64, span: Option<u64>, n: u64) -> Vec<u64> {
        let mut r = Ring::new(max_bytes, span);
        for i in 0..n {
            r.push(Buffered {
                topic: 0u8,
                time_ns: i * 10_000_000,
                data: vec![0; 100],
            });
            assert!(r.bytes() <= max_bytes.max(100));
        }
        r.take().iter().map(|b| b.time_ns / 10_000_000).collect()
    }

    #[test]
    fn keeps_the_newest_within_size_and_span() {
        // 1000 bytes = the last 10 messages of 100 bytes.
        assert_eq!(ring_of(1000, None, 50), (40..50).collect::<Vec<_>>());
        // 0.1 s span at 100 Hz = the last 11 (both ends included).
        assert_eq!(
            ring_of(1 << 20, Some(100_000_000), 50),
            (39..50).collect::<Vec<_>>()
        );
        assert_eq!(ring_of(1 << 20, None, 5), vec![0, 1, 2, 3, 4]);
    }
}
