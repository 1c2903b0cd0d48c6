//! The tripod report's experiment rows: Figs. 12/13 (pyramid, open and closed loop) and
//! Fig. 16 (tracking error versus frequency) (display units: nm, µrad, Hz).

use super::reproduce::TripodReport;
use super::TripodSetup;
use crate::reproduce::Rows;

/// Figs. 12–13: the pyramid reference in open loop and closed loop.
pub(super) fn figs_12_13(v: &mut Rows, r: &TripodReport) {
    let ol = &r.open_loop;
    v.row(
        "Fig. 12",
        "open loop: z error, first plateau (5 µm)",
        "nm",
        [None; 3],
        ol.plateaus[1].max_err_measured[0] * 1e9,
        "prediction: feedforward (30) alone",
    );
    v.row(
        "Fig. 12",
        "open loop: z error, top plateau (25 µm)",
        "nm",
        [None; 3],
        ol.plateaus[ol.peak_index()].max_err_measured[0] * 1e9,
        "prediction",
    );
    v.row(
        "Fig. 12",
        "open loop: worst z error after the reversal",
        "nm",
        [None; 3],
        ol.worst_z_after_reversal() * 1e9,
        "prediction: hysteresis",
    );
    let (cz, crot) = r.closed_comp.max_static_error(true);
    let (pz_, prot) = r.closed_plain.max_static_error(true);
    v.row(
        "Fig. 13",
        "closed loop + compensator: static error z (max)",
        "nm",
        [None, None, Some(18.0)],
        cz * 1e9,
        "prediction: measured pose, paper 'below 18 nm'",
    );
    v.row(
        "Fig. 13",
        "closed loop + compensator: static error rotation (max)",
        "µrad",
        [None, None, Some(0.21)],
        crot * 1e6,
        "prediction: paper 'below 0.21 µrad'",
    );
    v.row(
        "Fig. 13",
        "closed loop, no compensator: static error z (max)",
        "nm",
        [None, None, Some(18.0)],
        pz_ * 1e9,
        "prediction",
    );
    v.row(
        "Fig. 13",
        "closed loop, no compensator: static error rotation (max)",
        "µrad",
        [None, None, Some(0.21)],
        prot * 1e6,
        "prediction",
    );
    v.row(
        "Fig. 13",
        "APA voltage demands clamped (all pyramid runs)",
        "samples",
        [None; 3],
        (ol.summary.saturated_steps
            + r.closed_comp.summary.saturated_steps
            + r.closed_plain.summary.saturated_steps) as f64,
        "check: never outside −20…150 V",
    );
}

/// Fig. 16: tracking a random reference with and without the compensator.
pub(super) fn fig_16(v: &mut Rows, setup: &TripodSetup, r: &TripodReport) {
    for f in &setup.params.experiments.report_frequencies_hz {
        if let (Some(a), Some(b)) = (r.tracking_plain.at(*f), r.tracking_comp.at(*f)) {
            v.row(
                "Fig. 16",
                &format!("tracking error / reference at {f} Hz, no compensator"),
                "%",
                [None; 3],
                100.0 * a.ratio,
                "prediction",
            );
            v.row(
                "Fig. 16",
                &format!("tracking error / reference at {f} Hz, compensator"),
                "%",
                [None; 3],
                100.0 * b.ratio,
                "prediction",
            );
        }
    }
    v.row(
        "Fig. 16",
        "RMS tracking error, no compensator",
        "nm",
        [None; 3],
        r.tracking_plain.rms_error * 1e9,
        "prediction: 1–25 Hz random z reference",
    );
    v.row(
        "Fig. 16",
        "RMS tracking error, compensator",
        "nm",
        [None; 3],
        r.tracking_comp.rms_error * 1e9,
        "prediction",
    );
    v.row(
        "Fig. 16",
        "APA voltage demands clamped (both tracking runs)",
        "samples",
        [None; 3],
        (r.tracking_plain.summary.saturated_steps + r.tracking_comp.summary.saturated_steps) as f64,
        "check: the reference stays inside the stroke",
    );
}
