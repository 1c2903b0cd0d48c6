//! A wave table: segments played one after the other on n components, each segment adding
//! to where the previous one left its components (others hold). The continuity of each join
//! (including the wrap from the end back to the start, when the table repeats) is measured
//! from the segments' analytic derivatives, so a table meant for a differential-flatness
//! controller, which needs the reference C³ (paper 001 §4), can be refused before it runs.

use super::segment::Segment;
use super::WaveError;

/// Largest number of segments in one table.
pub const MAX_SEGMENTS: usize = 1024;

/// Relative size of a derivative jump, against that derivative's largest magnitude in the
/// table, below which the join counts as continuous in it (rounding, tanh tails ≈ 1e-8).
const JUMP_TOLERANCE: f64 = 1e-6;

/// How smooth a join is: `None` = the value jumps, `Some(k)` = continuous up to the k-th
/// derivative (3 = C³ or better as far as the table can tell).
pub type Continuity = Option<usize>;

/// Value and derivatives of every component at one table time.
#[derive(Debug, Clone, PartialEq)]
pub struct TablePoint {
    /// [x, ẋ, ẍ, x⃛] per component [unit, unit/s, unit/s², unit/s³] (NaN above `order`).
    pub d: Vec<[f64; 4]>,
    /// Highest derivative known analytically here.
    pub order: usize,
}

/// A table of segments over `components` components.
#[derive(Debug, Clone, PartialEq)]
pub struct WaveTable {
    segments: Vec<Segment>,
    components: usize,
    /// Start time of each segment [s].
    starts: Vec<f64>,
    /// Component values at the start of each segment, and after the last [unit].
    bases: Vec<Vec<f64>>,
}

impl WaveTable {
    /// Chain `segments` over `components` components (1..=6).
    pub fn new(segments: Vec<Segment>, components: usize) -> Result<Self, WaveError> {
        if segments.is_empty() || segments.len() > MAX_SEGMENTS {
            return Err(WaveError::Segment(format!(
                "a wave table needs 1..={MAX_SEGMENTS} segments, got {}",
                segments.len()
            )));
        }
        if !(1..=6).contains(&components) {
            return Err(WaveError::Segment(format!(
                "{components} components: must be 1..=6"
            )));
        }
        let (mut starts, mut bases) = (Vec::new(), vec![vec![0.0; components]]);
        let mut t = 0.0;
        for (i, s) in segments.iter().enumerate() {
            if s.component + s.width() > components {
                return Err(WaveError::Segment(format!(
                    "segment {i} drives component {} of a {components}-component table",
                    s.component + s.width() - 1
                )));
            }
            starts.push(t);
            t += s.duration_s;
            let mut next = bases[i].clone();
            for (j, d) in s.local(s.duration_s).d.iter().enumerate() {
                next[s.component + j] += d[0];
            }
            bases.push(next);
        }
        Ok(WaveTable {
            segments,
            components,
            starts,
            bases,
        })
    }

    /// Duration of one pass [s].
    pub fn period_s(&self) -> f64 {
        let last = self.segments.len() - 1;
        self.starts[last] + self.segments[last].duration_s
    }

    /// Number of components.
    pub fn components(&self) -> usize {
        self.components
    }

    /// Change of each component over one pass [unit] (0 for a closed table).
    pub fn drift(&self) -> &[f64] {
        &self.bases[self.segments.len()]
    }

    /// The table at time `tau` ∈ [0, period] [s] (clamped).
    pub fn at(&self, tau: f64) -> TablePoint {
        let tau = tau.clamp(0.0, self.period_s());
        let i = self.starts.partition_point(|s| *s <= tau).saturating_sub(1);
        self.in_segment(i, tau - self.starts[i])
    }

    fn in_segment(&self, i: usize, t_local: f64) -> TablePoint {
        let s = &self.segments[i];
        let local = s.local(t_local);
        let mut d: Vec<[f64; 4]> = self.bases[i].iter().map(|b| [*b, 0.0, 0.0, 0.0]).collect();
        for (j, l) in local.d.iter().enumerate() {
            let c = s.component + j;
            d[c] = [d[c][0] + l[0], l[1], l[2], l[3]];
        }
        TablePoint {
            d,
            order: local.order,
        }
    }

    /// Largest magnitude of each derivative over the table (sampled, 64 points a segment).
    fn scales(&self) -> [f64; 4] {
        let mut m = [0.0f64; 4];
        for (i, s) in self.segments.iter().enumerate() {
            for k in 0..=64 {
                for d in self.in_segment(i, s.duration_s * k as f64 / 64.0).d {
                    for o in 0..4 {
                        if d[o].is_finite() {
                            m[o] = m[o].max(d[o].abs());
                        }
                    }
                }
            }
        }
        m
    }

    /// Continuity of each join: between segment i and i+1 at index i, and, if `cyclic`, the
    /// wrap from the last segment's end to the first's start at the last index.
    pub fn joins(&self, cyclic: bool) -> Vec<Continuity> {
        let scales = self.scales();
        let n = self.segments.len();
        let pair = |i: usize, j: usize, wrap: bool| {
            let left = self.in_segment(i, self.segments[i].duration_s);
            let mut right = self.in_segment(j, 0.0);
            if wrap {
                // The next pass starts where this one ended.
                for (r, b) in right.d.iter_mut().zip(self.drift()) {
                    r[0] += b;
                }
            }
            let order = left.order.min(right.order);
            let mut cont: Continuity = None;
            for o in 0..=order {
                let jump = left
                    .d
                    .iter()
                    .zip(&right.d)
                    .map(|(l, r)| (l[o] - r[o]).abs())
                    .fold(0.0, f64::max);
                if jump > JUMP_TOLERANCE * scales[o] + f64::MIN_POSITIVE {
                    break;
                }
                cont = Some(o);
            }
            cont
        };
        let mut v: Vec<Continuity> = (0..n.saturating_sub(1))
            .map(|i| pair(i, i + 1, false))
            .collect();
        if cyclic {
            v.push(pair(n - 1, 0, true));
        }
        v
    }

    /// Refuse a table that is not C^`order` at every join; the error names the first join.
    pub fn require_continuity(&self, order: usize, cyclic: bool) -> Result<(), WaveError> {
        let n = self.segments.len();
        for (i, c) in self.joins(cyclic).into_iter().enumerate() {
            if c.map_or(true, |k| k < order) {
                let at = if i + 1 == n {
                    format!("the wrap from segment {} to 0", n - 1)
                } else {
                    format!("segment {i} → {}", i + 1)
                };
                let got = c.map_or("the value jumps".to_string(), |k| format!("only C{k}"));
                return Err(WaveError::Continuity(format!(
                    "join {at}: C{order} required, {got}"
                )));
            }
        }
        Ok(())
    }
}
