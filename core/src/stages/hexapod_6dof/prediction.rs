//! The prediction test of paper 002 Fig. 16: pressures (p,0,p,0,p,0), (0,p,0,p,0,p) and
//! (p,…,p) over 40–200 bar; each probe's reading predicted by Eq. 31 from the identified
//! R_tr,real and the legs' identified calibration lines, against the (simulated) measurement.
//!
//! Prediction for a probe (Plücker line R = its row of R_m): d = Rᵀ·R_m⁻¹·R_tr,real·d_legs,
//! with d_legs from the given pressures through each leg's rising-branch line (the test
//! raises the pressure). Relative deviation |meas − pred|/|meas| (docs/papers.md §3(f)), over
//! the paper's probes 1, 5, 6 (Fig. 16) whenever the reading is at least `min_share` of the
//! pattern's largest (a near-zero reading makes a relative deviation meaningless; probe 1
//! reads ≈ 0 under equal pressures).
//!
//! What makes the deviation in the simulation is what the paper names: the actual pressures
//! differ from the given ones (the valves' characteristic errors, which the identification
//! against the pressure gauges does not see), plus probe noise and the legs' hysteresis.

use nalgebra::{Matrix6, Vector6};

use super::geometry::{HexapodGeometry, LEGS};
use super::identification::{run_staircase, Identification, Staircase};
use super::plant::HexapodPlant;
use super::plucker::line_coordinates;
use super::probes::point_displacement;
use super::valve::ValveDriver;
use super::HexapodError;

/// The probes the paper compares (Fig. 16: devices 1, 5, 6), 0-based.
pub const FIG16_PROBES: [usize; 3] = [0, 4, 5];

/// The three pressure patterns of the test.
pub const PATTERNS: [[f64; LEGS]; 3] = [
    [1.0, 0.0, 1.0, 0.0, 1.0, 0.0],
    [0.0, 1.0, 0.0, 1.0, 0.0, 1.0],
    [1.0; LEGS],
];

/// One compared reading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PredictionPoint {
    /// Pattern index into [`PATTERNS`].
    pub pattern: usize,
    /// Given pressure [Pa].
    pub pressure_pa: f64,
    /// Probe index (0-based).
    pub probe: usize,
    /// Measured reading [m].
    pub measured_m: f64,
    /// Eq. 31 prediction [m].
    pub predicted_m: f64,
    /// |meas − pred|/|meas| [-].
    pub relative_deviation: f64,
    /// Whether the reading is large enough to count (see the module doc).
    pub counted: bool,
}

/// The whole test.
#[derive(Debug, Clone, PartialEq)]
pub struct PredictionTest {
    /// Every reading.
    pub points: Vec<PredictionPoint>,
    /// Smallest and largest counted relative deviation [-].
    pub band: (f64, f64),
}

/// Run the test on `plant` with the identification `id` (R_tr,real and leg lines), the nominal
/// probe geometry `g` (for Eq. 31's R and R_m), `pressures_pa` [Pa] reached by ramps of
/// `ramp_s`, held `hold_s`, averaged over `average_s` [s].
#[allow(clippy::too_many_arguments)]
pub fn run_prediction_test(
    plant: &mut HexapodPlant,
    driver: &ValveDriver,
    id: &Identification,
    g: &HexapodGeometry,
    pressures_pa: &[f64],
    ramp_s: f64,
    hold_s: f64,
    average_s: f64,
    min_share: f64,
) -> Result<PredictionTest, HexapodError> {
    let rm: Matrix6<f64> = super::probes::probe_matrix_rm(g);
    let mut points = Vec::new();
    for (k, pattern) in PATTERNS.iter().enumerate() {
        let mut levels = pressures_pa.to_vec();
        levels.push(0.0); // back to rest before the next pattern
        let stairs = Staircase {
            levels_pa: levels,
            ramp_s,
            hold_s,
            average_s,
        };
        let readings = run_staircase(plant, driver, pattern, &stairs)?;
        for r in readings.iter().filter(|r| r.given_pa > 0.0) {
            let d = Vector6::from_fn(|j, _| {
                let line = id.legs[j].rising;
                (line.slope * r.given_pa * pattern[j] + line.intercept).max(0.0) * pattern[j]
            });
            let largest = r.probes_m.abs().max();
            for (i, p) in g.probes.iter().enumerate() {
                let predicted_m = point_displacement(
                    &line_coordinates(&p.point, &p.direction),
                    &rm,
                    &id.rtr,
                    &d,
                )?;
                let measured_m = r.probes_m[i];
                points.push(PredictionPoint {
                    pattern: k,
                    pressure_pa: r.given_pa,
                    probe: i,
                    measured_m,
                    predicted_m,
                    relative_deviation: (measured_m - predicted_m).abs()
                        / measured_m.abs().max(1e-15),
                    counted: FIG16_PROBES.contains(&i) && measured_m.abs() >= min_share * largest,
                });
            }
        }
    }
    let counted: Vec<f64> = points
        .iter()
        .filter(|p| p.counted)
        .map(|p| p.relative_deviation)
        .collect();
    if counted.is_empty() {
        return Err(HexapodError::Estimation {
            what: "prediction test".into(),
            message: "no reading large enough to compare".into(),
        });
    }
    let band = (
        counted.iter().copied().fold(f64::INFINITY, f64::min),
        counted.iter().copied().fold(0.0, f64::max),
    );
    Ok(PredictionTest { points, band })
}
