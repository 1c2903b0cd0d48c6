//! Restricted-DOF stiffness (x, y, θz) of the platform — paper 001 Eqs. 20–22 — the
//! resonances they give and the two sizing rules of §5.1.
//!
//! - Longitudinal line stiffness (Eq. 22, Fig. 4), a force F_l at the pillar top with the
//!   lever rotation ψ = α2 = α3, the pillar rotation φ = α5, α4 = φ − ψ and x_l = L3·φ − ã·ψ:
//!   minimising ½K′ψ² + ½k_b,4(φ − ψ)² + ½k_b,5φ² (K′ = k_b,2 + k_b,3 + k_e1·a²) gives
//!   k_l = [k_b,4·k_b,5 + (k_b,4 + k_b,5)K′] / [k_b,4(L3 − ã)² + k_b,5·ã² + K′·L3²]
//!   (docs/papers.md §2(b); the k_b,5·ã² term is the digest's derivation).
//! - Transversal line stiffness (Eqs. 23–24, Fig. 5): the closed form is lost in the print.
//!   It is computed from the flexure compliance network of one line
//!   ([`super::line_network::line_stiffness`]), with every flexure's torsion and
//!   third-direction bending and the APA mount.
//! - Eq. 20 as printed: k_x ≈ k_l·2cos(π/6) + k_t(1 + 2sin(π/6)), k_y ≈ k_l(1 + 2sin(π/6)) +
//!   k_t·2cos(π/6), k_θz ≈ k_l·3sin(π/6) + k_t·3cos(π/6). The projections are linear in
//!   cos/sin (not squared) and k_θz lacks the r² of N·m/rad; kept to show what it gives.
//! - The consistent projection used for the checks: K = Σ_i J_iᵀ(k_l d_i d_iᵀ + k_t n_i n_iᵀ)J_i
//!   over (x, y, θz), J_i mapping the platform motion to the horizontal motion of the
//!   attachment i, d_i/n_i the longitudinal/transversal directions. For three lines at 120°
//!   it is isotropic, k_x = k_y = 1.5(k_l + k_t), and k_θz = 3r²·k_t for radial lines.

use nalgebra::{DMatrix, Matrix3, Matrix6};

use super::actuation_line::ActuationLine;
use super::dynamics::MechanicalModel;
use super::geometry::{LineGeometry, TripodGeometry};
use super::line_network::{line_stiffness, Network};
use super::TripodError;
use crate::modal::modes;

/// Longitudinal stiffness of one line, Eq. 22 [N/m].
pub fn longitudinal_stiffness_eq22(g: &LineGeometry, line: &ActuationLine) -> f64 {
    let f = &g.flexures;
    let (kb4, kb5) = (f[3].stiffness.k_b, f[4].stiffness.k_b);
    let kp = f[1].stiffness.k_b + f[2].stiffness.k_b + line.k_e1 * line.a * line.a;
    let (l3, at) = (g.l3, g.a_tilde);
    (kb4 * kb5 + (kb4 + kb5) * kp) / (kb4 * (l3 - at).powi(2) + kb5 * at * at + kp * l3 * l3)
}

/// Eq. 20 exactly as printed: (k_x [N/m], k_y [N/m], k_θz [as printed: N/m, lacks r²]).
pub fn eq20_as_printed(k_l: f64, k_t: f64) -> (f64, f64, f64) {
    let (c, s) = (
        (std::f64::consts::PI / 6.0).cos(),
        (std::f64::consts::PI / 6.0).sin(),
    );
    (
        k_l * 2.0 * c + k_t * (1.0 + 2.0 * s),
        k_l * (1.0 + 2.0 * s) + k_t * 2.0 * c,
        k_l * 3.0 * s + k_t * 3.0 * c,
    )
}

/// Restricted stiffness over (x, y, θz) from per-line longitudinal and transversal stiffness
/// by consistent projection [N/m, N/rad, N·m/rad].
pub fn projected_stiffness(g: &TripodGeometry, k_l: &[f64; 3], k_t: &[f64; 3]) -> Matrix3<f64> {
    let mut k = Matrix3::zeros();
    for (i, l) in g.lines.iter().enumerate() {
        let p = l.attachment;
        // Horizontal displacement of the attachment for (x, y, θz): (x − θz·p_y, y + θz·p_x).
        let j = nalgebra::Matrix2x3::new(1.0, 0.0, -p.y, 0.0, 1.0, p.x);
        let d = l.longitudinal.xy().normalize();
        let n = l.transversal().xy().normalize();
        let kl = d * d.transpose() * k_l[i] + n * n.transpose() * k_t[i];
        k += j.transpose() * kl * j;
    }
    k
}

