//! Programmed paths of a CNC contouring move (paper 002, Sec. 7): line segments, circular
//! arcs and ellipse arcs in 3-D (arcs in planes of constant z), traversed at a constant
//! feed f along the path, plus the paper's programmed elliptical distortion of a circle
//! R = R0·[1 + δ·sin(2Ωt + φ0)] (docs/papers.md §3(b), §3(h) item 5).
//!
//! A path is a chain of segments, each a curve c(u), u ∈ [0, 1]. Time maps to path length
//! s = f·t (clamped to the path); s maps to u through a table of the segment's arc length
//! (exact for lines and circular arcs, 2048 chords for an ellipse arc, whose arc length has no
//! closed form), so the position is always evaluated on the true curve and only the timing
//! carries the table's tiny error. Before 0 the start is held, after the end the end.
//!
//! On the distortion formula: the paper's Ω = πf/(30·R0) (f in mm/min, R0 in mm) is 2π times
//! the feed's angular velocity v/R0, so R(t) = R0[1 + δ sin(2Ωt + φ0)] taken literally puts
//! 4π ≈ 12.6 lobes on one revolution, not an ellipse. The two-lobed ("elliptical") shape the
//! paper shows in Fig. 17 is R(θ) = R0[1 + δ sin(2θ + φ0)] with θ the polar angle of the
//! programmed point; [`EllipticalDistortion`] uses that, and
//! [`EllipticalDistortion::paper_omega_rad_s`] gives the paper's Ω for the record.

use std::f64::consts::PI;

use super::{Trajectory, TrajectoryError};

mod arc_table;
mod distortion;
mod segment;

use arc_table::ArcTable;
pub use distortion::EllipticalDistortion;
pub use segment::PathSegment;
use segment::{distance3, SEGMENT_NAMES};

/// A chain of segments traversed at constant feed.
#[derive(Debug, Clone, PartialEq)]
pub struct ProgrammedPath {
    segments: Vec<PathSegment>,
    tables: Vec<ArcTable>,
    /// Path length at the start of each segment [m].
    starts: Vec<f64>,
    length_m: f64,
    feed_m_per_s: f64,
}

impl ProgrammedPath {
    /// A path from joined segments (each one's end within 1 nm of the next one's start) at
    /// feed `feed_m_per_s` [m/s] (> 0). Errors name the segment and the field.
    pub fn new(segments: Vec<PathSegment>, feed_m_per_s: f64) -> Result<Self, TrajectoryError> {
        if segments.is_empty() {
            return Err(TrajectoryError::InvalidParam {
                trajectory: "cnc path",
                field: "segments",
                value: 0.0,
                reason: "a path needs at least one segment",
            });
        }
        if !(feed_m_per_s.is_finite() && feed_m_per_s > 0.0) {
            return Err(TrajectoryError::InvalidParam {
                trajectory: "cnc path",
                field: "feed_m_per_s",
                value: feed_m_per_s,
                reason: "must be finite and > 0",
            });
        }
        for (i, s) in segments.iter().enumerate() {
            s.validate(i)?;
        }
        for (i, w) in segments.windows(2).enumerate() {
            let gap = distance3(w[0].point(1.0), w[1].point(0.0));
            if gap > 1e-9 {
                return Err(TrajectoryError::InvalidParam {
                    trajectory: SEGMENT_NAMES[(i + 1).min(SEGMENT_NAMES.len() - 1)],
                    field: "start point",
                    value: gap,
                    reason: "does not join the previous segment's end (gap in metres > 1 nm)",
                });
            }
        }
        let tables: Vec<ArcTable> = segments.iter().map(ArcTable::of).collect();
        let mut starts = Vec::with_capacity(tables.len());
        let mut acc = 0.0;
        for t in &tables {
            starts.push(acc);
            acc += t.length();
        }
        Ok(ProgrammedPath {
            segments,
            tables,
            starts,
            length_m: acc,
            feed_m_per_s,
        })
    }

    /// `revolutions` turns of a circle of `radius_m` [m] about `centre` [m] (plane z = centre.z),
    /// counter-clockwise from `start_angle_rad` [rad], at `feed_m_per_s` [m/s].
    pub fn circle(
        centre: [f64; 3],
        radius_m: f64,
        feed_m_per_s: f64,
        start_angle_rad: f64,
        revolutions: f64,
    ) -> Result<Self, TrajectoryError> {
        ProgrammedPath::new(
            vec![PathSegment::Arc {
                centre,
                radius_m,
                start_angle_rad,
                sweep_rad: 2.0 * PI * revolutions,
            }],
            feed_m_per_s,
        )
    }

    /// The segments.
    pub fn segments(&self) -> &[PathSegment] {
        &self.segments
    }

    /// Total path length [m].
    pub fn length_m(&self) -> f64 {
        self.length_m
    }

    /// Feed along the path [m/s].
    pub fn feed_m_per_s(&self) -> f64 {
        self.feed_m_per_s
    }

    /// Path length travelled at `t_s` [s], clamped to [0, length] [m] (NaN → 0).
    pub fn arc_length_at(&self, t_s: f64) -> f64 {
        if t_s.is_nan() {
            return 0.0;
        }
        (self.feed_m_per_s * t_s).clamp(0.0, self.length_m)
    }

    /// Segment index and its parameter u at path length `s` [m].
    fn locate(&self, s: f64) -> (usize, f64) {
        let i = self.starts.partition_point(|&x| x <= s).saturating_sub(1);
        (
            i,
            self.tables[i].u_at(&self.segments[i], s - self.starts[i]),
        )
    }

    /// Point at path length `s_m` [m] (clamped to the path) [m].
    pub fn point_at_length(&self, s_m: f64) -> [f64; 3] {
        let (i, u) = self.locate(s_m.clamp(0.0, self.length_m));
        self.segments[i].point(u)
    }

    /// Programmed position at `t_s` [s] [m].
    pub fn position(&self, t_s: f64) -> [f64; 3] {
        self.point_at_length(self.arc_length_at(t_s))
    }

    /// Programmed velocity at `t_s` [s]: feed along the unit tangent while moving, 0 before
    /// the start and after the end [m/s].
    pub fn velocity(&self, t_s: f64) -> [f64; 3] {
        if !(t_s >= 0.0 && self.feed_m_per_s * t_s < self.length_m) {
            return [0.0; 3];
        }
        let (i, u) = self.locate(self.arc_length_at(t_s));
        let d = self.segments[i].derivative(u);
        let n = self.segments[i].speed(u);
        d.map(|c| self.feed_m_per_s * c / n)
    }
}

impl Trajectory for ProgrammedPath {
    fn dim(&self) -> usize {
        3
    }

    fn duration_s(&self) -> f64 {
        self.length_m / self.feed_m_per_s
    }

    fn setpoint(&self, t_s: f64) -> Vec<f64> {
        self.position(t_s).to_vec()
    }
}

#[cfg(test)]
mod tests;
