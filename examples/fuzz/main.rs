//! `cargo run --release --example fuzz -- [--target NAME|all] [--iters N] [--seed S]`: the long
//! fuzz run (docs/fuzzing.md). Prints one line per target: executions, time, slowest input,
//! largest allocation, corpus size and every panic with the file its input was saved to.

mod engine;
mod targets;

#[global_allocator]
static ALLOC: engine::CappedAlloc = engine::CappedAlloc;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let opt = |k: &str| {
        args.iter()
            .position(|a| a == k)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let which = opt("--target").unwrap_or_else(|| "all".into());
    let iters: u64 = opt("--iters").map_or(1_000_000, |s| s.parse().expect("--iters N"));
    let seed: u64 = opt("--seed").map_or(1, |s| s.parse().expect("--seed S"));
    let mut found = 0;
    for (t, report_only) in targets::targets() {
        if which != "all" && which != t.name {
            continue;
        }
        let st = engine::fuzz(&t, seed, iters, |s| {
            eprintln!("{}: {} execs, {:.0} s", t.name, s.execs, s.seconds)
        });
        println!(
            "{}{}: {} execs in {:.1} s ({:.0}/s), slowest {:.2} ms, largest allocation {} bytes, corpus {}, panics {}",
            t.name,
            if report_only { " (report only)" } else { "" },
            st.execs,
            st.seconds,
            st.execs as f64 / st.seconds,
            st.slowest_ms,
            st.biggest_alloc,
            st.corpus,
            st.panics.len()
        );
        for (i, p) in st.panics.iter().take(10) {
            println!("  panic at iteration {i}: {p}");
        }
        found += st.panics.len();
    }
    std::process::exit(if found == 0 { 0 } else { 1 });
}
