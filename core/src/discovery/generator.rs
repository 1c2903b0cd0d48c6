//! Hidden-effect data for the tests and `eval-discovery`: a model with a truth effect drawn
//! from the library (random component, random magnitude in a stated physical range), random
//! excitation (circle, steps, sweep, band-limited random, each with a broadband dither) and
//! sensor noise, as the "measured" [`TimeSeries`]. Where the physics allows the truth form
//! differs from the fitted one: Preisach vs Prandtl–Ishlinskii, a Kelvin–Voigt chain with other
//! time constants than the fit's log-spaced ones, two close modes vs one added mode, a
//! stiffening spring vs a cubic correction.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use super::effect::{Effect, Form};
use super::filters::second_order_lowpass;
use super::model::ReplayModel;
use super::simulate::{simulate, Signals};
use crate::timeseries::{Channel, ChannelKind, TimeSeries};

/// Smallest RMS of a hidden effect's signature over the sensor noise the suite hides [-].
pub const MIN_VISIBILITY: f64 = 2.0;

/// A generated case: model, truth, data.
pub struct Generated {
    /// Nominal model.
    pub model: ReplayModel,
    /// Hidden effects.
    pub hidden: Vec<Hidden>,
    /// Excitation kind.
    pub excitation: String,
    /// The "measured" record.
    pub ts: TimeSeries,
}

/// Sample interval of generated records [s] (1 kHz).
pub const DT_S: f64 = 1e-3;
/// Duration of generated records [s].
pub const DURATION_S: f64 = 10.0;

/// The models where an effect is physical (a lab could meet it there).
pub fn physical_models(id: &str) -> &'static [&'static str] {
    match id {
        "hysteresis" => &["ppca", "apa", "planar_3dof", "tripod_3axis"],
        "creep" => &["ppca", "apa", "planar_3dof"],
        "gain_loss" => &["planar_3dof"],
        "coupling" => &["tripod_3axis", "hexapod_6dof", "planar_3dof"],
        "geometry_error" => &["tripod_3axis", "hexapod_6dof", "planar_3dof"],
        "resonance" => &["tripod_3axis", "planar_3dof", "dfm_1dof"],
        "damping" => &["tripod_3axis", "dfm_1dof"],
        "delay" => &["dfm_1dof", "planar_3dof", "hydraulic_leg"],
        "sensor_gain" => &["planar_3dof", "hexapod_6dof", "tripod_3axis"],
        "sensor_offset" => &["planar_3dof", "hexapod_6dof", "dfm_1dof", "apa"],
        "sensor_misalignment" => &["planar_3dof", "hexapod_6dof"],
        "drift" => &["planar_3dof", "dfm_1dof", "hexapod_6dof", "ppca"],
        "nonlinear_stiffness" => &["dfm_1dof", "vcm", "hydraulic_leg"],
        "saturation" => &["apa", "hydraulic_leg", "ppca", "vcm"],
        "friction" => &["hydraulic_leg", "hexapod_6dof", "dfm_1dof"],
        "quantization" => &["dfm_1dof", "vcm"],
        _ => &[],
    }
}

/// Displacement amplitude of the excitation per model [m], and whether the actuator is
/// unipolar (piezo/hydraulic: the command stays positive).
fn amplitude(model: &ReplayModel) -> (f64, bool) {
    match model.id.as_str() {
        // Paper 003's scans are 0.5–3 mm: 1 mm keeps the DAC's code step (≈ 65 µm of static
        // deflection) a small part of the motion.
        "dfm_1dof" | "vcm" => (1e-3, false),
        "apa" => (20e-6, true),
        _ => (10e-6, true),
    }
}

/// Excitation kinds.
pub const EXCITATIONS: [&str; 4] = ["circle", "steps", "sweep", "band_limited"];

