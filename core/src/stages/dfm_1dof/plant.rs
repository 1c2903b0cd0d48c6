//! The fixed-step simulator of the DFM loop hardware: DS1104 sample clock, loop delay, DAC,
//! amplifier, VCM, two-mass mechanics and encoder.
//!
//! Timing of one sample k (t_k = k·T_s): the encoder is read at t_k ([`DfmPlant::measure`]);
//! the controller's command computed from it enters a delay line of `d` samples and is
//! written to the DAC at t_{k+d}, held until t_{k+d+1} ([`DfmPlant::step`]). The mechanics are
//! integrated with the exact ZOH discretisation of `linear_dynamics` — exact because the DAC
//! really is a zero-order hold. The loop delay seen by a continuous-time analysis is
//! (d + ½)·T_s (the ½ is the hold).
//!
//! The back-EMF current uses the velocity at the start of the sample (explicit), which keeps
//! the amplifier's current limit exact; with c_e ≈ 0.7 N·s/m and T_s = 100 µs the lag is
//! immaterial (phase 2.5 mrad at the resonance).

use std::collections::VecDeque;

use nalgebra::{Matrix4, Vector4};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::encoder::Encoder;
use super::model::DfmModel;
use super::vcm::{DriveOutput, VcmChain};
use super::DfmError;
use crate::linear_dynamics::DiscreteMechanics;

/// The simulated stage with its driver chain and encoder.
#[derive(Debug, Clone)]
pub struct DfmPlant {
    ad: Matrix4<f64>,
    bd: Vector4<f64>,
    /// State [x_s, x_p, ẋ_s, ẋ_p] [m, m, m/s, m/s].
    x: Vector4<f64>,
    ts: f64,
    k: u64,
    chain: VcmChain,
    encoder: Encoder,
    rng: ChaCha8Rng,
    delay_line: VecDeque<f64>,
    amplifier_enabled: bool,
    last: DriveOutput,
    peak_current: f64,
    travel: f64,
    travel_exceeded: bool,
}

impl DfmPlant {
    /// A plant at rest. `zeta_mech` is the modal damping ratio of both modes [-], `ts` the
    /// sample time [s], `delay_samples` the loop delay d [samples], `seed` the noise seed.
    pub fn new(
        model: &DfmModel,
        zeta_mech: f64,
        chain: VcmChain,
        encoder: Encoder,
        ts: f64,
        delay_samples: usize,
        seed: u64,
    ) -> Result<Self, DfmError> {
        let c = model.mechanical_damping(zeta_mech)?;
        let d = DiscreteMechanics::new(
            &model.mass_matrix(),
            &c,
            &model.stiffness_matrix(),
            &model.input_matrix(),
            ts,
        )?;
        let ad = Matrix4::from_iterator(d.ad.iter().copied());
        let bd = Vector4::from_iterator(d.bd.iter().copied());
        Ok(DfmPlant {
            ad,
            bd,
            x: Vector4::zeros(),
            ts,
            k: 0,
            chain,
            encoder,
            rng: ChaCha8Rng::seed_from_u64(seed),
            delay_line: std::iter::repeat_n(0.0, delay_samples).collect(),
            amplifier_enabled: true,
            last: DriveOutput {
                dac_volts: 0.0,
                current: 0.0,
                force: 0.0,
                current_limited: false,
            },
            peak_current: 0.0,
            travel: model.travel,
            travel_exceeded: false,
        })
    }

    /// Sample time T_s [s].
    pub fn sample_time(&self) -> f64 {
        self.ts
    }

    /// Loop delay d [samples].
    pub fn delay_samples(&self) -> usize {
        self.delay_line.len()
    }

    /// Simulated time t_k [s].
    pub fn time(&self) -> f64 {
        self.k as f64 * self.ts
    }

    /// The drive chain.
    pub fn chain(&self) -> &VcmChain {
        &self.chain
    }

    /// The encoder.
    pub fn encoder(&self) -> &Encoder {
        &self.encoder
    }

    /// Encoder reading of the motion head at t_k [m].
    pub fn measure(&self) -> f64 {
        self.encoder.read(self.x[1])
    }

    /// True motion-head position x_p (simulator truth, not observable on the rig) [m].
    pub fn position(&self) -> f64 {
        self.x[1]
    }

    /// True motion-head velocity [m/s].
    pub fn velocity(&self) -> f64 {
        self.x[3]
    }

    /// True secondary-stage position x_s [m].
    pub fn secondary_position(&self) -> f64 {
        self.x[0]
    }

