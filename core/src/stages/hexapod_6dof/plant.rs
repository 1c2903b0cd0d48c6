//! The simulated platform (`stage_sim`): six valves and legs, the platform's 6-DOF dynamics,
//! six LVDTs and six probes, stepped at the control period with the valve coil currents as
//! input. Its parameters are the *real* platform's, which the nominal model does not know:
//!
//! - leg-end coordinates off Table 1 by a seeded random error (paper Sec. 6: "the real values
//!   of the coordinates of the legs' fixed points deviate from the nominal values");
//! - the influence matrix K it really has (default: the paper's FE factors);
//! - per-valve static gain errors and a smooth, repeatable nonlinearity of each valve's
//!   characteristic, p = G_v·(1 + ε_i)·i·(1 + √2·σ·sin(2π·G_v·i/λ + φ_i)): the "deviations …
//!   of the actual values of the hydraulic pressure" from the given ones that the paper blames
//!   for its prediction error. Static, not a noise: a pressure ripple would dither the legs'
//!   hysteresis away, and the paper measured 2.24 %;
//! - a pressure gauge per leg (the paper's leg calibration is against measured pressure);
//! - probe and LVDT noise, bandwidth and ADC (the generic displacement-probe model of
//!   [`crate::sensor::capacitive`], parameterised as an LVDT and as the platform probes).
//!
//! Mechanics: M·Δ̈ + C·Δ̇ + K_p·Δ = B_sim·δ with M and K_p from the welded-leg model on the real
//! geometry, modal damping, and B_sim = K_p·R_d,true⁻¹·K, so the static pose is
//! Δ = R_d,true⁻¹·K·δ (Eqs. 16, 18) for the legs' free elongations δ. Exact zero-order-hold
//! discretisation (modes at 6·10³–1.2·10⁴ rad/s are integrated exactly at any step).
//!
//! Each LVDT reads its leg's free elongation δ_i (the pressurised cylinder's own strain; the
//! elastic strain from the small reaction forces of the other legs is left out). So the
//! simulator's true transfer matrix from LVDT elongations to probe readings is
//! R_tr,true = R_m·R_d,true⁻¹·K, which [`PlantTruth::rtr`] holds and identification recovers.

use nalgebra::{DMatrix, Matrix6, SMatrix, SVector, Vector3, Vector6};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use super::geometry::{HexapodGeometry, LEGS};
use super::influence::InfluenceFactors;
use super::model::HexapodModel;
use super::params::StageSimParams;
use super::plucker::jacobian_rd;
use super::probes::{probe_matrix_rm, transfer_matrix_rtr};
use super::valve::{SecondOrderLink, ValveDriver, ValveHydraulics};
use super::HexapodError;
use crate::actuator::hydraulic_leg::{HydraulicLeg, HydraulicLegParams};
use crate::linear_dynamics::DiscreteMechanics;
use crate::modal;
use crate::sensor::capacitive::{CapacitiveParams, CapacitiveProbe};

/// ADC resolution of the six pose probes [bit].
pub const PROBE_ADC_BITS: u32 = 16;

/// What the simulator really is (for checks and notes; never given to an estimator).
#[derive(Debug, Clone, PartialEq)]
pub struct PlantTruth {
    /// The real leg ends (probes as nominal).
    pub geometry: HexapodGeometry,
    /// The real influence factors.
    pub influence: InfluenceFactors,
    /// Real static gain of each valve relative to nominal [-].
    pub valve_gain_factors: [f64; LEGS],
    /// Phase φ_i of each valve's characteristic deviation [rad].
    pub valve_nonlinearity_phase_rad: [f64; LEGS],
    /// R_d of the real geometry.
    pub rd: Matrix6<f64>,
    /// R_m of the probes.
    pub rm: Matrix6<f64>,
    /// R_tr,true = R_m·R_d⁻¹·K: probe reading per LVDT elongation [m/m].
    pub rtr: Matrix6<f64>,
    /// Natural angular frequencies of the platform on its legs [rad/s].
    pub natural_frequencies_rad_s: Vec<f64>,
}

/// One step's outputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantSample {
    /// Time at the end of the step [s].
    pub t_s: f64,
    /// Pressure in each leg [Pa].
    pub pressure_pa: [f64; LEGS],
    /// Pressure gauge readings: the pressure + gauge noise [Pa].
    pub gauge_pa: [f64; LEGS],
    /// Free elongation of each leg δ [m].
    pub elongation_m: Vector6<f64>,
    /// LVDT readings [m] (±∞: out of the LVDT's range).
    pub lvdt_m: Vector6<f64>,
    /// True platform displacement Δ [m, rad].
    pub pose: Vector6<f64>,
    /// Probe readings d_m [m] (±∞: out of the probe's range).
    pub probes_m: Vector6<f64>,
}

