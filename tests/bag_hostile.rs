//! The bag reader and recorder options against hostile input: bit flips in the reference bag
//! (the 378 PB allocation abort, damage in the first chunk, random flips), checked against the
//! Python `mcap` library's count; metadata.yaml that points outside the bag, lists a file
//! twice, or has an unknown version, storage or inconsistent counts; split options below the
//! minimums and an unknown stage.

use std::path::{Path, PathBuf};
use std::process::Command;

use flexstage_rosbag::read_bag;
use rand::{Rng, SeedableRng};

const REF: &str = "bags/planar_circle_8um_s_closed";
const REF_FILE: &str = "planar_circle_8um_s_closed_0.mcap";
const REF_MESSAGES: usize = 98_926;

fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A copy of the reference bag in a fresh directory.
fn copy_ref(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("flexstage-hostile-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    let bag = d.join("bag");
    std::fs::create_dir_all(&bag).unwrap();
    for f in ["metadata.yaml", REF_FILE] {
        std::fs::copy(workspace().join(REF).join(f), bag.join(f)).unwrap();
    }
    bag
}

fn python_counts(file: &Path) -> serde_json::Value {
    let out = Command::new(workspace().join(".venv/bin/python"))
        .arg(workspace().join("tests/peer/mcap_chunk_count.py"))
        .arg(file)
        .output()
        .expect("python mcap (scripts/test.sh installs it)");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn flip(file: &Path, at: usize, mask: u8) {
    let mut b = std::fs::read(file).unwrap();
    b[at] ^= mask;
    std::fs::write(file, b).unwrap();
}

/// Our count and the Python library's CRC-checked count on the same damaged file.
fn ours_vs_python(bag: &Path) -> (usize, u64) {
    let ours = read_bag(bag).unwrap().messages.len();
    let py = python_counts(&bag.join(REF_FILE));
    assert_eq!(py["refused_chunks"], 1, "{py}");
    (ours, py["checked"].as_u64().unwrap())
}

#[test]
fn the_flipped_bit_that_aborted_and_first_chunk_damage_keep_every_intact_chunk() {
    // Byte 2155724 xor 0x40: the old reader asked for 378 PB and aborted.
    let bag = copy_ref("abort");
    flip(&bag.join(REF_FILE), 2_155_724, 0x40);
    let (ours, py) = ours_vs_python(&bag);
    assert!(
        ours as u64 >= py && ours < REF_MESSAGES,
        "ours {ours}, python {py}"
    );
    // Damage inside the first chunk, which holds every channel record: the old reader kept
    // nothing; the channels come from the summary now.
    let bag = copy_ref("first");
    let bytes = std::fs::read(bag.join(REF_FILE)).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let first = &summary.chunk_indexes[0];
    flip(
        &bag.join(REF_FILE),
        (first.chunk_start_offset + first.chunk_length / 2) as usize,
        0x40,
    );
    let b = read_bag(&bag).unwrap();
    let (ours, py) = ours_vs_python(&bag);
    assert!(ours as u64 >= py && py > 90_000, "ours {ours}, python {py}");
    assert!(
        b.warnings
            .iter()
            .any(|w| w.contains("skipped") && w.contains("CRC")),
        "{:?}",
        b.warnings
    );
    assert!(b
        .warnings
        .iter()
        .any(|w| w.contains("metadata.yaml lists 98926")));
}

#[test]
fn random_single_bit_and_byte_flips_lose_at_most_one_chunk() {
    let bag = copy_ref("random");
    let file = bag.join(REF_FILE);
    let clean = std::fs::read(&file).unwrap();
    let summary = mcap::Summary::read(&clean).unwrap().unwrap();
    let largest = summary
        .chunk_indexes
        .iter()
        .map(|c| summary.stream_chunk(&clean, c).unwrap().count())
        .max()
        .unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(16);
    for k in 0..24 {
        let at = rng.gen_range(0..clean.len());
        // Single bits, then whole bytes inverted (the second variant).
        let mask = if k < 18 {
            1u8 << rng.gen_range(0..8)
        } else {
            0xff
        };
        let mut b = clean.clone();
        b[at] ^= mask;
        std::fs::write(&file, &b).unwrap();
        let r = read_bag(&bag).unwrap_or_else(|e| panic!("flip at {at} ^ {mask:#x}: {e}"));
        let n = r.messages.len();
        assert!(
            n + largest >= REF_MESSAGES,
            "flip at {at} ^ {mask:#x}: {n} kept, more than one chunk ({largest}) lost: {:?}",
            r.warnings
        );
    }
}

fn meta_error(bag: &Path, edit: impl Fn(&str) -> String) -> String {
    let meta = bag.join("metadata.yaml");
    let text = std::fs::read_to_string(workspace().join(REF).join("metadata.yaml")).unwrap();
    std::fs::write(&meta, edit(&text)).unwrap();
    match read_bag(bag) {
        Ok(_) => panic!(
            "accepted: {}",
            edit(&text).lines().take(12).collect::<Vec<_>>().join("\n")
        ),
        Err(e) => e.to_string(),
    }
}

#[test]
fn metadata_paths_stay_inside_the_bag_and_contradictions_are_errors() {
    let bag = copy_ref("meta");
    let listed = format!("    - {REF_FILE}\n");
    let relist = |with: &str| {
        let with = with.to_string();
        let listed = listed.clone();
        move |t: &str| t.replacen(&listed, &format!("    - {with}\n"), 1)
    };
    let outside = bag.parent().unwrap().join("other");
    std::fs::create_dir_all(&outside).unwrap();
    std::fs::copy(bag.join(REF_FILE), outside.join("x.mcap")).unwrap();
    let e = meta_error(&bag, relist("../other/x.mcap"));
    assert!(
        e.contains("../other/x.mcap") && e.contains("leaves the bag directory"),
        "{e}"
    );
    let e = meta_error(&bag, relist("/etc/hostname"));
    assert!(e.contains("/etc/hostname") && e.contains("absolute"), "{e}");
    std::os::unix::fs::symlink(outside.join("x.mcap"), bag.join("link.mcap")).unwrap();
    let e = meta_error(&bag, relist("link.mcap"));
    assert!(e.contains("link.mcap") && e.contains("symlink"), "{e}");
    let e = meta_error(&bag, |t| {
        t.replacen(&listed, &format!("{listed}{listed}"), 1)
    });
    assert!(e.contains("listed twice"), "{e}");
    let e = meta_error(&bag, |t| t.replacen("version: 6", "version: 99", 1));
    assert!(e.contains("version") && e.contains("99"), "{e}");
    let e = meta_error(&bag, |t| {
        t.replacen("storage_identifier: mcap", "storage_identifier: sqlite3", 1)
    });
    assert!(e.contains("sqlite3") && e.contains("only mcap"), "{e}");
    let e = meta_error(&bag, |t| {
        t.replacen("message_count: 98926", "message_count: 98000", 1)
    });
    assert!(e.contains("98000") && e.contains("inconsistent"), "{e}");
    // Without metadata.yaml every .mcap is read, and a symlink out is still refused.
    std::fs::remove_file(bag.join("metadata.yaml")).unwrap();
    let e = read_bag(&bag).unwrap_err().to_string();
    assert!(e.contains("link.mcap") && e.contains("symlink"), "{e}");
    std::fs::remove_file(bag.join("link.mcap")).unwrap();
    // Counts consistent in themselves but not with the file: read, with a warning each.
    let text = std::fs::read_to_string(workspace().join(REF).join("metadata.yaml")).unwrap();
    let text = text
        .replace("message_count: 98926", "message_count: 98927")
        .replace("message_count: 53000", "message_count: 53001");
    std::fs::write(bag.join("metadata.yaml"), text).unwrap();
    let b = read_bag(&bag).unwrap();
    assert_eq!(b.messages.len(), REF_MESSAGES);
    assert!(
        b.warnings
            .iter()
            .any(|w| w.contains("lists 98927") && w.contains("holds 98926")),
        "{:?}",
        b.warnings
    );
    assert!(b
        .warnings
        .iter()
        .any(|w| w.contains("/planar_3dof/pose") && w.contains("53001")));
}

#[test]
fn split_options_below_the_minimums_and_an_unknown_stage_are_refused() {
    let dir = std::env::temp_dir().join(format!("flexstage-hostile-{}-split", std::process::id()));
    for (args, want) in [
        (&["--split-size", "1"][..], "86016"),
        (&["--split-size", "86015"][..], "86016"),
        (&["--split-duration", "0"][..], "--split-duration 0"),
        (&["--stage", "warp_stage"][..], "warp_stage"),
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_flexstage"))
            .args(["record", "--duration", "1", "-o"])
            .arg(dir.join("bag"))
            .args(args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && err.contains(want),
            "{args:?}: {err}"
        );
        assert!(!dir.join("bag").exists(), "{args:?}: nothing is created");
    }
}
