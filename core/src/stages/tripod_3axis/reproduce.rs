//! `flexstage reproduce tripod_3axis`: paper 001's numbers side by side with ours — Appendix
//! B, Tables 1 and 3, the sizing rules, the restricted-DOF stiffness, the APA, Figs. 12/13
//! (pyramid, open and closed loop) and Fig. 16 (tracking error versus frequency), plus the
//! Fig. 16 data as a Markdown table and an SVG plot for docs/tripod_3axis.md.
//!
//! Display units (µm, N/µm, Hz, nm, µrad, %) only here; SI everywhere upstream.

use super::electromech::{eigenvalues, Pole};
use super::experiments::{oma, pyramid, tracking, LoopMode, Oma, PyramidRun, TrackingRun};
use super::flatness::{closed_loop_matrix, FlatnessGains};
use super::restricted::{
    line_restricted, network_frequencies_hz, sizing_check, LineRestricted, SizingCheck,
};
use super::{TripodError, TripodSetup};

/// Everything `flexstage reproduce tripod_3axis` computes.
#[derive(Debug, Clone)]
pub struct TripodReport {
    /// Mechanical model (17) frequencies (z, θx, θy) [Hz].
    pub mechanical_hz: [f64; 3],
    /// 3-D flexure-network frequencies: principal (z, θx, θy), restricted (x, y, θz) [Hz].
    pub network_hz: ([f64; 3], [f64; 3]),
    /// Poles of the voltage-driven model (27).
    pub mechanical_poles: Vec<Pole>,
    /// Electrical poles of (27) [1/s].
    pub electrical_poles: Vec<f64>,
    /// The three closed-loop roots nearest −K_fl [1/s].
    pub k_fl_roots: Vec<f64>,
    /// Simulated OMA of the nominal plant (APAs short-circuited).
    pub oma: Oma,
    /// Simulated OMA if the APA's k_p were its short-circuit stiffness (docs/papers.md §2(g)1).
    pub oma_if_short_circuit_kp: Oma,
    /// Mechanical model (17) of that alternative (Hz, z, θx, θy).
    pub mechanical_if_short_circuit_kp_hz: [f64; 3],
    /// Per-line restricted stiffness.
    pub lines: [LineRestricted; 3],
    /// Sizing rules.
    pub sizing: SizingCheck,
    /// Pyramid, feedforward alone.
    pub open_loop: PyramidRun,
    /// Pyramid, closed loop with the compensator.
    pub closed_comp: PyramidRun,
    /// Pyramid, closed loop without the compensator.
    pub closed_plain: PyramidRun,
    /// Random tracking without the compensator.
    pub tracking_plain: TrackingRun,
    /// Random tracking with the compensator.
    pub tracking_comp: TrackingRun,
}

/// Run every model evaluation and experiment.
pub fn run(setup: &TripodSetup) -> Result<TripodReport, TripodError> {
    let m = &setup.model;
    let p = &setup.params;
    let k_p = p.apa_driver.stiffness_n_per_m;
    let k_e = p.apa_driver.short_circuit_stiffness_n_per_m();
    let kfl = p.controller.k_fl_per_s;
    let cl = closed_loop_matrix(m, &FlatnessGains::new(m)?, kfl);
    let mut k_fl_roots: Vec<f64> = eigenvalues(&cl)?
        .into_iter()
        .filter(|s| s.im.abs() < 1e-6 && s.re > -5.0 * kfl.iter().cloned().fold(0.0, f64::max))
        .map(|s| s.re)
        .collect();
    k_fl_roots.sort_by(f64::total_cmp);
    let alt_apa = p.apa_driver.with_short_circuit_stiffness(k_p)?;
    let alt_model = setup.model_with(&alt_apa)?;
    Ok(TripodReport {
        mechanical_hz: m.mech.dof_frequencies_hz()?,
        network_hz: network_frequencies_hz(&setup.geometry, &m.mech, k_p)?,
        mechanical_poles: m.mechanical_poles()?,
        electrical_poles: m.electrical_poles()?,
        k_fl_roots,
        oma: oma(setup, m, 11)?,
        oma_if_short_circuit_kp: oma(setup, &alt_model, 11)?,
        mechanical_if_short_circuit_kp_hz: alt_model.mech.dof_frequencies_hz()?,
        lines: line_restricted(&setup.geometry, k_p)?,
        sizing: sizing_check(&setup.geometry, &m.mech, k_e)?,
        open_loop: pyramid(setup, LoopMode::Feedforward, 21)?,
        closed_comp: pyramid(setup, LoopMode::Closed { compensator: true }, 22)?,
        closed_plain: pyramid(setup, LoopMode::Closed { compensator: false }, 23)?,
        tracking_plain: tracking(setup, false, 31)?,
        tracking_comp: tracking(setup, true, 32)?,
    })
}
