//! `metadata.yaml` of a rosbag2 directory (version 6: `files` with per-file start, duration and
//! count, `custom_data` for our provenance and drop counts).

use std::collections::BTreeMap;

use crate::file::FileStats;

/// One topic as metadata.yaml lists it.
pub(crate) struct TopicMeta<'a> {
    pub name: &'a str,
    pub type_name: &'a str,
    pub qos: &'a str,
    pub count: u64,
}

fn yaml_scalar(v: &str, indent: &str) -> String {
    serde_yaml::to_string(v)
        .unwrap_or_default()
        .trim_end()
        .replace('\n', &format!("\n{indent}"))
}

/// `v` as a one-line YAML scalar: plain where serde_yaml writes it on one line, else
/// double-quoted with escapes. Names come from DDS discovery (any participant), so a newline in
/// one must not start a key of its own in metadata.yaml.
fn yaml_inline(v: &str) -> String {
    let plain = serde_yaml::to_string(v).unwrap_or_default();
    let plain = plain.trim_end();
    if !plain.contains('\n') && !plain.is_empty() {
        return plain.to_string();
    }
    let mut q = String::with_capacity(v.len() + 2);
    q.push('"');
    for c in v.chars() {
        match c {
            '"' => q.push_str("\\\""),
            '\\' => q.push_str("\\\\"),
            '\n' => q.push_str("\\n"),
            '\r' => q.push_str("\\r"),
            '\t' => q.push_str("\\t"),
            c if c.is_control() => q.push_str(&format!("\\u{:04x}", c as u32)),
            c => q.push(c),
        }
    }
    q.push('"');
    q
}

fn time_block(indent: &str, first: Option<u64>, last: u64) -> String {
    let start = first.unwrap_or(0);
    let duration = last.saturating_sub(start);
    format!(
        "{indent}starting_time:\n{indent}  nanoseconds_since_epoch: {start}\n{indent}duration:\n{indent}  nanoseconds: {duration}\n"
    )
}

/// The text of metadata.yaml.
pub(crate) fn metadata_yaml(
    topics: &[TopicMeta],
    files: &[FileStats],
    custom: &BTreeMap<String, String>,
) -> String {
    let first = files.iter().filter_map(|f| f.first_ns).min();
    let last = files.iter().map(|f| f.last_ns).max().unwrap_or(0);
    let total: u64 = files.iter().map(|f| f.count).sum();
    let mut y =
        String::from("rosbag2_bagfile_information:\n  version: 6\n  storage_identifier: mcap\n");
    y += &time_block("  ", first, last);
    y += &format!("  message_count: {total}\n  topics_with_message_count:\n");
    for t in topics {
        y += &format!(
            "    - topic_metadata:\n        name: {}\n        type: {}\n        serialization_format: cdr\n        offered_qos_profiles: {}\n      message_count: {}\n",
            yaml_inline(t.name),
            yaml_inline(t.type_name),
            yaml_scalar(t.qos, "        "),
            t.count
        );
    }
    y += "  compression_format: \"\"\n  compression_mode: \"\"\n  relative_file_paths:\n";
    for f in files {
        y += &format!("    - {}\n", f.name);
    }
    y += "  files:\n";
    for f in files {
        y += &format!("    - path: {}\n", f.name);
        y += &time_block("      ", f.first_ns, f.last_ns);
        y += &format!("      message_count: {}\n", f.count);
    }
    y += "  custom_data:\n";
    for (k, v) in custom {
        y += &format!("    {}: {}\n", yaml_inline(k), yaml_scalar(v, "      "));
    }
    y
}
