//! Cedrat APA 120ML amplified piezo actuator with its embedded strain gauge, as an electrical
//! R–C element with the direct piezo effect and a hysteretic capacitance — paper 001 Eqs. 25,
//! 26, 37 (docs/papers.md §2(b), §2(f)).
//!
//! Electrical side (Eq. 25), with the amplifier a voltage source behind its output resistance:
//!
//! ```text
//!   R_e·q̇ + V_C(q) + α_pzt·F = V          V_C(q) = q/C′ = q/C̄ + V_h[q]
//!   δp = α_pzt·q                           (Eq. 26: free displacement ∝ charge)
//!   δ_apa = δp − F/k_p                     (the APA's own elongation under its load F)
//! ```
//!
//! - F [N] is the compressive force the mechanism puts on the actuator (F1 of paper 001): the
//!   direct piezo effect α_pzt·F is the voltage it generates.
//! - k_p is the stiffness at **constant charge** (open circuit): with q held, δp is held and
//!   the actuator is a spring k_p. Held at constant voltage (short circuit through R_e at low
//!   frequency), q = C̄(V − α_pzt F) and the actuator is softer, 1/k_E = 1/k_p + α_pzt²·C̄ —
//!   the electrical compliance that separates paper 001's Table 3 (open circuit) and Table 1
//!   (voltage driven) poles (docs/tripod_3axis.md, §2(g)1).
//! - Hysteresis is the variation of the capacitance C′ = q/V_C. With Γ a rate-independent
//!   Prandtl–Ishlinskii operator on the charge ([`crate::hysteresis::PrandtlIshlinskii`], the
//!   given loop width, reset on the ascending branch at rest) whose linear weight is a:
//!
//!   ```text
//!     V_C(q) = (2q − Γ[q]) / ((2 − a)·C̄),   V_h[q] = V_C − q/C̄ = (a·q − Γ[q]) / ((2 − a)·C̄)
//!   ```
//!
//!   Right after every reversal only Γ's linear operator moves, so the incremental capacitance
//!   is exactly C̄: **C̄ is the small-signal capacitance** (what a small-signal model such as
//!   paper 001 Eq. 27 and its Table 1 poles see), and small excursions from rest are linear.
//!   As the play operators engage the incremental capacitance grows (domain switching), so the
//!   major-loop (large-signal) capacitance is C_ls = (2 − a)·C̄, and the loop has the piezo
//!   sense: on a rising voltage the charge, hence the displacement, lags. V_h = 0 at rest.
//! - The strain gauge (SG) reads δ_apa plus white noise: the SG is bonded to the APA, so it
//!   sees the actuator's own elongation, not the free displacement (paper 001 Eq. 37 relies on
//!   this).
//!
//! The voltage is clamped to [V_min, V_max] before it reaches the actuator: whatever is asked,
//! the APA never sees a voltage outside its range.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use super::ActuatorError;
use crate::hysteresis::PrandtlIshlinskii;

/// Name used in error messages.
const NAME: &str = "APA 120ML";

/// Parameters of one APA 120ML with its amplifier and strain gauge. Defaults: docs/tripod_3axis.md
/// ("APA 120ML") gives each value's source; unknown keys are rejected.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ApaParams {
    /// Stiffness at constant charge k_p (open circuit), the k_p of paper 001 Eqs. 9 and 37 [N/m].
    /// Default 2.0 N/µm: the catalogue order for the APA 120ML (docs/papers.md §2(f), not verified
    /// against a datasheet).
    pub stiffness_n_per_m: f64,
    /// Electromechanical transformation factor α_pzt, δp = α_pzt·q (Eq. 26) [m/C].
    pub charge_gain_m_per_c: f64,
    /// Small-signal capacitance C̄ (the incremental C′ right after a reversal; the C̄ of paper
    /// 001 Eq. 27) [F].
    pub capacitance_f: f64,
    /// Resistance from the amplifier to the actuator R_e (Eq. 25) [Ω].
    pub resistance_ohm: f64,
    /// Lowest voltage the amplifier applies [V]. Cedrat APA range: −20 V.
    pub voltage_min_v: f64,
    /// Highest voltage the amplifier applies [V]. Cedrat APA range: 150 V.
    pub voltage_max_v: f64,
    /// Width of the major displacement–voltage loop as a fraction of its span [-]. Default
    /// 0.12: the 10–15 % usual for PZT in open loop (assumption [S]).
    pub hysteresis_fraction: f64,
    /// Number of play operators of the Prandtl–Ishlinskii model [-].
    pub hysteresis_operators: usize,
    /// White noise of the strain-gauge reading, RMS per sample [m]. Default 1.5 nm (assumption
    /// [S]: a 16-bit conditioner over ≈ 130 µm has a 2 nm step, 0.6 nm quantisation noise).
    pub sg_noise_rms_m: f64,
}

