//! lifecycle_msgs (REP-2006 managed nodes): the messages. Field order as the .msg files. The
//! services' request/response halves are in flexstage-nodes (they implement ros2-client's
//! `Message`).

use serde::{Deserialize, Serialize};

use crate::RosMessage;

/// lifecycle_msgs/msg/State: a primary or transition state.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct State {
    /// PRIMARY_STATE_* or TRANSITION_STATE_*.
    pub id: u8,
    /// "unconfigured", "inactive", "active", "finalized", "configuring", …
    pub label: String,
}

impl State {
    pub const PRIMARY_STATE_UNKNOWN: u8 = 0;
    pub const PRIMARY_STATE_UNCONFIGURED: u8 = 1;
    pub const PRIMARY_STATE_INACTIVE: u8 = 2;
    pub const PRIMARY_STATE_ACTIVE: u8 = 3;
    pub const PRIMARY_STATE_FINALIZED: u8 = 4;
    pub const TRANSITION_STATE_CONFIGURING: u8 = 10;
    pub const TRANSITION_STATE_CLEANINGUP: u8 = 11;
    pub const TRANSITION_STATE_SHUTTINGDOWN: u8 = 12;
    pub const TRANSITION_STATE_ACTIVATING: u8 = 13;
    pub const TRANSITION_STATE_DEACTIVATING: u8 = 14;
    pub const TRANSITION_STATE_ERRORPROCESSING: u8 = 15;
}

/// lifecycle_msgs/msg/Transition.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Transition {
    /// TRANSITION_* id (0 with a label: the label names the transition).
    pub id: u8,
    /// "configure", "activate", "transition_success", …
    pub label: String,
}

impl Transition {
    pub const TRANSITION_CREATE: u8 = 0;
    pub const TRANSITION_CONFIGURE: u8 = 1;
    pub const TRANSITION_CLEANUP: u8 = 2;
    pub const TRANSITION_ACTIVATE: u8 = 3;
    pub const TRANSITION_DEACTIVATE: u8 = 4;
    pub const TRANSITION_UNCONFIGURED_SHUTDOWN: u8 = 5;
    pub const TRANSITION_INACTIVE_SHUTDOWN: u8 = 6;
    pub const TRANSITION_ACTIVE_SHUTDOWN: u8 = 7;
}

/// lifecycle_msgs/msg/TransitionDescription: a transition and its start and goal states.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TransitionDescription {
    pub transition: Transition,
    pub start_state: State,
    pub goal_state: State,
}

/// lifecycle_msgs/msg/TransitionEvent, published on `<node>/transition_event`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TransitionEvent {
    /// Time of the transition [ns since the epoch].
    pub timestamp: u64,
    pub transition: Transition,
    pub start_state: State,
    pub goal_state: State,
}

impl RosMessage for TransitionEvent {
    const PACKAGE: &'static str = "lifecycle_msgs";
    const NAME: &'static str = "TransitionEvent";
}
