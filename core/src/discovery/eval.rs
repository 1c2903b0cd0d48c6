//! The hidden-effect suite shared by tests/discovery.rs and `flexstage eval-discovery`: generate
//! a record with hidden effects ([`super::generator`]), run discovery, score the answer.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::effect::EFFECT_IDS;
use super::generator::{
    draw, excitation_len, measure, physical_models, visibility, Generated, Hidden, DT_S,
    DURATION_S, EXCITATIONS, MIN_VISIBILITY,
};
use super::nominal::{build, StageFiles};
use super::report::DiscoveryReport;
use super::select::{discover, Options};
use super::DiscoveryError;

/// One scored case.
#[derive(Debug, Clone)]
pub struct CaseResult {
    /// Model id.
    pub model: String,
    /// Excitation kind.
    pub excitation: String,
    /// Hidden (id, component label).
    pub truth: Vec<(String, String)>,
    /// Found (id, component label), largest share of the discrepancy first.
    pub found: Vec<(String, String)>,
    /// Every hidden effect found with its component (for one effect: and it came first).
    pub correct: bool,
    /// Causes found that were not hidden.
    pub false_discoveries: usize,
    /// |fitted − truth|/|truth| of the compared parameter of the first hidden effect.
    pub param_rel_err: Option<f64>,
    /// Reduction of the held-out RMS excess over the noise floor, 1 − √(z_a² − 1)/√(z_b² − 1).
    pub excess_reduction: f64,
    /// Reduction of the held-out RMS itself, 1 − rms_after/rms_before.
    pub rms_reduction: f64,
    /// For a hidden displacement loss: was the DLM attribution right?
    pub attribution_ok: Option<bool>,
    /// The report.
    pub report: DiscoveryReport,
}

/// Generate a record of `model_id` with the hidden effects `ids` (empty = clean) for `seed`.
pub fn generate(
    files: &StageFiles,
    model_id: &str,
    ids: &[&str],
    seed: u64,
) -> Result<Generated, DiscoveryError> {
    generate_len(files, model_id, ids, seed, (DURATION_S / DT_S) as usize)
}

/// [`generate`] with `n` samples (at [`DT_S`]).
pub fn generate_len(
    files: &StageFiles,
    model_id: &str,
    ids: &[&str],
    seed: u64,
    n: usize,
) -> Result<Generated, DiscoveryError> {
    let model = build(model_id, files)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let split = Options::default().train.1;
    // An effect under the noise floor (visibility < MIN_VISIBILITY in the training or the
    // held-out part) cannot be found by any method: redraw it, and after a few tries the
    // excitation too. Two effects on the same component would be one effect.
    for _attempt in 0..8 {
        let kind = EXCITATIONS[rng.gen_range(0..EXCITATIONS.len())];
        let sig = excitation_len(&model, kind, n, &mut rng);
        let mut hidden: Vec<Hidden> = Vec::new();
        for id in ids {
            for _ in 0..6 {
                let h = draw(&model, id, &sig, &mut rng);
                if !hidden
                    .iter()
                    .any(|o| o.effect.component == h.effect.component)
                    && visibility(&model, &h, &sig, split) >= MIN_VISIBILITY
                {
                    hidden.push(h);
                    break;
                }
            }
        }
        if hidden.len() == ids.len() {
            let ts = measure(&model, &hidden, &sig, &mut rng);
            return Ok(Generated {
                model,
                hidden,
                excitation: kind.into(),
                ts,
            });
        }
    }
    Err(DiscoveryError::Model {
        model: model_id.into(),
        what: format!("the generator cannot hide a visible {ids:?} (seed {seed})"),
    })
}

fn label(id: &str, e: &super::effect::Effect) -> (String, String) {
    (id.to_string(), e.component_label())
}

/// Score a report against the generated truth.
pub fn score(g: &Generated, report: DiscoveryReport) -> CaseResult {
    let truth: Vec<(String, String)> = g
        .hidden
        .iter()
        .map(|h| label(&h.effect.id, &h.effect))
        .collect();
    let found: Vec<(String, String)> = report
        .causes
        .iter()
        .map(|c| (c.id.clone(), c.component.clone()))
        .collect();
    let correct = match truth.len() {
        0 => found.is_empty(),
        1 => found.first() == truth.first(),
        _ => truth.iter().all(|t| found.contains(t)),
    };
    let false_discoveries = found.iter().filter(|f| !truth.contains(f)).count();
    let param_rel_err = g.hidden.first().and_then(|h| {
        let (name, v) = h.compare.as_ref()?;
        let c = report
            .causes
            .iter()
            .find(|c| c.id == h.effect.id && c.component == h.effect.component_label())?;
        let fit = c.parameters.get(name)?.value;
        Some((fit - v).abs() / v.abs())
    });
    let z = |r: &DiscoveryReport, after: bool| {
        let s = if after {
            &r.residual_after
        } else {
            &r.residual_before
        };
        s.diagnostics
            .get("heldout_rms_over_noise")
            .copied()
            .unwrap_or(f64::NAN)
    };
    let (zb, za) = (z(&report, false), z(&report, true));
    let excess_reduction =
        1.0 - (za * za - 1.0).max(0.0).sqrt() / (zb * zb - 1.0).max(1e-12).sqrt();
    let rms_reduction =
        1.0 - report.residual_after.heldout_rms / report.residual_before.heldout_rms.max(1e-300);
    let attribution_ok = g.hidden.iter().find_map(|h| {
        let loc = h.location?;
        let c = report
            .causes
            .iter()
            .find(|c| c.id == "gain_loss" && c.component == h.effect.component)?;
        Some(c.attribution.as_deref() == Some(loc))
    });
    CaseResult {
        model: g.model.id.clone(),
        excitation: g.excitation.clone(),
        truth,
        found,
        correct,
        false_discoveries,
        param_rel_err,
        excess_reduction,
        rms_reduction,
        attribution_ok,
        report,
    }
}

