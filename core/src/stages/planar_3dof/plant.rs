//! The simulated physical stage: reduced FE dynamics (ports + plate, Guyan-condensed from the
//! URDF model, modal damping), three PPCAs with their SGS servos, the preload springs, and
//! three capacitive probes. Advances at the fine physics step; the controller samples it.

use nalgebra::{DMatrix, DVector};

use super::dlm::SeriesSprings;
use super::dynamics::{simulation_masters, with_actuators};
use super::fusion::ProbeLayout;
use super::model::{PlanarError, PlanarModel, CHAINS};
use crate::actuator::ppca::{Ppca, PpcaOutput, PpcaParams};
use crate::linear_dynamics::DiscreteMechanics;
use crate::modal;
use crate::sensor::capacitive::{CapacitiveParams, CapacitiveProbe};

/// Physical parameters of the simulated stage beyond the URDF.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantConfig {
    /// PPCA model (all three units).
    pub ppca: PpcaParams,
    /// Capacitive probe model (all three).
    pub probe: CapacitiveParams,
    /// External preload stiffness k_pr [N/m].
    pub k_pr: f64,
    /// Modal damping ratio of every mode [-] (paper gives none; 0.02 is typical of a
    /// monolithic aluminium flexure stage, docs/papers.md §1(f)).
    pub modal_damping: f64,
    /// Physics step [s].
    pub physics_dt: f64,
    /// Thermal drift of the structure between probes and plate, as a random walk of the
    /// plate's x and y [m/√s] (0 disables). Invisible to the SGS, seen by the probes.
    pub thermal_drift_m_per_sqrt_s: f64,
    /// Seed of all noise in the plant.
    pub seed: u64,
}

/// The stage in motion.
#[derive(Debug, Clone)]
pub struct PlanarPlant {
    mech: DiscreteMechanics,
    springs: SeriesSprings,
    ppcas: Vec<Ppca>,
    probes: Vec<CapacitiveProbe>,
    layout: ProbeLayout,
    last: [PpcaOutput; CHAINS],
    force: DVector<f64>,
    t: f64,
    probe_zero: [f64; 3],
    nominal: [f64; CHAINS],
    /// Rows: relative rotation of each tree hinge [rad] per condensed coordinate.
    hinge_rows: DMatrix<f64>,
    hinge_names: Vec<String>,
    drift: [f64; 2],
    drift_sigma: f64,
    rng: rand_chacha::ChaCha8Rng,
}

impl PlanarPlant {
    /// Build from the elastic model.
    pub fn new(model: &PlanarModel, k_k: f64, cfg: &PlantConfig) -> Result<Self, PlanarError> {
        let springs = SeriesSprings {
            k_ppca: cfg.ppca.stiffness_n_per_m,
            k_pr: cfg.k_pr,
            k_k,
        };
        let r = with_actuators(model, &springs);
        let masters = simulation_masters(model, &r);
        let (k, m, psi) = r.condense(&masters)?;
        // Hinge angles from the condensed coordinates: d = T·Ψ·q, angle = θ_child − θ_parent.
        let tpsi = &r.t * &psi;
        let tree: Vec<(String, (usize, usize))> = model
            .mech
            .hinges
            .iter()
            .filter(|(n, _)| {
                model
                    .urdf
                    .joint(n)
                    .map(|j| !j.loop_closure)
                    .unwrap_or(false)
            })
            .map(|(n, h)| (n.clone(), (h.parent_node, h.child_node)))
            .collect();
        let mut hinge_rows = DMatrix::zeros(tree.len(), masters.len());
        for (row, (_, (p, c))) in tree.iter().enumerate() {
            let diff = tpsi.row(3 * c + 2) - tpsi.row(3 * p + 2);
            hinge_rows.set_row(row, &diff);
        }
        let hinge_names = tree.into_iter().map(|(n, _)| n).collect();
        let modes = modal::modes(&m, &k).map_err(|e| PlanarError::Invalid(e.to_string()))?;
        let c = modal::modal_damping(&m, &modes, &[cfg.modal_damping]);
        // Ports are the first three masters; the PPCA drives each through k_s = k_PPCA ⊕ k_pr.
        let mut b = DMatrix::zeros(masters.len(), CHAINS);
        for i in 0..CHAINS {
            b[(i, i)] = springs.actuator_stiffness();
        }
        let mech = DiscreteMechanics::new(&m, &c, &k, &b, cfg.physics_dt)
            .map_err(|e| PlanarError::Invalid(e.to_string()))?;
        let mut ppcas = Vec::new();
        let mut probes = Vec::new();
        for i in 0..CHAINS {
            ppcas.push(
                Ppca::new(
                    cfg.ppca.clone(),
                    cfg.seed.wrapping_mul(31).wrapping_add(i as u64),
                )
                .map_err(|e| PlanarError::Invalid(e.to_string()))?,
            );
            let mut pp = cfg.probe.clone();
            pp.name = format!("probe_{}", i + 1);
            probes.push(
                CapacitiveProbe::new(pp, cfg.seed.wrapping_mul(57).wrapping_add(100 + i as u64))
                    .map_err(|e| PlanarError::Invalid(e.to_string()))?,
            );
        }
        let zero = PpcaOutput {
            nominal_displacement_m: 0.0,
            voltage_v: 0.0,
            sgs_reading_m: 0.0,
            saturated: false,
        };
        Ok(PlanarPlant {
            mech,
            springs,
            ppcas,
            probes,
            layout: ProbeLayout::from_model(model)?,
            last: [zero; CHAINS],
            force: DVector::zeros(CHAINS),
            t: 0.0,
            probe_zero: [0.0; 3],
            nominal: [0.0; CHAINS],
            hinge_rows,
            hinge_names,
            drift: [0.0; 2],
            drift_sigma: cfg.thermal_drift_m_per_sqrt_s,
            rng: rand::SeedableRng::seed_from_u64(cfg.seed.wrapping_mul(91).wrapping_add(7)),
        })
    }

