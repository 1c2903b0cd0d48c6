//! Nominal replay models built from the stages' own core blocks. Every model is a reduced
//! replay (see [`super::model`]): the kinematics are linearised at rest, each actuator line has
//! at most one mode, and the closed loops are not re-run (the commands are taken as what drove
//! the actuators — a lab records the actuator commands).
//!
//! | id | actuators (cmd unit) | sensors | from |
//! |---|---|---|---|
//! | planar_3dof | ppca_1..3 (m, SGS servo) | probe_1..3 | planar Kinematics::inverse + ProbeLayout::readings |
//! | tripod_3axis | apa_a..c (V) | platform_z, platform_theta_x/y (fused) | TripodGeometry attachments, ApaParams |
//! | hexapod_6dof | leg1..6_actuator (Pa) | probe1..6 | plucker::jacobian_rd, probes::probe_matrix_rm, HydraulicLegParams |
//! | dfm_1dof | vcm (V, GUI volts) | encoder | DfmModel K, M, VcmChain, params damping |
//! | ppca / apa / hydraulic_leg / vcm | one actuator | probe / probe / lvdt / encoder | the actuator params |

use nalgebra::{DMatrix, Vector3};

use super::model::{ActuatorSpec, AltCommand, CurrentDrive, ReplayModel, SensorSpec};
use super::DiscoveryError;
use crate::actuator::apa::ApaParams;
use crate::actuator::hydraulic_leg::HydraulicLegParams;
use crate::actuator::ppca::PpcaParams;
use crate::stages::dfm_1dof::{DfmModel, DfmParams};
use crate::stages::hexapod_6dof::geometry::HexapodGeometry;
use crate::stages::hexapod_6dof::plucker::jacobian_rd;
use crate::stages::hexapod_6dof::probes::probe_matrix_rm;
use crate::stages::planar_3dof::fusion::ProbeLayout;
use crate::stages::planar_3dof::kinematics::Kinematics;
use crate::stages::planar_3dof::setup::{PlanarSetup, CALIBRATION_SEED};
use crate::stages::tripod_3axis::TripodGeometry;
use crate::urdf::StageUrdf;

/// The ids `--stage` accepts besides a params file.
pub const MODEL_IDS: [&str; 8] = [
    "planar_3dof",
    "dfm_1dof",
    "tripod_3axis",
    "hexapod_6dof",
    "ppca",
    "apa",
    "hydraulic_leg",
    "vcm",
];

/// Text inputs of the stage builders (URDF and params files, read by the caller).
#[derive(Debug, Clone, Copy, Default)]
pub struct StageFiles<'a> {
    /// urdf/planar_3dof.urdf.
    pub planar_urdf: &'a str,
    /// params/planar_3dof.yaml (PPCA, preload and probe parameters the node suite runs).
    pub planar_params: &'a str,
    /// urdf/tripod_3axis.urdf.
    pub tripod_urdf: &'a str,
    /// urdf/dfm_1dof.urdf.
    pub dfm_urdf: &'a str,
    /// params/dfm_1dof.yaml.
    pub dfm_params: &'a str,
}

impl StageFiles<'static> {
    /// The files embedded in the binary (each stage's `URDF` and `PARAMS`).
    pub fn embedded() -> Self {
        use crate::stages::{dfm_1dof, planar_3dof, tripod_3axis};
        StageFiles {
            planar_urdf: planar_3dof::stage::URDF.text,
            planar_params: planar_3dof::stage::PARAMS.text,
            tripod_urdf: tripod_3axis::stage::URDF.text,
            dfm_urdf: dfm_1dof::stage::URDF.text,
            dfm_params: dfm_1dof::stage::PARAMS.text,
        }
    }
}

fn err(model: &str, what: impl std::fmt::Display) -> DiscoveryError {
    DiscoveryError::Model {
        model: model.into(),
        what: what.to_string(),
    }
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|r| (0..m.ncols()).map(|c| m[(r, c)]).collect())
        .collect()
}

fn act(name: &str, unit: &str, gain: f64, mode_hz: f64, zeta: f64) -> ActuatorSpec {
    ActuatorSpec {
        name: name.into(),
        cmd_unit: unit.into(),
        gain,
        mode_hz,
        mode_zeta: zeta,
        alt_cmd: vec![],
        limits: None,
        quantum: 0.0,
        drive: None,
    }
}

fn sensor(name: &str, unit: &str, noise_rms: f64) -> SensorSpec {
    SensorSpec {
        name: name.into(),
        unit: unit.into(),
        noise_rms,
    }
}