/// Discover (default options) on a generated record and score the answer.
pub fn run_generated(g: &Generated) -> Result<CaseResult, DiscoveryError> {
    let out = discover(&g.model, &g.ts, &Options::default(), &mut |_, _| {})?;
    Ok(score(g, out.report))
}

/// Which simulator makes the "measured" records of an evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Truth {
    /// The replay simulator itself with truth-only effect forms ([`super::generator`]).
    Replay,
    /// Code that shares nothing with the replay ([`super::truth`]).
    Independent,
}

/// Generate with `truth`, discover (default options) and score.
pub fn run_case_with(
    truth: Truth,
    files: &StageFiles,
    model_id: &str,
    ids: &[&str],
    seed: u64,
) -> Result<CaseResult, DiscoveryError> {
    match truth {
        Truth::Replay => run_case(files, model_id, ids, seed),
        Truth::Independent => {
            let n = (super::truth::DURATION_S / super::truth::DT_S) as usize;
            run_generated(&super::truth::generate(files, model_id, ids, seed, n)?)
        }
    }
}

/// The case list of a randomised independent-truth suite: `n` single-effect cases (model
/// and physical class drawn), `n/5` two-effect cases (two classes on different components
/// where the model has them, else the actuator and the sensor) and `n/5` clean ones.
pub fn independent_cases(n: usize, seed: u64) -> Vec<(String, Vec<&'static str>, u64)> {
    use super::truth::{draw::physical, plant::TRUTH_MODELS};
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::new();
    for i in 0..n {
        let m = TRUTH_MODELS[rng.gen_range(0..TRUTH_MODELS.len())];
        let ids = physical(m);
        out.push((
            m.to_string(),
            vec![ids[rng.gen_range(0..ids.len())]],
            seed * 1000 + i as u64,
        ));
    }
    for i in 0..(n / 5).max(1) {
        let m = TRUTH_MODELS[i % TRUTH_MODELS.len()];
        out.push((m.to_string(), truth_pair(m), seed * 1000 + 500 + i as u64));
    }
    for i in 0..(n / 5).max(1) {
        let m = TRUTH_MODELS[i % TRUTH_MODELS.len()];
        out.push((m.to_string(), vec![], seed * 1000 + 800 + i as u64));
    }
    out
}

/// A two-effect case of a single-actuator truth model: two different classes, one on the
/// actuator and one on the sensor where the model has a sensor class, else both on the
/// actuator.
pub fn truth_pair(model_id: &str) -> Vec<&'static str> {
    match model_id {
        "dfm_1dof" => vec!["friction", "sensor_offset"],
        "vcm" => vec!["friction", "saturation"],
        "ppca" => vec!["creep", "drift"],
        "apa" => vec!["hysteresis", "sensor_offset"],
        _ => vec!["friction", "delay"],
    }
}

/// Generate, discover (default options) and score.
pub fn run_case(
    files: &StageFiles,
    model_id: &str,
    ids: &[&str],
    seed: u64,
) -> Result<CaseResult, DiscoveryError> {
    let g = generate(files, model_id, ids, seed)?;
    let out = discover(&g.model, &g.ts, &Options::default(), &mut |_, _| {})?;
    Ok(score(&g, out.report))
}

/// The case list of a randomised suite: `n` single-effect cases (class and model drawn), then
/// `n/5` two-effect cases and `n/5` clean ones.
pub fn random_cases(n: usize, seed: u64) -> Vec<(String, Vec<&'static str>, u64)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::new();
    for i in 0..n {
        let id = EFFECT_IDS[rng.gen_range(0..EFFECT_IDS.len())];
        let ms = physical_models(id);
        out.push((
            ms[rng.gen_range(0..ms.len())].to_string(),
            vec![id],
            seed * 1000 + i as u64,
        ));
    }
    for i in 0..(n / 5).max(1) {
        out.push((
            ["planar_3dof", "hexapod_6dof"][i % 2].to_string(),
            pair(&mut rng, i % 2 == 0),
            seed * 1000 + 500 + i as u64,
        ));
    }
    let all = [
        "planar_3dof",
        "dfm_1dof",
        "tripod_3axis",
        "hexapod_6dof",
        "ppca",
        "apa",
        "hydraulic_leg",
        "vcm",
    ];
    for i in 0..(n / 5).max(1) {
        out.push((
            all[i % all.len()].to_string(),
            vec![],
            seed * 1000 + 800 + i as u64,
        ));
    }
    out
}

/// Two different classes physical on the planar stage (or the hexapod).
pub fn pair(rng: &mut ChaCha8Rng, planar: bool) -> Vec<&'static str> {
    let m = if planar {
        "planar_3dof"
    } else {
        "hexapod_6dof"
    };
    let ok: Vec<&'static str> = EFFECT_IDS
        .iter()
        .copied()
        .filter(|id| physical_models(id).contains(&m))
        .collect();
    let a = rng.gen_range(0..ok.len());
    let mut b = rng.gen_range(0..ok.len() - 1);
    if b >= a {
        b += 1;
    }
    vec![ok[a], ok[b]]
}

/// `n` two-effect cases (alternately planar and hexapod), classes drawn with `seed`.
pub fn pair_cases(n: usize, seed: u64) -> Vec<(String, Vec<&'static str>, u64)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|i| {
            let planar = i % 2 == 0;
            let m = if planar {
                "planar_3dof"
            } else {
                "hexapod_6dof"
            };
            (m.to_string(), pair(&mut rng, planar), seed * 100 + i as u64)
        })
        .collect()
}
