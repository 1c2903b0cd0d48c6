//! Paper 002's identified transfer matrix R_tr,real (matrix 30) against the nominal Jacobian
//! model R_tr = R_m·R_d⁻¹ (Eq. 14): which physical cause explains the difference?
//!
//! Measurements: the 21 reliable entries of matrix (30) (rows 1–3 and column 5,
//! `rtr_real::reliable_mask`); rows 1–3 (18 entries) are fitted, the three column-5 entries of
//! probes 4–6 are held out and predicted. The paper states no uncertainty for the entries, so
//! the fit uses one unknown common σ ([`Noise::CommonScale`], weights 1 µm/µm: the normalised
//! RMS is then the RMS in µm/µm).
//!
//! Candidates (docs/hexapod_6dof.md notes matrix (30) ≈ 0.42 × nominal; this tests that
//! hypothesis against the alternatives on the same data):
//! - `gain_loss` on the legs: one transmission factor g (platform motion per LVDT reading);
//! - `coupling` on the leg influence matrix: K(a, b, c, d) of Eq. 17 (K = I nominal);
//! - `geometry_error` on the leg-end circles: radial scales of the platform and base circles
//!   and a height offset of the platform ends;
//! - `sensor_misalignment` on probes 1–3: azimuth of each horizontal probe;
//! - `gain_loss` per leg: six individual gains.

use nalgebra::{Matrix6, Vector3, Vector6};

use super::{report_of, Display, PaperCase};
use crate::discovery::summary::{select, Candidate, Measurement, Noise, Parameter, SummaryProblem};
use crate::stages::hexapod_6dof::geometry::HexapodGeometry;
use crate::stages::hexapod_6dof::influence::InfluenceFactors;
use crate::stages::hexapod_6dof::plucker::jacobian_rd;
use crate::stages::hexapod_6dof::probes::{probe_matrix_rm, transfer_matrix_rtr};
use crate::stages::hexapod_6dof::rtr_real::{reliable_mask, PAPER_RTR_REAL_30};

/// Parameter indices.
pub mod p {
    /// Transmission gain g [-].
    pub const GAIN: usize = 0;
    /// Influence factors a, b, c, d of Eq. 17 [-] (indices 1–4).
    pub const K_A: usize = 1;
    /// Platform attachment radius scale − 1 [-].
    pub const R_PLATFORM: usize = 5;
    /// Base attachment radius scale − 1 [-].
    pub const R_BASE: usize = 6;
    /// Platform leg-end height offset [m].
    pub const DZ: usize = 7;
    /// Azimuth error of probe 1 [rad] (probes 2, 3 follow).
    pub const PHI1: usize = 8;
    /// Gain of leg 1 [-] (legs 2–6 follow).
    pub const LEG_GAIN1: usize = 11;
}

/// Candidate indices.
pub mod c {
    /// `gain_loss` on all legs (one g).
    pub const GAIN: usize = 0;
    /// `coupling` (influence matrix K).
    pub const COUPLING: usize = 1;
    /// `geometry_error` (leg-end circles).
    pub const GEOMETRY: usize = 2;
    /// `sensor_misalignment` (probes 1–3).
    pub const PROBES: usize = 3;
    /// `gain_loss` per leg.
    pub const PER_LEG: usize = 4;
}

fn parameters() -> Vec<Parameter> {
    let q = |name: &str, nominal: f64, scale: f64, range: [f64; 2]| Parameter {
        name: name.into(),
        nominal,
        scale,
        range,
    };
    let mut v = vec![q("g [-]", 1.0, 0.1, [0.0, 10.0])];
    for n in ["a", "b", "c", "d"] {
        // |k_ij| ≤ 0.2: the FE's largest factor is 0.027; 0.2 is already a very soft platform.
        v.push(q(&format!("{n} [-]"), 0.0, 0.01, [-0.2, 0.2]));
    }
    // A geometry error within ±5 % of the attachment radii (7–9 mm) and ±10 mm of height.
    v.push(q("platform radius scale − 1 [-]", 0.0, 0.01, [-0.05, 0.05]));
    v.push(q("base radius scale − 1 [-]", 0.0, 0.01, [-0.05, 0.05]));
    v.push(q("platform height offset [m]", 0.0, 1e-3, [-0.01, 0.01]));
    // Probe mounting within ±0.1 rad (6°).
    for k in 1..=3 {
        v.push(q(&format!("φ{k} [rad]"), 0.0, 0.01, [-0.1, 0.1]));
    }
    for k in 1..=6 {
        v.push(q(&format!("g{k} [-]"), 1.0, 0.1, [0.0, 10.0]));
    }
    v
}

