//! Servo filters per axis, as digital piezo controllers offer them (e.g. PI's E-727): up to
//! two notch filters on the controller output (frequency, rejection, width), against lightly
//! damped flexure modes, and a second-order low-pass on the sensor reading, against probe
//! noise. Each is a pre-warped bilinear biquad (see `biquad`), so the notch's rejection lands
//! exactly on its frequency at the servo rate.
//!
//! Parameters are per-axis vectors: empty = off on every axis, one value = the same on every
//! axis, n values = one per axis; a frequency of 0 switches that filter off on that axis.

use serde::{Deserialize, Serialize};

use super::biquad::{Biquad, Prototype};
use super::filter_error::FilterError;

/// Highest filter frequency as a fraction of the servo rate (E-727: notch ≤ 0.45 × rate).
pub const MAX_FRACTION_OF_RATE: f64 = 0.45;

/// One notch filter, per axis.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NotchParams {
    /// Notch frequency per axis [Hz] (0 = off).
    pub frequency_hz: Vec<f64>,
    /// Gain at the notch frequency per axis [-], in (0, 1] (0.05 = −26 dB).
    pub rejection: Vec<f64>,
    /// Bandwidth of the notch's poles, 2ζf₀, per axis [Hz].
    pub width_hz: Vec<f64>,
}

/// Second-order sensor low-pass, per axis.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorLowpassParams {
    /// Cut-off (natural frequency) per axis [Hz] (0 = off).
    pub cutoff_hz: Vec<f64>,
    /// Damping ratio per axis [-] (empty: 1/√2, Butterworth).
    pub damping: Vec<f64>,
}

/// All servo filters of a controller.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ServoFilterParams {
    /// First notch on the output.
    pub notch1: NotchParams,
    /// Second notch on the output.
    pub notch2: NotchParams,
    /// Low-pass on the measurement.
    pub sensor_lowpass: SensorLowpassParams,
}

/// Value of per-axis vector `v` on `axis`, `default` if empty; an error naming `field` if its
/// length is neither 0, 1 nor `axes`.
fn per_axis(
    v: &[f64],
    axis: usize,
    axes: usize,
    field: &str,
    default: f64,
) -> Result<f64, FilterError> {
    match v.len() {
        0 => Ok(default),
        1 => Ok(v[0]),
        n if n == axes => Ok(v[axis]),
        n => Err(FilterError::AxisCount {
            field: field.into(),
            given: n,
            axes,
        }),
    }
}

fn check_frequency(f: f64, rate_hz: f64, field: &str) -> Result<(), FilterError> {
    let max = MAX_FRACTION_OF_RATE * rate_hz;
    if !(f.is_finite() && (0.0..=max).contains(&f)) {
        return Err(FilterError::Range {
            field: field.into(),
            value: f,
            rule: format!(
                "Hz must be 0 (off) or in (0, {max} Hz] (0.45 × the servo rate {rate_hz} Hz)"
            ),
        });
    }
    Ok(())
}

fn notch(
    p: &NotchParams,
    name: &str,
    axis: usize,
    axes: usize,
    rate_hz: f64,
) -> Result<Option<Biquad>, FilterError> {
    let f = per_axis(
        &p.frequency_hz,
        axis,
        axes,
        &format!("{name}.frequency_hz"),
        0.0,
    )?;
    check_frequency(f, rate_hz, &format!("{name}.frequency_hz"))?;
    let r = per_axis(&p.rejection, axis, axes, &format!("{name}.rejection"), 0.05)?;
    let w = per_axis(
        &p.width_hz,
        axis,
        axes,
        &format!("{name}.width_hz"),
        0.2 * f,
    )?;
    if f == 0.0 {
        return Ok(None);
    }
    if !(r > 0.0 && r <= 1.0) {
        return Err(FilterError::Range {
            field: format!("{name}.rejection"),
            value: r,
            rule: "must be in (0, 1]".into(),
        });
    }
    if !(w > 0.0 && w <= 2.0 * f) {
        return Err(FilterError::Range {
            field: format!("{name}.width_hz"),
            value: w,
            rule: format!("Hz must be in (0, {} Hz] (2 × its frequency)", 2.0 * f),
        });
    }
    let omega = 2.0 * std::f64::consts::PI * f;
    Biquad::from_prototype(
        &Prototype::notch(omega, w / (2.0 * f), r),
        omega,
        1.0 / rate_hz,
    )
    .map(Some)
}

