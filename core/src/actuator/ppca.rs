//! PI P-841.30 packaged piezo stack (PPCA) with its strain-gauge sensor (SGS) and the internal
//! SGS servo of its controller — paper 000, docs/papers.md §1(a), §1(c), §1(f).
//!
//! Output is the stack's *nominal* displacement δ_PPCA [m]: the free-displacement source of
//! paper 000 Eq. 4, i.e. what the stack would do unloaded. The mechanism model loads it through
//! the stack stiffness k_PPCA (carried here as a parameter) and the preload / input-port springs;
//! the SGS, as in the paper, measures δ_PPCA (that is why "semi-closed loop" still shows the
//! displacement losses downstream).
//!
//! Signal chain per physics step (dt ≈ 1/12.4 kHz ≈ 80 µs):
//!
//! ```text
//!  command → clamp [0, stroke] → (+) → PI → clamp [Vmin, Vmax] → amplifier lag → V
//!                                 ↑ −
//!                                 SGS = δ_PPCA + drift + noise
//!  V → gain·H(V) = d_h → δ_PPCA = d_h + creep(d_h)
//! ```
//!
//! - H: Prandtl–Ishlinskii hysteresis over 0..`hysteresis_span_v` with the given loop width.
//! - creep: Kelvin–Voigt chain fitted to the datasheet log law, driven by gain·H(V).
//! - amplifier: first-order lag from the demanded to the stack voltage. It is what gives the
//!   servo's proportional term a job: the PI zero cancels the amplifier pole.
//!
//! Servo design (analog prototype): with the small-signal plant K/(1 + s/ω_a), K the open-loop
//! gain [m/V] times the mean major-loop slope of H (= 1 by construction), the PI
//! kp + ki/s with kp = ki/ω_a cancels the amplifier pole, leaving the loop gain K·ki/s: a
//! crossover ω_c = K·ki and a first-order closed loop of bandwidth ω_c. The discrete servo
//! uses the exact zero-order-hold equivalent of that design for the step it is given (zero at
//! a = e^{−ω_a dt}, loop pole at e^{−ω_c dt}), so the closed loop is first-order with the
//! stated bandwidth at any dt, not only as dt → 0.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use super::ActuatorError;
use crate::creep::KelvinVoigtCreep;
use crate::hysteresis::PrandtlIshlinskii;
use crate::rules::Rule;

/// Name used in error messages.
const NAME: &str = "PPCA P-841.30";

