//! The arc length s(u) of a path segment as a table: exact for lines and circular arcs,
//! Simpson on 2048 chords for an ellipse arc (no closed form), inverted for the timing.

use super::segment::{distance3, PathSegment};

/// Chords per ellipse arc in the arc-length table.
const ELLIPSE_TABLE_POINTS: usize = 2048;

/// Arc length of a segment as a table s(u) (monotone).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct ArcTable {
    /// Parameter values 0 ..= 1.
    u: Vec<f64>,
    /// Arc length from the segment start at each u [m].
    s: Vec<f64>,
}

impl ArcTable {
    pub(super) fn of(seg: &PathSegment) -> Self {
        let exact = |l: f64| ArcTable {
            u: vec![0.0, 1.0],
            s: vec![0.0, l],
        };
        match *seg {
            PathSegment::Line { from, to } => exact(distance3(from, to)),
            PathSegment::Arc {
                radius_m,
                sweep_rad,
                ..
            } => exact(radius_m * sweep_rad.abs()),
            PathSegment::Ellipse { .. } => {
                let n = ELLIPSE_TABLE_POINTS;
                let u: Vec<f64> = (0..=n).map(|k| k as f64 / n as f64).collect();
                let mut s = vec![0.0; n + 1];
                for k in 1..=n {
                    // Simpson on each chord interval: the speed |dc/du| is smooth.
                    let (a, b) = (u[k - 1], u[k]);
                    s[k] = s[k - 1]
                        + (b - a) / 6.0
                            * (seg.speed(a) + 4.0 * seg.speed(0.5 * (a + b)) + seg.speed(b));
                }
                ArcTable { u, s }
            }
        }
    }

    pub(super) fn length(&self) -> f64 {
        *self.s.last().unwrap_or(&0.0)
    }

    /// u at arc length `s`: linear between table points, then (for a tabulated curve) one
    /// Newton step on the Simpson arc length from the table point, which takes the timing
    /// error from O(Δu) to O(Δu²).
    pub(super) fn u_at(&self, seg: &PathSegment, s: f64) -> f64 {
        let k = self
            .s
            .partition_point(|&x| x < s)
            .clamp(1, self.s.len() - 1);
        let (s0, s1) = (self.s[k - 1], self.s[k]);
        let w = if s1 > s0 { (s - s0) / (s1 - s0) } else { 0.0 };
        let (u0, u1) = (self.u[k - 1], self.u[k]);
        let u = u0 + (u1 - u0) * w.clamp(0.0, 1.0);
        if self.s.len() <= 2 {
            return u;
        }
        let s_u =
            s0 + (u - u0) / 6.0 * (seg.speed(u0) + 4.0 * seg.speed(0.5 * (u0 + u)) + seg.speed(u));
        let v = seg.speed(u);
        if v > 0.0 {
            (u + (s - s_u) / v).clamp(u0, u1)
        } else {
            u
        }
    }
}
