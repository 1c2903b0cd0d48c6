//! The topics every node set has, with what differs per stage (content, ends, rate) as
//! arguments: one declaration of each topic's type, fixed ends and QoS.

use flexstage_msgs::{
    ActuatorCommand, ActuatorState, Clock, DiagnosticArray, JointState, PoseStamped,
    SensorReadings, TaskCommand,
};

use super::{ty, Qos, Topic, EVERY_NODE, USER};

/// The nodes (roles) at one end of a topic, or [`USER`] / [`EVERY_NODE`].
type Ends = &'static [&'static str];

pub(super) const DIAGNOSTICS: Topic = Topic {
    name: "/diagnostics",
    ty: ty::<DiagnosticArray>(),
    content: "status, limits, watchdogs, loop statistics",
    publishers: &[EVERY_NODE],
    subscribers: &[USER],
    rate: "2 Hz + on events",
    qos: Qos::Reliable,
};

pub(super) const CLOCK: Topic = Topic {
    name: "/clock",
    ty: ty::<Clock>(),
    content: "simulated time, with `stage_sim -p publish_clock:=true`; followed by nodes started with `-p use_sim_time:=true`",
    publishers: &["stage_sim"],
    subscribers: &[EVERY_NODE, USER],
    rate: "every step",
    qos: Qos::Reliable,
};

pub(super) const fn setpoint(content: &'static str) -> Topic {
    Topic {
        name: "setpoint",
        ty: ty::<PoseStamped>(),
        content,
        publishers: &[USER, "trajectory"],
        subscribers: &["controller"],
        rate: "on demand",
        qos: Qos::Setpoint,
    }
}

pub(super) const fn wave_trigger(subscribers: &'static [&'static str]) -> Topic {
    Topic {
        name: "wave_trigger",
        ty: ty::<DiagnosticArray>(),
        content: "wave generator trigger events (cycle_start, point, end; cycle, tick), stamped like their tick's set-point",
        publishers: &["trajectory"],
        subscribers,
        rate: "on demand",
        qos: Qos::Reliable,
    }
}

/// `pose`: the fused pose, from sensor_fusion.
pub(super) const fn pose(content: &'static str, subscribers: Ends, rate: &'static str) -> Topic {
    Topic {
        name: "pose",
        ty: ty::<PoseStamped>(),
        content,
        publishers: &["sensor_fusion"],
        subscribers,
        rate,
        qos: Qos::Sensor,
    }
}

/// `task_command`: the controller's task-space command to kinematics.
pub(super) const fn task_command(content: &'static str, rate: &'static str) -> Topic {
    Topic {
        name: "task_command",
        ty: ty::<TaskCommand>(),
        content,
        publishers: &["controller"],
        subscribers: &["kinematics"],
        rate,
        qos: Qos::Reliable,
    }
}

/// `on_target`: the controller's per-axis on-target report, for the user.
pub(super) const fn on_target(content: &'static str, rate: &'static str) -> Topic {
    Topic {
        name: "on_target",
        ty: ty::<DiagnosticArray>(),
        content,
        publishers: &["controller"],
        subscribers: &[USER],
        rate,
        qos: Qos::Reliable,
    }
}

/// `actuator_command`: kinematics' joint-space command.
pub(super) const fn actuator_command(
    content: &'static str,
    subscribers: Ends,
    rate: &'static str,
) -> Topic {
    Topic {
        name: "actuator_command",
        ty: ty::<ActuatorCommand>(),
        content,
        publishers: &["kinematics"],
        subscribers,
        rate,
        qos: Qos::Reliable,
    }
}

/// `actuator_state`: what the driver applies.
pub(super) const fn actuator_state(
    content: &'static str,
    publishers: Ends,
    subscribers: Ends,
    rate: &'static str,
) -> Topic {
    Topic {
        name: "actuator_state",
        ty: ty::<ActuatorState>(),
        content,
        publishers,
        subscribers,
        rate,
        qos: Qos::Sensor,
    }
}

/// `sensors`: the simulated stage's raw readings.
pub(super) const fn sensors(content: &'static str, subscribers: Ends, rate: &'static str) -> Topic {
    Topic {
        name: "sensors",
        ty: ty::<SensorReadings>(),
        content,
        publishers: &["stage_sim"],
        subscribers,
        rate,
        qos: Qos::Sensor,
    }
}

/// `joint_states`: the simulated stage's URDF joints, for the user (RViz).
pub(super) const fn joint_states(content: &'static str, rate: &'static str) -> Topic {
    Topic {
        name: "joint_states",
        ty: ty::<JointState>(),
        content,
        publishers: &["stage_sim"],
        subscribers: &[USER],
        rate,
        qos: Qos::Sensor,
    }
}