fn bandlimited(rng: &mut ChaCha8Rng, n: usize, fc: f64) -> Vec<f64> {
    let nd = Normal::new(0.0, 1.0).expect("unit normal");
    let w: Vec<f64> = (0..n).map(|_| nd.sample(rng)).collect();
    let y = second_order_lowpass(&w, fc, 0.7, DT_S);
    let m = y.iter().fold(0.0f64, |a, v| a.max(v.abs())).max(1e-300);
    y.iter().map(|v| v / m).collect()
}

/// Commands for every actuator [cmd unit]: `kind` from [`EXCITATIONS`] plus a 15 % broadband
/// (300 Hz) dither.
pub fn excitation(model: &ReplayModel, kind: &str, rng: &mut ChaCha8Rng) -> Signals {
    excitation_len(model, kind, (DURATION_S / DT_S) as usize, rng)
}

/// [`excitation`] with `n` samples at [`DT_S`].
pub fn excitation_len(model: &ReplayModel, kind: &str, n: usize, rng: &mut ChaCha8Rng) -> Signals {
    let duration = n as f64 * DT_S;
    let time: Vec<f64> = (0..n).map(|i| i as f64 * DT_S).collect();
    let (x_amp, unipolar) = amplitude(model);
    let na = model.n_act();
    let f0 = rng.gen_range(0.5..2.0);
    let cmd = (0..na)
        .map(|a| {
            let s: Vec<f64> = match kind {
                "circle" => {
                    let ph = 2.0 * std::f64::consts::PI * a as f64 / na as f64;
                    time.iter()
                        .map(|t| (2.0 * std::f64::consts::PI * f0 * t + ph).sin())
                        .collect()
                }
                "steps" => {
                    let mut out = Vec::with_capacity(n);
                    let mut level = 0.0;
                    let mut next = 0usize;
                    for i in 0..n {
                        if i == next {
                            level = rng.gen_range(-1.0..1.0);
                            next = i + (rng.gen_range(0.3..1.5) / DT_S) as usize;
                        }
                        out.push(level);
                    }
                    out
                }
                "sweep" => {
                    let (fa, fb) = (0.5, 80.0f64);
                    let k = (fb / fa).ln() / duration;
                    let ph = a as f64 * 1.3;
                    time.iter()
                        .map(|t| {
                            (2.0 * std::f64::consts::PI * fa * ((k * t).exp() - 1.0) / k + ph).sin()
                        })
                        .collect()
                }
                _ => bandlimited(rng, n, rng.clone().gen_range(3.0..30.0)),
            };
            let d = bandlimited(rng, n, 300.0);
            let u_amp = x_amp / model.actuators[a].gain;
            let centre = if unipolar { 1.2 * u_amp } else { 0.0 };
            s.iter()
                .zip(&d)
                .map(|(s, d)| centre + u_amp * (0.85 * s + 0.15 * d))
                .collect()
        })
        .collect();
    Signals {
        time,
        dt_s: DT_S,
        cmd,
    }
}

/// A hidden effect: the truth, and the fitted parameter it should be compared with.
#[derive(Debug, Clone)]
pub struct Hidden {
    /// The truth effect (possibly in a truth-only form).
    pub effect: Effect,
    /// (fitted parameter name, truth value), where truth and fit share the parameter.
    pub compare: Option<(String, f64)>,
    /// Where a displacement loss sits (`dlm_preload`, `dlm_input_port`, `dlm_lever`).
    pub location: Option<&'static str>,
}

fn sign(rng: &mut ChaCha8Rng) -> f64 {
    if rng.gen_bool(0.5) {
        1.0
    } else {
        -1.0
    }
}

