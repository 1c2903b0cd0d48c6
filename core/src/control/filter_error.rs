//! Why a filter cannot be built, with the offending field and value, for the biquads, the
//! output low-pass and the servo filters.

use thiserror::Error;

/// A filter design that cannot be built.
#[derive(Debug, Clone, Error, PartialEq)]
pub enum FilterError {
    /// A design frequency at or above Nyquist (or not positive) for the sample period.
    #[error("{filter}: frequency {frequency_hz} Hz must be in (0, {nyquist_hz} Hz) at period {period_s} s")]
    Frequency {
        /// Which filter.
        filter: &'static str,
        /// The frequency asked for [Hz].
        frequency_hz: f64,
        /// Half the sample rate [Hz].
        nyquist_hz: f64,
        /// Sample period [s].
        period_s: f64,
    },
    /// The continuous prototype maps to a zero or non-finite denominator.
    #[error("biquad: degenerate prototype (zero or non-finite denominator)")]
    Degenerate,
    /// A per-axis parameter with a length that is neither 0, 1 nor the axis count.
    #[error("servo filter `{field}` has {given} values; give 0, 1 or {axes} (one per axis)")]
    AxisCount {
        /// Parameter, e.g. `notch1.width_hz`.
        field: String,
        /// Values given.
        given: usize,
        /// Axes of the controller.
        axes: usize,
    },
    /// A parameter outside its range.
    #[error("servo filter `{field}` = {value} {rule}")]
    Range {
        /// Parameter, e.g. `notch1.rejection`.
        field: String,
        /// Its value [the field's unit].
        value: f64,
        /// The range it must lie in, with the unit.
        rule: String,
    },
}