/// Parameters of one PPCA with its SGS and servo. Defaults are datasheet-plausible values for
/// the P-841.30 class; unknown keys are rejected.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PpcaParams {
    /// Closed-loop (SGS-servo) stroke: commands are clamped to [0, this] [m]. Paper 000
    /// Sec. 5.1.1: 45 µm.
    pub closed_loop_stroke_m: f64,
    /// Stack stiffness k_PPCA, used by the mechanism model (paper 000 Eq. 4) [N/m]. Paper 000:
    /// 19 N/µm ±20 % static.
    pub stiffness_n_per_m: f64,
    /// Lowest stack voltage the amplifier delivers [V]. P-841 class: −20 V.
    pub voltage_min_v: f64,
    /// Highest stack voltage the amplifier delivers [V]. P-841 class: 120 V.
    pub voltage_max_v: f64,
    /// Free displacement per volt on the major loop 0..`hysteresis_span_v` [m/V]. Default
    /// 45 µm·1.1/100 V: open-loop travel at 100 V about 10 % above the closed-loop stroke, the
    /// usual reserve a servo needs (assumption [S], docs/papers.md §1(f)).
    pub open_loop_gain_m_per_v: f64,
    /// Electrical capacitance of the stack [F]. 4.5 µF is from the PI catalogue class of the
    /// P-841; not verified. Carried for drive-current estimates (i = C·dV/dt); it does not
    /// enter the dynamics, which use `amplifier_bandwidth_hz`.
    pub capacitance_f: f64,
    /// Width of the open-loop major hysteresis loop as a fraction of its output span [-].
    /// Default 0.12, the 10–15 % typical of PI stacks (paper 000 Fig. 12 shows the loop).
    pub hysteresis_fraction: f64,
    /// Voltage span of the major loop the hysteresis model is designed for, from 0 V [V].
    pub hysteresis_span_v: f64,
    /// Number of play operators in the Prandtl–Ishlinskii model [-].
    pub hysteresis_operators: usize,
    /// Creep per time decade, γ of y0·(1 + γ·log10(t/0.1 s)) [-]. PI datasheets: 0.01–0.02.
    pub creep_gamma_per_decade: f64,
    /// Shortest time the creep law is fitted over [s].
    pub creep_t_min_s: f64,
    /// Longest time the creep law is fitted over [s].
    pub creep_t_max_s: f64,
    /// White noise of the SGS reading, RMS per sample [m]. Default 0.1 nm (assumption [S]).
    pub sgs_noise_rms_m: f64,
    /// SGS drift as a random walk: std of the drift grows as this·√t [m/√s]. Default 2 pm/√s
    /// (assumption [S]: a few nm over hours, typical of a strain-gauge bridge).
    pub sgs_drift_m_per_sqrt_s: f64,
    /// Closed-loop bandwidth of the SGS servo = its loop crossover [Hz]. Default 200 Hz, the
    /// middle of docs/papers.md §1(f)'s 100–300 Hz suggestion.
    pub servo_bandwidth_hz: f64,
    /// Bandwidth of the amplifier driving the stack capacitance, first-order [Hz]. Default 3 kHz
    /// (assumption [S]: order of a PI piezo amplifier's small-signal bandwidth into a few µF;
    /// not verified). Must exceed the servo bandwidth.
    pub amplifier_bandwidth_hz: f64,
}

impl Default for PpcaParams {
    fn default() -> Self {
        PpcaParams {
            closed_loop_stroke_m: 45e-6,
            stiffness_n_per_m: 19e6,
            voltage_min_v: -20.0,
            voltage_max_v: 120.0,
            open_loop_gain_m_per_v: 45e-6 * 1.1 / 100.0,
            capacitance_f: 4.5e-6,
            hysteresis_fraction: 0.12,
            hysteresis_span_v: 100.0,
            hysteresis_operators: 20,
            creep_gamma_per_decade: 0.015,
            creep_t_min_s: 0.1,
            creep_t_max_s: 1000.0,
            sgs_noise_rms_m: 0.1e-9,
            sgs_drift_m_per_sqrt_s: 2e-12,
            servo_bandwidth_hz: 200.0,
            amplifier_bandwidth_hz: 3000.0,
        }
    }
}

