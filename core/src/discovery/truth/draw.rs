//! Drawing one hidden effect for an independent-truth record: the physical injection (random
//! magnitude in a stated range, as a lab meets it on that hardware), the library id and
//! component `discover` should name, and the fitted parameter it should be compared with.
//! The truth's [`Effect`] is a label for the scoring (id, component, compared value); its
//! `form` is the library form closest to the physics, never simulated.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::inject::Injection;
use super::plant::{Plant, TruthPlant};
use super::preisach::Preisach;
use crate::discovery::effect::{Effect, Form};
use crate::discovery::generator::Hidden;

/// The effects physical on each truth model (where a lab meets them). A sensor scale error is
/// not among them: on one actuator line read by one sensor it is the same signal as a gain
/// error of the line (y(1 + g) after a linear line is x(1 + g) before it), so no method can
/// name its component.
pub fn physical(model_id: &str) -> &'static [&'static str] {
    match model_id {
        "dfm_1dof" => &[
            "friction",
            "nonlinear_stiffness",
            "saturation",
            "quantization",
            "delay",
            "resonance",
            "damping",
            "drift",
            "sensor_offset",
        ],
        "vcm" => &[
            "friction",
            "nonlinear_stiffness",
            "saturation",
            "quantization",
            "damping",
        ],
        "ppca" => &["hysteresis", "creep", "saturation", "drift"],
        "apa" => &[
            "hysteresis",
            "creep",
            "saturation",
            "quantization",
            "resonance",
            "sensor_offset",
        ],
        "hydraulic_leg" => &["friction", "nonlinear_stiffness", "saturation", "delay"],
        _ => &[],
    }
}

/// One drawn hidden effect.
pub struct Drawn {
    /// What the simulator does.
    pub injection: Injection,
    /// What `discover` should report.
    pub hidden: Hidden,
}

fn sign(rng: &mut ChaCha8Rng) -> f64 {
    if rng.gen_bool(0.5) {
        1.0
    } else {
        -1.0
    }
}

fn quantile(v: &[f64], q: f64) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(|a, b| a.total_cmp(b));
    s[((s.len() as f64 * q) as usize).min(s.len() - 1)]
}

/// Draw effect `id` on `plant` for the commands `cmd` whose clean displacement is `x` [m].
pub fn draw(
    plant: &TruthPlant,
    id: &str,
    cmd: &[f64],
    x: &[f64],
    dt_s: f64,
    rng: &mut ChaCha8Rng,
) -> Option<Drawn> {
    let act = plant.actuator.0.as_str();
    let sen = plant.sensor.0.as_str();
    let su = plant.sensor.1.as_str();
    let sigma = plant.noise_rms();
    let x_amp = plant.amplitude.0;
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    let dfm = match &plant.plant {
        Plant::Dfm(d) => Some(d),
        Plant::Line(_) => None,
    };
    let cmp = |n: String, v: f64| Some((n, v));
    let e = |id: &str, comp: &str, form: Form, p: Vec<f64>| Effect::new(id, comp, form, p);
    let (injection, effect, compare) = match id {
        "hysteresis" => {
            let swing = hi - lo;
            let h_max = rng.gen_range(0.04..0.10) * x_amp;
            let r0 = rng.gen_range(0.1..0.3) * swing;
            let spread = rng.gen_range(1.0..2.0) * swing;
            (
                Injection::Preisach(Preisach::new(lo, hi, h_max, r0, spread, 24)),
                e(
                    id,
                    act,
                    Form::PlayHysteresis {
                        thresholds_m: vec![],
                    },
                    vec![],
                ),
                None,
            )
        }
        "creep" => {
            let taus = vec![rng.gen_range(0.1..0.4), rng.gen_range(0.8..2.5)];
            let g = rng.gen_range(0.02..0.06);
            let f = rng.gen_range(0.3..0.7);
            let gains = vec![g * f, g * (1.0 - f)];
            (
                Injection::Creep {
                    taus_s: taus.clone(),
                    gains: gains.clone(),
                },
                e(id, act, Form::KvCreep { taus_s: taus }, gains),
                cmp("creep_gain_total".into(), g),
            )
        }
        "friction" | "nonlinear_stiffness" | "saturation" | "quantization" => {
            drive(plant, id, cmd, x, dt_s, rng)?
        }
        "delay" => {
            let d = rng.gen_range(2e-3..10e-3);
            (
                Injection::Delay(d),
                e(id, act, Form::Delay, vec![d]),
                cmp("delay_s".into(), d),
            )
        }
        "resonance" => {
            // Piezo lines: a flexure or mount mode at 60–250 Hz; the DFM: the encoder frame's
            // mode at 3–10 × the primary mode.
            let f = match dfm {
                Some(d) => {
                    (d.k / d.m_eff).sqrt() / (2.0 * std::f64::consts::PI) * rng.gen_range(3.0..10.0)
                }
                None => rng.gen_range(60.0..250.0),
            };
            {
                let z = rng.gen_range(0.01..0.05);
                let w = rng.gen_range(0.05..0.15);
                (
                    Injection::Mode {
                        freq_hz: f,
                        zeta: z,
                        weight: w,
                    },
                    e(id, act, Form::Resonance, vec![f, z, w]),
                    cmp("freq_hz".into(), f),
                )
            }
        }
        "damping" => {
            let d = dfm?;
            let z0 = d.primary_zeta();
            let z = if rng.gen_bool(0.5) {
                z0 * rng.gen_range(1.8..3.0)
            } else {
                z0 * rng.gen_range(0.3..0.5)
            };
            (
                Injection::Damping(z),
                e(id, act, Form::Damping, vec![z]),
                cmp("zeta".into(), z),
            )
        }
        "drift" => {
            let a = sign(rng) * rng.gen_range(20.0..80.0) * sigma;
            let tau = rng.gen_range(1.0..4.0);
            (
                Injection::Drift {
                    amplitude: a,
                    tau_s: tau,
                },
                e(id, sen, Form::Drift, vec![a, tau]),
                cmp(format!("amplitude_{su}"), a),
            )
        }
        "sensor_offset" => {
            let c = sign(rng) * rng.gen_range(20.0..100.0) * sigma;
            (
                Injection::SensorOffset(c),
                e(id, sen, Form::SensorOffset, vec![c]),
                cmp(format!("offset_{su}"), c),
            )
        }
        "sensor_gain" => {
            let g = sign(rng) * rng.gen_range(0.02..0.08);
            (
                Injection::SensorGain(g),
                e(id, sen, Form::SensorGain, vec![g]),
                cmp("gain_error".into(), g),
            )
        }
        _ => return None,
    };
    Some(Drawn {
        injection,
        hidden: Hidden {
            effect,
            compare,
            location: None,
        },
    })
}

