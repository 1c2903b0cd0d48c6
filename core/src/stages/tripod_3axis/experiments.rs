//! The paper's tests run on the simulator (paper 001 §5.2–5.3):
//!
//! - [`oma`]: Operational Modal Analysis (Table 3): the APAs held at 0 V (short-circuited
//!   through the amplifier), the platform shaken by a broadband random load, the three
//!   accelerometers recorded, Welch spectra of the DOF accelerations, one peak per DOF.
//! - [`pyramid`]: static positioning on the tanh-step pyramid (Figs. 12/13), open loop with
//!   the feedforward (30) alone or closed loop with/without the compensator; the static error
//!   is the largest |y_ref − y| on each plateau away from the steps (docs/papers.md §2(e)).
//! - [`tracking`]: band-limited random tracking (Figs. 14–16) and the error amplitude over the
//!   reference amplitude per frequency (lock-in at each component of the multisine).
//!
//! Errors are taken on the measured pose (strain gauges + accelerometers, as the paper's
//! dSPACE saw it) and, for the record, on the simulator's truth.

use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use super::electromech::ElectromechModel;
use super::flatness::StateEstimate;
use super::plant::Truth;
use super::random_reference::{BandLimitedRandom, RandomSpec};
use super::reference::{FlatReference, RefSample};
use super::spectrum::{welch, Psd};
use super::{TripodError, TripodSetup};
use crate::stages::dfm_1dof::identify::lock_in;
use crate::trajectory::tanh_steps::TanhSteps;

/// How the loop is closed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoopMode {
    /// Feedforward (30) alone: the open-loop test of Fig. 12.
    Feedforward,
    /// Flatness feedforward + feedback (32–33), with or without the compensator (36–40).
    Closed {
        /// Use the hysteresis compensator.
        compensator: bool,
    },
}

/// One control period as seen by an observer of the loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopSample {
    /// Time [s].
    pub t_s: f64,
    /// Reference.
    pub reference: RefSample,
    /// The fused measurement the controller used.
    pub estimate: StateEstimate,
    /// The simulator's truth at the same instant.
    pub truth: Truth,
    /// Voltages applied over the following period [V].
    pub v: Vector3<f64>,
    /// The demand was clamped.
    pub saturated: bool,
}

/// What a run did overall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopSummary {
    /// Control periods.
    pub steps: usize,
    /// Periods in which a voltage demand was clamped.
    pub saturated_steps: usize,
    /// Lowest applied voltage [V].
    pub v_min: f64,
    /// Highest applied voltage [V].
    pub v_max: f64,
}

/// An external load on the platform as a function of time (F_z, Γx, Γy) [N, N·m, N·m].
pub type Disturbance<'a> = &'a dyn Fn(f64) -> Vector3<f64>;

/// Run the loop on a fresh nominal plant (noise stream `stream`) for `duration_s` [s] with an
/// optional external load, calling `observe` every control period.
pub fn run_loop(
    setup: &TripodSetup,
    reference: &dyn FlatReference,
    mode: LoopMode,
    duration_s: f64,
    stream: u64,
    disturbance: Option<Disturbance>,
    observe: &mut dyn FnMut(&LoopSample),
) -> Result<LoopSummary, TripodError> {
    let dt = setup.params.controller.sample_time_s;
    let mut plant = setup.plant(stream)?;
    let mut fusion = setup.fusion()?;
    let mut ctrl = setup.controller()?;
    let mut comp = setup.compensator();
    let n = (duration_s / dt).round() as usize;
    let mut summary = LoopSummary {
        steps: n,
        saturated_steps: 0,
        v_min: f64::INFINITY,
        v_max: f64::NEG_INFINITY,
    };
    let mut saturated = false;
    for k in 0..n {
        let t = k as f64 * dt;
        let truth = plant.truth();
        let m = plant.measure()?;
        let est = fusion.update(dt, &m.sg, &m.accel);
        let r = reference.sample(t);
        let demand = match mode {
            LoopMode::Feedforward => ctrl.feedforward(&r)?,
            LoopMode::Closed { compensator } => {
                let v1 = ctrl.update(dt, &r, &est, !saturated)?.v1;
                if compensator {
                    comp.update(&v1, &est, &m.sg)
                } else {
                    v1
                }
            }
        };
        let f_ext = disturbance.map(|d| d(t)).unwrap_or_else(Vector3::zeros);
        let rep = plant.step(&demand, &f_ext);
        comp.applied(&rep.v_applied);
        saturated = rep.saturated;
        summary.saturated_steps += rep.saturated as usize;
        summary.v_min = summary.v_min.min(rep.v_applied.min());
        summary.v_max = summary.v_max.max(rep.v_applied.max());
        observe(&LoopSample {
            t_s: t,
            reference: r,
            estimate: est,
            truth,
            v: rep.v_applied,
            saturated: rep.saturated,
        });
    }
    Ok(summary)
}

