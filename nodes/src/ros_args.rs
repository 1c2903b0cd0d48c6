//! ROS 2 command-line arguments, which ros2-client does not parse (docs/design.md, pitfalls):
//! `--ros-args … [--]` blocks with `-p/--param name:=value`, `-r/--remap from:=to` (including
//! `__ns:=` and `__node:=`/`__name:=`), `--params-file FILE`, `--log-level [name:=]LEVEL`,
//! `-e/--enclave X` (accepted, unused). Everything outside the blocks is the node's own.

use thiserror::Error;

/// Errors in the command line; each names the offending argument.
#[derive(Debug, Error, PartialEq)]
pub enum ArgsError {
    /// A flag without its value.
    #[error("ROS argument {0} needs a value")]
    MissingValue(String),
    /// A `name:=value` rule without `:=`.
    #[error("ROS argument {flag} {value:?}: expected name:=value")]
    BadRule { flag: String, value: String },
    /// An unknown flag inside --ros-args.
    #[error("unknown ROS argument {0:?} inside --ros-args")]
    Unknown(String),
}

/// The parsed ROS arguments.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RosArgs {
    /// `-r __node:=` override.
    pub node_name: Option<String>,
    /// `-r __ns:=` override.
    pub namespace: Option<String>,
    /// Topic remaps (from, to) in order.
    pub remaps: Vec<(String, String)>,
    /// `-p name:=value` in order (value as YAML text).
    pub params: Vec<(String, String)>,
    /// `--params-file` paths in order.
    pub params_files: Vec<String>,
    /// `--log-level`.
    pub log_level: Option<String>,
    /// Arguments outside `--ros-args` blocks (after the program name).
    pub other: Vec<String>,
}

fn rule(flag: &str, v: &str) -> Result<(String, String), ArgsError> {
    v.split_once(":=")
        .map(|(a, b)| (a.to_string(), b.to_string()))
        .filter(|(a, _)| !a.is_empty())
        .ok_or_else(|| ArgsError::BadRule {
            flag: flag.into(),
            value: v.into(),
        })
}

/// Parse the arguments after the program name.
pub fn parse<S: AsRef<str>>(args: &[S]) -> Result<RosArgs, ArgsError> {
    let mut out = RosArgs::default();
    let mut i = 0;
    let mut in_ros = false;
    let next = |i: &mut usize, flag: &str| -> Result<String, ArgsError> {
        *i += 1;
        args.get(*i)
            .map(|s| s.as_ref().to_string())
            .ok_or_else(|| ArgsError::MissingValue(flag.into()))
    };
    while i < args.len() {
        let a = args[i].as_ref();
        if a == "--ros-args" {
            in_ros = true;
        } else if in_ros && a == "--" {
            in_ros = false;
        } else if in_ros {
            match a {
                "-p" | "--param" => {
                    let v = next(&mut i, a)?;
                    out.params.push(rule(a, &v)?);
                }
                "-r" | "--remap" => {
                    let v = next(&mut i, a)?;
                    let (from, to) = rule(a, &v)?;
                    match from.as_str() {
                        "__ns" => out.namespace = Some(to),
                        "__node" | "__name" => out.node_name = Some(to),
                        _ => out.remaps.push((from, to)),
                    }
                }
                "--params-file" => out.params_files.push(next(&mut i, a)?),
                "--log-level" => out.log_level = Some(next(&mut i, a)?),
                "-e" | "--enclave" => {
                    next(&mut i, a)?;
                }
                "--disable-rosout-logs"
                | "--disable-stdout-logs"
                | "--enable-rosout-logs"
                | "--enable-stdout-logs" => {}
                _ => return Err(ArgsError::Unknown(a.into())),
            }
        } else {
            out.other.push(a.to_string());
        }
        i += 1;
    }
    Ok(out)
}

impl RosArgs {
    /// Resolve a topic name against namespace `ns`, then apply the remaps (matched on the
    /// name as written or as resolved). Relative names get the namespace; `~/x` the node name.
    pub fn resolve(&self, ns: &str, node: &str, name: &str) -> String {
        let ns = ns.trim_end_matches('/');
        let full = if let Some(rest) = name.strip_prefix("~/") {
            format!("{ns}/{node}/{rest}")
        } else if name.starts_with('/') {
            name.to_string()
        } else {
            format!("{ns}/{name}")
        };
        for (from, to) in &self.remaps {
            if from == name || *from == full {
                return if to.starts_with('/') {
                    to.clone()
                } else {
                    format!("{ns}/{to}")
                };
            }
        }
        full
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_ros2_run_forms() {
        let a = parse(&[
            "--mode",
            "semi",
            "--ros-args",
            "-p",
            "kp:=1.5",
            "--param",
            "name:=x",
            "-r",
            "__ns:=/stage2",
            "-r",
            "__node:=ctl",
            "-r",
            "setpoint:=/other/sp",
            "--params-file",
            "p.yaml",
            "--log-level",
            "debug",
            "--",
            "tail",
        ])
        .unwrap();
        assert_eq!(
            a.params,
            vec![("kp".into(), "1.5".into()), ("name".into(), "x".into())]
        );
        assert_eq!(a.namespace.as_deref(), Some("/stage2"));
        assert_eq!(a.node_name.as_deref(), Some("ctl"));
        assert_eq!(a.params_files, vec!["p.yaml"]);
        assert_eq!(a.log_level.as_deref(), Some("debug"));
        assert_eq!(a.other, vec!["--mode", "semi", "tail"]);
        assert_eq!(a.resolve("/stage2", "ctl", "setpoint"), "/other/sp");
        assert_eq!(a.resolve("/stage2", "ctl", "pose"), "/stage2/pose");
        assert_eq!(a.resolve("/stage2", "ctl", "/diagnostics"), "/diagnostics");
        assert_eq!(a.resolve("/stage2", "ctl", "~/state"), "/stage2/ctl/state");
    }

    #[test]
    fn malformed_arguments_name_the_flag() {
        assert_eq!(
            parse(&["--ros-args", "-p"]).unwrap_err(),
            ArgsError::MissingValue("-p".into())
        );
        assert!(parse(&["--ros-args", "-p", "kp=1"])
            .unwrap_err()
            .to_string()
            .contains("kp=1"));
        assert!(parse(&["--ros-args", "--bogus"])
            .unwrap_err()
            .to_string()
            .contains("--bogus"));
    }
}
