//! The six measuring probes (paper 002 Eqs. 10–14, 31): probe matrix R_m whose rows are the
//! probes' Plücker lines (A_i, r_i × A_i), so d_m = R_m·Δ; the transfer matrix
//! R_tr = R_m·R_d⁻¹ from leg elongations to probe readings, d_m = R_tr·d; and Eq. 31, the
//! displacement of any platform point along any direction predicted from leg elongations
//! through an identified R_tr,real, with its inverse, the leg commands for a desired pose.
//!
//! Matrix (29) as printed has R_m[4,4] = 47.6313 (a copy of the value above it); Table 2 gives
//! M_x4 = Y_4·A_z4 = −72.387 mm, which also makes probe 4 respond to the legs it sits near
//! (docs/papers.md §3(d), check 2). [`paper_rm`] applies that correction.

use nalgebra::{Matrix6, Vector6};

use super::geometry::{HexapodGeometry, LEGS};
use super::plucker::{from_mm_moments, line_coordinates};
use super::HexapodError;

/// Matrix (29) as printed: rows probes 1–6, columns A_x, A_y, A_z [-], M_x, M_y, M_z [mm].
pub const PAPER_RM_29_PRINTED_MM: [[f64; 6]; LEGS] = [
    [0.5, -0.8660, 0.0, 47.6313, 27.5, 81.0],
    [0.5, -0.8660, 0.0, 47.6313, 27.5, -35.0],
    [0.8660, 0.5, 0.0, -27.5, 47.6313, 1.0],
    [0.0, 0.0, 1.0, 47.6313, -122.622, 0.0],
    [0.0, 0.0, 1.0, 143.887, -1.21985, 0.0],
    [0.0, 0.0, 1.0, -68.0359, 125.841, 0.0],
];

/// R_m[4,4] (M_x of probe 4) as Table 2 implies it [mm].
pub const RM_44_CORRECTED_MM: f64 = -72.387;

/// Matrix (29) with the row-4 correction, in SI (moments in m).
pub fn paper_rm() -> Matrix6<f64> {
    let mut rows = PAPER_RM_29_PRINTED_MM;
    rows[3][3] = RM_44_CORRECTED_MM;
    from_mm_moments(&rows)
}

/// Probe matrix R_m (Eq. 12) of a geometry [-, m].
pub fn probe_matrix_rm(g: &HexapodGeometry) -> Matrix6<f64> {
    let mut rm = Matrix6::zeros();
    for (i, p) in g.probes.iter().enumerate() {
        rm.set_row(i, &line_coordinates(&p.point, &p.direction).transpose());
    }
    rm
}

/// R_tr = R_m·R_d⁻¹ (Eq. 14): probe reading per leg elongation [m/m].
pub fn transfer_matrix_rtr(
    rm: &Matrix6<f64>,
    rd: &Matrix6<f64>,
) -> Result<Matrix6<f64>, HexapodError> {
    let rd_inv = rd.try_inverse().ok_or_else(|| HexapodError::Singular {
        what: "Jacobian R_d".into(),
    })?;
    Ok(rm * rd_inv)
}

/// Eq. 31: displacement along the unit direction of the Plücker line `r` (a point and a
/// direction, [`line_coordinates`]) for leg elongations `d` [m], d = Rᵀ·R_m⁻¹·R_tr,real·d [m].
pub fn point_displacement(
    r: &Vector6<f64>,
    rm: &Matrix6<f64>,
    rtr_real: &Matrix6<f64>,
    d: &Vector6<f64>,
) -> Result<f64, HexapodError> {
    let delta = rm
        .lu()
        .solve(&(rtr_real * d))
        .ok_or_else(|| HexapodError::Singular {
            what: "probe matrix R_m".into(),
        })?;
    Ok(r.dot(&delta))
}

/// Inverse of Eq. 31 for a whole pose: the leg elongations d = R_tr,real⁻¹·R_m·Δ [m] that put
/// the platform at the small displacement `delta` [m, rad].
pub fn leg_elongations_for_pose(
    rm: &Matrix6<f64>,
    rtr_real: &Matrix6<f64>,
    delta: &Vector6<f64>,
) -> Result<Vector6<f64>, HexapodError> {
    rtr_real
        .lu()
        .solve(&(rm * delta))
        .ok_or_else(|| HexapodError::Singular {
            what: "transfer matrix R_tr,real".into(),
        })
}