impl PpcaParams {
    /// Check every field's range; the error names the field.
    pub fn validate(&self) -> Result<(), ActuatorError> {
        let bad = |field: &'static str, value: f64, reason: &str| {
            Err(ActuatorError::InvalidParam {
                actuator: NAME,
                field,
                value,
                reason: reason.into(),
            })
        };
        let check = |field, value, rule: Rule, unit| {
            if rule.holds(value) {
                Ok(())
            } else {
                bad(field, value, &rule.describe(unit))
            }
        };
        let (pos, non_neg) = (Rule::Positive, Rule::NonNegative);
        check("closed_loop_stroke_m", self.closed_loop_stroke_m, pos, "m")?;
        check("stiffness_n_per_m", self.stiffness_n_per_m, pos, "N/m")?;
        check(
            "open_loop_gain_m_per_v",
            self.open_loop_gain_m_per_v,
            pos,
            "m/V",
        )?;
        check("capacitance_f", self.capacitance_f, pos, "F")?;
        check("hysteresis_span_v", self.hysteresis_span_v, pos, "V")?;
        check("creep_t_min_s", self.creep_t_min_s, pos, "s")?;
        check("creep_t_max_s", self.creep_t_max_s, pos, "s")?;
        check("servo_bandwidth_hz", self.servo_bandwidth_hz, pos, "Hz")?;
        check(
            "amplifier_bandwidth_hz",
            self.amplifier_bandwidth_hz,
            pos,
            "Hz",
        )?;
        check("hysteresis_fraction", self.hysteresis_fraction, non_neg, "")?;
        check(
            "creep_gamma_per_decade",
            self.creep_gamma_per_decade,
            non_neg,
            "",
        )?;
        check("sgs_noise_rms_m", self.sgs_noise_rms_m, non_neg, "m")?;
        check(
            "sgs_drift_m_per_sqrt_s",
            self.sgs_drift_m_per_sqrt_s,
            non_neg,
            "m/√s",
        )?;
        if !(self.voltage_min_v.is_finite() && self.voltage_min_v <= 0.0) {
            return bad(
                "voltage_min_v",
                self.voltage_min_v,
                "must be finite and ≤ 0 (0 V is the rest state)",
            );
        }
        if !(self.voltage_max_v.is_finite() && self.voltage_max_v > 0.0) {
            return bad(
                "voltage_max_v",
                self.voltage_max_v,
                "must be finite and > 0",
            );
        }
        if self.hysteresis_fraction >= 0.4 {
            return bad(
                "hysteresis_fraction",
                self.hysteresis_fraction,
                "must be < 0.4 (piezo stacks show 0.1–0.15)",
            );
        }
        if self.hysteresis_operators < 2 {
            return bad(
                "hysteresis_operators",
                self.hysteresis_operators as f64,
                "need ≥ 2",
            );
        }
        if self.creep_t_max_s <= 10.0 * self.creep_t_min_s {
            return bad(
                "creep_t_max_s",
                self.creep_t_max_s,
                "must be at least one decade above creep_t_min_s",
            );
        }
        if self.amplifier_bandwidth_hz <= self.servo_bandwidth_hz {
            return bad(
                "amplifier_bandwidth_hz",
                self.amplifier_bandwidth_hz,
                "must exceed servo_bandwidth_hz",
            );
        }
        Ok(())
    }
}

/// What the PPCA block reports after one step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PpcaOutput {
    /// Nominal (free) stack displacement δ_PPCA, paper 000 Eq. 4 [m].
    pub nominal_displacement_m: f64,
    /// Stack voltage (amplifier output) [V]; always within [voltage_min_v, voltage_max_v].
    pub voltage_v: f64,
    /// SGS reading: δ_PPCA + drift + noise [m].
    pub sgs_reading_m: f64,
    /// True if in this step the command was clamped to [0, stroke], the voltage demand was
    /// clamped to its range, or the command was not finite (then the last valid one was held).
    pub saturated: bool,
}

/// Discrete servo coefficients for one step length.
#[derive(Debug, Clone, Copy)]
struct Discrete {
    /// Step they were computed for [s].
    dt_s: f64,
    /// Proportional gain of the discrete PI [V/m].
    kp: f64,
    /// Integral gain times dt [V/m].
    ki_dt: f64,
    /// 1 − e^{−ω_a dt}: amplifier update fraction [-].
    amp_alpha: f64,
}

/// One PPCA: servo, amplifier, stack (hysteresis + creep) and SGS, with explicit state.
#[derive(Debug, Clone)]
pub struct Ppca {
    params: PpcaParams,
    seed: u64,
    rng: ChaCha8Rng,
    hysteresis: PrandtlIshlinskii,
    creep: KelvinVoigtCreep,
    /// Last valid (clamped) command [m].
    command_m: f64,
    /// Servo integrator = voltage demand without the proportional part [V].
    integrator_v: f64,
    /// Stack voltage, amplifier state [V].
    voltage_v: f64,
    /// Nominal displacement δ_PPCA [m].
    nominal_m: f64,
    /// SGS drift, random-walk state [m].
    drift_m: f64,
    /// Last SGS reading, the servo's feedback [m].
    sgs_m: f64,
    discrete: Option<Discrete>,
}

