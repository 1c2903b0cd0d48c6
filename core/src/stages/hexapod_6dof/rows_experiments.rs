//! The hexapod's experiment rows of the reproduction: identification of R_tr (Eqs. 19–22, Fig.
//! 15), the paper's own matrix (30) and the extensions that explain it, the prediction test
//! (Fig. 16), static accuracy, and the milling runs (Figs. 17–18). Display units: µm, %, bar.

use super::reproduce::{
    HexapodReport, PAPER_FIG15_COLUMN5, PAPER_PREDICTION_BAND_PCT, PAPER_ROUNDNESS_UM, RUNS,
};
use super::rows_model::{test, NONE};
use crate::actuator::hydraulic_leg::PA_PER_BAR;
use crate::reproduce::Rows;

/// The experiment rows, in the report's order.
pub(super) fn add(v: &mut Rows, r: &HexapodReport) {
    identification(v, r);
    paper_matrix_30(v, r);
    prediction_and_accuracy(v, r);
    milling(v, r);
    distortion_and_diagnostics(v, r);
}

/// Out-of-roundness of the milling run `name` [µm] (NaN if there is none).
fn roundness_um(r: &HexapodReport, name: &str) -> f64 {
    r.milling(name)
        .map(|m| m.roundness.peak_to_valley_m * 1e6)
        .unwrap_or(f64::NAN)
}

/// The identified R_tr against the simulator's (Eq. 21) and Fig. 15's column 5.
fn identification(v: &mut Rows, r: &HexapodReport) {
    let id = &r.identification;
    let err = (id.rtr - r.rtr_true).abs().max();
    let sig = (id.rtr - r.rtr_true).component_div(&id.rtr_std).abs().max();
    v.row(
        "Eq. 21",
        "identified vs simulator's true R_tr, largest |Δ|",
        "µm/µm",
        NONE,
        err,
        "derived: noise-limited",
    );
    v.row(
        "Eq. 21",
        "same, in standard errors of the regression",
        "σ",
        NONE,
        sig,
        "derived: largest of 36",
    );
    v.row(
        "Eq. 21",
        "true R_tr vs nominal, largest |Δ| (geometry error, K)",
        "µm/µm",
        NONE,
        (r.rtr_true - r.rtr_nominal).abs().max(),
        "derived: what identification corrects",
    );
    for (k, paper) in PAPER_FIG15_COLUMN5.iter().enumerate() {
        v.row(
            "Fig. 15",
            &format!("probe {} per leg-5 elongation", k + 1),
            "µm/µm",
            test(*paper),
            id.rtr[(k, 4)],
            "prediction: nominal-gain simulator (paper's rig: 0.5–0.9× lower)",
        );
    }
}

/// The paper's matrix (30) against nominal, and the extensions fitted to it.
fn paper_matrix_30(v: &mut Rows, r: &HexapodReport) {
    let c = &r.paper30;
    v.row(
        "(30)",
        "R_tr,real vs nominal: LS gain (rows 1–3, column 5)",
        "-",
        NONE,
        c.ls_gain,
        "derived from the paper's matrix",
    );
    v.row(
        "(30)",
        "R_tr,real vs nominal: correlation",
        "-",
        NONE,
        c.correlation,
        "derived",
    );
    v.row(
        "(30)",
        "row 1 correlation with nominal",
        "-",
        NONE,
        c.row_correlation[0],
        "derived",
    );
    for e in &r.extensions {
        let params: Vec<String> = e
            .params
            .iter()
            .map(|(n, v, s)| format!("{n} {v:.3}±{s:.3}"))
            .collect();
        v.row(
            "(30)",
            &format!("extension \"{}\": rms residual", e.name),
            "µm/µm",
            NONE,
            e.rms,
            &format!("fit, AIC {:.1}: {}", e.aic, params.join(", ")),
        );
    }
}

