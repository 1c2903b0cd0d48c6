//! The wave generator from flat parameters (what a ROS node can declare): one entry per
//! segment in parallel arrays, an empty array meaning the default for every segment.

use serde::{Deserialize, Serialize};

use super::{Segment, WaveError, WaveGenerator, WaveTable};

/// Parameters of a wave (the trajectory node's `wave` block).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WaveParams {
    /// Segment kinds in order: sine | ramp | tanh_step | ellipse | random.
    pub segments: Vec<String>,
    /// Duration of each segment [s of table time].
    pub duration_s: Vec<f64>,
    /// Per segment: sine amplitude, ramp rise, tanh step height, ellipse semi-axis a, random
    /// RMS [m or rad].
    pub amplitude: Vec<f64>,
    /// Per segment: sine frequency, random's highest component [Hz] (default 1 Hz, 20 Hz).
    pub frequency_hz: Vec<f64>,
    /// Per segment: tanh slope λ [1/s] (default 10/duration).
    pub lambda_per_s: Vec<f64>,
    /// Per segment: ellipse semi-axis b [m] (default = a).
    pub radius_b_m: Vec<f64>,
    /// Per segment: wave component driven (the ellipse drives it and the next) [-].
    pub component: Vec<usize>,
    /// Task axis of each wave component [-] (default: component i on task axis i).
    pub axes: Vec<usize>,
    /// Seed of the random segments.
    pub seed: u64,
    /// Scale of the whole table [-].
    pub scale: f64,
    /// Offset per wave component [m or rad] (empty = 0).
    pub offset: Vec<f64>,
    /// Servo seconds per table second (≥ 1) [-].
    pub table_rate: f64,
    /// Number of passes (0 = until stopped) [-].
    pub cycles: u64,
    /// Trigger points within a pass [s of table time].
    pub trigger_points_s: Vec<f64>,
    /// Refuse a table that is not C³ at every join (for a flatness controller).
    pub require_c3: bool,
}

impl Default for WaveParams {
    fn default() -> Self {
        WaveParams {
            segments: vec!["sine".into()],
            duration_s: vec![1.0],
            amplitude: vec![5e-6],
            frequency_hz: vec![],
            lambda_per_s: vec![],
            radius_b_m: vec![],
            component: vec![],
            axes: vec![],
            seed: 1,
            scale: 1.0,
            offset: vec![],
            table_rate: 1.0,
            cycles: 1,
            trigger_points_s: vec![],
            require_c3: false,
        }
    }
}

/// Entry `i` of per-segment array `v` named `name`, or `default` if `v` is empty.
fn entry<T: Copy>(v: &[T], i: usize, n: usize, name: &str, default: T) -> Result<T, WaveError> {
    match v.len() {
        0 => Ok(default),
        l if l == n => Ok(v[i]),
        l => Err(WaveError::Segment(format!(
            "`{name}` has {l} entries for {n} segments (give none or one per segment)"
        ))),
    }
}

impl WaveParams {
    /// Number of wave components the segments drive.
    pub fn components(&self) -> usize {
        let n = self.segments.len();
        (0..n)
            .map(|i| {
                let c = entry(&self.component, i, n, "component", 0).unwrap_or(0);
                c + if self.segments[i] == "ellipse" { 2 } else { 1 }
            })
            .max()
            .unwrap_or(1)
            .max(self.axes.len())
    }

    /// Task axis of each wave component.
    pub fn task_axes(&self) -> Vec<usize> {
        if self.axes.is_empty() {
            (0..self.components()).collect()
        } else {
            self.axes.clone()
        }
    }

    /// The table.
    pub fn table(&self) -> Result<WaveTable, WaveError> {
        let n = self.segments.len();
        let mut segs = Vec::with_capacity(n.min(super::table::MAX_SEGMENTS));
        for (i, kind) in self.segments.iter().enumerate() {
            let d = entry(&self.duration_s, i, n, "duration_s", 1.0)?;
            let a = entry(&self.amplitude, i, n, "amplitude", 0.0)?;
            let c = entry(&self.component, i, n, "component", 0)?;
            let at = |e: WaveError| WaveError::Segment(format!("segment {i} ({kind}): {e}"));
            let s = match kind.as_str() {
                "sine" => Segment::sine(
                    a,
                    entry(&self.frequency_hz, i, n, "frequency_hz", 1.0)?,
                    d,
                    c,
                ),
                "ramp" => Segment::ramp(a, d, c),
                "tanh_step" => Segment::tanh_step(
                    a,
                    entry(&self.lambda_per_s, i, n, "lambda_per_s", 10.0 / d)?,
                    d,
                    c,
                ),
                "ellipse" => {
                    Segment::ellipse(a, entry(&self.radius_b_m, i, n, "radius_b_m", a)?, d, c)
                }
                "random" => Segment::random(
                    a,
                    entry(&self.frequency_hz, i, n, "frequency_hz", 20.0)?,
                    d,
                    self.seed.wrapping_add(i as u64),
                    c,
                ),
                other => {
                    return Err(WaveError::Segment(format!(
                    "segment {i}: kind `{other}` must be sine, ramp, tanh_step, ellipse or random"
                )))
                }
            };
            segs.push(s.map_err(at)?);
        }
        let table = WaveTable::new(segs, self.components())?;
        if self.require_c3 {
            table.require_continuity(3, self.cycles != 1)?;
        }
        Ok(table)
    }

    /// The generator at servo rate `rate_hz` [Hz] for a stage with `dof` task axes.
    pub fn generator(&self, rate_hz: f64, dof: usize) -> Result<WaveGenerator, WaveError> {
        if let Some(a) = self.task_axes().iter().find(|a| **a >= dof) {
            return Err(WaveError::Generator(format!(
                "axis {a} is not one of the stage's {dof} task axes"
            )));
        }
        if self.task_axes().len() != self.components() {
            return Err(WaveError::Generator(format!(
                "`axes` names {} task axes for {} wave components",
                self.task_axes().len(),
                self.components()
            )));
        }
        WaveGenerator::new(
            self.table()?,
            self.scale,
            self.offset.clone(),
            self.table_rate,
            self.cycles,
            self.trigger_points_s.clone(),
            rate_hz,
        )
    }
}