/// Draw effect `id` on `model` for the commands `sig`: the stated magnitude ranges.
pub fn draw(model: &ReplayModel, id: &str, sig: &Signals, rng: &mut ChaCha8Rng) -> Hidden {
    let a = rng.gen_range(0..model.n_act());
    let s = rng.gen_range(0..model.sensors.len());
    let act = model.actuators[a].name.clone();
    let sen = model.sensors[s].name.clone();
    let sigma = model.sensors[s].noise_rms;
    let (x_amp, _) = amplitude(model);
    let x: Vec<f64> = sig.cmd[a]
        .iter()
        .map(|u| u * model.actuators[a].gain)
        .collect();
    let xmax = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let cmp = |n: &str, v: f64| Some((n.to_string(), v));
    let mut location = None;
    let (effect, compare) = match id {
        "hysteresis" => {
            // Loop height 2·h_max = 8–20 % of the amplitude; relay widths r₀ and centre spread
            // as fractions of the swing.
            let (lo, hi) = x
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
                    (l.min(v), h.max(v))
                });
            let swing = hi - lo;
            let hmax = rng.gen_range(0.04..0.10) * x_amp;
            let r0 = rng.gen_range(0.1..0.3) * swing;
            let spread = rng.gen_range(1.0..2.0) * swing;
            (
                Effect::new(
                    id,
                    &act,
                    Form::TruthPreisach { lo_m: lo, hi_m: hi },
                    vec![hmax, r0, spread],
                ),
                None,
            )
        }
        "creep" => {
            let (t1, t2) = (rng.gen_range(0.1..0.4), rng.gen_range(0.8..2.5));
            let g = rng.gen_range(0.02..0.06);
            let f = rng.gen_range(0.3..0.7);
            (
                Effect::new(
                    id,
                    &act,
                    Form::KvCreep {
                        taus_s: vec![t1, t2],
                    },
                    vec![g * f, g * (1.0 - f)],
                ),
                cmp("creep_gain_total", g),
            )
        }
        "gain_loss" => {
            let l = rng.gen_range(0.03..0.15);
            location = Some(["dlm_preload", "dlm_input_port", "dlm_lever"][rng.gen_range(0..3)]);
            (
                Effect::new(id, &act, Form::GainLoss, vec![l]),
                cmp("loss", l),
            )
        }
        "coupling" => {
            let mut b = rng.gen_range(0..model.n_act() - 1);
            if b >= a {
                b += 1;
            }
            let c = sign(rng) * rng.gen_range(0.02..0.08);
            (
                Effect::new(
                    id,
                    &act,
                    Form::Coupling {
                        from: model.actuators[b].name.clone(),
                    },
                    vec![c],
                ),
                cmp("c", c),
            )
        }
        "geometry_error" => {
            let nj = model.jacobian[a].iter().map(|v| v * v).sum::<f64>().sqrt();
            let ng = model.geometry_directions[a]
                .iter()
                .map(|v| v * v)
                .sum::<f64>()
                .sqrt();
            let d = sign(rng) * rng.gen_range(0.01..0.04) * nj / ng;
            (
                Effect::new(id, &act, Form::GeometryError, vec![d]),
                cmp("delta", d),
            )
        }
        "resonance" => {
            // Piezo stages: a flexure mode at 60–250 Hz; the DFM (primary mode ~4 Hz): the
            // secondary stage's mode region, 3–10 × the primary (its own is at 22 Hz).
            let fm = model.actuators[a].mode_hz;
            let f = if model.id == "dfm_1dof" || model.id == "vcm" {
                fm * rng.gen_range(3.0..10.0)
            } else {
                rng.gen_range(60.0..250.0)
            };
            let split = 1.06;
            let w = rng.gen_range(0.05..0.15);
            let z = rng.gen_range(0.01..0.05);
            (
                Effect::new(id, &act, Form::TruthTwoModes { split }, vec![f, z, w]),
                cmp("freq_hz", f * (1.0 + split) / 2.0),
            )
        }
        "damping" => {
            let z0 = model.actuators[a].mode_zeta;
            let z = if rng.gen_bool(0.5) {
                z0 * rng.gen_range(1.8..3.0)
            } else {
                z0 * rng.gen_range(0.3..0.5)
            };
            (
                Effect::new(id, &act, Form::Damping, vec![z]),
                cmp("zeta", z),
            )
        }
        "delay" => {
            let d = rng.gen_range(2e-3..10e-3);
            (
                Effect::new(id, &act, Form::Delay, vec![d]),
                cmp("delay_s", d),
            )
        }
        "sensor_gain" => {
            let g = sign(rng) * rng.gen_range(0.02..0.08);
            (
                Effect::new(id, &sen, Form::SensorGain, vec![g]),
                cmp("gain_error", g),
            )
        }
        "sensor_offset" => {
            let c = sign(rng) * rng.gen_range(20.0..100.0) * sigma;
            let unit = model.sensors[s].unit.clone();
            (
                Effect::new(id, &sen, Form::SensorOffset, vec![c]),
                cmp(&format!("offset_{unit}"), c),
            )
        }
        "sensor_misalignment" => {
            let p = sign(rng) * rng.gen_range(0.02..0.08);
            (
                Effect::new(id, &sen, Form::SensorMisalignment, vec![p]),
                cmp("angle_rad", p),
            )
        }
        "drift" => {
            let d = sign(rng) * rng.gen_range(20.0..80.0) * sigma;
            let tau = rng.gen_range(1.0..4.0);
            let unit = model.sensors[s].unit.clone();
            (
                Effect::new(id, &sen, Form::Drift, vec![d, tau]),
                cmp(&format!("amplitude_{unit}"), d),
            )
        }
        "nonlinear_stiffness" => {
            // Flexure stiffening at full stroke (axial load in the beams): 2–6 %.
            let k = rng.gen_range(0.02..0.06);
            (
                Effect::new(id, &act, Form::TruthStiffening { x_ref_m: xmax }, vec![k]),
                cmp("cubic_per_m2", -k / (xmax * xmax)),
            )
        }
        "saturation" => {
            // A bipolar drive limits at ±limit, a unipolar one at its top.
            let bipolar = matches!(model.id.as_str(), "dfm_1dof" | "vcm");
            let mut u: Vec<f64> = if bipolar {
                sig.cmd[a].iter().map(|v| v.abs()).collect()
            } else {
                sig.cmd[a].clone()
            };
            u.sort_by(|p, q| p.total_cmp(q));
            let lim = u[(u.len() as f64 * rng.gen_range(0.75..0.9)) as usize];
            let unit = model.actuators[a].cmd_unit.clone();
            let form = if bipolar {
                Form::SymmetricSaturation
            } else {
                Form::Saturation
            };
            (
                Effect::new(id, &act, form, vec![lim]),
                cmp(&format!("limit_{unit}"), lim),
            )
        }
        "quantization" => {
            // A coarser DAC than the params say (2–4 bits fewer), or one where they say none:
            // 3–10 % of the command amplitude per step.
            let umax = sig.cmd[a].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let q0 = model.actuators[a].quantum;
            let q = if q0 > 0.0 {
                q0 * [4.0, 8.0, 16.0][rng.gen_range(0..3)]
            } else {
                rng.gen_range(0.03..0.1) * umax
            };
            let unit = model.actuators[a].cmd_unit.clone();
            (
                Effect::new(id, &act, Form::Quantization, vec![q]),
                cmp(&format!("lsb_{unit}"), q),
            )
        }
        "friction" => {
            let f = rng.gen_range(0.005..0.02) * x_amp;
            let v: Vec<f64> = x.windows(2).map(|w| (w[1] - w[0]) / DT_S).collect();
            let vr = (v.iter().map(|v| v * v).sum::<f64>() / v.len() as f64).sqrt();
            (
                Effect::new(
                    id,
                    &act,
                    Form::Friction {
                        v_s_m_per_s: 0.05 * vr,
                    },
                    vec![f],
                ),
                cmp("friction_m", f),
            )
        }
        _ => panic!("generator: unknown effect id {id}"),
    };
    Hidden {
        effect,
        compare,
        location,
    }
}

