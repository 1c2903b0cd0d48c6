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
use super::fine_feed::{
    run_fine_feed, Correction, ErrorMap, FineFeedBlocks, FineFeedConfig, FineFeedRun,
};
use super::identification::{identify, Identification, Staircase};
use super::influence::InfluenceFactors;
use super::leg_control::LegLoopMode;
use super::plucker::{from_mm_moments, PAPER_RD_28_MM};
use super::prediction::{run_prediction_test, PredictionTest};
use super::rtr_real::{compare, fit_extensions, paper_rtr_real, ExtensionFit, MatrixComparison};
use super::setup::{HexapodSetup, ValveLoop};
use super::valve::{
    fit_step_least_squares, step_metrics, SecondOrderLink, StepMetrics, PAPER_STEP,
};
use super::HexapodError;
use crate::metrics::roundness::{harmonic, roundness, Roundness};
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
    let (rd, rm) = (setup.rd(), setup.rm());
    let mech = setup.model.mechanics(&setup.model.geometry)?;
    let welded_influence = InfluenceFactors::from_matrix(&mech.influence_matrix()?)?;
    let natural_frequencies = mech.natural_frequencies()?;
    let valve = valve_and_loop(setup)?;
    let rig = identification_and_prediction(setup, &rm)?;
    // The paper's own matrix (30).
    let paper30 = compare(&paper_rtr_real(), &setup.rtr()?);
    let extensions = fit_extensions(&setup.model.geometry, &paper_rtr_real())?;
    let accuracy = static_accuracy(setup, &rig.pose_to_legs)?;
    let milling = milling(setup, &rig.pose_to_legs, valve.fast.0)?;
    Ok(HexapodReport {
        rd,
        rd_max_rel: rd_max_rel(&rd),
        rm,
        rtr_nominal: setup.rtr()?,
        kp_eq1: setup.model.cylinders[0].transfer_factor(),
        welded_influence,
        natural_frequencies,
        step_phi0: valve.step_phi0,
        link: valve.link,
        step_w1: valve.step_w1,
        w1_rms: valve.w1_rms,
        link_ls: valve.link_ls,
        margins: valve.margins,
        w_max: valve.w_max,
        fast: valve.fast,
        identification: rig.identification,
        rtr_true: rig.rtr_true,
        prediction: rig.prediction,
        paper30,
        extensions,
        accuracy,
        milling: milling.runs,
        ideal_floor_m: milling.ideal_floor_m,
        distortion: milling.distortion,
        distortion_harmonic: milling.distortion_harmonic,
    })
}

/// Largest relative difference of R_d from the paper's matrix (28), per row's largest entry.
fn rd_max_rel(rd: &Matrix6<f64>) -> f64 {
    let paper_rd = from_mm_moments(&PAPER_RD_28_MM);
    (0..6)
        .flat_map(|i| (0..6).map(move |j| (i, j)))
        .map(|(i, j)| (rd[(i, j)] - paper_rd[(i, j)]).abs() / paper_rd.row(i).abs().max())
        .fold(0.0, f64::max)
}

/// The valve step and leg loop results (the report's fields of the same names).
struct ValveResults {
    step_phi0: StepMetrics,
    link: SecondOrderLink,
    step_w1: StepMetrics,
    w1_rms: f64,
    link_ls: (SecondOrderLink, f64),
    margins: (f64, f64),
    w_max: f64,
    fast: (ValveLoop, f64),
}

/// The valve (Figs. 12–13): W1 against the paper's step Φ0, the bare least-squares step fit,
/// the paper's leg-loop margins and w_max, and the faster valve loop.
fn valve_and_loop(setup: &HexapodSetup) -> Result<ValveResults, HexapodError> {
    let p = &setup.params;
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
    Ok(ValveResults {
        step_phi0: step_metrics(&t, &phi),
        link,
        step_w1: step_metrics(&t, &w1),
        w1_rms,
        link_ls,
        margins,
        w_max,
        fast: (fast, fast_wmax),
    })
}

/// What the simulated rig gave: identification, prediction test, its true R_tr, and the
/// pose → leg map from the identified R_tr.
struct RigResults {
    identification: Identification,
    prediction: PredictionTest,
    rtr_true: Matrix6<f64>,
    pose_to_legs: Matrix6<f64>,
}

