//! One piece of a programmed path: a line, a circular arc or an ellipse arc, as a curve
//! c(u) of the normalised parameter u ∈ [0, 1] with its derivative.

use super::TrajectoryError;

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
    pub(super) fn derivative(&self, u: f64) -> [f64; 3] {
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

    /// |dc/du| at `u` [m per unit parameter].
    pub(super) fn speed(&self, u: f64) -> f64 {
        let d = self.derivative(u);
        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
    }

    /// Every field finite and the shape not degenerate; errors name segment `index`.
    pub(super) fn validate(&self, index: usize) -> Result<(), TrajectoryError> {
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
pub(super) const SEGMENT_NAMES: [&str; 9] = [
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

/// Euclidean distance of two points [m].
pub(super) fn distance3(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}
