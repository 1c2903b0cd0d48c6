//! A lifecycle client, as `ros2 lifecycle set` uses the services: the launcher's way to bring
//! a stage's managed nodes up in order (configure all, activate the drivers, then the
//! controllers), so that no controller commands an actuator whose driver is not active.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use flexstage_msgs::lifecycle::{State, Transition, TransitionDescription};
use ros2_client::{
    Client, Context, Name, Node, NodeName, NodeOptions, ServiceMapping, ServiceTypeName,
};

use super::{
    ChangeStateRequest, ChangeStateResponse, EmptyRequest, GetAvailableTransitionsResponse,
    GetStateResponse,
};
use crate::shell::reliable_qos;
use crate::NodeError;

/// The order in which a launcher changes the states of `managed` (fully qualified node names
/// with their role): every node configured, then every driver activated, then the rest.
pub fn bring_up_order(managed: &[(String, bool)]) -> Vec<(String, u8)> {
    let configure = managed
        .iter()
        .map(|(n, _)| (n.clone(), Transition::TRANSITION_CONFIGURE));
    let drivers = managed.iter().filter(|(_, driver)| *driver);
    let others = managed.iter().filter(|(_, driver)| !*driver);
    let activate = drivers
        .chain(others)
        .map(|(n, _)| (n.clone(), Transition::TRANSITION_ACTIVATE));
    configure.chain(activate).collect()
}

struct Target {
    change_state: Client<ChangeStateRequest, ChangeStateResponse>,
    get_state: Client<EmptyRequest, GetStateResponse>,
    get_transition_graph: Client<EmptyRequest, GetAvailableTransitionsResponse>,
}

/// Clients of the lifecycle services of some nodes, on a node of their own.
pub struct LifecycleClient {
    node: Node,
    targets: Vec<(String, Target)>,
    stop: Arc<AtomicBool>,
    _context: Context,
}

impl LifecycleClient {
    /// Clients for the nodes `fqns` ("/ns/name"); `stop` aborts any wait.
    pub fn new(fqns: &[String], stop: Arc<AtomicBool>) -> Result<Self, NodeError> {
        let ctx = crate::dds::context()?;
        let name = NodeName::new("/", &format!("flexstage_lifecycle_{}", std::process::id()))
            .map_err(|e| NodeError::Ros(format!("lifecycle client name: {e:?}")))?;
        let mut node = ctx
            .new_node(name, NodeOptions::new())
            .map_err(|e| NodeError::Ros(format!("lifecycle client node: {e:?}")))?;
        let qos = reliable_qos();
        let mut targets = Vec::new();
        for fqn in fqns {
            macro_rules! client {
                ($service:literal, $ty:literal) => {{
                    let n = Name::new(fqn, $service)
                        .map_err(|e| NodeError::Ros(format!("{fqn}/{}: {e:?}", $service)))?;
                    node.create_client(
                        ServiceMapping::Enhanced,
                        &n,
                        &ServiceTypeName::new("lifecycle_msgs", $ty),
                        qos.clone(),
                        qos.clone(),
                    )
                    .map_err(|e| NodeError::Ros(format!("{fqn}/{}: {e:?}", $service)))?
                }};
            }
            let t = Target {
                change_state: client!("change_state", "ChangeState"),
                get_state: client!("get_state", "GetState"),
                get_transition_graph: client!("get_transition_graph", "GetAvailableTransitions"),
            };
            targets.push((fqn.clone(), t));
        }
        let spinner = node
            .spinner()
            .map_err(|e| NodeError::Ros(format!("lifecycle client spinner: {e:?}")))?;
        std::thread::Builder::new()
            .name("lifecycle-client-spin".into())
            .spawn(move || {
                let _ = smol::block_on(spinner.spin());
            })
            .map_err(|e| NodeError::Ros(format!("lifecycle client thread: {e}")))?;
        Ok(LifecycleClient {
            node,
            targets,
            stop,
            _context: ctx,
        })
    }

    fn target(&self, fqn: &str) -> Result<&Target, NodeError> {
        self.targets
            .iter()
            .find(|(n, _)| n == fqn)
            .map(|(_, t)| t)
            .ok_or_else(|| NodeError::Core(format!("no lifecycle client for {fqn}")))
    }

    /// Run `f` to completion, or fail after `timeout` or when stopped, naming `what`.
    fn within<T>(
        &self,
        what: &str,
        timeout: Duration,
        f: impl std::future::Future<Output = Result<T, String>>,
    ) -> Result<T, NodeError> {
        let end = Instant::now() + timeout;
        let stop = self.stop.clone();
        let guard = async move {
            while Instant::now() < end && !stop.load(Ordering::Relaxed) {
                smol::Timer::after(Duration::from_millis(20)).await;
            }
            Err(if Instant::now() >= end {
                format!("no answer within {} s", timeout.as_secs_f64())
            } else {
                "stopped".to_string()
            })
        };
        smol::block_on(smol::future::or(f, guard))
            .map_err(|e| NodeError::Ros(format!("{what}: {e}")))
    }

