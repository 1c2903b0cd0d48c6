//! `flexstage eval-discovery [--n N] [--seed S]`: a randomised hidden-effect suite of the
//! discovery engine: confusion matrix (hidden class × first class found), false-discovery
//! rate, parameter error and gain.

use std::collections::BTreeMap;

use flexstage_core::discovery::effect::EFFECT_IDS;
use flexstage_core::discovery::eval::{random_cases, run_case};

use crate::cli_discover::stage_files;

/// `flexstage eval-discovery`.
#[derive(clap::Args)]
pub struct EvalArgs {
    /// Single-effect cases (plus N/5 two-effect and N/5 clean cases).
    #[arg(long, default_value_t = 60)]
    n: usize,
    /// Suite seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

/// Run the suite.
pub fn run(a: EvalArgs) -> Result<(), String> {
    let files = stage_files();
    let cases = random_cases(a.n, a.seed);
    let mut confusion: BTreeMap<(String, String), usize> = BTreeMap::new();
    let (mut single, mut single_ok, mut pairs, mut pairs_ok, mut clean, mut clean_ok) =
        (0, 0, 0, 0, 0, 0);
    let (mut found_total, mut false_total) = (0usize, 0usize);
    let (mut perr, mut excess, mut within) = (Vec::new(), Vec::new(), 0usize);
    for (k, (model, ids, seed)) in cases.iter().enumerate() {
        let r = run_case(&files, model, ids, *seed).map_err(|e| e.to_string())?;
        eprint!("\r{}/{} cases", k + 1, cases.len());
        found_total += r.found.len();
        false_total += r.false_discoveries;
        match ids.len() {
            0 => {
                clean += 1;
                clean_ok += r.correct as usize;
            }
            1 => {
                single += 1;
                single_ok += r.correct as usize;
                let got = r
                    .found
                    .first()
                    .map_or("(none)".to_string(), |f| f.0.clone());
                *confusion.entry((ids[0].to_string(), got)).or_default() += 1;
                if let Some(e) = r.param_rel_err {
                    within += (e <= 0.10) as usize;
                    perr.push(e);
                }
                excess.push(r.excess_reduction);
            }
            _ => {
                pairs += 1;
                pairs_ok += r.correct as usize;
            }
        }
        if !r.correct {
            eprintln!(
                "\n  miss: {model} seed {seed} ({}) hidden {:?} found {:?}",
                r.excitation, r.truth, r.found
            );
        }
    }
    eprintln!();
    let cols: Vec<String> = EFFECT_IDS
        .iter()
        .map(|s| s.to_string())
        .chain(["(none)".to_string()])
        .collect();
    println!("Confusion matrix (rows: hidden class, columns: first class found; abbreviated: the first 4 letters, or the initials of each word)\n");
    // `sensor_gain`, `sensor_offset`, `sensor_misalignment` share their first 4 letters.
    let abbr = |s: &str| {
        if s.starts_with("sensor_") {
            s.split('_')
                .map(|w| &w[..w.len().min(3)])
                .collect::<Vec<_>>()
                .join("_")
        } else {
            s.chars().take(4).collect::<String>()
        }
    };
    print!("| hidden \\ found |");
    for c in &cols {
        print!(" {} |", abbr(c));
    }
    println!();
    println!("|---|{}", "---|".repeat(cols.len()));
    for row in EFFECT_IDS {
        print!("| {row} |");
        for c in &cols {
            let v = confusion
                .get(&(row.to_string(), c.clone()))
                .copied()
                .unwrap_or(0);
            if v == 0 {
                print!(" . |");
            } else {
                print!(" {v} |");
            }
        }
        println!();
    }
    let pct = |a: usize, b: usize| 100.0 * a as f64 / b.max(1) as f64;
    println!(
        "\nsingle effect: right cause and component {single_ok}/{single} ({:.1} %)",
        pct(single_ok, single)
    );
    println!(
        "two effects: both found {pairs_ok}/{pairs} ({:.1} %)",
        pct(pairs_ok, pairs)
    );
    println!(
        "clean data: nothing found {clean_ok}/{clean} ({:.1} %)",
        pct(clean_ok, clean)
    );
    println!(
        "false-discovery rate: {false_total}/{found_total} causes found were not hidden ({:.1} %)",
        pct(false_total, found_total)
    );
    println!(
        "parameter error: median {:.2} %, within 10 % in {within}/{} compared cases",
        100.0 * median(perr.clone()),
        perr.len()
    );
    let big = excess.iter().filter(|&&e| e >= 0.90).count();
    println!(
        "gain: median reduction of the held-out RMS excess over the noise floor {:.1} %; reduced >= 90 % in {big}/{} single-effect cases",
        100.0 * median(excess.clone()),
        excess.len()
    );
    Ok(())
}
