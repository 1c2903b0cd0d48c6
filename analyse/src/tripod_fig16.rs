//! Paper 003 Fig. 16 from the tripod's reproduction report: tracking error / reference versus
//! frequency, as a Markdown table and as a plain SVG plot (the numbers are
//! [`TripodReport`]'s; the layout is here, out of the core).

use flexstage_core::stages::tripod_3axis::reproduce::TripodReport;

/// The Fig. 16 data as a Markdown table (frequency, reference amplitude, error ratios).
pub fn fig16_markdown(r: &TripodReport) -> String {
    let mut s = String::from(
        "| f (Hz) | reference amplitude (µm) | error / reference, no compensator (%) | error / reference, compensator (%) |\n|---|---|---|---|\n",
    );
    for (a, b) in r.tracking_plain.points.iter().zip(&r.tracking_comp.points) {
        s.push_str(&format!(
            "| {:.0} | {:.3} | {:.3} | {:.3} |\n",
            a.f_hz,
            a.reference_amplitude * 1e6,
            100.0 * a.ratio,
            100.0 * b.ratio
        ));
    }
    s
}

/// The Fig. 16 data as a plain SVG plot (error/reference in % versus frequency, log scale).
pub fn fig16_svg(r: &TripodReport) -> String {
    let (w, h, ml, mr, mt, mb) = (640.0, 400.0, 70.0, 20.0, 30.0, 50.0);
    let pw = w - ml - mr;
    let ph = h - mt - mb;
    let fmax = r
        .tracking_plain
        .points
        .iter()
        .map(|p| p.f_hz)
        .fold(1.0, f64::max);
    let all: Vec<f64> = r
        .tracking_plain
        .points
        .iter()
        .chain(&r.tracking_comp.points)
        .map(|p| 100.0 * p.ratio)
        .filter(|v| v.is_finite() && *v > 0.0)
        .collect();
    let lo = all
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min)
        .log10()
        .floor();
    let hi = all
        .iter()
        .cloned()
        .fold(0.0, f64::max)
        .log10()
        .ceil()
        .max(lo + 1.0);
    let x = |f: f64| ml + pw * f / fmax;
    let y = |v: f64| mt + ph * (1.0 - (v.log10() - lo) / (hi - lo));
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"12\">\n\
         <rect width=\"{w}\" height=\"{h}\" fill=\"white\"/>\n\
         <text x=\"{}\" y=\"18\" text-anchor=\"middle\" font-size=\"14\">Tracking error / reference versus frequency (paper 001 Fig. 16, simulated)</text>\n",
        w / 2.0
    );
    for d in (lo as i32)..=(hi as i32) {
        let yy = y(10f64.powi(d));
        s.push_str(&format!(
            "<line x1=\"{ml}\" y1=\"{yy:.1}\" x2=\"{}\" y2=\"{yy:.1}\" stroke=\"#ddd\"/>\n<text x=\"{}\" y=\"{:.1}\" text-anchor=\"end\">{}%</text>\n",
            ml + pw,
            ml - 6.0,
            yy + 4.0,
            10f64.powi(d)
        ));
    }
    for f in (0..=(fmax as usize)).step_by(5) {
        let xx = x(f as f64);
        s.push_str(&format!(
            "<line x1=\"{xx:.1}\" y1=\"{mt}\" x2=\"{xx:.1}\" y2=\"{}\" stroke=\"#eee\"/>\n<text x=\"{xx:.1}\" y=\"{}\" text-anchor=\"middle\">{f}</text>\n",
            mt + ph,
            mt + ph + 18.0
        ));
    }
    s.push_str(&format!(
        "<rect x=\"{ml}\" y=\"{mt}\" width=\"{pw}\" height=\"{ph}\" fill=\"none\" stroke=\"black\"/>\n\
         <text x=\"{}\" y=\"{}\" text-anchor=\"middle\">frequency (Hz)</text>\n\
         <text x=\"16\" y=\"{}\" text-anchor=\"middle\" transform=\"rotate(-90 16 {})\">error amplitude / reference amplitude</text>\n",
        ml + pw / 2.0,
        h - 12.0,
        mt + ph / 2.0,
        mt + ph / 2.0
    ));
    for (run, colour, label, dy) in [
        (
            &r.tracking_plain,
            "#c0392b",
            "without hysteresis compensator",
            0.0,
        ),
        (
            &r.tracking_comp,
            "#2471a3",
            "with hysteresis compensator",
            16.0,
        ),
    ] {
        let pts: Vec<String> = run
            .points
            .iter()
            .filter(|p| p.ratio.is_finite() && p.ratio > 0.0)
            .map(|p| format!("{:.1},{:.1}", x(p.f_hz), y(100.0 * p.ratio)))
            .collect();
        s.push_str(&format!(
            "<polyline points=\"{}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"2\"/>\n\
             <line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{colour}\" stroke-width=\"2\"/>\n\
             <text x=\"{}\" y=\"{}\">{label}</text>\n",
            pts.join(" "),
            ml + 10.0,
            mt + 14.0 + dy,
            ml + 34.0,
            mt + 14.0 + dy,
            ml + 40.0,
            mt + 18.0 + dy
        ));
    }
    s.push_str("</svg>\n");
    s
}
