//! ROS 2 command-line arguments, which ros2-client does not parse (docs/design.md, pitfalls):
//! `--ros-args … [--]` blocks with `-p/--param name:=value`, `-r/--remap from:=to` (including
//! `__ns:=` and `__node:=`/`__name:=`), `--params-file FILE`, `--log-level [name:=]LEVEL`,
//! `-e/--enclave X` (accepted, unused). Everything outside the blocks is the node's own.
//!
//! As in rcl, a `-p` or `-r` rule may name the node it is for: `controller:kp:=0.8`,
//! `controller:__node:=ctl`, `controller:setpoint:=/other/sp`; [`RosArgs::for_node`] keeps the
//! rules of one node (matched on its default name) and the unqualified ones.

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
    /// Rules that name a node: (node, `-p` or `-r`, from, to), in order.
    pub qualified: Vec<Qualified>,
    /// `--launch-param name:=value` (outside `--ros-args`): a launcher's unqualified `-p`,
    /// applied only if the node has that parameter, as rclcpp applies a global override only
    /// to the nodes that declare it.
    pub launch_params: Vec<(String, String)>,
}

/// A `-p node:name:=value` or `-r node:from:=to` rule.
#[derive(Debug, Clone, PartialEq)]
pub struct Qualified {
    /// The node the rule is for (its default name).
    pub node: String,
    /// A parameter (`-p`) rather than a remap (`-r`).
    pub param: bool,
    /// Parameter name or remap source.
    pub from: String,
    /// Value or remap target.
    pub to: String,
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
                "-p" | "--param" | "-r" | "--remap" => {
                    let v = next(&mut i, a)?;
                    let (from, to) = rule(a, &v)?;
                    let param = a == "-p" || a == "--param";
                    match from.split_once(':') {
                        Some((node, from)) if !node.is_empty() && !from.is_empty() => {
                            out.qualified.push(Qualified {
                                node: node.into(),
                                param,
                                from: from.into(),
                                to,
                            })
                        }
                        Some(_) => {
                            return Err(ArgsError::BadRule {
                                flag: a.into(),
                                value: v,
                            })
                        }
                        None => out.add_rule(param, from, to),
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
        } else if a == "--launch-param" {
            let v = next(&mut i, a)?;
            out.launch_params.push(rule(a, &v)?);
        } else {
            out.other.push(a.to_string());
        }
        i += 1;
    }
    Ok(out)
}

impl RosArgs {
    fn add_rule(&mut self, param: bool, from: String, to: String) {
        if param {
            self.params.push((from, to));
            return;
        }
        match from.as_str() {
            "__ns" => self.namespace = Some(to),
            "__node" | "__name" => self.node_name = Some(to),
            _ => self.remaps.push((from, to)),
        }
    }

    /// The arguments as the node named `node` (by default) sees them: its own qualified
    /// rules applied after the unqualified ones (so they win), the other nodes' rules dropped.
    pub fn for_node(mut self, node: &str) -> RosArgs {
        for q in std::mem::take(&mut self.qualified) {
            if q.node == node {
                self.add_rule(q.param, q.from, q.to);
            }
        }
        self
    }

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
    fn rules_naming_a_node_reach_only_that_node() {
        let a = parse(&[
            "--ros-args",
            "-p",
            "controller:kp:=0.8",
            "-p",
            "rate_hz:=100.0",
            "-r",
            "controller:__node:=ctl",
            "-r",
            "stage_sim:pose:=/x/pose",
        ])
        .unwrap();
        let c = a.clone().for_node("controller");
        assert_eq!(
            c.params,
            vec![
                ("rate_hz".into(), "100.0".into()),
                ("kp".into(), "0.8".into())
            ]
        );
        assert_eq!(c.node_name.as_deref(), Some("ctl"));
        assert!(c.remaps.is_empty() && c.qualified.is_empty());
        let s = a.for_node("stage_sim");
        assert_eq!(s.params, vec![("rate_hz".into(), "100.0".into())]);
        assert_eq!(s.node_name, None);
        assert_eq!(s.resolve("/p", "stage_sim", "pose"), "/x/pose");
        assert!(parse(&["--ros-args", "-p", ":kp:=1"]).is_err());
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
