//! `flexstage reproduce dfm_1dof`: run the paper's experiments on the simulator and set the
//! results beside the paper's numbers.
//!
//! Order, as on the rig: static test (Table 1) → free decay (Fig. 8) → swept sine and
//! second-order fit (Fig. 9, G(s)) → Ziegler–Nichols on the P-loop → the two scans (Figs. 11,
//! 12) with the plain ZN-PID and with ZN-PID + inverse-model feedforward built from the
//! *identified* G(s). Each experiment draws its own noise stream from the params seed, so the
//! whole report is deterministic.

use super::controller::DfmController;
use super::experiments::{free_decay, static_test, swept_sine, FreeDecay, StaticTest, Sweep};
use super::feedforward::InverseModelFeedforward;
use super::scan::{receptance_of, run_scan, ScanResult, ScanSpec};
use super::ziegler_nichols::{
    analytic_ultimate_gain, classic_pid, find_ultimate_gain, UltimateGain,
};
use super::{DfmError, DfmSetup, PlantTruth};
use crate::control::pid::PidGains;
use crate::reproduce::Row;

/// Table 1 [R]: force [N], experimental stiffness [N/mm], error of 0.65 N/mm relative to it [%].
pub const TABLE1: [(f64, f64, f64); 4] = [
    (-5.0, 0.64683053, 0.49),
    (-2.5, 0.64532783, 0.724),
    (2.5, 0.64482848, 0.802),
    (5.0, 0.64842433, 0.243),
];
/// The paper's theoretical stiffness [N/mm] (Table 1).
pub const PAPER_THEORY_N_PER_MM: f64 = 0.65;
/// The paper's decrement and damping factor (Fig. 8).
pub const PAPER_DECREMENT: f64 = 0.218308;
/// ξ as printed in the paper.
pub const PAPER_XI: f64 = 0.034785;
/// G(s) = 1/(s² + 2.346 s + 600.7): a₁ [1/s], a₀ [1/s²].
pub const PAPER_G: (f64, f64) = (2.346, 600.7);
/// The paper's peak frequency [rad/s].
pub const PAPER_PEAK_RAD_S: f64 = 24.51;
/// Accuracy claims [µm]: Fig. 11 (500 µm, 0.75 Hz) and Fig. 12 (3000 µm, 5 Hz).
pub const PAPER_SCAN_ERROR_UM: (f64, f64) = (2.0, 8.0);

/// Both controllers on one scan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScanPair {
    /// The scan.
    pub spec: ScanSpec,
    /// Plain Ziegler–Nichols PID.
    pub zn_pid: ScanResult,
    /// The same PID plus inverse-model feedforward.
    pub zn_pid_ff: ScanResult,
}

/// Every number the reproduction produced.
#[derive(Debug, Clone, PartialEq)]
pub struct DfmReport {
    /// The simulator's modal truth (for the notes, never used by an estimator).
    pub truth: PlantTruth,
    /// Table 1 on the simulator.
    pub static_test: StaticTest,
    /// Free decay, coil open (the paper's test as we read it).
    pub decay_open: FreeDecay,
    /// Free decay with the amplifier driving zero current.
    pub decay_driven: FreeDecay,
    /// Swept sine and its fits.
    pub sweep: Sweep,
    /// K_u, T_u from the simulated P-loop.
    pub ultimate: UltimateGain,
    /// (K_u, T_u) of the continuous two-mass model with delay (d + ½)·T_s.
    pub ultimate_analytic: Option<(f64, f64)>,
    /// (K_u, T_u) of a one-mass plant with the same k, ω₁, ζ (secondary stage rigid).
    pub ultimate_one_mass: Option<(f64, f64)>,
    /// Classic ZN PID gains [N/m, N/(m·s), N·s/m].
    pub gains: PidGains,
    /// Fig. 11 scan.
    pub slow: ScanPair,
    /// Fig. 12 scan.
    pub fast: ScanPair,
}

