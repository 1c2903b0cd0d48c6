//! The planar `controller`'s data recorder (issue 17 part 4, docs/servo.md): the `recorder.*`
//! parameters choose signals from [`catalogue`] (set-point, reference, pose, error, task
//! command, PPCA commands, probe readings), sampled once per pose (the servo rate) into the
//! core ring with its trigger; `wave` triggers on the trajectory node's `wave_trigger`
//! cycle starts. Setting `recorder.dump_path`, or calling `~/recorder/dump`
//! (std_srvs/Trigger), writes the record there: a `.csv` as `flexstage discover --data`
//! reads it, any other path a rosbag2 bag it reads as well. Changing any other `recorder.*`
//! parameter re-arms.

use flexstage_core::data_recorder::{DataRecorder, RecorderParams, Signal};
use flexstage_core::discovery::csv;
use flexstage_core::stages::planar_3dof::recorder_signals::{catalogue, positions, PeriodSignals};
use flexstage_core::stages::planar_3dof::setup::ControllerParams;
use flexstage_msgs::{ActuatorCommand, DiagnosticArray, DiagnosticStatus, SensorReadings};
use ros2_client::Subscription;

use crate::shell::Shell;
use crate::trigger_service::{self, TriggerServer};
use crate::NodeError;

/// The live-parameter check of `recorder.*` (the signal names against the catalogue).
pub fn check(p: &ControllerParams) -> Result<(), String> {
    p.recorder
        .build(&catalogue())
        .map(|_| ())
        .map_err(|e| e.to_string())
}

/// How a subscription of the recorder is made (declared by the controller, which owns the
/// endpoints of its node).
pub type Subscribe<M> = fn(&mut Shell) -> Result<Subscription<M>, NodeError>;

/// The subscriptions the recorder reads beyond the controller's own. The PPCA commands and
/// probe readings are subscribed only while the armed record has a signal of theirs: each
/// subscriber is another copy of a 1.24 kHz stream on the wire (through a slow link it was
/// enough to starve the drivers' watchdog).
pub struct Inputs {
    /// The trajectory node's wave trigger events.
    pub wave: Subscription<DiagnosticArray>,
    /// Subscribes `actuator_command` (kinematics' PPCA commands).
    pub subscribe_actuator: Subscribe<ActuatorCommand>,
    /// Subscribes `sensors` (stage_sim's probe readings).
    pub subscribe_sensors: Subscribe<SensorReadings>,
    actuator: Option<Subscription<ActuatorCommand>>,
    sensors: Option<Subscription<SensorReadings>>,
}

impl Inputs {
    /// `wave` with the two lazily made subscriptions, none made yet.
    pub fn new(
        wave: Subscription<DiagnosticArray>,
        subscribe_actuator: Subscribe<ActuatorCommand>,
        subscribe_sensors: Subscribe<SensorReadings>,
    ) -> Self {
        Inputs {
            wave,
            subscribe_actuator,
            subscribe_sensors,
            actuator: None,
            sensors: None,
        }
    }

    /// Subscribe to what `rec` records and drop what it does not.
    fn follow(&mut self, sh: &mut Shell, rec: &Option<DataRecorder>) -> Result<(), NodeError> {
        let uses = |prefix: &str| {
            rec.as_ref()
                .is_some_and(|r| r.signals().iter().any(|s| s.name.starts_with(prefix)))
        };
        match (uses("ppca_"), self.actuator.is_some()) {
            (true, false) => self.actuator = Some((self.subscribe_actuator)(sh)?),
            (false, true) => self.actuator = None,
            _ => {}
        }
        match (uses("probe_"), self.sensors.is_some()) {
            (true, false) => self.sensors = Some((self.subscribe_sensors)(sh)?),
            (false, true) => self.sensors = None,
            _ => {}
        }
        Ok(())
    }
}

/// The recorder with its inputs beyond the controller's own.
pub struct PlanarRecorder {
    rec: Option<DataRecorder>,
    /// Catalogue position of each recorded signal (found once per record, not per sample).
    index: Vec<Option<usize>>,
    params: RecorderParams,
    catalogue: Vec<Signal>,
    ppca: [f64; 3],
    probe: [f64; 3],
    /// The recorded values of one period (reused: the servo rate is 1.24 kHz).
    values: Vec<f64>,
    inputs: Inputs,
    /// `~/recorder/dump` (std_srvs/Trigger): dump to `recorder.dump_path` on request.
    dump_service: TriggerServer,
}

/// Values of `names` found in (`name`, `value`) pairs, into `out` (others left as they were).
fn latest(out: &mut [f64; 3], prefix: &str, name: &[String], value: &[f64]) {
    for (n, v) in name.iter().zip(value) {
        let i = n
            .strip_prefix(prefix)
            .and_then(|s| s.parse::<usize>().ok())
            .filter(|i| (1..=3).contains(i));
        if let Some(i) = i {
            out[i - 1] = *v;
        }
    }
}

/// The catalogue position of each signal `rec` records.
fn index_of(rec: &Option<DataRecorder>) -> Vec<Option<usize>> {
    rec.as_ref().map_or(Vec::new(), |r| positions(r.signals()))
}