/// (injection, label, compared parameter).
type Labelled = (Injection, Effect, Option<(String, f64)>);

/// The drive and mechanism classes (friction, stiffening, limits, quantisation), whose form
/// depends on the hardware: a force on the DFM's head or a band on a quasi-static line, a ±
/// current limit on the bipolar VCM drive or a one-sided limit on a unipolar one.
fn drive(
    plant: &TruthPlant,
    id: &str,
    cmd: &[f64],
    x: &[f64],
    dt_s: f64,
    rng: &mut ChaCha8Rng,
) -> Option<Labelled> {
    let act = plant.actuator.0.as_str();
    let cu = plant.actuator.1.as_str();
    let x_amp = plant.amplitude.0;
    let xmax = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let dfm = match &plant.plant {
        Plant::Dfm(d) => Some(d),
        Plant::Line(_) => None,
    };
    let cmp = |n: String, v: f64| Some((n, v));
    let e = |id: &str, comp: &str, form: Form, p: Vec<f64>| Effect::new(id, comp, form, p);
    Some(match id {
        "friction" => {
            let v: Vec<f64> = x.windows(2).map(|w| (w[1] - w[0]) / dt_s).collect();
            let vr = (v.iter().map(|v| v * v).sum::<f64>() / v.len().max(1) as f64).sqrt();
            let band = rng.gen_range(0.005..0.02) * x_amp;
            let (force, v_s) = match dfm {
                Some(d) => (band * d.k, 0.02 * vr),
                None => (0.0, 1.0),
            };
            (
                Injection::Coulomb {
                    force_n: force,
                    v_s,
                    band_m: if dfm.is_some() { 0.0 } else { band },
                },
                e(id, act, Form::Friction { v_s_m_per_s: v_s }, vec![band]),
                cmp("friction_m".into(), band),
            )
        }
        "nonlinear_stiffness" => {
            let kappa = rng.gen_range(0.02..0.06);
            let k3 = dfm.map_or(0.0, |d| kappa * d.k / (xmax * xmax));
            (
                Injection::Stiffening {
                    k3_n_per_m3: k3,
                    kappa: if dfm.is_some() { 0.0 } else { kappa },
                    x_ref_m: xmax,
                },
                e(
                    id,
                    act,
                    Form::CubicStiffness { x_ref_m: xmax },
                    vec![-kappa],
                ),
                cmp("cubic_per_m2".into(), -kappa / (xmax * xmax)),
            )
        }
        "saturation" => {
            let q = rng.gen_range(0.75..0.9);
            match dfm {
                Some(d) => {
                    // The amplifier's ± current limit, on the bipolar drive; in the model's
                    // command unit (GUI volts) the limit is I/(dac_gain·G_a).
                    let per_unit = if d.current_cmd {
                        1.0
                    } else {
                        d.chain.dac_gain * d.chain.amplifier_gain
                    };
                    let i: Vec<f64> = cmd.iter().map(|u| (u * per_unit).abs()).collect();
                    let lim = quantile(&i, q);
                    let in_v = lim / (d.chain.dac_gain * d.chain.amplifier_gain);
                    (
                        Injection::CurrentLimit(lim),
                        e(id, act, Form::Saturation, vec![in_v]),
                        cmp("limit_V".into(), in_v),
                    )
                }
                None => {
                    let lim = quantile(cmd, q);
                    (
                        Injection::UpperLimit(lim),
                        e(id, act, Form::Saturation, vec![lim]),
                        cmp(format!("limit_{cu}"), lim),
                    )
                }
            }
        }
        "quantization" => {
            // An output DAC of b bits over the drive's range: the DS1104's ±10 V through the
            // GUI scaling, a current DAC over ± the amplifier's limit, a 0–170 V piezo
            // amplifier's input DAC; bits drawn so the steps are visible on this motion.
            // The DFM's DAC has fewer bits than its params' 16 (13–15): its code step is then
            // 2–8 × the nominal one, in command units, 8–50 codes over the long-stroke motion
            // of its quantisation records (TruthPlant::for_classes).
            let step = match dfm {
                Some(d) if d.current_cmd => {
                    2.0 * d.chain.dac_range * d.chain.amplifier_gain
                        / 2f64.powi(rng.gen_range(13..=15))
                }
                Some(d) => {
                    2.0 * d.chain.dac_range / d.chain.dac_gain / 2f64.powi(rng.gen_range(13..=15))
                }
                None => 170.0 / 2f64.powi(rng.gen_range(11..=13)),
            };
            (
                Injection::DacStep(step),
                e(id, act, Form::Quantization, vec![step]),
                cmp(format!("lsb_{cu}"), step),
            )
        }
        _ => return None,
    })
}
