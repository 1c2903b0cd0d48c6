//! `flexstage bag info <bag>`: what a bag holds — files, compression, topics with types,
//! counts and rates, duration, provenance — and what could not be read.

use std::path::PathBuf;

use std::fmt::Write as _;
use std::io::Write as _;

use flexstage_rosbag::read_bag;

/// Write `text` to stdout; a reader that closed the pipe early is not an error.
fn print_out(text: &str) -> Result<(), String> {
    match std::io::stdout().lock().write_all(text.as_bytes()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(format!("stdout: {e}")),
        _ => Ok(()),
    }
}

/// `flexstage bag …`.
#[derive(clap::Args)]
pub struct BagArgs {
    #[command(subcommand)]
    cmd: BagCmd,
}

#[derive(clap::Subcommand)]
enum BagCmd {
    /// Topics, types, counts, duration, rate, files, compression and provenance of a bag
    /// (rosbag2 directory or .mcap file).
    Info {
        /// Bag directory or .mcap file.
        bag: PathBuf,
    },
    /// Rebuild a bag directory's index (as `ros2 bag reindex`): every .mcap without a footer
    /// (recorder killed) or with damaged bytes is rewritten with a summary and footer (a
    /// damaged original is kept as <file>.orig), and metadata.yaml is written from the files.
    Reindex {
        /// Bag directory.
        bag: PathBuf,
    },
}

/// Run `bag …`.
pub fn run(a: BagArgs) -> Result<(), String> {
    match a.cmd {
        BagCmd::Info { bag } => info(&bag),
        BagCmd::Reindex { bag } => reindex(&bag),
    }
}

fn reindex(path: &std::path::Path) -> Result<(), String> {
    if !path.is_dir() {
        return Err(format!("{}: not a bag directory", path.display()));
    }
    let files = flexstage_rosbag::reindex(path).map_err(|e| e.to_string())?;
    let mut o = String::new();
    for f in &files {
        let what = match (&f.original_kept, f.rewritten) {
            (Some(o), _) => format!("rewritten (damaged original kept as {})", o.display()),
            (None, true) => "rewritten with summary and footer".into(),
            (None, false) => "complete, kept as it was".into(),
        };
        let _ = writeln!(o, "{}: {} messages, {what}", f.path.display(), f.messages);
        for w in &f.warnings {
            let _ = writeln!(o, "  warning: {w}");
        }
    }
    let _ = writeln!(
        o,
        "{}: metadata.yaml rewritten",
        path.join("metadata.yaml").display()
    );
    print_out(&o)
}

fn info(path: &std::path::Path) -> Result<(), String> {
    let bag = read_bag(path).map_err(|e| e.to_string())?;
    // Built whole, then written once: a closed pipe (`| head`) ends the output, not a panic.
    let mut o = String::new();
    let total: u64 = bag.topics.iter().map(|t| t.count).sum();
    let skipped: u64 = bag.topics.iter().map(|t| t.skipped).sum();
    let start = bag.messages.first().map_or(0, |m| m.log_time_ns);
    let _ = writeln!(o, "bag:       {}", bag.path.display());
    let _ = writeln!(
        o,
        "duration:  {:.3} s from {:.9} s (log time)",
        bag.duration_s(),
        start as f64 * 1e-9
    );
    let _ = writeln!(o, "messages:  {total} decoded, {skipped} skipped");
    let _ = writeln!(o, "files:");
    for f in &bag.files {
        let comp: Vec<&str> = f
            .compression
            .iter()
            .map(|c| if c.is_empty() { "none" } else { c.as_str() })
            .collect();
        let _ = writeln!(
            o,
            "  {}  {:.3} MB, profile {:?}, {} messages in {} chunks, compression {}, {}",
            f.path.display(),
            f.bytes as f64 / 1e6,
            f.profile,
            f.messages,
            f.chunks,
            if comp.is_empty() {
                "-".into()
            } else {
                comp.join("+")
            },
            if f.complete {
                "complete"
            } else {
                "NOT closed (no footer)"
            }
        );
    }
    let _ = writeln!(o, "topics:");
    let w = bag.topics.iter().map(|t| t.name.len()).max().unwrap_or(5);
    let wt = bag
        .topics
        .iter()
        .map(|t| t.type_name.len())
        .max()
        .unwrap_or(4);
    let _ = writeln!(
        o,
        "  {:w$}  {:wt$}  {:>8}  {:>7}  {:>10}",
        "topic", "type", "count", "skipped", "rate [Hz]"
    );
    for t in &bag.topics {
        let n = t.count + t.skipped;
        let rate = match (t.first_ns, t.last_ns) {
            (Some(a), Some(b)) if b > a && n > 1 => {
                format!("{:.2}", (n - 1) as f64 / ((b - a) as f64 * 1e-9))
            }
            _ => "-".into(),
        };
        let _ = writeln!(
            o,
            "  {:w$}  {:wt$}  {:>8}  {:>7}  {:>10}",
            t.name, t.type_name, t.count, t.skipped, rate
        );
    }
    if !bag.provenance.is_empty() {
        let _ = writeln!(o, "provenance:");
        for (k, v) in &bag.provenance {
            if v.contains('\n') || v.len() > 100 {
                let _ = writeln!(o, "  {k}: ({} lines, {} bytes)", v.lines().count(), v.len());
            } else {
                let _ = writeln!(o, "  {k}: {v}");
            }
        }
    }
    for w in &bag.warnings {
        let _ = writeln!(o, "warning: {w}");
    }
    print_out(&o)
}
