//! The REP-2006 state machine as rcl_lifecycle's default one: primary states, the transition
//! states between them, and every transition with rcl's ids and labels. Pure: no ROS.

use flexstage_msgs::lifecycle::{State, Transition, TransitionDescription};

/// rcl's label of state `id`.
pub fn state_label(id: u8) -> &'static str {
    match id {
        1 => "unconfigured",
        2 => "inactive",
        3 => "active",
        4 => "finalized",
        10 => "configuring",
        11 => "cleaningup",
        12 => "shuttingdown",
        13 => "activating",
        14 => "deactivating",
        15 => "errorprocessing",
        _ => "unknown",
    }
}

/// State `id` as a message.
pub fn state(id: u8) -> State {
    State {
        id,
        label: state_label(id).into(),
    }
}

/// (transition id, label, start state, goal state), in rcl's registration order.
const GRAPH: &[(u8, &str, u8, u8)] = &[
    (1, "configure", 1, 10),
    (10, "transition_success", 10, 2),
    (11, "transition_failure", 10, 1),
    (12, "transition_error", 10, 15),
    (2, "cleanup", 2, 11),
    (20, "transition_success", 11, 1),
    (21, "transition_failure", 11, 2),
    (22, "transition_error", 11, 15),
    (3, "activate", 2, 13),
    (30, "transition_success", 13, 3),
    (31, "transition_failure", 13, 2),
    (32, "transition_error", 13, 15),
    (4, "deactivate", 3, 14),
    (40, "transition_success", 14, 2),
    (41, "transition_failure", 14, 3),
    (42, "transition_error", 14, 15),
    (5, "shutdown", 1, 12),
    (6, "shutdown", 2, 12),
    (7, "shutdown", 3, 12),
    (50, "transition_success", 12, 4),
    (51, "transition_failure", 12, 4),
    (52, "transition_error", 12, 15),
    (60, "transition_success", 15, 1),
    (61, "transition_failure", 15, 4),
    (62, "transition_error", 15, 4),
];

fn describe(&(id, label, from, to): &(u8, &str, u8, u8)) -> TransitionDescription {
    TransitionDescription {
        transition: Transition {
            id,
            label: label.into(),
        },
        start_state: state(from),
        goal_state: state(to),
    }
}

/// Every transition (`get_transition_graph`).
pub fn graph() -> Vec<TransitionDescription> {
    GRAPH.iter().map(describe).collect()
}

/// The transitions out of state `current` (`get_available_transitions`).
pub fn available(current: u8) -> Vec<TransitionDescription> {
    GRAPH
        .iter()
        .filter(|t| t.2 == current)
        .map(describe)
        .collect()
}

/// Every state (`get_available_states`).
pub fn states() -> Vec<State> {
    [0, 1, 2, 3, 4, 10, 11, 12, 13, 14, 15]
        .into_iter()
        .map(state)
        .collect()
}

/// The two steps of a requested transition from primary state `current`: the transition
/// into the transition state, then its success into the goal state (our callbacks cannot
/// fail: they only switch the node's outputs). A non-empty label takes precedence over the
/// id, as in rclcpp (`ros2 service call` leaves the id 0). Err says why it is refused.
pub fn plan(current: u8, request: &Transition) -> Result<[TransitionDescription; 2], String> {
    let first = GRAPH.iter().find(|t| {
        t.2 == current
            && if request.label.is_empty() {
                t.0 == request.id
            } else {
                t.1 == request.label
            }
    });
    let Some(first) = first else {
        let what = if request.label.is_empty() {
            format!("id {}", request.id)
        } else {
            format!("{:?}", request.label)
        };
        return Err(format!(
            "no transition {what} from state {}",
            state_label(current)
        ));
    };
    let success = GRAPH
        .iter()
        .find(|t| t.2 == first.3 && t.1 == "transition_success")
        .expect("every transition state has a success transition");
    Ok([describe(first), describe(success)])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn configure_activate_deactivate_cleanup_shutdown_walk_the_rep_2006_graph() {
        let t = |id: u8| Transition {
            id,
            label: String::new(),
        };
        let mut s = State::PRIMARY_STATE_UNCONFIGURED;
        for (id, goal) in [(1, 2), (3, 3), (4, 2), (3, 3), (4, 2), (2, 1), (5, 4)] {
            let [a, b] = plan(s, &t(id)).unwrap();
            assert_eq!(a.start_state.id, s);
            assert_eq!(a.goal_state.id, b.start_state.id);
            assert_eq!(b.goal_state.id, goal);
            s = goal;
        }
        // Activate from unconfigured is refused, naming the state.
        let e = plan(1, &t(3)).unwrap_err();
        assert!(e.contains("unconfigured"), "{e}");
        // A label wins over the id; "shutdown" resolves per state (5, 6, 7).
        let by_label = Transition {
            id: 0,
            label: "shutdown".into(),
        };
        assert_eq!(plan(3, &by_label).unwrap()[0].transition.id, 7);
        assert_eq!(plan(2, &by_label).unwrap()[0].transition.id, 6);
        assert_eq!(
            available(2)
                .iter()
                .map(|d| d.transition.id)
                .collect::<Vec<_>>(),
            vec![2, 3, 6]
        );
        assert_eq!(graph().len(), 25);
        assert_eq!(states().len(), 11);
    }
}