/// How visible `h` is in a record driven by `sig`, in the part before and the part after
/// `split` (fraction of the record, the training/held-out boundary): in each part the largest
/// per-sensor RMS of (truth − nominal) over that sensor's noise RMS, and the smaller of the
/// two [-]. Below ~1 no method can find the effect (or score it on held-out data): the
/// generator redraws such magnitudes (the tests hide effects the data can show).
pub fn visibility(model: &ReplayModel, h: &Hidden, sig: &Signals, split: f64) -> f64 {
    let with: Vec<Effect> = model.effects.iter().chain([&h.effect]).cloned().collect();
    let (Some(nom), Some(truth)) = (
        simulate(model, &model.effects, sig),
        simulate(model, &with, sig),
    ) else {
        return 0.0;
    };
    let n = sig.time.len();
    let cut = ((n as f64 * split) as usize).clamp(1, n.saturating_sub(1).max(1));
    let part = |r: std::ops::Range<usize>| {
        model
            .sensors
            .iter()
            .enumerate()
            .map(|(s, spec)| {
                let d: f64 = r
                    .clone()
                    .map(|i| (nom.meas[s][i] - truth.meas[s][i]).powi(2))
                    .sum::<f64>()
                    / r.len().max(1) as f64;
                d.sqrt() / spec.noise_rms.max(1e-300)
            })
            .fold(0.0, f64::max)
    };
    part(0..cut).min(part(cut..n))
}

