//! The run's provenance stored in the bag (every file's metadata record and metadata.yaml's
//! `custom_data`): URDF, params, seed, git revision, stage, note.

use std::collections::BTreeMap;

use super::RecorderParams;
use crate::shell::Shell;
use crate::NodeError;

fn read_provenance_file(key: &str, path: &str) -> Result<String, NodeError> {
    std::fs::read_to_string(path)
        .map_err(|e| NodeError::Params(format!("recorder {key} {path}: cannot read: {e}")))
}

/// URDF, params, seed, git revision, stage, note: stored in every file and in metadata.yaml.
pub(super) fn provenance(
    sh: &Shell,
    p: &RecorderParams,
) -> Result<BTreeMap<String, String>, NodeError> {
    let mut m = BTreeMap::new();
    if !p.urdf_file.is_empty() {
        m.insert(
            "urdf".into(),
            read_provenance_file("urdf_file", &p.urdf_file)?,
        );
    }
    if !p.params_file.is_empty() {
        m.insert(
            "params".into(),
            read_provenance_file("params_file", &p.params_file)?,
        );
    }
    if p.seed >= 0 {
        m.insert("seed".into(), p.seed.to_string());
    }
    let rev = std::env::var("FLEXSTAGE_GIT_REV")
        .ok()
        .or(option_env!("FLEXSTAGE_GIT_REV").map(String::from))
        .unwrap_or_else(|| "unknown".into());
    m.insert("git_revision".into(), rev);
    m.insert(
        "stage".into(),
        sh.namespace.trim_start_matches('/').to_string(),
    );
    m.insert(
        "recorder".into(),
        "flexstage recorder node (DDS, raw CDR)".into(),
    );
    if !p.note.is_empty() {
        m.insert("run".into(), p.note.clone());
    }
    Ok(m)
}