impl Default for ApaParams {
    fn default() -> Self {
        ApaParams {
            stiffness_n_per_m: 2.0e6,
            charge_gain_m_per_c: 0.25016,
            capacitance_f: 2.2978e-6,
            resistance_ohm: 41.34,
            voltage_min_v: -20.0,
            voltage_max_v: 150.0,
            hysteresis_fraction: 0.12,
            hysteresis_operators: 20,
            sg_noise_rms_m: 1.5e-9,
        }
    }
}

impl ApaParams {
    /// Check every field's range; the error names the field.
    pub fn validate(&self) -> Result<(), ActuatorError> {
        let bad = |field: &'static str, value: f64, reason: &'static str| {
            Err(ActuatorError::InvalidParam {
                actuator: NAME,
                field,
                value,
                reason: reason.into(),
            })
        };
        for (field, value) in [
            ("stiffness_n_per_m", self.stiffness_n_per_m),
            ("charge_gain_m_per_c", self.charge_gain_m_per_c),
            ("capacitance_f", self.capacitance_f),
            ("resistance_ohm", self.resistance_ohm),
            ("voltage_max_v", self.voltage_max_v),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return bad(field, value, "must be finite and > 0");
            }
        }
        if !(self.voltage_min_v.is_finite() && self.voltage_min_v <= 0.0) {
            return bad(
                "voltage_min_v",
                self.voltage_min_v,
                "must be finite and ≤ 0 (0 V is the rest state)",
            );
        }
        if !(self.sg_noise_rms_m.is_finite() && self.sg_noise_rms_m >= 0.0) {
            return bad(
                "sg_noise_rms_m",
                self.sg_noise_rms_m,
                "must be finite and ≥ 0",
            );
        }
        if !(self.hysteresis_fraction.is_finite() && (0.0..0.4).contains(&self.hysteresis_fraction))
        {
            return bad(
                "hysteresis_fraction",
                self.hysteresis_fraction,
                "must be in [0, 0.4) (PZT shows 0.1–0.15)",
            );
        }
        if self.hysteresis_operators < 2 {
            return bad(
                "hysteresis_operators",
                self.hysteresis_operators as f64,
                "need ≥ 2",
            );
        }
        Ok(())
    }

    /// Electrical compliance α_pzt²·C̄ that voltage driving adds in series with k_p [m/N].
    pub fn electrical_compliance_m_per_n(&self) -> f64 {
        self.charge_gain_m_per_c.powi(2) * self.capacitance_f
    }

    /// Stiffness at constant voltage k_E (short circuit): 1/k_E = 1/k_p + α_pzt²·C̄ [N/m].
    pub fn short_circuit_stiffness_n_per_m(&self) -> f64 {
        1.0 / (1.0 / self.stiffness_n_per_m + self.electrical_compliance_m_per_n())
    }

    /// Effective coupling factor squared k² = 1 − k_E/k_p [-].
    pub fn coupling_factor_squared(&self) -> f64 {
        1.0 - self.short_circuit_stiffness_n_per_m() / self.stiffness_n_per_m
    }

    /// The weight a of the hysteresis operator's linear (zero-threshold) play [-]; 1 without
    /// hysteresis.
    pub fn hysteresis_linear_weight(&self) -> f64 {
        PrandtlIshlinskii::for_loop_width(
            1.0,
            self.hysteresis_fraction,
            self.hysteresis_operators.max(2),
        )
        .map(|g| g.weights()[0])
        .unwrap_or(1.0)
    }

    /// Large-signal (major-loop) capacitance C_ls = (2 − a)·C̄ [F].
    pub fn large_signal_capacitance_f(&self) -> f64 {
        (2.0 - self.hysteresis_linear_weight()) * self.capacitance_f
    }

    /// Free (unloaded) stroke over the voltage range on the major loop,
    /// α_pzt·C_ls·(V_max − V_min) [m].
    pub fn free_stroke_m(&self) -> f64 {
        self.charge_gain_m_per_c
            * self.large_signal_capacitance_f()
            * (self.voltage_max_v - self.voltage_min_v)
    }

    /// Blocked force over the voltage range, k_E·(free stroke) [N]: with δ_apa = 0,
    /// F = k_p·α q and q = C(V − αF) give F = k_E·α C V (small-signal k_E).
    pub fn blocked_force_n(&self) -> f64 {
        self.short_circuit_stiffness_n_per_m() * self.free_stroke_m()
    }

    /// Small-signal electrical time constant of the unloaded actuator, R_e·C̄ [s].
    pub fn time_constant_s(&self) -> f64 {
        self.resistance_ohm * self.capacitance_f
    }

    /// The same actuator described by its constant-voltage stiffness `k_e` [N/m] (a datasheet
    /// stiffness measured with the terminals short-circuited): k_p = 1/(1/k_E − α_pzt²C̄).
    /// Refused if k_E is not below the stiffness that makes k_p infinite.
    pub fn with_short_circuit_stiffness(&self, k_e: f64) -> Result<Self, ActuatorError> {
        let inv = 1.0 / k_e - self.electrical_compliance_m_per_n();
        if !(k_e.is_finite() && k_e > 0.0 && inv > 0.0) {
            return Err(ActuatorError::InvalidParam {
                actuator: NAME,
                field: "stiffness_n_per_m",
                value: k_e,
                reason: "a short-circuit stiffness must be > 0 and below 1/(α_pzt²·C̄)".into(),
            });
        }
        Ok(ApaParams {
            stiffness_n_per_m: 1.0 / inv,
            ..self.clone()
        })
    }
}

