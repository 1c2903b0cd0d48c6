//! What the launcher does when a node of the set exits before the set is stopped, as ROS 2
//! launch's `respawn` and `on_exit=Shutdown()`: its own concept, read by the argument builder
//! (which checks the roles it names) and by the supervisor (which applies it).

/// What happens when a node exits before the set is stopped.
#[derive(Debug, Clone, Default)]
pub struct ExitPolicy {
    /// Roles restarted when they exit (`all` for every node).
    pub respawn: Vec<String>,
    /// Wait before a respawn [s].
    pub respawn_delay_s: f64,
    /// Roles whose exit stops the whole set (`all` for every node).
    pub shutdown_on_exit: Vec<String>,
}

impl ExitPolicy {
    /// Whether `list` names `role` (or `all`).
    pub(super) fn matches(list: &[String], role: &str) -> bool {
        list.iter().any(|r| r == role || r == "all")
    }

    /// The roles the policy names (not `all`), to be checked against the stage's nodes.
    pub fn named_nodes(&self) -> impl Iterator<Item = &str> {
        self.respawn
            .iter()
            .chain(&self.shutdown_on_exit)
            .map(String::as_str)
            .filter(|r| *r != "all")
    }
}