fn candidates() -> Vec<Candidate> {
    let cand = |id: &str,
                component: &str,
                attribution: Option<&str>,
                mechanism: &str,
                params: Vec<usize>| Candidate {
        id: id.into(),
        component: component.into(),
        attribution: attribution.map(Into::into),
        mechanism: mechanism.into(),
        params,
    };
    vec![
        cand(
            "gain_loss",
            "legs 1–6",
            Some("leg_transmission: the platform moves g × the LVDT-measured elongation (LVDT scale or displacement lost outside the gauge length: matrix (30) alone cannot tell them apart)"),
            "one transmission factor between the measured leg elongations and the platform",
            vec![p::GAIN],
        ),
        cand(
            "coupling",
            "leg influence matrix K (Eq. 17)",
            None,
            "elastic coupling of the welded legs: R_tr = R_m·R_d⁻¹·K(a, b, c, d)",
            (p::K_A..p::K_A + 4).collect(),
        ),
        cand(
            "geometry_error",
            "leg-end circles (Table 1)",
            None,
            "leg ends off their nominal circles: radial scales and the platform-end height",
            vec![p::R_PLATFORM, p::R_BASE, p::DZ],
        ),
        cand(
            "sensor_misalignment",
            "probes 1–3",
            None,
            "horizontal probes turned about z from their nominal directions",
            (p::PHI1..p::PHI1 + 3).collect(),
        ),
        cand(
            "gain_loss",
            "legs 1–6 individually",
            None,
            "a different transmission factor for each leg",
            (p::LEG_GAIN1..p::LEG_GAIN1 + 6).collect(),
        ),
    ]
}

/// R_tr of the parameterised model (module doc) on the nominal geometry `g0`.
pub fn model_rtr(g0: &HexapodGeometry, x: &[f64]) -> Result<Matrix6<f64>, String> {
    let mut geo = g0.clone();
    for i in 0..6 {
        let t = g0.leg_top[i];
        geo.leg_top[i] = Vector3::new(
            t.x * (1.0 + x[p::R_PLATFORM]),
            t.y * (1.0 + x[p::R_PLATFORM]),
            t.z + x[p::DZ],
        );
        let b = g0.leg_base[i];
        geo.leg_base[i] = Vector3::new(b.x * (1.0 + x[p::R_BASE]), b.y * (1.0 + x[p::R_BASE]), b.z);
    }
    for k in 0..3 {
        let (v, t) = (g0.probes[k].direction, x[p::PHI1 + k]);
        geo.probes[k].direction = Vector3::new(
            t.cos() * v.x - t.sin() * v.y,
            t.sin() * v.x + t.cos() * v.y,
            v.z,
        );
    }
    let k = InfluenceFactors {
        a: x[p::K_A],
        b: x[p::K_A + 1],
        c: x[p::K_A + 2],
        d: x[p::K_A + 3],
    }
    .k_matrix();
    let legs = Matrix6::from_diagonal(&Vector6::from_fn(|i, _| x[p::LEG_GAIN1 + i]));
    let rtr = transfer_matrix_rtr(&probe_matrix_rm(&geo), &jacobian_rd(&geo))
        .map_err(|e| e.to_string())?;
    Ok(rtr * k * legs * x[p::GAIN])
}

/// The reliable entries in a fixed order: (probe, leg), rows 1–3 first, then column 5 of 4–6.
fn entries() -> Vec<(usize, usize)> {
    let mask = reliable_mask();
    let mut v: Vec<(usize, usize)> = (0..3).flat_map(|i| (0..6).map(move |j| (i, j))).collect();
    v.extend((3..6).filter(|&i| mask[i][4]).map(|i| (i, 4)));
    v
}

/// Run the case on a measured matrix (rows probes, columns legs [µm/µm]); `measured` =
/// [`PAPER_RTR_REAL_30`] for the paper's data.
pub fn run_on(measured: &[[f64; 6]; 6]) -> Result<PaperCase, String> {
    let g0 = HexapodGeometry::paper_nominal();
    let measurements: Vec<Measurement> = entries()
        .into_iter()
        .map(|(i, j)| {
            let m = Measurement::new(
                &format!("R_tr,real probe {} / leg {}", i + 1, j + 1),
                "m/m",
                measured[i][j],
                1.0,
            );
            if i >= 3 {
                m.held_out()
            } else {
                m
            }
        })
        .collect();
    let predict = |x: &[f64]| -> Result<Vec<f64>, String> {
        let r = model_rtr(&g0, x)?;
        Ok(entries().into_iter().map(|(i, j)| r[(i, j)]).collect())
    };
    let problem = SummaryProblem {
        model: "hexapod_6dof R_tr (matrix 30)".into(),
        measurements: measurements.clone(),
        parameters: parameters(),
        candidates: candidates(),
        noise: Noise::CommonScale,
        predict: &predict,
    };
    let result = select(&problem).map_err(|e| e.to_string())?;
    let report = report_of(&problem.model, &result);
    Ok(PaperCase {
        display: vec![Display::new("µm/µm", 1.0); measurements.len()],
        parameter_display: problem
            .parameters
            .iter()
            .map(|q| {
                let d = if q.name.ends_with("[m]") {
                    Display::new("mm", 1e3)
                } else if q.name.ends_with("[rad]") {
                    Display::new("rad", 1.0)
                } else {
                    Display::new("-", 1.0)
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

/// The paper's matrix (30).
pub fn run() -> Result<PaperCase, String> {
    run_on(&PAPER_RTR_REAL_30)
}
