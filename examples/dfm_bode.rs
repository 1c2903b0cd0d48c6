//! Bode plot of the DFM's identified response (paper 003 §3: the stepped-sine sweep 1–70 Hz of
//! the simulated stage and its fitted G(s) = K/(s² + a1·s + a0)): writes
//! docs/plots/dfm_bode.{svg,png}. `cargo run --release --example dfm_bode`.

use flexstage_analyse::figures::bode_chart;
use flexstage_analyse::plot::save;
use flexstage_core::stages::dfm_1dof::{experiments::swept_sine, DfmSetup};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let setup = DfmSetup::load(
        include_str!("../urdf/dfm_1dof.urdf"),
        "urdf/dfm_1dof.urdf",
        include_str!("../params/dfm_1dof.yaml"),
        "params/dfm_1dof.yaml",
    )?;
    let sweep = swept_sine(&setup, 0)?;
    let chart = bode_chart(
        "DFM 1-DOF: stepped-sine response x/F and fitted G(s)",
        "m/N",
        &sweep.points,
        Some(&sweep.fit),
    );
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/plots");
    std::fs::create_dir_all(&dir)?;
    for p in save(&chart, &dir.join("dfm_bode"), (1000, 760))? {
        println!("{}", p.display());
    }
    println!(
        "fit: omega_n {:.3} rad/s, zeta {:.4}",
        sweep.fit.omega_n(),
        sweep.fit.zeta()
    );
    Ok(())
}
