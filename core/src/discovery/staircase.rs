//! The one model error a difference-based noise estimate cannot tell from sensor noise: a
//! DAC's staircase. Where the command changes by more than a code step per sample, the
//! rounding error Q(u) − u of an output DAC is white and stationary, and it reaches the
//! sensor through a quasi-static line unfiltered, so the third differences of the reading
//! and of the nominal residual both carry it (an APA amplifier's 11-bit DAC: 40 nm of
//! displacement beside a 1.5 nm strain gauge). It is nevertheless a deterministic function
//! of the recorded command. So on every line with a quantisation candidate the noise is also
//! estimated on the residual of the nominal model with the command rounded at each step of
//! that candidate's grid (no fit), and the smallest estimate stands: like the other two, each
//! can only be inflated by what is not noise.

use super::data::Prepared;
use super::effect::Effect;
use super::evidence::residual;
use super::library::{candidates, DataStats};
use super::model::ReplayModel;
use super::noise::third_difference_scale;
use super::simulate::{simulate, Sim};

/// Per sensor, the smallest third-difference noise scale of the residuals of `fixed` with
/// each quantisation step of the library's grid added [sensor unit] (`None` where no line
/// has a quantisation candidate or no replay is finite).
pub fn staircase_scales(
    model: &ReplayModel,
    data: &Prepared,
    fixed: &[Effect],
    nominal: &Sim,
) -> Vec<Option<f64>> {
    let mut best: Vec<Option<f64>> = vec![None; model.sensors.len()];
    // Only an electrical drive (V or A) has a DAC; skip building the library otherwise.
    if !model
        .actuators
        .iter()
        .any(|a| matches!(a.cmd_unit.as_str(), "V" | "A"))
    {
        return best;
    }
    let res = residual(data, &nominal.meas);
    let stats = DataStats::of_training(data, nominal, &res);
    for c in candidates(model, &stats, fixed)
        .into_iter()
        .filter(|c| c.effect.id == "quantization")
    {
        for start in &c.starts {
            let mut effects = fixed.to_vec();
            let mut e = c.effect.clone();
            e.params = start.clone();
            effects.push(e);
            let Some(sim) = simulate(model, &effects, &data.sig) else {
                continue;
            };
            for (s, r) in residual(data, &sim.meas).iter().enumerate() {
                let v = third_difference_scale(r);
                if v.is_finite() && v > 0.0 && best[s].map_or(true, |b| v < b) {
                    best[s] = Some(v);
                }
            }
        }
    }
    best
}

/// Judge `data` against the noise its record gives from now on: the nominal replay's residual
/// with the DAC-staircase check ([`staircase_scales`] on `model`'s own effects), as `discover`
/// does before any candidate is tried.
pub fn estimate_noise(model: &ReplayModel, data: &mut Prepared, nominal: &Sim) {
    let staircase = staircase_scales(model, data, &model.effects, nominal);
    data.set_noise_from_data(&residual(data, &nominal.meas), &staircase);
}
