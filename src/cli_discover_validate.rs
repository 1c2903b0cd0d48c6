//! `flexstage discover … --validate <record>`: replay the nominal and the extended model on a
//! record neither was fitted on (a cross-validation record) and print the residual RMS per
//! sensor before → after, and for a closed-loop axis the position residual and the relative
//! drive-force error.

use std::path::Path;

use flexstage_core::discovery::closed_loop::validation::{replay_score, ReplayScore};
use flexstage_core::discovery::model::ReplayModel;

/// The validation lines, one per figure.
pub fn lines(before: &ReplayScore, after: &ReplayScore) -> Vec<String> {
    let mut out: Vec<String> = before
        .sensors
        .iter()
        .zip(&after.sensors)
        .map(|(b, a)| {
            format!(
                "  {} RMS {:.4e} → {:.4e} {}",
                b.sensor, b.rms, a.rms, b.unit
            )
        })
        .collect();
    if let (Some(b), Some(a)) = (before.position_rms_m, after.position_rms_m) {
        out.push(format!(
            "  position (closed-loop replay) RMS {b:.4e} → {a:.4e} m"
        ));
    }
    if let (Some(b), Some(a)) = (before.relative_force_error, after.relative_force_error) {
        out.push(format!(
            "  relative drive-force error {:.2} % → {:.2} %",
            100.0 * b,
            100.0 * a
        ));
    }
    out
}

/// Replay both models on the record at `path` and print the comparison.
pub fn run(nominal: &ReplayModel, extended: &ReplayModel, path: &Path) -> Result<(), String> {
    let ts = crate::cli_discover::load_data(path, nominal)?;
    let at = |m: &ReplayModel| {
        replay_score(m, &ts).map_err(|e| format!("--validate {}: {e}", path.display()))
    };
    let (before, after) = (at(nominal)?, at(extended)?);
    println!(
        "validation on {} (nominal → extended model):",
        path.display()
    );
    for l in lines(&before, &after) {
        println!("{l}");
    }
    Ok(())
}
