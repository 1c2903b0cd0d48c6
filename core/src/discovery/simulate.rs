//! The replay simulator: recorded commands + a list of effects → predicted sensor readings.
//! Insertion order per actuator (command path): the drive's nominal range and resolution →
//! delay → saturation → quantisation → nominal gain →
//! hysteresis → creep → friction → stiffness → [actuator displacement, seen by an SGS] →
//! displacement loss (DLM) → the line's mode (damping) → added resonance; then coupling between
//! lines, the (geometry-perturbed) kinematics y = S·J⁻¹·x, and the sensor effects
//! (misalignment, gain, offset, drift).

use std::borrow::Cow;

use nalgebra::DMatrix;

use super::effect::{Effect, Form};
use super::filters::{
    first_order_lag, fractional_delay, held, line_response, nonlinear_mode, play, play_from,
    preisach, AddedMode, Mode, ModeForces,
};
use super::model::{ActuatorSpec, CurrentDrive, ReplayModel};
pub use super::signals::{Signals, Sim};

/// One actuator's replayed line over one record.
#[derive(Debug, Clone)]
pub struct Line {
    /// The effects on the line it was replayed with.
    key: Vec<Effect>,
    /// Displacement before the DLM [m].
    actuator: Vec<f64>,
    /// The line's output into the kinematics [m].
    line: Vec<f64>,
}

/// Every actuator's line of one model over one record (see [`Compiled::run_reusing`]).
#[derive(Debug, Clone, Default)]
pub struct Lines(Vec<Line>);

/// Where each effect acts, resolved once.
pub struct Compiled<'a> {
    model: &'a ReplayModel,
    /// Per effect: index of its actuator/sensor, and of `from` for coupling.
    index: Vec<(usize, usize)>,
}

impl<'a> Compiled<'a> {
    /// Resolve component names; `None` if one is unknown or J is singular.
    pub fn new(model: &'a ReplayModel, effects: &[Effect]) -> Option<Self> {
        let mut index = Vec::with_capacity(effects.len());
        for e in effects {
            use super::effect::Insertion::*;
            let i = match e.form.insertion() {
                Sensor => model.sensor_index(&e.component)?,
                CommandPath | Mechanics => model.actuator_index(&e.component)?,
            };
            let j = match &e.form {
                Form::Coupling { from } => model.actuator_index(from)?,
                _ => 0,
            };
            if matches!(e.form, Form::GeometryError) && model.geometry_directions.is_empty() {
                return None;
            }
            if matches!(e.form, Form::SensorMisalignment) && model.misalignment_rows.is_empty() {
                return None;
            }
            index.push((i, j));
        }
        let c = Compiled { model, index };
        c.matrices(effects)?;
        Some(c)
    }

