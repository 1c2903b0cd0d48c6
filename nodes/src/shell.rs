//! What every node shell shares: the DDS participant (loopback, ROS_DOMAIN_ID), the ROS node
//! with its parameter services and rosout, name resolution with remaps, QoS profiles, a
//! fixed-rate loop and /diagnostics.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Duration;

use flexstage_msgs::{DiagnosticArray, DiagnosticStatus, KeyValue, RosMessage};
use ros2_client::{
    Context, MessageTypeName, Name, Node, NodeName, NodeOptions, Publisher, QosProfile,
    ServiceMapping, ServiceTypeName, Subscription,
};
use serde::de::DeserializeOwned;
use serde::Serialize;

pub use crate::dds::{context, domain_id, reliable_qos, sensor_qos, setpoint_qos};
use crate::lifecycle::{Lifecycle, Servers};
pub use crate::messages::{header, take_last};
use crate::params::LiveParams;
pub use crate::rate::Rate;
use crate::ros_args::{self, RosArgs};
use crate::NodeError;

/// A running node.
pub struct Shell {
    /// The ros2-client node.
    pub node: Node,
    /// Parsed ROS arguments.
    pub args: RosArgs,
    /// Node name (after `__node:=`).
    pub name: String,
    /// Namespace (after `__ns:=`).
    pub namespace: String,
    stop: Arc<AtomicBool>,
    diagnostics: Publisher<DiagnosticArray>,
    use_sim_time: bool,
    lifecycle: Option<Lifecycle>,
    /// Messages a publisher refused (counted by [`Shell::sent`], on /diagnostics).
    dropped_publishes: AtomicU64,
    _context: Context,
}

impl Shell {
    /// Parse `argv` (without the program name), load the typed parameters, start the node
    /// with them declared (live, validated), its parameter services, rosout and spinner.
    pub fn start<T>(
        default_name: &str,
        default_ns: &str,
        argv: &[String],
        validate: crate::params::Validate<T>,
        stop: Arc<AtomicBool>,
    ) -> Result<(Shell, LiveParams<T>), NodeError>
    where
        T: Serialize + DeserializeOwned + Clone + Send + 'static,
    {
        let mut args = ros_args::parse(argv)?.for_node(default_name);
        // ROS's built-in `use_sim_time` belongs to ros2-client's parameter store, not to the
        // node's typed parameters (which reject unknown keys).
        let mut use_sim_time = false;
        let mut sim_time = |(k, v): &(String, String)| {
            if k == "use_sim_time" {
                use_sim_time = v.trim() == "true" || v.trim() == "True";
                false
            } else {
                true
            }
        };
        args.launch_params.retain(&mut sim_time);
        args.params.retain(&mut sim_time);
        let name = args
            .node_name
            .clone()
            .unwrap_or_else(|| default_name.to_string());
        let namespace = args
            .namespace
            .clone()
            .unwrap_or_else(|| default_ns.to_string());
        let live = LiveParams::<T>::load(&name, &namespace, &args, validate)?;
        // On the wall clock the loop is real-time where permitted; before the context, so
        // that the node's DDS threads inherit the policy (crate::realtime).
        if !use_sim_time {
            crate::realtime::raise_current_thread(
                crate::realtime::requested_priority().map_err(NodeError::Core)?,
            );
        }
        let ctx = context()?;
        let mut opts = NodeOptions::new()
            .enable_rosout(true)
            .start_parameter_services(true);
        for (k, v) in live.declared() {
            opts = opts.declare_parameter(&k, v);
        }
        let (lv, la) = (live.clone(), live.clone());
        opts = opts
            .parameter_validator(Box::new(move |n, v| lv.check(n, v).map(|_| ())))
            .parameter_set_action(Box::new(move |n, v| la.apply(n, v)));
        let node_name = NodeName::new(&namespace, &name)
            .map_err(|e| NodeError::Ros(format!("node name {namespace}/{name}: {e:?}")))?;
        let mut node = ctx
            .new_node(node_name, opts)
            .map_err(|e| NodeError::Ros(format!("node {namespace}/{name}: {e:?}")))?;
        let spinner = node
            .spinner()
            .map_err(|e| NodeError::Ros(format!("spinner: {e:?}")))?;
        std::thread::Builder::new()
            .name(format!("{name}-spin"))
            .spawn(move || {
                let _ = smol::block_on(spinner.spin());
            })
            .map_err(|e| NodeError::Ros(format!("spinner thread: {e}")))?;
        let diagnostics = Self::make_publisher(&mut node, "/diagnostics", &reliable_qos())?;
        if use_sim_time {
            node.set_parameter("use_sim_time", ros2_client::ParameterValue::Boolean(true))
                .map_err(|e| NodeError::Ros(format!("use_sim_time: {e}")))?;
        }
        Ok((
            Shell {
                node,
                args,
                name,
                namespace,
                stop,
                diagnostics,
                use_sim_time,
                lifecycle: None,
                dropped_publishes: AtomicU64::new(0),
                _context: ctx,
            },
            live,
        ))
    }