impl PlanarRecorder {
    /// The recorder of `p` on `inputs`, subscribed to what it records.
    pub fn new(sh: &mut Shell, mut inputs: Inputs, p: &RecorderParams) -> Result<Self, NodeError> {
        let catalogue = catalogue();
        let rec = p
            .build(&catalogue)
            .map_err(|e| NodeError::Core(e.to_string()))?;
        let index = index_of(&rec);
        inputs.follow(sh, &rec)?;
        let dump_service = trigger_service::server(sh, "recorder/dump")?;
        Ok(PlanarRecorder {
            rec,
            index,
            params: p.clone(),
            catalogue,
            ppca: [0.0; 3],
            probe: [0.0; 3],
            values: Vec::new(),
            inputs,
            dump_service,
        })
    }

    /// Apply `np`: a changed record re-arms (a fresh ring); a new dump path writes.
    pub fn retune(&mut self, sh: &mut Shell, t: f64, np: &RecorderParams) -> Result<(), NodeError> {
        if !np.same_record(&self.params) {
            self.rec = np
                .build(&self.catalogue)
                .map_err(|e| NodeError::Core(e.to_string()))?;
            self.index = index_of(&self.rec);
            self.inputs.follow(sh, &self.rec)?;
            let what = match &self.rec {
                Some(r) => format!(
                    "data recorder armed: {} signals, trigger {}",
                    r.signals().len(),
                    np.trigger
                ),
                None => "data recorder off".into(),
            };
            sh.diagnose(t, DiagnosticStatus::OK, &what, &[]);
        }
        if !np.dump_path.is_empty() && np.dump_path != self.params.dump_path {
            // The outcome is on /diagnostics; a parameter set has no answer to carry it.
            let _reported = self.dump(sh, t, &np.dump_path);
        }
        self.params = np.clone();
        Ok(())
    }

    /// Answer `~/recorder/dump` requests: each writes the record to `recorder.dump_path`
    /// (refused while it is empty, or when a bag directory of that name exists).
    pub fn serve(&self, sh: &Shell, t: f64) {
        let path = &self.params.dump_path;
        let served = trigger_service::serve(&self.dump_service, || {
            if path.is_empty() {
                Err("recorder.dump_path is empty: set it to a .csv file or a bag directory".into())
            } else {
                self.dump(sh, t, path)
            }
        });
        if let Err(e) = served {
            sh.diagnose(
                t,
                DiagnosticStatus::WARN,
                &format!("recorder/dump: {e}"),
                &[],
            );
        }
    }

    /// Take the latest PPCA commands and probe readings; fire on a wave cycle start.
    pub fn take_inputs(&mut self) {
        if let Some(sub) = &self.inputs.actuator {
            while let Ok(Some((m, _))) = sub.take() {
                latest(&mut self.ppca, "ppca_", &m.name, &m.setpoint);
            }
        }
        if let Some(sub) = &self.inputs.sensors {
            while let Ok(Some((m, _))) = sub.take() {
                latest(&mut self.probe, "probe_", &m.name, &m.value);
            }
        }
        while let Ok(Some((m, _))) = self.inputs.wave.take() {
            if m.status.iter().any(|s| s.message == "cycle_start") {
                if let Some(r) = &mut self.rec {
                    r.fire();
                }
            }
        }
    }

    /// Offer the period's sample at `t` [s] (`s` without the PPCA commands and probe
    /// readings, which the recorder keeps itself; a refused one is counted by the recorder).
    pub fn sample(&mut self, t: f64, s: &PeriodSignals) {
        let Some(r) = &mut self.rec else { return };
        let s = PeriodSignals {
            ppca: self.ppca,
            probe: self.probe,
            ..*s
        };
        s.pick(&self.index, &mut self.values);
        let _refused_and_counted = r.push(t, &self.values);
    }

    /// Write the record to `path`: a `.csv` file as `flexstage discover --data` reads it
    /// (through a temporary file, so a reader never sees half of it), anything else a rosbag2
    /// bag directory shaped like a node-set recording (`crate::record_dump`; never over an
    /// existing one). The outcome on /diagnostics, and returned (Ok: what was written).
    pub fn dump(&self, sh: &Shell, t: f64, path: &str) -> Result<String, String> {
        let Some(r) = &self.rec else {
            let why = format!("data recorder off: nothing dumped to {path}");
            sh.diagnose(t, DiagnosticStatus::WARN, &why, &[]);
            return Err(why);
        };
        let node = format!("{}/controller", sh.namespace.trim_end_matches('/'));
        let summary = r.summary(&node, &self.params.trigger);
        let is_csv = std::path::Path::new(path)
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
        let done = if is_csv {
            let text = format!("# {summary}\n{}", csv::write(&r.dump()));
            let tmp = format!("{path}.part");
            std::fs::write(&tmp, text)
                .and_then(|_| std::fs::rename(&tmp, path))
                .map_err(|e| e.to_string())
        } else {
            let custom = [("flexstage_data_recorder".to_string(), summary.clone())].into();
            crate::record_dump::write_bag(
                std::path::Path::new(path),
                &sh.namespace,
                "controller",
                &r.dump(),
                &custom,
            )
            .map(|_| ())
        };
        let values = [
            ("samples", r.len().to_string()),
            ("trigger_time_s", r.trigger_time_text()),
            ("state", r.state().label().to_string()),
        ];
        match done {
            Ok(()) => {
                let what = format!("data recorder dumped to {path}");
                sh.diagnose(t, DiagnosticStatus::OK, &what, &values);
                Ok(format!("{what}: {summary}"))
            }
            Err(e) => {
                let why = format!("data recorder: writing {path} failed: {e}");
                sh.diagnose(t, DiagnosticStatus::ERROR, &why, &values);
                Err(why)
            }
        }
    }
}
