//! What paper 000's controller can record in one servo period (the data recorder's signal
//! catalogue of the planar stage) and the recorded signals' values picked from a period, in the
//! record's order. The node only gathers the values; which is which lives here.

use crate::data_recorder::Signal;
use crate::timeseries::ChannelKind;

/// Everything the controller knows in one period [m, m, rad per task triple; m per PPCA and
/// probe], in catalogue order.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PeriodSignals {
    /// Accepted set-point x, y [m], θz [rad].
    pub setpoint: [f64; 3],
    /// Slew-limited reference [m, m, rad].
    pub reference: [f64; 3],
    /// Fused pose [m, m, rad].
    pub pose: [f64; 3],
    /// Set-point − pose [m, m, rad].
    pub error: [f64; 3],
    /// Task command sent [m, m, rad].
    pub command: [f64; 3],
    /// Latest PPCA commands (kinematics' output) [m].
    pub ppca: [f64; 3],
    /// Latest probe readings [m].
    pub probe: [f64; 3],
}

/// Task triples and per-chain signals of the catalogue, in its order.
const TASK: [(&str, ChannelKind); 5] = [
    ("setpoint", ChannelKind::Aux),
    ("reference", ChannelKind::Aux),
    ("pose", ChannelKind::Measurement),
    ("error", ChannelKind::Aux),
    ("command", ChannelKind::Aux),
];
const CHAINS: [(&str, ChannelKind); 2] = [
    ("ppca", ChannelKind::Command),
    ("probe", ChannelKind::Measurement),
];

/// Every signal the planar controller can record (name, kind, SI unit), in the order of
/// [`PeriodSignals::all`].
pub fn catalogue() -> Vec<Signal> {
    let axes = [("x", "m"), ("y", "m"), ("theta", "rad")];
    let task = TASK.iter().flat_map(|&(group, kind)| {
        axes.iter().map(move |(a, unit)| Signal {
            kind,
            name: format!("{group}_{a}"),
            unit: (*unit).into(),
        })
    });
    let chains = CHAINS.iter().flat_map(|&(prefix, kind)| {
        (1..=3).map(move |i| Signal {
            kind,
            name: format!("{prefix}_{i}"),
            unit: "m".into(),
        })
    });
    task.chain(chains).collect()
}

/// Where each of `signals` sits in the [`catalogue`] (None: not a catalogue signal).
pub fn positions(signals: &[Signal]) -> Vec<Option<usize>> {
    let cat = catalogue();
    signals
        .iter()
        .map(|sig| cat.iter().position(|c| c.name == sig.name))
        .collect()
}

impl PeriodSignals {
    /// Every value, in catalogue order.
    pub fn all(&self) -> [f64; 21] {
        let groups = [
            self.setpoint,
            self.reference,
            self.pose,
            self.error,
            self.command,
            self.ppca,
            self.probe,
        ];
        let mut out = [0.0; 21];
        for (k, g) in groups.iter().enumerate() {
            out[3 * k..3 * k + 3].copy_from_slice(g);
        }
        out
    }

    /// The values at `positions` (from [`positions`]) into `out`; NaN where a signal is not in
    /// the catalogue.
    pub fn pick(&self, positions: &[Option<usize>], out: &mut Vec<f64>) {
        let all = self.all();
        out.clear();
        out.extend(positions.iter().map(|i| i.map_or(f64::NAN, |i| all[i])));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn catalogue_order_is_the_order_of_the_values() {
        let cat = catalogue();
        assert_eq!(cat.len(), 21);
        let s = PeriodSignals {
            pose: [1.0, 2.0, 3.0],
            probe: [7.0, 8.0, 9.0],
            ..Default::default()
        };
        let want = ["pose_y", "probe_3", "pose_theta"];
        let sigs: Vec<Signal> = want
            .iter()
            .map(|n| cat.iter().find(|c| c.name == *n).unwrap().clone())
            .collect();
        let mut out = Vec::new();
        s.pick(&positions(&sigs), &mut out);
        assert_eq!(out, [2.0, 9.0, 3.0]);
        assert_eq!(cat[6].kind, ChannelKind::Measurement);
        assert_eq!(cat[8].unit, "rad");
        assert_eq!(cat[15].kind, ChannelKind::Command);
    }
}
