//! `discover` on real measured data (issue 13, part 5): the EMPS axis (data/emps/README.md),
//! a screw-driven carriage recorded in closed loop. From the nominal model a user writes (a
//! bare 100 kg mass on the drive under the stated controller) the CLI must name viscous
//! friction, Coulomb friction and the force offset (and correct the mass) with parameters
//! within 5 % of the published IDIM-LS identification, intervals that exclude "no effect",
//! and the extended model must replay the pulses record (not used in the fit) better than the
//! nominal one.
//!
//! Release only (`cargo test --release --test discovery_emps`).

use std::path::PathBuf;
use std::process::Command;

use flexstage_core::discovery::closed_loop::validation::replay_score;
use flexstage_core::discovery::csv;
use flexstage_core::discovery::model::ReplayModel;
use flexstage_core::discovery::report::DiscoveryReport;

/// Published IDIM-LS estimates (data/emps/README.md): (cause id, parameter, value).
const PUBLISHED: [(&str, &str, f64); 4] = [
    ("mass_error", "mass_kg", 95.1089),
    ("viscous_friction", "fv_n_s_per_m", 203.5034),
    ("coulomb_friction", "fc_n", 20.3935),
    ("force_offset", "offset_n", -3.1648),
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn emps_causes_parameters_and_cross_validation() {
    let dir = std::env::temp_dir().join(format!("flexstage_emps_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (json, ext) = (dir.join("emps.json"), dir.join("emps_extended.yaml"));
    let data = root().join("data/emps");
    let out = Command::new(env!("CARGO_BIN_EXE_flexstage"))
        .args(["discover", "--stage"])
        .arg(data.join("emps_nominal.yaml"))
        .arg("--data")
        .arg(data.join("emps_estimation.csv"))
        .arg("--json")
        .arg(&json)
        .arg("--write-params")
        .arg(&ext)
        .arg("--validate")
        .arg(data.join("emps_validation_pulses.csv"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("relative drive-force error"), "{stdout}");
    let report: DiscoveryReport =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert!(report.discrepancy_detected);
    let mut ids: Vec<&str> = report.causes.iter().map(|c| c.id.as_str()).collect();
    ids.sort();
    assert_eq!(
        ids,
        [
            "coulomb_friction",
            "force_offset",
            "mass_error",
            "viscous_friction"
        ],
        "{stdout}"
    );
    for (id, name, published) in PUBLISHED {
        let c = report.causes.iter().find(|c| c.id == id).unwrap();
        assert_eq!(c.component, "drive");
        let e = &c.parameters[name];
        let rel = (e.value - published) / published;
        assert!(
            rel.abs() < 0.05,
            "{id} {name} = {} vs published {published}",
            e.value
        );
        let [lo, hi] = e.ci95;
        // An honest interval: finite, of non-zero width, excluding "no effect" (for the mass:
        // excluding the nominal 100 kg, i.e. a zero mass error), and here it also covers the
        // published estimate of another method on the same record.
        let null = if id == "mass_error" { 100.0 } else { 0.0 };
        assert!(
            lo.is_finite() && hi.is_finite() && hi > lo,
            "{id}: {lo} {hi}"
        );
        assert!(
            !(lo..=hi).contains(&null),
            "{id}: [{lo}, {hi}] contains {null}"
        );
        assert!(
            (lo..=hi).contains(&published),
            "{id}: [{lo}, {hi}] vs {published}"
        );
        assert!(c.gain.heldout_rms_after < c.gain.heldout_rms_before, "{id}");
    }
    // Cross-validation on the pulses record, which the fit never saw.
    let nominal = ReplayModel::from_yaml(
        &std::fs::read_to_string(data.join("emps_nominal.yaml")).unwrap(),
        "nominal",
    )
    .unwrap();
    let extended =
        ReplayModel::from_yaml(&std::fs::read_to_string(&ext).unwrap(), "extended").unwrap();
    let text = std::fs::read_to_string(data.join("emps_validation_pulses.csv")).unwrap();
    let val = csv::parse(&text, "pulses").unwrap();
    let (b, a) = (
        replay_score(&nominal, &val).unwrap(),
        replay_score(&extended, &val).unwrap(),
    );
    let (fb, fa) = (
        b.relative_force_error.unwrap(),
        a.relative_force_error.unwrap(),
    );
    // The nominal model leaves most of the drive force unexplained; the extended one is within
    // 1.5 × the published inverse-model error (4.08 %, on the estimation record).
    assert!(fb > 0.3, "nominal relative force error {fb}");
    assert!(fa < 1.5 * 0.0408, "extended relative force error {fa}");
    assert!(a.sensors[0].rms < 0.2 * b.sensors[0].rms, "{b:?} → {a:?}");
    let (pb, pa) = (b.position_rms_m.unwrap(), a.position_rms_m.unwrap());
    assert!(pa < 0.2 * pb, "position RMS {pb} → {pa}");
    std::fs::remove_dir_all(&dir).ok();
}
