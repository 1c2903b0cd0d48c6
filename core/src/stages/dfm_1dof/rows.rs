//! The DFM's reproduction rows, one function per paper table or figure: the static test
//! (Table 1) and design figures, the free decay (Fig. 8), the sweep fit (Fig. 9, G(s)),
//! Ziegler–Nichols, and the two scans (Figs. 11–12). Display units: N/mm, µm, mm, Hz, rad/s;
//! damping ratios in % so that the text table shows their third digit.

use super::reproduce::{
    DfmReport, PAPER_DECREMENT, PAPER_G, PAPER_PEAK_RAD_S, PAPER_SCAN_ERROR_UM,
    PAPER_THEORY_N_PER_MM, PAPER_XI, TABLE1,
};
use super::DfmSetup;
use crate::reproduce::Row;

/// The report as reproduction rows, in the paper's order.
pub fn rows(setup: &DfmSetup, r: &DfmReport) -> Vec<Row> {
    let mut v = Vec::new();
    table_1(&mut v, setup, r);
    design(&mut v, setup);
    fig_8(&mut v, r);
    fig_9(&mut v, setup, r);
    ziegler_nichols(&mut v, setup, r);
    scans(&mut v, setup, r);
    v
}

/// ζ of the paper's G(s) = a₁/(2√a₀) [-].
fn paper_zeta() -> f64 {
    PAPER_G.0 / (2.0 * PAPER_G.1.sqrt())
}

/// Table 1: the stiffness by beam theory and as built, the simulated static test and its branches.
fn table_1(v: &mut Vec<Row>, setup: &DfmSetup, r: &DfmReport) {
    let m = &setup.model;
    let t1 = "Table 1";
    let nominal_l = m.inner.length;
    v.push(Row::new(
        t1,
        "k of one parallelogram, 24EI/L³ (L 100 mm, E 130 GPa)",
        "N/mm",
        [Some(PAPER_THEORY_N_PER_MM), None, None],
        Some(m.inner.beams * m.inner.beam_stiffness_at(nominal_l) / 1e3),
        "derived: the paper's 0.65 is one two-beam parallelogram",
    ));
    v.push(Row::new(
        t1,
        "k of the DFM, paper Eq. (1) 12EI/L³ (L 100 mm)",
        "N/mm",
        [Some(PAPER_THEORY_N_PER_MM), None, None],
        Some(m.inner.beam_stiffness_at(nominal_l) / 1e3),
        "derived: two parallelograms in series halve it",
    ));
    v.push(Row::new(
        t1,
        &format!(
            "k of the DFM as built, 12EI/L_f³ (L_f {:.2} mm)",
            m.inner.free_length() * 1e3
        ),
        "N/mm",
        [
            None,
            None,
            Some(TABLE1.iter().map(|x| x.1).sum::<f64>() / 4.0),
        ],
        Some(m.static_stiffness() / 1e3),
        &format!(
            "calibrated: clamp length {:.2} mm per end, to the Table 1 mean",
            m.inner.clamp_length * 1e3
        ),
    ));
    for &(f, kexp, errp) in &TABLE1 {
        if let Some(p) = r.static_test.points.iter().find(|p| p.force_nominal == f) {
            let k = p.stiffness / 1e3;
            v.push(Row::new(
                t1,
                &format!("k at F = {f:+} N (F/δ, encoder)"),
                "N/mm",
                [Some(PAPER_THEORY_N_PER_MM), None, Some(kexp)],
                Some(k),
                "prediction: simulated test through DAC (16 bit) and encoder",
            ));
            v.push(Row::new(
                t1,
                &format!("error at F = {f:+} N, (0.65 − k)/k"),
                "%",
                [None, None, Some(errp)],
                Some((PAPER_THEORY_N_PER_MM - k) / k * 100.0),
                "derived: relative to the test value, as the paper",
            ));
        }
    }
    v.push(Row::new(
        t1,
        "slope of F(δ), forward (0, +2.5, +5 N)",
        "N/mm",
        [None, None, None],
        Some(r.static_test.forward_slope / 1e3),
        "prediction: Fig. 7 forward branch",
    ));
    v.push(Row::new(
        t1,
        "slope of F(δ), reverse (0, −2.5, −5 N)",
        "N/mm",
        [None, None, None],
        Some(r.static_test.reverse_slope / 1e3),
        "prediction: Fig. 7 reverse branch",
    ));
}

