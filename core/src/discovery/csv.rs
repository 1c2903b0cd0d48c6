//! Lab CSV → [`TimeSeries`]: a `time` column [s] (a unit suffix `[s]`/`[ms]` is allowed) and
//! `cmd:<actuator>[unit]`, `meas:<sensor>[unit]`, `aux:<name>[unit]` columns. Units are checked
//! and converted to SI; an unknown unit is an error naming the column. Comma, semicolon or
//! tab separated (the header's separator holds for the file), one header line, `#` comment
//! lines ignored, a UTF-8 byte-order mark accepted. Sampling convention: the measurement in a
//! row was sampled at that row's time, before the row's command was written (a DAQ samples,
//! then writes the command it holds until the next row): it reflects the commands of the
//! earlier rows.
//!
//! Errors quote at most [`QUOTE_CHARS`] characters of the file: its content is untrusted.

use super::DiscoveryError;
use crate::timeseries::{Channel, ChannelKind, TimeSeries};

/// (factor to SI, SI unit) of a unit string.
pub fn unit_to_si(unit: &str) -> Option<(f64, &'static str)> {
    Some(match unit {
        "m" => (1.0, "m"),
        "mm" => (1e-3, "m"),
        "um" | "µm" | "μm" => (1e-6, "m"),
        "nm" => (1e-9, "m"),
        "V" => (1.0, "V"),
        "mV" => (1e-3, "V"),
        "A" => (1.0, "A"),
        "mA" => (1e-3, "A"),
        "Pa" => (1.0, "Pa"),
        "bar" => (1e5, "Pa"),
        "MPa" => (1e6, "Pa"),
        "N" => (1.0, "N"),
        "rad" => (1.0, "rad"),
        "mrad" => (1e-3, "rad"),
        "urad" | "µrad" | "μrad" => (1e-6, "rad"),
        "deg" => (std::f64::consts::PI / 180.0, "rad"),
        "s" => (1.0, "s"),
        "ms" => (1e-3, "s"),
        "K" => (1.0, "K"),
        _ => return None,
    })
}

/// At most this many characters of the file's content are quoted in an error.
pub const QUOTE_CHARS: usize = 60;

/// `s` cut to [`QUOTE_CHARS`] characters (with `…` when cut), control characters escaped.
pub fn quote(s: &str) -> String {
    let mut out: String = s
        .chars()
        .take(QUOTE_CHARS)
        .flat_map(|c| {
            if c.is_control() {
                c.escape_default().collect::<Vec<_>>()
            } else {
                vec![c]
            }
        })
        .collect();
    if s.chars().nth(QUOTE_CHARS).is_some() {
        out.push('…');
    }
    out
}

/// The separator of a header line: the first of tab, semicolon and comma it contains (a
/// header without any is one column, comma separated).
fn separator(header: &str) -> char {
    ['\t', ';', ',']
        .into_iter()
        .find(|c| header.contains(*c))
        .unwrap_or(',')
}

