//! Paper 000, Tables 5–6: the test column against our model (calibrated to the calculation
//! column, docs/planar_3dof.md) — the test workspace is ≈ 1.5× ours, f₁,₂ 13 % lower, DLM2
//! and the lever losses smaller. Which model parameter is wrong?
//!
//! Measurements (test column): 1st and 2nd DLM, the 3rd DLM of levers 1 and 2, workspace x,
//! y, θz and f₃ — fitted; f₁, f₂ — held out and predicted by the extended model (the hold-out
//! checks that a stiffness fitted on the statics also gets the translational modes right). Stated uncertainties
//! (the paper gives none): DLMs ±1 percentage point, workspace ±2 %, frequencies ±2 %.
//!
//! Candidates (each a physical quantity of the URDF/params, the DLM it acts through as the
//! attribution):
//! - `gain_loss` / `dlm_input_port`: the hinge minimum thickness t of all 21 hinges (sets the
//!   platform input stiffness k_k, Sec. 3.2, and the lever losses);
//! - `gain_loss` / `dlm_preload`: the preload stiffness k_pr;
//! - `gain_loss` / `dlm_lever`: the section heights of levers 1 and 2;
//! - `gain_loss` / PPCA compression: the stack stiffness k_PPCA (19 N/µm datasheet);
//! - `sensor_gain` on the PPCAs' strain gauges: the true closed-loop stroke (45 µm nominal);
//! - `geometry_error` of the plate: its moment of inertia I_zz (moves f₃ only).

use super::{report_of, Display, PaperCase};
use crate::discovery::summary::{select, Candidate, Measurement, Noise, Parameter, SummaryProblem};
use crate::stages::planar_3dof::calibration::{apply, current};
use crate::stages::planar_3dof::dynamics;
use crate::stages::planar_3dof::setup::PlanarSetup;
use crate::stages::planar_3dof::PlanarModel;

/// Grid levels per PPCA for the workspace (the ranges are reached at the stroke corners, so
/// 3 levels give the 16-level value; see the test).
pub const WORKSPACE_LEVELS: usize = 3;

/// Parameter indices.
pub mod p {
    /// Hinge minimum thickness t (all 21 hinges) [m].
    pub const T: usize = 0;
    /// Preload stiffness k_pr [N/m].
    pub const K_PR: usize = 1;
    /// Lever-1 section height [m].
    pub const H1: usize = 2;
    /// Lever-2 section height [m].
    pub const H2: usize = 3;
    /// PPCA stack stiffness [N/m].
    pub const K_PPCA: usize = 4;
    /// PPCA closed-loop stroke [m].
    pub const STROKE: usize = 5;
    /// Plate moment of inertia about z [kg·m²].
    pub const IZZ: usize = 6;
}

/// Candidate indices.
pub mod c {
    /// Hinge thickness (platform input stiffness).
    pub const HINGES: usize = 0;
    /// Preload stiffness.
    pub const PRELOAD: usize = 1;
    /// Lever sections.
    pub const LEVERS: usize = 2;
    /// PPCA stiffness.
    pub const PPCA: usize = 3;
    /// SGS gain (stroke).
    pub const STROKE: usize = 4;
    /// Plate inertia.
    pub const PLATE: usize = 5;
}

/// Tables 5–6, test column, in SI: DLM1, DLM2, r_l1, r_l2 [-], workspace x, y [m], θz [rad],
/// f₁, f₂, f₃ [Hz].
pub const PAPER_TEST: [f64; 10] = [
    0.1622, 0.2549, 0.0954, 0.0700, 283.13e-6, 284.78e-6, 8.73e-3, 243.09, 243.09, 405.52,
];

/// Nominal parameter vector of `s` (module doc order).
pub fn nominal(s: &PlanarSetup) -> Result<Vec<f64>, String> {
    let v = current(&s.model.urdf, s.sim.k_pr).map_err(|e| e.to_string())?;
    Ok(vec![
        v.hinge_thickness,
        v.k_pr,
        v.lever1_height,
        v.lever2_height,
        s.sim.ppca.stiffness_n_per_m,
        s.sim.ppca.closed_loop_stroke_m,
        v.plate_izz,
    ])
}

