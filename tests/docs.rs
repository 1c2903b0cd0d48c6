//! The committed reproduction pages are what `flexstage reproduce <stage> --markdown` prints
//! (`flexstage docs --reproduction` writes them). The DFM, tripod and hexapod tables are
//! compared whole; the planar page without its Tables 7–8, whose eight circle runs simulate
//! minutes of stage time: its other rows are compared with `--no-circles`, in order.

use std::path::Path;
use std::process::Command;

fn committed(stage: &str) -> String {
    let file = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("docs/reproduction")
        .join(format!("{stage}.md"));
    std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()))
}

fn printed(stage: &str, extra: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_flexstage"))
        .args(["reproduce", stage, "--markdown"])
        .args(extra)
        .output()
        .expect("run flexstage reproduce");
    assert!(
        out.status.success(),
        "flexstage reproduce {stage} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("UTF-8 Markdown")
}

fn assert_page_is_printed(stage: &str) {
    assert!(
        committed(stage) == printed(stage, &[]),
        "docs/reproduction/{stage}.md differs from `flexstage reproduce {stage} --markdown`: \
         run `flexstage docs --reproduction`"
    );
}

#[test]
fn dfm_page_is_what_reproduce_prints() {
    assert_page_is_printed("dfm_1dof");
}

#[test]
fn tripod_page_is_what_reproduce_prints() {
    assert_page_is_printed("tripod_3axis");
}

#[test]
fn hexapod_page_is_what_reproduce_prints() {
    assert_page_is_printed("hexapod_6dof");
}

#[test]
fn planar_page_without_the_circle_tables_is_what_reproduce_prints() {
    let circle_row = |l: &&str| l.starts_with("| Table 7 |") || l.starts_with("| Table 8 |");
    let page = committed("planar_3dof");
    let kept: Vec<&str> = page.lines().filter(|l| !circle_row(l)).collect();
    let fast = printed("planar_3dof", &["--no-circles"]);
    let fast: Vec<&str> = fast.lines().collect();
    assert_eq!(
        kept, fast,
        "docs/reproduction/planar_3dof.md: run `flexstage docs --reproduction`"
    );
    // The circle rows are there: 4 metrics × 4 speeds × 2 loops.
    assert_eq!(page.lines().filter(circle_row).count(), 32);
}