    /// The fully resolved name of topic `topic` (namespace, remaps).
    pub fn resolve(&self, topic: &str) -> String {
        self.args.resolve(&self.namespace, &self.name, topic)
    }

    fn ros_name(full: &str) -> Result<Name, NodeError> {
        let (ns, base) = full.rsplit_once('/').unwrap_or(("", full));
        let ns = if ns.is_empty() { "/" } else { ns };
        Name::new(ns, base).map_err(|e| NodeError::Ros(format!("topic name {full}: {e:?}")))
    }

    fn make_publisher<M: RosMessage + Serialize>(
        node: &mut Node,
        full: &str,
        qos: &QosProfile,
    ) -> Result<Publisher<M>, NodeError> {
        let topic = node
            .create_topic(
                &Self::ros_name(full)?,
                MessageTypeName::new(M::PACKAGE, M::NAME),
                qos,
            )
            .map_err(|e| NodeError::Ros(format!("topic {full}: {e:?}")))?;
        node.create_publisher::<M>(&topic, Some(qos.clone()))
            .map_err(|e| NodeError::Ros(format!("publisher {full}: {e:?}")))
    }

    /// A publisher on `topic` (resolved).
    pub fn publisher<M: RosMessage + Serialize>(
        &mut self,
        topic: &str,
        qos: &QosProfile,
    ) -> Result<Publisher<M>, NodeError> {
        let full = self.resolve(topic);
        Self::make_publisher(&mut self.node, &full, qos)
    }

