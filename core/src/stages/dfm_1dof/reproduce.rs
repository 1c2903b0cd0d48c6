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
