//! Optical linear encoder on the motion head, read by the DS1104 incremental-encoder input.
//!
//! The paper gives no resolution. We take 0.5 µm per count (docs/papers.md §4(f) suggests
//! 0.1–1 µm; a 20 µm-pitch scale with ×40 interpolation is a common catalogue choice) —
//! four times finer than the paper's best claimed error (2 µm), coarse enough to matter for
//! the small-amplitude sweep at 70 Hz (0.4 µm). Counting edges of a quadrature signal gives a
//! staircase; with the reference mark at a count's centre the reading rounds to the nearest
//! count, which keeps the quantisation error symmetric (|e| ≤ q/2).

/// An ideal quantising encoder.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Encoder {
    /// One count [m].
    pub resolution: f64,
}

impl Encoder {
    /// An encoder of `resolution` [m] per count.
    pub fn new(resolution: f64) -> Self {
        Encoder { resolution }
    }

    /// Count at true position `x` [m].
    pub fn counts(&self, x: f64) -> i64 {
        (x / self.resolution).round() as i64
    }

    /// Reading at true position `x` [m] → [m].
    pub fn read(&self, x: f64) -> f64 {
        self.counts(x) as f64 * self.resolution
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reading_is_within_half_a_count_and_on_the_grid() {
        let e = Encoder::new(0.5e-6);
        for i in 0..1000 {
            let x = -3e-3 + i as f64 * 6.1e-6 + 1e-8;
            let r = e.read(x);
            assert!((r - x).abs() <= 0.25e-6 + 1e-15, "x={x} r={r}");
            assert!(((r / 0.5e-6) - (r / 0.5e-6).round()).abs() < 1e-6);
        }
    }
}