/// The nominal model `id` (one of [`MODEL_IDS`]).
pub fn build(id: &str, files: &StageFiles) -> Result<ReplayModel, DiscoveryError> {
    let m = match id {
        "planar_3dof" => planar(files.planar_urdf, files.planar_params)?,
        "tripod_3axis" => tripod(files.tripod_urdf)?,
        "hexapod_6dof" => hexapod(),
        "dfm_1dof" | "vcm" => dfm(files, id)?,
        "ppca" | "apa" | "hydraulic_leg" => single(id),
        _ => {
            return Err(err(
                id,
                format!("unknown model id; expected one of {}", MODEL_IDS.join(", ")),
            ))
        }
    };
    m.validate()?;
    Ok(m)
}

/// Numeric Jacobian of `f` at 0 with step `h` (central differences).
fn numeric(f: &dyn Fn(&[f64]) -> Vec<f64>, n: usize, h: f64) -> DMatrix<f64> {
    let rows_n = f(&vec![0.0; n]).len();
    let mut j = DMatrix::zeros(rows_n, n);
    for c in 0..n {
        let mut p = vec![0.0; n];
        p[c] = h;
        let a = f(&p);
        p[c] = -h;
        let b = f(&p);
        for r in 0..rows_n {
            j[(r, c)] = (a[r] - b[r]) / (2.0 * h);
        }
    }
    j
}

fn rot2(v: [f64; 2], a: f64) -> [f64; 2] {
    let (s, c) = a.sin_cos();
    [c * v[0] - s * v[1], s * v[0] + c * v[1]]
}

fn planar(urdf: &str, params: &str) -> Result<ReplayModel, DiscoveryError> {
    let id = "planar_3dof";
    // The stage as the simulator (stage_sim) runs it, not the ideal lever kinematics.
    let setup = PlanarSetup::load(urdf, "planar_3dof.urdf", params, "planar_3dof.yaml")
        .map_err(|e| err(id, e))?;
    let model = &setup.model;
    let kin = setup.kin.clone();
    let probes = ProbeLayout::from_model(model).map_err(|e| err(id, e))?;
    let h = 1e-8;
    let jac_of = |k: &Kinematics| -> Result<DMatrix<f64>, DiscoveryError> {
        let bad = std::cell::Cell::new(false);
        let f = |p: &[f64]| {
            k.inverse([p[0], p[1], p[2]])
                .map(|q| q.to_vec())
                .unwrap_or_else(|_| {
                    bad.set(true);
                    vec![0.0; 3]
                })
        };
        let j = numeric(&f, 3, h);
        if bad.get() {
            return Err(err(id, "inverse kinematics failed at rest"));
        }
        Ok(j)
    };
    let j_kin = jac_of(&kin)?;
    // The static map the simulator has: the workspace-test calibration (G = pose per PPCA
    // displacement about half stroke, measured on the FE plant: it carries the chains'
    // cross-coupling a per-chain loss model cannot) gives J = G⁻¹ and the affine part.
    // Noise-free probes and no drift: the replay wants the plant's map, not one noisy
    // estimate of it (40 nm on 2 µm steps is a 0.1 % gain error: 50 nm over a 50 µm circle).
    let mut quiet = setup.clone();
    quiet.sim.probe.noise_rms_m = 0.0;
    quiet.sim.thermal_drift_m_per_sqrt_s = 0.0;
    let cal = quiet.calibrate(CALIBRATION_SEED).map_err(|e| err(id, e))?;
    let g_cal = DMatrix::from_fn(3, 3, |r, c| cal.g[(r, c)]);
    let j = g_cal
        .clone()
        .try_inverse()
        .ok_or_else(|| err(id, "the calibrated static gain G is singular"))?;
    let s_of =
        |pl: &ProbeLayout| numeric(&|p: &[f64]| pl.readings([p[0], p[1], p[2]]).to_vec(), 3, h);
    let s = s_of(&probes);
    // Geometry handle: the radial position of the chain's plate hinge C (the linearised
    // kinematics do not depend on the PPCA push direction: that derivative vanishes).
    let eps_m = 1e-7;
    let mut g = DMatrix::zeros(3, 3);
    for i in 0..3 {
        let mut k2 = kin.clone();
        let c = k2.chains[i].big_c;
        let r = (c[0] * c[0] + c[1] * c[1]).sqrt().max(1e-12);
        k2.chains[i].big_c = [c[0] + eps_m * c[0] / r, c[1] + eps_m * c[1] / r];
        let j2 = jac_of(&k2)?;
        // Scaled from the lever kinematics to the calibrated row (same relative change).
        let scale = j.row(i).norm() / j_kin.row(i).norm().max(1e-300);
        g.set_row(i, &((j2.row(i) - j_kin.row(i)) * (scale / eps_m)));
    }
    let eps = 1e-4;
    let mut p = DMatrix::zeros(3, 3);
    for i in 0..3 {
        let mut pl = probes;
        pl.probes[i].axis = rot2(pl.probes[i].axis, eps);
        let s2 = s_of(&pl);
        p.set_row(i, &((s2.row(i) - s.row(i)) / eps));
    }
    let ppca = &setup.sim.ppca;
    let noise = setup.sim.probe.noise_rms_m;
    let base = nalgebra::DVector::from_column_slice(&cal.base);
    let pose_at_zero = nalgebra::DVector::from_column_slice(&cal.p0) - &g_cal * base;
    let y0 = &s * pose_at_zero;
    Ok(ReplayModel {
        id: id.into(),
        description: "planar 3-DOF: PPCA SGS servo lines (one second-order line at the servo bandwidth, ζ 0.7), static map of the FE plant from the workspace-test calibration (G about half stroke, J = G⁻¹, affine part as sensor_zero), probes from ProbeLayout::readings".into(),
        actuators: (1..=3)
            .map(|i| act(&format!("ppca_{i}"), "m", 1.0, ppca.servo_bandwidth_hz, 0.7))
            .collect(),
        sensors: (1..=3).map(|i| sensor(&format!("probe_{i}"), "m", noise)).collect(),
        pose: vec!["x".into(), "y".into(), "theta".into()],
        jacobian: rows(&j),
        sensor_matrix: rows(&s),
        geometry_directions: rows(&g),
        geometry_parameter: "radial position of the chain's plate hinge C [m]".into(),
        misalignment_rows: rows(&p),
        sensor_zero: y0.iter().copied().collect(),
        effects: vec![],
        closed_loop: None,
    })
}