impl Ppca {
    /// A PPCA at rest (0 V, zero displacement, hysteresis on its major loop's ascending branch),
    /// with noise drawn from ChaCha8 seeded by `rng_seed` (same seed → bit-identical runs).
    pub fn new(params: PpcaParams, rng_seed: u64) -> Result<Self, ActuatorError> {
        params.validate()?;
        let hysteresis = PrandtlIshlinskii::for_loop_width(
            params.hysteresis_span_v,
            params.hysteresis_fraction,
            params.hysteresis_operators,
        )
        .map_err(|source| ActuatorError::Hysteresis {
            actuator: NAME,
            source,
        })?;
        let creep = KelvinVoigtCreep::for_log_creep(
            params.creep_gamma_per_decade,
            params.creep_t_min_s,
            params.creep_t_max_s,
        )
        .map_err(|source| ActuatorError::Creep {
            actuator: NAME,
            source,
        })?;
        Ok(Ppca {
            params,
            seed: rng_seed,
            rng: ChaCha8Rng::seed_from_u64(rng_seed),
            hysteresis,
            creep,
            command_m: 0.0,
            integrator_v: 0.0,
            voltage_v: 0.0,
            nominal_m: 0.0,
            drift_m: 0.0,
            sgs_m: 0.0,
            discrete: None,
        })
    }

    /// Back to the state just after `new`, including the noise stream (re-seeded).
    pub fn reset(&mut self) {
        self.rng = ChaCha8Rng::seed_from_u64(self.seed);
        self.hysteresis.reset();
        self.creep.reset();
        self.command_m = 0.0;
        self.integrator_v = 0.0;
        self.voltage_v = 0.0;
        self.nominal_m = 0.0;
        self.drift_m = 0.0;
        self.sgs_m = 0.0;
    }

    /// The parameters.
    pub fn params(&self) -> &PpcaParams {
        &self.params
    }

    /// Stack stiffness k_PPCA for the mechanism model [N/m].
    pub fn stiffness_n_per_m(&self) -> f64 {
        self.params.stiffness_n_per_m
    }

    /// Small-signal plant gain K the servo is designed for: open-loop gain × mean major-loop
    /// slope of the hysteresis (1 by construction) [m/V]. Creep is too slow to matter at the
    /// crossover and is left to the integrator.
    pub fn small_signal_gain_m_per_v(&self) -> f64 {
        self.params.open_loop_gain_m_per_v
    }

    /// Analog prototype of the servo: (kp [V/m], ki [V/(m·s)]) with ki = ω_c/K, kp = ki/ω_a.
    pub fn analog_servo_gains(&self) -> (f64, f64) {
        let wc = 2.0 * std::f64::consts::PI * self.params.servo_bandwidth_hz;
        let wa = 2.0 * std::f64::consts::PI * self.params.amplifier_bandwidth_hz;
        let ki = wc / self.small_signal_gain_m_per_v();
        (ki / wa, ki)
    }

    /// Semi-closed loop (SGS servo) for one step of `dt_s` [s] towards `command_m` [m], held
    /// over the step. The command is clamped to [0, stroke]; a non-finite command holds the
    /// last valid one and sets `saturated`. A non-finite or non-positive `dt_s` advances
    /// nothing and returns the present state.
    pub fn step_servo(&mut self, dt_s: f64, command_m: f64) -> PpcaOutput {
        let mut saturated = false;
        if command_m.is_finite() {
            let clamped = command_m.clamp(0.0, self.params.closed_loop_stroke_m);
            saturated |= clamped != command_m;
            self.command_m = clamped;
        } else {
            saturated = true;
        }
        let Some(d) = self.discrete_for(dt_s) else {
            return self.output(saturated);
        };
        // PI: u_k = kp·e_k + I_{k+1}. Anti-windup by integrator clamping: I_{k+1} is limited
        // so that the demand lands exactly on the violated voltage limit, so no wind-up is
        // stored and the demand leaves the limit in the first step the error reverses.
        let e = self.command_m - self.sgs_m;
        let (lo, hi) = (self.params.voltage_min_v, self.params.voltage_max_v);
        let candidate = self.integrator_v + d.ki_dt * e;
        saturated |= !(lo..=hi).contains(&(d.kp * e + candidate));
        self.integrator_v = candidate.clamp(lo - d.kp * e, hi - d.kp * e);
        let demand = d.kp * e + self.integrator_v;
        self.advance(d, demand.clamp(lo, hi), dt_s);
        self.output(saturated)
    }

