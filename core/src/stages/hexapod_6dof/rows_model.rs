//! The hexapod's model rows of the reproduction: kinematics (28)/(29) from the URDF, Eq. 1 and
//! the legs' identified slopes, the welded-leg mechanics (Eq. 17, natural frequencies), and the
//! valve and leg loop (Figs. 12–13, Eq. 26, Sec. 7). Display units: mm, µm, µm/bar, rad/s, %.

use super::influence::PAPER_FE;
use super::plucker::PAPER_RD_28_MM;
use super::probes::PAPER_RM_29_PRINTED_MM;
use super::reproduce::HexapodReport;
use super::setup::HexapodSetup;
use super::valve::{s_min_m, s_min_paper_mm};
use crate::actuator::hydraulic_leg::PA_PER_BAR;
use crate::reproduce::Rows;

/// Only the paper's calculation column.
pub(super) fn calc(x: f64) -> [Option<f64>; 3] {
    [Some(x), None, None]
}

/// Only the paper's simulation column.
pub(super) fn sim(x: f64) -> [Option<f64>; 3] {
    [None, Some(x), None]
}

/// Only the paper's test column.
pub(super) fn test(x: f64) -> [Option<f64>; 3] {
    [None, None, Some(x)]
}

/// No paper value.
pub(super) const NONE: [Option<f64>; 3] = [None, None, None];

/// The model rows, in the report's order.
pub(super) fn add(v: &mut Rows, setup: &HexapodSetup, r: &HexapodReport) {
    kinematics(v, setup, r);
    eq1_and_legs(v, r);
    mechanics(v, r);
    valve_and_loop(v, r);
}

/// Table 1, matrices (28) R_d, (29) R_m and (14) R_tr from the URDF.
fn kinematics(v: &mut Rows, setup: &HexapodSetup, r: &HexapodReport) {
    v.row(
        "Table 1",
        "y_M2 (printed 214 mm)",
        "mm",
        calc(214.0),
        setup.model.geometry.leg_base[1].y * 1e3,
        "derived: only 124 reproduces (28)",
    );
    for (name, i, j) in [
        ("a_x1", 0, 0),
        ("a_z1", 0, 2),
        ("m_x1", 0, 3),
        ("m_z1", 0, 5),
        ("a_y3", 2, 1),
        ("m_y3", 2, 4),
        ("m_z4", 3, 5),
    ] {
        let scale = if j < 3 { 1.0 } else { 1e3 };
        let unit = if j < 3 { "-" } else { "mm" };
        v.row(
            "(28) R_d",
            name,
            unit,
            calc(PAPER_RD_28_MM[i][j]),
            r.rd[(i, j)] * scale,
            "derived from the URDF (Table 1)",
        );
    }
    v.row(
        "(28) R_d",
        "largest relative deviation, 36 entries",
        "%",
        NONE,
        100.0 * r.rd_max_rel,
        "derived; issue asks ≤ 0.01 %",
    );
    v.row(
        "(29) R_m",
        "M_z1",
        "mm",
        calc(PAPER_RM_29_PRINTED_MM[0][5]),
        r.rm[(0, 5)] * 1e3,
        "derived from the URDF (Table 2)",
    );
    v.row(
        "(29) R_m",
        "M_x4 (printed 47.6313)",
        "mm",
        calc(PAPER_RM_29_PRINTED_MM[3][3]),
        r.rm[(3, 3)] * 1e3,
        "derived: Table 2 gives Y4 = −72.387 (misprint)",
    );
    v.row(
        "(14) R_tr",
        "probe 5 / leg 1 (nominal)",
        "µm/µm",
        NONE,
        r.rtr_nominal[(4, 0)],
        "derived: R_m·R_d⁻¹",
    );
    v.row(
        "(14) R_tr",
        "vertical-probe row sum (≈ 1/a_z)",
        "µm/µm",
        NONE,
        r.rtr_nominal.row(4).sum(),
        "derived: pure heave check",
    );
}

/// Eq. 1's k_p and the legs' slopes, intercept, hysteresis and linearity (Sec. 6).
fn eq1_and_legs(v: &mut Rows, r: &HexapodReport) {
    let um_bar = 1e6 * PA_PER_BAR;
    v.row(
        "Eq. 1",
        "k_p from l_p, D_out, D_in, E",
        "µm/bar",
        [Some(0.09187), None, Some(0.1430)],
        r.kp_eq1 * um_bar,
        "derived: E = 210 GPa gives 0.0923; the paper's 0.09187 needs 211 GPa",
    );
    let l1 = &r.identification.legs[0];
    v.row(
        "Sec. 6",
        "leg 1 rising slope",
        "µm/bar",
        [Some(0.09187), None, Some(0.1430)],
        l1.rising.slope * um_bar,
        "prediction: nominal model; the 1.56× test slope is left for the discovery issue",
    );
    v.row(
        "Sec. 6",
        "leg 1 rising intercept",
        "µm",
        test(-0.82),
        l1.rising.intercept * 1e6,
        "calibrated (leg 1's intercept is a model parameter)",
    );
    v.row(
        "Sec. 6",
        "leg 1 falling slope",
        "µm/bar",
        [Some(0.09187 * (1.0 - 0.0224)), None, Some(0.1398)],
        l1.falling.slope * um_bar,
        "prediction: nominal slope × (1 − 2.24 %)",
    );
    v.row(
        "Sec. 6",
        "leg 1 hysteresis (k_r − k_f)/k_r",
        "%",
        test(2.24),
        100.0 * l1.hysteresis,
        "calibrated model 2.24 %, identified from the simulated staircase",
    );
    let rmin = r
        .identification
        .legs
        .iter()
        .map(|l| l.rising.r.min(l.falling.r))
        .fold(1.0, f64::min);
    v.row(
        "Sec. 6",
        "leg linearity, worst correlation r",
        "-",
        test(0.997),
        rmin,
        "prediction: paper ≥ 0.997",
    );
}