    /// M' = S·J'⁻¹ and P·J'⁻¹ with the geometry errors applied.
    fn matrices(&self, effects: &[Effect]) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
        let m = self.model;
        let np = m.pose.len();
        let mut j = DMatrix::from_fn(m.n_act(), np, |r, c| m.jacobian[r][c]);
        for (e, &(i, _)) in effects.iter().zip(&self.index) {
            if let Form::GeometryError = e.form {
                for c in 0..np {
                    j[(i, c)] += e.params[0] * m.geometry_directions[i][c];
                }
            }
        }
        let jinv = j.try_inverse()?;
        let s = DMatrix::from_fn(m.sensors.len(), np, |r, c| m.sensor_matrix[r][c]);
        let p = if m.misalignment_rows.is_empty() {
            DMatrix::zeros(m.sensors.len(), np)
        } else {
            DMatrix::from_fn(m.sensors.len(), np, |r, c| m.misalignment_rows[r][c])
        };
        Some((s * &jinv, p * jinv))
    }

    /// Run the model with `effects` (the same list `new` resolved) over the signals.
    pub fn run(&self, effects: &[Effect], sig: &Signals) -> Option<Sim> {
        self.run_reusing(effects, sig, None)
    }

    /// [`Compiled::run`], taking each actuator line whose own effects equal those of a line in
    /// `reuse` (replayed over the same `sig`) from there instead of replaying it again: a
    /// candidate changes one component, so the other lines of its base model are reused. The
    /// result is the same to the bit.
    pub fn run_reusing(
        &self,
        effects: &[Effect],
        sig: &Signals,
        reuse: Option<&Lines>,
    ) -> Option<Sim> {
        let m = self.model;
        if let Some(cl) = &m.closed_loop {
            return super::closed_loop::axis::replay(m, cl, effects, sig);
        }
        let mut lines: Vec<Cow<[f64]>> = Vec::with_capacity(m.n_act());
        let mut actuator = Vec::with_capacity(m.n_act());
        for a in 0..m.n_act() {
            let key = self.line_key(effects, a);
            let n = sig.time.len();
            match reuse
                .and_then(|r| r.0.get(a))
                .filter(|l| l.key == key && l.line.len() == n)
            {
                Some(l) => {
                    actuator.push(l.actuator.clone());
                    lines.push(Cow::Borrowed(&l.line[..]));
                }
                None => {
                    let l = self.line(a, &key, sig)?;
                    actuator.push(l.actuator);
                    lines.push(Cow::Owned(l.line));
                }
            }
        }
        let coupled = effects
            .iter()
            .any(|e| matches!(e.form, Form::Coupling { .. }));
        if coupled {
            let base: Vec<Vec<f64>> = lines.iter().map(|l| l.to_vec()).collect();
            for (e, &(i, j)) in effects.iter().zip(&self.index) {
                if let Form::Coupling { .. } = e.form {
                    for (xi, xj) in lines[i].to_mut().iter_mut().zip(&base[j]) {
                        *xi += e.params[0] * xj;
                    }
                }
            }
        }
        let (mk, mp) = self.matrices(effects)?;
        let n = sig.time.len();
        let ns = m.sensors.len();
        let mut meas = vec![vec![0.0; n]; ns];
        let mut mis = vec![0.0; ns];
        for (e, &(i, _)) in effects.iter().zip(&self.index) {
            if let Form::SensorMisalignment = e.form {
                mis[i] += e.params[0];
            }
        }
        for (s, row) in meas.iter_mut().enumerate() {
            for (a, line) in lines.iter().enumerate() {
                let c = mk[(s, a)] + mis[s] * mp[(s, a)];
                if c != 0.0 {
                    row.iter_mut()
                        .zip(line.iter())
                        .for_each(|(y, x)| *y += c * x);
                }
            }
        }
        for (row, &y0) in meas.iter_mut().zip(&m.sensor_zero) {
            row.iter_mut().for_each(|y| *y += y0);
        }
        let t0 = sig.time.first().copied().unwrap_or(0.0);
        for (e, &(i, _)) in effects.iter().zip(&self.index) {
            let row = &mut meas[i];
            match e.form {
                Form::SensorGain => row.iter_mut().for_each(|y| *y *= 1.0 + e.params[0]),
                Form::SensorOffset => row.iter_mut().for_each(|y| *y += e.params[0]),
                Form::Drift => {
                    let (d, tau) = (e.params[0], e.params[1]);
                    if !(tau > 0.0) {
                        return None;
                    }
                    for (y, t) in row.iter_mut().zip(&sig.time) {
                        *y += d * -(-(t - t0) / tau).exp_m1();
                    }
                }
                _ => {}
            }
        }
        Some(Sim { meas, actuator })
    }

    /// The effects of `effects` that act on actuator `a`'s line itself (its command path and
    /// mechanics, not coupling into it nor the geometry): what its replay depends on.
    fn line_key(&self, effects: &[Effect], a: usize) -> Vec<Effect> {
        effects
            .iter()
            .zip(&self.index)
            .filter(|(e, &(i, _))| {
                i == a
                    && e.form.insertion() != super::effect::Insertion::Sensor
                    && !matches!(e.form, Form::Coupling { .. } | Form::GeometryError)
            })
            .map(|(e, _)| e.clone())
            .collect()
    }

    /// The lines of every actuator under `effects` over `sig`, for [`Compiled::run_reusing`].
    pub fn lines(&self, effects: &[Effect], sig: &Signals) -> Option<Lines> {
        if self.model.closed_loop.is_some() {
            return Some(Lines(Vec::new()));
        }
        (0..self.model.n_act())
            .map(|a| self.line(a, &self.line_key(effects, a), sig))
            .collect::<Option<Vec<_>>>()
            .map(Lines)
    }

    /// Actuator `a`'s line under its own effects `key` (see [`Compiled::line_key`]).
    fn line(&self, a: usize, key: &[Effect], sig: &Signals) -> Option<Line> {
        let spec = &self.model.actuators[a];
        let dt = sig.dt_s;
        let mine: Vec<&Effect> = key.iter().collect();
        let (u, drive, drive_limit) = command_path(spec, &mine, &sig.cmd[a], dt)?;
        let in_mode = drive_in_band(spec, dt);
        let mut x: Vec<f64> = u.iter().map(|v| v * spec.gain).collect();
        for e in &mine {
            match &e.form {
                Form::PlayHysteresis { thresholds_m } => {
                    let base = x.clone();
                    // A stack's hysteresis is the deviation from its major loop's chord (the
                    // datasheet stroke per volt is that chord's slope): the chord runs from
                    // the descending branch's end at the bottom of the swing to the
                    // ascending branch's end at its top, so the loop closes at both ends.
                    // At rest a stack sits at the bottom of its range, having come down;
                    // the record's first command was reached by driving it up from there.
                    // Each operator's memory starts where that history leaves it,
                    // max(lo + r, x₀ − r), and the deviation at the first sample is taken
                    // as zero (the nominal model holds there). A play deviation F_r(x) − x
                    // centred on x₀ instead steps by r at the first reversal, which a sensor
                    // drift then takes.
                    let (lo, hi) = base
                        .iter()
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                            (a.min(v), b.max(v))
                        });
                    let swing = (hi - lo).max(1e-300);
                    let x0 = base.first().copied().unwrap_or(0.0);
                    for (w, &r) in e.params.iter().zip(thresholds_m) {
                        let chord = |f: f64, b: f64| f - b - r + 2.0 * r * (b - lo) / swing;
                        let z0 = (lo + r).max(x0 - r);
                        let at_start = chord(z0, x0);
                        let f = play_from(&base, r, z0);
                        for (xi, (fi, bi)) in x.iter_mut().zip(f.iter().zip(&base)) {
                            *xi += w * (chord(*fi, *bi) - at_start);
                        }
                    }
                }
                Form::TruthPreisach { lo_m, hi_m } => {
                    let (hmax, r0, spread) = (e.params[0], e.params[1], e.params[2]);
                    let mid = 0.5 * (lo_m + hi_m);
                    let w = |r: f64, c: f64| {
                        (-r / r0).exp() * (-(c - mid).powi(2) / (2.0 * spread * spread)).exp()
                    };
                    let n = 24;
                    let total = preisach(&[*lo_m], *lo_m, *hi_m, n, |r, c| w(r, c))[0].abs();
                    let h = preisach(&x, *lo_m, *hi_m, n, |r, c| hmax * w(r, c) / total);
                    // Remove the major loop's mean slope 2h_max/(hi − lo): the nominal gain
                    // is the loop's mean slope (how actuator gains are specified).
                    let k = 2.0 * hmax / (hi_m - lo_m).max(1e-300);
                    x.iter_mut()
                        .zip(&h)
                        .for_each(|(xi, hi)| *xi -= hi - k * (*xi - mid));
                }
                _ => {}
            }
        }
        for e in &mine {
            if let Form::KvCreep { taus_s } = &e.form {
                let base = x.clone();
                for (g, &tau) in e.params.iter().zip(taus_s) {
                    let z = first_order_lag(&base, tau, dt);
                    for (xi, zi) in x.iter_mut().zip(&z) {
                        *xi += g * zi;
                    }
                }
            }
        }
        // A line with a mode in the record's band carries friction and stiffening as
        // forces on its moving part (inside the mode), a quasi-static line on the
        // displacement itself.
        let mut forces = ModeForces {
            drive_limit: drive
                .zip(drive_limit)
                .map(|(d, l)| (l * spec.gain.abs(), d.back_emf_zeta)),
            ..ModeForces::default()
        };
        for e in &mine {
            if !in_mode {
                break;
            }
            match &e.form {
                Form::Friction { v_s_m_per_s } => {
                    forces.friction = Some((e.params[0], *v_s_m_per_s))
                }
                Form::CubicStiffness { x_ref_m } | Form::TruthStiffening { x_ref_m } => {
                    forces.cubic_per_m2 += e.params[0] / (x_ref_m * x_ref_m)
                }
                _ => {}
            }
        }
        for e in mine.iter().filter(|_| !in_mode) {
            match &e.form {
                // On a quasi-static line (no mass in the band) Coulomb friction is rate
                // independent: the line sticks until the drive's force moves it past ±F,
                // so it follows its drive with a stick band ±F/k — a play operator (a
                // stop) — not with a force in the velocity's sign, which under a dither
                // flips every sample. At rest it is centred (no memory of a side).
                Form::Friction { .. } => x = play(&x, e.params[0].abs()),
                Form::CubicStiffness { x_ref_m } => {
                    let k = e.params[0] / (x_ref_m * x_ref_m);
                    x.iter_mut().for_each(|v| *v += k * *v * *v * *v);
                }
                Form::TruthStiffening { x_ref_m } => {
                    let k = e.params[0] / (x_ref_m * x_ref_m);
                    for v in x.iter_mut() {
                        let target = *v;
                        let mut s = target;
                        for _ in 0..4 {
                            s -= (s + k * s * s * s - target) / (1.0 + 3.0 * k * s * s);
                        }
                        *v = s;
                    }
                }
                _ => {}
            }
        }
        let actuator = x.clone();
        for e in &mine {
            if let Form::GainLoss = e.form {
                x.iter_mut().for_each(|v| *v *= 1.0 - e.params[0]);
            }
        }
        let zeta = mine
            .iter()
            .rev()
            .find(|e| matches!(e.form, Form::Damping))
            .map_or(spec.mode_zeta, |e| e.params[0]);
        let line = if spec.mode_hz > 0.0 {
            if !(zeta > 0.0) {
                return None;
            }
            Some(Mode {
                freq_hz: spec.mode_hz,
                zeta,
            })
        } else {
            None
        };
        let mut added = Vec::new();
        for e in &mine {
            let (f, z, w) = (e.params.first(), e.params.get(1), e.params.get(2));
            let (f, z, w) = match (&e.form, f, z, w) {
                (Form::Resonance | Form::TruthTwoModes { .. }, Some(&f), Some(&z), Some(&w)) => {
                    (f, z, w)
                }
                _ => continue,
            };
            if !(f > 0.0 && z > 0.0) {
                return None;
            }
            match e.form {
                Form::TruthTwoModes { split } => {
                    for f in [f, f * split] {
                        added.push(AddedMode {
                            mode: Mode {
                                freq_hz: f,
                                zeta: z,
                            },
                            weight: w / 2.0,
                        });
                    }
                }
                _ => added.push(AddedMode {
                    mode: Mode {
                        freq_hz: f,
                        zeta: z,
                    },
                    weight: w,
                }),
            }
        }
        x = match line {
            Some(m) if forces != ModeForces::default() => {
                // The added modes then see the mode's response as held per sample: an
                // approximation only when both are present.
                let q = nonlinear_mode(&x, m, forces, dt)?;
                line_response(&q, None, &added, dt)?
            }
            _ => line_response(&x, line, &added, dt)?,
        };
        Some(Line {
            key: key.to_vec(),
            actuator,
            line: x,
        })
    }
}

