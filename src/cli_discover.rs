//! `flexstage discover --stage <id | params file> --data <file.csv | bag> [--train 0..0.6]
//! [--report DIR] [--json out.json] [--write-params extended.yaml] [--validate other.csv]`:
//! what the model gets wrong in measured data, the named causes, the extended model and the
//! gain (issue 8), and how both models replay a second record.

use std::io::Write;
use std::path::{Path, PathBuf};

use flexstage_core::discovery::markdown::render;
use flexstage_core::discovery::model::ReplayModel;
use flexstage_core::discovery::node_bag::to_model_channels;
use flexstage_core::discovery::nominal::{build, StageFiles, MODEL_IDS};
use flexstage_core::discovery::select::{discover, Options};
use flexstage_core::discovery::{csv, report::DiscoveryReport};
use flexstage_core::timeseries::TimeSeries;

/// The URDF/params texts the nominal models are built from (the stage descriptors').
pub fn stage_files() -> StageFiles<'static> {
    StageFiles::embedded()
}

/// `flexstage discover`.
#[derive(clap::Args)]
pub struct DiscoverArgs {
    /// Model: a stage or actuator id (planar_3dof, dfm_1dof, tripod_3axis, hexapod_6dof, ppca,
    /// apa, hydraulic_leg, vcm) or a discovery params file (e.g. one --write-params wrote).
    #[arg(long)]
    stage: String,
    /// Measured data: a CSV (time[s], cmd:<actuator>[unit], meas:<sensor>[unit], aux:<name>[unit]).
    #[arg(long)]
    data: PathBuf,
    /// Training part as fractions of the duration, `a..b`; the rest is held out.
    #[arg(long, default_value = "0..0.6")]
    train: String,
    /// Write discovery.md, discovery.json and the figures (overlay, residual,
    /// residual_diagnostics, residual_spectrum; PNG + SVG) into this directory.
    #[arg(long)]
    report: Option<PathBuf>,
    /// Write the JSON report here.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Write the extended model (nominal + accepted effects) as a discovery params file.
    #[arg(long)]
    write_params: Option<PathBuf>,
    /// Replay the nominal and the extended model on this second record (CSV or bag) and print
    /// the residual RMS before → after (cross-validation).
    #[arg(long)]
    validate: Option<PathBuf>,
}

fn parse_range(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = s
        .split_once("..")
        .ok_or_else(|| format!("--train {s}: expected a..b, e.g. 0..0.6"))?;
    let p = |x: &str| {
        x.trim()
            .parse::<f64>()
            .map_err(|_| format!("--train {s}: \"{x}\" is not a number"))
    };
    Ok((p(a)?, p(b)?))
}

/// The model of `--stage`.
pub fn load_model(stage: &str) -> Result<ReplayModel, String> {
    if MODEL_IDS.contains(&stage) {
        return build(stage, &stage_files()).map_err(|e| e.to_string());
    }
    if !Path::new(stage).is_file() {
        return Err(format!(
            "--stage {}: not a model id ({}) and not a readable file",
            csv::quote(stage),
            MODEL_IDS.join(", ")
        ));
    }
    let text = read_text(Path::new(stage), "--stage")?;
    let model = ReplayModel::from_yaml(&text, stage).map_err(|e| e.to_string())?;
    if !MODEL_IDS.contains(&model.id.as_str()) {
        eprintln!(
            "discover: note: model id {} is not a built-in model ({}): replaying it as the file describes it",
            csv::quote(&model.id),
            MODEL_IDS.join(", ")
        );
    }
    Ok(model)
}

/// The series of `--data`: a CSV (docs/discovery.md format), or a bag (rosbag2 directory or `.mcap`)
/// converted by `flexstage_analyse::bag_to_series` (actuator_command → `cmd:<actuator>`,
/// sensors → `meas:<sensor>`, …) and put onto `model`'s channels where the node suite names
/// them differently (`discovery::node_bag`), its warnings and notes on stderr.
pub fn load_data(path: &Path, model: &ReplayModel) -> Result<TimeSeries, String> {
    let is_csv = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    if !is_csv {
        let bag = flexstage_rosbag::read_bag(path)
            .map_err(|e| format!("--data {}: {e}", path.display()))?;
        let bs = flexstage_analyse::bag_to_series(&bag)
            .map_err(|e| format!("--data {}: {e}", path.display()))?;
        for w in bag.warnings.iter().chain(&bs.warnings) {
            eprintln!("discover: warning: {}: {w}", path.display());
        }
        let (series, notes) = to_model_channels(&bs.series, model);
        for n in &notes {
            eprintln!("discover: note: {}: {n}", path.display());
        }
        return Ok(series);
    }
    let text = read_text(path, "--data")?;
    csv::parse(&text, &path.display().to_string()).map_err(|e| e.to_string())
}

