//! `flexstage reproduce hexapod_6dof`: the paper's numbers beside ours.
//!
//! Order, as on the rig: kinematics (28)/(29) from the URDF → welded-leg mechanics (K,
//! natural frequencies) → valve step fit and leg-loop design (Figs. 12–13) → single-leg
//! identification on the simulated platform (Eqs. 19–22, Fig. 15) → prediction test (Fig. 16)
//! → the paper's own matrix (30) and the extensions that explain it → static accuracy → the
//! milling application (Figs. 17–18) without and with correction, and how far a better valve
//! loop and feedforward of the programmed path get. Each experiment draws its own noise
//! stream, so the report is deterministic.

use std::f64::consts::PI;

use nalgebra::{Matrix6, Vector3, Vector6};

use super::accuracy::{positioning_accuracy, Accuracy};
use super::cnc::CncCoarseAxis;
use super::fine_feed::{run_fine_feed, Correction, ErrorMap, FineFeedBlocks, FineFeedConfig};
use super::identification::{identify, Identification, Staircase};
use super::influence::{InfluenceFactors, PAPER_FE};
use super::leg_control::LegLoopMode;
use super::plucker::{from_mm_moments, PAPER_RD_28_MM};
use super::prediction::{run_prediction_test, PredictionTest};
use super::probes::PAPER_RM_29_PRINTED_MM;
use super::rtr_real::{compare, fit_extensions, paper_rtr_real, ExtensionFit, MatrixComparison};
use super::setup::{HexapodSetup, ValveLoop};
use super::valve::{
    fit_step_least_squares, s_min_m, s_min_paper_mm, step_metrics, SecondOrderLink, StepMetrics,
    PAPER_STEP,
};
use super::HexapodError;
use crate::actuator::hydraulic_leg::PA_PER_BAR;
use crate::metrics::roundness::{harmonic, roundness, Roundness};
use crate::reproduce::Row;
use crate::trajectory::ellipse::{EllipticalDistortion, ProgrammedPath};
use crate::trajectory::Trajectory;

/// The paper's out-of-roundness without / with correction (Fig. 18, Talyrond) [µm].
pub const PAPER_ROUNDNESS_UM: (f64, f64) = (14.25, 8.55);
/// The paper's prediction-deviation band (Fig. 16) [%].
pub const PAPER_PREDICTION_BAND_PCT: (f64, f64) = (0.68, 2.79);
/// Fig. 15: probe readings per elongation of leg 5 for probes 1–4 (column 5 of (30)).
pub const PAPER_FIG15_COLUMN5: [f64; 4] = [-0.1182, -0.2265, 0.1789, 0.3734];

/// One milling run and its roundness.
#[derive(Debug, Clone, PartialEq)]
pub struct MillingRun {
    /// Which run.
    pub name: &'static str,
    /// Roundness with the 1–50 UPR filter.
    pub roundness: Roundness,
    /// Unfiltered RONt [m].
    pub unfiltered_m: f64,
    /// Onsets of leg-travel violations.
    pub travel_events: usize,
    /// Lowest and highest leg pressure [Pa].
    pub pressure_range_pa: (f64, f64),
    /// Highest valve demand [Pa].
    pub max_demand_pa: f64,
}

