//! `flexstage docs`: writes the generated reference pages, so they cannot drift from the code.
//! docs/nodes.md comes from the node sets' topic tables (flexstage_nodes::interface_doc);
//! docs/reproduction/<stage>.md is exactly what `flexstage reproduce <stage> --markdown` prints.
//! Tests compare the committed pages with both (nodes/tests/interface_doc.rs, tests/docs.rs).

use std::path::{Path, PathBuf};

use flexstage_analyse::tables::to_markdown;
use flexstage_core::stages::STAGES;

#[derive(clap::Args)]
pub struct DocsArgs {
    /// Write DIR/nodes.md, the node and topic reference (without flags: every page).
    #[arg(long)]
    nodes: bool,
    /// Write DIR/reproduction/<stage>.md for every stage (runs the planar circles, ≈ a minute).
    #[arg(long)]
    reproduction: bool,
    /// The docs folder.
    #[arg(long, default_value = "docs")]
    dir: PathBuf,
}

fn write(path: &Path, text: &str) -> Result<(), String> {
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
    }
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    eprintln!("wrote {}", path.display());
    Ok(())
}

pub fn run(a: &DocsArgs) -> Result<(), String> {
    let all = !a.nodes && !a.reproduction;
    if a.nodes || all {
        write(
            &a.dir.join("nodes.md"),
            &flexstage_nodes::interface_doc::markdown(),
        )?;
    }
    if a.reproduction || all {
        for stage in STAGES {
            let rows = crate::reproduce(stage.id, true)?;
            let file = a.dir.join("reproduction").join(format!("{}.md", stage.id));
            write(&file, &to_markdown(&rows))?;
        }
    }
    Ok(())
}
