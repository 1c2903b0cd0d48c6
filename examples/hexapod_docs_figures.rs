//! Writes docs/hexapod_6dof_roundness.svg and prints the polar table and the reproduction
//! rows for docs/hexapod_6dof.md: `cargo run --release --example hexapod_docs_figures`.

use flexstage_core::stages::hexapod_6dof::reproduce as repro;
use flexstage_core::stages::hexapod_6dof::HexapodSetup;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = env!("CARGO_MANIFEST_DIR");
    let setup = HexapodSetup::load(
        include_str!("../urdf/hexapod_6dof.urdf"),
        "urdf/hexapod_6dof.urdf",
        include_str!("../params/hexapod_6dof.yaml"),
        "params/hexapod_6dof.yaml",
    )?;
    let r = repro::run(&setup)?;
    std::fs::write(
        format!("{root}/docs/hexapod_6dof_roundness.svg"),
        flexstage_analyse::roundness::polar_chart(&r).ok_or("no roundness profile to draw")?,
    )?;
    println!("{}", flexstage_analyse::roundness::polar_table(&r, 15));
    print!(
        "{}",
        flexstage_analyse::tables::to_markdown(&flexstage_core::stages::hexapod_6dof::rows::rows(
            &setup, &r
        ))
    );
    Ok(())
}
