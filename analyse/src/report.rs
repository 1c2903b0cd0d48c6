//! The text report of `flexstage analyse`: physical values printed in the unit the papers
//! use (nm, µm/s, %), the SI value stays in [`crate::Analysis`].

use crate::Analysis;

/// A value [m or rad] in a readable unit: nm/µm/mm for m, µrad/mrad for rad.
pub fn human(v: f64, unit: &str) -> String {
    let a = v.abs();
    match unit {
        "m" if a < 1e-6 => format!("{:.3} nm", v * 1e9),
        "m" if a < 1e-3 => format!("{:.4} µm", v * 1e6),
        "m" => format!("{:.4} mm", v * 1e3),
        "rad" if a < 1e-3 => format!("{:.3} µrad", v * 1e6),
        "rad" => format!("{:.4} mrad", v * 1e3),
        u => format!("{v:.6e} {u}"),
    }
}

/// Multi-line report.
pub fn to_text(a: &Analysis) -> String {
    let s = &a.series.series;
    let mut o = String::new();
    o += &format!(
        "series: {} samples over {:.3} s, {} channels ({})\n",
        s.len(),
        s.time.last().unwrap_or(&0.0) - s.time.first().unwrap_or(&0.0),
        s.channels.len(),
        s.channels
            .iter()
            .map(|c| format!("{} [{}]", c.key(), c.unit))
            .collect::<Vec<_>>()
            .join(", ")
    );
    for w in &a.series.warnings {
        o += &format!("warning: {w}\n");
    }
    match &a.circle {
        Some(c) => {
            let m = &c.metrics;
            o += &format!(
                "circle (paper 000): radius {} at {:.3} µm/s, revolution {:.3} s from t = {:.3} s, homing window {} samples\n",
                human(c.radius_m, "m"),
                c.speed_m_s * 1e6,
                c.period_s,
                c.start_s,
                c.window
            );
            o += &format!(
                "  tracking accuracy   {:10.3} nm\n",
                m.tracking_accuracy_m * 1e9
            );
            o += &format!(
                "  tracking precision  {:10.3} nm (RMS radial error; std {:.3} nm)\n",
                m.tracking_precision_m * 1e9,
                m.radial_std_m * 1e9
            );
            o += &format!(
                "  homing accuracy     {:10.3} nm\n",
                m.homing_accuracy_m * 1e9
            );
            match c.first_dlm_variation_m {
                Some(v) => o += &format!("  1st DLM variation   {:10.1} nm\n", v * 1e9),
                None => o += "  1st DLM variation   not in this bag (needs actuator_state outputs + joint_states ports)\n",
            }
        }
        None => o += "circle: no set-point circle in this bag\n",
    }
    if a.steps.is_empty() {
        o += "steps: none (no two set-point plateaus at different levels)\n";
    }
    for st in &a.steps {
        o += &format!(
            "step {} at t = {:.3} s: {} → {}, overshoot {:.2} %, settling to ±{} {}, on target {:.3} s of {:.3} s\n",
            st.axis,
            st.start_s,
            human(st.from, &st.unit),
            human(st.to, &st.unit),
            100.0 * st.metrics.overshoot,
            human(st.metrics.band, &st.unit),
            st.metrics
                .settling_s
                .map_or("never".to_string(), |t| format!("after {t:.4} s")),
            st.on_target_s,
            st.plateau_s
        );
    }
    for sc in &a.scans {
        o += &format!(
            "scan {} (paper 003): {:.3} Hz, amplitude {}, {} periods from t = {:.3} s: max |r − y| {}, RMS {}\n",
            sc.axis,
            sc.frequency_hz,
            human(sc.amplitude, &sc.unit),
            sc.periods,
            sc.from_s,
            human(sc.max_error, &sc.unit),
            human(sc.rms_error, &sc.unit)
        );
    }
    o
}