fn tripod(urdf: &str) -> Result<ReplayModel, DiscoveryError> {
    let id = "tripod_3axis";
    let g = TripodGeometry::from_urdf(urdf, "tripod_3axis.urdf").map_err(|e| err(id, e))?;
    let mut j = DMatrix::zeros(3, 3);
    let mut gd = DMatrix::zeros(3, 3);
    for (i, l) in g.lines.iter().enumerate() {
        let p: Vector3<f64> = l.attachment;
        let r = l.radius();
        j.set_row(i, &nalgebra::RowDVector::from_vec(vec![1.0, p.y, -p.x]));
        gd.set_row(
            i,
            &nalgebra::RowDVector::from_vec(vec![0.0, p.y / r, -p.x / r]),
        );
    }
    let apa = ApaParams::default();
    let gain = apa.free_stroke_m() / (apa.voltage_max_v - apa.voltage_min_v);
    let modes = [183.9, 200.8, 207.5]; // docs/tripod_3axis.md: the 3-D network's modes [Hz]
    Ok(ReplayModel {
        id: id.into(),
        description: "tripod: APA lines (free stroke per volt of ApaParams, one mode per line at the predicted 183.9/200.8/207.5 Hz, ζ 0.02), T_f from the URDF attachments, fused platform coordinates".into(),
        actuators: ["a", "b", "c"]
            .iter()
            .zip(modes)
            .map(|(n, f)| act(&format!("apa_{n}"), "V", gain, f, 0.02))
            .collect(),
        sensors: vec![
            sensor("platform_z", "m", 2e-9),
            sensor("platform_theta_x", "rad", 2e-8),
            sensor("platform_theta_y", "rad", 2e-8),
        ],
        pose: vec!["z".into(), "theta_x".into(), "theta_y".into()],
        jacobian: rows(&j),
        sensor_matrix: rows(&DMatrix::identity(3, 3)),
        geometry_directions: rows(&gd),
        geometry_parameter: "attachment radius of the APA line [m]".into(),
        misalignment_rows: vec![],
        sensor_zero: vec![],
        effects: vec![],
        closed_loop: None,
    })
}

