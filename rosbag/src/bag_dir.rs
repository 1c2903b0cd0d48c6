//! Which files of a bag directory are read, from its `metadata.yaml` (checked) or, without
//! one (a recorder killed before it wrote one), every `*.mcap` in split-index order.
//!
//! What metadata.yaml may name is confined to the bag directory: an absolute path, a `..`
//! component or a symlink that leads out is an error, never followed. A file listed twice, a
//! `version` outside 1–9 (rosbag2 up to Jazzy writes ≤ 9; `rosbags` refuses > 9 too), a
//! storage other than `mcap` and message counts that contradict each other inside the file
//! are errors, as in rosbag2 and `rosbags`, which refuse such metadata. Counts that differ from
//! what the files hold are warnings (see `reader`): damage in a file is reported, and what is
//! intact is still read.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Component, Path, PathBuf};

use crate::error::ReadError;

/// Highest metadata.yaml version this reader knows (rosbag2 Jazzy writes 9).
pub const MAX_METADATA_VERSION: u64 = 9;

/// Largest metadata.yaml read [bytes] (ours, with the URDF and params as provenance: ~20 kB).
const MAX_METADATA_BYTES: u64 = 64 << 20;

/// What metadata.yaml says, checked.
#[derive(Debug, Default)]
pub(crate) struct BagMeta {
    /// Files in reading order (inside the bag directory).
    pub files: Vec<PathBuf>,
    /// `custom_data`.
    pub custom: BTreeMap<String, String>,
    /// `files[].message_count` by file.
    pub file_counts: BTreeMap<PathBuf, u64>,
    /// `topics_with_message_count` by topic.
    pub topic_counts: BTreeMap<String, u64>,
}

fn meta_err(meta: &Path, message: String) -> ReadError {
    ReadError::Metadata {
        path: meta.display().to_string(),
        message,
    }
}

