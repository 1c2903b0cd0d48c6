//! Closed-loop sinusoidal scans (Figs. 11, 12) and the tracking metric.
//!
//! Metric (docs/papers.md §4(e), the paper does not define it): max |r(t) − y(t)| over whole
//! scan periods after a start-up time, where y is the true motion-head position (the
//! simulator knows it). The same figure on the encoder reading (what the rig could plot) is
//! reported alongside; they differ by at most half an encoder count plus the small
//! quantisation-driven motion.

use std::f64::consts::PI;

use super::controller::{check_setpoint, DfmController, Reference, Sine};
use super::plant::DfmPlant;
use super::{DfmError, DfmSetup};

/// A scan r(t) = A·sin(2πft).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScanSpec {
    /// Amplitude A [m].
    pub amplitude: f64,
    /// Frequency f [Hz].
    pub frequency: f64,
}

impl ScanSpec {
    /// The reference.
    pub fn reference(&self) -> Sine {
        Sine {
            amplitude: self.amplitude,
            frequency: self.frequency,
        }
    }

    /// Reject a scan that leaves the travel, or whose steady force A/|P(jω)| (from the
    /// identified or nominal plant `receptance` [m/N] at the scan frequency) needs more than
    /// the amplifier's current limit.
    pub fn validate(&self, what: &str, setup: &DfmSetup, receptance: f64) -> Result<(), DfmError> {
        if !(self.frequency.is_finite() && self.frequency > 0.0) {
            return Err(DfmError::Identification {
                what: what.into(),
                message: format!("scan frequency {} Hz must be > 0", self.frequency),
            });
        }
        check_setpoint(what, self.amplitude.abs(), setup.model.travel)?;
        let chain = setup.chain();
        let force = self.amplitude.abs() / receptance;
        if force > chain.max_force() {
            return Err(DfmError::BeyondCurrentLimit {
                what: what.into(),
                required_a: force / chain.force_constant,
                required_n: force,
                limit_a: chain.current_limit,
                limit_n: chain.max_force(),
            });
        }
        Ok(())
    }
}

/// Outcome of a scan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScanResult {
    /// max |r − y_true| over the evaluated periods [m].
    pub max_error: f64,
    /// max |r − y_encoder| over the same samples [m].
    pub max_error_measured: f64,
    /// rms of r − y_true [m].
    pub rms_error: f64,
    /// Largest |coil current| over the whole run [A].
    pub peak_current: f64,
    /// Simulated duration [s].
    pub sim_time: f64,
    /// True if the head left its travel at any time.
    pub travel_exceeded: bool,
}

/// A running scan: plant, controller and reference stepped together (the benchmark steps it
/// period by period).
#[derive(Debug, Clone)]
pub struct ScanRun {
    /// The simulated stage.
    pub plant: DfmPlant,
    /// The controller.
    pub controller: DfmController,
    /// The scan.
    pub spec: ScanSpec,
    reference: Sine,
}

impl ScanRun {
    /// Start a scan (plant at rest at t = 0).
    pub fn new(plant: DfmPlant, controller: DfmController, spec: ScanSpec) -> Self {
        ScanRun {
            plant,
            controller,
            spec,
            reference: spec.reference(),
        }
    }

    /// Samples per scan period (rounded) [-].
    pub fn samples_per_period(&self) -> usize {
        (1.0 / (self.spec.frequency * self.plant.sample_time())).round() as usize
    }

    /// One control sample; returns (r − y_true, r − y_encoder) at the sample instant [m].
    pub fn step(&mut self) -> (f64, f64) {
        let t = self.plant.time();
        let y = self.plant.measure();
        let r = self.reference.r(t);
        let e = (r - self.plant.position(), r - y);
        let f = self.controller.update(t, &self.reference, y);
        let v = self.plant.chain().gui_volts_for_force(f);
        self.plant.step(v);
        e
    }

    /// Run `n` samples, return max |r − y_true| [m].
    pub fn run(&mut self, n: usize) -> f64 {
        (0..n).map(|_| self.step().0.abs()).fold(0.0, f64::max)
    }
}

/// Run a scan: validate it against the travel and the current limit (using `receptance`, the
/// plant's |x/F| at the scan frequency [m/N]), run `scan_settle_time` rounded up to whole
/// periods, then evaluate `scan_measure_periods` periods.
pub fn run_scan(
    setup: &DfmSetup,
    controller: DfmController,
    spec: ScanSpec,
    receptance: f64,
    what: &str,
    stream: u64,
) -> Result<ScanResult, DfmError> {
    spec.validate(what, setup, receptance)?;
    let ip = &setup.params.identification;
    let mut run = ScanRun::new(setup.plant(stream)?, controller, spec);
    let np = run.samples_per_period();
    let ts = run.plant.sample_time();
    let settle = (ip.scan_settle_time * spec.frequency).ceil() as usize * np;
    let meas = ip.scan_measure_periods as usize * np;
    run.run(settle);
    let (mut mx, mut mxm, mut ss) = (0.0f64, 0.0f64, 0.0);
    for _ in 0..meas {
        let (e, em) = run.step();
        mx = mx.max(e.abs());
        mxm = mxm.max(em.abs());
        ss += e * e;
    }
    Ok(ScanResult {
        max_error: mx,
        max_error_measured: mxm,
        rms_error: (ss / meas as f64).sqrt(),
        peak_current: run.plant.peak_current(),
        sim_time: (settle + meas) as f64 * ts,
        travel_exceeded: run.plant.travel_exceeded(),
    })
}

/// |x/F| of a second-order model b/(s² + a₁s + a₀) at `f` [Hz] [m/N].
pub fn receptance_of(fit: &super::identify::SecondOrderFit, f: f64) -> f64 {
    fit.eval(2.0 * PI * f).norm()
}