/// What the standalone APA reports after one step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ApaOutput {
    /// Voltage applied by the amplifier [V]; always within [voltage_min_v, voltage_max_v].
    pub voltage_v: f64,
    /// Charge q [C].
    pub charge_c: f64,
    /// Mean current over the step, Δq/dt [A].
    pub current_a: f64,
    /// Free displacement δp = α_pzt·q (Eq. 26) [m].
    pub free_displacement_m: f64,
    /// Capacitor voltage V_C = q/C′ [V].
    pub capacitor_voltage_v: f64,
    /// Strain-gauge reading: δp − F/k_p + noise [m].
    pub sg_reading_m: f64,
    /// True if the voltage demand was clamped or not finite (then the last voltage was held).
    pub saturated: bool,
}

/// One APA 120ML: hysteretic capacitance, amplifier limits, strain gauge, with explicit state.
#[derive(Debug, Clone)]
pub struct Apa {
    params: ApaParams,
    seed: u64,
    rng: ChaCha8Rng,
    /// Γ: Prandtl–Ishlinskii operator on the charge [C → C].
    gamma: PrandtlIshlinskii,
    /// (2 − a)·C̄ = C_ls [F].
    c_ls: f64,
    /// a: Γ's linear weight [-].
    a: f64,
    /// Charge q of the standalone model [C].
    charge_c: f64,
    /// Voltage applied in the last step [V].
    voltage_v: f64,
}

impl Apa {
    /// An APA at rest (0 V, no charge, hysteresis memory as after a descent to 0), SG noise from
    /// ChaCha8 seeded by `rng_seed` (same seed → bit-identical readings).
    pub fn new(params: ApaParams, rng_seed: u64) -> Result<Self, ActuatorError> {
        params.validate()?;
        let a = params.hysteresis_linear_weight();
        let c_ls = params.large_signal_capacitance_f();
        let span = c_ls * (params.voltage_max_v - params.voltage_min_v);
        let gamma = PrandtlIshlinskii::for_loop_width(
            span,
            params.hysteresis_fraction,
            params.hysteresis_operators,
        )
        .map_err(|source| ActuatorError::Hysteresis {
            actuator: NAME,
            source,
        })?;
        Ok(Apa {
            params,
            seed: rng_seed,
            rng: ChaCha8Rng::seed_from_u64(rng_seed),
            gamma,
            c_ls,
            a,
            charge_c: 0.0,
            voltage_v: 0.0,
        })
    }

