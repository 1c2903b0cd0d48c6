//! Writer throughput [messages/s, MB/s] of our BagWriter (raw CDR, zstd chunks) vs the Python
//! `mcap` writer (.venv/bin/python, same payloads, chunk size and compression), small (~100 B)
//! and large (~100 kB) messages, timed in the same run. Prints a table with the ratio
//! ours/python. Run: `cargo bench -p flexstage-rosbag --bench writer`.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use flexstage_rosbag::{BagWriter, WriterOptions};

const CHUNK: u64 = 256 * 1024;
const REPEATS: usize = 3;

/// A CDR payload of `len` bytes: encapsulation header, then bytes of a slowly varying signal
/// (compressible like sensor data, not trivially); bytes 4..12 carry the message index.
fn payload(len: usize) -> Vec<u8> {
    let mut v = vec![0u8, 1, 0, 0];
    let mut x: u32 = 12345;
    while v.len() < len {
        x = x.wrapping_mul(1_103_515_245).wrapping_add(12345);
        v.push(((v.len() / 16) as u8).wrapping_add((x >> 29) as u8));
    }
    v
}

fn ours(dir: &Path, data: &[u8], n: usize) -> f64 {
    let bag = dir.join("ours");
    let _ = std::fs::remove_dir_all(&bag);
    let mut p = data.to_vec();
    let t0 = Instant::now();
    let mut b = BagWriter::create(
        &bag,
        WriterOptions {
            chunk_size: CHUNK,
            ..Default::default()
        },
    )
    .expect("bench bag");
    let t = b
        .add_topic_raw(
            "/bench",
            "std_msgs/msg/ByteMultiArray",
            "uint8[] data\n",
            "",
        )
        .expect("topic");
    for i in 0..n {
        p[4..12].copy_from_slice(&(i as u64).to_le_bytes());
        b.write_cdr(t, i as u64 * 1000, &p).expect("write");
    }
    b.finish().expect("finish");
    t0.elapsed().as_secs_f64()
}

fn python(dir: &Path, data: &[u8], n: usize) -> Option<f64> {
    let py = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../.venv/bin/python");
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("benches/mcap_write.py");
    let pf = dir.join("payload.bin");
    std::fs::write(&pf, data).ok()?;
    let out = Command::new(py)
        .arg(script)
        .arg(&pf)
        .arg(n.to_string())
        .arg(dir.join("py.mcap"))
        .arg(CHUNK.to_string())
        .output()
        .ok()?;
    if !out.status.success() {
        eprintln!(
            "python mcap writer failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        return None;
    }
    String::from_utf8_lossy(&out.stdout).trim().parse().ok()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

fn main() {
    let dir = std::env::temp_dir().join(format!("flexstage-bench-writer-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("bench dir");
    println!("| messages | size [B] | ours [msg/s] | ours [MB/s] | python mcap [msg/s] | python [MB/s] | ours/python |");
    println!("|---|---|---|---|---|---|---|");
    for (len, n) in [(100usize, 200_000usize), (100_000, 1_000)] {
        let data = payload(len);
        let t_ours = median((0..REPEATS).map(|_| ours(&dir, &data, n)).collect());
        let t_py: Option<f64> = (0..REPEATS)
            .map(|_| python(&dir, &data, n))
            .collect::<Option<Vec<f64>>>()
            .map(median);
        let mb = (len * n) as f64 / 1e6;
        let (py_rate, py_mb, ratio) = match t_py {
            Some(t) => (
                format!("{:.0}", n as f64 / t),
                format!("{:.1}", mb / t),
                format!("{:.2}×", t / t_ours),
            ),
            None => ("n/a".into(), "n/a".into(), "n/a".into()),
        };
        println!(
            "| {n} | {len} | {:.0} | {:.1} | {py_rate} | {py_mb} | {ratio} |",
            n as f64 / t_ours,
            mb / t_ours
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
