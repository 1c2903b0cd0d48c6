//! The simulated tripod: the electromechanical model (27) integrated exactly, with each APA's
//! hysteretic capacitor voltage, the amplifier clamp, the strain gauges and the accelerometers.
//!
//! State x_ss = (x, ẋ, q). Over a physics substep h the linear part is integrated exactly
//! (matrix exponential, Van Loan), with the input V − V_h, V_h = q/C′ − q/C̄ the hysteretic
//! voltage of each APA ([`crate::actuator::apa::Apa::hysteresis_voltage`]) frozen at the
//! start of the substep (rate-independent, so it changes only as fast as the charge does).
//!
//! - Zero-order hold (the DAC): V constant over the control step — the normal mode.
//! - First-order hold: V linear between two samples — used to check that the flat
//!   feedforward inverts the model exactly (with a held voltage the test would measure the
//!   half-sample delay of the hold, not the inversion).
//!
//! The amplifier clamps every demand to the APA's range before it reaches the model.

use nalgebra::{DMatrix, SMatrix, SVector, Vector3};

use super::accelerometer::{Accelerometer, AccelerometerParams};
use super::electromech::ElectromechModel;
use super::TripodError;
use crate::actuator::apa::{Apa, ApaParams};

/// One sample of the sensors.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Measurements {
    /// Strain-gauge readings of the APA elongations (a, b, c) [m].
    pub sg: Vector3<f64>,
    /// Accelerometer readings at a, b, c [m/s²].
    pub accel: Vector3<f64>,
}

/// The simulator's true state, for metrics (never given to a controller).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Truth {
    /// Position (z, θx, θy) [m, rad, rad].
    pub x: Vector3<f64>,
    /// Velocity [m/s, rad/s].
    pub xd: Vector3<f64>,
    /// Acceleration [m/s², rad/s²].
    pub xdd: Vector3<f64>,
    /// Charges [C].
    pub q: Vector3<f64>,
    /// Beam forces F1 [N].
    pub f1: Vector3<f64>,
    /// Applied voltages [V].
    pub v: Vector3<f64>,
    /// Hysteretic capacitor voltages V_h [V].
    pub vh: Vector3<f64>,
}

/// What a step reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// Voltages applied (after the clamp) [V].
    pub v_applied: Vector3<f64>,
    /// True if any demand was clamped or not finite.
    pub saturated: bool,
}

/// How the simulator is run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantConfig {
    /// Control (sample) period [s].
    pub dt_s: f64,
    /// Physics substeps per control period [-].
    pub substeps: usize,
    /// Simulate the APA hysteresis (false: the linear model (27) exactly).
    pub hysteresis: bool,
    /// Seed of the sensor noise.
    pub seed: u64,
}

/// Discrete matrices for one substep.
#[derive(Debug, Clone)]
struct Discrete {
    phi: SMatrix<f64, 9, 9>,
    /// ∫e^{A(h−s)}B_v ds.
    g0: SMatrix<f64, 9, 3>,
    /// ∫e^{A(h−s)}B_v·(s/h) ds (first-order hold).
    g1: SMatrix<f64, 9, 3>,
    /// ∫e^{A(h−s)}B_f ds.
    gf: SMatrix<f64, 9, 3>,
}

fn discretise(model: &ElectromechModel, h: f64) -> Discrete {
    // Van Loan: exp([[A, B_v, 0, B_f], [0, 0, I/h, 0], [0, 0, 0, 0], [0, 0, 0, 0]]·h).
    let mut aug = DMatrix::zeros(18, 18);
    for i in 0..9 {
        for j in 0..9 {
            aug[(i, j)] = model.a_ss[(i, j)] * h;
        }
        for j in 0..3 {
            aug[(i, 9 + j)] = model.b_v[(i, j)] * h;
            aug[(i, 15 + j)] = model.b_f[(i, j)] * h;
        }
    }
    for j in 0..3 {
        aug[(9 + j, 12 + j)] = 1.0;
    }
    let e = aug.exp();
    Discrete {
        phi: SMatrix::from_fn(|i, j| e[(i, j)]),
        g0: SMatrix::from_fn(|i, j| e[(i, 9 + j)]),
        g1: SMatrix::from_fn(|i, j| e[(i, 12 + j)]),
        gf: SMatrix::from_fn(|i, j| e[(i, 15 + j)]),
    }
}

/// The simulated stage.
#[derive(Debug, Clone)]
pub struct TripodPlant {
    model: ElectromechModel,
    cfg: PlantConfig,
    disc: Discrete,
    state: SVector<f64, 9>,
    apas: Vec<Apa>,
    accels: Vec<Accelerometer>,
    v_applied: Vector3<f64>,
    vh: Vector3<f64>,
    f_ext: Vector3<f64>,
    time_s: f64,
}

