//! Paper 003: the free-decay damping (δ = 0.218308, ζ = 0.0348) against the swept-sine
//! G(s) = 1/(s² + 2.346 s + 600.7) (ζ = 0.0479), on the nominal model whose only damping is
//! the mechanism's, taken from the decay (the amplifier an ideal current source).
//!
//! Measurements: δ of the decay (coil open), a₁ and a₀ of the sweep (amplifier driving). The
//! paper states no uncertainties; we state σ(δ) = 0.005 (2.3 %: the decrement of 11 peaks
//! read off a plot), σ(a₁) = 2 %, σ(a₀) = 0.5 % (a peak frequency is read far better than a
//! width). Candidates:
//! - `damping` on the VCM amplifier: an electrical damping c_e = K_f·K_b/R_out while the
//!   amplifier drives the coil (back-EMF through its finite output resistance R_out), absent
//!   with the coil open (docs/dfm_1dof.md, "Damping");
//! - `damping` on the flexure mechanism: a different mechanical ζ, the same in both tests.

use super::{report_of, Display, PaperCase};
use crate::discovery::report::Estimate;
use crate::discovery::summary::{select, Candidate, Measurement, Noise, Parameter, SummaryProblem};
use crate::stages::dfm_1dof::identify::decrement_from_damping;
use crate::stages::dfm_1dof::reproduce::{PAPER_DECREMENT, PAPER_G};
use crate::stages::dfm_1dof::DfmSetup;

/// Parameter indices.
pub mod p {
    /// Mechanical modal damping ratio ζ_mech [-].
    pub const ZETA_MECH: usize = 0;
    /// Electrical damping while driven c_e [N·s/m].
    pub const C_E: usize = 1;
}

/// Candidate indices.
pub mod c {
    /// `damping` on the VCM amplifier (back-EMF).
    pub const BACK_EMF: usize = 0;
    /// `damping` on the flexure mechanism.
    pub const MECHANISM: usize = 1;
}

/// (δ of the coil-open decay, a₁ [1/s], a₀ [1/s²] of the driven primary mode) for ζ_mech and
/// c_e [N·s/m] on `setup`'s two-mass chain.
pub fn model(setup: &DfmSetup, x: &[f64]) -> Result<Vec<f64>, String> {
    let m = &setup.model;
    let open = m.poles(
        &m.mechanical_damping(x[p::ZETA_MECH])
            .map_err(|e| e.to_string())?,
    );
    let driven = m.poles(
        &m.total_damping(x[p::ZETA_MECH], x[p::C_E])
            .map_err(|e| e.to_string())?,
    );
    let (Some(o), Some(d)) = (open.first(), driven.first()) else {
        return Err("the primary mode is not underdamped".into());
    };
    Ok(vec![
        decrement_from_damping(-o.re / o.norm()),
        -2.0 * d.re,
        d.norm_sqr(),
    ])
}

/// Run on measured (δ, a₁ [1/s], a₀ [1/s²]).
pub fn run_on(setup: &DfmSetup, measured: [f64; 3]) -> Result<PaperCase, String> {
    let measurements = vec![
        Measurement::new("free decay δ (coil open)", "-", measured[0], 0.005),
        Measurement::new("sweep G(s) a₁", "1/s", measured[1], 0.02 * measured[1]),
        Measurement::new("sweep G(s) a₀", "1/s²", measured[2], 0.005 * measured[2]),
    ];
    let zeta0 = setup.params.stage_sim.mechanical_damping_ratio;
    let parameters = vec![
        Parameter {
            name: "ζ_mech [-]".into(),
            nominal: zeta0,
            scale: 1e-3,
            range: [0.0, 0.2],
        },
        Parameter {
            name: "c_e [N·s/m]".into(),
            nominal: 0.0,
            scale: 0.1,
            range: [0.0, 50.0],
        },
    ];
    let candidates = vec![
        Candidate {
            id: "damping".into(),
            component: "vcm_driver (LCAM amplifier output resistance)".into(),
            attribution: Some("back-EMF current K_b·ẋ/R_out while the amplifier drives the coil".into()),
            mechanism: "a velocity force −c_e·ẋ on the motion head only while the amplifier drives (sweep), none with the coil open (decay)".into(),
            params: vec![p::C_E],
        },
        Candidate {
            id: "damping".into(),
            component: "flexure mechanism".into(),
            attribution: None,
            mechanism: "a different mechanical damping ratio, the same in both tests".into(),
            params: vec![p::ZETA_MECH],
        },
    ];
    let predict = |x: &[f64]| model(setup, x);
    let problem = SummaryProblem {
        model: "dfm_1dof damping (decay vs sweep)".into(),
        measurements: measurements.clone(),
        parameters,
        candidates,
        noise: Noise::Stated,
        predict: &predict,
    };
    let result = select(&problem).map_err(|e| e.to_string())?;
    let mut report = report_of(&problem.model, &result);
    // R_out = K_f·K_b/c_e, the amplifier quantity the electrical damping stands for.
    let v = &setup.params.vcm_driver;
    let kk = v.force_constant * v.back_emf_constant;
    for cause in report.causes.iter_mut() {
        if let Some(e) = cause.parameters.get("c_e [N·s/m]").cloned() {
            cause.parameters.insert(
                "R_out [Ω]".into(),
                Estimate::new(kk / e.value, [kk / e.ci95[1], kk / e.ci95[0].max(1e-12)]),
            );
        }
    }
    let names = [
        ("ζ_mech [-]", "-"),
        ("c_e [N·s/m]", "N·s/m"),
        ("R_out [Ω]", "Ω"),
    ];
    Ok(PaperCase {
        display: vec![
            Display::new("-", 1.0),
            Display::new("1/s", 1.0),
            Display::new("1/s²", 1.0),
        ],
        parameter_display: names
            .iter()
            .map(|(n, u)| (n.to_string(), Display::new(u, 1.0)))
            .collect(),
        candidates: problem
            .candidates
            .iter()
            .map(|c| (c.id.clone(), c.component.clone()))
            .collect(),
        measurements,
        result,
        report,
    })
}

/// The paper's numbers.
pub fn run(setup: &DfmSetup) -> Result<PaperCase, String> {
    run_on(setup, [PAPER_DECREMENT, PAPER_G.0, PAPER_G.1])
}