#[cfg(test)]
mod tests {
    use super::super::plucker::jacobian_rd;
    use super::*;

    #[test]
    fn rm_from_table2_equals_matrix_29_except_the_row_4_misprint() {
        let rm = probe_matrix_rm(&HexapodGeometry::paper_nominal());
        let printed = from_mm_moments(&PAPER_RM_29_PRINTED_MM);
        for i in 0..6 {
            for j in 0..6 {
                let diff = (rm[(i, j)] - printed[(i, j)]).abs() / if j < 3 { 1.0 } else { 1e-3 };
                if (i, j) == (3, 3) {
                    // Computed −72.387 mm vs printed 47.6313 mm.
                    assert!((rm[(i, j)] * 1e3 - RM_44_CORRECTED_MM).abs() < 1e-9);
                    assert!(diff > 100.0);
                } else {
                    // Table 2 rounds √3/2 to 0.866 while (29) used √3/2 (55·√3/2 = 47.6314 vs
                    // 55·0.866 = 47.630), and (29) prints some moments as integers (81, −35, 1;
                    // computed −34.998): ≤ 2.5e-3 mm.
                    assert!(
                        diff <= 2.5e-3,
                        "({i},{j}): {} vs {}",
                        rm[(i, j)],
                        printed[(i, j)]
                    );
                }
            }
        }
        assert!((paper_rm() - rm).abs().max() < 2.5e-6);
    }

    #[test]
    fn nominal_rtr_is_the_digests_matrix_and_passes_the_physics_checks() {
        let g = HexapodGeometry::paper_nominal();
        let rtr = transfer_matrix_rtr(&probe_matrix_rm(&g), &jacobian_rd(&g)).unwrap();
        // docs/papers.md §3(d) check 3 (4 decimals).
        let digest = [
            [-0.1025, 0.1306, 0.5360, -0.5408, -0.1281, 0.1007],
            [-0.2495, 0.2776, 0.3891, -0.3917, -0.2772, 0.2476],
            [-0.3865, 0.3703, 0.0168, 0.0147, 0.3715, -0.3844],
            [0.1499, -0.0719, -0.0583, 0.1619, 0.7435, 0.7423],
            [0.7520, 0.7498, 0.1455, -0.0717, -0.0659, 0.1535],
            [-0.0605, 0.1671, 0.7489, 0.7407, 0.1438, -0.0727],
        ];
        for i in 0..6 {
            for j in 0..6 {
                assert!(
                    (rtr[(i, j)] - digest[i][j]).abs() < 1.5e-4,
                    "({i},{j}) {}",
                    rtr[(i, j)]
                );
            }
        }
        // Vertical probes: row sums 1/a_z ≈ 1.667; horizontal ≈ 0.
        for i in 3..6 {
            assert!((rtr.row(i).sum() - 1.667).abs() < 5e-3);
        }
        for i in 0..3 {
            assert!(rtr.row(i).sum().abs() < 0.03);
        }
        // Condition number 4.72.
        let sv = rtr.singular_values();
        assert!((sv.max() / sv.min() - 4.72).abs() < 0.01);
    }

    #[test]
    fn eq31_reproduces_probe_readings_and_its_inverse_the_pose() {
        let g = HexapodGeometry::paper_nominal();
        let (rm, rd) = (probe_matrix_rm(&g), jacobian_rd(&g));
        let rtr = transfer_matrix_rtr(&rm, &rd).unwrap();
        let d = Vector6::new(3e-6, 0.0, 3e-6, 0.0, 3e-6, 0.0);
        for (k, p) in g.probes.iter().enumerate() {
            let r = line_coordinates(&p.point, &p.direction);
            let x = point_displacement(&r, &rm, &rtr, &d).unwrap();
            assert!((x - (rtr * d)[k]).abs() < 1e-18);
        }
        let delta = Vector6::new(2e-6, -1e-6, 5e-6, 1e-5, 0.0, -2e-5);
        let legs = leg_elongations_for_pose(&rm, &rtr, &delta).unwrap();
        assert!((legs - rd * delta).norm() < 1e-18);
    }
}
