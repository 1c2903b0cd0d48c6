//! Managed (lifecycle) nodes, REP-2006, as rclcpp_lifecycle offers them: under the node's
//! name the services `change_state`, `get_state`, `get_available_states`,
//! `get_available_transitions`, `get_transition_graph` and the topic `transition_event`. One
//! implementation for every managed node: the shell serves the state machine on its own thread
//! and the node loop asks [`Lifecycle::active`] each period (drivers hold their safe state,
//! controllers stop commanding while not active).

pub mod client;
pub mod machine;

use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::{Arc, Mutex};

use flexstage_msgs::lifecycle::{State, Transition, TransitionDescription, TransitionEvent};
use futures::FutureExt;
use ros2_client::{Message, Publisher, Server};
use serde::{Deserialize, Serialize};

/// The request of a service with an empty request part (rosidl gives it one placeholder byte).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct EmptyRequest {
    pub structure_needs_at_least_one_member: u8,
}

/// lifecycle_msgs/srv/ChangeState request.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ChangeStateRequest {
    pub transition: Transition,
}

/// lifecycle_msgs/srv/ChangeState response.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ChangeStateResponse {
    pub success: bool,
}

/// lifecycle_msgs/srv/GetState response.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct GetStateResponse {
    pub current_state: State,
}

/// lifecycle_msgs/srv/GetAvailableStates response.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct GetAvailableStatesResponse {
    pub available_states: Vec<State>,
}

/// lifecycle_msgs/srv/GetAvailableTransitions response (also `get_transition_graph`'s).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct GetAvailableTransitionsResponse {
    pub available_transitions: Vec<TransitionDescription>,
}

impl Message for EmptyRequest {}
impl Message for ChangeStateRequest {}
impl Message for ChangeStateResponse {}
impl Message for GetStateResponse {}
impl Message for GetAvailableStatesResponse {}
impl Message for GetAvailableTransitionsResponse {}

/// The five lifecycle services of one node.
pub struct Servers {
    pub change_state: Server<ChangeStateRequest, ChangeStateResponse>,
    pub get_state: Server<EmptyRequest, GetStateResponse>,
    pub get_available_states: Server<EmptyRequest, GetAvailableStatesResponse>,
    pub get_available_transitions: Server<EmptyRequest, GetAvailableTransitionsResponse>,
    pub get_transition_graph: Server<EmptyRequest, GetAvailableTransitionsResponse>,
}

/// A node's lifecycle state, shared between its service thread and its loop.
#[derive(Clone)]
pub struct Lifecycle {
    state: Arc<AtomicU8>,
    /// Transitions done or refused since the loop last looked (for /diagnostics, rosout).
    events: Arc<Mutex<Vec<(bool, String)>>>,
}

impl Lifecycle {
    /// Serve `servers` and publish on `events` from a thread of its own; start unconfigured
    /// when `managed`, else active (the node works as an unmanaged one until told otherwise).
    pub fn serve(
        name: &str,
        servers: Servers,
        events: Publisher<TransitionEvent>,
        managed: bool,
    ) -> std::io::Result<Lifecycle> {
        let first = if managed {
            State::PRIMARY_STATE_UNCONFIGURED
        } else {
            State::PRIMARY_STATE_ACTIVE
        };
        let lc = Lifecycle {
            state: Arc::new(AtomicU8::new(first)),
            events: Arc::new(Mutex::new(Vec::new())),
        };
        let l = lc.clone();
        std::thread::Builder::new()
            .name(format!("{name}-lifecycle"))
            .spawn(move || smol::block_on(l.run(servers, events)))?;
        Ok(lc)
    }

    /// In the active state.
    pub fn active(&self) -> bool {
        self.state.load(Ordering::Acquire) == State::PRIMARY_STATE_ACTIVE
    }

    /// The current state id (lifecycle_msgs/State).
    pub fn state(&self) -> u8 {
        self.state.load(Ordering::Acquire)
    }

    /// Transitions since the last call: (done, description).
    pub fn take_events(&self) -> Vec<(bool, String)> {
        match self.events.try_lock() {
            Ok(mut e) if !e.is_empty() => std::mem::take(&mut *e),
            _ => Vec::new(),
        }
    }

    fn note(&self, ok: bool, what: String) {
        if let Ok(mut e) = self.events.lock() {
            e.push((ok, what));
        }
    }

    /// Take the two steps of `request`, publishing an event for each; false if refused.
    fn change(&self, request: &Transition, events: &Publisher<TransitionEvent>) -> bool {
        let now = self.state();
        match machine::plan(now, request) {
            Ok(steps) => {
                for TransitionDescription {
                    transition,
                    start_state,
                    goal_state,
                } in steps.iter().cloned()
                {
                    self.state.store(goal_state.id, Ordering::Release);
                    let timestamp = std::time::SystemTime::now()
                        .duration_since(std::time::UNIX_EPOCH)
                        .map(|d| d.as_nanos() as u64)
                        .unwrap_or(0);
                    if let Err(e) = events.publish(TransitionEvent {
                        timestamp,
                        transition,
                        start_state,
                        goal_state,
                    }) {
                        self.note(false, format!("transition_event not published: {e:?}"));
                    }
                }
                let (from, to) = (&steps[0].start_state.label, &steps[1].goal_state.label);
                let t = &steps[0].transition.label;
                self.note(true, format!("lifecycle: {t}: {from} -> {to}"));
                true
            }
            Err(e) => {
                self.note(false, format!("lifecycle: change_state refused: {e}"));
                false
            }
        }
    }

    /// Note an answer that could not be sent (the caller will not hear it).
    fn answered<E: std::fmt::Debug>(&self, service: &str, r: Result<(), E>) {
        if let Err(e) = r {
            self.note(
                false,
                format!("lifecycle: {service} answer not sent: {e:?}"),
            );
        }
    }

    async fn run(self, s: Servers, events: Publisher<TransitionEvent>) {
        loop {
            // Each branch only completes once it holds a request, so the futures dropped
            // by the others lose nothing.
            futures::select! {
                r = s.change_state.async_receive_request().fuse() => if let Ok((id, req)) = r {
                    let success = self.change(&req.transition, &events);
                    self.answered("change_state", s.change_state.send_response(id, ChangeStateResponse { success }));
                },
                r = s.get_state.async_receive_request().fuse() => if let Ok((id, _)) = r {
                    let current_state = machine::state(self.state());
                    self.answered("get_state", s.get_state.send_response(id, GetStateResponse { current_state }));
                },
                r = s.get_available_states.async_receive_request().fuse() => if let Ok((id, _)) = r {
                    let available_states = machine::states();
                    self.answered("get_available_states", s.get_available_states
                        .send_response(id, GetAvailableStatesResponse { available_states }));
                },
                r = s.get_available_transitions.async_receive_request().fuse() => if let Ok((id, _)) = r {
                    let available_transitions = machine::available(self.state());
                    self.answered("get_available_transitions", s.get_available_transitions
                        .send_response(id, GetAvailableTransitionsResponse { available_transitions }));
                },
                r = s.get_transition_graph.async_receive_request().fuse() => if let Ok((id, _)) = r {
                    let available_transitions = machine::graph();
                    self.answered("get_transition_graph", s.get_transition_graph
                        .send_response(id, GetAvailableTransitionsResponse { available_transitions }));
                },
            }
        }
    }
}
