//! The module import graphs of core and rosbag (scripts/import_cycles.py): no cycle, and no
//! stage importing discovery (the paper cases sit
//! above the stages, in `flexstage_core::reproduction`).

use std::collections::BTreeSet;
use std::path::Path;
use std::process::Command;

fn repo() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}

fn run(dir: &Path, args: &[&str]) -> (bool, String) {
    let script = repo().join("scripts/import_cycles.py");
    let out = Command::new("python3")
        .arg(script)
        .args(args)
        .current_dir(dir)
        .output()
        .expect("python3 runs scripts/import_cycles.py");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
    )
}

#[test]
fn core_and_rosbag_have_no_cycle_but_the_known_ones_and_no_upward_arrow() {
    let (_, text) = run(
        repo(),
        &["core/src", "rosbag/src", "--forbid", "stages=discovery"],
    );
    let found: BTreeSet<&str> = text
        .lines()
        .filter(|l| l.starts_with("cycle") || l.starts_with("forbidden"))
        .collect();
    // None: the discovery engine's last cycle (closed-loop replay, effect library, model,
    // simulator) was broken by giving the shared data their own modules (signals, candidate,
    // closed_loop::spec) and the whole model check its own (model_file). A cycle or a
    // forbidden edge shows here.
    let known: BTreeSet<&str> = BTreeSet::new();
    assert_eq!(found, known, "{text}");
}

#[test]
fn the_script_follows_a_re_export_to_a_cycle_and_finds_a_forbidden_edge() {
    let dir = std::env::temp_dir().join(format!("import_cycles_{}", std::process::id()));
    let src = dir.join("src");
    std::fs::create_dir_all(src.join("stages")).unwrap();
    let files = [
        ("lib.rs", "pub mod stages;\npub mod discovery;\n"),
        // The parent re-exports its child's item: discovery naming it depends on the child.
        ("stages/mod.rs", "pub mod a;\npub use a::Thing;\n"),
        (
            "stages/a.rs",
            "use crate::discovery::Case;\npub struct Thing;\n",
        ),
        (
            "discovery.rs",
            "use crate::stages::Thing;\npub struct Case;\n",
        ),
    ];
    for (f, text) in files {
        std::fs::write(src.join(f), text).unwrap();
    }
    let (ok, text) = run(&dir, &["src", "--forbid", "stages=discovery"]);
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(!ok, "{text}");
    assert!(
        text.contains("cycle in src: discovery <-> stages::a"),
        "{text}"
    );
    assert!(
        text.contains("forbidden in src: stages::a -> discovery"),
        "{text}"
    );
}