    /// A subscription on `topic` (resolved).
    pub fn subscription<M: RosMessage + DeserializeOwned + 'static>(
        &mut self,
        topic: &str,
        qos: &QosProfile,
    ) -> Result<Subscription<M>, NodeError> {
        let full = self.resolve(topic);
        let t = self
            .node
            .create_topic(
                &Self::ros_name(&full)?,
                MessageTypeName::new(M::PACKAGE, M::NAME),
                qos,
            )
            .map_err(|e| NodeError::Ros(format!("topic {full}: {e:?}")))?;
        self.node
            .create_subscription::<M>(&t, Some(qos.clone()))
            .map_err(|e| NodeError::Ros(format!("subscription {full}: {e:?}")))
    }

    /// A stage's `controller` node in namespace `ns`, managed ([`Shell::manage`]): the shell,
    /// its live parameters and their start-up values with their version.
    pub fn start_controller<T>(
        ns: &str,
        argv: &[String],
        validate: crate::params::Validate<T>,
        stop: Arc<AtomicBool>,
    ) -> Result<(Shell, LiveParams<T>, (T, u64)), NodeError>
    where
        T: Serialize + DeserializeOwned + Clone + Send + 'static,
    {
        let (mut sh, params) = Shell::start::<T>("controller", ns, argv, validate, stop)?;
        sh.manage()?;
        let start = params.get();
        Ok((sh, params, start))
    }

    /// Make this a managed (lifecycle) node: the REP-2006 services and `transition_event`
    /// under its name. With `--managed` on the command line it starts unconfigured and waits
    /// to be configured and activated; otherwise it starts active, as an unmanaged node.
    pub fn manage(&mut self) -> Result<(), NodeError> {
        let fqn = format!("{}/{}", self.namespace.trim_end_matches('/'), self.name);
        let managed = self.args.other.iter().any(|a| a == "--managed");
        let qos = reliable_qos();
        macro_rules! server {
            ($service:literal, $ty:literal) => {{
                let name = Name::new(&fqn, $service)
                    .map_err(|e| NodeError::Ros(format!("service {fqn}/{}: {e:?}", $service)))?;
                self.node
                    .create_server(
                        ServiceMapping::Enhanced,
                        &name,
                        &ServiceTypeName::new("lifecycle_msgs", $ty),
                        qos.clone(),
                        qos.clone(),
                    )
                    .map_err(|e| NodeError::Ros(format!("service {fqn}/{}: {e:?}", $service)))?
            }};
        }
        let servers = Servers {
            change_state: server!("change_state", "ChangeState"),
            get_state: server!("get_state", "GetState"),
            get_available_states: server!("get_available_states", "GetAvailableStates"),
            get_available_transitions: server!(
                "get_available_transitions",
                "GetAvailableTransitions"
            ),
            get_transition_graph: server!("get_transition_graph", "GetAvailableTransitions"),
        };
        let events =
            Self::make_publisher(&mut self.node, &format!("{fqn}/transition_event"), &qos)?;
        let lc = Lifecycle::serve(&self.name, servers, events, managed)
            .map_err(|e| NodeError::Ros(format!("lifecycle thread of {fqn}: {e}")))?;
        self.lifecycle = Some(lc);
        Ok(())
    }

    /// Whether the node may drive its outputs: always for an unmanaged node, in the active
    /// state for a managed one. Reports the lifecycle transitions since the last call on
    /// /diagnostics and rosout.
    pub fn active(&self) -> bool {
        let Some(lc) = &self.lifecycle else {
            return true;
        };
        for (ok, what) in lc.take_events() {
            let level = if ok {
                DiagnosticStatus::OK
            } else {
                DiagnosticStatus::WARN
            };
            self.diagnose(self.now(), level, &what, &[]);
        }
        lc.active()
    }

    /// Whether the node follows /clock (`-p use_sim_time:=true`).
    pub fn use_sim_time(&self) -> bool {
        self.use_sim_time
    }

    /// Node time [s]: ROS time, as rclcpp's node clock gives it: /clock under `use_sim_time`,
    /// else the system clock (seconds since the Unix epoch), so that the stamps of every node
    /// (and of rclcpp nodes on the same machine) are on one clock.
    pub fn now(&self) -> f64 {
        if self.use_sim_time {
            self.node.time_now().to_nanos() as f64 * 1e-9
        } else {
            crate::messages::system_time_s()
        }
    }

    /// Wait for the next tick of `rate`: on the wall clock, or under `use_sim_time` until
    /// /clock has advanced one period (so the node follows a simulation running faster or
    /// slower than real time). Returns the lateness of this tick [s] (wall clock only).
    pub fn tick(&self, rate: &mut Rate) -> f64 {
        if !self.use_sim_time {
            return rate.wait();
        }
        let period = rate.period.as_secs_f64();
        let next = rate.sim_next.get_or_insert(self.now() + period);
        let target = *next;
        while self.now() < target && !self.stopping() {
            std::thread::sleep(Duration::from_micros(50));
        }
        *next = target + period;
        if self.now() > *next + 10.0 * period {
            // Clock jumped (bag restart, reset): resynchronise.
            *next = self.now() + period;
        }
        0.0
    }

    /// Whether the node should stop.
    pub fn stopping(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }

    /// Publish one diagnostic status for this node (level OK/WARN/ERROR/STALE).
    pub fn diagnose(&self, t: f64, level: u8, message: &str, values: &[(&str, String)]) {
        // Events (not the periodic "running") also go to /rosout, where `ros2 run`-style
        // tooling and rqt_console look for them.
        if level != DiagnosticStatus::OK || message != "running" {
            let lvl = match level {
                DiagnosticStatus::OK => ros2_client::log::LogLevel::Info,
                DiagnosticStatus::WARN => ros2_client::log::LogLevel::Warn,
                _ => ros2_client::log::LogLevel::Error,
            };
            ros2_client::rosout!(self.node, lvl, "{}", message);
        }
        let status = DiagnosticStatus {
            level,
            name: format!("{}/{}", self.namespace.trim_end_matches('/'), self.name),
            message: message.into(),
            hardware_id: "flexstage-sim".into(),
            values: values
                .iter()
                .map(|(k, v)| KeyValue {
                    key: (*k).into(),
                    value: v.clone(),
                })
                .chain(std::iter::once(KeyValue {
                    key: "dropped_publishes".into(),
                    value: self.dropped_publishes().to_string(),
                }))
                .collect(),
        };
        self.sent(self.diagnostics.publish(DiagnosticArray {
            header: header(t, ""),
            status: vec![status],
        }));
    }

    /// Count `publish`'s result when it failed: the message is lost, and the count
    /// (`dropped_publishes` on every /diagnostics status of the node) says so.
    pub fn sent<T, E>(&self, published: Result<T, E>) {
        if published.is_err() {
            self.dropped_publishes.fetch_add(1, Ordering::Relaxed);
        }
    }

    /// How many messages this node's publishers refused so far.
    pub fn dropped_publishes(&self) -> u64 {
        self.dropped_publishes.load(Ordering::Relaxed)
    }
}
