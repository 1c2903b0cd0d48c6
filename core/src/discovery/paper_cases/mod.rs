//! The papers' own measured data against our nominal models, through the summary-data mode
//! ([`super::summary`]): each case builds the measurement vector the paper printed, the model
//! as a function of its physical parameters and the candidate causes, and returns the named
//! causes as a [`DiscoveryReport`] plus rows for `flexstage reproduce <stage>`.
//!
//! | case | measured | nominal model |
//! |---|---|---|
//! | [`hexapod`] | matrix (30), R_tr,real | R_m·R_d⁻¹ (Eqs. 2–14) |
//! | [`hydraulic_leg`] | leg 1's rising/falling lines (Sec. 6) | Eq. 1, k_p = 0.09187 µm/bar |
//! | [`planar`] | Tables 5–6 test column | our FE model calibrated to the calculation column |
//! | [`dfm`] | decay decrement and the sweep's G(s) | mechanical damping from the decay only |

pub mod dfm;
pub mod hexapod;
pub mod hydraulic_leg;
pub mod planar;

use super::report::{DiscoveryReport, ResidualSummary};
use super::summary::{Measurement, SummaryResult};
use crate::reproduce::Row;
use crate::stages::{StageDescriptor, StageError};

/// Display of an SI quantity: unit and factor (display = SI × factor).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Display {
    /// Display unit, e.g. "µm".
    pub unit: &'static str,
    /// Display value per SI value [display unit / SI unit].
    pub factor: f64,
}

impl Display {
    /// A display unit.
    pub const fn new(unit: &'static str, factor: f64) -> Self {
        Display { unit, factor }
    }
}

/// One paper case: the measurements, the selection and the report.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperCase {
    /// The measurement vector (SI).
    pub measurements: Vec<Measurement>,
    /// How each measurement is shown in the rows.
    pub display: Vec<Display>,
    /// How each parameter is shown: (name, display) by parameter index.
    pub parameter_display: Vec<(String, Display)>,
    /// (effect id, component) of each candidate, by candidate index.
    pub candidates: Vec<(String, String)>,
    /// The forward selection.
    pub result: SummaryResult,
    /// The report (causes with parameters, CIs and gain).
    pub report: DiscoveryReport,
}

/// The report of a summary selection: the residual summaries carry the normalised misfit RMS
/// (in units of the stated σ) of the fitted measurements, and of the held-out ones when the
/// case has them (diagnostics `heldout_rms_normalised`).
pub fn report_of(model: &str, result: &SummaryResult) -> DiscoveryReport {
    let summary = |(train, held): (f64, Option<f64>)| {
        let mut s = ResidualSummary {
            heldout_rms: held.unwrap_or(train),
            noise_floor_rms: 1.0,
            ljung_box_p: f64::NAN,
            ..Default::default()
        };
        s.diagnostics.insert("fitted_rms_normalised".into(), train);
        if let Some(h) = held {
            s.diagnostics.insert("heldout_rms_normalised".into(), h);
        }
        s
    };
    DiscoveryReport {
        model: model.into(),
        discrepancy_detected: !result.causes.is_empty(),
        causes: result.causes.clone(),
        residual_before: summary(result.rms_before),
        residual_after: summary(result.rms_after),
        noise: Vec::new(),
        dropped: Vec::new(),
        warnings: Vec::new(),
    }
}

