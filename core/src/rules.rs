//! The range rules a parameter must obey, declared once: finite, positive, non-negative, in an
//! interval — each message carries the value's SI unit. A [`Section`] applies them to one node
//! section of a params file, so a stage's `validate` is a list of `(key, value, rule, unit)`
//! rather than a copy of the same `if !(v.is_finite() && v > 0.0)` per key.

use std::fmt;

use thiserror::Error;

/// A rule a real value must obey. Every rule also demands a finite value (NaN and ±∞ fail).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rule {
    /// Finite.
    Finite,
    /// Finite and > 0.
    Positive,
    /// Finite and ≥ 0.
    NonNegative,
    /// In the interval from `lo` to `hi`, each end open or closed.
    Within {
        /// Lower end.
        lo: f64,
        /// `lo` itself is allowed.
        lo_closed: bool,
        /// Upper end.
        hi: f64,
        /// `hi` itself is allowed.
        hi_closed: bool,
    },
}

impl Rule {
    /// `[lo, hi]`.
    pub const fn closed(lo: f64, hi: f64) -> Rule {
        Rule::Within {
            lo,
            lo_closed: true,
            hi,
            hi_closed: true,
        }
    }

    /// `(lo, hi)`.
    pub const fn open(lo: f64, hi: f64) -> Rule {
        Rule::Within {
            lo,
            lo_closed: false,
            hi,
            hi_closed: false,
        }
    }

    /// `(lo, hi]`.
    pub const fn above_up_to(lo: f64, hi: f64) -> Rule {
        Rule::Within {
            lo,
            lo_closed: false,
            hi,
            hi_closed: true,
        }
    }

    /// `[lo, hi)`.
    pub const fn from_below(lo: f64, hi: f64) -> Rule {
        Rule::Within {
            lo,
            lo_closed: true,
            hi,
            hi_closed: false,
        }
    }

    /// Whether `v` obeys the rule.
    pub fn holds(self, v: f64) -> bool {
        v.is_finite()
            && match self {
                Rule::Finite => true,
                Rule::Positive => v > 0.0,
                Rule::NonNegative => v >= 0.0,
                Rule::Within {
                    lo,
                    lo_closed,
                    hi,
                    hi_closed,
                } => {
                    (if lo_closed { v >= lo } else { v > lo })
                        && (if hi_closed { v <= hi } else { v < hi })
                }
            }
    }

    /// The rule as a sentence ending in the unit, e.g. `must be finite and > 0 Hz`
    /// (`unit` empty for a ratio or a count).
    pub fn describe(self, unit: &str) -> String {
        let unit = if unit.is_empty() {
            String::new()
        } else {
            format!(" {unit}")
        };
        match self {
            Rule::Finite => "must be finite".into(),
            Rule::Positive => format!("must be finite and > 0{unit}"),
            Rule::NonNegative => format!("must be finite and ≥ 0{unit}"),
            Rule::Within {
                lo,
                lo_closed,
                hi,
                hi_closed,
            } => format!(
                "must be in {}{lo}, {hi}{}{unit}",
                if lo_closed { '[' } else { '(' },
                if hi_closed { ']' } else { ')' }
            ),
        }
    }
}

/// A parameter out of its range, named by file, node section and key.
#[derive(Debug, Clone, Error, PartialEq)]
#[error("{source_name}: node \"{node}\": parameter {key} = {value} {reason}")]
pub struct BadParam {
    /// File.
    pub source_name: String,
    /// Node section.
    pub node: String,
    /// Parameter key.
    pub key: String,
    /// Its value as written.
    pub value: String,
    /// The rule it breaks.
    pub reason: String,
}

/// One node section of a params file, for checking its keys.
#[derive(Debug, Clone, Copy)]
pub struct Section<'a> {
    source_name: &'a str,
    node: &'a str,
}

impl<'a> Section<'a> {
    /// The section `node` of the file `source_name`.
    pub fn new(source_name: &'a str, node: &'a str) -> Self {
        Section { source_name, node }
    }

    /// The error for `key` = `value` breaking `reason`.
    pub fn bad(&self, key: &str, value: impl fmt::Display, reason: impl Into<String>) -> BadParam {
        BadParam {
            source_name: self.source_name.into(),
            node: self.node.into(),
            key: key.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }

    /// `key` = `value` [`unit`] must obey `rule`.
    pub fn check(&self, key: &str, value: f64, rule: Rule, unit: &str) -> Result<(), BadParam> {
        self.require(rule.holds(value), key, value, &rule.describe(unit))
    }

    /// Every `(key, value)` [`unit`] must obey `rule`; the first that does not is the error.
    pub fn check_all(&self, rule: Rule, unit: &str, keys: &[(&str, f64)]) -> Result<(), BadParam> {
        keys.iter()
            .try_for_each(|&(key, value)| self.check(key, value, rule, unit))
    }

    /// `key` = `value` is refused with `reason` unless `ok`.
    pub fn require(
        &self,
        ok: bool,
        key: &str,
        value: impl fmt::Display,
        reason: &str,
    ) -> Result<(), BadParam> {
        if ok {
            Ok(())
        } else {
            Err(self.bad(key, value, reason))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rules_refuse_the_edges_they_exclude_and_nan() {
        assert!(Rule::Positive.holds(1e-300) && !Rule::Positive.holds(0.0));
        assert!(Rule::NonNegative.holds(0.0) && !Rule::NonNegative.holds(-1e-300));
        assert!(!Rule::Finite.holds(f64::INFINITY) && !Rule::Positive.holds(f64::NAN));
        let r = Rule::above_up_to(0.0, 20_000.0);
        assert!(r.holds(20_000.0) && !r.holds(0.0) && !r.holds(20_000.1));
        let r = Rule::from_below(0.0, 0.5);
        assert!(r.holds(0.0) && !r.holds(0.5));
        assert!(!Rule::open(0.0, 1.0).holds(1.0) && Rule::closed(2.0, 32.0).holds(32.0));
    }

    #[test]
    fn the_message_names_file_node_key_value_and_unit() {
        let e = Section::new("p.yaml", "controller")
            .check("rate_hz", -5.0, Rule::above_up_to(0.0, 2e4), "Hz")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "p.yaml: node \"controller\": parameter rate_hz = -5 must be in (0, 20000] Hz"
        );
        let e = Section::new("p.yaml", "vcm_driver")
            .check_all(Rule::Positive, "A", &[("a", 1.0), ("current_limit", 0.0)])
            .unwrap_err();
        assert_eq!(
            (e.key.as_str(), e.reason.as_str()),
            ("current_limit", "must be finite and > 0 A")
        );
    }
}