    /// Back to the state just after `new`, noise stream included.
    pub fn reset(&mut self) {
        self.rng = ChaCha8Rng::seed_from_u64(self.seed);
        self.gamma.reset();
        self.charge_c = 0.0;
        self.voltage_v = 0.0;
    }

    /// The parameters.
    pub fn params(&self) -> &ApaParams {
        &self.params
    }

    /// Clamp a voltage demand to the amplifier range [V]; a non-finite demand holds `hold_v`.
    /// Returns (applied voltage [V], clamped or refused).
    pub fn clamp_voltage(&self, demand_v: f64, hold_v: f64) -> (f64, bool) {
        let (lo, hi) = (self.params.voltage_min_v, self.params.voltage_max_v);
        if !demand_v.is_finite() {
            return (hold_v.clamp(lo, hi), true);
        }
        let v = demand_v.clamp(lo, hi);
        (v, v != demand_v)
    }

    /// Hysteretic part of the capacitor voltage V_h[q] = (a·q − Γ[q])/C_ls [V] after moving the
    /// charge to `charge_c` [C] (advances the hysteresis memory).
    pub fn hysteresis_voltage(&mut self, charge_c: f64) -> f64 {
        (self.a * charge_c - self.gamma.output(charge_c)) / self.c_ls
    }

    /// V_h for the present memory, without advancing [V].
    pub fn current_hysteresis_voltage(&self, charge_c: f64) -> f64 {
        (self.a * charge_c - self.gamma.current_output()) / self.c_ls
    }

    /// A strain-gauge reading of the APA elongation δ_apa = α_pzt·q − F/k_p for charge
    /// `charge_c` [C] and compressive load `force_n` [N], plus the SG noise [m].
    pub fn strain_gauge(&mut self, charge_c: f64, force_n: f64) -> f64 {
        let n: f64 = self.rng.sample(StandardNormal);
        self.params.charge_gain_m_per_c * charge_c - force_n / self.params.stiffness_n_per_m
            + self.params.sg_noise_rms_m * n
    }

    /// Standalone step of `dt_s` [s]: demand `voltage_v` [V] (clamped to the range) and
    /// compressive load `force_n` [N], both held over the step. Solves R_e q̇ = V − q/C̄ − V_h −
    /// α F exactly with V_h and F frozen at the start of the step (V_h changes with the charge
    /// only, rate-independently, so freezing it over a step much shorter than the motion is a
    /// first-order splitting). A non-finite or non-positive `dt_s` advances nothing.
    pub fn step(&mut self, dt_s: f64, voltage_v: f64, force_n: f64) -> ApaOutput {
        let (v, saturated) = self.clamp_voltage(voltage_v, self.voltage_v);
        let p = &self.params;
        let q0 = self.charge_c;
        if dt_s.is_finite() && dt_s > 0.0 && force_n.is_finite() {
            let vh = (self.a * q0 - self.gamma.output(q0)) / self.c_ls;
            let q_eq = p.capacitance_f * (v - vh - p.charge_gain_m_per_c * force_n);
            let decay = (-dt_s / p.time_constant_s()).exp();
            self.charge_c = q_eq + (q0 - q_eq) * decay;
            self.voltage_v = v;
        }
        let q = self.charge_c;
        let current = if dt_s > 0.0 { (q - q0) / dt_s } else { 0.0 };
        let vc = q / self.params.capacitance_f + self.current_hysteresis_voltage(q);
        let load = if force_n.is_finite() { force_n } else { 0.0 };
        ApaOutput {
            voltage_v: self.voltage_v,
            charge_c: q,
            current_a: current,
            free_displacement_m: self.params.charge_gain_m_per_c * q,
            capacitor_voltage_v: vc,
            sg_reading_m: self.strain_gauge(q, load),
            saturated,
        }
    }
}

#[cfg(test)]
mod tests;