/// The stage rebuilt with parameters `x` on the base setup `s` (URDF dimensions, springs).
pub fn setup_at(s: &PlanarSetup, x: &[f64]) -> Result<PlanarSetup, String> {
    let e = |e: crate::stages::planar_3dof::PlanarError| e.to_string();
    let mut v = current(&s.model.urdf, s.sim.k_pr).map_err(e)?;
    (v.hinge_thickness, v.lever1_height, v.lever2_height) = (x[p::T], x[p::H1], x[p::H2]);
    v.plate_izz = x[p::IZZ];
    let mut u = s.model.urdf.clone();
    apply(&mut u, &v);
    let m = PlanarModel::from_urdf(u).map_err(e)?;
    let mut sim = s.sim.clone();
    sim.k_pr = x[p::K_PR];
    sim.ppca.stiffness_n_per_m = x[p::K_PPCA];
    sim.ppca.closed_loop_stroke_m = x[p::STROKE];
    PlanarSetup::from_parts(m, sim, s.controller.clone()).map_err(e)
}

/// The ten predicted quantities of [`PAPER_TEST`] for parameters `x` on the base setup `s`.
pub fn model(s: &PlanarSetup, x: &[f64]) -> Result<Vec<f64>, String> {
    let e = |e: crate::stages::planar_3dof::PlanarError| e.to_string();
    let st = setup_at(s, x)?;
    let w = st
        .kin
        .workspace(x[p::STROKE], WORKSPACE_LEVELS)
        .map_err(e)?;
    let f = dynamics::modes(&st.model, &st.springs)
        .map_err(e)?
        .frequencies_hz();
    Ok(vec![
        st.springs.first_dlm(),
        st.springs.second_dlm(),
        st.losses.lever1.r_l(),
        st.losses.lever2.r_l(),
        w[0],
        w[1],
        w[2],
        f[0],
        f[1],
        f[2],
    ])
}