/// The design text's stroke stress and deflection at 1 N.
fn design(v: &mut Vec<Row>, setup: &DfmSetup) {
    let m = &setup.model;
    let half = m.travel / 2.0;
    v.push(Row::new(
        "Design",
        "beam stress at ±10 mm stroke, 3Etδ_b/L_f²",
        "N/mm²",
        [None, Some(268.0), None],
        Some(m.inner.max_stress(half) / 1e6),
        "prediction: beam theory; the paper's FEA 268 is not reproducible",
    ));
    v.push(Row::new(
        "Design",
        "deflection at 1 N",
        "mm",
        [None, Some(9.968), None],
        Some(1.0 / m.static_stiffness() * 1e3),
        "derived: the design text's \"1 N → ~10 mm\" contradicts Table 1",
    ));
}

/// Fig. 8: the free decay's decrement and damping, coil open and amplifier driving.
fn fig_8(v: &mut Vec<Row>, r: &DfmReport) {
    let f8 = "Fig. 8";
    let d = &r.decay_open;
    v.push(Row::new(
        f8,
        "log decrement δ, coil open",
        "-",
        [None, None, Some(PAPER_DECREMENT)],
        Some(d.decrement),
        &format!(
            "calibrated ζ_mech; δ recovered from {} simulated peaks",
            d.n_periods + 1
        ),
    ));
    v.push(Row::new(
        f8,
        "ξ = δ/√(4π²+δ²), coil open",
        "%",
        [None, None, Some(100.0 * PAPER_XI)],
        Some(100.0 * d.zeta),
        "derived: exact viscous formula",
    ));
    v.push(Row::new(
        f8,
        "ξ = δ/√(4π²−δ²) (as printed)",
        "%",
        [None, None, Some(100.0 * PAPER_XI)],
        Some(100.0 * d.zeta_as_printed),
        "derived: the paper's sign slip",
    ));
    v.push(Row::new(
        f8,
        "ζ from decay, amplifier driving 0 A",
        "%",
        [Some(100.0 * paper_zeta()), None, None],
        Some(100.0 * r.decay_driven.zeta),
        "prediction: back-EMF damping via R_out; paper calc = ζ of G(s)",
    ));
}

/// Fig. 9: the swept-sine fit of G(s) and what it implies.
fn fig_9(v: &mut Vec<Row>, setup: &DfmSetup, r: &DfmReport) {
    let f9 = "Fig. 9 G(s)";
    let s = &r.sweep;
    v.push(Row::new(
        f9,
        "ω_n = √a₀",
        "rad/s",
        [None, None, Some(PAPER_PEAK_RAD_S)],
        Some(s.fit.omega_n()),
        "calibrated head mass; recovered by the sweep fit",
    ));
    v.push(Row::new(
        f9,
        "ζ = a₁/(2√a₀)",
        "%",
        [Some(100.0 * paper_zeta()), None, None],
        Some(100.0 * s.fit.zeta()),
        "calibrated R_out; recovered by the sweep fit",
    ));
    v.push(Row::new(
        f9,
        "a₁",
        "1/s",
        [None, None, Some(PAPER_G.0)],
        Some(s.fit.a1),
        "recovered by the sweep fit",
    ));
    v.push(Row::new(
        f9,
        "a₀",
        "1/s²",
        [None, None, Some(PAPER_G.1)],
        Some(s.fit.a0),
        "recovered by the sweep fit",
    ));
    v.push(Row::new(
        f9,
        "b (numerator, N → m)",
        "1/kg",
        [None, None, Some(1.0)],
        Some(s.fit.b),
        "derived: 1/m_eff; the paper's fit fixed b = 1",
    ));
    v.push(Row::new(
        f9,
        "k implied by G, a₀/b",
        "N/mm",
        [None, None, Some(PAPER_G.1 / 1e3)],
        Some(s.fit.a0 / s.fit.b / 1e3),
        "derived: 7.6 % soft in the paper only via b = 1",
    ));
    v.push(Row::new(
        f9,
        "ζ from the log grid only (no refined points)",
        "%",
        [Some(100.0 * paper_zeta()), None, None],
        Some(100.0 * s.fit_coarse.zeta()),
        "derived: sparse points do not bias a noise-free fit",
    ));
    v.push(Row::new(
        f9,
        "secondary-stage mode f₂",
        "Hz",
        [None, None, None],
        Some(r.truth.omega_driven[1] / (2.0 * std::f64::consts::PI)),
        "prediction: in the 1–70 Hz band (model truth)",
    ));
    v.push(Row::new(
        f9,
        "sweep force amplitude",
        "N",
        [Some(0.08 * setup.chain().force_per_gui_volt()), None, None],
        Some(setup.params.identification.sweep_force_amplitude),
        "§4(g)3: 0.08 GUI V × 1378 N/V = 110 N; we read 0.08 N",
    ));
    v.push(Row::new(
        f9,
        "sweep peak displacement",
        "mm",
        [None, None, None],
        Some(s.peak_displacement * 1e3),
        "prediction: within the ±10 mm travel",
    ));
}

