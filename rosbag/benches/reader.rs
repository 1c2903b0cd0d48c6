//! Reader throughput [messages/s, MB/s] of our `read_bag` (linear read, CRC check, CDR decode
//! of every message) vs the Python `mcap` + `mcap-ros2-support` reader decoding the same file,
//! timed in the same run. The bag: 200 000 geometry_msgs/PoseStamped (≈ 100 B each) written by
//! our BagWriter with zstd chunks. Run: `cargo bench -p flexstage-rosbag --bench reader`.

use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;

use flexstage_msgs::{Header, Point, Pose, PoseStamped, Quaternion, Time};
use flexstage_rosbag::qos::Reliability;
use flexstage_rosbag::{read_bag, BagWriter, WriterOptions};

const N: usize = 200_000;
const REPEATS: usize = 3;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let dir = std::env::temp_dir().join(format!("flexstage-reader-bench-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let bag = dir.join("bag");
    let mut w = BagWriter::create(&bag, WriterOptions::default()).expect("bench bag");
    let t = w
        .add_topic::<PoseStamped>("/bench/pose", Reliability::BestEffort, 5)
        .expect("topic");
    for i in 0..N {
        let s = i as f64 / 1240.0;
        let m = PoseStamped {
            header: Header {
                stamp: Time::from_secs(s),
                frame_id: "planar_3dof_home".into(),
            },
            pose: Pose {
                position: Point {
                    x: 25e-6 * s.cos() + 1e-8 * (i % 7) as f64,
                    y: 25e-6 * s.sin(),
                    z: 0.0,
                },
                orientation: Quaternion::from_yaw(1e-7 * (i % 5) as f64),
            },
        };
        w.write(t, (s * 1e9) as u64, &m).expect("write");
    }
    w.finish().expect("finish");
    let mcap: PathBuf = std::fs::read_dir(&bag)
        .expect("bag dir")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| p.extension().is_some_and(|x| x == "mcap"))
        .expect("mcap file");
    let bytes = std::fs::metadata(&mcap).map(|m| m.len()).unwrap_or(0) as f64;
    let ours = median(
        (0..REPEATS)
            .map(|_| {
                let t0 = Instant::now();
                let b = read_bag(&bag).expect("read");
                assert_eq!(b.messages.len(), N);
                t0.elapsed().as_secs_f64()
            })
            .collect(),
    );
    let py = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../.venv/bin/python");
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("benches/mcap_read.py");
    let theirs: Vec<f64> = (0..REPEATS)
        .filter_map(|_| {
            let o = Command::new(&py).arg(&script).arg(&mcap).output().ok()?;
            let s = String::from_utf8_lossy(&o.stdout).to_string();
            let mut it = s.split_whitespace();
            let dt: f64 = it.next()?.parse().ok()?;
            let n: usize = it.next()?.parse().ok()?;
            (n == N).then_some(dt)
        })
        .collect();
    println!("reader: {N} PoseStamped, {:.2} MB file (zstd)", bytes / 1e6);
    println!(
        "  ours (read_bag, decode all)      {:>10.0} msg/s {:>8.1} MB/s",
        N as f64 / ours,
        bytes / ours / 1e6
    );
    if theirs.is_empty() {
        println!(
            "  python mcap-ros2 reader: failed to run ({})",
            py.display()
        );
    } else {
        let p = median(theirs);
        println!(
            "  python mcap + mcap_ros2 decode   {:>10.0} msg/s {:>8.1} MB/s   ours/python {:.1}x",
            N as f64 / p,
            bytes / p / 1e6,
            p / ours
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