/// Eq. 17's influence factors and the platform's natural frequencies (Sec. 5).
fn mechanics(v: &mut Rows, r: &HexapodReport) {
    let (wi, spread) = r.welded_influence;
    for (q, paper, ours, note) in [
        (
            "a = k12",
            PAPER_FE.a,
            wi.a,
            "calibrated: weld bending stiffness",
        ),
        (
            "b = k13",
            PAPER_FE.b,
            wi.b,
            "prediction: welded-leg model, rigid plates",
        ),
        (
            "c = k14",
            PAPER_FE.c,
            wi.c,
            "prediction: welded-leg model, rigid plates",
        ),
        (
            "d = k16",
            PAPER_FE.d,
            wi.d,
            "prediction: plate bending (not modelled) dominates d",
        ),
    ] {
        v.row("Eq. 17", q, "-", sim(paper), ours, note);
    }
    v.row(
        "Eq. 17",
        "largest deviation from the symmetric pattern",
        "-",
        NONE,
        spread,
        "derived: welded-leg K has Eq. 17's form",
    );
    let wn = &r.natural_frequencies;
    v.row(
        "Sec. 5",
        "lowest platform natural frequency",
        "rad/s",
        calc(4e3),
        wn[0],
        "prediction: 15 kg platform on welded legs; paper: 4·10³–14·10³",
    );
    v.row(
        "Sec. 5",
        "highest platform natural frequency",
        "rad/s",
        calc(14e3),
        wn[5],
        "prediction",
    );
}

/// The valve step (Fig. 12), its link fit (Eq. 26), the leg loop (Fig. 13) and w_max (Sec. 7).
fn valve_and_loop(v: &mut Rows, r: &HexapodReport) {
    v.row(
        "Fig. 12",
        "step overshoot (fit formula Φ0)",
        "%",
        [Some(23.85), None, Some(20.0)],
        100.0 * r.step_w1.overshoot,
        "prediction: W1 pole fit; Φ0 has a zero W1 lacks",
    );
    v.row(
        "Fig. 12",
        "step 2 % settling",
        "s",
        [r.step_phi0.settling_s, None, Some(1.0)],
        r.step_w1.settling_s.unwrap_or(f64::NAN),
        "prediction: W1 pole fit",
    );
    v.row(
        "Eq. 26",
        "T1 (pole fit of Φ0)",
        "s",
        NONE,
        r.link.t1_s,
        "calibrated: Prony on Φ0 (docs/papers.md suggests 0.134)",
    );
    v.row(
        "Eq. 26",
        "T2 (pole fit of Φ0)",
        "s",
        NONE,
        r.link.t2_s,
        "calibrated: Prony on Φ0 (docs/papers.md suggests 0.144)",
    );
    v.row(
        "Eq. 26",
        "W1 step vs Φ0, rms",
        "-",
        NONE,
        r.w1_rms,
        "derived: why a bare W1 cannot match Φ0",
    );
    v.row(
        "Eq. 26",
        "ω_n of the bare least-squares step fit",
        "rad/s",
        NONE,
        r.link_ls.0.omega_n(),
        "derived, rejected: 4.6 % overshoot, no 11 rad/s Bode",
    );
    v.row(
        "Fig. 13",
        "leg loop gain crossover",
        "rad/s",
        calc(11.0),
        r.margins.0,
        "calibrated: PI design",
    );
    v.row(
        "Fig. 13",
        "phase margin",
        "deg",
        calc(50.0),
        r.margins.1,
        "calibrated: PI design",
    );
    v.row(
        "Sec. 7",
        "w_max (|S| = 0.5)",
        "rad/s",
        calc(8.0),
        r.w_max,
        "prediction from the leg loop",
    );
    v.row(
        "Sec. 7",
        "s_min = (π/30)·f/w_max at 100 mm/min, 8 rad/s",
        "mm",
        calc(1.3),
        s_min_paper_mm(100.0, 8.0),
        "derived: 1.309",
    );
    v.row(
        "Sec. 7",
        "s_min at 100 mm/min with our w_max",
        "mm",
        calc(1.3),
        s_min_m(100e-3 / 60.0, r.w_max) * 1e3,
        "prediction",
    );
}