/// Errors on one plateau of the pyramid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plateau {
    /// Window start [s].
    pub start_s: f64,
    /// Window end [s].
    pub end_s: f64,
    /// Reference in the window [m, rad, rad].
    pub level: Vector3<f64>,
    /// max |y_ref − ŷ| on the measured pose [m, rad, rad].
    pub max_err_measured: Vector3<f64>,
    /// max |y_ref − y| on the true pose [m, rad, rad].
    pub max_err_true: Vector3<f64>,
}

/// A point of the decimated pyramid trace (z only).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TracePoint {
    /// Time [s].
    pub t_s: f64,
    /// Reference z [m].
    pub reference: f64,
    /// Measured z [m].
    pub measured: f64,
    /// True z [m].
    pub truth: f64,
}

/// One pyramid run.
#[derive(Debug, Clone, PartialEq)]
pub struct PyramidRun {
    /// The loop.
    pub mode: LoopMode,
    /// Plateaus in time order.
    pub plateaus: Vec<Plateau>,
    /// Trace every 10 ms.
    pub trace: Vec<TracePoint>,
    /// Loop summary.
    pub summary: LoopSummary,
}

impl PyramidRun {
    /// Largest static error over all plateaus: (z [m], max of θx, θy [rad]).
    pub fn max_static_error(&self, measured: bool) -> (f64, f64) {
        self.plateaus.iter().fold((0.0, 0.0), |(z, r), p| {
            let e = if measured {
                p.max_err_measured
            } else {
                p.max_err_true
            };
            (f64::max(z, e[0]), f64::max(r, e[1].max(e[2])))
        })
    }

    /// Index of the plateau at the top of the pyramid (highest |z|).
    pub fn peak_index(&self) -> usize {
        (0..self.plateaus.len())
            .max_by(|&a, &b| {
                self.plateaus[a].level[0]
                    .abs()
                    .total_cmp(&self.plateaus[b].level[0].abs())
            })
            .unwrap_or(0)
    }

    /// Worst measured z error on the plateaus after the top (the direction reversal) [m].
    pub fn worst_z_after_reversal(&self) -> f64 {
        self.plateaus[self.peak_index() + 1..]
            .iter()
            .map(|p| p.max_err_measured[0])
            .fold(0.0, f64::max)
    }
}

/// The pyramid reference of the params (Eq. 43 steps).
pub fn pyramid_reference(setup: &TripodSetup) -> Result<TanhSteps, TripodError> {
    let e = &setup.params.experiments;
    Ok(TanhSteps::pyramid(
        &e.pyramid_peaks,
        e.pyramid_steps_up as usize,
        e.pyramid_duration_s,
        e.pyramid_lambda_per_s,
    )?)
}

/// The pyramid test in `mode` (Figs. 12/13).
pub fn pyramid(
    setup: &TripodSetup,
    mode: LoopMode,
    stream: u64,
) -> Result<PyramidRun, TripodError> {
    let reference = pyramid_reference(setup)?;
    let windows = reference.plateaus(setup.params.experiments.plateau_guard_s);
    let mut plateaus: Vec<Plateau> = windows
        .iter()
        .map(|&(s, e)| Plateau {
            start_s: s,
            end_s: e,
            level: reference.sample(0.5 * (s + e)).y,
            max_err_measured: Vector3::zeros(),
            max_err_true: Vector3::zeros(),
        })
        .collect();
    let mut trace = Vec::new();
    let mut k = 0usize;
    let summary = run_loop(
        setup,
        &reference,
        mode,
        setup.params.experiments.pyramid_duration_s,
        stream,
        None,
        &mut |s| {
            if k.is_multiple_of(100) {
                trace.push(TracePoint {
                    t_s: s.t_s,
                    reference: s.reference.y[0],
                    measured: s.estimate.x[0],
                    truth: s.truth.x[0],
                });
            }
            k += 1;
            if let Some(p) = plateaus
                .iter_mut()
                .find(|p| s.t_s >= p.start_s && s.t_s <= p.end_s)
            {
                let em = (s.reference.y - s.estimate.x).abs();
                let et = (s.reference.y - s.truth.x).abs();
                p.max_err_measured = p.max_err_measured.sup(&em);
                p.max_err_true = p.max_err_true.sup(&et);
            }
        },
    )?;
    Ok(PyramidRun {
        mode,
        plateaus,
        trace,
        summary,
    })
}

/// Tracking error at one frequency of the random reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingPoint {
    /// Frequency [Hz].
    pub f_hz: f64,
    /// Amplitude of the z reference component [m].
    pub reference_amplitude: f64,
    /// Amplitude of the measured z error at that frequency [m].
    pub error_amplitude: f64,
    /// Their ratio [-].
    pub ratio: f64,
}