/// Parse CSV text; `source_name` names the file in errors.
pub fn parse(text: &str, source_name: &str) -> Result<TimeSeries, DiscoveryError> {
    let err = |message: String| DiscoveryError::Csv {
        source_name: source_name.into(),
        message,
    };
    if text.contains('\0') {
        return Err(err("not a text file (it contains NUL bytes)".into()));
    }
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (_, header) = lines.next().ok_or_else(|| err("no header line".into()))?;
    let sep = separator(header);
    let mut cols: Vec<(Option<ChannelKind>, String, f64, &'static str)> = Vec::new();
    for raw in header.split(sep) {
        let h = raw.trim();
        let q = quote(h);
        let (name, unit) = match h.find('[') {
            Some(i) if h.ends_with(']') => (&h[..i], &h[i + 1..h.len() - 1]),
            _ if h == "time" => ("time", "s"),
            _ => {
                return Err(err(format!(
                    "column \"{q}\": expected <kind>:<name>[unit] (separator '{}')",
                    sep.escape_default()
                )))
            }
        };
        let (factor, si) = unit_to_si(unit.trim())
            .ok_or_else(|| err(format!("column \"{q}\": unknown unit \"{}\"", quote(unit))))?;
        if name == "time" {
            if si != "s" {
                return Err(err(format!("column \"{q}\": time must be in s or ms")));
            }
            cols.push((None, "time".into(), factor, si));
            continue;
        }
        let (kind, n) = match name.split_once(':') {
            Some(("cmd", n)) => (ChannelKind::Command, n),
            Some(("meas", n)) => (ChannelKind::Measurement, n),
            Some(("aux", n)) => (ChannelKind::Aux, n),
            _ => {
                return Err(err(format!(
                    "column \"{q}\": prefix must be cmd:, meas: or aux:"
                )))
            }
        };
        if n.is_empty() {
            return Err(err(format!("column \"{q}\": empty name")));
        }
        cols.push((Some(kind), n.to_string(), factor, si));
    }
    let t_col = cols
        .iter()
        .position(|c| c.0.is_none())
        .ok_or_else(|| err("no time column".into()))?;
    let mut values: Vec<Vec<f64>> = vec![Vec::new(); cols.len()];
    for (ln, line) in lines {
        let fields: Vec<&str> = line.split(sep).collect();
        if fields.len() != cols.len() {
            return Err(err(format!(
                "line {}: {} fields, the header has {}",
                ln + 1,
                fields.len(),
                cols.len()
            )));
        }
        for (c, f) in fields.iter().enumerate() {
            let v: f64 = f
                .trim()
                .parse()
                .ok()
                .filter(|v: &f64| v.is_finite())
                .ok_or_else(|| {
                    err(format!(
                        "line {}, column {}: \"{}\" is not a finite number",
                        ln + 1,
                        c + 1,
                        quote(f.trim())
                    ))
                })?;
            values[c].push(v * cols[c].2);
        }
    }
    let time = values[t_col].clone();
    let channels = cols
        .into_iter()
        .zip(values)
        .filter_map(|((kind, name, _, unit), v)| {
            kind.map(|kind| Channel {
                kind,
                name,
                unit: unit.into(),
                values: v,
            })
        })
        .collect();
    let ts = TimeSeries { time, channels };
    ts.validate().map_err(|e| err(e.to_string()))?;
    Ok(ts)
}

/// Write a series as CSV in SI units (the inverse of [`parse`]).
pub fn write(ts: &TimeSeries) -> String {
    let mut out = String::from("time");
    for c in &ts.channels {
        out.push_str(&format!(",{}[{}]", c.key(), c.unit));
    }
    out.push('\n');
    for (i, t) in ts.time.iter().enumerate() {
        out.push_str(&format!("{t:.9}"));
        for c in &ts.channels {
            out.push_str(&format!(",{:e}", c.values[i]));
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_convert_and_errors_name_the_column() {
        let ts = parse(
            "time,cmd:leg[bar],meas:lvdt[um]\n0,1,2\n0.001,3,4\n",
            "t.csv",
        )
        .unwrap();
        assert_eq!(ts.channels[0].values, vec![1e5, 3e5]);
        assert_eq!(ts.channels[1].unit, "m");
        assert!((ts.channels[1].values[1] - 4e-6).abs() < 1e-18);
        let e = parse("time,meas:x[furlong]\n0,1\n", "t.csv").unwrap_err();
        assert!(e.to_string().contains("meas:x[furlong]"), "{e}");
        let e = parse("time,meas:x[m]\n0,1\n1,zz\n", "t.csv").unwrap_err();
        assert!(e.to_string().contains("line 3, column 2"), "{e}");
        let e = parse("time,meas:x[m]\n0,1\n1,NaN\n", "t.csv").unwrap_err();
        assert!(e.to_string().contains("not a finite number"), "{e}");
    }

    /// A byte-order mark and `;` or tab separators read as commas do.
    #[test]
    fn bom_and_other_separators() {
        let comma = parse("time,cmd:a[V],meas:b[um]\n0,1,2\n0.001,3,4\n", "t.csv").unwrap();
        for text in [
            "\u{feff}time,cmd:a[V],meas:b[um]\n0,1,2\n0.001,3,4\n",
            "time;cmd:a[V];meas:b[um]\n0;1;2\n0.001;3;4\n",
            "time\tcmd:a[V]\tmeas:b[um]\n0\t1\t2\n0.001\t3\t4\n",
        ] {
            assert_eq!(parse(text, "t.csv").unwrap(), comma);
        }
    }

    /// Untrusted content is quoted in bounded pieces: a 1 MB header gives a short error.
    #[test]
    fn errors_quote_a_bounded_piece() {
        let huge = format!("time,{}\n0,1\n", "x".repeat(1_000_000));
        let e = parse(&huge, "t.csv").unwrap_err().to_string();
        assert!(e.len() < 200, "{} bytes", e.len());
        let e = parse("time,meas:a[m]\n\0\0", "t.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("not a text file"), "{e}");
    }
}