/// Run everything.
pub fn run(setup: &DfmSetup) -> Result<DfmReport, DfmError> {
    let truth = setup.truth()?;
    let st = static_test(setup, 1)?;
    let decay_open = free_decay(setup, false, 2)?;
    let decay_driven = free_decay(setup, true, 3)?;
    let sweep = swept_sine(setup, 4)?;
    let ultimate = find_ultimate_gain(setup, 5)?;
    let cp = &setup.params.controller;
    let tau = (cp.loop_delay_samples as f64 + 0.5) * cp.sample_time;
    let zeta = setup.params.stage_sim.mechanical_damping_ratio;
    let c = setup.model.total_damping(zeta, truth.electrical_damping)?;
    let ultimate_analytic = analytic_ultimate_gain(&setup.model, &c, tau);
    // One-mass comparison: secondary stage of negligible mass, head mass = effective mass.
    let mut one = setup.model.clone();
    one.secondary_mass = 1e-9;
    one.head_mass = truth.effective_mass;
    let c1 = one.total_damping(zeta, truth.electrical_damping)?;
    let ultimate_one_mass = analytic_ultimate_gain(&one, &c1, tau);
    let gains = classic_pid(&ultimate, cp.derivative_filter_ratio);

    let ip = &setup.params.identification;
    let chain = setup.chain();
    let pid = DfmController::pid(gains, cp.sample_time, chain.max_force(), setup.model.travel);
    let ff =
        InverseModelFeedforward::new(sweep.fit, cp.loop_delay_samples as usize, cp.sample_time);
    let pair = |spec: ScanSpec, what: &str, stream: u64| -> Result<ScanPair, DfmError> {
        let rec = receptance_of(&sweep.fit, spec.frequency);
        Ok(ScanPair {
            spec,
            zn_pid: run_scan(
                setup,
                pid.clone(),
                spec,
                rec,
                &format!("{what}, ZN-PID"),
                stream,
            )?,
            zn_pid_ff: run_scan(
                setup,
                pid.clone().with_feedforward(ff),
                spec,
                rec,
                &format!("{what}, ZN-PID + feedforward"),
                stream,
            )?,
        })
    };
    let slow = pair(
        ScanSpec {
            amplitude: ip.scan_slow_amplitude,
            frequency: ip.scan_slow_frequency,
        },
        "Fig. 11 scan",
        6,
    )?;
    let fast = pair(
        ScanSpec {
            amplitude: ip.scan_fast_amplitude,
            frequency: ip.scan_fast_frequency,
        },
        "Fig. 12 scan",
        7,
    )?;
    Ok(DfmReport {
        truth,
        static_test: st,
        decay_open,
        decay_driven,
        sweep,
        ultimate,
        ultimate_analytic,
        ultimate_one_mass,
        gains,
        slow,
        fast,
    })
}