    /// Take transition `id` on `fqn` (waiting for its service first); Err if refused.
    ///
    /// A matched service can still lose its first answer: `wait_for_service` sees our side of
    /// both topics matched, but the node's response writer may not have matched our reader
    /// yet, and a volatile writer drops what it has no reader for. So an attempt that gets no
    /// answer within [`ATTEMPT`] asks `get_state` whether the transition was taken after all
    /// (a transition is not idempotent: sending it again to a node that took it is refused)
    /// and only sends it again when it was not.
    pub fn change(&self, fqn: &str, id: u8, timeout: Duration) -> Result<(), NodeError> {
        let t = self.target(fqn)?;
        let what = format!("{fqn}/change_state (transition {id})");
        let end = Instant::now() + timeout;
        let mut sent = 0;
        loop {
            let left = end.saturating_duration_since(Instant::now());
            let attempt = self.within(&what, left.min(ATTEMPT), async {
                t.change_state.wait_for_service(&self.node).await;
                let req = ChangeStateRequest {
                    transition: Transition {
                        id,
                        label: String::new(),
                    },
                };
                let r = t.change_state.async_call_service(req).await;
                r.map(|r| r.success).map_err(|e| format!("{e:?}"))
            });
            match attempt {
                Ok(true) => return Ok(()),
                // A refusal of a resent transition may mean the first one arrived late.
                Ok(false) if sent > 0 && self.reached(fqn, id, end) => return Ok(()),
                Ok(false) => return Err(NodeError::Ros(format!("{what}: refused by the node"))),
                Err(e) if Instant::now() >= end || self.stop.load(Ordering::Relaxed) => {
                    return Err(e)
                }
                Err(_) => {}
            }
            if self.reached(fqn, id, end) {
                return Ok(());
            }
            sent += 1;
        }
    }

    /// Whether `fqn` is in the state transition `id` leads to (asked within one attempt).
    fn reached(&self, fqn: &str, id: u8, end: Instant) -> bool {
        let left = end.saturating_duration_since(Instant::now());
        match (goal_state(id), self.state(fqn, left.min(ATTEMPT))) {
            (Some(goal), Ok(now)) => now == goal,
            _ => false,
        }
    }

    /// The state id of `fqn` (lifecycle_msgs/State).
    pub fn state(&self, fqn: &str, timeout: Duration) -> Result<u8, NodeError> {
        let t = self.target(fqn)?;
        self.within(&format!("{fqn}/get_state"), timeout, async {
            t.get_state.wait_for_service(&self.node).await;
            let r = t
                .get_state
                .async_call_service(EmptyRequest::default())
                .await;
            r.map(|r| r.current_state.id).map_err(|e| format!("{e:?}"))
        })
    }

    /// The transition graph of `fqn`.
    pub fn transition_graph(
        &self,
        fqn: &str,
        timeout: Duration,
    ) -> Result<Vec<TransitionDescription>, NodeError> {
        let t = self.target(fqn)?;
        self.within(&format!("{fqn}/get_transition_graph"), timeout, async {
            t.get_transition_graph.wait_for_service(&self.node).await;
            let r = t
                .get_transition_graph
                .async_call_service(EmptyRequest::default())
                .await;
            r.map(|r| r.available_transitions)
                .map_err(|e| format!("{e:?}"))
        })
    }
}

/// How long one service call waits for its answer before [`LifecycleClient::change`] looks
/// whether it was lost.
const ATTEMPT: Duration = Duration::from_secs(3);

/// The primary state transition `id` ends in when it succeeds (REP-2006), if it is one the
/// client can check for.
fn goal_state(id: u8) -> Option<u8> {
    match id {
        Transition::TRANSITION_CONFIGURE | Transition::TRANSITION_DEACTIVATE => {
            Some(State::PRIMARY_STATE_INACTIVE)
        }
        Transition::TRANSITION_ACTIVATE => Some(State::PRIMARY_STATE_ACTIVE),
        Transition::TRANSITION_CLEANUP => Some(State::PRIMARY_STATE_UNCONFIGURED),
        Transition::TRANSITION_UNCONFIGURED_SHUTDOWN
        | Transition::TRANSITION_INACTIVE_SHUTDOWN
        | Transition::TRANSITION_ACTIVE_SHUTDOWN => Some(State::PRIMARY_STATE_FINALIZED),
        _ => None,
    }
}

/// Bring `managed` ((fqn, is a driver)) up in [`bring_up_order`]; each step waits at most
/// `timeout` (the nodes may still be starting).
pub fn bring_up(
    managed: &[(String, bool)],
    stop: Arc<AtomicBool>,
    timeout: Duration,
) -> Result<(), NodeError> {
    let fqns: Vec<String> = managed.iter().map(|(n, _)| n.clone()).collect();
    let client = LifecycleClient::new(&fqns, stop)?;
    for (fqn, id) in bring_up_order(managed) {
        client.change(&fqn, id, timeout)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn launcher_configures_all_then_activates_drivers_before_controllers() {
        let m = [
            ("/s/controller".to_string(), false),
            ("/s/ppca_driver".to_string(), true),
        ];
        let order = bring_up_order(&m);
        assert_eq!(
            order,
            vec![
                ("/s/controller".into(), 1),
                ("/s/ppca_driver".into(), 1),
                ("/s/ppca_driver".into(), 3),
                ("/s/controller".into(), 3),
            ]
        );
    }
}
