//! One `discover` on the throughput bench's record (planar stage, hidden sensor gain,
//! 1e6 samples × 3 channels), repeated `N` times (first argument, default 3), for a profiler:
//! `perf record -g target/release/examples/discover_profile 3`. The timed figure is the
//! criterion bench `cargo bench --bench discovery`; this exists so the profile builds core only.
use flexstage_core::discovery::eval::generate_len;
use flexstage_core::discovery::nominal::StageFiles;
use flexstage_core::discovery::select::{discover, Options};

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(3);
    let files = StageFiles::embedded();
    let g = generate_len(&files, "planar_3dof", &["sensor_gain"], 5, 1_000_000).expect("generate");
    for _ in 0..n {
        let out =
            discover(&g.model, &g.ts, &Options::default(), &mut |_, _| {}).expect("discovers");
        println!("{}", out.report.causes[0].id);
    }
}
