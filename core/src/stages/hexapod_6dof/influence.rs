//! Rigidity-based modification of the Jacobian (paper 002 Sec. 4.1, Eqs. 15–18): with welded
//! joints, elongating one leg also changes the others, d_real = K·d, and the real Jacobian is
//! R_d,real = K⁻¹·R_d.
//!
//! K has the circular symmetry of the platform (Eq. 17), four numbers a, b, c, d besides the
//! unit diagonal:
//!
//! ```text
//!     | 1 a b c b d |        k12 = k34 = k56 = a   (legs sharing a platform corner)
//!     | a 1 d b c b |        k23 = k45 = k61 = d   (legs sharing a base corner)
//! K = | b d 1 a b c |        k_{i,i+2}      = b
//!     | c b a 1 d b |        k_{i,i+3}      = c   (opposite legs)
//!     | b c b d 1 a |
//!     | d b c b a 1 |
//! ```
//!
//! The paper's values come from its ANSYS model ([`PAPER_FE`]). [`InfluenceFactors::from_matrix`]
//! reads the four numbers back from any influence matrix (e.g. the welded-leg model of
//! [`super::mechanics`]), normalising each column by its diagonal as the paper does (the
//! driven leg's own elongation is the reference, k_ii = 1).

use nalgebra::Matrix6;

use super::HexapodError;

/// Which factor sits at (i, j) of Eq. 17: 0 = diagonal, 1 = a, 2 = b, 3 = c, 4 = d.
pub const PATTERN: [[usize; 6]; 6] = [
    [0, 1, 2, 3, 2, 4],
    [1, 0, 4, 2, 3, 2],
    [2, 4, 0, 1, 2, 3],
    [3, 2, 1, 0, 4, 2],
    [2, 3, 2, 4, 0, 1],
    [4, 2, 3, 2, 1, 0],
];

/// The four influence factors of Eq. 17 [-].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InfluenceFactors {
    /// k12 = k34 = k56 [-].
    pub a: f64,
    /// k_{i,i+2} [-].
    pub b: f64,
    /// k14 = k25 = k36 [-].
    pub c: f64,
    /// k23 = k45 = k61 [-].
    pub d: f64,
}

/// The paper's FE values (ANSYS 5.5, h = 53 mm): a = −0.02688, b = 0.0114, c = −0.00706,
/// d = 0.00681.
pub const PAPER_FE: InfluenceFactors = InfluenceFactors {
    a: -0.02688,
    b: 0.0114,
    c: -0.00706,
    d: 0.00681,
};

/// No coupling (ideal kinematic hinges): K = I.
pub const NONE: InfluenceFactors = InfluenceFactors {
    a: 0.0,
    b: 0.0,
    c: 0.0,
    d: 0.0,
};

impl InfluenceFactors {
    /// The factors as [a, b, c, d].
    pub fn as_array(&self) -> [f64; 4] {
        [self.a, self.b, self.c, self.d]
    }

    /// The influence matrix K of Eq. 17.
    pub fn k_matrix(&self) -> Matrix6<f64> {
        let v = [1.0, self.a, self.b, self.c, self.d];
        Matrix6::from_fn(|i, j| v[PATTERN[i][j]])
    }

    /// Read a, b, c, d from an influence matrix `k` (any diagonal): each column is divided by
    /// its diagonal entry, then the entries of each factor are averaged. Also returns the
    /// largest deviation of a normalised entry from its factor's mean, a measure of how far `k`
    /// is from the symmetric form of Eq. 17 [-].
    pub fn from_matrix(k: &Matrix6<f64>) -> Result<(Self, f64), HexapodError> {
        let mut kn = *k;
        for j in 0..6 {
            let dj = k[(j, j)];
            if !(dj.is_finite() && dj.abs() > 1e-12) {
                return Err(HexapodError::Singular {
                    what: format!("influence matrix (diagonal entry {j} = {dj})"),
                });
            }
            for i in 0..6 {
                kn[(i, j)] = k[(i, j)] / dj;
            }
        }
        let mut sum = [0.0; 5];
        let mut cnt = [0usize; 5];
        for i in 0..6 {
            for j in 0..6 {
                sum[PATTERN[i][j]] += kn[(i, j)];
                cnt[PATTERN[i][j]] += 1;
            }
        }
        let mean: Vec<f64> = (0..5).map(|p| sum[p] / cnt[p] as f64).collect();
        let mut spread = 0.0_f64;
        for i in 0..6 {
            for j in 0..6 {
                spread = spread.max((kn[(i, j)] - mean[PATTERN[i][j]]).abs());
            }
        }
        Ok((
            InfluenceFactors {
                a: mean[1],
                b: mean[2],
                c: mean[3],
                d: mean[4],
            },
            spread,
        ))
    }
}

/// R_d,real = K⁻¹·R_d (Eq. 18).
pub fn rd_real(k: &Matrix6<f64>, rd: &Matrix6<f64>) -> Result<Matrix6<f64>, HexapodError> {
    k.lu().solve(rd).ok_or_else(|| HexapodError::Singular {
        what: "influence matrix K".into(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn k_is_symmetric_with_the_papers_pattern_and_round_trips() {
        let k = PAPER_FE.k_matrix();
        assert_eq!(k, k.transpose());
        assert_eq!(k[(0, 1)], -0.02688);
        assert_eq!(k[(5, 0)], 0.00681);
        assert_eq!(k[(2, 4)], 0.0114);
        assert_eq!(k[(3, 0)], -0.00706);
        let (f, spread) = InfluenceFactors::from_matrix(&(k * 0.9)).unwrap();
        assert!(spread < 1e-15);
        for (x, y) in f.as_array().iter().zip(PAPER_FE.as_array()) {
            assert!((x - y).abs() < 1e-15);
        }
    }

    #[test]
    fn rd_real_inverts_the_coupling_and_changes_rtr_by_less_than_0_018() {
        use super::super::geometry::HexapodGeometry;
        use super::super::plucker::jacobian_rd;
        use super::super::probes::{probe_matrix_rm, transfer_matrix_rtr};
        let g = HexapodGeometry::paper_nominal();
        let (rd, rm) = (jacobian_rd(&g), probe_matrix_rm(&g));
        let k = PAPER_FE.k_matrix();
        let rdr = rd_real(&k, &rd).unwrap();
        assert!((k * rdr - rd).abs().max() < 1e-15);
        // docs/papers.md §3(d): R_m·R_d,real⁻¹ differs from nominal R_tr by at most 0.018.
        let a = transfer_matrix_rtr(&rm, &rd).unwrap();
        let b = transfer_matrix_rtr(&rm, &rdr).unwrap();
        let m = (a - b).abs().max();
        assert!(m < 0.018 && m > 0.01, "{m}");
    }
}
