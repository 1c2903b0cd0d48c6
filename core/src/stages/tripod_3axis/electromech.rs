//! The electromechanical model — paper 001 Eqs. 25–27 and Appendix B (H0…H7).
//!
//! Each APA is a capacitor with the direct piezo effect behind the amplifier resistance R_e
//! (Eq. 25) and a free displacement proportional to its charge (Eq. 26):
//!
//! ```text
//!   R_e q̇ + q/C̄ + α_pzt·F1 = V,   δ_abc = α_pzt·q,   F1 = B1·T_f⁻¹·f + B2·T_fᵀ·x  (Eqs. 18, 19)
//! ```
//!
//! With the mechanical model (16) this is (Eq. 27), x_ss = (x, ẋ, q):
//!
//! ```text
//!   ẍ = −H1x − H2ẋ + H3q,        q̇ = −H4x − H5ẋ − H6q + H7V
//!   H0 = α B1 T_f⁻¹, H1 = M⁻¹(T_f A2⁻¹ T_fᵀ + D), H2 = M⁻¹C_v, H3 = M⁻¹T_f A2⁻¹ A1 α,
//!   H4 = R_e⁻¹(α B2 T_fᵀ + H0 D − H0 M H1), H5 = R_e⁻¹(H0 C_v − H0 M H2),
//!   H6 = R_e⁻¹(C̄⁻¹ + H0 M H3), H7 = R_e⁻¹
//! ```
//!
//! Boundary conditions (docs/papers.md §2(g)1): the mechanical model (17) takes δp as an
//! independent input, i.e. it holds the charge — **open circuit**. This model driven by a
//! voltage source holds V; below the electrical pole 1/(R_e C) that is a **short circuit**, and
//! q = C̄(V − α F1) adds the compliance α²C̄ in series with k_p: its mechanical poles are lower.
//! The external force f_ext enters ẍ only (the line forces depend on x and q alone).
//!
//! The hysteretic part of the capacitor voltage, V_h = q/C′ − q/C̄, is not in (27); the plant
//! adds it as a voltage in series with V ([`super::plant`]).

use nalgebra::{Complex, Matrix3, SMatrix, Vector3};

use super::dynamics::MechanicalModel;
use super::TripodError;
use crate::actuator::apa::ApaParams;

/// The nine-state model (27).
#[derive(Debug, Clone, PartialEq)]
pub struct ElectromechModel {
    /// The mechanical model (17) it extends.
    pub mech: MechanicalModel,
    /// Transformation factor α_pzt [m/C].
    pub alpha: f64,
    /// Mean capacitance C̄ [F].
    pub c_bar: f64,
    /// Amplifier-to-actuator resistance R_e [Ω].
    pub r_e: f64,
    /// H0 … H7 of Appendix B (index = subscript).
    pub h: [Matrix3<f64>; 8],
    /// A_ss (9×9).
    pub a_ss: SMatrix<f64, 9, 9>,
    /// B_ss (9×3), input V [V].
    pub b_v: SMatrix<f64, 9, 3>,
    /// Input matrix of f_ext [N, N·m, N·m] (9×3).
    pub b_f: SMatrix<f64, 9, 3>,
}

fn inv(m: &Matrix3<f64>, what: &str) -> Result<Matrix3<f64>, TripodError> {
    m.try_inverse()
        .ok_or_else(|| TripodError::Singular(what.into()))
}

/// A pole of the model: natural frequency [Hz] and damping ratio [-] (real poles: ζ = 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pole {
    /// The eigenvalue [1/s].
    pub s: Complex<f64>,
    /// |s|/2π [Hz].
    pub f_hz: f64,
    /// −Re s/|s| [-].
    pub zeta: f64,
}

/// Eigenvalues of a real square matrix whose states have very different scales (m, C, V·s):
/// diagonal balancing (Parlett–Reinsch, powers of 2) before a Schur decomposition with a
/// bounded number of iterations and a deflation tolerance of 1e-13 (nalgebra's Schur stalls
/// on repeated roots such as the triple −K_fl when asked for machine precision).
pub fn eigenvalues<const N: usize>(
    a: &SMatrix<f64, N, N>,
) -> Result<Vec<Complex<f64>>, TripodError> {
    let mut m = *a;
    for _ in 0..100 {
        let mut converged = true;
        for i in 0..N {
            let c: f64 = (0..N).filter(|&j| j != i).map(|j| m[(j, i)].abs()).sum();
            let r: f64 = (0..N).filter(|&j| j != i).map(|j| m[(i, j)].abs()).sum();
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let (mut f, mut cc, mut rr) = (1.0, c, r);
            while cc < rr / 2.0 {
                cc *= 2.0;
                rr /= 2.0;
                f *= 2.0;
            }
            while cc > rr * 2.0 {
                cc /= 2.0;
                rr *= 2.0;
                f /= 2.0;
            }
            if cc + rr < 0.95 * (c + r) {
                converged = false;
                for j in 0..N {
                    m[(i, j)] /= f;
                    m[(j, i)] *= f;
                }
            }
        }
        if converged {
            break;
        }
    }
    let dm = nalgebra::DMatrix::from_iterator(N, N, m.iter().copied());
    let schur = nalgebra::linalg::Schur::try_new(dm, 1e-13, 100_000)
        .ok_or_else(|| TripodError::Singular("eigenvalue iteration (did not converge)".into()))?;
    Ok(schur.complex_eigenvalues().iter().copied().collect())
}

