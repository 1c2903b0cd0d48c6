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

/// Chords per ellipse arc in the arc-length table.
const ELLIPSE_TABLE_POINTS: usize = 2048;

/// One piece of a programmed path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PathSegment {
    /// Straight line from `from` to `to` [m].
    Line {
        /// Start point [m].
        from: [f64; 3],
        /// End point [m].
        to: [f64; 3],
    },
    /// Circular arc in the plane z = centre.z: c + R·(cos φ, sin φ, 0), φ from `start_angle_rad`
    /// through `sweep_rad` (> 0 counter-clockwise seen from +z).
    Arc {
        /// Centre [m].
        centre: [f64; 3],
        /// Radius [m].
        radius_m: f64,
        /// Polar angle of the start point [rad].
        start_angle_rad: f64,
        /// Swept angle, signed [rad].
        sweep_rad: f64,
    },
    /// Ellipse arc in the plane z = centre.z: c + Rot(ψ)·(a·cos u, b·sin u, 0), the parameter u
    /// from `start_param_rad` through `sweep_rad`.
    Ellipse {
        /// Centre [m].
        centre: [f64; 3],
        /// Semi-axis a along the rotated x axis [m].
        semi_major_m: f64,
        /// Semi-axis b along the rotated y axis [m].
        semi_minor_m: f64,
        /// Rotation ψ of the a axis from x [rad].
        rotation_rad: f64,
        /// Start value of the parameter u [rad].
        start_param_rad: f64,
        /// Swept parameter, signed [rad].
        sweep_rad: f64,
    },
}

impl PathSegment {
    /// Point at the normalised parameter `u` ∈ [0, 1] [m].
    pub fn point(&self, u: f64) -> [f64; 3] {
        match *self {
            PathSegment::Line { from, to } => [
                from[0] + (to[0] - from[0]) * u,
                from[1] + (to[1] - from[1]) * u,
                from[2] + (to[2] - from[2]) * u,
            ],
            PathSegment::Arc {
                centre,
                radius_m,
                start_angle_rad,
                sweep_rad,
            } => {
                let (s, c) = (start_angle_rad + sweep_rad * u).sin_cos();
                [
                    centre[0] + radius_m * c,
                    centre[1] + radius_m * s,
                    centre[2],
                ]
            }
            PathSegment::Ellipse {
                centre,
                semi_major_m,
                semi_minor_m,
                rotation_rad,
                start_param_rad,
                sweep_rad,
            } => {
                let (s, c) = (start_param_rad + sweep_rad * u).sin_cos();
                let (x, y) = (semi_major_m * c, semi_minor_m * s);
                let (sr, cr) = rotation_rad.sin_cos();
                [
                    centre[0] + cr * x - sr * y,
                    centre[1] + sr * x + cr * y,
                    centre[2],
                ]
            }
        }
    }

    /// dc/du at `u` [m per unit parameter].
    fn derivative(&self, u: f64) -> [f64; 3] {
        match *self {
            PathSegment::Line { from, to } => [to[0] - from[0], to[1] - from[1], to[2] - from[2]],
            PathSegment::Arc {
                radius_m,
                start_angle_rad,
                sweep_rad,
                ..
            } => {
                let (s, c) = (start_angle_rad + sweep_rad * u).sin_cos();
                [-radius_m * sweep_rad * s, radius_m * sweep_rad * c, 0.0]
            }
            PathSegment::Ellipse {
                semi_major_m,
                semi_minor_m,
                rotation_rad,
                start_param_rad,
                sweep_rad,
                ..
            } => {
                let (s, c) = (start_param_rad + sweep_rad * u).sin_cos();
                let (dx, dy) = (-semi_major_m * sweep_rad * s, semi_minor_m * sweep_rad * c);
                let (sr, cr) = rotation_rad.sin_cos();
                [cr * dx - sr * dy, sr * dx + cr * dy, 0.0]
            }
        }
    }

