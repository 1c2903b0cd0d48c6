//! `flexstage eval-discovery [--n N] [--seed S] [--truth replay|independent|both]`: randomised
//! hidden-effect suites of the discovery engine, with records made by the replay simulator
//! itself (`replay`: self-consistency) and by the independent truth that shares no code with
//! it (`independent`: continuous-time hardware simulators, docs/discovery_evaluation.md),
//! side by side: right cause and component, both of two, clean records quiet, parameters
//! within 10 %, held-out excess over the noise floor reduced >= 90 %, false discoveries, and a
//! confusion matrix (hidden class × first class found) for each.

use std::collections::BTreeMap;

use flexstage_core::discovery::effect::EFFECT_IDS;
use flexstage_core::discovery::eval::{independent_cases, random_cases, run_case_with, Truth};

use crate::cli_discover::stage_files;

/// Which truth makes the records.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TruthArg {
    /// The replay simulator itself (self-consistency).
    Replay,
    /// The independent truth (code that shares nothing with the replay).
    Independent,
    /// Both, side by side.
    Both,
}

/// `flexstage eval-discovery`.
#[derive(clap::Args)]
pub struct EvalArgs {
    /// Single-effect cases (plus N/5 two-effect and N/5 clean cases) per truth.
    #[arg(long, default_value_t = 60)]
    n: usize,
    /// Suite seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Which truth makes the "measured" records.
    #[arg(long, value_enum, default_value_t = TruthArg::Both)]
    truth: TruthArg,
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

/// The tallies of one suite.
#[derive(Default)]
struct Summary {
    confusion: BTreeMap<(String, String), usize>,
    single: (usize, usize),
    pairs: (usize, usize),
    clean: (usize, usize),
    found: usize,
    false_found: usize,
    param_err: Vec<f64>,
    excess: Vec<f64>,
}

fn evaluate(
    truth: Truth,
    label: &str,
    cases: &[(String, Vec<&'static str>, u64)],
) -> Result<Summary, String> {
    let files = stage_files();
    let mut s = Summary::default();
    for (k, (model, ids, seed)) in cases.iter().enumerate() {
        let r = run_case_with(truth, &files, model, ids, *seed).map_err(|e| e.to_string())?;
        eprint!("\r{label}: {}/{} cases", k + 1, cases.len());
        s.found += r.found.len();
        s.false_found += r.false_discoveries;
        let slot = match ids.len() {
            0 => &mut s.clean,
            1 => {
                let got = r
                    .found
                    .first()
                    .map_or("(none)".to_string(), |f| f.0.clone());
                *s.confusion.entry((ids[0].to_string(), got)).or_default() += 1;
                if let Some(e) = r.param_rel_err {
                    s.param_err.push(e);
                }
                s.excess.push(r.excess_reduction);
                &mut s.single
            }
            _ => &mut s.pairs,
        };
        slot.0 += 1;
        slot.1 += r.correct as usize;
        if !r.correct {
            eprintln!(
                "\n  miss ({label}): {model} seed {seed} ({}) hidden {:?} found {:?}",
                r.excitation, r.truth, r.found
            );
        }
    }
    eprintln!();
    Ok(s)
}

/// `sensor_gain`, `sensor_offset`, `sensor_misalignment` share their first 4 letters.
fn abbr(s: &str) -> String {
    if s.starts_with("sensor_") {
        s.split('_')
            .map(|w| &w[..w.len().min(3)])
            .collect::<Vec<_>>()
            .join("_")
    } else {
        s.chars().take(4).collect()
    }
}

fn print_confusion(title: &str, s: &Summary) {
    let mut classes: Vec<String> = EFFECT_IDS.iter().map(|c| c.to_string()).collect();
    for ((h, f), _) in &s.confusion {
        for c in [h, f] {
            if c != "(none)" && !classes.contains(c) {
                classes.push(c.clone());
            }
        }
    }
    let cols: Vec<String> = classes.iter().cloned().chain(["(none)".into()]).collect();
    println!("\nConfusion matrix, {title} (rows: hidden class, columns: first class found; abbreviated: the first 4 letters, or the initials of each word)\n");
    print!("| hidden \\ found |");
    for c in &cols {
        print!(" {} |", abbr(c));
    }
    println!();
    println!("|---|{}", "---|".repeat(cols.len()));
    for row in &classes {
        if !s.confusion.keys().any(|(h, _)| h == row) {
            continue;
        }
        print!("| {row} |");
        for c in &cols {
            match s.confusion.get(&(row.clone(), c.clone())).copied() {
                Some(v) if v > 0 => print!(" {v} |"),
                _ => print!(" . |"),
            }
        }
        println!();
    }
}

fn pct(a: usize, b: usize) -> String {
    format!("{a}/{b} ({:.1} %)", 100.0 * a as f64 / b.max(1) as f64)
}

fn rows(s: &Summary) -> Vec<String> {
    let within = s.param_err.iter().filter(|&&e| e <= 0.10).count();
    let big = s.excess.iter().filter(|&&e| e >= 0.90).count();
    vec![
        pct(s.single.1, s.single.0),
        pct(s.pairs.1, s.pairs.0),
        pct(s.clean.1, s.clean.0),
        format!(
            "{} (median error {:.2} %)",
            pct(within, s.param_err.len()),
            100.0 * median(s.param_err.clone())
        ),
        format!(
            "{} (median {:.1} %)",
            pct(big, s.excess.len()),
            100.0 * median(s.excess.clone())
        ),
        pct(s.false_found, s.found),
    ]
}

/// Run the suites.
pub fn run(a: EvalArgs) -> Result<(), String> {
    let mut done: Vec<(&str, Summary)> = Vec::new();
    if a.truth != TruthArg::Independent {
        let cases = random_cases(a.n, a.seed);
        done.push(("own replay", evaluate(Truth::Replay, "own replay", &cases)?));
    }
    if a.truth != TruthArg::Replay {
        let cases = independent_cases(a.n, a.seed);
        let s = evaluate(Truth::Independent, "independent truth", &cases)?;
        done.push(("independent truth", s));
    }
    let names = [
        "single effect: right cause and component (target >= 95 %)",
        "two effects: both found (target >= 80 %)",
        "clean records: nothing found (target >= 95 %)",
        "parameters within 10 % (target >= 95 %)",
        "held-out excess over the noise floor reduced >= 90 %",
        "false discoveries (causes found that were not hidden)",
    ];
    print!("| measure |");
    for (t, _) in &done {
        print!(" {t} |");
    }
    println!("\n|---|{}", "---|".repeat(done.len()));
    let cols: Vec<Vec<String>> = done.iter().map(|(_, s)| rows(s)).collect();
    for (i, name) in names.iter().enumerate() {
        print!("| {name} |");
        for c in &cols {
            print!(" {} |", c[i]);
        }
        println!();
    }
    for (t, s) in &done {
        print_confusion(t, s);
    }
    Ok(())
}