/// The prediction test's band (Fig. 16) and the static accuracy (Secs. 5, 8).
fn prediction_and_accuracy(v: &mut Rows, r: &HexapodReport) {
    v.row(
        "Fig. 16",
        "relative deviation, smallest",
        "%",
        test(PAPER_PREDICTION_BAND_PCT.0),
        100.0 * r.prediction.band.0,
        "prediction (valve characteristic calibrated)",
    );
    v.row(
        "Fig. 16",
        "relative deviation, largest",
        "%",
        test(PAPER_PREDICTION_BAND_PCT.1),
        100.0 * r.prediction.band.1,
        "calibrated: valve characteristic error 0.3 % rms",
    );
    v.row(
        "Sec. 5",
        "open-loop accuracy",
        "µm",
        test(0.2),
        r.accuracy.open_loop_m * 1e6,
        "prediction: paper \"no better than 0.2\"",
    );
    v.row(
        "Sec. 8",
        "closed-loop accuracy",
        "µm",
        test(0.1),
        r.accuracy.closed_loop_m * 1e6,
        "prediction: paper \"better than 0.1\"",
    );
}

/// Out-of-roundness without, with and beyond the paper's correction (Fig. 18).
fn milling(v: &mut Rows, r: &HexapodReport) {
    v.row(
        "Fig. 18a",
        "out-of-roundness, no correction",
        "µm",
        test(PAPER_ROUNDNESS_UM.0),
        roundness_um(r, RUNS[0]),
        "calibrated: CNC error amplitudes, 1–50 UPR",
    );
    v.row(
        "Fig. 18b",
        "out-of-roundness, paper's correction",
        "µm",
        test(PAPER_ROUNDNESS_UM.1),
        roundness_um(r, RUNS[1]),
        "prediction: measured error, paper's valve loop",
    );
    v.row(
        "beyond",
        "out-of-roundness, 5× valve loop",
        "µm",
        NONE,
        roundness_um(r, RUNS[2]),
        "prediction: measured error, faster valve",
    );
    v.row(
        "beyond",
        "out-of-roundness, program feedforward",
        "µm",
        NONE,
        roundness_um(r, RUNS[3]),
        "prediction: learned map + inverse valve, paper's valve",
    );
    v.row(
        "beyond",
        "out-of-roundness, feedforward + 5× valve",
        "µm",
        NONE,
        roundness_um(r, RUNS[4]),
        "prediction",
    );
    v.row(
        "beyond",
        "floor: ideal stage on the measured error",
        "µm",
        NONE,
        r.ideal_floor_m * 1e6,
        "derived: scale noise + latency",
    );
    v.row(
        "beyond",
        "w_max of the 5× valve loop",
        "rad/s",
        NONE,
        r.fast.1,
        "derived",
    );
}

/// The programmed distortion (Fig. 17) and the milling runs' diagnostics (Secs. 2, 7).
fn distortion_and_diagnostics(v: &mut Rows, r: &HexapodReport) {
    v.row(
        "Fig. 17",
        "programmed distortion 2·R0·δ",
        "µm",
        NONE,
        r.distortion.out_of_roundness_m() * 1e6,
        "derived: δ = 1e-4 on R0 = 25 mm",
    );
    v.row(
        "Fig. 17",
        "distorted cut, out-of-roundness",
        "µm",
        NONE,
        roundness_um(r, RUNS[5]),
        "prediction: paper's correction + distortion",
    );
    v.row(
        "Fig. 17",
        "distorted cut, 2-UPR amplitude",
        "µm",
        NONE,
        r.distortion_harmonic.0 * 1e6,
        "prediction: programmed 2.5",
    );
    let events: usize = r.milling.iter().map(|m| m.travel_events).sum();
    let pmax = r
        .milling
        .iter()
        .map(|m| m.pressure_range_pa.1)
        .fold(0.0, f64::max);
    v.row(
        "Sec. 7",
        "leg-travel violations in the milling runs",
        "-",
        NONE,
        events as f64,
        "derived: diagnostics, none expected",
    );
    v.row(
        "Sec. 2",
        "highest leg pressure in the milling runs",
        "bar",
        NONE,
        pmax / PA_PER_BAR,
        "derived: the legs' range is 0–250 bar",
    );
}