/// The "measured" series: the truth simulated, sensor noise added; for a displacement loss the
/// auxiliary SGS, preload-block and input-port displacements as well (1 nm noise).
pub fn measure(
    model: &ReplayModel,
    truth: &[Hidden],
    sig: &Signals,
    rng: &mut ChaCha8Rng,
) -> TimeSeries {
    // The truth is the model as it stands (its own fixed effects, e.g. the DFM's secondary
    // mode) with the hidden effects on top.
    let effects: Vec<Effect> = model
        .effects
        .iter()
        .cloned()
        .chain(truth.iter().map(|h| h.effect.clone()))
        .collect();
    let sim = simulate(model, &effects, sig).expect("generator: truth model simulates");
    let mut channels = Vec::new();
    for (a, spec) in model.actuators.iter().enumerate() {
        channels.push(Channel {
            kind: ChannelKind::Command,
            name: spec.name.clone(),
            unit: spec.cmd_unit.clone(),
            values: sig.cmd[a].clone(),
        });
    }
    for (s, spec) in model.sensors.iter().enumerate() {
        let nd = Normal::new(0.0, spec.noise_rms).expect("noise rms >= 0");
        let values = sim.meas[s].iter().map(|y| y + nd.sample(rng)).collect();
        channels.push(Channel {
            kind: ChannelKind::Measurement,
            name: spec.name.clone(),
            unit: spec.unit.clone(),
            values,
        });
    }
    if let Some(h) = truth.iter().find(|h| h.location.is_some()) {
        let a = model
            .actuator_index(&h.effect.component)
            .expect("truth names an actuator");
        let keep = 1.0 - h.effect.params[0];
        let loc = h.location.expect("checked");
        let nd = Normal::new(0.0, 1e-9).expect("1 nm");
        let x = &sim.actuator[a];
        let mut aux = |key: &str, f: f64| {
            let values = x.iter().map(|v| v * f + nd.sample(rng)).collect();
            channels.push(Channel {
                kind: ChannelKind::Aux,
                name: format!("{key}_{}", h.effect.component),
                unit: "m".into(),
                values,
            });
        };
        aux("sgs", 1.0);
        aux("preload", if loc == "dlm_preload" { keep } else { 1.0 });
        aux("port", if loc == "dlm_lever" { 1.0 } else { keep });
    }
    TimeSeries {
        time: sig.time.clone(),
        channels,
    }
}
