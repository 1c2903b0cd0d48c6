//! The effects of a closed-loop axis, each a force term of the rigid-body model
//! M·q̈ = g_τ·ν + f_ext − F_v·q̇ − F_c·tanh(q̇/v_s) − f_0 that the nominal model (a bare mass on
//! the drive) leaves out: the mass error ΔM, viscous friction F_v, Coulomb friction F_c and the
//! force offset f_0. A drive-gain error is not a candidate: it scales every term of the model
//! at once, so it cannot be told apart from the others from the position and the command
//! (the data set's g_τ is the reference the published parameters are expressed in).

use super::spec::ClosedLoopSpec;
pub use super::spec::AXIS_EFFECT_IDS;
use crate::discovery::candidate::{Candidate, DataStats};
use crate::discovery::diagnostics::{rate, rms};
use crate::discovery::effect::{Effect, Form};
use crate::discovery::model::ReplayModel;

/// True for the forms a closed-loop axis runs.
pub fn is_axis_form(form: &Form) -> bool {
    matches!(
        form,
        Form::AxisMass | Form::AxisViscous | Form::AxisCoulomb { .. } | Form::AxisOffset
    )
}

/// The rigid-body parameters of the axis: the nominal mass with the effects applied.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisParams {
    /// Moving mass M [kg].
    pub mass_kg: f64,
    /// Viscous friction F_v [N·s/m].
    pub fv_n_s_per_m: f64,
    /// Coulomb friction F_c [N].
    pub fc_n: f64,
    /// Smoothing velocity of the Coulomb term [m/s].
    pub v_s_m_per_s: f64,
    /// Force offset f_0 [N].
    pub offset_n: f64,
}

impl AxisParams {
    /// The parameters of `spec` with `effects` (non-axis effects are ignored here; the
    /// model's validation refuses them). `None` if the mass is not positive.
    pub fn new(spec: &ClosedLoopSpec, effects: &[Effect]) -> Option<Self> {
        let mut p = AxisParams {
            mass_kg: spec.mass_kg,
            fv_n_s_per_m: 0.0,
            fc_n: 0.0,
            v_s_m_per_s: spec.coulomb_smoothing_m_per_s,
            offset_n: 0.0,
        };
        for e in effects {
            let v = *e.params.first()?;
            match &e.form {
                Form::AxisMass => p.mass_kg += v,
                Form::AxisViscous => p.fv_n_s_per_m += v,
                Form::AxisCoulomb { v_s_m_per_s } => {
                    p.fc_n += v;
                    p.v_s_m_per_s = *v_s_m_per_s;
                }
                Form::AxisOffset => p.offset_n += v,
                _ => {}
            }
        }
        (p.mass_kg > 0.0 && p.v_s_m_per_s > 0.0).then_some(p)
    }

    /// The friction and offset force opposing the drive at velocity `v` [m/s] → [N].
    pub fn resisting_force(&self, v: f64) -> f64 {
        self.fv_n_s_per_m * v + self.fc_n * (v / self.v_s_m_per_s).tanh() + self.offset_n
    }

    /// ∂(resisting force)/∂v at `v` [N·s/m].
    pub fn resisting_slope(&self, v: f64) -> f64 {
        let c = (v / self.v_s_m_per_s).cosh();
        self.fv_n_s_per_m + self.fc_n / (self.v_s_m_per_s * c * c)
    }
}

/// The axis candidates not yet in `present`, started at zero with scales from the data: the
/// force scale is g_τ × the RMS of the recorded command, the velocity scale the RMS rate of
/// the reference. Bounds are wide (a sign error shows as a negative friction, not as a
/// parameter stuck at zero).
pub fn candidates(
    model: &ReplayModel,
    spec: &ClosedLoopSpec,
    d: &DataStats,
    present: &[Effect],
) -> Vec<Candidate> {
    let act = &model.actuators[0].name;
    let cmd_rms = model.sensor_index(act).map_or(1.0, |s| d.meas_rms[s]);
    let force = (spec.drive_gain_n_per_cmd * cmd_rms).max(1e-9);
    let n_act = model.n_act();
    let v_rms = d
        .cmd
        .get(n_act)
        .map_or(1.0, |q| rms(&rate(q, d.dt_s)))
        .max(1e-9);
    let m = spec.mass_kg;
    let big = 1e3 * force;
    let list = [
        ("mass_error", Form::AxisMass, 0.05 * m, (-0.9 * m, 10.0 * m)),
        (
            "viscous_friction",
            Form::AxisViscous,
            0.05 * force / v_rms,
            (-big / v_rms, big / v_rms),
        ),
        (
            "coulomb_friction",
            Form::AxisCoulomb {
                v_s_m_per_s: spec.coulomb_smoothing_m_per_s,
            },
            0.05 * force,
            (-big, big),
        ),
        ("force_offset", Form::AxisOffset, 0.05 * force, (-big, big)),
    ];
    list.into_iter()
        .filter(|(id, _, _, _)| !present.iter().any(|e| e.id == *id && e.component == *act))
        .map(|(id, form, scale, bounds)| Candidate {
            effect: Effect::new(id, act, form, vec![0.0]),
            starts: vec![vec![0.0]],
            scale: vec![scale],
            bounds: vec![bounds],
        })
        .collect()
}

/// Derived parameters of an axis effect for the report: the total moving mass M = M_nom + ΔM
/// of `mass_error` (same interval half-width: M_nom is fixed) as `mass_kg`.
pub fn derived(model: &ReplayModel, e: &Effect, ci_half: &[f64]) -> Option<(String, f64, f64)> {
    let spec = model.closed_loop.as_ref()?;
    match e.form {
        Form::AxisMass => Some((
            "mass_kg".into(),
            spec.mass_kg + e.params.first()?,
            *ci_half.first()?,
        )),
        _ => None,
    }
}
