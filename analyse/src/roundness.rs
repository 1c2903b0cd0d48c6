//! Roundness figures: a polar chart of [`Roundness`] profiles (plain SVG text) and paper 002's
//! milled-circle chart and profile table from the hexapod's reproduction report. The numbers
//! are the core's ([`flexstage_core::metrics::roundness`]); the layout is here.

use flexstage_core::metrics::roundness::Roundness;
use flexstage_core::stages::hexapod_6dof::reproduce::{HexapodReport, RUNS};

/// A roundness polar chart as SVG text: each profile drawn as r = R_base + g·deviation around
/// a common centre, g chosen so the largest deviation spans a third of R_base, with the
/// reference circle, a scale note and a legend with each profile's RONt in µm.
pub fn polar_svg(title: &str, curves: &[(&str, &Roundness, &str)]) -> String {
    // The outer dashed circle reaches R_base·4/3 = 267 px: clear of the title and the legend.
    let (w, h) = (640.0, 760.0);
    let (cx, cy, rb) = (320.0, 330.0, 200.0);
    let peak = curves
        .iter()
        .flat_map(|(_, r, _)| r.profile.deviations_m.iter().map(|d| d.abs()))
        .fold(0.0_f64, f64::max)
        .max(1e-12);
    let gain = rb / 3.0 / peak; // px per metre
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\">\n\
         <rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n\
         <text x=\"{cx}\" y=\"28\" text-anchor=\"middle\" font-size=\"16\">{}</text>\n",
        xml_escape(title)
    );
    for frac in [-1.0, 0.0, 1.0] {
        let r = rb + frac * gain * peak;
        let dash = if frac == 0.0 {
            ""
        } else {
            " stroke-dasharray=\"4 4\""
        };
        s.push_str(&format!(
            "<circle cx=\"{cx}\" cy=\"{cy}\" r=\"{r:.2}\" fill=\"none\" stroke=\"#999\"{dash}/>\n"
        ));
    }
    for (_, r, colour) in curves {
        let mut d = String::new();
        for (k, (th, dev)) in r
            .profile
            .angles_rad
            .iter()
            .zip(&r.profile.deviations_m)
            .enumerate()
        {
            let rr = rb + gain * dev;
            let (x, y) = (cx + rr * th.cos(), cy - rr * th.sin());
            d.push_str(&format!("{}{x:.2},{y:.2} ", if k == 0 { "M" } else { "L" }));
        }
        d.push('Z');
        s.push_str(&format!(
            "<path d=\"{d}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"1.5\"/>\n"
        ));
    }
    let mut y = h - 20.0 * curves.len() as f64 - 30.0;
    s.push_str(&format!(
        "<text x=\"20\" y=\"{:.0}\" font-size=\"12\">dashed circles: ±{:.2} µm about the least-squares circle</text>\n",
        y,
        peak * 1e6
    ));
    for (label, r, colour) in curves {
        y += 20.0;
        let filt = r
            .cutoff_upr
            .map_or("unfiltered".to_string(), |c| format!("1–{c:.0} UPR"));
        s.push_str(&format!(
            "<text x=\"20\" y=\"{y:.0}\" font-size=\"13\" fill=\"{colour}\">{}: {:.2} µm ({filt})</text>\n",
            xml_escape(label),
            r.peak_to_valley_m * 1e6
        ));
    }
    s.push_str("</svg>\n");
    s
}

fn xml_escape(t: &str) -> String {
    t.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// A roundness polar chart of the uncorrected cut, the paper's correction and the best of ours.
pub fn polar_chart(r: &HexapodReport) -> Option<String> {
    let off = r.milling(RUNS[0])?;
    let paper = r.milling(RUNS[1])?;
    let best = r.milling(RUNS[4])?;
    Some(polar_svg(
        "hexapod_6dof: milled circle R0 = 25 mm, 1–50 UPR (simulated Talyrond)",
        &[
            ("no correction", &off.roundness, "#c0392b"),
            ("paper's correction", &paper.roundness, "#2471a3"),
            ("feedforward + 5× valve", &best.roundness, "#1e8449"),
        ],
    ))
}

/// The polar profiles every `step_deg` degrees as a Markdown table (µm).
pub fn polar_table(r: &HexapodReport, step_deg: usize) -> String {
    let mut s = String::from("| θ [deg] |");
    for m in &r.milling {
        s.push_str(&format!(" {} |", m.name));
    }
    s.push_str("\n|---|");
    for _ in &r.milling {
        s.push_str("---|");
    }
    s.push('\n');
    let n = r
        .milling
        .first()
        .map_or(0, |m| m.roundness.profile.angles_rad.len());
    let every = (n * step_deg / 360).max(1);
    for j in (0..n).step_by(every) {
        let th = r.milling[0].roundness.profile.angles_rad[j].to_degrees();
        s.push_str(&format!("| {th:.1} |"));
        for m in &r.milling {
            s.push_str(&format!(
                " {:+.2} |",
                m.roundness.profile.deviations_m[j] * 1e6
            ));
        }
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use flexstage_core::metrics::roundness::roundness;

    #[test]
    fn the_chart_names_each_profile_with_its_peak_to_valley_and_escapes_the_title() {
        // A circle of radius 10 mm with a 1 µm two-lobe form error: RONt 2 µm.
        let p: Vec<[f64; 2]> = (0..720)
            .map(|k| {
                let t = k as f64 * std::f64::consts::PI / 360.0;
                let r = 10e-3 + 1e-6 * (2.0 * t).cos();
                [r * t.cos(), r * t.sin()]
            })
            .collect();
        let r = roundness(&p, 360, None).unwrap();
        let svg = polar_svg("t <1>", &[("cut", &r, "#c00")]);
        assert!(svg.starts_with("<svg"), "{svg}");
        assert!(svg.contains("cut: 2.00 µm"), "{svg}");
        assert!(svg.contains("t &lt;1&gt;"), "{svg}");
    }
}
