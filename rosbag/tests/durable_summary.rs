//! The summary the writer keeps on disk while recording (rosbag/src/durable.rs): after every
//! flush the file is a complete MCAP file whose chunk index, read by the Python `mcap`
//! indexed reader, is exactly the one the `mcap` crate writes at the end for the same chunks,
//! with every message written so far.

use std::path::{Path, PathBuf};
use std::process::Command;

use flexstage_rosbag::{BagWriter, WriterOptions};

const SCRIPT: &str = r#"
import json, sys
from mcap.reader import make_reader
out = []
for f in sys.argv[1:]:
    with open(f, "rb") as fh:
        r = make_reader(fh)
        s = r.get_summary()
        n = sum(1 for _ in r.iter_messages())
        out.append({"messages": n, "stat": s.statistics.message_count,
                    "start": s.statistics.message_start_time, "end": s.statistics.message_end_time,
                    "chunks": [[c.message_start_time, c.message_end_time, c.chunk_start_offset,
                                c.chunk_length, sorted(c.message_index_offsets.items()),
                                c.message_index_length, c.compression, c.compressed_size,
                                c.uncompressed_size] for c in s.chunk_indexes]})
print(json.dumps(out))
"#;

fn python() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../.venv/bin/python")
}

fn mcap_file(dir: &Path) -> PathBuf {
    std::fs::read_dir(dir)
        .expect("bag dir")
        .map(|e| e.expect("entry").path())
        .find(|p| p.extension().is_some_and(|x| x == "mcap"))
        .expect("an .mcap file")
}

#[test]
fn the_summary_on_disk_after_each_flush_is_the_final_one_up_to_there() {
    let dir = std::env::temp_dir().join(format!("flexstage-durable-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let bag_dir = dir.join("bag");
    let mut bag = BagWriter::create(
        &bag_dir,
        WriterOptions {
            chunk_size: 4096,
            ..Default::default()
        },
    )
    .unwrap();
    let schema = "uint8[] data\n";
    let ids = [
        bag.add_topic_raw("/a", "std_msgs/msg/ByteMultiArray", schema, "")
            .unwrap(),
        bag.add_topic_raw("/b", "std_msgs/msg/ByteMultiArray", schema, "")
            .unwrap(),
    ];
    let mut snapshots = Vec::new();
    let mut written = Vec::new();
    let mut msg = vec![0u8, 1, 0, 0];
    msg.resize(90, 7);
    for k in 0..6000u64 {
        msg[4..12].copy_from_slice(&k.to_le_bytes());
        // Topic b every third message only, so chunks differ in their channels.
        let id = ids[usize::from(k % 3 == 0)];
        bag.write_cdr(id, 1_000_000 + k * 1000, &msg).unwrap();
        if (k + 1) % 700 == 0 {
            bag.flush().unwrap();
            if snapshots.len() < 4 {
                let snap = dir.join(format!("snap{}.mcap", snapshots.len()));
                std::fs::copy(mcap_file(&bag_dir), &snap).unwrap();
                snapshots.push(snap);
                written.push(k + 1);
            }
        }
    }
    bag.finish().unwrap();
    let mut files = snapshots.clone();
    files.push(mcap_file(&bag_dir));
    let out = Command::new(python())
        .arg("-c")
        .arg(SCRIPT)
        .args(&files)
        .output()
        .expect("run .venv/bin/python (bash scripts/test.sh installs it)");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let fin = &v[snapshots.len()];
    assert_eq!(fin["messages"], 6000);
    let final_chunks = fin["chunks"].as_array().unwrap();
    assert!(final_chunks.len() > 40, "{} chunks", final_chunks.len());
    for (i, n) in written.iter().enumerate() {
        let s = &v[i];
        assert_eq!(s["messages"].as_u64(), Some(*n), "snapshot {i}");
        assert_eq!(s["stat"].as_u64(), Some(*n), "snapshot {i}");
        assert_eq!(s["start"], 1_000_000, "snapshot {i}");
        assert_eq!(s["end"].as_u64(), Some(1_000_000 + (n - 1) * 1000));
        let chunks = s["chunks"].as_array().unwrap();
        assert!(chunks.len() >= 2 && chunks.len() < final_chunks.len());
        assert_eq!(chunks[..], final_chunks[..chunks.len()], "snapshot {i}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
