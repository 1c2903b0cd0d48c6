//! Candidate extensions for a model and a data set: every effect of the library at every
//! component where it is physical, with starting values from the residual diagnostics, a
//! parameter scale and bounds for the fit.

pub use super::candidate::{Candidate, DataStats};
use super::diagnostics::{rate, rms, spectral_peaks};
use super::effect::{Effect, Form};
use super::filters::{line_response, Mode};
use super::model::ReplayModel;

fn range(x: &[f64]) -> (f64, f64) {
    x.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        })
}

/// The order statistics of `x` at the fractions `qs` (the element at ⌊(n − 1)·q⌋ of the sorted
/// `x`), found by selection rather than a full sort.
fn quantiles(x: &[f64], qs: &[f64]) -> Vec<f64> {
    let mut s = x.to_vec();
    qs.iter()
        .map(|&q| {
            let k = ((s.len() - 1) as f64 * q) as usize;
            *s.select_nth_unstable_by(k, |a, b| a.total_cmp(b)).1
        })
        .collect()
}

/// The velocity of a line's moving part [m/s] under the actuator displacement `x` [m]: on a
/// line with a mode in the band, the rate of the mode's response to `x`, not of `x` itself.
/// A closed loop's command carries the sensor's quantisation steps through the controller's
/// gains (a DFM node bag: 68 mm/s RMS of command rate for a head moving ~4 mm/s RMS), which
/// the mass does not follow; a friction smoothed by that rate is a viscous drag, not a
/// Coulomb friction.
fn moving_part_velocity(spec: &super::model::ActuatorSpec, x: &[f64], dt_s: f64) -> Vec<f64> {
    let mode = Mode {
        freq_hz: spec.mode_hz,
        zeta: spec.mode_zeta,
    };
    let q = (spec.mode_hz > 0.0)
        .then(|| line_response(x, Some(mode), &[], dt_s))
        .flatten();
    rate(q.as_deref().unwrap_or(x), dt_s)
}

fn cand(
    id: &str,
    comp: &str,
    form: Form,
    starts: Vec<Vec<f64>>,
    scale: Vec<f64>,
    bounds: Vec<(f64, f64)>,
) -> Candidate {
    Candidate {
        effect: Effect::new(id, comp, form, starts[0].clone()),
        starts,
        scale,
        bounds,
    }
}

