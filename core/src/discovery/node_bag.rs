//! A record of the node suite (a bag of `flexstage launch <stage>`: `actuator_command`,
//! `sensors`, `pose`, `actuator_state`, converted by `analyse::bag_to_series`) put onto a replay
//! model's channels. The node suite and the replay models name some quantities differently
//! (docs/discovery.md, "Node-suite bags"); a model channel the record lacks is taken from the
//! node suite's equivalent, and each such choice is said in a note:
//!
//! | model | model channel | from the node suite's | why |
//! |---|---|---|---|
//! | `tripod_3axis` | `meas:platform_z`, `meas:platform_theta_x`, `meas:platform_theta_y` [m, rad] | `meas:z`, `meas:theta_x`, `meas:theta_y` (`pose`, sensor_fusion's estimate) | the replay's sensors are the fused platform coordinates; the raw `sg_*`/`accel_*` are not model channels |
//! | `hexapod_6dof` | `meas:probe1..6` [m] | `meas:probe_1..6` (`sensors`) | the params' names vs the node suite's |
//! | `hexapod_6dof` | `cmd:leg1..6_actuator` [Pa] | `meas:gauge_1..6` [Pa], the measured leg pressures (`sensors`) | the suite's `actuator_command` is the leg loops' elongation reference [m]; the replay is the legs' pressure → elongation map (Eq. 1), driven, as the paper's data are, by the pressure in each leg |
//!
//! A channel already present in the model's name and unit is never replaced (a CSV or a bag
//! written for the model replays as it is).

use super::model::ReplayModel;
use crate::timeseries::{Channel, ChannelKind, TimeSeries};

/// One way to obtain a model channel from a node-suite channel.
struct Source {
    kind: ChannelKind,
    name: String,
    unit: &'static str,
    from_kind: ChannelKind,
    from_name: String,
    why: &'static str,
}

/// The node suite's equivalents of `model`'s channels (module table).
fn sources(model: &ReplayModel) -> Vec<Source> {
    use ChannelKind::{Command, Measurement};
    match model.id.as_str() {
        "tripod_3axis" => [("platform_z", "z", "m"), ("platform_theta_x", "theta_x", "rad")]
            .into_iter()
            .chain([("platform_theta_y", "theta_y", "rad")])
            .map(|(to, from, unit)| Source {
                kind: Measurement,
                name: to.into(),
                unit,
                from_kind: Measurement,
                from_name: from.into(),
                why: "sensor_fusion's platform pose (`pose`)",
            })
            .collect(),
        "hexapod_6dof" => (1..=6)
            .flat_map(|i| {
                [
                    Source {
                        kind: Measurement,
                        name: format!("probe{i}"),
                        unit: "m",
                        from_kind: Measurement,
                        from_name: format!("probe_{i}"),
                        why: "the node suite's probe name",
                    },
                    Source {
                        kind: Command,
                        name: format!("leg{i}_actuator"),
                        unit: "Pa",
                        from_kind: Measurement,
                        from_name: format!("gauge_{i}"),
                        why: "the measured leg pressure drives the pressure → elongation replay \
                              (the bag's actuator_command is the leg loop's elongation reference [m], \
                              kept as aux)",
                    },
                ]
            })
            .collect(),
        _ => Vec::new(),
    }
}

/// `ts` with every model channel it lacks (in the model's unit) taken from the node suite's
/// equivalent; a channel of the model's name in another unit is kept as `aux:<name>.recorded`
/// (so the replay never reads it as the model's quantity). Returns the series and one note per
/// channel taken.
pub fn to_model_channels(ts: &TimeSeries, model: &ReplayModel) -> (TimeSeries, Vec<String>) {
    let mut out = ts.clone();
    let mut notes = Vec::new();
    for s in sources(model) {
        if ts.get(s.kind, &s.name).is_some_and(|c| c.unit == s.unit) {
            continue;
        }
        let Some(from) = ts
            .get(s.from_kind, &s.from_name)
            .filter(|c| c.unit == s.unit)
        else {
            continue;
        };
        if let Some(c) = out
            .channels
            .iter_mut()
            .find(|c| c.kind == s.kind && c.name == s.name)
        {
            c.kind = ChannelKind::Aux;
            c.name = format!("{}.recorded", s.name);
        }
        out.channels.push(Channel {
            kind: s.kind,
            name: s.name.clone(),
            unit: s.unit.to_string(),
            values: from.values.clone(),
        });
        notes.push(format!(
            "{}:{} [{}] taken from {}:{} ({})",
            s.kind.prefix(),
            s.name,
            s.unit,
            s.from_kind.prefix(),
            s.from_name,
            s.why
        ));
    }
    (out, notes)
}
