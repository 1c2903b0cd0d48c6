//! The launcher's lifecycle client against a managed node whose first `change_state` answer
//! is lost (as when the node's response writer has not yet matched the client's reader: a
//! volatile writer drops it). The client must find out from `get_state` that the transition
//! was taken, and must not send it again (a second configure would be refused).

use std::sync::atomic::{AtomicBool, AtomicU8, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use flexstage_msgs::lifecycle::State;
use flexstage_nodes::lifecycle::client::LifecycleClient;
use flexstage_nodes::lifecycle::{
    ChangeStateRequest, ChangeStateResponse, EmptyRequest, GetStateResponse,
};
use futures::FutureExt;
use ros2_client::{Name, NodeName, NodeOptions, ServiceMapping, ServiceTypeName};

#[test]
fn a_lost_change_state_answer_is_recovered_from_get_state_without_a_second_transition() {
    std::env::set_var("ROS_DOMAIN_ID", (20 + std::process::id() % 150).to_string());
    let state = Arc::new(AtomicU8::new(State::PRIMARY_STATE_UNCONFIGURED));
    let requests = Arc::new(AtomicUsize::new(0));
    let (st, rq) = (state.clone(), requests.clone());
    // The node: configure takes it to inactive, but the first answer is never sent.
    std::thread::spawn(move || {
        let ctx = flexstage_nodes::dds::context().unwrap();
        let mut node = ctx
            .new_node(NodeName::new("/t", "lossy").unwrap(), NodeOptions::new())
            .unwrap();
        let qos = flexstage_nodes::shell::reliable_qos();
        let change = node
            .create_server::<ChangeStateRequest, ChangeStateResponse>(
                ServiceMapping::Enhanced,
                &Name::new("/t/lossy", "change_state").unwrap(),
                &ServiceTypeName::new("lifecycle_msgs", "ChangeState"),
                qos.clone(),
                qos.clone(),
            )
            .unwrap();
        let get = node
            .create_server::<EmptyRequest, GetStateResponse>(
                ServiceMapping::Enhanced,
                &Name::new("/t/lossy", "get_state").unwrap(),
                &ServiceTypeName::new("lifecycle_msgs", "GetState"),
                qos.clone(),
                qos,
            )
            .unwrap();
        let spinner = node.spinner().unwrap();
        std::thread::spawn(move || smol::block_on(spinner.spin()));
        smol::block_on(async {
            loop {
                futures::select! {
                    r = change.async_receive_request().fuse() => if let Ok((id, req)) = r {
                        let n = rq.fetch_add(1, Ordering::SeqCst);
                        let ok = req.transition.id == 1
                            && st.load(Ordering::SeqCst) == State::PRIMARY_STATE_UNCONFIGURED;
                        if ok {
                            st.store(State::PRIMARY_STATE_INACTIVE, Ordering::SeqCst);
                        }
                        if n > 0 {
                            change.send_response(id, ChangeStateResponse { success: ok }).unwrap();
                        }
                    },
                    r = get.async_receive_request().fuse() => if let Ok((id, _)) = r {
                        let current_state = State { id: st.load(Ordering::SeqCst), label: String::new() };
                        get.send_response(id, GetStateResponse { current_state }).unwrap();
                    },
                }
            }
        });
    });
    let fqn = "/t/lossy".to_string();
    let client =
        LifecycleClient::new(std::slice::from_ref(&fqn), Arc::new(AtomicBool::new(false))).unwrap();
    let t0 = Instant::now();
    client
        .change(&fqn, 1, Duration::from_secs(30))
        .expect("configure taken although its answer was lost");
    assert_eq!(state.load(Ordering::SeqCst), State::PRIMARY_STATE_INACTIVE);
    assert_eq!(requests.load(Ordering::SeqCst), 1, "configure sent once");
    // One lost attempt (3 s) and one get_state, not the whole 30 s.
    assert!(t0.elapsed() < Duration::from_secs(15), "{:?}", t0.elapsed());
}
