//! The identified EMPS axis as the coarse axis of paper 002's fine-feed case (docs/emps.md):
//! what its Coulomb friction does on the fine-feed circle, and the roundness the hexapod fine
//! feed then reaches.
//!
//! 1. `discover` identifies the EMPS axis from data/emps/emps_nominal.yaml and the estimation
//!    record; two such axes follow the circle of params/hexapod_6dof.yaml's `fine_feed` (R = 25 mm,
//!    10 mm/s) in the closed-loop replay, with and without the identified Coulomb term: the
//!    difference is the friction's following error at the quadrant crossings.
//! 2. Under a loop without integral action (the EMPS controller is P position + P velocity),
//!    Coulomb friction holds the table after a reversal until the loop force K·e reaches F_c:
//!    a lost motion of 2F_c/K, K = g_τ·k_v·k_p — the law of the CNC model's backlash (a play of
//!    half-width F_c/K). The replayed error is compared with the quasi-static law
//!    −F_c·tanh(q̇_ref/v_s)/K.
//! 3. The fine-feed reproduction (`flexstage reproduce hexapod_6dof`'s milling runs) with the
//!    CNC model's assumed friction glitch replaced by that lost motion on X and Y; and with a
//!    friction feedforward of the identified F_c, which leaves 2·|F_c − F̂_c|/K, taken at the
//!    95 % interval's half-width.
//!
//! `cargo run --release -p flexstage-core --example emps_fine_feed` (from the repository root).

use flexstage_core::discovery::closed_loop::axis::replay;
use flexstage_core::discovery::closed_loop::effects::AxisParams;
use flexstage_core::discovery::csv;
use flexstage_core::discovery::model::ReplayModel;
use flexstage_core::discovery::select::{discover, Options};
use flexstage_core::discovery::simulate::Signals;
use flexstage_core::metrics::roundness::roundness;
use flexstage_core::stages::hexapod_6dof::reproduce;
use flexstage_core::stages::hexapod_6dof::setup::HexapodSetup;

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len().max(1) as f64).sqrt()
}

type Res<T> = Result<T, Box<dyn std::error::Error>>;

fn main() -> Res<()> {
    let (model, fc_ci) = identify()?;
    let urdf = std::fs::read_to_string("urdf/hexapod_6dof.urdf")?;
    let params = std::fs::read_to_string("params/hexapod_6dof.yaml")?;
    let setup = HexapodSetup::load(
        &urdf,
        "urdf/hexapod_6dof.urdf",
        &params,
        "params/hexapod_6dof.yaml",
    )?;
    let (lost, stiffness) = circle(&model, &setup)?;
    milling(&setup, lost, 2.0 * fc_ci / stiffness, fc_ci)
}

/// `discover` on the estimation record: the extended model and the half-width of F_c's 95 %
/// interval [N].
fn identify() -> Res<(ReplayModel, f64)> {
    let nominal = ReplayModel::from_yaml(
        &std::fs::read_to_string("data/emps/emps_nominal.yaml")?,
        "data/emps/emps_nominal.yaml",
    )?;
    let est = csv::parse(
        &std::fs::read_to_string("data/emps/emps_estimation.csv")?,
        "data/emps/emps_estimation.csv",
    )?;
    let out = discover(&nominal, &est, &Options::default(), &mut |_, _| {})?;
    let model = out.extended;
    let fc_ci = out
        .report
        .causes
        .iter()
        .find(|c| c.id == "coulomb_friction")
        .and_then(|c| c.parameters.get("fc_n"))
        .map(|e| 0.5 * (e.ci95[1] - e.ci95[0]))
        .ok_or("Coulomb friction not identified")?;
    Ok((model, fc_ci))
}