/// Largest CSV or model file `discover` reads [bytes] (1e7 samples × 4 columns as text).
const MAX_TEXT_BYTES: u64 = 1 << 30;

/// The text of a file given on the command line, refused with a clear error (never echoed)
/// when it is larger than [`MAX_TEXT_BYTES`], not UTF-8, or has NUL bytes in its first 64 KiB.
fn read_text(path: &Path, flag: &str) -> Result<String, String> {
    use std::io::Read;
    let place = || format!("{flag} {}", path.display());
    let mut f = std::fs::File::open(path).map_err(|e| format!("{}: {e}", place()))?;
    let len = f.metadata().map_err(|e| format!("{}: {e}", place()))?.len();
    if len > MAX_TEXT_BYTES {
        return Err(format!(
            "{}: {len} bytes; discover reads text files up to {MAX_TEXT_BYTES} bytes",
            place()
        ));
    }
    let mut head = vec![0u8; 65536.min(len as usize)];
    f.read_exact(&mut head)
        .map_err(|e| format!("{}: {e}", place()))?;
    if head.contains(&0) {
        return Err(format!("{}: not a text file (NUL bytes)", place()));
    }
    let mut bytes = head;
    f.read_to_end(&mut bytes)
        .map_err(|e| format!("{}: {e}", place()))?;
    String::from_utf8(bytes).map_err(|e| {
        format!(
            "{}: not UTF-8 text (invalid byte at offset {})",
            place(),
            e.utf8_error().valid_up_to()
        )
    })
}

fn write(path: &Path, text: &str) -> Result<(), String> {
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}

/// Print a one-line summary per cause.
pub fn print_summary(r: &DiscoveryReport) {
    println!(
        "flexstage discover: model {}: discrepancy detected: {}; held-out RMS {:.4e} → {:.4e} (noise floor {:.4e})",
        r.model,
        r.discrepancy_detected,
        r.residual_before.heldout_rms,
        r.residual_after.heldout_rms,
        r.residual_before.noise_floor_rms
    );
    for c in &r.causes {
        let params: Vec<String> = c
            .parameters
            .iter()
            .map(|(k, e)| {
                format!(
                    "{k} = {:.4e} [{:.4e}, {:.4e}]",
                    e.value, e.ci95[0], e.ci95[1]
                )
            })
            .collect();
        println!(
            "  {} at {}{}: {}; held-out RMS {:.4e} → {:.4e}",
            c.id,
            c.component,
            c.attribution
                .as_ref()
                .map(|a| format!(" ({a})"))
                .unwrap_or_default(),
            params.join(", "),
            c.gain.heldout_rms_before,
            c.gain.heldout_rms_after
        );
    }
}

/// Run `discover`.
pub fn run(a: DiscoverArgs) -> Result<(), String> {
    let model = load_model(&a.stage)?;
    let ts = load_data(&a.data, &model)?;
    let opts = Options {
        train: parse_range(&a.train)?,
        ..Options::default()
    };
    let long = ts.len() * model.sensors.len() > 200_000;
    let mut bar = |done: usize, total: usize| {
        if long {
            let w = (30 * done / total.max(1)).min(30);
            eprint!(
                "\r[{}{}] {done}/{total} candidates",
                "#".repeat(w),
                " ".repeat(30 - w)
            );
            let _ = std::io::stderr().flush();
        }
    };
    let out = discover(&model, &ts, &opts, &mut bar).map_err(|e| e.to_string())?;
    if long {
        eprintln!();
    }
    for w in &out.report.warnings {
        eprintln!("discover: warning: {w}");
    }
    for n in out.report.noise.iter().filter_map(|n| n.finding.as_ref()) {
        eprintln!("discover: finding: {n}");
    }
    print_summary(&out.report);
    let json = serde_json::to_string_pretty(&out.report).map_err(|e| e.to_string())?;
    if let Some(dir) = &a.report {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        if long {
            // Two more replays and seven charts: about a second on 1e6 samples.
            eprintln!("discover: drawing the figures into {}", dir.display());
        }
        let figures =
            crate::cli_discover_plots::write_figures(&model, &out.extended, &ts, opts.train, dir)?;
        write(
            &dir.join("discovery.md"),
            &render(&out.report, &model.description, &figures),
        )?;
        write(&dir.join("discovery.json"), &json)?;
    }
    if let Some(p) = &a.json {
        write(p, &json)?;
    }
    if let Some(p) = &a.write_params {
        write(p, &out.extended.to_yaml())?;
    }
    if let Some(p) = &a.validate {
        crate::cli_discover_validate::run(&model, &out.extended, p)?;
    }
    Ok(())
}