fn hexapod() -> ReplayModel {
    let g = HexapodGeometry::paper_nominal();
    let to_d = |m: nalgebra::Matrix6<f64>| DMatrix::from_fn(6, 6, |r, c| m[(r, c)]);
    let j = to_d(jacobian_rd(&g));
    let s = to_d(probe_matrix_rm(&g));
    let eps = 1e-6;
    let mut gd = DMatrix::zeros(6, 6);
    for i in 0..6 {
        let mut g2 = g.clone();
        let t = g2.leg_top[i];
        let radial = Vector3::new(t.x, t.y, 0.0).normalize();
        g2.leg_top[i] += radial * eps;
        let j2 = to_d(jacobian_rd(&g2));
        gd.set_row(i, &((j2.row(i) - j.row(i)) / eps));
    }
    let mut p = DMatrix::zeros(6, 6);
    for i in 0..6 {
        let mut g2 = g.clone();
        let d = g2.probes[i].direction;
        // Turn the measuring axis about the vertical (horizontal probes) or about x.
        let axis = if d.z.abs() < 0.5 {
            Vector3::z()
        } else {
            Vector3::x()
        };
        g2.probes[i].direction = nalgebra::Rotation3::new(axis * eps) * d;
        let s2 = to_d(probe_matrix_rm(&g2));
        p.set_row(i, &((s2.row(i) - s.row(i)) / eps));
    }
    let kp = HydraulicLegParams::default().kp_m_per_pa;
    ReplayModel {
        id: "hexapod_6dof".into(),
        description: "hexapod: hydraulic legs quasi-static at k_p (HydraulicLegParams, Eq. 1), R_d and R_m of the paper's nominal geometry (Tables 1-2), probes 1-6".into(),
        actuators: (1..=6).map(|i| act(&format!("leg{i}_actuator"), "Pa", kp, 0.0, 0.0)).collect(),
        sensors: (1..=6).map(|i| sensor(&format!("probe{i}"), "m", 15e-9)).collect(),
        pose: ["x", "y", "z", "rx", "ry", "rz"].iter().map(|s| s.to_string()).collect(),
        jacobian: rows(&j),
        sensor_matrix: rows(&s),
        geometry_directions: rows(&gd),
        geometry_parameter: "radial position of the leg's platform joint [m]".into(),
        misalignment_rows: rows(&p),
        sensor_zero: vec![],
        effects: vec![],
        closed_loop: None,
    }
}

fn dfm(files: &StageFiles, id: &str) -> Result<ReplayModel, DiscoveryError> {
    let urdf = StageUrdf::parse(files.dfm_urdf, "dfm_1dof.urdf").map_err(|e| err(id, e))?;
    let model = DfmModel::from_urdf(&urdf, files.dfm_urdf).map_err(|e| err(id, e))?;
    let params = DfmParams::load(files.dfm_params, "dfm_1dof.yaml").map_err(|e| err(id, e))?;
    let chain = params.vcm_driver.chain();
    let k = model.static_stiffness();
    // Primary mode of the 2-DOF chain: lowest generalised eigenvalue of (K, M).
    let (mm, kk) = (model.mass_matrix(), model.stiffness_matrix());
    let minv_sqrt = DMatrix::from_diagonal(&mm.diagonal().map(|m| 1.0 / m.sqrt()));
    let a = &minv_sqrt * kk * &minv_sqrt;
    let w2 = a.symmetric_eigen().eigenvalues.min();
    let w = w2.sqrt();
    let m_eff = k / w2;
    let back_emf_zeta = chain.electrical_damping() / (2.0 * (k * m_eff).sqrt());
    let zeta = params.stage_sim.mechanical_damping_ratio + back_emf_zeta;
    let f = w / (2.0 * std::f64::consts::PI);
    let secondary = secondary_mode(&model, &params, w)?;
    let dac_limit = chain.dac_range / chain.dac_gain;
    let current_limit = chain.current_limit / (chain.amplifier_gain * chain.dac_gain);
    Ok(ReplayModel {
        id: id.into(),
        description: "DFM: VCM force per GUI volt (VcmChain) over the head's static stiffness k1k2/(k1+k2), the primary mode of (K, M) with the params' mechanical + back-EMF damping, the secondary stage's mode as a fixed resonance; the DAC's code step and range on the command, the amplifier's current limit after its back-EMF term; encoder quantisation as noise".into(),
        actuators: vec![ActuatorSpec {
            // The node suite's actuator_command is the coil current: force_constant per A.
            alt_cmd: vec![AltCommand {
                unit: "A".into(),
                gain: chain.force_constant / k,
            }],
            // The DAC's code step and range, and the amplifier's current limit after its
            // back-EMF term, in GUI volts: known parts of the drive, not discoveries.
            limits: Some([-dac_limit, dac_limit]),
            quantum: chain.dac_lsb() / chain.dac_gain,
            drive: Some(CurrentDrive {
                limit: current_limit,
                back_emf_zeta,
            }),
            ..act("vcm", "V", chain.force_per_gui_volt() / k, f, zeta)
        }],
        sensors: vec![sensor("encoder", "m", 0.5e-6 / 12f64.sqrt())],
        pose: vec!["x".into()],
        jacobian: vec![vec![1.0]],
        sensor_matrix: vec![vec![1.0]],
        geometry_directions: vec![],
        geometry_parameter: String::new(),
        misalignment_rows: vec![],
        sensor_zero: vec![],
        effects: vec![secondary],
        closed_loop: None,
    })
}