impl TripodPlant {
    /// A plant at rest. `model` is the truth the simulator integrates, `apa` the actuators'
    /// limits, hysteresis and gauge noise, `acc` the accelerometers.
    pub fn new(
        model: ElectromechModel,
        apa: &ApaParams,
        acc: &AccelerometerParams,
        cfg: PlantConfig,
    ) -> Result<Self, TripodError> {
        if !(cfg.dt_s.is_finite() && cfg.dt_s > 0.0 && cfg.substeps >= 1) {
            return Err(TripodError::Model {
                source_name: "stage_sim".into(),
                element: "plant".into(),
                message: format!(
                    "sample time {} s must be > 0 and substeps {} ≥ 1",
                    cfg.dt_s, cfg.substeps
                ),
            });
        }
        let disc = discretise(&model, cfg.dt_s / cfg.substeps as f64);
        let mut apas = Vec::new();
        let mut accels = Vec::new();
        for (i, name) in super::LINES.iter().enumerate() {
            let s = cfg.seed.wrapping_mul(7919).wrapping_add(i as u64);
            apas.push(Apa::new(apa.clone(), s)?);
            accels.push(
                Accelerometer::new(
                    &format!("accelerometer_{name}"),
                    acc.clone(),
                    s.wrapping_add(101),
                )
                .map_err(|e| TripodError::Sensor(e.to_string()))?,
            );
        }
        Ok(TripodPlant {
            model,
            cfg,
            disc,
            state: SVector::zeros(),
            apas,
            accels,
            v_applied: Vector3::zeros(),
            vh: Vector3::zeros(),
            f_ext: Vector3::zeros(),
            time_s: 0.0,
        })
    }

    /// The model integrated.
    pub fn model(&self) -> &ElectromechModel {
        &self.model
    }

    /// The configuration.
    pub fn config(&self) -> &PlantConfig {
        &self.cfg
    }

    /// Simulated time [s].
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Put the state at (x, ẋ, q) [m, m/s, C] (the hysteresis memory is left as it is).
    pub fn set_state(&mut self, x: &Vector3<f64>, xd: &Vector3<f64>, q: &Vector3<f64>) {
        self.state.fixed_rows_mut::<3>(0).copy_from(x);
        self.state.fixed_rows_mut::<3>(3).copy_from(xd);
        self.state.fixed_rows_mut::<3>(6).copy_from(q);
    }

    fn x(&self) -> Vector3<f64> {
        self.state.fixed_rows::<3>(0).into_owned()
    }

    fn xd(&self) -> Vector3<f64> {
        self.state.fixed_rows::<3>(3).into_owned()
    }

    fn q(&self) -> Vector3<f64> {
        self.state.fixed_rows::<3>(6).into_owned()
    }

    /// Clamp each demand to the APA range; a non-finite demand holds the last voltage.
    fn clamp(&self, demand: &Vector3<f64>) -> (Vector3<f64>, bool) {
        let mut out = Vector3::zeros();
        let mut sat = false;
        for i in 0..3 {
            let (v, s) = self.apas[i].clamp_voltage(demand[i], self.v_applied[i]);
            out[i] = v;
            sat |= s;
        }
        (out, sat)
    }

    fn advance(&mut self, v_start: &Vector3<f64>, v_end: &Vector3<f64>, f_ext: &Vector3<f64>) {
        let n = self.cfg.substeps;
        for k in 0..n {
            let q = self.q();
            if self.cfg.hysteresis {
                for i in 0..3 {
                    self.vh[i] = self.apas[i].hysteresis_voltage(q[i]);
                }
            }
            let a = k as f64 / n as f64;
            let b = (k + 1) as f64 / n as f64;
            let u0 = v_start * (1.0 - a) + v_end * a - self.vh;
            let u1 = v_start * (1.0 - b) + v_end * b - self.vh;
            let d = &self.disc;
            self.state = d.phi * self.state + d.g0 * u0 + d.g1 * (u1 - u0) + d.gf * f_ext;
        }
        self.f_ext = *f_ext;
        self.time_s += self.cfg.dt_s;
    }

    /// One control period with the voltage demand held (DAC) and the external load `f_ext`
    /// [N, N·m, N·m] on the platform.
    pub fn step(&mut self, v_demand: &Vector3<f64>, f_ext: &Vector3<f64>) -> StepReport {
        let (v, saturated) = self.clamp(v_demand);
        self.v_applied = v;
        self.advance(&v, &v, f_ext);
        StepReport {
            v_applied: v,
            saturated,
        }
    }