    fn validate(&self, index: usize) -> Result<(), TrajectoryError> {
        let bad = |field: &'static str, value: f64, reason: &'static str| {
            Err(TrajectoryError::InvalidParam {
                trajectory: SEGMENT_NAMES[index.min(SEGMENT_NAMES.len() - 1)],
                field,
                value,
                reason,
            })
        };
        let finite3 = |p: [f64; 3]| p.iter().all(|v| v.is_finite());
        match *self {
            PathSegment::Line { from, to } => {
                if !(finite3(from) && finite3(to)) {
                    return bad("from/to", f64::NAN, "must be finite");
                }
                let l = distance3(from, to);
                if l <= 0.0 {
                    return bad("length", l, "a line segment must have a length > 0");
                }
            }
            PathSegment::Arc {
                centre,
                radius_m,
                start_angle_rad,
                sweep_rad,
            } => {
                if !(finite3(centre) && start_angle_rad.is_finite()) {
                    return bad("centre/start_angle_rad", f64::NAN, "must be finite");
                }
                if !(radius_m.is_finite() && radius_m > 0.0) {
                    return bad("radius_m", radius_m, "must be finite and > 0");
                }
                if !(sweep_rad.is_finite() && sweep_rad != 0.0) {
                    return bad("sweep_rad", sweep_rad, "must be finite and ≠ 0");
                }
            }
            PathSegment::Ellipse {
                centre,
                semi_major_m,
                semi_minor_m,
                rotation_rad,
                start_param_rad,
                sweep_rad,
            } => {
                if !(finite3(centre) && rotation_rad.is_finite() && start_param_rad.is_finite()) {
                    return bad("centre/rotation/start", f64::NAN, "must be finite");
                }
                for (f, v) in [
                    ("semi_major_m", semi_major_m),
                    ("semi_minor_m", semi_minor_m),
                ] {
                    if !(v.is_finite() && v > 0.0) {
                        return bad(f, v, "must be finite and > 0");
                    }
                }
                if !(sweep_rad.is_finite() && sweep_rad != 0.0) {
                    return bad("sweep_rad", sweep_rad, "must be finite and ≠ 0");
                }
            }
        }
        Ok(())
    }
}

/// Names of segments for messages, by index (a path rarely has more).
const SEGMENT_NAMES: [&str; 9] = [
    "cnc path segment 0",
    "cnc path segment 1",
    "cnc path segment 2",
    "cnc path segment 3",
    "cnc path segment 4",
    "cnc path segment 5",
    "cnc path segment 6",
    "cnc path segment 7",
    "cnc path segment ≥ 8",
];

fn distance3(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Arc length of a segment as a table s(u) (monotone).
#[derive(Debug, Clone, PartialEq)]
struct ArcTable {
    /// Parameter values 0 ..= 1.
    u: Vec<f64>,
    /// Arc length from the segment start at each u [m].
    s: Vec<f64>,
}

impl ArcTable {
    fn of(seg: &PathSegment) -> Self {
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
                    let sp = |v: f64| {
                        let d = seg.derivative(v);
                        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
                    };
                    let (a, b) = (u[k - 1], u[k]);
                    s[k] = s[k - 1] + (b - a) / 6.0 * (sp(a) + 4.0 * sp(0.5 * (a + b)) + sp(b));
                }
                ArcTable { u, s }
            }
        }
    }

    fn length(&self) -> f64 {
        *self.s.last().unwrap_or(&0.0)
    }

    /// u at arc length `s`: linear between table points, then (for a tabulated curve) one
    /// Newton step on the Simpson arc length from the table point, which takes the timing
    /// error from O(Δu) to O(Δu²).
    fn u_at(&self, seg: &PathSegment, s: f64) -> f64 {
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
        let speed = |v: f64| {
            let d = seg.derivative(v);
            (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
        };
        let s_u = s0 + (u - u0) / 6.0 * (speed(u0) + 4.0 * speed(0.5 * (u0 + u)) + speed(u));
        let v = speed(u);
        if v > 0.0 {
            (u + (s - s_u) / v).clamp(u0, u1)
        } else {
            u
        }
    }
}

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
        let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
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

/// The programmed two-lobed distortion R(θ) = R0·[1 + δ·sin(2θ + φ0)] of a circle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EllipticalDistortion {
    /// Initial polar radius R0 [m].
    pub r0_m: f64,
    /// Programmed relative deviation δ [-].
    pub delta: f64,
    /// Initial phase φ0 [rad].
    pub phi0_rad: f64,
}

