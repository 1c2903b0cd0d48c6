//! Infinitesimal kinematics of the conventional platform (paper 002 Sec. 3, Eqs. 2–9): each leg
//! as a line in Plücker coordinates R_i = (a_i, m_i), the 6×6 Jacobian R_d of those rows, and
//! d = R_d·Δ, Δ = R_d⁻¹·d for leg elongations d and the platform's small displacement
//! Δ = (dx, dy, dz, α, β, γ) (translations of the base-frame origin [m], rotations about X, Y,
//! Z [rad]).
//!
//! Why a row is the leg's Plücker line: a platform point r moves by v + ω × r, and the leg
//! elongates by a·(v + ω × r_N) = a·v + ω·(r_N × a) = (a, m)·(v, ω). The same holds for a probe
//! reading along A at a point (Eqs. 10–12), so [`line_coordinates`] serves both.
//!
//! In SI the moments are in metres; the paper prints them in mm ([`PAPER_RD_28_MM`]).

use nalgebra::{Matrix6, Vector3, Vector6};

use super::geometry::{HexapodGeometry, LEGS};

/// Matrix (28) as printed: rows legs 1–6, columns a_x, a_y, a_z [-], m_x, m_y, m_z [mm].
pub const PAPER_RD_28_MM: [[f64; 6]; LEGS] = [
    [-0.77242, 0.20598, 0.600775, 90.9745, -38.5354, 130.179],
    [0.77242, 0.20598, 0.600775, 90.9745, 38.5354, -130.179],
    [0.19774, -0.77377, 0.60182, -11.9504, 99.128, 131.377],
    [-0.56672, 0.56672, 0.598046, -78.757, 59.691, -131.196],
    [0.56672, 0.56672, 0.598046, -78.757, -59.691, 131.196],
    [-0.19774, -0.77377, 0.60182, -11.9504, -99.128, -131.377],
];

/// Plücker coordinates (A, r × A) of the line through `point` [m] along `direction` [-]
/// (moments [m]): Eqs. 3–5 for a leg (point r_N, direction a_i), Eq. 12 for a probe.
pub fn line_coordinates(point: &Vector3<f64>, direction: &Vector3<f64>) -> Vector6<f64> {
    let m = point.cross(direction);
    Vector6::new(direction.x, direction.y, direction.z, m.x, m.y, m.z)
}

/// Plücker row R_i of the leg from `base` r_M to `top` r_N [m] (Eqs. 2–5): a = (r_N − r_M)/l,
/// m = r_N × a.
pub fn leg_coordinates(top: &Vector3<f64>, base: &Vector3<f64>) -> Vector6<f64> {
    let r = top - base;
    line_coordinates(top, &(r / r.norm()))
}

/// Jacobian R_d (Eq. 6): row i = R_iᵀ [-, m].
pub fn jacobian_rd(g: &HexapodGeometry) -> Matrix6<f64> {
    let mut rd = Matrix6::zeros();
    for i in 0..LEGS {
        rd.set_row(
            i,
            &leg_coordinates(&g.leg_top[i], &g.leg_base[i]).transpose(),
        );
    }
    rd
}

/// A paper matrix printed with moments in mm, in SI (moment columns ÷ 1000).
pub fn from_mm_moments(rows: &[[f64; 6]; LEGS]) -> Matrix6<f64> {
    Matrix6::from_fn(|i, j| if j < 3 { rows[i][j] } else { rows[i][j] * 1e-3 })
}

/// Eq. 7, direct problem for small displacements: Δ = R_d⁻¹·d; None if R_d is singular.
pub fn displacement_from_elongations(rd: &Matrix6<f64>, d: &Vector6<f64>) -> Option<Vector6<f64>> {
    rd.lu().solve(d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rd_from_table1_equals_matrix_28() {
        // docs/papers.md §3(d) check 1: max |difference| 4.8e-4 on moments of ~130 mm, 7e-6 relative.
        let rd = jacobian_rd(&HexapodGeometry::paper_nominal());
        let p = from_mm_moments(&PAPER_RD_28_MM);
        for i in 0..6 {
            for j in 0..6 {
                let rel = (rd[(i, j)] - p[(i, j)]).abs() / p.row(i).abs().max();
                assert!(rel < 1e-5, "({i},{j}): {} vs {}", rd[(i, j)], p[(i, j)]);
            }
        }
        // With the printed y_M2 = 214 mm row 2 would be (0.7527, −0.3011, 0.5855, …).
        let mut g = HexapodGeometry::paper_nominal();
        g.leg_base[1].y = super::super::geometry::TABLE1_PRINTED_Y_M2_MM * 1e-3;
        let r2 = jacobian_rd(&g).row(1).into_owned();
        assert!((r2[0] - 0.7527).abs() < 1e-4 && (r2[1] + 0.3011).abs() < 1e-4);
    }

    #[test]
    fn inverse_kinematics_round_trip_and_pure_heave() {
        let rd = jacobian_rd(&HexapodGeometry::paper_nominal());
        // det R_d = 2.62e7 in the paper's mm units (docs/papers.md), i.e. 2.62e-2 with metres.
        assert!(
            (rd.determinant() / 2.62e-2 - 1.0).abs() < 5e-3,
            "{}",
            rd.determinant()
        );
        let delta = Vector6::new(1e-6, -2e-6, 0.5e-6, 1e-5, -3e-6, 2e-6);
        let d = rd * delta;
        let back = displacement_from_elongations(&rd, &d).unwrap();
        assert!((back - delta).norm() < 1e-18);
        // Equal elongations: (almost) pure heave 1.666 (docs/papers.md: Δ = (0, 0.004, 1.666, 0, 0, 0)).
        let h = displacement_from_elongations(&rd, &Vector6::repeat(1.0)).unwrap();
        assert!(
            (h[2] - 1.666).abs() < 2e-3 && h[0].abs() < 1e-3 && (h[1] - 0.004).abs() < 1e-3,
            "{h}"
        );
    }
}