/// All candidates, skipping effects already in `present` at the same component and form.
pub fn candidates(model: &ReplayModel, d: &DataStats, present: &[Effect]) -> Vec<Candidate> {
    if let Some(cl) = &model.closed_loop {
        return super::closed_loop::effects::candidates(model, cl, d, present);
    }
    let mut out = Vec::new();
    let big = 1e12;
    let nyq = 0.45 / d.dt_s;
    // Residual spectral peaks, all sensors pooled: starting frequencies for `resonance`.
    let mut peaks: Vec<(f64, f64)> = d
        .residual
        .iter()
        .flat_map(|r| spectral_peaks(r, d.dt_s, 3))
        .filter(|p| p.0 > 2.0 / d.duration_s && p.0 < nyq)
        .collect();
    peaks.sort_by(|a, b| b.1.total_cmp(&a.1));
    peaks.truncate(3);
    for (a, spec) in model.actuators.iter().enumerate() {
        let name = spec.name.as_str();
        let x = d.actuator[a];
        let u = d.cmd[a];
        let (lo, hi) = range(x);
        let half = 0.5 * (hi - lo).max(1e-15);
        let xmax = lo.abs().max(hi.abs()).max(1e-15);
        // Log-spaced play thresholds: piezo loops are mostly small minor loops, but a major
        // loop's branch keeps bending until ~ the full swing (2r up to ~1.8 × half range).
        let th: Vec<f64> = [0.01, 0.03, 0.08, 0.18, 0.35, 0.6, 0.9]
            .iter()
            .map(|f| half * f)
            .collect();
        let nt = th.len();
        out.push(cand(
            "hysteresis",
            name,
            Form::PlayHysteresis { thresholds_m: th },
            vec![vec![0.0; nt]],
            vec![0.05; nt],
            vec![(-1.0, 1.0); nt],
        ));
        // Octave-spaced Kelvin–Voigt time constants, up to the training duration (a chain's
        // slowest element is what a drift would otherwise take).
        let taus: Vec<f64> = [0.05, 0.1, 0.2, 0.4, 0.8, 1.6, 3.2]
            .into_iter()
            .filter(|&t| t <= d.duration_s && t >= 5.0 * d.dt_s)
            .collect();
        if !taus.is_empty() {
            let n = taus.len();
            out.push(cand(
                "creep",
                name,
                Form::KvCreep { taus_s: taus },
                vec![vec![0.0; n]],
                vec![0.02; n],
                vec![(-1.0, 1.0); n],
            ));
        }
        out.push(cand(
            "gain_loss",
            name,
            Form::GainLoss,
            vec![vec![0.0]],
            vec![0.05],
            vec![(-0.9, 0.9)],
        ));
        // On a quasi-static line friction is a stick band of half-width F/k ≥ 0 (the
        // replay's play operator); with a mode in the band a signed force on the mass.
        let quasi_static = !(spec.mode_hz > 0.0 && spec.mode_hz < 0.5 / d.dt_s);
        let vr = rms(&moving_part_velocity(spec, x, d.dt_s)).max(1e-15);
        let fs = 0.01 * rms(x).max(1e-15);
        let (starts, lo) = if quasi_static {
            (vec![vec![0.0], vec![fs]], 0.0)
        } else {
            (vec![vec![0.0]], -half)
        };
        out.push(cand(
            "friction",
            name,
            Form::Friction {
                v_s_m_per_s: 0.05 * vr,
            },
            starts,
            vec![fs],
            vec![(lo, half)],
        ));
        out.push(cand(
            "nonlinear_stiffness",
            name,
            Form::CubicStiffness { x_ref_m: xmax },
            vec![vec![0.0]],
            vec![0.02],
            vec![(-0.5, 0.5)],
        ));
        let (ulo, uhi) = range(u);
        let umax = ulo.abs().max(uhi.abs());
        // A bipolar drive (a VCM amplifier) limits at ±I_max; a unipolar stack or valve only
        // at its top. Which one the command is tells the form.
        let bipolar = ulo < 0.0 && uhi > 0.0 && ulo.abs().min(uhi) > 0.2 * umax;
        if uhi > ulo {
            let (form, starts, bounds) = if bipolar {
                let mag: Vec<f64> = u.iter().map(|v| v.abs()).collect();
                (
                    Form::SymmetricSaturation,
                    quantiles(&mag, &[0.6, 0.75, 0.85, 0.95])
                        .into_iter()
                        .map(|v| vec![v])
                        .collect(),
                    vec![(1e-3 * umax, umax)],
                )
            } else {
                (
                    Form::Saturation,
                    quantiles(u, &[0.6, 0.75, 0.85, 0.95])
                        .into_iter()
                        .map(|v| vec![v])
                        .collect(),
                    vec![(ulo, uhi)],
                )
            };
            out.push(cand(
                "saturation",
                name,
                form,
                starts,
                vec![0.01 * (uhi - ulo)],
                bounds,
            ));
        }
        // An electrical drive (volt or ampere command) has a DAC and an amplifier: a coarse
        // LSB shows as a staircase the continuous command does not have. The misfit is a
        // staircase in the LSB (a step 10 % off rounds elsewhere), so the grid must hold the
        // true value: a drive with a known code step has fewer bits than it says (step × 2^k);
        // one without, a range of the command's peak over 2^b codes.
        let starts: Vec<Vec<f64>> = if spec.quantum > 0.0 {
            (1..=8).map(|k| vec![spec.quantum * 2f64.powi(k)]).collect()
        } else {
            // Over the drive's range when the model knows it (an amplifier's 0–170 V), else
            // over ± the command's peak.
            let span = spec.limits.map_or(2.0 * umax, |[lo, hi]| hi - lo);
            (3..=16).map(|b| vec![span / 2f64.powi(b)]).collect()
        };
        if matches!(spec.cmd_unit.as_str(), "V" | "A") && umax > 0.0 {
            out.push(cand(
                "quantization",
                name,
                Form::Quantization,
                starts,
                vec![1e-3 * umax],
                // A coarse DAC's step may exceed the command's peak (a ±0.4 mV command on a
                // DAC whose code is 0.5 mV still moves at the peaks); only beyond twice the
                // peak does every command round to zero, which no larger step changes.
                vec![(1e-6 * umax, 2.0 * umax)],
            ));
        }
        out.push(cand(
            "delay",
            name,
            Form::Delay,
            // A dense grid: under a broadband input the SSE has a valley about one sample
            // wide at the true delay, which LM from a far start does not reach.
            [
                1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0, 12.0, 15.0, 20.0, 30.0, 50.0,
            ]
            .iter()
            .map(|k| vec![k * d.dt_s])
            .collect(),
            vec![d.dt_s],
            vec![(0.0, 0.2)],
        ));
        if spec.mode_hz > 0.0 && spec.mode_hz < nyq {
            out.push(cand(
                "damping",
                name,
                Form::Damping,
                vec![
                    vec![spec.mode_zeta],
                    vec![spec.mode_zeta * 2.0],
                    vec![spec.mode_zeta * 0.5],
                ],
                vec![spec.mode_zeta.max(1e-3)],
                vec![(1e-4, 2.0)],
            ));
        }
        if !peaks.is_empty() {
            out.push(cand(
                "resonance",
                name,
                Form::Resonance,
                peaks.iter().map(|p| vec![p.0, 0.02, 0.02]).collect(),
                vec![0.01 * peaks[0].0, 0.01, 0.05],
                // ζ ≤ 0.3: a mode that damped has no peak left to call a resonance (a lag
                // of that kind is a delay, a creep or the line's own damping).
                vec![(0.5 / d.duration_s, nyq), (1e-3, 0.3), (-5.0, 5.0)],
            ));
        }
        for (b, other) in model.actuators.iter().enumerate() {
            if b != a {
                out.push(cand(
                    "coupling",
                    name,
                    Form::Coupling {
                        from: other.name.clone(),
                    },
                    vec![vec![0.0]],
                    vec![0.01],
                    vec![(-1.0, 1.0)],
                ));
            }
        }
        if !model.geometry_directions.is_empty() {
            let nj = model.jacobian[a].iter().map(|v| v * v).sum::<f64>().sqrt();
            let ng = model.geometry_directions[a]
                .iter()
                .map(|v| v * v)
                .sum::<f64>()
                .sqrt();
            if ng > 0.0 {
                let s = 0.01 * nj / ng;
                out.push(cand(
                    "geometry_error",
                    name,
                    Form::GeometryError,
                    vec![vec![0.0]],
                    vec![s],
                    vec![(-30.0 * s, 30.0 * s)],
                ));
            }
        }
    }
    for (s, spec) in model.sensors.iter().enumerate() {
        let name = spec.name.as_str();
        let mr = d.meas_rms[s].max(1e-300);
        out.push(cand(
            "sensor_gain",
            name,
            Form::SensorGain,
            vec![vec![0.0]],
            vec![0.01],
            vec![(-0.9, 0.9)],
        ));
        out.push(cand(
            "sensor_offset",
            name,
            Form::SensorOffset,
            vec![vec![0.0]],
            vec![0.01 * mr],
            vec![(-big, big)],
        ));
        if !model.misalignment_rows.is_empty() {
            out.push(cand(
                "sensor_misalignment",
                name,
                Form::SensorMisalignment,
                vec![vec![0.0]],
                vec![0.01],
                vec![(-0.5, 0.5)],
            ));
        }
        let t = d.duration_s;
        out.push(cand(
            "drift",
            name,
            Form::Drift,
            [0.2, 1.0, 5.0].iter().map(|k| vec![0.0, k * t]).collect(),
            vec![0.01 * mr, t],
            vec![(-big, big), (t / 50.0, 100.0 * t)],
        ));
    }
    // One instance per component and form, except `resonance`: a line can carry two modes
    // (a distributed mode looks like two close ones), never more than two added.
    out.retain(|c| {
        if matches!(c.effect.form, Form::Resonance) {
            let n = present
                .iter()
                .filter(|e| e.component == c.effect.component && matches!(e.form, Form::Resonance))
                .count();
            return n < 2;
        }
        !present.iter().any(|e| {
            e.id == c.effect.id
                && e.component == c.effect.component
                && std::mem::discriminant(&e.form) == std::mem::discriminant(&c.effect.form)
                && match (&e.form, &c.effect.form) {
                    (Form::Coupling { from: f1 }, Form::Coupling { from: f2 }) => f1 == f2,
                    _ => true,
                }
        })
    });
    out
}