    /// One control period with the voltage ramping linearly from `v_start` to `v_end` [V]
    /// (first-order hold), both clamped.
    pub fn step_ramp(&mut self, v_start: &Vector3<f64>, v_end: &Vector3<f64>) -> StepReport {
        let (a, sa) = self.clamp(v_start);
        let (b, sb) = self.clamp(v_end);
        self.v_applied = b;
        self.advance(&a, &b, &Vector3::zeros());
        StepReport {
            v_applied: b,
            saturated: sa || sb,
        }
    }

    /// The true state now.
    pub fn truth(&self) -> Truth {
        let (x, xd, q) = (self.x(), self.xd(), self.q());
        Truth {
            x,
            xd,
            xdd: self.model.acceleration(&x, &xd, &q, &self.f_ext),
            q,
            f1: self.model.beam_forces(&x, &q),
            v: self.v_applied,
            vh: self.vh,
        }
    }

    /// Sample the sensors now: gauges (noise) and accelerometers (noise, IEPE high-pass; their
    /// filter advances by one control period).
    pub fn measure(&mut self) -> Result<Measurements, TripodError> {
        let t = self.truth();
        let acc_true = self.model.mech.transform.lines_from_platform(&t.xdd);
        let mut m = Measurements::default();
        for i in 0..3 {
            m.sg[i] = self.apas[i].strain_gauge(t.q[i], t.f1[i]);
            // Out of range reads ±∞ (flagged), not an error: the gauges still read.
            m.accel[i] = self.accels[i].sample_flagged(self.cfg.dt_s, acc_true[i]);
        }
        Ok(m)
    }
}

#[cfg(test)]
mod tests {
    use super::super::dynamics::MechanicalModel;
    use super::super::geometry::TripodGeometry;
    use super::*;

    const URDF: &str = include_str!("../../../../urdf/tripod_3axis.urdf");

    fn plant(hysteresis: bool) -> TripodPlant {
        let g = TripodGeometry::from_urdf(URDF, "t.urdf").unwrap();
        let apa = ApaParams::default();
        let mech = MechanicalModel::new(&g, apa.stiffness_n_per_m, 0.0, 0.0).unwrap();
        let e = ElectromechModel::new(mech, &apa).unwrap();
        let cfg = PlantConfig {
            dt_s: 1e-4,
            substeps: 2,
            hysteresis,
            seed: 1,
        };
        TripodPlant::new(e, &apa, &AccelerometerParams::default(), cfg).unwrap()
    }

    #[test]
    fn static_voltage_gives_the_line_model_displacement() {
        // Linear model: equal 50 V on the three APAs settles at z = A1·α·q with the static
        // charge q = C̄(V − αF1) of Eq. 25; compare with the closed form of the short-circuit
        // line A1'·α·C̄·V, A1' with k_p → k_E.
        let mut p = plant(false);
        for _ in 0..20_000 {
            p.step(&Vector3::new(50.0, 50.0, 50.0), &Vector3::zeros());
        }
        let t = p.truth();
        let m = p.model();
        let l = m.mech.lines[0];
        let ke = 1.0 / (1.0 / l.k_p + m.alpha * m.alpha * m.c_bar);
        let z = l.with_apa_stiffness(ke).a1 * m.alpha * m.c_bar * 50.0;
        assert!((t.x[0] / z - 1.0).abs() < 1e-6, "{} vs {z}", t.x[0]);
        assert!(t.x[1].abs() < 1e-12 && t.x[2].abs() < 1e-12);
    }

    #[test]
    fn demands_outside_the_range_are_clamped_and_hysteresis_shows() {
        let mut p = plant(true);
        let r = p.step(&Vector3::new(1e4, -1e4, f64::NAN), &Vector3::zeros());
        assert!(r.saturated);
        assert_eq!(r.v_applied, Vector3::new(150.0, -20.0, 0.0));
        // Up to 100 V and back to 50 V: the hysteretic voltage differs between the branches.
        let mut q = plant(true);
        for _ in 0..5000 {
            q.step(&Vector3::repeat(50.0), &Vector3::zeros());
        }
        let up = q.truth().x[0];
        for _ in 0..5000 {
            q.step(&Vector3::repeat(100.0), &Vector3::zeros());
        }
        for _ in 0..5000 {
            q.step(&Vector3::repeat(50.0), &Vector3::zeros());
        }
        let down = q.truth().x[0];
        assert!(
            down > up * 1.03,
            "descending branch {down:e} should lie above {up:e}"
        );
    }
}