/// The two-mass chain's secondary mode at the motion head, as the replay's added mode on the
/// primary line mode (ω₁ [rad/s]): frequency ω₂/2π [Hz] of (K, M), damping ratio of its pole
/// with the params' mechanical damping and the amplifier's back-EMF damping on the head [-],
/// and the weight w = r₂·(1 − ω₂²/ω₁²) that gives the added mode in series the modal sum's
/// static gain and its high-frequency asymptote, r₂ = k·φ_p,₂²/ω₂² being the mode's share of
/// the head's static compliance (≈ 0.1 % on the paper's geometry).
fn secondary_mode(
    model: &DfmModel,
    params: &DfmParams,
    w1: f64,
) -> Result<super::effect::Effect, DiscoveryError> {
    let bad = |what: &str| DiscoveryError::Model {
        model: "dfm_1dof".into(),
        what: format!("the URDF's two-mass chain {what}"),
    };
    let modes = model.modes().map_err(|e| bad(&e.to_string()))?;
    let w2 = modes.omega[1];
    let phi_p = modes.shapes[(1, 1)];
    let r2 = model.static_stiffness() * phi_p * phi_p / (w2 * w2);
    let c_e = params.vcm_driver.chain().electrical_damping();
    let c = model
        .total_damping(params.stage_sim.mechanical_damping_ratio, c_e)
        .map_err(|e| bad(&e.to_string()))?;
    let pole = *model
        .poles(&c)
        .get(1)
        .ok_or_else(|| bad("has no secondary mode"))?;
    let zeta2 = -pole.re / pole.norm();
    let weight = r2 * (1.0 - (w2 / w1).powi(2));
    if !(w2 > w1 && zeta2 > 0.0 && weight.is_finite()) {
        return Err(bad("gives no damped secondary mode above the primary"));
    }
    Ok(super::effect::Effect::new(
        "resonance",
        "vcm",
        super::effect::Form::Resonance,
        vec![w2 / (2.0 * std::f64::consts::PI), zeta2, weight],
    ))
}

fn single(id: &str) -> ReplayModel {
    let (a, s, desc) = match id {
        "ppca" => (
            act("ppca", "m", 1.0, PpcaParams::default().servo_bandwidth_hz, 0.7),
            sensor("probe", "m", 40e-9),
            "one PPCA in its SGS servo (second-order line at the servo bandwidth), a capacitive probe",
        ),
        "apa" => {
            let p = ApaParams::default();
            (
                ActuatorSpec {
                    // The amplifier's output range: a known part of the drive.
                    limits: Some([p.voltage_min_v, p.voltage_max_v]),
                    ..act(
                        "apa",
                        "V",
                        p.free_stroke_m() / (p.voltage_max_v - p.voltage_min_v),
                        0.0,
                        0.0,
                    )
                },
                sensor("probe", "m", 1.5e-9),
                "one APA unloaded, quasi-static at its free stroke per volt",
            )
        }
        _ => (
            act("leg", "Pa", HydraulicLegParams::default().kp_m_per_pa, 0.0, 0.0),
            sensor("lvdt", "m", 10e-9),
            "one hydraulic leg, quasi-static at the nominal k_p (Eq. 1), an LVDT",
        ),
    };
    ReplayModel {
        id: id.into(),
        description: desc.into(),
        actuators: vec![a],
        sensors: vec![s],
        pose: vec!["x".into()],
        jacobian: vec![vec![1.0]],
        sensor_matrix: vec![vec![1.0]],
        geometry_directions: vec![],
        geometry_parameter: String::new(),
        misalignment_rows: vec![],
        sensor_zero: vec![],
        effects: vec![],
        closed_loop: None,
    }
}
