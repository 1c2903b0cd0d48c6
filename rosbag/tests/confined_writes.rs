//! docs/trust_model.md: nothing a message or a peer names reaches the file system outside the
//! bag directory. The recorder hands the writer what DDS discovery tells it (topic and type
//! names of any participant) and the CDR bytes as received; the writer names its files after
//! the bag directory alone. Here hostile names and values, with splits forcing new files, leave
//! exactly the bag directory's own files, and come back as data.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use flexstage_rosbag::qos::Reliability;
use flexstage_rosbag::{read_bag, BagWriter, Split, WriterOptions};

fn tree(dir: &Path) -> BTreeSet<PathBuf> {
    let mut out = BTreeSet::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(tree(&p));
        }
        out.insert(p);
    }
    out
}

#[test]
fn hostile_topic_names_types_and_values_stay_inside_the_bag_directory() {
    let root = std::env::temp_dir().join(format!("flexstage-confined-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    let bag = root.join("run");
    let opts = WriterOptions {
        split: Split {
            max_bytes: Some(86_016),
            max_duration_ns: None,
        },
        ..WriterOptions::default()
    };
    let mut w = BagWriter::create(&bag, opts).unwrap();
    let hostile = [
        "/../../escaped",
        "/abs/../../../tmp/x.mcap",
        "/planar_3dof/pose\nfiles:\n  - path: /etc/passwd",
    ];
    let qos = "- history: 3\n  depth: 0\n";
    // Hostile names on a real type (decoded on reading) and hostile type names (skipped).
    let mut ids = Vec::new();
    for t in hostile {
        ids.push(
            w.add_topic::<flexstage_msgs::PoseStamped>(t, Reliability::Reliable, 10)
                .unwrap(),
        );
    }
    let odd = w
        .add_topic_raw("/odd", "../../pkg/msg/Evil", "float64 x\n", qos)
        .unwrap();
    w.set_custom("../../key\nfiles: []", "/etc/passwd".into());
    for k in 0..6_000u64 {
        let pose = flexstage_msgs::PoseStamped::default();
        w.write(ids[(k % 3) as usize], 1_000 + k, &pose).unwrap();
    }
    let mut data = vec![0u8, 1, 0, 0];
    data.extend(1.5f64.to_le_bytes());
    w.write_cdr(odd, 10_000, &data).unwrap();
    let files = w.files();
    w.finish().unwrap();
    assert!(files.len() >= 2, "the splits made several files: {files:?}");
    // Only the bag directory was created under root, and everything in it is its own.
    let all = tree(&root);
    for p in &all {
        assert!(p.starts_with(&bag), "{} is outside the bag", p.display());
        let name = p.file_name().unwrap().to_string_lossy();
        assert!(
            *p == bag
                || name == "metadata.yaml"
                || (name.starts_with("run_") && name.ends_with(".mcap")),
            "unexpected file {}",
            p.display()
        );
    }
    // The names come back as names, every message counted; the odd type is skipped, not lost.
    let read = read_bag(&bag).unwrap();
    let names: BTreeSet<&str> = read.topics.iter().map(|t| t.name.as_str()).collect();
    let want: BTreeSet<&str> = hostile.iter().copied().chain(["/odd"]).collect();
    assert_eq!(names, want);
    let decoded: u64 = read.topics.iter().map(|t| t.count).sum();
    assert_eq!(decoded, 6_000);
    assert_eq!(read.topic("/odd").unwrap().skipped, 1);
    let meta = std::fs::read_to_string(bag.join("metadata.yaml")).unwrap();
    assert!(!meta.contains("\nfiles: []") && !meta.contains("\n  - path: /etc/passwd"));
    let _ = std::fs::remove_dir_all(&root);
}