/// Whether a line's mode is inside the record's band (below Nyquist at `dt_s` [s]): then a
/// current drive's limit, friction and stiffening act inside the mode.
fn drive_in_band(spec: &ActuatorSpec, dt_s: f64) -> bool {
    spec.mode_hz > 0.0 && spec.mode_hz < 0.5 / dt_s
}

/// The command path of one actuator: the recorded command `cmd` [SI cmd unit] on the held
/// footing, the drive's nominal range and resolution, then the line's delay, saturation and
/// quantisation effects. Returns the command, the current drive acting inside the mode (if
/// any) and its limit [SI cmd unit]; `None` for an invalid quantum.
fn command_path(
    spec: &ActuatorSpec,
    mine: &[&Effect],
    cmd: &[f64],
    dt: f64,
) -> Option<(Vec<f64>, Option<CurrentDrive>, Option<f64>)> {
    // On the held-input footing of the sampling convention (filters.rs).
    let mut u = held(cmd);
    // The drive's own range and resolution (nominal, from its params).
    if let Some([lo, hi]) = spec.limits {
        u.iter_mut().for_each(|v| *v = v.clamp(lo, hi));
    }
    // A discovered code step is the DAC's real one: it replaces the nominal step rather than
    // rounding after it (rounding twice moves every value within half a fine step of a coarse
    // midpoint to the upper code).
    let discovered_step = mine.iter().any(|e| matches!(e.form, Form::Quantization));
    if spec.quantum > 0.0 && !discovered_step {
        let q = spec.quantum;
        u.iter_mut().for_each(|v| *v = (*v / q).round() * q);
    }
    // A current drive on a line with a mode in the record's band limits its output
    // after the back-EMF term, inside the mode; else at the command.
    let drive = spec.drive.filter(|_| drive_in_band(spec, dt));
    let mut drive_limit = drive.map(|d| d.limit);
    for e in mine {
        match &e.form {
            Form::Delay => u = fractional_delay(&u, e.params[0], dt),
            Form::Saturation => u.iter_mut().for_each(|v| *v = v.min(e.params[0])),
            Form::SymmetricSaturation if drive.is_some() => {
                drive_limit = drive_limit.map(|l| l.min(e.params[0].abs()));
            }
            Form::SymmetricSaturation => {
                let l = e.params[0].abs();
                u.iter_mut().for_each(|v| *v = v.clamp(-l, l));
            }
            Form::Quantization => {
                let q = e.params[0];
                if !(q > 0.0 && q.is_finite()) {
                    return None;
                }
                u.iter_mut().for_each(|v| *v = (*v / q).round() * q);
            }
            _ => {}
        }
    }
    Some((u, drive, drive_limit))
}

/// One-shot: resolve and run.
pub fn simulate(model: &ReplayModel, effects: &[Effect], sig: &Signals) -> Option<Sim> {
    Compiled::new(model, effects)?.run(effects, sig)
}