/// The report as reproduction rows (display units: N/mm, µm, mm, Hz, rad/s; damping ratios
/// in % so that the text table shows their third digit).
pub fn rows(setup: &DfmSetup, r: &DfmReport) -> Vec<Row> {
    let m = &setup.model;
    let mut v = Vec::new();
    let n = |x: f64| Some(x);
    let t1 = "Table 1";
    let nominal_l = m.inner.length;
    v.push(Row::new(
        t1,
        "k of one parallelogram, 24EI/L³ (L 100 mm, E 130 GPa)",
        "N/mm",
        [n(PAPER_THEORY_N_PER_MM), None, None],
        n(m.inner.beams * m.inner.beam_stiffness_at(nominal_l) / 1e3),
        "derived: the paper's 0.65 is one two-beam parallelogram",
    ));
    v.push(Row::new(
        t1,
        "k of the DFM, paper Eq. (1) 12EI/L³ (L 100 mm)",
        "N/mm",
        [n(PAPER_THEORY_N_PER_MM), None, None],
        n(m.inner.beam_stiffness_at(nominal_l) / 1e3),
        "derived: two parallelograms in series halve it",
    ));
    v.push(Row::new(
        t1,
        &format!(
            "k of the DFM as built, 12EI/L_f³ (L_f {:.2} mm)",
            m.inner.free_length() * 1e3
        ),
        "N/mm",
        [None, None, n(TABLE1.iter().map(|x| x.1).sum::<f64>() / 4.0)],
        n(m.static_stiffness() / 1e3),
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
                [n(PAPER_THEORY_N_PER_MM), None, n(kexp)],
                n(k),
                "prediction: simulated test through DAC (16 bit) and encoder",
            ));
            v.push(Row::new(
                t1,
                &format!("error at F = {f:+} N, (0.65 − k)/k"),
                "%",
                [None, None, n(errp)],
                n((PAPER_THEORY_N_PER_MM - k) / k * 100.0),
                "derived: relative to the test value, as the paper",
            ));
        }
    }
    v.push(Row::new(
        t1,
        "slope of F(δ), forward (0, +2.5, +5 N)",
        "N/mm",
        [None, None, None],
        n(r.static_test.forward_slope / 1e3),
        "prediction: Fig. 7 forward branch",
    ));
    v.push(Row::new(
        t1,
        "slope of F(δ), reverse (0, −2.5, −5 N)",
        "N/mm",
        [None, None, None],
        n(r.static_test.reverse_slope / 1e3),
        "prediction: Fig. 7 reverse branch",
    ));
    let half = m.travel / 2.0;
    v.push(Row::new(
        "Design",
        "beam stress at ±10 mm stroke, 3Etδ_b/L_f²",
        "N/mm²",
        [None, n(268.0), None],
        n(m.inner.max_stress(half) / 1e6),
        "prediction: beam theory; the paper's FEA 268 is not reproducible",
    ));
    v.push(Row::new(
        "Design",
        "deflection at 1 N",
        "mm",
        [None, n(9.968), None],
        n(1.0 / m.static_stiffness() * 1e3),
        "derived: the design text's \"1 N → ~10 mm\" contradicts Table 1",
    ));

    let f8 = "Fig. 8";
    let d = &r.decay_open;
    v.push(Row::new(
        f8,
        "log decrement δ, coil open",
        "-",
        [None, None, n(PAPER_DECREMENT)],
        n(d.decrement),
        &format!(
            "calibrated ζ_mech; δ recovered from {} simulated peaks",
            d.n_periods + 1
        ),
    ));
    v.push(Row::new(
        f8,
        "ξ = δ/√(4π²+δ²), coil open",
        "%",
        [None, None, n(100.0 * PAPER_XI)],
        n(100.0 * d.zeta),
        "derived: exact viscous formula",
    ));
    v.push(Row::new(
        f8,
        "ξ = δ/√(4π²−δ²) (as printed)",
        "%",
        [None, None, n(100.0 * PAPER_XI)],
        n(100.0 * d.zeta_as_printed),
        "derived: the paper's sign slip",
    ));
    let zg = PAPER_G.0 / (2.0 * PAPER_G.1.sqrt());
    v.push(Row::new(
        f8,
        "ζ from decay, amplifier driving 0 A",
        "%",
        [n(100.0 * zg), None, None],
        n(100.0 * r.decay_driven.zeta),
        "prediction: back-EMF damping via R_out; paper calc = ζ of G(s)",
    ));

    let f9 = "Fig. 9 G(s)";
    let s = &r.sweep;
    v.push(Row::new(
        f9,
        "ω_n = √a₀",
        "rad/s",
        [None, None, n(PAPER_PEAK_RAD_S)],
        n(s.fit.omega_n()),
        "calibrated head mass; recovered by the sweep fit",
    ));
    v.push(Row::new(
        f9,
        "ζ = a₁/(2√a₀)",
        "%",
        [n(100.0 * zg), None, None],
        n(100.0 * s.fit.zeta()),
        "calibrated R_out; recovered by the sweep fit",
    ));
    v.push(Row::new(
        f9,
        "a₁",
        "1/s",
        [None, None, n(PAPER_G.0)],
        n(s.fit.a1),
        "recovered by the sweep fit",
    ));
    v.push(Row::new(
        f9,
        "a₀",
        "1/s²",
        [None, None, n(PAPER_G.1)],
        n(s.fit.a0),
        "recovered by the sweep fit",
    ));
    v.push(Row::new(
        f9,
        "b (numerator, N → m)",
        "1/kg",
        [None, None, n(1.0)],
        n(s.fit.b),
        "derived: 1/m_eff; the paper's fit fixed b = 1",
    ));
    v.push(Row::new(
        f9,
        "k implied by G, a₀/b",
        "N/mm",
        [None, None, n(PAPER_G.1 / 1e3)],
        n(s.fit.a0 / s.fit.b / 1e3),
        "derived: 7.6 % soft in the paper only via b = 1",
    ));
    v.push(Row::new(
        f9,
        "ζ from the log grid only (no refined points)",
        "%",
        [n(100.0 * zg), None, None],
        n(100.0 * s.fit_coarse.zeta()),
        "derived: sparse points do not bias a noise-free fit",
    ));
    v.push(Row::new(
        f9,
        "secondary-stage mode f₂",
        "Hz",
        [None, None, None],
        n(r.truth.omega_driven[1] / (2.0 * std::f64::consts::PI)),
        "prediction: in the 1–70 Hz band (model truth)",
    ));
    v.push(Row::new(
        f9,
        "sweep force amplitude",
        "N",
        [n(0.08 * setup.chain().force_per_gui_volt()), None, None],
        n(setup.params.identification.sweep_force_amplitude),
        "§4(g)3: 0.08 GUI V × 1378 N/V = 110 N; we read 0.08 N",
    ));
    v.push(Row::new(
        f9,
        "sweep peak displacement",
        "mm",
        [None, None, None],
        n(s.peak_displacement * 1e3),
        "prediction: within the ±10 mm travel",
    ));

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
        n(r.ultimate.ku),
        &format!("prediction: {delay_note}"),
    ));
    v.push(Row::new(
        zn,
        "T_u, simulated P-loop",
        "s",
        [None, None, None],
        n(r.ultimate.tu),
        "prediction",
    ));
    if let Some((ku, tu)) = r.ultimate_analytic {
        v.push(Row::new(
            zn,
            "K_u, continuous 2-mass model + delay",
            "N/m",
            [None, None, None],
            n(ku),
            &format!("derived: T_u {tu:.4} s; checks the search"),
        ));
    }
    if let Some((ku, tu)) = r.ultimate_one_mass {
        v.push(Row::new(
            zn,
            "K_u if the secondary stage were rigid (1 mass)",
            "N/m",
            [None, None, None],
            n(ku),
            &format!("derived: T_u {tu:.4} s; docs/papers.md §4(f) 1.56e4"),
        ));
    }
    v.push(Row::new(
        zn,
        "K_p = 0.6 K_u",
        "N/m",
        [None, None, None],
        n(r.gains.kp),
        "derived: classic ZN",
    ));
    v.push(Row::new(
        zn,
        "K_i = K_p/(T_u/2)",
        "N/(m·s)",
        [None, None, None],
        n(r.gains.ki),
        "derived: classic ZN",
    ));
    v.push(Row::new(
        zn,
        "K_d = K_p·T_u/8",
        "N·s/m",
        [None, None, None],
        n(r.gains.kd),
        &format!("derived: filter T_d/{}", cp.derivative_filter_ratio),
    ));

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
                [None, None, n(claim)],
                n(res.max_error * 1e6),
                "prediction: true position, steady periods",
            ));
            v.push(Row::new(
                fig,
                &format!("max abs(r − y_enc), {lbl}, {ctrl}"),
                "µm",
                [None, None, n(claim)],
                n(res.max_error_measured * 1e6),
                "prediction: encoder reading",
            ));
        }
        v.push(Row::new(
            fig,
            &format!("peak VCM current, {lbl}, ZN-PID + ff"),
            "A",
            [None, None, None],
            n(p.zn_pid_ff.peak_current),
            &format!("prediction: limit {} A", setup.chain().current_limit),
        ));
    }
    v
}
