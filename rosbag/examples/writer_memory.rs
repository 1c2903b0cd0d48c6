//! Resident memory of the bag writer alone over a soak's worth of messages (docs/soak.md):
//! two pose-sized topics at 1.24 kHz each, a flush every simulated second (the recorder's
//! `flush_interval_s`), as fast as the disk allows, VmRSS printed every 100 simulated seconds.
//! Tells the writer's growth apart from DDS's. Run:
//! `cargo run --release -p flexstage-rosbag --example writer_memory -- DIR [SECONDS] [SPLIT_S]`.

use flexstage_rosbag::{BagWriter, Split, WriterOptions};

/// Resident set of this process [kB].
fn rss_kb() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("VmRSS:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        })
        .unwrap_or(0)
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().collect();
    let dir = std::path::PathBuf::from(
        args.get(1)
            .ok_or("usage: writer_memory DIR [SECONDS] [SPLIT_S]")?,
    );
    let seconds: u64 = args
        .get(2)
        .map_or(Ok(3600), |s| s.parse())
        .map_err(|e| format!("SECONDS: {e}"))?;
    let split_s: Option<u64> = args
        .get(3)
        .map(|s| s.parse())
        .transpose()
        .map_err(|e| format!("SPLIT_S: {e}"))?;
    let opts = WriterOptions {
        split: Split {
            max_bytes: None,
            max_duration_ns: split_s.map(|s| s * 1_000_000_000),
        },
        ..Default::default()
    };
    let mut bag = BagWriter::create(&dir, opts).map_err(|e| e.to_string())?;
    let schema = "std_msgs/Header header\nPose pose\n";
    let topics = [
        bag.add_topic_raw(
            "/planar_3dof/pose",
            "geometry_msgs/msg/PoseStamped",
            schema,
            "",
        )
        .map_err(|e| e.to_string())?,
        bag.add_topic_raw(
            "/planar_3dof/setpoint",
            "geometry_msgs/msg/PoseStamped",
            schema,
            "",
        )
        .map_err(|e| e.to_string())?,
    ];
    // PoseStamped CDR: header (stamp, frame id "map"), position, orientation: ~ 80 bytes.
    let mut msg = vec![0u8, 1, 0, 0];
    msg.resize(84, 0);
    const RATE: u64 = 1240;
    let t0 = std::time::Instant::now();
    println!("sim_s,rss_kb,wall_s");
    for k in 0..seconds * RATE {
        let t_ns = k * 1_000_000_000 / RATE;
        for (i, &id) in topics.iter().enumerate() {
            let v = ((k as f64 * 1e-3 + i as f64).sin() * 25e-6).to_le_bytes();
            msg[4..12].copy_from_slice(&t_ns.to_le_bytes());
            msg[24..32].copy_from_slice(&v);
            bag.write_cdr(id, t_ns, &msg).map_err(|e| e.to_string())?;
        }
        if (k + 1) % RATE == 0 {
            bag.flush().map_err(|e| e.to_string())?;
        }
        if k % (100 * RATE) == 0 {
            println!(
                "{},{},{:.1}",
                k / RATE,
                rss_kb(),
                t0.elapsed().as_secs_f64()
            );
        }
    }
    println!("{},{},{:.1}", seconds, rss_kb(), t0.elapsed().as_secs_f64());
    bag.finish().map_err(|e| e.to_string())?;
    Ok(())
}