/// Per-line restricted stiffness: Eq. 22, the network's longitudinal and transversal values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineRestricted {
    /// k_l^al from Eq. 22 [N/m].
    pub longitudinal_eq22: f64,
    /// k_l^al from the flexure network [N/m].
    pub longitudinal_network: f64,
    /// k_t^al from the flexure network (the lost Eq. 24) [N/m].
    pub transversal_network: f64,
}

/// Eq. 22 and the network for every line, APA stiffness `k_p` [N/m].
pub fn line_restricted(g: &TripodGeometry, k_p: f64) -> Result<[LineRestricted; 3], TripodError> {
    let mut out = [LineRestricted {
        longitudinal_eq22: 0.0,
        longitudinal_network: 0.0,
        transversal_network: 0.0,
    }; 3];
    for (o, l) in out.iter_mut().zip(&g.lines) {
        let s = line_stiffness(l, k_p)?;
        o.longitudinal_eq22 = longitudinal_stiffness_eq22(l, &ActuationLine::from_geometry(l, k_p));
        o.longitudinal_network = s.longitudinal;
        o.transversal_network = s.transversal;
    }
    Ok(out)
}

/// Mass and inertia seen by the restricted DOF: the platform plus a third of each pillar (a
/// rod pivoting at its foot) at the attachment radius. (m_xy [kg], J_z [kg·m²]).
pub fn restricted_inertia(g: &TripodGeometry) -> (f64, f64) {
    let mut m = g.platform.mass;
    let mut jz = g.platform.jz;
    for l in &g.lines {
        let mp = l.masses.pillar_kg / 3.0;
        m += mp;
        jz += mp * l.radius().powi(2);
    }
    (m, jz)
}

/// Natural frequencies of (x, y, θz) for the restricted stiffness `k` [Hz].
pub fn restricted_frequencies_hz(
    g: &TripodGeometry,
    k: &Matrix3<f64>,
) -> Result<[f64; 3], TripodError> {
    let (m, jz) = restricted_inertia(g);
    let mm = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![m, m, jz]));
    let kk = DMatrix::from_iterator(3, 3, k.iter().copied());
    let md = modes(&mm, &kk)?;
    let f = md.frequencies_hz();
    Ok([f[0], f[1], f[2]])
}

/// The full 6×6 platform stiffness of the flexure network at the platform centre, DOF
/// (x, y, z, θx, θy, θz), APA stiffness `k_p` [N/m].
pub fn network_platform_stiffness(
    g: &TripodGeometry,
    k_p: f64,
) -> Result<Matrix6<f64>, TripodError> {
    let (net, platform) = Network::tripod(g, k_p);
    net.condensed(platform, &g.platform.centre)
}

/// Natural frequencies of the 6-DOF network model [Hz], split into the modes dominated by
/// the principal DOF (z, θx, θy) and by the restricted ones (x, y, θz); mass: the principal
/// block of `mech.m` and [`restricted_inertia`].
pub fn network_frequencies_hz(
    g: &TripodGeometry,
    mech: &MechanicalModel,
    k_p: f64,
) -> Result<([f64; 3], [f64; 3]), TripodError> {
    let k6 = network_platform_stiffness(g, k_p)?;
    let (m_r, jz) = restricted_inertia(g);
    let mut m6 = DMatrix::zeros(6, 6);
    m6[(0, 0)] = m_r;
    m6[(1, 1)] = m_r;
    m6[(5, 5)] = jz;
    for i in 0..3 {
        for j in 0..3 {
            m6[(2 + i, 2 + j)] = mech.m[(i, j)];
        }
    }
    let kk = DMatrix::from_iterator(6, 6, k6.iter().copied());
    let md = modes(&m6, &kk)?;
    let f = md.frequencies_hz();
    let (mut principal, mut restricted) = ([0.0; 3], [0.0; 3]);
    let (mut np, mut nr) = (0, 0);
    for (k, fk) in f.iter().enumerate() {
        let share: Vec<f64> = (0..6)
            .map(|i| m6[(i, i)] * md.shapes[(i, k)].powi(2))
            .collect();
        let dof = (0..6)
            .max_by(|&a, &b| share[a].total_cmp(&share[b]))
            .unwrap();
        if (2..5).contains(&dof) && np < 3 {
            principal[dof - 2] = *fk;
            np += 1;
        } else if nr < 3 {
            restricted[nr] = *fk;
            nr += 1;
        }
    }
    Ok((principal, restricted))
}