/// The identified axes on the fine-feed circle: prints the Coulomb following error; returns
/// the lost motion 2F_c/K [m] and the loop stiffness K [N/m].
fn circle(model: &ReplayModel, setup: &HexapodSetup) -> Res<(f64, f64)> {
    let spec = model.closed_loop.clone().ok_or("not a closed-loop model")?;
    let ax = AxisParams::new(&spec, &model.effects).ok_or("bad axis parameters")?;
    let c = &spec.controller;
    let stiffness = spec.drive_gain_n_per_cmd * c.kv_per_m_per_s * c.kp_per_s;
    let lost = 2.0 * ax.fc_n / stiffness;
    println!(
        "identified axis: M = {:.2} kg, F_v = {:.1} N·s/m, F_c = {:.2} N, offset = {:.3} N; loop stiffness K = {:.4e} N/m",
        ax.mass_kg, ax.fv_n_s_per_m, ax.fc_n, ax.offset_n, stiffness
    );
    println!(
        "Coulomb lost motion per reversal 2F_c/K = {:.2} µm",
        lost * 1e6
    );

    let f = &setup.params.fine_feed;
    let (r, v) = (f.radius_m, f.feed_m_per_s);
    let dt = 1e-3;
    let n = (2.0 * std::f64::consts::PI * r / v / dt).ceil() as usize + 1;
    let time: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
    let theta: Vec<f64> = time.iter().map(|t| f.start_angle_rad + v * t / r).collect();
    let refs = [
        theta.iter().map(|t| r * t.cos()).collect::<Vec<f64>>(),
        theta.iter().map(|t| r * t.sin()).collect::<Vec<f64>>(),
    ];
    let no_coulomb: Vec<_> = model
        .effects
        .iter()
        .filter(|e| e.id != "coulomb_friction")
        .cloned()
        .collect();
    let mut actual = [Vec::new(), Vec::new()];
    let mut friction_err = [Vec::new(), Vec::new()];
    for a in 0..2 {
        let q = &refs[a];
        let sig = Signals {
            time: time.clone(),
            dt_s: dt,
            cmd: vec![
                vec![0.0; n],
                q.clone(),
                vec![0.0; n],
                vec![0.0; n],
                q.clone(),
            ],
        };
        let with = replay(model, &spec, &model.effects, &sig).ok_or("replay failed")?;
        let without = replay(model, &spec, &no_coulomb, &sig).ok_or("replay failed")?;
        friction_err[a] = with.actuator[0]
            .iter()
            .zip(&without.actuator[0])
            .map(|(x, y)| x - y)
            .collect();
        actual[a] = with.actuator[0].clone();
        // The quasi-static law −F_c·tanh(q̇_ref/v_s)/K; the first 1/8 of the circle is
        // skipped (the start-up transient of the underdamped loop, ζ ≈ 0.38).
        let law: Vec<f64> = (0..n)
            .map(|k| {
                let vr = (q[(k + 1).min(n - 1)] - q[k.saturating_sub(1)]) / (2.0 * dt);
                -ax.fc_n * (vr / ax.v_s_m_per_s).tanh() / stiffness
            })
            .collect();
        let diff: Vec<f64> = friction_err[a]
            .iter()
            .zip(&law)
            .skip(n / 8)
            .map(|(x, y)| x - y)
            .collect();
        let peak = friction_err[a][n / 8..]
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()));
        println!(
            "axis {}: Coulomb following error peak {:.2} µm (F_c/K = {:.2} µm); replay − quasi-static law RMS {:.3} µm",
            ["X", "Y"][a],
            peak * 1e6,
            0.5 * lost * 1e6,
            rms(&diff) * 1e6
        );
    }
    let pts: Vec<[f64; 2]> = (0..n).map(|k| [actual[0][k], actual[1][k]]).collect();
    let ron = roundness(&pts, f.roundness_bins, Some(f.roundness_cutoff_upr))?;
    println!(
        "EMPS-driven circle alone (no fine feed, no other CNC error): RONt {:.2} µm (1–50 UPR)",
        ron.peak_to_valley_m * 1e6
    );

    Ok((lost, stiffness))
}

/// The milling runs with the paper-002 CNC model, with the EMPS friction's lost motion `lost`
/// [m] instead of its glitch, and with the `residual` [m] an F_c feedforward leaves.
fn milling(setup: &HexapodSetup, lost: f64, residual: f64, fc_ci: f64) -> Res<()> {
    let base = reproduce::run(setup)?;
    let with_lost_motion = |extra: f64| -> Res<_> {
        let mut p = setup.params.clone();
        for a in 0..2 {
            p.cnc.glitch_amplitude_m[a] = 0.0;
            p.cnc.backlash_m[a] += extra;
        }
        Ok(reproduce::run(&HexapodSetup::from_parts(
            setup.model.clone(),
            p,
        )?)?)
    };
    println!(
        "friction feedforward of the identified F_c: residual lost motion 2·{:.2} N/K = {:.2} µm",
        fc_ci,
        residual * 1e6
    );
    let (emps, ff) = (with_lost_motion(lost)?, with_lost_motion(residual)?);
    println!(
        "| milling run | paper-002 CNC model | EMPS friction | EMPS friction + F_c feedforward |"
    );
    println!("|---|---|---|---|");
    for ((b, e), g) in base.milling.iter().zip(&emps.milling).zip(&ff.milling) {
        let cell = |m: &reproduce::MillingRun| {
            format!(
                "{:.2} µm ({} travel events)",
                m.roundness.peak_to_valley_m * 1e6,
                m.travel_events
            )
        };
        println!("| {} | {} | {} | {} |", b.name, cell(b), cell(e), cell(g));
    }
    Ok(())
}