/// Everything the reproduction produced.
#[derive(Debug, Clone, PartialEq)]
pub struct HexapodReport {
    /// R_d from the URDF.
    pub rd: Matrix6<f64>,
    /// Largest relative difference of R_d from matrix (28), per row's largest entry [-].
    pub rd_max_rel: f64,
    /// R_m from the URDF.
    pub rm: Matrix6<f64>,
    /// Nominal R_tr.
    pub rtr_nominal: Matrix6<f64>,
    /// k_p of Eq. 1 from the URDF's cylinder [m/Pa].
    pub kp_eq1: f64,
    /// The welded-leg model's influence factors and its spread from Eq. 17's pattern.
    pub welded_influence: (InfluenceFactors, f64),
    /// Natural frequencies of the nominal platform [rad/s].
    pub natural_frequencies: Vec<f64>,
    /// The paper's step Φ0.
    pub step_phi0: StepMetrics,
    /// Our W1 (pole fit) and its step.
    pub link: SecondOrderLink,
    /// W1's step metrics.
    pub step_w1: StepMetrics,
    /// RMS of W1's step against Φ0 [-].
    pub w1_rms: f64,
    /// The bare least-squares step fit and its RMS.
    pub link_ls: (SecondOrderLink, f64),
    /// Leg-loop crossover [rad/s] and phase margin [deg].
    pub margins: (f64, f64),
    /// w_max of the paper's loop [rad/s].
    pub w_max: f64,
    /// The faster valve loop and its w_max [rad/s].
    pub fast: (ValveLoop, f64),
    /// Single-leg identification on the simulator.
    pub identification: Identification,
    /// The simulator's true R_tr.
    pub rtr_true: Matrix6<f64>,
    /// Prediction test (Fig. 16).
    pub prediction: PredictionTest,
    /// Matrix (30) against nominal.
    pub paper30: MatrixComparison,
    /// Extensions fitted to (30), best first.
    pub extensions: Vec<ExtensionFit>,
    /// Static accuracy.
    pub accuracy: Accuracy,
    /// Milling runs: off, paper, better valve, feedforward, both, paper with distortion.
    pub milling: Vec<MillingRun>,
    /// Out-of-roundness an ideal fine stage fed by the measured error would leave [m].
    pub ideal_floor_m: f64,
    /// Programmed distortion.
    pub distortion: EllipticalDistortion,
    /// Harmonic 2 (amplitude [m], phase [rad]) of the distorted cut.
    pub distortion_harmonic: (f64, f64),
}

impl HexapodReport {
    /// The milling run called `name`.
    pub fn milling(&self, name: &str) -> Option<&MillingRun> {
        self.milling.iter().find(|m| m.name == name)
    }
}

/// Names of the milling runs.
pub const RUNS: [&str; 6] = [
    "no correction",
    "paper correction",
    "better valve loop",
    "program feedforward",
    "feedforward + better valve",
    "paper correction + distortion",
];

