//! The data recorder's trigger: none (rolling), an external event (e.g. the wave
//! generator's start), a step of one signal between consecutive samples, or a threshold
//! crossing of one signal.

use super::RecorderError;

/// A trigger condition; signals are referred to by their index in the recorder's list.
#[derive(Debug, Clone, PartialEq)]
pub enum Trigger {
    /// No trigger: the recorder rolls, keeping the last N samples.
    None,
    /// An external event; `fire` arms it for the next sample.
    External {
        /// Fired and not yet consumed.
        pending: bool,
    },
    /// |x_k − x_{k−1}| ≥ `min_step` on signal `signal` [its unit].
    Step {
        /// Signal index.
        signal: usize,
        /// Smallest change that counts as a step [unit].
        min_step: f64,
    },
    /// Signal `signal` crosses `level` [its unit] upwards (`rising`) or downwards.
    Threshold {
        /// Signal index.
        signal: usize,
        /// Level [unit].
        level: f64,
        /// Upward crossing (else downward).
        rising: bool,
    },
}

impl Trigger {
    /// An external trigger, not yet fired.
    pub fn external() -> Self {
        Trigger::External { pending: false }
    }

    /// Whether this is the rolling (no-trigger) mode.
    pub fn is_none(&self) -> bool {
        matches!(self, Trigger::None)
    }

    /// Check the signal index and levels against `signals` signals.
    pub fn check(&self, signals: usize) -> Result<(), RecorderError> {
        let of = |signal: usize| format!("signal {signal} of {signals}");
        match *self {
            Trigger::Step { signal, .. } | Trigger::Threshold { signal, .. }
                if signal >= signals =>
            {
                Err(RecorderError::config(
                    "recorder.trigger_signal",
                    of(signal),
                    "must be a recorded signal",
                ))
            }
            Trigger::Step { min_step, .. } if !(min_step.is_finite() && min_step > 0.0) => {
                Err(RecorderError::config(
                    "recorder.trigger_level",
                    min_step.to_string(),
                    "must be finite and > 0 (the step trigger's least step)",
                ))
            }
            Trigger::Threshold { level, .. } if !level.is_finite() => Err(RecorderError::config(
                "recorder.trigger_level",
                level.to_string(),
                "must be finite (the threshold trigger's level)",
            )),
            _ => Ok(()),
        }
    }

    /// Record an external event.
    pub fn fire(&mut self) {
        if let Trigger::External { pending } = self {
            *pending = true;
        }
    }

    /// Forget a pending event.
    pub fn reset(&mut self) {
        if let Trigger::External { pending } = self {
            *pending = false;
        }
    }

    /// Whether the sample `now` (after `prev`, if any) is the trigger sample; consumes an
    /// external event.
    pub fn hit(&mut self, prev: Option<&[f64]>, now: &[f64]) -> bool {
        match self {
            Trigger::None => false,
            Trigger::External { pending } => std::mem::replace(pending, false),
            Trigger::Step { signal, min_step } => {
                prev.is_some_and(|p| (now[*signal] - p[*signal]).abs() >= *min_step)
            }
            Trigger::Threshold {
                signal,
                level,
                rising,
            } => prev.is_some_and(|p| {
                let (a, b) = (p[*signal], now[*signal]);
                if *rising {
                    a < *level && b >= *level
                } else {
                    a > *level && b <= *level
                }
            }),
        }
    }
}