impl EllipticalDistortion {
    /// A validated distortion: R0 > 0, |δ| < 0.5, all finite.
    pub fn new(r0_m: f64, delta: f64, phi0_rad: f64) -> Result<Self, TrajectoryError> {
        let bad = |field, value, reason| {
            Err(TrajectoryError::InvalidParam {
                trajectory: "elliptical distortion",
                field,
                value,
                reason,
            })
        };
        if !(r0_m.is_finite() && r0_m > 0.0) {
            return bad("r0_m", r0_m, "must be finite and > 0");
        }
        if !(delta.is_finite() && delta.abs() < 0.5) {
            return bad("delta", delta, "must be finite with |δ| < 0.5");
        }
        if !phi0_rad.is_finite() {
            return bad("phi0_rad", phi0_rad, "must be finite");
        }
        Ok(EllipticalDistortion {
            r0_m,
            delta,
            phi0_rad,
        })
    }

    /// Programmed polar radius R(θ) [m] at polar angle `theta_rad` [rad].
    pub fn radius_m(&self, theta_rad: f64) -> f64 {
        self.r0_m + self.radial_offset_m(theta_rad)
    }

    /// R(θ) − R0 [m].
    pub fn radial_offset_m(&self, theta_rad: f64) -> f64 {
        self.r0_m * self.delta * (2.0 * theta_rad + self.phi0_rad).sin()
    }

    /// Peak-to-valley of the programmed profile about R0, 2·R0·|δ| [m].
    pub fn out_of_roundness_m(&self) -> f64 {
        2.0 * self.r0_m * self.delta.abs()
    }

    /// The paper's Ω = π·f/(30·R0) with f in mm/min and R0 in mm, computed from SI inputs:
    /// `feed_m_per_s` [m/s] and `r0_m` [m] → [rad/s]. It equals 2π·v/R0 (see the module doc).
    pub fn paper_omega_rad_s(feed_m_per_s: f64, r0_m: f64) -> f64 {
        let f_mm_per_min = feed_m_per_s * 1e3 * 60.0;
        PI * f_mm_per_min / (30.0 * r0_m * 1e3)
    }

