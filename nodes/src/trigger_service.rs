//! std_srvs/srv/Trigger services of a node (`ros2 service call <name> std_srvs/srv/Trigger`):
//! the recorder's `~/snapshot`, the data recorder's `~/recorder/dump`.

use ros2_client::{Name, ServiceMapping, ServiceTypeName};
use serde::{Deserialize, Serialize};

use crate::lifecycle::EmptyRequest;
use crate::shell::{reliable_qos, Shell};
use crate::NodeError;

/// std_srvs/srv/Trigger response.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TriggerResponse {
    /// Whether the action was done.
    pub success: bool,
    /// What was done, or why not.
    pub message: String,
}

impl ros2_client::Message for TriggerResponse {}

/// A Trigger server.
pub type TriggerServer = ros2_client::Server<EmptyRequest, TriggerResponse>;

/// Create the node's Trigger service `~/<path>` (`path` relative to the node, `/`-separated).
pub fn server(sh: &mut Shell, path: &str) -> Result<TriggerServer, NodeError> {
    let full = format!("{}/{}/{path}", sh.namespace.trim_end_matches('/'), sh.name);
    let (ns, base) = full.rsplit_once('/').unwrap_or(("/", full.as_str()));
    let bad = |e| NodeError::Ros(format!("service {full}: {e:?}"));
    let name = Name::new(ns, base).map_err(bad)?;
    let qos = reliable_qos();
    sh.node
        .create_server(
            ServiceMapping::Enhanced,
            &name,
            &ServiceTypeName::new("std_srvs", "Trigger"),
            qos.clone(),
            qos,
        )
        .map_err(|e| NodeError::Ros(format!("service {full}: {e:?}")))
}

/// Answer every waiting request of `server` with `act()` (Ok: success with its message);
/// the number answered. An answer that cannot be sent is returned as an error text.
pub fn serve(
    server: &TriggerServer,
    mut act: impl FnMut() -> Result<String, String>,
) -> Result<usize, String> {
    let mut n = 0;
    while let Ok(Some((id, _))) = server.receive_request() {
        let (success, message) = match act() {
            Ok(m) => (true, m),
            Err(m) => (false, m),
        };
        server
            .send_response(id, TriggerResponse { success, message })
            .map_err(|e| format!("Trigger answer not sent: {e:?}"))?;
        n += 1;
    }
    Ok(n)
}
