//! The tripod report as reproduction rows: the model's (Appendix B, Tables 3 and 1, sizing,
//! restricted-DOF stiffness, APA) and the experiments' (Figs. 12/13 and 16).

use super::reproduce::TripodReport;
use super::{rows_experiments, rows_model, TripodError, TripodSetup};
use crate::reproduce::{Row, Rows};

/// The report as reproduction rows, one function per paper table.
pub fn rows(setup: &TripodSetup, r: &TripodReport) -> Result<Vec<Row>, TripodError> {
    let mut v = Rows::default();
    let v = &mut v;
    rows_model::appendix_b(v, setup);
    rows_model::table_3(v, r);
    rows_model::table_1(v, r);
    rows_model::sizing(v, r);
    rows_model::restricted_stiffness(v, setup, r)?;
    rows_model::apa_120ml(v, setup, r);
    rows_experiments::figs_12_13(v, r);
    rows_experiments::fig_16(v, setup, r);
    Ok(v.take())
}
