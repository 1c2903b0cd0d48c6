//! Paper 002, Sec. 6: leg 1's measured lines, rising Δl = 0.1430·p − 0.82 µm and falling
//! Δl = 0.1398·p − 0.80 µm (p in bar, LVDT against the pressure gauge), against the nominal
//! leg of Eq. 1, Δl = k_p·p with k_p = 0.09187 µm/bar (no hysteresis, no offset).
//!
//! Measurements: the four line coefficients, and — to tell a gain in the measurement chain
//! from a softer leg — the transmission factor that matrix (30) implies (probe motion per
//! LVDT-µm, the `gain_loss` fit of [`super::hexapod`], with its interval). The paper gives no
//! standard errors: we state σ_y = 0.1 µm per staircase level (11 levels, 0–250 bar), which
//! gives σ(slope) = 0.00038 µm/bar and σ(intercept) = 0.056 µm for a least-squares line.
//!
//! Candidates, each with its physical range:
//! - `sensor_gain` on the LVDT (scale s): slope s·k_p, and the probes see 1/s per LVDT-µm;
//! - `sensor_gain` on the pressure gauge (true/indicated c_p, class 1.6: ±1.6 %);
//! - `geometry_error` of the cylinder: effective inner diameter D_in in Eq. 1 (±0.5 mm);
//! - a softer leg (`geometry_error` on the leg's axial compliance, end caps and welds inside
//!   the gauge length, scale c_leg): slope c_leg·k_p, and the probes see 1 per LVDT-µm;
//! - `gain_loss` inside the gauge length (a fraction λ of the elongation lost: slope (1 − λ)k_p)
//!   and `gain_loss` between the legs and the platform (probes see 1 − λ per LVDT-µm);
//! - `sensor_offset` of the LVDT (both intercepts o);
//! - `hysteresis` of the leg (falling slope (1 − h) × rising).

use super::{hexapod, report_of, Display, PaperCase};
use crate::actuator::hydraulic_leg::{transfer_factor_eq1, HydraulicLegParams};
use crate::discovery::summary::{select, Candidate, Measurement, Noise, Parameter, SummaryProblem};

/// Pa per bar.
const PA_PER_BAR: f64 = 1e5;
/// Reading scatter per staircase level assumed for the paper's lines [m].
pub const LEVEL_SIGMA_M: f64 = 0.1e-6;
/// Levels of the identification staircase, 0–250 bar in 25 bar steps.
const LEVELS: usize = 11;

/// Parameter indices.
pub mod p {
    /// LVDT scale s [-].
    pub const LVDT_GAIN: usize = 0;
    /// Pressure-gauge factor c_p (true/indicated) [-].
    pub const GAUGE: usize = 1;
    /// Effective inner diameter D_in [m].
    pub const D_IN: usize = 2;
    /// Axial compliance scale of the leg c_leg [-].
    pub const COMPLIANCE: usize = 3;
    /// LVDT offset o [m].
    pub const OFFSET: usize = 4;
    /// Hysteresis h = (k_r − k_f)/k_r [-].
    pub const HYSTERESIS: usize = 5;
    /// Elongation lost inside the gauge length λ [-].
    pub const LOSS_LEG: usize = 6;
    /// Elongation lost between the legs and the platform λ [-].
    pub const LOSS_PLATFORM: usize = 7;
}

/// Candidate indices.
pub mod c {
    /// `sensor_gain` on leg 1's LVDT.
    pub const LVDT_GAIN: usize = 0;
    /// `sensor_gain` on leg 1's pressure gauge.
    pub const GAUGE: usize = 1;
    /// `geometry_error`: D_in.
    pub const D_IN: usize = 2;
    /// `geometry_error`: axial compliance.
    pub const COMPLIANCE: usize = 3;
    /// `sensor_offset`.
    pub const OFFSET: usize = 4;
    /// `hysteresis`.
    pub const HYSTERESIS: usize = 5;
    /// `gain_loss` inside the gauge length.
    pub const LOSS_LEG: usize = 6;
    /// `gain_loss` legs → platform.
    pub const LOSS_PLATFORM: usize = 7;
}