/// Ziegler–Nichols: the ultimate gain and period and the classic PID gains.
fn ziegler_nichols(v: &mut Vec<Row>, setup: &DfmSetup, r: &DfmReport) {
    let zn = "Ziegler–Nichols";
    let cp = &setup.params.controller;
    let delay_note = format!(
        "T_s {:.0} µs, delay {} sample ({:.0} µs eff.)",
        cp.sample_time * 1e6,
        cp.loop_delay_samples,
        (cp.loop_delay_samples as f64 + 0.5) * cp.sample_time * 1e6
    );
    v.push(Row::new(
        zn,
        "K_u, simulated P-loop",
        "N/m",
        [None, None, None],
        Some(r.ultimate.ku),
        &format!("prediction: {delay_note}"),
    ));
    v.push(Row::new(
        zn,
        "T_u, simulated P-loop",
        "s",
        [None, None, None],
        Some(r.ultimate.tu),
        "prediction",
    ));
    if let Some((ku, tu)) = r.ultimate_analytic {
        v.push(Row::new(
            zn,
            "K_u, continuous 2-mass model + delay",
            "N/m",
            [None, None, None],
            Some(ku),
            &format!("derived: T_u {tu:.4} s; checks the search"),
        ));
    }
    if let Some((ku, tu)) = r.ultimate_one_mass {
        v.push(Row::new(
            zn,
            "K_u if the secondary stage were rigid (1 mass)",
            "N/m",
            [None, None, None],
            Some(ku),
            &format!("derived: T_u {tu:.4} s; docs/papers.md §4(f) 1.56e4"),
        ));
    }
    v.push(Row::new(
        zn,
        "K_p = 0.6 K_u",
        "N/m",
        [None, None, None],
        Some(r.gains.kp),
        "derived: classic ZN",
    ));
    v.push(Row::new(
        zn,
        "K_i = K_p/(T_u/2)",
        "N/(m·s)",
        [None, None, None],
        Some(r.gains.ki),
        "derived: classic ZN",
    ));
    v.push(Row::new(
        zn,
        "K_d = K_p·T_u/8",
        "N·s/m",
        [None, None, None],
        Some(r.gains.kd),
        &format!("derived: filter T_d/{}", cp.derivative_filter_ratio),
    ));
}

/// Figs. 11–12: the scans' errors with ZN-PID, with and without feedforward.
fn scans(v: &mut Vec<Row>, setup: &DfmSetup, r: &DfmReport) {
    for (fig, claim, p) in [
        ("Fig. 11", PAPER_SCAN_ERROR_UM.0, &r.slow),
        ("Fig. 12", PAPER_SCAN_ERROR_UM.1, &r.fast),
    ] {
        let lbl = format!(
            "{:.0} µm at {} Hz",
            p.spec.amplitude * 1e6,
            p.spec.frequency
        );
        for (ctrl, res) in [
            ("ZN-PID", &p.zn_pid),
            ("ZN-PID + feedforward", &p.zn_pid_ff),
        ] {
            v.push(Row::new(
                fig,
                &format!("max abs(r − y), {lbl}, {ctrl}"),
                "µm",
                [None, None, Some(claim)],
                Some(res.max_error * 1e6),
                "prediction: true position, steady periods",
            ));
            v.push(Row::new(
                fig,
                &format!("max abs(r − y_enc), {lbl}, {ctrl}"),
                "µm",
                [None, None, Some(claim)],
                Some(res.max_error_measured * 1e6),
                "prediction: encoder reading",
            ));
        }
        v.push(Row::new(
            fig,
            &format!("peak VCM current, {lbl}, ZN-PID + ff"),
            "A",
            [None, None, None],
            Some(p.zn_pid_ff.peak_current),
            &format!("prediction: limit {} A", setup.chain().current_limit),
        ));
    }
}