    /// Simulated time [s].
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Physics step [s].
    pub fn dt(&self) -> f64 {
        self.mech.dt
    }

    /// Advance one physics step with the PPCA servo commands `cmd` [m] (SGS set-points),
    /// running the plant's own PPCA models (the in-process loop).
    pub fn step(&mut self, cmd: [f64; CHAINS]) {
        let dt = self.mech.dt;
        let mut nominal = [0.0; CHAINS];
        for i in 0..CHAINS {
            self.last[i] = self.ppcas[i].step_servo(dt, cmd[i]);
            nominal[i] = self.last[i].nominal_displacement_m;
        }
        self.step_mechanics(nominal);
    }

    /// Advance one physics step with the PPCA nominal displacements δ_PPCA [m] given (by a
    /// separate driver, as in the node suite).
    pub fn step_mechanics(&mut self, delta_ppca: [f64; CHAINS]) {
        let dt = self.mech.dt;
        self.nominal = delta_ppca;
        for i in 0..CHAINS {
            self.force[i] = delta_ppca[i];
        }
        self.mech.step(&self.force);
        if self.drift_sigma > 0.0 {
            let n =
                rand_distr::Normal::new(0.0, self.drift_sigma * dt.sqrt()).expect("finite sigma");
            for d in self.drift.iter_mut() {
                *d += rand_distr::Distribution::sample(&n, &mut self.rng);
            }
        }
        self.t += dt;
    }

    /// True plate pose relative to the probes (x [m], y [m], θ [rad]): the elastic motion
    /// plus the thermal drift.
    pub fn pose(&self) -> [f64; 3] {
        let q = self.mech.q();
        [q[3] + self.drift[0], q[4] + self.drift[1], q[5]]
    }

    /// Zero the probes at `pose` (they are set to mid-range at the working pose, as on the
    /// real stage, where the plate sits rotated by the PPCAs' half-stroke). Readings are then
    /// gap changes from that pose; [`PlanarPlant::probe_zero`] gives the offsets to add back.
    pub fn zero_probes_at(&mut self, pose: [f64; 3]) {
        self.probe_zero = self.layout.readings(pose);
    }

    /// Reading offsets of the zeroed probes [m].
    pub fn probe_zero(&self) -> [f64; 3] {
        self.probe_zero
    }

    /// Port displacements δ_k [m].
    pub fn ports(&self) -> [f64; CHAINS] {
        let q = self.mech.q();
        [q[0], q[1], q[2]]
    }

    /// PPCA outputs of the last step (nominal displacement, voltage, SGS reading).
    pub fn ppca(&self) -> &[PpcaOutput; CHAINS] {
        &self.last
    }

    /// Preload displacement variation δ_pr = F/k_pr per chain [m] (Eq. 4).
    pub fn delta_pr(&self) -> [f64; CHAINS] {
        let p = self.ports();
        let ks = self.springs.actuator_stiffness();
        std::array::from_fn(|i| ks * (self.nominal[i] - p[i]) / self.springs.k_pr)
    }

    /// Tree-hinge names (URDF joints) and their rotations [rad], for `joint_states`.
    pub fn hinge_angles(&self) -> (&[String], Vec<f64>) {
        let a = &self.hinge_rows * self.mech.q();
        (&self.hinge_names, a.iter().copied().collect())
    }

    /// Probe readings [m] (`dt` since the previous sample, for the probes' filters).
    pub fn sample_probes(&mut self, dt: f64) -> Result<[f64; 3], PlanarError> {
        let s = self.layout.readings(self.pose());
        let mut out = [0.0; 3];
        for i in 0..3 {
            out[i] = self.probes[i]
                .sample(dt, s[i] - self.probe_zero[i])
                .map_err(|e| PlanarError::Invalid(e.to_string()))?;
        }
        Ok(out)
    }

    /// Sample every probe as `sample_probes`, but a probe whose displacement is outside its
    /// measuring range reads +∞ (beyond its far end) or −∞ (below its near end), as REP 117
    /// flags a range reading, instead of failing the whole sample [m].
    pub fn sample_probes_flagged(&mut self, dt: f64) -> [f64; 3] {
        let s = self.layout.readings(self.pose());
        let mut out = [0.0; 3];
        for i in 0..3 {
            let d = s[i] - self.probe_zero[i];
            out[i] = self.probes[i].sample_flagged(dt, d);
        }
        out
    }

    /// The probe layout (for fusion).
    pub fn layout(&self) -> &ProbeLayout {
        &self.layout
    }
}