/// The leg's lines as measured: (rising slope [m/Pa], rising intercept [m], falling slope
/// [m/Pa], falling intercept [m]).
pub const PAPER_LINES: [f64; 4] = [
    0.1430e-6 / PA_PER_BAR,
    -0.82e-6,
    0.1398e-6 / PA_PER_BAR,
    -0.80e-6,
];

/// Cylinder of Eq. 1 (urdf/hexapod_6dof.urdf): l_p [m], D_out [m], D_in [m], E [Pa].
const CYLINDER: (f64, f64, f64, f64) = (0.070, 0.035, 0.030, 210e9);

fn parameters() -> Vec<Parameter> {
    let q = |name: &str, nominal: f64, scale: f64, range: [f64; 2]| Parameter {
        name: name.into(),
        nominal,
        scale,
        range,
    };
    vec![
        q("s [-]", 1.0, 0.1, [0.5, 3.0]),
        q("c_p [-]", 1.0, 0.01, [1.0 - 0.016, 1.0 + 0.016]),
        q(
            "D_in [m]",
            CYLINDER.2,
            1e-4,
            [CYLINDER.2 - 5e-4, CYLINDER.2 + 5e-4],
        ),
        q("c_leg [-]", 1.0, 0.1, [0.5, 3.0]),
        q("o [m]", 0.0, 1e-7, [-5e-6, 5e-6]),
        q("h [-]", 0.0, 0.01, [0.0, 0.2]),
        q("λ_leg [-]", 0.0, 0.01, [0.0, 1.0]),
        q("λ_platform [-]", 0.0, 0.01, [0.0, 1.0]),
    ]
}

fn candidates() -> Vec<Candidate> {
    let cand = |id: &str, component: &str, mechanism: &str, params: Vec<usize>| Candidate {
        id: id.into(),
        component: component.into(),
        attribution: None,
        mechanism: mechanism.into(),
        params,
    };
    vec![
        cand("sensor_gain", "leg1_lvdt", "the LVDT reads s × the leg's elongation (its conditioning scale): the slope is s·k_p and the probes see 1/s per LVDT-µm", vec![p::LVDT_GAIN]),
        cand("sensor_gain", "leg1_pressure_gauge", "the gauge indicates 1/c_p × the true pressure (class 1.6)", vec![p::GAUGE]),
        cand("geometry_error", "leg1_cylinder (D_in)", "the cylinder's effective inner diameter differs from 30 mm in Eq. 1", vec![p::D_IN]),
        cand("geometry_error", "leg1 axial compliance", "the leg is softer than Eq. 1 (end caps and welds inside the gauge length); the platform follows the leg", vec![p::COMPLIANCE]),
        cand("sensor_offset", "leg1_lvdt", "both lines start at o (the LVDT zero, or the leg seating below ≈ 6 bar: the lines cannot tell these apart)", vec![p::OFFSET]),
        cand("hysteresis", "leg1", "the falling branch has a (1 − h) smaller slope than the rising one", vec![p::HYSTERESIS]),
        cand("gain_loss", "leg1 (inside the gauge length)", "a fraction λ of the elongation is lost before the LVDT", vec![p::LOSS_LEG]),
        cand("gain_loss", "legs → platform (welds, plates)", "a fraction λ of the measured elongation does not reach the platform", vec![p::LOSS_PLATFORM]),
    ]
}