    /// True secondary-stage velocity [m/s].
    pub fn secondary_velocity(&self) -> f64 {
        self.x[2]
    }

    /// Put both stages at rest at the static deflection under `force` [N] on the head (the
    /// paper's "initial deflection by an ephemeral force").
    pub fn set_static_deflection(&mut self, model: &DfmModel, force: f64) {
        let [xs, xp] = model.static_deflection(force);
        self.x = Vector4::new(xs, xp, 0.0, 0.0);
    }

    /// Enable (drive the coil) or disable (output open, no current, no back-EMF damping).
    pub fn set_amplifier_enabled(&mut self, on: bool) {
        self.amplifier_enabled = on;
    }

    /// Empty the loop delay line (commands in flight are dropped).
    pub fn clear_delay_line(&mut self) {
        self.delay_line.iter_mut().for_each(|v| *v = 0.0);
    }

    /// What the chain applied in the last sample.
    pub fn last_drive(&self) -> DriveOutput {
        self.last
    }

    /// Largest |coil current| since the last reset [A].
    pub fn peak_current(&self) -> f64 {
        self.peak_current
    }

    /// Reset the peak-current and travel monitors.
    pub fn reset_monitors(&mut self) {
        self.peak_current = 0.0;
        self.travel_exceeded = false;
    }

    /// True if the motion head has left ±travel since the last reset (no end stop is modelled).
    pub fn travel_exceeded(&self) -> bool {
        self.travel_exceeded
    }

    /// Advance one sample: `gui_volts` is the command computed from this sample's
    /// measurement; it is applied `d` samples later. Returns what was applied now.
    pub fn step(&mut self, gui_volts: f64) -> DriveOutput {
        let applied = if self.delay_line.is_empty() {
            gui_volts
        } else {
            self.delay_line.push_back(gui_volts);
            self.delay_line.pop_front().unwrap_or(0.0)
        };
        let out = self
            .chain
            .drive(applied, self.x[3], self.amplifier_enabled, &mut self.rng);
        self.last = out;
        self.peak_current = self.peak_current.max(out.current.abs());
        self.step_force(out.force);
        out
    }

    /// Advance one sample with the force `force` [N] on the motion head held over it: the
    /// mechanics alone, for a node set in which the VCM driver is a separate node.
    pub fn step_force(&mut self, force: f64) {
        self.x = self.ad * self.x + self.bd * force;
        self.k += 1;
        if self.x[1].abs() > self.travel {
            self.travel_exceeded = true;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stages::dfm_1dof::model::test_model;

    fn chain() -> VcmChain {
        VcmChain {
            dac_gain: 10.0,
            dac_range: 10.0,
            dac_bits: 16,
            amplifier_gain: 2.0,
            current_limit: 1.0,
            output_resistance: 6845.0,
            current_noise_rms: 0.0,
            force_constant: 68.9,
            back_emf_constant: 68.9,
        }
    }

    #[test]
    fn command_reaches_the_dac_after_the_loop_delay() {
        let m = test_model();
        for d in [0usize, 1, 3] {
            let mut p = DfmPlant::new(&m, 0.03, chain(), Encoder::new(0.5e-6), 1e-4, d, 1).unwrap();
            let applied: Vec<f64> = (0..6)
                .map(|k| p.step(if k == 0 { 0.001 } else { 0.0 }).dac_volts)
                .collect();
            for (k, a) in applied.iter().enumerate() {
                assert_eq!(*a != 0.0, k == d, "d={d} k={k} {applied:?}");
            }
        }
    }

    #[test]
    fn held_force_settles_to_static_deflection_and_open_coil_gives_no_force() {
        let m = test_model();
        let c = chain();
        let mut p = DfmPlant::new(&m, 0.2, c, Encoder::new(0.5e-6), 1e-4, 1, 1).unwrap();
        let v = c.gui_volts_for_force(1.0);
        for _ in 0..40_000 {
            p.step(v);
        }
        let f = c.nominal_force_of_dac(c.dac(v));
        assert!(
            (p.position() - f / m.static_stiffness()).abs() < 1e-9,
            "{}",
            p.position()
        );
        assert!((p.secondary_position() - 0.5 * p.position()).abs() < 1e-9);
        assert!((p.measure() - p.position()).abs() <= 0.25e-6 + 1e-15);
        p.set_amplifier_enabled(false);
        assert_eq!(p.step(v).force, 0.0);
    }
}
