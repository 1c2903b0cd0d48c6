//! The hexapod report as reproduction rows: the model's (kinematics, Eq. 1, legs, mechanics,
//! valve and loop) and the experiments' (identification, prediction, accuracy, milling).

use super::reproduce::HexapodReport;
use super::setup::HexapodSetup;
use crate::reproduce::{Row, Rows};

/// The report as reproduction rows (display units: mm, µm, µm/bar, rad/s, %, deg).
pub fn rows(setup: &HexapodSetup, r: &HexapodReport) -> Vec<Row> {
    let mut v = Rows::default();
    super::rows_model::add(&mut v, setup, r);
    super::rows_experiments::add(&mut v, r);
    v.take()
}