/// Run everything.
pub fn run(setup: &HexapodSetup) -> Result<HexapodReport, HexapodError> {
    let p = &setup.params;
    let (rd, rm) = (setup.rd(), setup.rm());
    let paper_rd = from_mm_moments(&PAPER_RD_28_MM);
    let rd_max_rel = (0..6)
        .flat_map(|i| (0..6).map(move |j| (i, j)))
        .map(|(i, j)| (rd[(i, j)] - paper_rd[(i, j)]).abs() / paper_rd.row(i).abs().max())
        .fold(0.0, f64::max);
    let mech = setup.model.mechanics(&setup.model.geometry)?;
    let welded_influence = InfluenceFactors::from_matrix(&mech.influence_matrix()?)?;
    let natural_frequencies = mech.natural_frequencies()?;

    // Valve (Figs. 12–13).
    let dt_fit = 1e-3;
    let t: Vec<f64> = (0..=3000).map(|k| k as f64 * dt_fit).collect();
    let phi: Vec<f64> = t.iter().map(|&x| PAPER_STEP.phi0(x)).collect();
    let link = setup.paper_loop.link;
    let w1: Vec<f64> = t.iter().map(|&x| link.step(x)).collect();
    let w1_rms = (w1
        .iter()
        .zip(&phi)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        / t.len() as f64)
        .sqrt();
    let (t2, phi2) = (&t[..=2000], &phi[..=2000]);
    let link_ls = fit_step_least_squares(t2, phi2, SecondOrderLink::from_modal(10.0, 0.5)?)?;
    let margins = setup
        .paper_loop
        .design
        .crossover_and_margin(&link, setup.dt_s())?;
    let w_max = setup.paper_loop.design.omega_max(
        &link,
        setup.dt_s(),
        p.controller.w_max_tracking_error,
    )?;
    let fast = setup.faster_loop(p.fine_feed.better_valve_speedup)?;
    let fast_wmax =
        fast.design
            .omega_max(&fast.link, setup.dt_s(), p.controller.w_max_tracking_error)?;

    // Identification and prediction (Figs. 15–16) on one simulated rig.
    let i = &p.identification;
    let mut plant = setup.plant(1)?;
    let stairs =
        Staircase::up_and_down(i.max_pressure_pa, i.levels, i.ramp_s, i.hold_s, i.average_s);
    let identification = identify(&mut plant, &setup.driver, &stairs)?;
    let prediction = run_prediction_test(
        &mut plant,
        &setup.driver,
        &identification,
        &setup.model.geometry,
        &i.prediction_pressures_pa,
        i.ramp_s,
        i.hold_s,
        i.average_s,
        i.prediction_min_share,
    )?;
    let rtr_true = plant.truth().rtr;
    let pose_to_legs = identification
        .rtr
        .try_inverse()
        .ok_or_else(|| HexapodError::Singular {
            what: "identified R_tr,real".into(),
        })?
        * rm;

    // The paper's own matrix (30).
    let paper30 = compare(&paper_rtr_real(), &setup.rtr()?);
    let extensions = fit_extensions(&setup.model.geometry, &paper_rtr_real())?;

    // Static accuracy.
    let um = 1e-6;
    let targets = [
        Vector6::new(5.0 * um, 0.0, 0.0, 0.0, 0.0, 0.0),
        Vector6::new(0.0, 5.0 * um, 0.0, 0.0, 0.0, 0.0),
        Vector6::new(0.0, 0.0, 5.0 * um, 0.0, 0.0, 0.0),
        Vector6::new(-4.0 * um, -4.0 * um, 0.0, 0.0, 0.0, 0.0),
        Vector6::new(3.0 * um, -4.0 * um, 2.0 * um, 0.0, 0.0, 0.0),
        Vector6::zeros(),
    ];
    let accuracy = positioning_accuracy(setup, &pose_to_legs, &targets, 10.0, i.average_s, 2)?;

    // Milling (Figs. 17–18).
    let f = &p.fine_feed;
    let dt = setup.dt_s();
    let path = ProgrammedPath::circle(
        [0.0; 3],
        f.radius_m,
        f.feed_m_per_s,
        f.start_angle_rad,
        f.lead_in_revolutions + 1.0,
    )?;
    let steps = (path.duration_s() / dt).ceil() as usize;
    let t0 = f.lead_in_revolutions * 2.0 * PI * f.radius_m / f.feed_m_per_s;
    let latency = (p.cnc.latency_s / dt).round() as usize;
    let mut calibration_pass = CncCoarseAxis::new(path.clone(), &p.cnc, dt, 1)?;
    let map = ErrorMap::learn(
        &mut calibration_pass,
        steps,
        latency,
        dt,
        f.feedforward_smoothing_s,
    );
    let distortion =
        EllipticalDistortion::new(f.radius_m, f.distortion_delta, f.distortion_phi0_rad)?;
    let paper_loop = setup.paper_loop;
    let plan: [(Correction, ValveLoop, bool, Option<EllipticalDistortion>); 6] = [
        (Correction::Off, paper_loop, false, None),
        (Correction::MeasuredError, paper_loop, false, None),
        (Correction::MeasuredError, fast, false, None),
        (
            Correction::ProgramFeedforward(map.clone()),
            paper_loop,
            true,
            None,
        ),
        (Correction::ProgramFeedforward(map), fast, true, None),
        (
            Correction::MeasuredError,
            paper_loop,
            false,
            Some(distortion),
        ),
    ];
    let mut milling = Vec::with_capacity(RUNS.len());
    let mut ideal_floor_m = 0.0;
    let mut distortion_harmonic = (0.0, 0.0);
    for (k, ((correction, lp, ff, dist), name)) in plan.into_iter().zip(RUNS).enumerate() {
        let mut plant = setup.plant_with(&lp, 10 + k as u64)?;
        let mut legs = setup.leg_controller(LegLoopMode::Closed, &lp, ff);
        // Every run cuts the same program on the same machine: the coarse axis' own noise
        // stream 0 (the calibration pass above used stream 1).
        let mut cnc = CncCoarseAxis::new(path.clone(), &p.cnc, dt, 0)?;
        let cfg = FineFeedConfig {
            correction,
            distortion: dist,
            centre: [0.0, 0.0],
            workpiece_point: Vector3::from(f.workpiece_point_m),
            warmup_s: f.warmup_s,
            bias_pressure_pa: p.controller.bias_pressure_pa,
            travel_margin_pa: p.controller.travel_margin_pa,
            record_every: f.record_every,
        };
        let run = run_fine_feed(
            FineFeedBlocks {
                plant: &mut plant,
                legs: &mut legs,
                driver: &setup.driver,
                cnc: &mut cnc,
                pose_to_legs,
                leg: &p.valve_driver.leg,
                p_max_pa: setup.p_max_pa(),
            },
            &cfg,
            steps,
        )?;
        let pts = run.cut_xy(t0, f64::INFINITY);
        let r = roundness(&pts, f.roundness_bins, Some(f.roundness_cutoff_upr))?;
        let unfiltered_m = roundness(&pts, f.roundness_bins, None)?.peak_to_valley_m;
        if k == 0 {
            // What a fine stage that moved exactly by the measured error would leave.
            let ideal: Vec<[f64; 2]> = run
                .samples
                .iter()
                .filter(|s| s.t_s >= t0)
                .map(|s| {
                    std::array::from_fn(|a| s.programmed[a] + s.error[a] - s.measured_error[a])
                })
                .collect();
            ideal_floor_m =
                roundness(&ideal, f.roundness_bins, Some(f.roundness_cutoff_upr))?.peak_to_valley_m;
        }
        if dist.is_some() {
            distortion_harmonic = harmonic(&r.profile, 2);
        }
        milling.push(MillingRun {
            name,
            roundness: r,
            unfiltered_m,
            travel_events: run.travel_events.len(),
            pressure_range_pa: run.pressure_range_pa,
            max_demand_pa: run.max_demand_pa,
        });
    }
    Ok(HexapodReport {
        rd,
        rd_max_rel,
        rm,
        rtr_nominal: setup.rtr()?,
        kp_eq1: setup.model.cylinders[0].transfer_factor(),
        welded_influence,
        natural_frequencies,
        step_phi0: step_metrics(&t, &phi),
        link,
        step_w1: step_metrics(&t, &w1),
        w1_rms,
        link_ls,
        margins,
        w_max,
        fast: (fast, fast_wmax),
        identification,
        rtr_true,
        prediction,
        paper30,
        extensions,
        accuracy,
        milling,
        ideal_floor_m,
        distortion,
        distortion_harmonic,
    })
}