/// Predicted (rising slope, rising intercept, falling slope, falling intercept, probes per
/// LVDT-µm) for parameters `x` (module doc).
pub fn model(x: &[f64]) -> Vec<f64> {
    let (l, d_out, d_in, e) = CYLINDER;
    let kp0 = HydraulicLegParams::default().kp_m_per_pa;
    let kp =
        kp0 * transfer_factor_eq1(l, d_out, x[p::D_IN], e) / transfer_factor_eq1(l, d_out, d_in, e);
    let rising = x[p::LVDT_GAIN] * x[p::GAUGE] * x[p::COMPLIANCE] * (1.0 - x[p::LOSS_LEG]) * kp;
    vec![
        rising,
        x[p::OFFSET],
        rising * (1.0 - x[p::HYSTERESIS]),
        x[p::OFFSET],
        (1.0 - x[p::LOSS_PLATFORM]) / x[p::LVDT_GAIN],
    ]
}

/// σ of a least-squares line over the staircase levels with scatter σ_y [m]:
/// (slope [m/Pa], intercept [m]).
pub fn line_sigmas(sigma_y: f64) -> (f64, f64) {
    let pressures: Vec<f64> = (0..LEVELS).map(|k| 25.0 * PA_PER_BAR * k as f64).collect();
    let n = LEVELS as f64;
    let mean = pressures.iter().sum::<f64>() / n;
    let sxx: f64 = pressures.iter().map(|p| (p - mean).powi(2)).sum();
    (
        sigma_y / sxx.sqrt(),
        sigma_y * (1.0 / n + mean * mean / sxx).sqrt(),
    )
}

/// Run on measured lines and a measured transmission factor (value, σ) [-].
pub fn run_on(lines: [f64; 4], transmission: (f64, f64)) -> Result<PaperCase, String> {
    let (ss, si) = line_sigmas(LEVEL_SIGMA_M);
    let measurements = vec![
        Measurement::new("leg 1 rising slope", "m/Pa", lines[0], ss),
        Measurement::new("leg 1 rising intercept", "m", lines[1], si),
        Measurement::new("leg 1 falling slope", "m/Pa", lines[2], ss),
        Measurement::new("leg 1 falling intercept", "m", lines[3], si),
        Measurement::new(
            "probes per LVDT-µm (matrix 30, gain fit)",
            "m/m",
            transmission.0,
            transmission.1,
        ),
    ];
    let predict = |x: &[f64]| -> Result<Vec<f64>, String> {
        let y = model(x);
        if y.iter().all(|v| v.is_finite()) {
            Ok(y)
        } else {
            Err(format!("non-physical cylinder D_in = {} m", x[p::D_IN]))
        }
    };
    let problem = SummaryProblem {
        model: "hexapod_6dof leg 1 (HydraulicLeg, Eq. 1)".into(),
        measurements: measurements.clone(),
        parameters: parameters(),
        candidates: candidates(),
        noise: Noise::Stated,
        predict: &predict,
    };
    let result = select(&problem).map_err(|e| e.to_string())?;
    let report = report_of(&problem.model, &result);
    let slope = Display::new("µm/bar", 1e6 * PA_PER_BAR);
    let um = Display::new("µm", 1e6);
    Ok(PaperCase {
        display: vec![slope, um, slope, um, Display::new("µm/µm", 1.0)],
        parameter_display: problem
            .parameters
            .iter()
            .map(|q| {
                let d = match q.name.as_str() {
                    "D_in [m]" => Display::new("mm", 1e3),
                    "o [m]" => um,
                    "h [-]" | "λ_leg [-]" | "λ_platform [-]" => Display::new("%", 100.0),
                    _ => Display::new("-", 1.0),
                };
                (q.name.clone(), d)
            })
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

/// The paper's lines with the transmission factor fitted to matrix (30) ([`hexapod::run`]).
pub fn run() -> Result<PaperCase, String> {
    let hex = hexapod::run()?;
    let fit = hex
        .result
        .first_round_fit(hexapod::c::GAIN)
        .ok_or("hexapod case: no gain fit")?;
    let ci = fit
        .ci95
        .get(&hexapod::p::GAIN)
        .ok_or("hexapod case: the gain fit has no interval")?;
    let g = fit.params[hexapod::p::GAIN];
    run_on(PAPER_LINES, (g, (ci[1] - ci[0]) / (2.0 * 1.96)))
}