impl ElectromechModel {
    /// Build (27) from the mechanical model and the APA parameters (α_pzt, C̄, R_e). The
    /// mechanical model's k_p must be the APA's constant-charge stiffness.
    pub fn new(mech: MechanicalModel, apa: &ApaParams) -> Result<Self, TripodError> {
        let (alpha, c_bar, r_e) = (
            apa.charge_gain_m_per_c,
            apa.capacitance_f,
            apa.resistance_ohm,
        );
        let t = mech.transform.t_f;
        let t_inv = mech.transform.t_f_inv;
        let m = mech.m;
        let m_inv = inv(&m, "M")?;
        let eye = Matrix3::identity();
        let h0 = mech.b1() * t_inv * alpha;
        let h1 = m_inv * (t * mech.a2_inv() * t.transpose() + mech.d);
        let h2 = m_inv * mech.c_v;
        let h3 = m_inv * t * mech.a2_inv() * mech.a1() * alpha;
        let h4 = (mech.b2() * t.transpose() * alpha + h0 * mech.d - h0 * m * h1) / r_e;
        let h5 = (h0 * mech.c_v - h0 * m * h2) / r_e;
        let h6 = (eye / c_bar + h0 * m * h3) / r_e;
        let h7 = eye / r_e;
        let mut a = SMatrix::<f64, 9, 9>::zeros();
        a.fixed_view_mut::<3, 3>(0, 3).copy_from(&eye);
        a.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-h1));
        a.fixed_view_mut::<3, 3>(3, 3).copy_from(&(-h2));
        a.fixed_view_mut::<3, 3>(3, 6).copy_from(&h3);
        a.fixed_view_mut::<3, 3>(6, 0).copy_from(&(-h4));
        a.fixed_view_mut::<3, 3>(6, 3).copy_from(&(-h5));
        a.fixed_view_mut::<3, 3>(6, 6).copy_from(&(-h6));
        let mut b_v = SMatrix::<f64, 9, 3>::zeros();
        b_v.fixed_view_mut::<3, 3>(6, 0).copy_from(&h7);
        let mut b_f = SMatrix::<f64, 9, 3>::zeros();
        b_f.fixed_view_mut::<3, 3>(3, 0).copy_from(&m_inv);
        Ok(ElectromechModel {
            mech,
            alpha,
            c_bar,
            r_e,
            h: [h0, h1, h2, h3, h4, h5, h6, h7],
            a_ss: a,
            b_v,
            b_f,
        })
    }

    /// All nine poles of (27) with V as the input (voltage held: short circuit).
    pub fn poles(&self) -> Result<Vec<Pole>, TripodError> {
        let mut p: Vec<Pole> = eigenvalues(&self.a_ss)?
            .into_iter()
            .map(|s| Pole {
                s,
                f_hz: s.norm() / (2.0 * std::f64::consts::PI),
                zeta: -s.re / s.norm(),
            })
            .collect();
        p.sort_by(|a, b| a.f_hz.total_cmp(&b.f_hz));
        Ok(p)
    }

    /// The three lightly damped mechanical poles (Im > 0), ascending frequency.
    pub fn mechanical_poles(&self) -> Result<Vec<Pole>, TripodError> {
        Ok(self
            .poles()?
            .into_iter()
            .filter(|p| p.s.im > 1e-9)
            .collect())
    }

    /// The three real electrical poles [1/s], ascending (most negative first).
    pub fn electrical_poles(&self) -> Result<Vec<f64>, TripodError> {
        let mut e: Vec<f64> = self
            .poles()?
            .into_iter()
            .filter(|p| p.s.im.abs() <= 1e-9)
            .map(|p| p.s.re)
            .collect();
        e.sort_by(f64::total_cmp);
        Ok(e)
    }

    /// Platform acceleration ẍ = −H1x − H2ẋ + H3q (+ M⁻¹f_ext) [m/s², rad/s²].
    pub fn acceleration(
        &self,
        x: &Vector3<f64>,
        xd: &Vector3<f64>,
        q: &Vector3<f64>,
        f_ext: &Vector3<f64>,
    ) -> Vector3<f64> {
        -self.h[1] * x - self.h[2] * xd + self.h[3] * q + self.b_f.fixed_view::<3, 3>(3, 0) * f_ext
    }

    /// Beam (actuator) forces F1 of the three lines for platform position `x` and charges
    /// `q`: F1 = B1·F + B2·x_i with the line loads F = (A1·αq − x_i)/A2 (Eqs. 9, 18) [N].
    pub fn beam_forces(&self, x: &Vector3<f64>, q: &Vector3<f64>) -> Vector3<f64> {
        let xa = self.mech.transform.lines_from_platform(x);
        Vector3::from_fn(|i, _| {
            let l = &self.mech.lines[i];
            let f = (l.a1 * self.alpha * q[i] - xa[i]) / l.a2;
            l.beam_force(f, xa[i])
        })
    }

    /// APA elongations δp − F1/k_p (what the strain gauges see) [m].
    pub fn apa_elongations(&self, x: &Vector3<f64>, q: &Vector3<f64>) -> Vector3<f64> {
        let f1 = self.beam_forces(x, q);
        Vector3::from_fn(|i, _| self.mech.lines[i].apa_elongation(self.alpha * q[i], f1[i]))
    }

    /// Charges that hold the platform at rest at `x` with f_ext = 0: H3·q = H1·x [C].
    pub fn static_charge(&self, x: &Vector3<f64>) -> Result<Vector3<f64>, TripodError> {
        Ok(inv(&self.h[3], "H3")? * self.h[1] * x)
    }

    /// The voltage-held (short-circuit) quasi-static mechanical model: the same platform on
    /// lines whose APA stiffness is k_E = (1/k_p + α²C̄)⁻¹.
    pub fn short_circuit_mechanics(&self) -> Result<MechanicalModel, TripodError> {
        let chi = self.alpha * self.alpha * self.c_bar;
        let lines = self
            .mech
            .lines
            .map(|l| l.with_apa_stiffness(1.0 / (1.0 / l.k_p + chi)));
        self.mech.with_lines(lines)
    }
}

