//! `flexstage analyse <bag> [--plots DIR]`: the papers' metrics of a recorded run (circle,
//! steps, scans; flexstage-analyse) and, with `--plots`, its figures as SVG + PNG.

use std::path::PathBuf;

use flexstage_analyse::{analyse_bag, figures::write_figures, report::to_text, Options};
use flexstage_rosbag::read_bag;

/// `flexstage analyse`.
#[derive(clap::Args)]
pub struct AnalyseArgs {
    /// Bag directory or .mcap file.
    bag: PathBuf,
    /// Write the figures (SVG and PNG) into this directory.
    #[arg(long)]
    plots: Option<PathBuf>,
    /// Homing averaging window at each end of the circle [s].
    #[arg(long, default_value_t = 5.0)]
    homing_window: f64,
    /// Step settling band as a fraction of the step [-].
    #[arg(long, default_value_t = 0.02)]
    settle_fraction: f64,
    /// Step settling band floor [m or rad].
    #[arg(long, default_value_t = 0.0)]
    settle_window: f64,
    /// Scan start-up time skipped, rounded up to whole periods [s].
    #[arg(long, default_value_t = 3.0)]
    scan_settle: f64,
    /// Scan periods evaluated (default: all whole periods after the start-up).
    #[arg(long)]
    scan_periods: Option<usize>,
}

/// Run `analyse`.
pub fn run(a: AnalyseArgs) -> Result<(), String> {
    for (name, v) in [
        ("--homing-window", a.homing_window),
        ("--settle-fraction", a.settle_fraction),
        ("--scan-settle", a.scan_settle),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(format!("{name} {v} must be finite and ≥ 0"));
        }
    }
    let bag = read_bag(&a.bag).map_err(|e| e.to_string())?;
    let mut opts = Options::default();
    opts.circle.homing_window_s = a.homing_window;
    opts.steps.window_fraction = a.settle_fraction;
    opts.steps.window_abs = a.settle_window;
    opts.scan.settle_s = a.scan_settle;
    opts.scan.measure_periods = a.scan_periods;
    let n: u64 = bag.topics.iter().map(|t| t.count).sum();
    println!(
        "flexstage analyse: {} ({} messages on {} topics, {:.3} s)",
        bag.path.display(),
        n,
        bag.topics.len(),
        bag.duration_s()
    );
    for w in &bag.warnings {
        println!("warning: {w}");
    }
    let analysis = analyse_bag(&bag, &opts).map_err(|e| e.to_string())?;
    print!("{}", to_text(&analysis));
    if let Some(dir) = &a.plots {
        let files = write_figures(&analysis, dir).map_err(|e| e.to_string())?;
        println!("plots: {} files in {}", files.len(), dir.display());
        for f in files {
            println!("  {}", f.display());
        }
    }
    Ok(())
}
