//! The analytical lever model of paper 000 (Eqs. 10–13), evaluated with quantities from the FE
//! solution, to check it against the FE and to expose a misprint.
//!
//! Moment balance of lever 1 about its pivot a (Eq. 11 with the hinge moments M = k_θ·Δθ):
//! k_k·δ_ky·|ak| = δθ_a·(k_θa + λ_k k_θk + λ_b k_θb) + k_by·δ_by·|ab|, with δ_by = λ_a·|ab|·δθ_a
//! gives Eq. 12 exactly. Substituting δθ_a = δ_ky/(λ_a′·|ak|) instead gives
//! δ_by/δ_ky = [λ_a′ k_k |ak|² − Σ] / (λ_a′ k_by |ak||ab|):
//! the printed Eq. 13 has |ab|² where this derivation has |ak|² — which is why docs/papers.md
//! finds (12) and (13) not algebraically the same. Both forms are implemented.

use nalgebra::DVector;

use super::model::{PlanarError, PlanarModel, CHAINS};

/// Inputs of Eqs. 12–13 [SI].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LeverModelInputs {
    /// Input arm |ak| [m].
    pub ak: f64,
    /// Output arm |ab| [m].
    pub ab: f64,
    /// Hinge rotational stiffnesses k_θa, k_θk, k_θb [N·m/rad].
    pub k_theta: [f64; 3],
    /// Input-point stiffness k_k = F_k/δ_ky [N/m].
    pub k_k: f64,
    /// Output-point stiffness k_by = f_b/δ_by [N/m].
    pub k_by: f64,
    /// λ_a = δ_by/(|ab| δθ_a), λ_k, λ_b (hinge rotations over δθ_a), λ_a′ = δ_ky/(|ak| δθ_a) [-].
    pub lambda: [f64; 4],
}

impl LeverModelInputs {
    fn sum(&self) -> f64 {
        let [la, lk, lb, _] = self.lambda;
        let _ = la;
        self.k_theta[0] + lk * self.k_theta[1] + lb * self.k_theta[2]
    }

    /// Eq. 12: δ_by/δ_ky [-].
    pub fn eq12(&self) -> f64 {
        let la = self.lambda[0];
        la * self.k_k * self.ak * self.ab / (self.sum() + la * self.k_by * self.ab * self.ab)
    }

    /// Eq. 13 as printed (|ab|² in the numerator) [-].
    pub fn eq13_printed(&self) -> f64 {
        let l = self.lambda[3];
        (l * self.k_k * self.ab * self.ab - self.sum()) / (l * self.k_by * self.ak * self.ab)
    }

    /// Eq. 13 as derived (|ak|² in the numerator) [-].
    pub fn eq13_derived(&self) -> f64 {
        let l = self.lambda[3];
        (l * self.k_k * self.ak * self.ak - self.sum()) / (l * self.k_by * self.ak * self.ab)
    }

    /// The same inputs under the paper's assumption λ_k = λ_b = 1.
    pub fn paper_assumption(&self) -> Self {
        let mut s = *self;
        s.lambda[1] = 1.0;
        s.lambda[2] = 1.0;
        s
    }
}

/// Eqs. 12–13 inputs of chain `chain`'s lever 1 from the FE solution with that port displaced
/// by `port` [m] and the others blocked.
pub fn lever1_inputs(
    model: &PlanarModel,
    chain: usize,
    port: f64,
) -> Result<LeverModelInputs, PlanarError> {
    let r = model.reduced();
    let prescribed: Vec<(usize, f64)> = (0..CHAINS)
        .map(|i| {
            (
                model.port_coordinate(&r, i),
                if i == chain { port } else { 0.0 },
            )
        })
        .collect();
    let (q, reactions) = r.solve_prescribed(
        &DVector::zeros(3 * model.mech.frame.node_count()),
        &prescribed,
    )?;
    let d = r.expand(&q);
    let c = &model.chains[chain];
    let n = chain + 1;
    let hinge = |name: String| {
        model
            .mech
            .hinges
            .get(&name)
            .copied()
            .ok_or_else(|| PlanarError::Missing {
                source_name: model.urdf.source_name.clone(),
                what: format!("hinge {name}"),
            })
    };
    let (ha, hk, hb) = (
        hinge(format!("hinge_a{n}"))?,
        hinge(format!("hinge_k{n}"))?,
        hinge(format!("hinge_b{n}"))?,
    );
    let rot =
        |h: &crate::fe::mechanism::HingeInfo| d[3 * h.child_node + 2] - d[3 * h.parent_node + 2];
    let kt = |h: &crate::fe::mechanism::HingeInfo| h.hinge.compliance().rotational_stiffness();
    let f = &model.mech.frame;
    let dist = |a: usize, b: usize| {
        let (pa, pb) = (f.position(a), f.position(b));
        (pa[0] - pb[0]).hypot(pa[1] - pb[1])
    };
    let (ak, ab) = (
        dist(c.lever1[0], c.lever1[1]),
        dist(c.lever1[0], c.lever1[2]),
    );
    let mut normal = [-c.lever1_dir[1], c.lever1_dir[0]];
    if PlanarModel::along(&d, c.lever1[1], normal) < 0.0 {
        normal = [-normal[0], -normal[1]];
    }
    let d_ky = PlanarModel::along(&d, c.lever1[1], normal);
    let d_by = PlanarModel::along(&d, c.lever1[2], normal);
    // Lever-1 rotation at a (hinge a: ground → lever); hinge k: rod → lever; hinge b: lever → link.
    let th_a = rot(&ha);
    let (lk, lb) = (rot(&hk) / th_a, -rot(&hb) / th_a);
    let k_theta = [kt(&ha), kt(&hk), kt(&hb)];
    let f_k = reactions[chain].abs();
    // Eq. 11 about a gives the output force f_b.
    let sum = k_theta[0] + lk * k_theta[1] + lb * k_theta[2];
    let f_b = (f_k * ak - sum * th_a.abs()) / ab;
    Ok(LeverModelInputs {
        ak,
        ab,
        k_theta,
        k_k: f_k / d_ky,
        k_by: f_b / d_by,
        lambda: [d_by / (ab * th_a.abs()), lk, lb, d_ky / (ak * th_a.abs())],
    })
}
