//! The Markdown report of `discover`: measured vs simulated summary, residual diagnostics
//! before/after, each cause with component, parameters ± 95 % interval, evidence and gain.
//! Figures are drawn by the caller (no files here); [`render`] links the ones it is given.

use super::report::{DiscoveryReport, ResidualSummary};

/// The report section a figure belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Section {
    /// "Measured vs simulated": overlays and residuals over time.
    MeasuredVsSimulated,
    /// "Residual diagnostics": autocorrelation, spectrum.
    ResidualDiagnostics,
}

/// A figure file next to discovery.md, linked from its section.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Where it is linked.
    pub section: Section,
    /// File name relative to discovery.md, e.g. `overlay.png`.
    pub file: String,
    /// Caption (the alt text is the file stem).
    pub caption: String,
}

fn figure_links(out: &mut String, figures: &[Figure], section: Section) {
    for f in figures.iter().filter(|f| f.section == section) {
        let alt = f
            .file
            .rsplit_once('.')
            .map_or(f.file.as_str(), |(stem, _)| stem);
        out.push_str(&format!("\n![{alt}]({})\n\n*{}*\n", f.file, f.caption));
    }
}

fn summary_rows(out: &mut String, label: &str, s: &ResidualSummary) {
    out.push_str(&format!(
        "| {label} | {:.4e} | {:.4e} | {:.2} | {:.2e} |\n",
        s.heldout_rms,
        s.noise_floor_rms,
        s.diagnostics
            .get("heldout_rms_over_noise")
            .copied()
            .unwrap_or(f64::NAN),
        s.ljung_box_p
    ));
}

fn noise_table(out: &mut String, r: &DiscoveryReport) {
    if r.noise.is_empty() {
        return;
    }
    out.push_str("## Noise floor (params vs the record)\n\n| sensor | params RMS [SI] | from the record [SI] | quantisation step [SI] | judged against [SI] |\n|---|---|---|---|---|\n");
    let opt = |v: Option<f64>| v.map_or("—".to_string(), |v| format!("{v:.3e}"));
    for n in &r.noise {
        out.push_str(&format!(
            "| {} | {} | {:.3e} | {} | {:.3e} |\n",
            n.sensor,
            opt(n.params_rms),
            n.data_rms,
            opt(n.lsb),
            n.used_rms
        ));
    }
    out.push('\n');
    for f in r.noise.iter().filter_map(|n| n.finding.as_ref()) {
        out.push_str(&format!("Finding: {f}.\n\n"));
    }
}

/// Render the report, linking `figures` (may be empty) in their sections.
pub fn render(r: &DiscoveryReport, description: &str, figures: &[Figure]) -> String {
    let mut out = format!("# Discovery report: {}\n\n{description}\n\n", r.model);
    out.push_str(&format!(
        "Discrepancy detected: **{}** ({} cause{}).\n\n",
        if r.discrepancy_detected { "yes" } else { "no" },
        r.causes.len(),
        if r.causes.len() == 1 { "" } else { "s" }
    ));
    let z = |s: &ResidualSummary| {
        s.diagnostics
            .get("heldout_rms_over_noise")
            .copied()
            .unwrap_or(f64::NAN)
    };
    if r.discrepancy_detected && r.causes.is_empty() {
        out.push_str(&format!(
            "The held-out residual is {:.2} × the noise floor, but no effect of the library explains it significantly: the model is wrong in a way the library does not cover (see the figures and diagnostics).\n\n",
            z(&r.residual_before)
        ));
    } else if !r.causes.is_empty() && z(&r.residual_after) > 1.1 {
        out.push_str(&format!(
            "Left after the extensions: {:.2} × the noise floor on the held-out part, which no further effect explains significantly.\n\n",
            z(&r.residual_after)
        ));
    }
    for w in &r.warnings {
        out.push_str(&format!("Warning: {w}.\n\n"));
    }
    noise_table(&mut out, r);
    out.push_str("## Measured vs simulated (held-out part)\n\n| model | held-out RMS [SI] | noise floor [SI] | RMS / noise | Ljung–Box p |\n|---|---|---|---|---|\n");
    summary_rows(&mut out, "nominal", &r.residual_before);
    summary_rows(&mut out, "extended", &r.residual_after);
    figure_links(&mut out, figures, Section::MeasuredVsSimulated);
    for (i, c) in r.causes.iter().enumerate() {
        out.push_str(&format!(
            "\n## Cause {}: `{}` at `{}`\n\n",
            i + 1,
            c.id,
            c.component
        ));
        if let Some(a) = &c.attribution {
            out.push_str(&format!("Attribution: {a}\n\n"));
        }
        out.push_str("| parameter | value | 95 % interval | note |\n|---|---|---|---|\n");
        for (n, e) in &c.parameters {
            out.push_str(&format!(
                "| {n} | {:.5e} | [{:.5e}, {:.5e}] | {} |\n",
                e.value,
                e.ci95[0],
                e.ci95[1],
                e.note.as_deref().unwrap_or("")
            ));
        }
        out.push_str("\nEvidence:\n");
        for e in &c.evidence {
            out.push_str(&format!("- {e}\n"));
        }
        out.push_str(&format!(
            "\nGain: held-out RMS {:.4e} → {:.4e} ({:.1} % lower).\n",
            c.gain.heldout_rms_before,
            c.gain.heldout_rms_after,
            100.0 * (1.0 - c.gain.heldout_rms_after / c.gain.heldout_rms_before.max(1e-300))
        ));
    }
    if !r.dropped.is_empty() {
        out.push_str("\n## Considered and dropped\n\n");
        for d in &r.dropped {
            out.push_str(&format!("- {d}\n"));
        }
    }
    out.push_str("\n## Residual diagnostics (before → after)\n\n| diagnostic | nominal | extended |\n|---|---|---|\n");
    for (k, v) in &r.residual_before.diagnostics {
        let after = r
            .residual_after
            .diagnostics
            .get(k)
            .copied()
            .unwrap_or(f64::NAN);
        out.push_str(&format!("| {k} | {v:.4} | {after:.4} |\n"));
    }
    figure_links(&mut out, figures, Section::ResidualDiagnostics);
    out
}