/// The simulated platform.
#[derive(Debug, Clone)]
pub struct HexapodPlant {
    dt_s: f64,
    t_s: f64,
    valves: Vec<ValveHydraulics>,
    /// Real pressure per coil current of each valve [Pa/A].
    valve_gain_pa_per_a: [f64; LEGS],
    legs: Vec<HydraulicLeg>,
    ad: SMatrix<f64, 12, 12>,
    bd: SMatrix<f64, 12, 6>,
    x: SVector<f64, 12>,
    delta: Vector6<f64>,
    lvdts: Vec<CapacitiveProbe>,
    probes: Vec<CapacitiveProbe>,
    rng: ChaCha8Rng,
    /// √2·σ of the valve characteristic deviation [-].
    nonlinearity_amplitude: f64,
    /// 2π/λ [rad/Pa].
    nonlinearity_wavenumber: f64,
    nominal_valve_gain_pa_per_a: f64,
    gauge_noise_rms_pa: f64,
    truth: PlantTruth,
}

impl HexapodPlant {
    /// The real platform of `model` and `sim` (geometry and valve errors drawn from `sim.seed`,
    /// the same for every run), with valves of link `link`, driver `driver` and relief
    /// `relief_pa` [Pa], legs `leg`, stepped every `dt_s` [s]; the noise of this run is drawn
    /// from `sim.seed` combined with `stream`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        model: &HexapodModel,
        sim: &StageSimParams,
        link: &SecondOrderLink,
        driver: &ValveDriver,
        relief_pa: f64,
        leg: &HydraulicLegParams,
        dt_s: f64,
        stream: u64,
    ) -> Result<Self, HexapodError> {
        let mut real = ChaCha8Rng::seed_from_u64(sim.seed);
        let geometry = model
            .geometry
            .perturbed(sim.geometry_error_rms_m, &mut real);
        let valve_gain_factors: [f64; LEGS] = std::array::from_fn(|_| {
            let n: f64 = real.sample(StandardNormal);
            1.0 + sim.valve_gain_error_rms * n
        });
        let valve_nonlinearity_phase_rad: [f64; LEGS] =
            std::array::from_fn(|_| real.gen_range(0.0..2.0 * std::f64::consts::PI));
        let [a, b, c, d] = sim.influence;
        let influence = InfluenceFactors { a, b, c, d };
        let k = influence.k_matrix();
        let rd = jacobian_rd(&geometry);
        let rm = probe_matrix_rm(&geometry);
        let rtr = transfer_matrix_rtr(&rm, &rd)? * k;
        let mech = model.mechanics(&geometry)?;
        let rd_inv = rd.try_inverse().ok_or_else(|| HexapodError::Singular {
            what: "real Jacobian R_d".into(),
        })?;
        let b_sim = mech.stiffness * rd_inv * k;
        let dm = |m: &Matrix6<f64>| DMatrix::from_fn(6, 6, |i, j| m[(i, j)]);
        let (mm, km) = (dm(&mech.mass), dm(&mech.stiffness));
        let modes = modal::modes(&mm, &km)?;
        let cm = modal::modal_damping(&mm, &modes, &[sim.platform_damping_ratio]);
        let disc = DiscreteMechanics::new(&mm, &cm, &km, &dm(&b_sim), dt_s)?;
        let ad = SMatrix::<f64, 12, 12>::from_fn(|i, j| disc.ad[(i, j)]);
        let bd = SMatrix::<f64, 12, 6>::from_fn(|i, j| disc.bd[(i, j)]);
        let seed = sim
            .seed
            .wrapping_mul(0x9E37_79B9_7F4A_7C15)
            .wrapping_add(stream);
        let mut valves = Vec::with_capacity(LEGS);
        let mut legs = Vec::with_capacity(LEGS);
        let mut lvdts = Vec::with_capacity(LEGS);
        let mut probes = Vec::with_capacity(LEGS);
        for i in 0..LEGS {
            valves.push(ValveHydraulics::new(link, dt_s, relief_pa)?);
            legs.push(HydraulicLeg::new(HydraulicLegParams {
                name: format!("leg {}", i + 1),
                ..leg.clone()
            })?);
            lvdts.push(CapacitiveProbe::new(
                CapacitiveParams {
                    name: format!("LVDT leg {}", i + 1),
                    range_m: sim.lvdt_range_m,
                    zero_offset_m: 0.1 * sim.lvdt_range_m,
                    bandwidth_hz: sim.lvdt_bandwidth_hz,
                    noise_rms_m: sim.lvdt_noise_rms_m,
                    adc_bits: 16,
                },
                seed.wrapping_add(101 + i as u64),
            )?);
            probes.push(CapacitiveProbe::new(
                CapacitiveParams {
                    name: format!("probe {}", i + 1),
                    range_m: sim.probe_range_m,
                    zero_offset_m: 0.5 * sim.probe_range_m,
                    bandwidth_hz: sim.probe_bandwidth_hz,
                    noise_rms_m: sim.probe_noise_rms_m,
                    adc_bits: PROBE_ADC_BITS,
                },
                seed.wrapping_add(201 + i as u64),
            )?);
        }
        Ok(HexapodPlant {
            dt_s,
            t_s: 0.0,
            valves,
            valve_gain_pa_per_a: std::array::from_fn(|i| {
                driver.valve_gain_pa_per_a * valve_gain_factors[i]
            }),
            legs,
            ad,
            bd,
            x: SVector::zeros(),
            delta: Vector6::zeros(),
            lvdts,
            probes,
            rng: ChaCha8Rng::seed_from_u64(seed),
            nonlinearity_amplitude: std::f64::consts::SQRT_2 * sim.valve_nonlinearity_rms,
            nonlinearity_wavenumber: 2.0 * std::f64::consts::PI / sim.valve_nonlinearity_period_pa,
            nominal_valve_gain_pa_per_a: driver.valve_gain_pa_per_a,
            gauge_noise_rms_pa: sim.gauge_noise_rms_pa,
            truth: PlantTruth {
                geometry,
                influence,
                valve_gain_factors,
                valve_nonlinearity_phase_rad,
                rd,
                rm,
                rtr,
                natural_frequencies_rad_s: modes.omega.iter().copied().collect(),
            },
        })
    }

    /// The step [s].
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// Time since the start [s].
    pub fn t_s(&self) -> f64 {
        self.t_s
    }

    /// The simulator's truth.
    pub fn truth(&self) -> &PlantTruth {
        &self.truth
    }

    /// The legs (state, parameters).
    pub fn legs(&self) -> &[HydraulicLeg] {
        &self.legs
    }

    /// True platform displacement Δ [m, rad].
    pub fn pose(&self) -> Vector6<f64> {
        Vector6::from_fn(|i, _| self.x[i])
    }

    /// True displacement of the platform point `p` [m] (base frame at rest): v + ω × p [m].
    pub fn point_displacement(&self, p: &Vector3<f64>) -> Vector3<f64> {
        let v = Vector3::new(self.x[0], self.x[1], self.x[2]);
        let w = Vector3::new(self.x[3], self.x[4], self.x[5]);
        v + w.cross(p)
    }

    /// Advance one step with the valve coil currents `current_a` [A] held over it.
    pub fn step(&mut self, current_a: &[f64; LEGS]) -> Result<PlantSample, HexapodError> {
        let mut pressure_pa = [0.0; LEGS];
        let mut gauge_pa = [0.0; LEGS];
        for i in 0..LEGS {
            let nominal = self.nominal_valve_gain_pa_per_a * current_a[i];
            let shape = 1.0
                + self.nonlinearity_amplitude
                    * (self.nonlinearity_wavenumber * nominal
                        + self.truth.valve_nonlinearity_phase_rad[i])
                        .sin();
            // The valve's characteristic sets the target; W1 and the relief act on it.
            pressure_pa[i] =
                self.valves[i].step(self.valve_gain_pa_per_a[i] * current_a[i] * shape);
            self.delta[i] = self.legs[i].apply(pressure_pa[i])?;
            let g: f64 = self.rng.sample(StandardNormal);
            gauge_pa[i] = pressure_pa[i] + self.gauge_noise_rms_pa * g;
        }
        self.x = self.ad * self.x + self.bd * self.delta;
        self.t_s += self.dt_s;
        let pose = self.pose();
        let dm = self.truth.rm * pose;
        let mut lvdt_m = Vector6::zeros();
        let mut probes_m = Vector6::zeros();
        for i in 0..LEGS {
            // A sensor out of its range is a flagged reading (±∞), not a plant fault: the stage
            // goes on and the reading returns when the target is back in range.
            lvdt_m[i] = self.lvdts[i].sample_flagged(self.dt_s, self.delta[i]);
            probes_m[i] = self.probes[i].sample_flagged(self.dt_s, dm[i]);
        }
        Ok(PlantSample {
            t_s: self.t_s,
            pressure_pa,
            gauge_pa,
            elongation_m: self.delta,
            lvdt_m,
            pose,
            probes_m,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stages::hexapod_6dof::setup::HexapodSetup;
    use crate::stages::hexapod_6dof::stage::{PARAMS, URDF};

    /// A probe pushed out of its range reads ±∞ and the platform goes on stepping; when the
    /// legs come back the readings are finite again (the stage used to stop on the first
    /// out-of-range sample, and stage_sim with it).
    #[test]
    fn a_probe_out_of_range_is_flagged_and_reads_again_when_back() {
        let mut s = HexapodSetup::load(URDF.text, URDF.path, PARAMS.text, PARAMS.path).unwrap();
        // ±1 µm around the probes' zero: a few bar of leg pressure takes them out.
        s.params.stage_sim.probe_range_m = 2e-6;
        let mut plant = s.plant(0).unwrap();
        let (i_up, _) = s.driver.current_for(100e5);
        let mut flagged = 0;
        for _ in 0..2000 {
            let smp = plant
                .step(&[i_up; LEGS])
                .expect("a flagged probe is no plant fault");
            flagged += usize::from(smp.probes_m.iter().any(|v| v.is_infinite()));
        }
        assert!(
            flagged > 1000,
            "{flagged} of 2000 samples flagged at 100 bar"
        );
        let mut last = Vector6::zeros();
        for _ in 0..20_000 {
            last = plant.step(&[0.0; LEGS]).unwrap().probes_m;
        }
        assert!(
            last.iter().all(|v| v.is_finite()),
            "back at 0 bar: {last:?}"
        );
    }
}