/// Identification and prediction (Figs. 15–16) on one simulated rig.
fn identification_and_prediction(
    setup: &HexapodSetup,
    rm: &Matrix6<f64>,
) -> Result<RigResults, HexapodError> {
    let i = &setup.params.identification;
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
    Ok(RigResults {
        identification,
        prediction,
        rtr_true,
        pose_to_legs,
    })
}

/// Static accuracy at a few poses of a few µm.
fn static_accuracy(
    setup: &HexapodSetup,
    pose_to_legs: &Matrix6<f64>,
) -> Result<Accuracy, HexapodError> {
    let um = 1e-6;
    let targets = [
        Vector6::new(5.0 * um, 0.0, 0.0, 0.0, 0.0, 0.0),
        Vector6::new(0.0, 5.0 * um, 0.0, 0.0, 0.0, 0.0),
        Vector6::new(0.0, 0.0, 5.0 * um, 0.0, 0.0, 0.0),
        Vector6::new(-4.0 * um, -4.0 * um, 0.0, 0.0, 0.0, 0.0),
        Vector6::new(3.0 * um, -4.0 * um, 2.0 * um, 0.0, 0.0, 0.0),
        Vector6::zeros(),
    ];
    let average_s = setup.params.identification.average_s;
    positioning_accuracy(setup, pose_to_legs, &targets, 10.0, average_s, 2)
}

/// The milling runs and what is read off them (the report's fields of the same names).
struct MillingResults {
    runs: Vec<MillingRun>,
    ideal_floor_m: f64,
    distortion: EllipticalDistortion,
    distortion_harmonic: (f64, f64),
}

/// One milling run's correction, valve loop, whether the legs feed forward, and distortion.
type Plan = (Correction, ValveLoop, bool, Option<EllipticalDistortion>);

/// Milling (Figs. 17–18): the runs of [`RUNS`] on one programmed circle.
fn milling(
    setup: &HexapodSetup,
    pose_to_legs: &Matrix6<f64>,
    fast: ValveLoop,
) -> Result<MillingResults, HexapodError> {
    let (p, f, dt) = (&setup.params, &setup.params.fine_feed, setup.dt_s());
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
    let plan: [Plan; 6] = [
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
    let mut out = MillingResults {
        runs: Vec::with_capacity(RUNS.len()),
        ideal_floor_m: 0.0,
        distortion,
        distortion_harmonic: (0.0, 0.0),
    };
    for (k, (plan, name)) in plan.into_iter().zip(RUNS).enumerate() {
        let dist = plan.3;
        let run = cut(setup, pose_to_legs, &path, plan, k, steps)?;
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
            out.ideal_floor_m =
                roundness(&ideal, f.roundness_bins, Some(f.roundness_cutoff_upr))?.peak_to_valley_m;
        }
        if dist.is_some() {
            out.distortion_harmonic = harmonic(&r.profile, 2);
        }
        out.runs.push(MillingRun {
            name,
            roundness: r,
            unfiltered_m,
            travel_events: run.travel_events.len(),
            pressure_range_pa: run.pressure_range_pa,
            max_demand_pa: run.max_demand_pa,
        });
    }
    Ok(out)
}

/// Cut the program once as run `k` of [`RUNS`] (its plant's noise stream is 10 + k).
fn cut(
    setup: &HexapodSetup,
    pose_to_legs: &Matrix6<f64>,
    path: &ProgrammedPath,
    (correction, lp, ff, dist): Plan,
    k: usize,
    steps: usize,
) -> Result<FineFeedRun, HexapodError> {
    let (p, f, dt) = (&setup.params, &setup.params.fine_feed, setup.dt_s());
    let mut plant = setup.plant_with(&lp, 10 + k as u64)?;
    let mut legs = setup.leg_controller(LegLoopMode::Closed, &lp, ff);
    // Every run cuts the same program on the same machine: the coarse axis' own noise
    // stream 0 (the calibration pass in `milling` used stream 1).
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
    run_fine_feed(
        FineFeedBlocks {
            plant: &mut plant,
            legs: &mut legs,
            driver: &setup.driver,
            cnc: &mut cnc,
            pose_to_legs: *pose_to_legs,
            leg: &p.valve_driver.leg,
            p_max_pa: setup.p_max_pa(),
        },
        &cfg,
        steps,
    )
}
