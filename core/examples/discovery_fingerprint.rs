//! Prints every figure of a small fixed-seed discovery suite on both truths (found causes,
//! parameter error, held-out excess reduction, to 17 digits), so two builds can be diffed:
//! a change meant to be only faster must print the same lines.
//! `cargo run --release -p flexstage-core --example discovery_fingerprint -- 12`
use flexstage_core::discovery::eval::{independent_cases, random_cases, run_case_with, Truth};
use flexstage_core::discovery::nominal::StageFiles;

/// The random suite plus the replay suite's first DAC-step case (tests/discovery.rs, seed
/// 250: a 16 × coarser DAC whose step exceeds the command's peak).
fn replay_cases(n: usize) -> Vec<(String, Vec<&'static str>, u64)> {
    let mut cases = vec![("dfm_1dof".to_string(), vec!["quantization"], 250)];
    cases.extend(random_cases(n, 3));
    cases
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(12);
    let files = StageFiles::embedded();
    for (truth, cases) in [
        (Truth::Replay, replay_cases(n)),
        (Truth::Independent, independent_cases(n, 3)),
    ] {
        for (model, ids, seed) in &cases {
            match run_case_with(truth, &files, model, ids, *seed) {
                Ok(r) => println!(
                    "{model} {ids:?} {seed}: found {:?} fd {} param {:?} excess {:.17e}",
                    r.found, r.false_discoveries, r.param_rel_err, r.excess_reduction
                ),
                Err(e) => println!("{model} {ids:?} {seed}: error {e}"),
            }
        }
    }
}