/// The report as reproduction rows (display units: mm, µm, µm/bar, rad/s, %, deg).
pub fn rows(setup: &HexapodSetup, r: &HexapodReport) -> Vec<Row> {
    let mut v = Vec::new();
    let mut row = |t: &str, q: &str, u: &str, paper: [Option<f64>; 3], ours: f64, note: &str| {
        v.push(Row::new(t, q, u, paper, Some(ours), note));
    };
    let calc = |x: f64| [Some(x), None, None];
    let sim = |x: f64| [None, Some(x), None];
    let test = |x: f64| [None, None, Some(x)];
    let none = [None, None, None];
    let um_bar = 1e6 * PA_PER_BAR;

    // Kinematics.
    row(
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
        row(
            "(28) R_d",
            name,
            unit,
            calc(PAPER_RD_28_MM[i][j]),
            r.rd[(i, j)] * scale,
            "derived from the URDF (Table 1)",
        );
    }
    row(
        "(28) R_d",
        "largest relative deviation, 36 entries",
        "%",
        none,
        100.0 * r.rd_max_rel,
        "derived; issue asks ≤ 0.01 %",
    );
    row(
        "(29) R_m",
        "M_z1",
        "mm",
        calc(PAPER_RM_29_PRINTED_MM[0][5]),
        r.rm[(0, 5)] * 1e3,
        "derived from the URDF (Table 2)",
    );
    row(
        "(29) R_m",
        "M_x4 (printed 47.6313)",
        "mm",
        calc(PAPER_RM_29_PRINTED_MM[3][3]),
        r.rm[(3, 3)] * 1e3,
        "derived: Table 2 gives Y4 = −72.387 (misprint)",
    );
    row(
        "(14) R_tr",
        "probe 5 / leg 1 (nominal)",
        "µm/µm",
        none,
        r.rtr_nominal[(4, 0)],
        "derived: R_m·R_d⁻¹",
    );
    row(
        "(14) R_tr",
        "vertical-probe row sum (≈ 1/a_z)",
        "µm/µm",
        none,
        r.rtr_nominal.row(4).sum(),
        "derived: pure heave check",
    );

    // Eq. 1 and the legs.
    row(
        "Eq. 1",
        "k_p from l_p, D_out, D_in, E",
        "µm/bar",
        [Some(0.09187), None, Some(0.1430)],
        r.kp_eq1 * um_bar,
        "derived: E = 210 GPa gives 0.0923; the paper's 0.09187 needs 211 GPa",
    );
    let l1 = &r.identification.legs[0];
    row(
        "Sec. 6",
        "leg 1 rising slope",
        "µm/bar",
        [Some(0.09187), None, Some(0.1430)],
        l1.rising.slope * um_bar,
        "prediction: nominal model; the 1.56× test slope is left for the discovery issue",
    );
    row(
        "Sec. 6",
        "leg 1 rising intercept",
        "µm",
        test(-0.82),
        l1.rising.intercept * 1e6,
        "calibrated (leg 1's intercept is a model parameter)",
    );
    row(
        "Sec. 6",
        "leg 1 falling slope",
        "µm/bar",
        [Some(0.09187 * (1.0 - 0.0224)), None, Some(0.1398)],
        l1.falling.slope * um_bar,
        "prediction: nominal slope × (1 − 2.24 %)",
    );
    row(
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
    row(
        "Sec. 6",
        "leg linearity, worst correlation r",
        "-",
        test(0.997),
        rmin,
        "prediction: paper ≥ 0.997",
    );

    // Mechanics.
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
        row("Eq. 17", q, "-", sim(paper), ours, note);
    }
    row(
        "Eq. 17",
        "largest deviation from the symmetric pattern",
        "-",
        none,
        spread,
        "derived: welded-leg K has Eq. 17's form",
    );
    let wn = &r.natural_frequencies;
    row(
        "Sec. 5",
        "lowest platform natural frequency",
        "rad/s",
        calc(4e3),
        wn[0],
        "prediction: 15 kg platform on welded legs; paper: 4·10³–14·10³",
    );
    row(
        "Sec. 5",
        "highest platform natural frequency",
        "rad/s",
        calc(14e3),
        wn[5],
        "prediction",
    );

    // Valve and loop.
    row(
        "Fig. 12",
        "step overshoot (fit formula Φ0)",
        "%",
        [Some(23.85), None, Some(20.0)],
        100.0 * r.step_w1.overshoot,
        "prediction: W1 pole fit; Φ0 has a zero W1 lacks",
    );
    row(
        "Fig. 12",
        "step 2 % settling",
        "s",
        [Some(r.step_phi0.settling_2pct_s), None, Some(1.0)],
        r.step_w1.settling_2pct_s,
        "prediction: W1 pole fit",
    );
    row(
        "Eq. 26",
        "T1 (pole fit of Φ0)",
        "s",
        none,
        r.link.t1_s,
        "calibrated: Prony on Φ0 (docs/papers.md suggests 0.134)",
    );
    row(
        "Eq. 26",
        "T2 (pole fit of Φ0)",
        "s",
        none,
        r.link.t2_s,
        "calibrated: Prony on Φ0 (docs/papers.md suggests 0.144)",
    );
    row(
        "Eq. 26",
        "W1 step vs Φ0, rms",
        "-",
        none,
        r.w1_rms,
        "derived: why a bare W1 cannot match Φ0",
    );
    row(
        "Eq. 26",
        "ω_n of the bare least-squares step fit",
        "rad/s",
        none,
        r.link_ls.0.omega_n(),
        "derived, rejected: 4.6 % overshoot, no 11 rad/s Bode",
    );
    row(
        "Fig. 13",
        "leg loop gain crossover",
        "rad/s",
        calc(11.0),
        r.margins.0,
        "calibrated: PI design",
    );
    row(
        "Fig. 13",
        "phase margin",
        "deg",
        calc(50.0),
        r.margins.1,
        "calibrated: PI design",
    );
    row(
        "Sec. 7",
        "w_max (|S| = 0.5)",
        "rad/s",
        calc(8.0),
        r.w_max,
        "prediction from the leg loop",
    );
    row(
        "Sec. 7",
        "s_min = (π/30)·f/w_max at 100 mm/min, 8 rad/s",
        "mm",
        calc(1.3),
        s_min_paper_mm(100.0, 8.0),
        "derived: 1.309",
    );
    row(
        "Sec. 7",
        "s_min at 100 mm/min with our w_max",
        "mm",
        calc(1.3),
        s_min_m(100e-3 / 60.0, r.w_max) * 1e3,
        "prediction",
    );

    // Identification (Eqs. 19–22).
    let id = &r.identification;
    let err = (id.rtr - r.rtr_true).abs().max();
    let sig = (id.rtr - r.rtr_true).component_div(&id.rtr_std).abs().max();
    row(
        "Eq. 21",
        "identified vs simulator's true R_tr, largest |Δ|",
        "µm/µm",
        none,
        err,
        "derived: noise-limited",
    );
    row(
        "Eq. 21",
        "same, in standard errors of the regression",
        "σ",
        none,
        sig,
        "derived: largest of 36",
    );
    row(
        "Eq. 21",
        "true R_tr vs nominal, largest |Δ| (geometry error, K)",
        "µm/µm",
        none,
        (r.rtr_true - r.rtr_nominal).abs().max(),
        "derived: what identification corrects",
    );
    for (k, paper) in PAPER_FIG15_COLUMN5.iter().enumerate() {
        row(
            "Fig. 15",
            &format!("probe {} per leg-5 elongation", k + 1),
            "µm/µm",
            test(*paper),
            id.rtr[(k, 4)],
            "prediction: nominal-gain simulator (paper's rig: 0.5–0.9× lower)",
        );
    }
    let c = &r.paper30;
    row(
        "(30)",
        "R_tr,real vs nominal: LS gain (rows 1–3, column 5)",
        "-",
        none,
        c.ls_gain,
        "derived from the paper's matrix",
    );
    row(
        "(30)",
        "R_tr,real vs nominal: correlation",
        "-",
        none,
        c.correlation,
        "derived",
    );
    row(
        "(30)",
        "row 1 correlation with nominal",
        "-",
        none,
        c.row_correlation[0],
        "derived",
    );
    for e in &r.extensions {
        let params: Vec<String> = e
            .params
            .iter()
            .map(|(n, v, s)| format!("{n} {v:.3}±{s:.3}"))
            .collect();
        row(
            "(30)",
            &format!("extension \"{}\": rms residual", e.name),
            "µm/µm",
            none,
            e.rms,
            &format!("fit, AIC {:.1}: {}", e.aic, params.join(", ")),
        );
    }

    // Prediction (Fig. 16), accuracy.
    row(
        "Fig. 16",
        "relative deviation, smallest",
        "%",
        test(PAPER_PREDICTION_BAND_PCT.0),
        100.0 * r.prediction.band.0,
        "prediction (valve characteristic calibrated)",
    );
    row(
        "Fig. 16",
        "relative deviation, largest",
        "%",
        test(PAPER_PREDICTION_BAND_PCT.1),
        100.0 * r.prediction.band.1,
        "calibrated: valve characteristic error 0.3 % rms",
    );
    row(
        "Sec. 5",
        "open-loop accuracy",
        "µm",
        test(0.2),
        r.accuracy.open_loop_m * 1e6,
        "prediction: paper \"no better than 0.2\"",
    );
    row(
        "Sec. 8",
        "closed-loop accuracy",
        "µm",
        test(0.1),
        r.accuracy.closed_loop_m * 1e6,
        "prediction: paper \"better than 0.1\"",
    );

    // Milling.
    let get = |n: &str| {
        r.milling(n)
            .map(|m| m.roundness.peak_to_valley_m * 1e6)
            .unwrap_or(f64::NAN)
    };
    row(
        "Fig. 18a",
        "out-of-roundness, no correction",
        "µm",
        test(PAPER_ROUNDNESS_UM.0),
        get(RUNS[0]),
        "calibrated: CNC error amplitudes, 1–50 UPR",
    );
    row(
        "Fig. 18b",
        "out-of-roundness, paper's correction",
        "µm",
        test(PAPER_ROUNDNESS_UM.1),
        get(RUNS[1]),
        "prediction: measured error, paper's valve loop",
    );
    row(
        "beyond",
        "out-of-roundness, 5× valve loop",
        "µm",
        none,
        get(RUNS[2]),
        "prediction: measured error, faster valve",
    );
    row(
        "beyond",
        "out-of-roundness, program feedforward",
        "µm",
        none,
        get(RUNS[3]),
        "prediction: learned map + inverse valve, paper's valve",
    );
    row(
        "beyond",
        "out-of-roundness, feedforward + 5× valve",
        "µm",
        none,
        get(RUNS[4]),
        "prediction",
    );
    row(
        "beyond",
        "floor: ideal stage on the measured error",
        "µm",
        none,
        r.ideal_floor_m * 1e6,
        "derived: scale noise + latency",
    );
    row(
        "beyond",
        "w_max of the 5× valve loop",
        "rad/s",
        none,
        r.fast.1,
        "derived",
    );
    row(
        "Fig. 17",
        "programmed distortion 2·R0·δ",
        "µm",
        none,
        r.distortion.out_of_roundness_m() * 1e6,
        "derived: δ = 1e-4 on R0 = 25 mm",
    );
    row(
        "Fig. 17",
        "distorted cut, out-of-roundness",
        "µm",
        none,
        get(RUNS[5]),
        "prediction: paper's correction + distortion",
    );
    row(
        "Fig. 17",
        "distorted cut, 2-UPR amplitude",
        "µm",
        none,
        r.distortion_harmonic.0 * 1e6,
        "prediction: programmed 2.5",
    );
    let events: usize = r.milling.iter().map(|m| m.travel_events).sum();
    let pmax = r
        .milling
        .iter()
        .map(|m| m.pressure_range_pa.1)
        .fold(0.0, f64::max);
    row(
        "Sec. 7",
        "leg-travel violations in the milling runs",
        "-",
        none,
        events as f64,
        "derived: diagnostics, none expected",
    );
    row(
        "Sec. 2",
        "highest leg pressure in the milling runs",
        "bar",
        none,
        pmax / PA_PER_BAR,
        "derived: the legs' range is 0–250 bar",
    );
    v
}
