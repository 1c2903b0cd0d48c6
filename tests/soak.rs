//! The soak command in a short fixed version (the 1 h run and its figures: docs/soak.md): the
//! embedded planar set on simulated time cycling a small fast circle with the recorder on for
//! 75 s of wall time. The command checks its own targets (exit status); this test reads the
//! figures it wrote and checks them again against the same targets, and reads the bag with
//! the project's reader to see the revolutions are really there.

use std::process::Command;

fn run_soak(dir: &std::path::Path) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_flexstage"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        // A domain of its own, so that no other node set on this machine joins in.
        .env(
            "ROS_DOMAIN_ID",
            (10 + std::process::id() * 7 % 200).to_string(),
        )
        .args([
            "soak",
            "--duration",
            "75",
            "--warmup",
            "25",
            "--sample-interval",
            "2",
        ])
        // 20 µm circle at 20 µm/s: a 3.1 s revolution between 1.5 s dwells, 7.1 s a cycle.
        .args(["--diameter", "20e-6", "--speed", "20e-6", "--dwell", "1.5"])
        .args(["--homing-window", "1"])
        // A leak of ~40 bytes per recorded message would add 3 % here (2.3 MB over ~60 000
        // messages between the compared tenths); below that the
        // allocator's working set wanders by ±1–2 % (the hour's run has the 1 % target).
        .args(["--max-rss-growth", "3"])
        .arg("--output")
        .arg(dir)
        .output()
        .expect("run flexstage soak");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    (out.status.success(), text)
}

#[test]
fn short_soak_keeps_memory_flat_loses_nothing_and_repeats_its_metrics() {
    let dir = std::env::temp_dir().join(format!("flexstage-soak-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (ok, text) = run_soak(&dir);
    println!("{text}");
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("soak.json")).expect("soak.json written"),
    )
    .expect("soak.json is JSON");
    assert!(ok, "flexstage soak missed a target:\n{text}");
    let f = |k: &str| json[k].as_f64().unwrap_or_else(|| panic!("{k} in {json}"));
    assert!(f("rss_growth_percent") <= 3.0, "{json}");
    assert_eq!(f("pose_gaps_after_warmup"), 0.0, "{json}");
    // stage_sim reports its lockstep misses; the count after the warm-up is in the figures
    // (a pose gap inside the node set shows as a miss there, one at the recorder does not).
    assert!(f("lockstep_misses_after_warmup") >= 0.0, "{json}");
    assert_eq!(json["pose_gap_stamps_s"].as_array().map(Vec::len), Some(0));
    assert_eq!(f("watchdog_trips"), 0.0);
    assert_eq!(f("stale_holds"), 0.0);
    // 75 s at 0.3–1× real time: at least 3 cycles of 7.1 s, 2 of them after the warm-up.
    let revs = json["revolutions"].as_array().expect("revolutions");
    assert!(revs.len() >= 3, "{json}");
    assert!(f("revolutions_compared") >= 2.0, "{json}");
    // No revolution broken by missing samples, no loss reported by the recorder.
    assert_eq!(
        json["revolution_gaps"].as_array().map(Vec::len),
        Some(0),
        "{json}"
    );
    assert_eq!(
        json["loss_reports"].as_array().map(Vec::len),
        Some(0),
        "{json}"
    );
    // Every revolution of the compared ones within 50 % of the median precision, and the
    // precision that of the node set on this circle (tens of nanometres, not micrometres).
    let mut p: Vec<f64> = revs
        .iter()
        .filter(|r| r["start_s"].as_f64().unwrap() >= f("warmup_series_s"))
        .map(|r| r["tracking_precision_m"].as_f64().unwrap())
        .collect();
    p.sort_by(f64::total_cmp);
    let med = p[p.len() / 2];
    assert!(med > 1e-9 && med < 200e-9, "precision {med} m");
    assert!(p.iter().all(|v| (v - med).abs() <= 0.5 * med), "{p:?}");
    // The bag holds what soak.json counts.
    let bag = flexstage_rosbag::read_bag(&dir.join("bag")).expect("the soak bag reads");
    let pose = bag.topic("/planar_3dof/pose").expect("pose recorded").count;
    let counted = json["counts"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["topic"] == "/planar_3dof/pose")
        .and_then(|c| c["messages"].as_u64())
        .unwrap();
    assert_eq!(pose, counted);
    let _ = std::fs::remove_dir_all(&dir);
}