    /// Angular velocity of the feed about the circle centre, v/R0 [rad/s].
    pub fn feed_angular_velocity_rad_s(feed_m_per_s: f64, r0_m: f64) -> f64 {
        feed_m_per_s / r0_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_runs_at_constant_feed_and_closes() {
        let f = 100e-3 / 60.0; // 100 mm/min
        let p = ProgrammedPath::circle([0.01, -0.02, 0.003], 0.025, f, 0.3, 1.0).unwrap();
        assert!((p.length_m() - 2.0 * PI * 0.025).abs() < 1e-15);
        // 2π·25 mm at 100 mm/min = 94.25 s.
        assert!((p.duration_s() - 94.2478).abs() < 1e-3);
        let dt = 0.01;
        for k in 1..9000 {
            let t = k as f64 * dt;
            let a = p.position(t - dt);
            let b = p.position(t + dt);
            let v = distance3(a, b) / (2.0 * dt);
            assert!((v / f - 1.0).abs() < 1e-6, "t {t}: {v}");
            let x = p.position(t);
            let r = ((x[0] - 0.01).powi(2) + (x[1] + 0.02).powi(2)).sqrt();
            assert!((r - 0.025).abs() < 1e-15 && x[2] == 0.003);
            let vel = p.velocity(t);
            let num = [(b[0] - a[0]) / (2.0 * dt), (b[1] - a[1]) / (2.0 * dt)];
            assert!((vel[0] - num[0]).abs() < 1e-9 && (vel[1] - num[1]).abs() < 1e-9);
        }
        assert!(distance3(p.position(0.0), p.position(1e3)) < 1e-15);
        assert_eq!(p.velocity(1e3), [0.0; 3]);
        assert_eq!(p.position(-1.0), p.position(0.0));
    }

    #[test]
    fn line_segments_and_ellipse_arc_join_and_keep_the_feed() {
        let (a, b) = (0.03, 0.02);
        let seg = vec![
            PathSegment::Line {
                from: [-0.01, -b, 0.0],
                to: [0.0, -b, 0.0],
            },
            PathSegment::Ellipse {
                centre: [0.0, 0.0, 0.0],
                semi_major_m: a,
                semi_minor_m: b,
                rotation_rad: 0.0,
                start_param_rad: -PI / 2.0,
                sweep_rad: PI,
            },
            PathSegment::Line {
                from: [0.0, b, 0.0],
                to: [-0.01, b, 0.0],
            },
        ];
        let f = 2e-3;
        let p = ProgrammedPath::new(seg, f).unwrap();
        // Half-ellipse perimeter (Ramanujan II is exact to ~1e-10 here) + 2 × 10 mm.
        let h = ((a - b) / (a + b)).powi(2);
        let half = PI * (a + b) * (1.0 + 3.0 * h / (10.0 + (4.0 - 3.0 * h).sqrt())) / 2.0;
        assert!(
            (p.length_m() - (half + 0.02)).abs() < 1e-9,
            "{}",
            p.length_m()
        );
        let dt = 1e-3;
        let n = (p.duration_s() / dt) as usize;
        for k in 1..n - 1 {
            let t = k as f64 * dt;
            let v = distance3(p.position(t - dt), p.position(t + dt)) / (2.0 * dt);
            // Chords shorten at the ellipse's tightest curvature by ~1e-8; the table adds less.
            assert!((v / f - 1.0).abs() < 1e-6, "t {t}: {v}");
        }
        let mid = p.position((0.01 + half / 2.0) / f);
        assert!((mid[0] - a).abs() < 1e-6 && mid[1].abs() < 1e-6, "{mid:?}");
        assert!(distance3(p.position(1e9), [-0.01, b, 0.0]) < 1e-15);
    }

    #[test]
    fn broken_chain_and_bad_values_are_named() {
        let e = ProgrammedPath::new(
            vec![
                PathSegment::Line {
                    from: [0.0; 3],
                    to: [1e-3, 0.0, 0.0],
                },
                PathSegment::Line {
                    from: [1.1e-3, 0.0, 0.0],
                    to: [2e-3, 0.0, 0.0],
                },
            ],
            1e-3,
        )
        .unwrap_err();
        assert!(
            e.to_string().contains("segment 1") && e.to_string().contains("join"),
            "{e}"
        );
        let e = ProgrammedPath::circle([0.0; 3], -1.0, 1e-3, 0.0, 1.0).unwrap_err();
        assert!(e.to_string().contains("radius_m"), "{e}");
        assert!(ProgrammedPath::circle([0.0; 3], 1.0, 0.0, 0.0, 1.0).is_err());
        assert!(ProgrammedPath::new(vec![], 1.0).is_err());
        assert!(EllipticalDistortion::new(0.025, 0.7, 0.0).is_err());
    }

    #[test]
    fn distortion_is_two_lobed_and_the_papers_omega_is_two_pi_times_the_feed_rate() {
        let d = EllipticalDistortion::new(0.025, 1e-4, 0.0).unwrap();
        assert!((d.out_of_roundness_m() - 5e-6).abs() < 1e-18);
        assert!((d.radius_m(PI / 4.0) - 0.025 * (1.0 + 1e-4)).abs() < 1e-15);
        assert!((d.radius_m(3.0 * PI / 4.0) - 0.025 * (1.0 - 1e-4)).abs() < 1e-15);
        // Two maxima per revolution.
        let n = 3600;
        let r: Vec<f64> = (0..n)
            .map(|k| d.radius_m(2.0 * PI * k as f64 / n as f64))
            .collect();
        let maxima = (0..n)
            .filter(|&k| r[k] > r[(k + n - 1) % n] && r[k] >= r[(k + 1) % n])
            .count();
        assert_eq!(maxima, 2);
        let f = 100e-3 / 60.0;
        let om = EllipticalDistortion::paper_omega_rad_s(f, 0.025);
        let w = EllipticalDistortion::feed_angular_velocity_rad_s(f, 0.025);
        assert!((om / w - 2.0 * PI).abs() < 1e-12, "{om} {w}");
    }
}