/// Run on measured values (order of [`PAPER_TEST`]); frequencies held out.
pub fn run_on(s: &PlanarSetup, measured: [f64; 10]) -> Result<PaperCase, String> {
    let names = [
        ("Table 5 1st DLM", "-"),
        ("Table 5 2nd DLM", "-"),
        ("Table 5 3rd DLM lever 1", "-"),
        ("Table 5 3rd DLM lever 2", "-"),
        ("Table 6 workspace x", "m"),
        ("Table 6 workspace y", "m"),
        ("Table 6 workspace θz", "rad"),
        ("Table 6 f1", "Hz"),
        ("Table 6 f2", "Hz"),
        ("Table 6 f3", "Hz"),
    ];
    let measurements: Vec<Measurement> = names
        .iter()
        .zip(measured)
        .enumerate()
        .map(|(i, ((n, u), v))| match i {
            0..=3 => Measurement::new(n, u, v, 0.01),
            7 | 8 => Measurement::new(n, u, v, 0.02 * v).held_out(),
            _ => Measurement::new(n, u, v, 0.02 * v),
        })
        .collect();
    let x0 = nominal(s)?;
    let q = |name: &str, i: usize, range: [f64; 2]| Parameter {
        name: name.into(),
        nominal: x0[i],
        scale: 0.01 * x0[i],
        range: [range[0] * x0[i], range[1] * x0[i]],
    };
    // Dimensions within ±50 %, stiffnesses within a factor of 3 (k_pr), ±30 % (datasheet
    // k_PPCA), the SGS scale within ±15 %.
    let parameters = vec![
        q("t [m]", p::T, [0.5, 1.5]),
        q("k_pr [N/m]", p::K_PR, [1.0 / 3.0, 3.0]),
        q("lever-1 height [m]", p::H1, [0.5, 1.5]),
        q("lever-2 height [m]", p::H2, [0.5, 1.5]),
        q("k_PPCA [N/m]", p::K_PPCA, [0.7, 1.3]),
        q("stroke [m]", p::STROKE, [0.85, 1.15]),
        q("plate I_zz [kg·m²]", p::IZZ, [0.5, 1.5]),
    ];
    let cand =
        |id: &str, component: &str, attribution: &str, mechanism: &str, params: Vec<usize>| {
            Candidate {
                id: id.into(),
                component: component.into(),
                attribution: Some(attribution.into()),
                mechanism: mechanism.into(),
                params,
            }
        };
    let candidates = vec![
        cand("gain_loss", "hinges (all 21, minimum thickness t)", "dlm_input_port", "the platform input stiffness k_k differs (hinge thickness), moving the 2nd DLM, the lever losses and the modes", vec![p::T]),
        cand("gain_loss", "preload mechanisms 1–3 (k_pr)", "dlm_preload", "the preload stiffness differs, moving the 1st/2nd DLM split and the port stiffness of the modes", vec![p::K_PR]),
        cand("gain_loss", "levers 1 and 2 (section heights)", "dlm_lever", "the levers bend differently (3rd DLM)", vec![p::H1, p::H2]),
        cand("gain_loss", "ppca_1..3 (stack stiffness k_PPCA)", "dlm_ppca: the PPCA's own compression (2nd DLM)", "the PPCA stacks are stiffer or softer than the datasheet's 19 N/µm", vec![p::K_PPCA]),
        cand("sensor_gain", "ppca_1..3 strain gauges (closed-loop stroke)", "sgs_scale", "the SGS servo's full stroke differs from 45 µm", vec![p::STROKE]),
        cand("geometry_error", "plate (moment of inertia I_zz)", "plate_inertia", "the moving plate's inertia about z differs (pockets, screws, probe targets)", vec![p::IZZ]),
    ];
    let predict = |x: &[f64]| model(s, x);
    let problem = SummaryProblem {
        model: "planar_3dof (Tables 5–6, test column)".into(),
        measurements: measurements.clone(),
        parameters,
        candidates,
        noise: Noise::Stated,
        predict: &predict,
    };
    let result = select(&problem).map_err(|e| e.to_string())?;
    let mut report = report_of(&problem.model, &result);
    // The platform input stiffness k_k (Sec. 3.2) the fitted hinge thickness implies, with the
    // interval mapped through the (monotone) thickness → k_k relation.
    let k_k_at = |t: f64| -> Result<f64, String> {
        let mut x = result.final_params.clone();
        x[p::T] = t;
        Ok(setup_at(s, &x)?.springs.k_k)
    };
    for cause in report.causes.iter_mut() {
        if let Some(e) = cause.parameters.get("t [m]").cloned() {
            let (lo, hi) = (k_k_at(e.ci95[0])?, k_k_at(e.ci95[1])?);
            cause.parameters.insert(
                "k_k [N/m]".into(),
                crate::discovery::report::Estimate::new(k_k_at(e.value)?, [lo.min(hi), lo.max(hi)]),
            );
        }
    }
    let pct = Display::new("%", 100.0);
    Ok(PaperCase {
        display: vec![
            pct,
            pct,
            pct,
            pct,
            Display::new("µm", 1e6),
            Display::new("µm", 1e6),
            Display::new("mrad", 1e3),
            Display::new("Hz", 1.0),
            Display::new("Hz", 1.0),
            Display::new("Hz", 1.0),
        ],
        parameter_display: vec![
            ("t [m]".into(), Display::new("mm", 1e3)),
            ("k_pr [N/m]".into(), Display::new("N/µm", 1e-6)),
            ("lever-1 height [m]".into(), Display::new("mm", 1e3)),
            ("lever-2 height [m]".into(), Display::new("mm", 1e3)),
            ("k_PPCA [N/m]".into(), Display::new("N/µm", 1e-6)),
            ("stroke [m]".into(), Display::new("µm", 1e6)),
            ("plate I_zz [kg·m²]".into(), Display::new("kg·m²", 1.0)),
            ("k_k [N/m]".into(), Display::new("N/µm", 1e-6)),
        ],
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

/// The paper's test column.
pub fn run(s: &PlanarSetup) -> Result<PaperCase, String> {
    run_on(s, PAPER_TEST)
}
