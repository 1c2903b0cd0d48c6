//! Residual summaries (before/after) and the evidence sentences that singled a cause out,
//! from the diagnostics of [`super::diagnostics`].

use std::collections::BTreeMap;

use super::data::Prepared;
use super::diagnostics::{
    best_lag, correlation, ljung_box, loop_area, rate, rms, spectral_peaks, time_since_step,
};
use super::effect::Effect;
use super::model::ReplayModel;
use super::report::ResidualSummary;

/// Residual (measured − simulated) per sensor over the whole record [sensor unit].
pub fn residual(data: &Prepared, sim: &[Vec<f64>]) -> Vec<Vec<f64>> {
    data.meas
        .iter()
        .zip(sim)
        .map(|(m, s)| m.iter().zip(s).map(|(a, b)| a - b).collect())
        .collect()
}

fn held<'a>(data: &'a Prepared, x: &'a [f64]) -> impl Iterator<Item = f64> + 'a {
    let (a, b) = data.train;
    x[..a].iter().chain(&x[b..]).copied()
}

/// The descriptive diagnostics (correlations, lags, loop areas, Ljung–Box) of a long record
/// are taken over at most this many samples from its start, as the spectrum is (2¹⁸): they
/// name the residual's shape, which that many samples already fix; the held-out RMS and the
/// noise ratios use every sample.
const DIAG_SAMPLES: usize = 1 << 18;

/// Summary of a residual: held-out RMS (SI, all sensors stacked), noise floor, Ljung–Box of
/// the noise-normalised held-out residual, and named diagnostics per sensor/actuator.
pub fn summarise(
    model: &ReplayModel,
    data: &Prepared,
    res: &[Vec<f64>],
    sim: &[Vec<f64>],
) -> ResidualSummary {
    let w = data.sig.time.len().min(DIAG_SAMPLES);
    let mut stacked = Vec::new();
    let mut norm = Vec::new();
    for (s, r) in res.iter().enumerate() {
        for v in held(data, r) {
            stacked.push(v);
            norm.push(v / data.sigma[s]);
        }
    }
    let noise = (data.sigma.iter().map(|s| s * s).sum::<f64>() / data.sigma.len() as f64).sqrt();
    let mut diag = BTreeMap::new();
    diag.insert("heldout_rms_over_noise".to_string(), rms(&norm));
    let dt = data.sig.dt_s;
    let t = &data.sig.time[..w];
    // Per actuator: command, its rate, the rate's sign, the time since its last step (the
    // same for every sensor).
    let per_cmd: Vec<[Vec<f64>; 3]> = data
        .sig
        .cmd
        .iter()
        .map(|c| {
            let u = &c[..w];
            let v = rate(u, dt);
            let sg = v.iter().map(|x| x.signum()).collect();
            [v, sg, time_since_step(u, dt)]
        })
        .collect();
    for (s, sensor) in model.sensors.iter().enumerate() {
        let sn = &sensor.name;
        let hr: Vec<f64> = held(data, &res[s]).map(|v| v / data.sigma[s]).collect();
        diag.insert(format!("rms_over_noise:{sn}"), rms(&hr));
        diag.insert(
            format!("ljung_box_p:{sn}"),
            ljung_box(&hr[..hr.len().min(DIAG_SAMPLES)], 20).1,
        );
        let r = &res[s][..w];
        if let Some(p) = spectral_peaks(r, dt, 1).first() {
            diag.insert(format!("spectral_peak_hz:{sn}"), p.0);
            diag.insert(format!("spectral_peak_ratio:{sn}"), p.1);
        }
        diag.insert(
            format!("lag_samples:{sn}"),
            best_lag(&data.meas[s][..w], &sim[s][..w], 20) as f64,
        );
        diag.insert(format!("xcorr_time:{sn}"), correlation(r, t));
        for (a, act) in model.actuators.iter().enumerate() {
            let u = &data.sig.cmd[a][..w];
            let an = &act.name;
            let [v, sg, since_step] = &per_cmd[a];
            diag.insert(format!("xcorr_cmd:{sn}:{an}"), correlation(r, u));
            diag.insert(format!("xcorr_rate:{sn}:{an}"), correlation(r, v));
            diag.insert(format!("xcorr_sign_rate:{sn}:{an}"), correlation(r, sg));
            diag.insert(
                format!("xcorr_time_since_step:{sn}:{an}"),
                correlation(r, since_step),
            );
            diag.insert(format!("loop_area:{sn}:{an}"), loop_area(r, u));
        }
    }
    ResidualSummary {
        heldout_rms: rms(&stacked),
        noise_floor_rms: noise,
        ljung_box_p: ljung_box(&norm[..norm.len().min(DIAG_SAMPLES)], 20).1,
        diagnostics: diag,
    }
}

