//! The drive chain of paper 003 (docs/papers.md §4(a)): ControlDesk value ("GUI volt") →
//! DS1104 DAC (×10, 16 bit, ±10 V) → LCAM linear current amplifier (2 A/V, current limit) →
//! voice-coil motor (68.9 N/A).
//!
//! Nominal gain 10 × 2 × 68.9 = 1378 N per GUI volt. This is the number we believe (§4(g)3,
//! docs/dfm_1dof.md): every factor is a hardware constant (the DS1104 RTI DAC block maps 1.0
//! to 10 V; the LCAM and VCM constants are catalogue values), and the static test's ±5 N
//! needs only ±3.6 mV at the GUI. What cannot be right is the sweep's "0.08 V" read as a GUI
//! amplitude: it would be 110 N, 170 mm of static deflection on a ±10 mm stage.
//!
//! The amplifier is a current source with a finite output resistance R_out (finite loop
//! gain): the coil current is i = G_a·v − K_b·ẋ/R_out, so the VCM force carries a velocity
//! term −K_f·K_b/R_out·ẋ — electrical damping that exists only while the amplifier drives
//! the coil. With the output open (amplifier disabled) i = 0.

use rand::Rng;
use rand_distr::StandardNormal;

/// The DAC → amplifier → VCM chain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VcmChain {
    /// DAC output volts per GUI volt [V/V].
    pub dac_gain: f64,
    /// DAC output range, ± [V].
    pub dac_range: f64,
    /// DAC resolution [bit].
    pub dac_bits: u32,
    /// Amplifier transconductance G_a [A/V].
    pub amplifier_gain: f64,
    /// Amplifier current limit, ± [A].
    pub current_limit: f64,
    /// Amplifier output resistance R_out [Ω].
    pub output_resistance: f64,
    /// Output current noise per sample, rms [A].
    pub current_noise_rms: f64,
    /// VCM force constant K_f [N/A].
    pub force_constant: f64,
    /// VCM back-EMF constant K_b [V·s/m].
    pub back_emf_constant: f64,
}

/// What the chain did in one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveOutput {
    /// DAC output after range clamp and quantisation [V].
    pub dac_volts: f64,
    /// Coil current after the amplifier's limit [A].
    pub current: f64,
    /// VCM force on the motion head [N].
    pub force: f64,
    /// True when the amplifier's current limit acted.
    pub current_limited: bool,
}

impl VcmChain {
    /// Nominal force per GUI volt, dac_gain·G_a·K_f [N/V] (1378 N/V for the paper's chain).
    pub fn force_per_gui_volt(&self) -> f64 {
        self.dac_gain * self.amplifier_gain * self.force_constant
    }

    /// GUI volts that command `force` [N] through the nominal chain [V].
    pub fn gui_volts_for_force(&self, force: f64) -> f64 {
        force / self.force_per_gui_volt()
    }

    /// Nominal force of a DAC output `dac_volts` [V] (no back-EMF, no noise) [N].
    pub fn nominal_force_of_dac(&self, dac_volts: f64) -> f64 {
        dac_volts * self.amplifier_gain * self.force_constant
    }

    /// One DAC step [V].
    pub fn dac_lsb(&self) -> f64 {
        2.0 * self.dac_range / 2f64.powi(self.dac_bits as i32)
    }

    /// Force of one DAC step [N] (42 mN for the paper's chain).
    pub fn force_lsb(&self) -> f64 {
        self.nominal_force_of_dac(self.dac_lsb())
    }

    /// The largest force the amplifier can deliver, K_f·I_max [N].
    pub fn max_force(&self) -> f64 {
        self.force_constant * self.current_limit
    }

    /// Electrical damping while driven, c_e = K_f·K_b/R_out [N·s/m].
    pub fn electrical_damping(&self) -> f64 {
        self.force_constant * self.back_emf_constant / self.output_resistance
    }

    /// DAC output for a GUI value: ×dac_gain, clamped to the range, rounded to a code [V].
    pub fn dac(&self, gui_volts: f64) -> f64 {
        let v = (gui_volts * self.dac_gain).clamp(-self.dac_range, self.dac_range);
        let lsb = self.dac_lsb();
        // Codes run from −2^(b−1) to 2^(b−1) − 1 (two's complement DAC).
        let half = 2f64.powi(self.dac_bits as i32 - 1);
        (v / lsb).round().clamp(-half, half - 1.0) * lsb
    }

    /// One sample of the chain: GUI value, motion-head velocity `velocity` [m/s] (back-EMF),
    /// `enabled` (false: output open, no current), noise from `rng`.
    pub fn drive<R: Rng>(
        &self,
        gui_volts: f64,
        velocity: f64,
        enabled: bool,
        rng: &mut R,
    ) -> DriveOutput {
        let dac_volts = self.dac(gui_volts);
        if !enabled {
            return DriveOutput {
                dac_volts,
                current: 0.0,
                force: 0.0,
                current_limited: false,
            };
        }
        let noise = if self.current_noise_rms > 0.0 {
            let n: f64 = rng.sample(StandardNormal);
            n * self.current_noise_rms
        } else {
            0.0
        };
        let raw = self.amplifier_gain * dac_volts
            - self.back_emf_constant * velocity / self.output_resistance
            + noise;
        let current = raw.clamp(-self.current_limit, self.current_limit);
        DriveOutput {
            dac_volts,
            current,
            force: self.force_constant * current,
            current_limited: current != raw,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn chain() -> VcmChain {
        VcmChain {
            dac_gain: 10.0,
            dac_range: 10.0,
            dac_bits: 16,
            amplifier_gain: 2.0,
            current_limit: 1.0,
            output_resistance: 6900.0,
            current_noise_rms: 0.0,
            force_constant: 68.9,
            back_emf_constant: 68.9,
        }
    }

    #[test]
    fn nominal_gain_is_1378_n_per_gui_volt_and_one_code_is_42_mn() {
        let c = chain();
        assert!((c.force_per_gui_volt() - 1378.0).abs() < 1e-9);
        assert!((c.force_lsb() - 20.0 / 65536.0 * 2.0 * 68.9).abs() < 1e-12);
        // The paper's sweep amplitude read as GUI volts would be 110 N.
        assert!((0.08 * c.force_per_gui_volt() - 110.24).abs() < 1e-9);
    }

    #[test]
    fn current_never_exceeds_the_limit_and_back_emf_opposes_motion() {
        let c = VcmChain {
            current_noise_rms: 1e-3,
            ..chain()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for &(g, v) in &[
            (1.0, 0.0),
            (-1.0, 0.0),
            (1e6, 10.0),
            (-1e6, -10.0),
            (0.0, -1e4),
            (0.0, 1e4),
        ] {
            let d = c.drive(g, v, true, &mut rng);
            assert!(d.current.abs() <= c.current_limit, "{d:?}");
            assert!(d.force.abs() <= c.max_force() + 1e-12);
        }
        let c0 = chain();
        let d = c0.drive(0.0, 0.1, true, &mut rng);
        assert!((d.force + c0.electrical_damping() * 0.1).abs() < 1e-12);
        assert_eq!(c0.drive(0.5, 0.1, false, &mut rng).force, 0.0);
    }

    #[test]
    fn dac_quantises_to_codes_and_clamps_to_range() {
        let c = chain();
        let v = c.dac(2.5 / 1378.0);
        let code = v / c.dac_lsb();
        assert!(
            (code - code.round()).abs() < 1e-9 && (code - 59.0).abs() < 1e-9,
            "{code}"
        );
        assert!(c.dac(5.0) <= 10.0 && c.dac(-5.0) >= -10.0);
    }
}