    /// Open loop for one step of `dt_s` [s]: `voltage_v` [V] is the amplifier's demand, clamped
    /// to the voltage range (a non-finite demand holds the present voltage; both set
    /// `saturated`). The servo integrator tracks the demand so that switching back to
    /// `step_servo` is bumpless.
    pub fn step_open_loop(&mut self, dt_s: f64, voltage_v: f64) -> PpcaOutput {
        let (lo, hi) = (self.params.voltage_min_v, self.params.voltage_max_v);
        let (demand, saturated) = if voltage_v.is_finite() {
            let v = voltage_v.clamp(lo, hi);
            (v, v != voltage_v)
        } else {
            (self.voltage_v, true)
        };
        let Some(d) = self.discrete_for(dt_s) else {
            return self.output(saturated);
        };
        self.integrator_v = demand;
        self.advance(d, demand, dt_s);
        self.command_m = self.nominal_m.clamp(0.0, self.params.closed_loop_stroke_m);
        self.output(saturated)
    }

    /// Amplifier, stack and SGS for one step with an in-range voltage demand.
    fn advance(&mut self, d: Discrete, demand_v: f64, dt_s: f64) {
        // Exact first-order update: a convex combination, so the stack voltage stays in range.
        self.voltage_v += (demand_v - self.voltage_v) * d.amp_alpha;
        let hysteretic =
            self.params.open_loop_gain_m_per_v * self.hysteresis.output(self.voltage_v);
        self.nominal_m = hysteretic + self.creep.step(dt_s, hysteretic);
        let w: f64 = self.rng.sample(StandardNormal);
        let n: f64 = self.rng.sample(StandardNormal);
        self.drift_m += self.params.sgs_drift_m_per_sqrt_s * dt_s.sqrt() * w;
        self.sgs_m = self.nominal_m + self.drift_m + self.params.sgs_noise_rms_m * n;
    }

    /// Discrete servo and amplifier coefficients for `dt_s`, cached; None for an invalid step.
    fn discrete_for(&mut self, dt_s: f64) -> Option<Discrete> {
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return None;
        }
        if let Some(d) = self.discrete.filter(|d| d.dt_s == dt_s) {
            return Some(d);
        }
        let wc = 2.0 * std::f64::consts::PI * self.params.servo_bandwidth_hz;
        let wa = 2.0 * std::f64::consts::PI * self.params.amplifier_bandwidth_hz;
        let k = self.small_signal_gain_m_per_v();
        // Loop pole e^{−ω_c dt} ⇒ K·ki·dt = 1 − e^{−ω_c dt}; PI zero on the amplifier pole a.
        let beta = -(-wc * dt_s).exp_m1();
        let a = (-wa * dt_s).exp();
        let ki_dt = beta / k;
        let d = Discrete {
            dt_s,
            kp: a * ki_dt / (1.0 - a),
            ki_dt,
            amp_alpha: 1.0 - a,
        };
        self.discrete = Some(d);
        Some(d)
    }

    fn output(&self, saturated: bool) -> PpcaOutput {
        PpcaOutput {
            nominal_displacement_m: self.nominal_m,
            voltage_v: self.voltage_v,
            sgs_reading_m: self.sgs_m,
            saturated,
        }
    }
}

#[cfg(test)]
mod tests;