/// The sensor the effect shows most in: its own for a sensor effect, else the largest
/// residual change.
fn sensor_of(model: &ReplayModel, e: &Effect, change: &[Vec<f64>]) -> usize {
    model.sensor_index(&e.component).unwrap_or_else(|| {
        (0..change.len())
            .max_by(|&a, &b| rms(&change[a]).total_cmp(&rms(&change[b])))
            .unwrap_or(0)
    })
}

/// Evidence sentences for accepting `e`, from the diagnostics before it (`before`) and the
/// change of the simulated output it brought (`change` per sensor).
pub fn sentences(
    model: &ReplayModel,
    e: &Effect,
    before: &ResidualSummary,
    change: &[Vec<f64>],
) -> Vec<String> {
    let s = &model.sensors[sensor_of(model, e, change)].name;
    let a = model
        .actuator_index(&e.component)
        .map(|i| model.actuators[i].name.clone());
    let d = |k: String| before.diagnostics.get(&k).copied().unwrap_or(f64::NAN);
    let mut out = vec![format!(
        "residual before: {:.2} × the noise floor on {s} (Ljung–Box p = {:.1e}: not white)",
        d(format!("rms_over_noise:{s}")),
        d(format!("ljung_box_p:{s}"))
    )];
    let an = a.clone().unwrap_or_default();
    match e.id.as_str() {
        "hysteresis" => out.push(format!("residual on {s} against cmd:{an} encloses a loop (normalised area {:.2})", d(format!("loop_area:{s}:{an}")))),
        "creep" => out.push(format!("residual on {s} correlates with the time since the last step of cmd:{an} (r = {:.2})", d(format!("xcorr_time_since_step:{s}:{an}")))),
        "friction" => out.push(format!("residual on {s} correlates with the sign of the rate of cmd:{an} (r = {:.2})", d(format!("xcorr_sign_rate:{s}:{an}")))),
        "delay" => out.push(format!("residual on {s} correlates with the rate of cmd:{an} (r = {:.2}); measured lags simulated by {} samples", d(format!("xcorr_rate:{s}:{an}")), d(format!("lag_samples:{s}")))),
        "resonance" | "damping" => out.push(format!("residual spectrum on {s} peaks at {:.1} Hz ({:.0} × the median power)", d(format!("spectral_peak_hz:{s}")), d(format!("spectral_peak_ratio:{s}")))),
        "quantization" => out.push(format!("cmd:{an} is finely resolved, but the response on {s} follows a staircase of it (fitted step {:.3e})", e.params[0])),
        "drift" => out.push(format!("residual on {s} correlates with time (r = {:.2})", d(format!("xcorr_time:{s}")))),
        "coupling" => {
            if let super::effect::Form::Coupling { from } = &e.form {
                out.push(format!("residual on {s} correlates with the other line's input cmd:{from} (r = {:.2})", d(format!("xcorr_cmd:{s}:{from}"))));
            }
        }
        "gain_loss" | "sensor_gain" | "geometry_error" | "sensor_misalignment" | "nonlinear_stiffness" | "saturation" => {
            let best = model
                .actuators
                .iter()
                .map(|x| (x.name.clone(), d(format!("xcorr_cmd:{s}:{}", x.name))))
                .max_by(|p, q| p.1.abs().total_cmp(&q.1.abs()));
            if let Some((n, r)) = best {
                out.push(format!("residual on {s} is proportional to the input (r = {r:.2} with cmd:{n})"));
            }
        }
        _ => {}
    }
    if model.n_act() == 1
        && model.sensors.len() == 1
        && (e.id == "gain_loss" || e.id == "sensor_gain")
    {
        out.push("with one actuator and one sensor gain_loss and sensor_gain are the same extension: the recorded signals cannot tell them apart".into());
    }
    out
}
