//! docs/nodes.md and the node sources agree with the topic tables of `interface.rs`: the
//! committed reference is what the generator writes, every publisher and subscription a node
//! declares (topic, type, QoS, direction) is in its stage's table and vice versa, and each
//! table lists the nodes the launcher starts.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use flexstage_nodes::interface::{Qos, StageInterface, EVERY_NODE, STAGES, USER};
use flexstage_nodes::{interface_doc, launch};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

#[test]
fn docs_nodes_md_is_the_generated_reference() {
    let file = root().join("docs/nodes.md");
    let committed = std::fs::read_to_string(&file).expect("docs/nodes.md");
    assert!(
        committed == interface_doc::markdown(),
        "{} differs from the generated reference: run `flexstage docs --nodes`",
        file.display()
    );
}

/// (role, topic, Rust type, QoS constructor, "pub" | "sub").
type Endpoint = (String, String, String, String, &'static str);

/// Endpoints a source file declares with `publisher::<T>("topic", &qos())` or
/// `subscription::<T>(…)`, whatever rustfmt did to the whitespace.
fn declared(role: &str, file: &Path) -> Vec<Endpoint> {
    let text: String = std::fs::read_to_string(file)
        .unwrap_or_else(|e| panic!("{}: {e}", file.display()))
        .chars()
        .filter(|c| !c.is_whitespace())
        .collect();
    let mut out = Vec::new();
    for (marker, dir) in [(".publisher::<", "pub"), (".subscription::<", "sub")] {
        for (at, _) in text.match_indices(marker) {
            let rest = &text[at + marker.len()..];
            let (ty, rest) = rest.split_once(">(\"").expect("type then topic literal");
            let (topic, rest) = rest.split_once("\",&").expect("topic then QoS");
            let (qos, _) = rest.split_once("()").expect("QoS constructor");
            out.push((role.into(), topic.into(), ty.into(), qos.into(), dir));
        }
    }
    out
}

fn stage_dir(stage: &str) -> &'static str {
    match stage {
        "planar_3dof" => "planar",
        "dfm_1dof" => "dfm",
        "tripod_3axis" => "tripod",
        "hexapod_6dof" => "hexapod",
        other => panic!("no source folder for {other}"),
    }
}

fn from_sources(s: &StageInterface) -> BTreeSet<Endpoint> {
    let src = root().join("nodes/src");
    let mut all = BTreeSet::new();
    for role in s.nodes {
        // The trajectory node is one file for every stage.
        let file = if *role == "trajectory" {
            src.join("trajectory.rs")
        } else {
            src.join(stage_dir(s.stage)).join(format!("{role}.rs"))
        };
        all.extend(declared(role, &file));
    }
    all
}

fn qos_name(q: Qos) -> String {
    q.constructor().into()
}

/// The table's endpoints between nodes of the set (the shell declares /diagnostics for every
/// node; user ends are not in the sources).
fn from_table(s: &StageInterface) -> BTreeSet<Endpoint> {
    let mut all = BTreeSet::new();
    for t in s.topics.iter().filter(|t| t.name != "/diagnostics") {
        for (ends, dir) in [(t.publishers, "pub"), (t.subscribers, "sub")] {
            for role in ends.iter().filter(|r| **r != USER && **r != EVERY_NODE) {
                all.insert((
                    role.to_string(),
                    t.name.to_string(),
                    t.ty.name.to_string(),
                    qos_name(t.qos),
                    dir,
                ));
            }
        }
    }
    all
}

#[test]
fn node_sources_declare_exactly_the_tables_endpoints() {
    for s in &STAGES {
        let src = from_sources(s);
        let table = from_table(s);
        let missing: Vec<_> = table.difference(&src).collect();
        let extra: Vec<_> = src.difference(&table).collect();
        assert!(
            missing.is_empty() && extra.is_empty(),
            "{}: in the table but not declared by a node: {missing:?}; declared but not in the table: {extra:?}",
            s.stage
        );
        assert!(
            src.len() >= 2 * s.nodes.len() - 2,
            "{}: parsed only {src:?}",
            s.stage
        );
    }
}

#[test]
fn each_table_lists_the_nodes_the_launcher_starts() {
    for s in &STAGES {
        let launched: Vec<&str> = launch::stage_nodes(s.stage)
            .unwrap()
            .into_iter()
            .map(|(n, _)| n)
            .collect();
        assert_eq!(launched, s.nodes, "{}", s.stage);
    }
}