fn lowpass(
    p: &SensorLowpassParams,
    axis: usize,
    axes: usize,
    rate_hz: f64,
) -> Result<Option<Biquad>, FilterError> {
    let f = per_axis(&p.cutoff_hz, axis, axes, "sensor_lowpass.cutoff_hz", 0.0)?;
    check_frequency(f, rate_hz, "sensor_lowpass.cutoff_hz")?;
    let zeta = per_axis(
        &p.damping,
        axis,
        axes,
        "sensor_lowpass.damping",
        std::f64::consts::FRAC_1_SQRT_2,
    )?;
    if f == 0.0 {
        return Ok(None);
    }
    if !(zeta > 0.0 && zeta <= 10.0) {
        return Err(FilterError::Range {
            field: "sensor_lowpass.damping".into(),
            value: zeta,
            rule: "must be in (0, 10]".into(),
        });
    }
    let omega = 2.0 * std::f64::consts::PI * f;
    Biquad::from_prototype(&Prototype::lowpass(omega, zeta), omega, 1.0 / rate_hz).map(Some)
}

/// The built filters of one axis.
#[derive(Debug, Clone, PartialEq)]
struct AxisFilters {
    notches: Vec<Biquad>,
    sensor: Option<Biquad>,
    output_primed: bool,
    sensor_primed: bool,
}

/// Servo filters over `axes` channels at one servo rate.
#[derive(Debug, Clone, PartialEq)]
pub struct ServoFilters {
    axes: Vec<AxisFilters>,
}

impl ServoFilters {
    /// Build from parameters for `axes` axes at `rate_hz` [Hz]; the error names the field.
    pub fn new(p: &ServoFilterParams, axes: usize, rate_hz: f64) -> Result<Self, FilterError> {
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            return Err(FilterError::Range {
                field: "rate".into(),
                value: rate_hz,
                rule: "Hz must be finite and > 0".into(),
            });
        }
        let axes = (0..axes)
            .map(|i| {
                let notches = [
                    notch(&p.notch1, "notch1", i, axes, rate_hz)?,
                    notch(&p.notch2, "notch2", i, axes, rate_hz)?,
                ];
                Ok(AxisFilters {
                    notches: notches.into_iter().flatten().collect(),
                    sensor: lowpass(&p.sensor_lowpass, i, axes, rate_hz)?,
                    output_primed: false,
                    sensor_primed: false,
                })
            })
            .collect::<Result<Vec<_>, FilterError>>()?;
        Ok(ServoFilters { axes })
    }

    /// Number of axes.
    pub fn axes(&self) -> usize {
        self.axes.len()
    }

    /// Whether any filter is on.
    pub fn is_active(&self) -> bool {
        self.axes
            .iter()
            .any(|a| !a.notches.is_empty() || a.sensor.is_some())
    }

    /// Filter one controller-output sample `u` on `axis` through its notches. The first
    /// sample presets them (gain 1 at DC), so filters rebuilt live start without a bump.
    pub fn output(&mut self, axis: usize, u: f64) -> f64 {
        let a = &mut self.axes[axis];
        if !a.output_primed {
            a.notches.iter_mut().for_each(|n| n.preset(u));
            a.output_primed = true;
        }
        a.notches.iter_mut().fold(u, |x, n| n.update(x))
    }

    /// Filter one sensor sample `y` on `axis`. The first sample presets the low-pass, so
    /// a stage away from zero does not see a start transient.
    pub fn sensor(&mut self, axis: usize, y: f64) -> f64 {
        let a = &mut self.axes[axis];
        match &mut a.sensor {
            Some(lp) => {
                if !a.sensor_primed {
                    lp.preset(y);
                    a.sensor_primed = true;
                }
                lp.update(y)
            }
            None => y,
        }
    }

    /// Coefficients (b, a) of every section on `axis`, output notches then the sensor
    /// low-pass, as `Biquad::coefficients` gives them: for a loop model, where a block's
    /// place in the loop does not change the closed loop's poles.
    pub fn sections(&self, axis: usize) -> Vec<([f64; 3], [f64; 2])> {
        let a = &self.axes[axis];
        a.notches
            .iter()
            .chain(a.sensor.as_ref())
            .map(|b| b.coefficients())
            .collect()
    }

    /// Discrete response of `axis`'s output chain (the notches) at `f_hz` [Hz] and of its
    /// sensor low-pass, at period `dt` [s].
    pub fn response(
        &self,
        axis: usize,
        f_hz: f64,
        dt: f64,
    ) -> (nalgebra::Complex<f64>, nalgebra::Complex<f64>) {
        let w = 2.0 * std::f64::consts::PI * f_hz;
        let a = &self.axes[axis];
        let one = nalgebra::Complex::new(1.0, 0.0);
        let out = a.notches.iter().fold(one, |h, n| h * n.response(w, dt));
        (out, a.sensor.as_ref().map_or(one, |s| s.response(w, dt)))
    }
}
