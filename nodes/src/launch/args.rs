//! The arguments the launcher gives each node: its own name (`-r __node:=<role>`), the stage
//! namespace, `params/<stage>.yaml`, and of the launcher's `--ros-args` only the rules meant for
//! it. A rule naming a node (`controller:kp:=0.8`, `controller:__node:=ctl`,
//! `stage_sim:sensors:=/x/sensors`) goes to that node alone; an unqualified `-p kp:=0.8` goes to
//! every node that has the parameter (as rclcpp applies a global override), and an unqualified
//! `-r __node:=x` is refused: it would give every node of the set one name.

use crate::ros_args::{self, RosArgs};
use crate::NodeError;

use super::policy::ExitPolicy;

/// One node of a launched set.
#[derive(Debug, Clone)]
pub struct NodeSpec {
    /// Role (the node's default name), e.g. `controller`.
    pub role: &'static str,
    /// Entry point (embedded mode).
    pub run: crate::NodeMain,
    /// Its arguments, without the program name.
    pub argv: Vec<String>,
    /// Its fully qualified name after renames, e.g. `/planar_3dof/controller`.
    pub fqn: String,
    /// Managed (lifecycle) node, and whether a driver (activated before the controllers).
    pub managed: Option<bool>,
}

/// Whether `role` is a managed node, and if so whether it is a driver (activated first).
pub(super) fn managed_role(role: &str) -> Option<bool> {
    if role.ends_with("_driver") {
        Some(true)
    } else if role == "controller" {
        Some(false)
    } else {
        None
    }
}

/// `params/<stage>.yaml` if that file exists (run from the repository): every node reads its
/// section of the stage's file; otherwise the compiled-in copy gives the values.
fn stage_params_file(stage: &str) -> Option<String> {
    let file = format!("params/{stage}.yaml");
    std::path::Path::new(&file).exists().then_some(file)
}

/// A node's command line from its parsed arguments (the inverse of [`ros_args::parse`]).
fn to_argv(a: &RosArgs) -> Vec<String> {
    let mut v = a.other.clone();
    for (k, x) in &a.launch_params {
        v.extend(["--launch-param".into(), format!("{k}:={x}")]);
    }
    v.push("--ros-args".into());
    for f in &a.params_files {
        v.extend(["--params-file".into(), f.clone()]);
    }
    for (k, x) in &a.params {
        v.extend(["-p".into(), format!("{k}:={x}")]);
    }
    for (from, to) in &a.remaps {
        v.extend(["-r".into(), format!("{from}:={to}")]);
    }
    if let Some(ns) = &a.namespace {
        v.extend(["-r".into(), format!("__ns:={ns}")]);
    }
    if let Some(n) = &a.node_name {
        v.extend(["-r".into(), format!("__node:={n}")]);
    }
    if let Some(l) = &a.log_level {
        v.extend(["--log-level".into(), l.clone()]);
    }
    v.push("--".into());
    v
}

/// The nodes of `stage` with their arguments, from the launcher's `extra` arguments; errors
/// name the rule that cannot be placed.
pub fn node_specs(
    stage: &str,
    extra: &[String],
    policy: &ExitPolicy,
) -> Result<Vec<NodeSpec>, NodeError> {
    let nodes = super::stage_nodes(stage)?;
    let roles: Vec<&str> = nodes.iter().map(|(r, _)| *r).collect();
    let known = |what: &str, node: &str| -> Result<(), NodeError> {
        if roles.contains(&node) {
            Ok(())
        } else {
            Err(NodeError::Core(format!(
                "{what}: {stage} has no node {node:?} (nodes: {})",
                roles.join(", ")
            )))
        }
    };
    for n in policy.named_nodes() {
        known("--respawn/--shutdown-on-exit", n)?;
    }
    let mut given = ros_args::parse(extra)?;
    for q in &given.qualified {
        known(&format!("{}:{}:={}", q.node, q.from, q.to), q.node.as_str())?;
    }
    if let Some(n) = &given.node_name {
        return Err(NodeError::Core(format!(
            "-r __node:={n} would give all {} nodes of {stage} one name; name one node, e.g. \
             -r controller:__node:={n}",
            roles.len()
        )));
    }
    // Unqualified parameters reach the nodes that have them.
    let global = std::mem::take(&mut given.params);
    given.launch_params.extend(global);
    let mut out = Vec::new();
    for (role, run) in nodes {
        let mut a = given.clone().for_node(role);
        let ns = a.namespace.clone().unwrap_or_else(|| format!("/{stage}"));
        let name = a.node_name.clone().unwrap_or_else(|| role.to_string());
        a.namespace = Some(ns.clone());
        a.node_name = Some(name.clone());
        a.params_files = stage_params_file(stage)
            .into_iter()
            .chain(a.params_files)
            .collect();
        let managed = managed_role(role);
        let mut own = vec!["--stage".to_string(), stage.to_string()];
        if managed.is_some() {
            own.push("--managed".into());
        }
        a.other = own.into_iter().chain(a.other).collect();
        out.push(NodeSpec {
            role,
            run,
            argv: to_argv(&a),
            fqn: format!("{}/{name}", ns.trim_end_matches('/')),
            managed,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn specs(extra: &[&str]) -> Result<Vec<NodeSpec>, NodeError> {
        let extra: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
        node_specs("planar_3dof", &extra, &ExitPolicy::default())
    }

    fn parsed(s: &NodeSpec) -> RosArgs {
        ros_args::parse(&s.argv).unwrap().for_node(s.role)
    }

    #[test]
    fn each_node_gets_its_own_name_and_only_its_rules() {
        let s = specs(&[
            "--ros-args",
            "-p",
            "controller:kp:=0.8",
            "-p",
            "seed:=3",
            "-r",
            "controller:__node:=ctl",
        ])
        .unwrap();
        let c = s.iter().find(|n| n.role == "controller").unwrap();
        let sim = s.iter().find(|n| n.role == "stage_sim").unwrap();
        assert_eq!(c.fqn, "/planar_3dof/ctl");
        assert_eq!(sim.fqn, "/planar_3dof/stage_sim");
        let (ca, sa) = (parsed(c), parsed(sim));
        assert_eq!(ca.params, vec![("kp".into(), "0.8".into())]);
        assert!(sa.params.is_empty(), "{:?}", sa.params);
        assert_eq!(sa.launch_params, vec![("seed".into(), "3".into())]);
        assert_eq!(sa.node_name.as_deref(), Some("stage_sim"));
        assert_eq!(ca.other, vec!["--stage", "planar_3dof", "--managed"]);
    }

    #[test]
    fn a_set_wide_rename_or_an_unknown_node_is_refused_by_name() {
        let e = specs(&["--ros-args", "-r", "__node:=x"]).unwrap_err();
        assert!(e.to_string().contains("controller:__node:=x"), "{e}");
        let e = specs(&["--ros-args", "-p", "controler:kp:=0.8"]).unwrap_err();
        assert!(e.to_string().contains("\"controler\""), "{e}");
    }
}