/// One tracking run.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackingRun {
    /// With the compensator.
    pub compensator: bool,
    /// Per frequency of the grid.
    pub points: Vec<TrackingPoint>,
    /// RMS of the measured z error over the window [m].
    pub rms_error: f64,
    /// RMS of the z reference over the window [m].
    pub rms_reference: f64,
    /// Loop summary.
    pub summary: LoopSummary,
}

impl TrackingRun {
    /// The point at `f_hz` (nearest grid frequency).
    pub fn at(&self, f_hz: f64) -> Option<&TrackingPoint> {
        self.points
            .iter()
            .min_by(|a, b| (a.f_hz - f_hz).abs().total_cmp(&(b.f_hz - f_hz).abs()))
    }
}

/// The random reference of the params.
pub fn tracking_reference(setup: &TripodSetup) -> Result<BandLimitedRandom, TripodError> {
    let e = &setup.params.experiments;
    BandLimitedRandom::new(&RandomSpec {
        seed: e.tracking_seed,
        f_min_hz: e.tracking_f_min_hz,
        f_max_hz: e.tracking_f_max_hz,
        f_step_hz: e.tracking_f_step_hz,
        rolloff_hz: e.tracking_rolloff_hz,
        rms: e.tracking_rms,
        offset: e.tracking_offset,
        fade_s: e.tracking_fade_s,
        duration_s: e.tracking_settle_s + e.tracking_measure_s,
    })
}

/// Band-limited random tracking in closed loop, with or without the compensator.
pub fn tracking(
    setup: &TripodSetup,
    compensator: bool,
    stream: u64,
) -> Result<TrackingRun, TripodError> {
    let e = &setup.params.experiments;
    let reference = tracking_reference(setup)?;
    let dt = setup.params.controller.sample_time_s;
    let t0 = e.tracking_settle_s;
    let (mut err, mut refz) = (Vec::new(), Vec::new());
    let summary = run_loop(
        setup,
        &reference,
        LoopMode::Closed { compensator },
        e.tracking_settle_s + e.tracking_measure_s,
        stream,
        None,
        &mut |s| {
            if s.t_s >= t0 - 1e-9 {
                err.push(s.reference.y[0] - s.estimate.x[0]);
                refz.push(s.reference.y[0]);
            }
        },
    )?;
    let t_start = (t0 / dt).round() * dt;
    let points = reference
        .frequencies()
        .iter()
        .enumerate()
        .map(|(k, &f)| {
            let a = reference.amplitude(0, k);
            let ek = lock_in(&err, t_start, dt, f).norm();
            TrackingPoint {
                f_hz: f,
                reference_amplitude: a,
                error_amplitude: ek,
                ratio: if a > 0.0 { ek / a } else { f64::NAN },
            }
        })
        .collect();
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    Ok(TrackingRun {
        compensator,
        points,
        rms_error: rms(&err),
        rms_reference: rms(&refz),
        summary,
    })
}

/// Result of the simulated OMA.
#[derive(Debug, Clone, PartialEq)]
pub struct Oma {
    /// Peak frequency of the z, θx, θy acceleration spectra [Hz].
    pub frequencies_hz: [f64; 3],
    /// The spectra (z, θx, θy).
    pub spectra: Vec<Psd>,
}

/// Simulated OMA of the plant integrating `model`: APAs at 0 V through R_e (the short
/// circuit of paper 001 §5.2), a random load on the platform, the three accelerometers.
pub fn oma(setup: &TripodSetup, model: &ElectromechModel, stream: u64) -> Result<Oma, TripodError> {
    let e = &setup.params.experiments;
    let dt = setup.params.controller.sample_time_s;
    let mut plant = setup.plant_of(model.clone(), stream, setup.params.stage_sim.hysteresis)?;
    let mut rng =
        ChaCha8Rng::seed_from_u64(setup.params.stage_sim.seed ^ stream.wrapping_mul(0x9E37_79B9));
    let transient = (0.5 / dt) as usize;
    let n = (e.oma_duration_s / dt).round() as usize;
    let mut acc: [Vec<f64>; 3] = Default::default();
    for k in 0..transient + n {
        let m = plant.measure()?;
        if k >= transient {
            let a = model.mech.transform.platform_from_lines(&m.accel);
            for i in 0..3 {
                acc[i].push(a[i]);
            }
        }
        let f = Vector3::from_fn(|i, _| {
            let g: f64 = StandardNormal.sample(&mut rng);
            e.oma_excitation_rms[i] * g
        });
        plant.step(&Vector3::zeros(), &f);
    }
    let mut spectra = Vec::new();
    let mut frequencies_hz = [0.0; 3];
    for i in 0..3 {
        let p = welch(&acc[i], dt, e.oma_segment as usize)?;
        frequencies_hz[i] = p.peak_hz(100.0, 400.0)?;
        spectra.push(p);
    }
    Ok(Oma {
        frequencies_hz,
        spectra,
    })
}