fn io(path: &Path, e: impl std::fmt::Display) -> ReadError {
    ReadError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// `rel` joined to `dir`, refused unless it stays inside `dir` (also through symlinks).
pub(crate) fn confined(dir: &Path, rel: &str, meta: &Path) -> Result<PathBuf, ReadError> {
    let p = Path::new(rel);
    let bad = |why: &str| {
        meta_err(
            meta,
            format!("file {rel:?}: {why}; only files inside the bag directory are read"),
        )
    };
    if rel.is_empty() || p.is_absolute() {
        return Err(bad("an absolute or empty path"));
    }
    if p.components()
        .any(|c| !matches!(c, Component::Normal(_) | Component::CurDir))
    {
        return Err(bad("the path leaves the bag directory (`..`)"));
    }
    let full = dir.join(p);
    if let Ok(real) = full.canonicalize() {
        let root = dir.canonicalize().map_err(|e| io(dir, e))?;
        if !real.starts_with(&root) {
            return Err(bad(&format!("a symlink to {}", real.display())));
        }
    }
    Ok(full)
}

fn count(v: &serde_yaml::Value) -> Option<u64> {
    v["message_count"].as_u64()
}

/// metadata.yaml of `dir`, checked; None when there is none.
pub(crate) fn read_metadata(dir: &Path) -> Result<Option<BagMeta>, ReadError> {
    let meta = dir.join("metadata.yaml");
    if !meta.exists() {
        return Ok(None);
    }
    confined(dir, "metadata.yaml", &meta)?;
    let size = std::fs::metadata(&meta).map_err(|e| io(&meta, e))?.len();
    if size > MAX_METADATA_BYTES {
        return Err(meta_err(
            &meta,
            format!(
                "{size} bytes: larger than any metadata.yaml ({MAX_METADATA_BYTES}-byte limit)"
            ),
        ));
    }
    let text = std::fs::read_to_string(&meta).map_err(|e| io(&meta, e))?;
    let v: serde_yaml::Value =
        serde_yaml::from_str(&text).map_err(|e| meta_err(&meta, e.to_string()))?;
    let info = &v["rosbag2_bagfile_information"];
    if !info.is_mapping() {
        return Err(meta_err(
            &meta,
            "no rosbag2_bagfile_information mapping".into(),
        ));
    }
    match info["version"].as_u64() {
        Some(1..=MAX_METADATA_VERSION) => {}
        _ => {
            return Err(meta_err(
                &meta,
                format!(
                    "version {:?} is not a rosbag2 metadata version this reader knows (1–{MAX_METADATA_VERSION})",
                    info["version"]
                ),
            ))
        }
    }
    match info["storage_identifier"].as_str() {
        Some("mcap") => {}
        other => {
            return Err(meta_err(
                &meta,
                format!("storage {other:?} is not supported: only mcap bags are read"),
            ))
        }
    }
    let mut out = BagMeta::default();
    if let Some(m) = info["custom_data"].as_mapping() {
        for (k, v) in m {
            if let (Some(k), Some(v)) = (k.as_str(), v.as_str()) {
                out.custom.insert(k.to_string(), v.to_string());
            }
        }
    }
    let paths = info["relative_file_paths"]
        .as_sequence()
        .ok_or_else(|| meta_err(&meta, "no relative_file_paths list".into()))?;
    let mut seen = BTreeSet::new();
    for p in paths {
        let rel = p.as_str().ok_or_else(|| {
            meta_err(
                &meta,
                format!("relative_file_paths entry {p:?} is not a string"),
            )
        })?;
        let full = confined(dir, rel, &meta)?;
        let key = full.canonicalize().unwrap_or_else(|_| full.clone());
        if !seen.insert(key) {
            return Err(meta_err(&meta, format!("file {rel:?} is listed twice")));
        }
        out.files.push(full);
    }
    let total = count(info);
    let mut by_topic = None;
    if let Some(ts) = info["topics_with_message_count"].as_sequence() {
        let mut sum = 0u64;
        for t in ts {
            let name = t["topic_metadata"]["name"].as_str().unwrap_or_default();
            let n = count(t).unwrap_or(0);
            sum = sum.saturating_add(n);
            let e = out.topic_counts.entry(name.to_string()).or_insert(0);
            *e = e.saturating_add(n);
        }
        by_topic = Some(sum);
    }
    let mut by_file = None;
    if let Some(fs) = info["files"].as_sequence() {
        let mut sum = 0u64;
        for f in fs {
            let rel = f["path"].as_str().unwrap_or_default();
            let full = confined(dir, rel, &meta)?;
            let n = count(f).unwrap_or(0);
            sum = sum.saturating_add(n);
            if out.file_counts.insert(full, n).is_some() {
                return Err(meta_err(&meta, format!("files: {rel:?} is listed twice")));
            }
        }
        by_file = Some(sum);
    }
    if let Some(total) = total {
        for (what, sum) in [("its topics", by_topic), ("its files", by_file)] {
            if let Some(s) = sum.filter(|&s| s != total) {
                return Err(meta_err(
                    &meta,
                    format!("message_count {total} but {what} add up to {s} (inconsistent counts)"),
                ));
            }
        }
    }
    Ok(Some(out))
}

/// Split index of `name_<N>.mcap` (files without one sort first, by name).
fn split_index(p: &Path) -> (u64, String) {
    let stem = p.file_stem().and_then(|s| s.to_str()).unwrap_or("");
    let n = stem
        .rsplit('_')
        .next()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    (n, stem.to_string())
}

/// Every `*.mcap` of `dir` in split-index order (each confined to `dir`).
pub(crate) fn every_mcap(dir: &Path) -> Result<Vec<PathBuf>, ReadError> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| io(dir, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "mcap"))
        .collect();
    files.sort_by_key(|p| split_index(p));
    for f in &files {
        let name = f.file_name().and_then(|n| n.to_str()).unwrap_or_default();
        confined(dir, name, f)?;
    }
    if files.is_empty() {
        return Err(io(dir, "no .mcap file in the bag directory"));
    }
    Ok(files)
}
