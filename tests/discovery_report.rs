//! `discover --report DIR` writes the figures of issue 8 step 5 (measured vs simulated overlay,
//! residual before/after, residual autocorrelation and spectrum) as PNG + SVG and links each
//! from discovery.md. A planar record with a hidden sensor gain goes through the CSV path.
//!
//! Release only (`cargo test --release --test discovery_report`).

use std::path::{Path, PathBuf};
use std::process::Command;

use flexstage_core::discovery::csv;
use flexstage_core::discovery::eval::generate;
use flexstage_core::discovery::nominal::StageFiles;

fn files() -> StageFiles<'static> {
    StageFiles {
        planar_urdf: include_str!("../urdf/planar_3dof.urdf"),
        planar_params: include_str!("../params/planar_3dof.yaml"),
        tripod_urdf: include_str!("../urdf/tripod_3axis.urdf"),
        dfm_urdf: include_str!("../urdf/dfm_1dof.urdf"),
        dfm_params: include_str!("../params/dfm_1dof.yaml"),
    }
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("flexstage_report_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// (width, height) [px] from a PNG's signature and IHDR chunk; panics naming the file if it is
/// not a PNG.
fn png_size(p: &Path) -> (u32, u32) {
    let b = std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    assert!(
        b.len() > 24 && b[..8] == [0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a],
        "{}: not a PNG",
        p.display()
    );
    assert_eq!(
        &b[12..16],
        b"IHDR",
        "{}: first chunk is not IHDR",
        p.display()
    );
    let be = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
    (be(16), be(20))
}

#[test]
fn report_writes_and_links_overlay_residual_and_diagnostics_figures() {
    let g = generate(&files(), "planar_3dof", &["sensor_gain"], 31).expect("generate");
    let dir = tmp("sensor_gain");
    let data = dir.join("measured.csv");
    std::fs::write(&data, csv::write(&g.ts)).expect("write csv");
    let report = dir.join("report");
    let out = Command::new(env!("CARGO_BIN_EXE_flexstage"))
        .args(["discover", "--stage", "planar_3dof", "--data"])
        .arg(&data)
        .arg("--report")
        .arg(&report)
        .output()
        .expect("flexstage runs");
    assert!(
        out.status.success(),
        "discover: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let md = std::fs::read_to_string(report.join("discovery.md")).expect("discovery.md");
    // The figures belong to two sections: overlay and residual under "Measured vs simulated",
    // autocorrelation and spectrum under "Residual diagnostics".
    let diag_at = md
        .find("## Residual diagnostics")
        .expect("diagnostics section");
    for (stem, in_diagnostics) in [
        ("overlay", false),
        ("overlay_zoom", false),
        ("residual", false),
        ("residual_after", false),
        ("residual_diagnostics", true),
        ("residual_spectrum", true),
    ] {
        let png = report.join(format!("{stem}.png"));
        let (w, h) = png_size(&png);
        assert!(w > 300 && h > 300, "{stem}.png is {w}×{h} px");
        // Three planar probes → three panels: taller than one panel's 290 px.
        assert!(h >= 3 * 230, "{stem}.png is {w}×{h} px for 3 channels");
        // A drawn chart with thousands of noisy points is far larger than a blank canvas
        // (a blank 1200×750 PNG compresses to a few kB).
        let bytes = std::fs::metadata(&png).unwrap().len();
        assert!(
            bytes > 30_000,
            "{stem}.png has {bytes} bytes: nearly blank?"
        );
        let svg = std::fs::read_to_string(report.join(format!("{stem}.svg"))).expect("svg");
        assert!(
            svg.contains("probe_1") && svg.contains("probe_3"),
            "{stem}.svg panels"
        );
        let link = format!("]({stem}.png)");
        let at = md
            .find(&link)
            .unwrap_or_else(|| panic!("discovery.md does not link {stem}.png:\n{md}"));
        assert_eq!(
            at > diag_at,
            in_diagnostics,
            "{stem}.png in the wrong section"
        );
    }
    // The figures show the discovery they illustrate: the hidden gain was found.
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(report.join("discovery.json")).expect("json"),
    )
    .expect("json parses");
    assert_eq!(json["causes"][0]["id"], "sensor_gain", "{md}");
    let _ = std::fs::remove_dir_all(&dir);
}