/// The two sizing rules of paper 001 §5.1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SizingCheck {
    /// Principal resonances (z, θx, θy) of the mechanical model (17) [Hz].
    pub principal_hz: [f64; 3],
    /// Restricted resonances (x, y, θz) of the network model [Hz].
    pub restricted_hz: [f64; 3],
    /// Stroke loss of the worst line at zero load, APA held at constant charge [-].
    pub stroke_loss_open_circuit: f64,
    /// Stroke loss of the worst line at zero load, APA voltage-driven (k_E) [-].
    pub stroke_loss_voltage_driven: f64,
}

impl SizingCheck {
    /// Rule 1: principal resonances above 100 Hz and below every restricted one.
    pub fn rule1_holds(&self) -> bool {
        let pmin = self
            .principal_hz
            .iter()
            .cloned()
            .fold(f64::INFINITY, f64::min);
        let pmax = self.principal_hz.iter().cloned().fold(0.0, f64::max);
        let rmin = self
            .restricted_hz
            .iter()
            .cloned()
            .fold(f64::INFINITY, f64::min);
        pmin > 100.0 && pmax < rmin
    }

    /// Rule 2: stroke reduction due to the system stiffness below 20 %.
    pub fn rule2_holds(&self) -> bool {
        self.stroke_loss_open_circuit
            .max(self.stroke_loss_voltage_driven)
            < 0.20
    }
}

/// Evaluate the sizing rules for the model `mech` on geometry `g`; `k_e` is the APA's
/// voltage-driven stiffness [N/m].
pub fn sizing_check(
    g: &TripodGeometry,
    mech: &MechanicalModel,
    k_e: f64,
) -> Result<SizingCheck, TripodError> {
    let k_p = mech.lines[0].k_p;
    let (_, restricted) = network_frequencies_hz(g, mech, k_p)?;
    let worst = |lines: &[ActuationLine]| lines.iter().map(|l| l.stroke_loss()).fold(0.0, f64::max);
    let driven: Vec<ActuationLine> = mech
        .lines
        .iter()
        .map(|l| l.with_apa_stiffness(k_e))
        .collect();
    Ok(SizingCheck {
        principal_hz: mech.dof_frequencies_hz()?,
        restricted_hz: restricted,
        stroke_loss_open_circuit: worst(&mech.lines),
        stroke_loss_voltage_driven: worst(&driven),
    })
}

/// Helper for tests and the docs: the (x, y) translational part of a 3×3 restricted matrix is
/// isotropic if k_xx = k_yy and k_xy = 0 (relative tolerance `tol`).
pub fn is_isotropic(k: &Matrix3<f64>, tol: f64) -> bool {
    let s = k[(0, 0)].abs().max(k[(1, 1)].abs());
    (k[(0, 0)] - k[(1, 1)]).abs() < tol * s && k[(0, 1)].abs() < tol * s
}

#[cfg(test)]
mod tests {
    use super::*;

    const URDF: &str = include_str!("../../../../urdf/tripod_3axis.urdf");

    fn geom() -> TripodGeometry {
        TripodGeometry::from_urdf(URDF, "t.urdf").unwrap()
    }

    #[test]
    fn eq22_agrees_with_the_network_and_projection_is_isotropic() {
        let g = geom();
        let lr = line_restricted(&g, 2.0e6).unwrap();
        for l in &lr {
            let rel = l.longitudinal_network / l.longitudinal_eq22 - 1.0;
            assert!(
                rel.abs() < 0.03,
                "network {} vs Eq. 22 {}",
                l.longitudinal_network,
                l.longitudinal_eq22
            );
        }
        let kl = [lr[0].longitudinal_network; 3];
        let kt = [lr[0].transversal_network; 3];
        let k = projected_stiffness(&g, &kl, &kt);
        assert!(is_isotropic(&k, 1e-9));
        assert!((k[(0, 0)] - 1.5 * (kl[0] + kt[0])).abs() < 1e-6 * k[(0, 0)]);
        assert!((k[(2, 2)] - 3.0 * 0.12f64.powi(2) * kt[0]).abs() < 1e-6 * k[(2, 2)]);
        // As printed, Eq. 20 is not isotropic although the tripod is three-fold symmetric.
        let (kx, ky, _) = eq20_as_printed(kl[0], kt[0]);
        assert!((kx - ky).abs() > 0.01 * kx);
    }

    #[test]
    fn network_principal_block_matches_the_reduced_model() {
        let g = geom();
        let mech = MechanicalModel::new(&g, 2.0e6, 0.0, 0.0).unwrap();
        let k6 = network_platform_stiffness(&g, 2.0e6).unwrap();
        let k = mech.k();
        for i in 0..3 {
            let rel = k6[(2 + i, 2 + i)] / k[(i, i)] - 1.0;
            assert!(
                rel.abs() < 0.04,
                "DOF {i}: network {} vs (17) {}",
                k6[(2 + i, 2 + i)],
                k[(i, i)]
            );
        }
    }
}