/// Rows for `flexstage reproduce`: table "Discovery", one row per measurement (paper test =
/// measured, ours = the extended model; the note gives the nominal value) and one per fitted
/// parameter of each named cause (ours = value, note = 95 % interval and gain).
pub fn rows(case: &PaperCase, label: &str) -> Vec<Row> {
    let r = &case.result;
    let mut out = Vec::new();
    for (i, m) in case.measurements.iter().enumerate() {
        let d = case.display[i];
        out.push(Row::new(
            "Discovery",
            &format!("{label}: {}", m.name),
            d.unit,
            [None, None, Some(m.value * d.factor)],
            Some(r.final_prediction[i] * d.factor),
            &format!(
                "{}; nominal model {:.4}, σ {:.3}",
                if m.held_out {
                    "held out: predicted by the extended model"
                } else {
                    "fitted"
                },
                r.nominal_prediction[i] * d.factor,
                m.sigma * d.factor
            ),
        ));
    }
    for c in &case.report.causes {
        for (name, e) in &c.parameters {
            let d = case
                .parameter_display
                .iter()
                .find(|(n, _)| n == name)
                .map(|x| x.1)
                .unwrap_or(Display::new("SI", 1.0));
            out.push(Row::new(
                "Discovery",
                &format!("{label}: cause {} on {}: {name}", c.id, c.component),
                d.unit,
                [None, None, None],
                Some(e.value * d.factor),
                &format!(
                    "fitted, 95 % CI [{:.4}, {:.4}]; misfit RMS {:.3} → {:.3} σ",
                    e.ci95[0] * d.factor,
                    e.ci95[1] * d.factor,
                    c.gain.heldout_rms_before,
                    c.gain.heldout_rms_after
                ),
            ));
        }
    }
    // Every hypothesis alone on the nominal model (the first round), for comparison.
    if let Some(first) = r.rounds.first() {
        for f in &first.fits {
            let k = &case.candidates[f.candidate];
            out.push(Row::new(
                "Discovery",
                &format!("{label}: hypothesis {} on {}, ΔBIC alone", k.0, k.1),
                "-",
                [None, None, None],
                Some(f.bic - first.bic_before),
                &format!(
                    "fitted RMS {:.3} σ{}; {}",
                    f.rms_train,
                    f.rms_heldout
                        .map(|h| format!(", held-out {h:.3} σ"))
                        .unwrap_or_default(),
                    f.ruled_out.as_deref().unwrap_or("admissible")
                ),
            ));
        }
    }
    out.push(Row::new(
        "Discovery",
        &format!("{label}: normalised misfit RMS, nominal → extended"),
        "σ",
        [None, None, None],
        Some(r.rms_after.1.unwrap_or(r.rms_after.0)),
        &format!(
            "{} {:.3} → {:.3}; causes: {}",
            if r.rms_after.1.is_some() {
                "held-out"
            } else {
                "fitted"
            },
            r.rms_before.1.unwrap_or(r.rms_before.0),
            r.rms_after.1.unwrap_or(r.rms_after.0),
            if r.causes.is_empty() {
                "none significant".to_string()
            } else {
                r.causes
                    .iter()
                    .map(|c| format!("{} ({})", c.id, c.component))
                    .collect::<Vec<_>>()
                    .join(", ")
            }
        ),
    ));
    out
}

/// [`rows`] of a case, or one row saying why the case could not run (for the `reproduce`
/// tables, whose row functions cannot fail).
/// The paper-case rows of a stage for `flexstage reproduce` (none for a stage without a
/// paper case), each case run on the stage's embedded URDF and params.
pub fn rows_for_stage(stage: &StageDescriptor) -> Result<Vec<Row>, StageError> {
    use crate::stages::{dfm_1dof, hexapod_6dof, planar_3dof, Stage};
    let (u, p) = (stage.urdf, stage.params);
    Ok(match stage.id {
        planar_3dof::STAGE_ID => {
            let s = planar_3dof::Planar3dof::load(u.text, u.path, p.text, p.path)
                .map_err(|e| StageError::new(planar_3dof::STAGE_ID, e))?;
            let case = planar::run(&s)
                .map_err(|e| StageError::new(stage.id, planar_3dof::PlanarError::Invalid(e)))?;
            rows(&case, "Tables 5–6 test")
        }
        dfm_1dof::STAGE_ID => {
            let s = dfm_1dof::Dfm1dof::load(u.text, u.path, p.text, p.path)
                .map_err(|e| StageError::new(dfm_1dof::STAGE_ID, e))?;
            rows_or_error(dfm::run(&s), "decay vs sweep")
        }
        hexapod_6dof::STAGE_ID => {
            let mut v = rows_or_error(hexapod::run(), "matrix (30)");
            v.extend(rows_or_error(hydraulic_leg::run(), "leg 1 lines"));
            v
        }
        _ => Vec::new(),
    })
}

pub fn rows_or_error(case: Result<PaperCase, String>, label: &str) -> Vec<Row> {
    match case {
        Ok(c) => rows(&c, label),
        Err(e) => vec![Row::new(
            "Discovery",
            &format!("{label}: not run"),
            "-",
            [None, None, None],
            None,
            &format!("error: {e}"),
        )],
    }
}