#[cfg(test)]
mod tests {
    use super::super::geometry::TripodGeometry;
    use super::*;

    const URDF: &str = include_str!("../../../../urdf/tripod_3axis.urdf");

    fn model() -> ElectromechModel {
        let g = TripodGeometry::from_urdf(URDF, "t.urdf").unwrap();
        let apa = ApaParams::default();
        let mech = MechanicalModel::new(&g, apa.stiffness_n_per_m, 0.0, 0.0).unwrap();
        ElectromechModel::new(mech, &apa).unwrap()
    }

    #[test]
    fn appendix_b_h_terms_reduce_to_the_line_relations() {
        let e = model();
        let m = &e.mech;
        // H4 = R⁻¹α(B2 − B1A2⁻¹)T_fᵀ, H5 = 0, H6 = R⁻¹(C̄⁻¹ + α²B1A1A2⁻¹) (docs/papers.md §2(b)).
        let h4 = (m.b2() - m.b1() * m.a2_inv()) * m.transform.t_f.transpose() * (e.alpha / e.r_e);
        assert!((e.h[4] - h4).norm() < 1e-9 * h4.norm());
        assert!(e.h[5].norm() < 1e-9 * e.h[4].norm());
        let h6 = (Matrix3::identity() / e.c_bar + m.b1() * m.a1() * m.a2_inv() * e.alpha.powi(2))
            / e.r_e;
        assert!((e.h[6] - h6).norm() < 1e-9 * h6.norm());
    }

    #[test]
    fn q_equation_is_eq25_with_the_beam_force() {
        // R q̇ + q/C̄ + α F1 = V at an arbitrary state, with F1 from Eqs. 9 and 18 and ẍ from
        // the state: the (x, ẋ, q) rows of A_ss are exactly Eq. 25.
        let e = model();
        let x = Vector3::new(4e-6, 2e-5, -3e-5);
        let xd = Vector3::new(1e-3, -2e-3, 5e-3);
        let q = Vector3::new(1e-5, 2e-5, 1.5e-5);
        let v = Vector3::new(30.0, 50.0, 40.0);
        let mut s = SMatrix::<f64, 9, 1>::zeros();
        s.fixed_rows_mut::<3>(0).copy_from(&x);
        s.fixed_rows_mut::<3>(3).copy_from(&xd);
        s.fixed_rows_mut::<3>(6).copy_from(&q);
        let ds = e.a_ss * s + e.b_v * v;
        let qd: Vector3<f64> = ds.fixed_rows::<3>(6).into_owned();
        let resid = qd * e.r_e + q / e.c_bar + e.beam_forces(&x, &q) * e.alpha - v;
        assert!(resid.norm() < 1e-9 * v.norm(), "{resid}");
    }

    #[test]
    fn voltage_held_poles_equal_the_short_circuit_mechanics() {
        let e = model();
        let sc = e
            .short_circuit_mechanics()
            .unwrap()
            .dof_frequencies_hz()
            .unwrap();
        let mut sc_sorted = sc.to_vec();
        sc_sorted.sort_by(f64::total_cmp);
        let mp = e.mechanical_poles().unwrap();
        assert_eq!(mp.len(), 3);
        for (p, f) in mp.iter().zip(&sc_sorted) {
            // Quasi-static elimination of q is exact to (ω/p_e)² ≈ 1 %.
            assert!((p.f_hz / f - 1.0).abs() < 0.01, "{} vs {}", p.f_hz, f);
        }
        let oc = e.mech.dof_frequencies_hz().unwrap();
        assert!(oc.iter().zip(&sc).all(|(o, s)| s < o));
        assert_eq!(e.electrical_poles().unwrap().len(), 3);
    }
}
