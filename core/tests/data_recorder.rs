//! Data recorder: ring and trigger semantics with hand-counted sample indices, refusals, and
//! the dump as the CSV `discover` reads.

use flexstage_core::data_recorder::{DataRecorder, RecorderError, Signal, State, Trigger};
use flexstage_core::discovery::csv;
use flexstage_core::timeseries::ChannelKind;

const DT: f64 = 1.0 / 1240.0;

fn sig(kind: ChannelKind, name: &str) -> Signal {
    Signal {
        kind,
        name: name.into(),
        unit: "m".into(),
    }
}

fn two() -> Vec<Signal> {
    vec![
        sig(ChannelKind::Aux, "setpoint_x"),
        sig(ChannelKind::Measurement, "probe_1"),
    ]
}

/// Push samples i = from..to with values (f(i), −f(i)) at t = i·DT.
fn feed(r: &mut DataRecorder, from: usize, to: usize, f: impl Fn(usize) -> f64) {
    for i in from..to {
        r.push(i as f64 * DT, &[f(i), -f(i)]).unwrap();
    }
}

fn indices(r: &DataRecorder) -> Vec<usize> {
    r.dump()
        .time
        .iter()
        .map(|t| (t / DT).round() as usize)
        .collect()
}

#[test]
fn without_a_trigger_the_ring_keeps_the_last_n_points() {
    let mut r = DataRecorder::new(two(), 5, 0, Trigger::None).unwrap();
    feed(&mut r, 0, 12, |i| i as f64);
    assert_eq!(indices(&r), vec![7, 8, 9, 10, 11]);
    assert_eq!(
        r.dump().channels[1].values,
        vec![-7.0, -8.0, -9.0, -10.0, -11.0]
    );
    assert_eq!(r.state(), State::Armed);
}

#[test]
fn threshold_trigger_keeps_the_pre_trigger_part_and_completes_at_n() {
    let mut r = DataRecorder::new(
        two(),
        10,
        3,
        Trigger::Threshold {
            signal: 0,
            level: 20.5,
            rising: true,
        },
    )
    .unwrap();
    feed(&mut r, 0, 21, |i| i as f64);
    assert_eq!(r.state(), State::Armed);
    assert_eq!(indices(&r), vec![18, 19, 20]); // armed: the last 3
    feed(&mut r, 21, 40, |i| i as f64);
    // Sample 21 is the first at or above 20.5: 3 before it, it, 6 after.
    assert_eq!(indices(&r), (18..28).collect::<Vec<_>>());
    assert_eq!(r.state(), State::Complete);
    assert_eq!(r.trigger_time(), Some(21.0 * DT));
    assert_eq!(r.not_recorded, 12); // samples 28..40 offered after completion, counted
                                    // Falling crossing does not fire a rising trigger; re-armed, a new record starts.
    r.rearm();
    feed(&mut r, 40, 60, |i| 60.0 - i as f64);
    assert_eq!(r.state(), State::Armed);
}

#[test]
fn step_and_external_triggers_fire_on_the_right_sample() {
    let mut r = DataRecorder::new(
        two(),
        4,
        1,
        Trigger::Step {
            signal: 0,
            min_step: 1e-6,
        },
    )
    .unwrap();
    feed(
        &mut r,
        0,
        50,
        |i| if i < 30 { 0.1e-6 * i as f64 } else { 5e-6 },
    );
    assert_eq!(indices(&r), vec![29, 30, 31, 32]);
    let mut r = DataRecorder::new(two(), 4, 2, Trigger::external()).unwrap();
    feed(&mut r, 0, 41, |i| i as f64);
    r.fire(); // e.g. the wave generator's start event, after sample 40
    feed(&mut r, 41, 50, |i| i as f64);
    assert_eq!(indices(&r), vec![39, 40, 41, 42]);
    assert_eq!(r.trigger_time(), Some(41.0 * DT));
}

#[test]
fn bad_samples_and_configurations_are_refused_by_name() {
    let mut r = DataRecorder::new(two(), 4, 0, Trigger::None).unwrap();
    r.push(0.0, &[1.0, 2.0]).unwrap();
    let e = r.push(DT, &[f64::NAN, 2.0]).unwrap_err();
    assert!(e.to_string().contains("setpoint_x is NaN"), "{e}");
    assert!(matches!(
        r.push(0.0, &[1.0, 2.0]),
        Err(RecorderError::Sample { .. })
    ));
    assert!(r
        .push(DT, &[1.0])
        .unwrap_err()
        .to_string()
        .contains("1 values for 2 signals"));
    assert_eq!((r.refused, r.len()), (3, 1));
    let cfg = |points, pre, t: Trigger, s: Vec<Signal>| {
        DataRecorder::new(s, points, pre, t)
            .unwrap_err()
            .to_string()
    };
    assert!(cfg(0, 0, Trigger::None, two()).contains("points = 0"));
    assert!(cfg(300_000, 0, Trigger::None, two()).contains("262144"));
    assert!(cfg(4, 4, Trigger::None, two()).contains("pre_trigger = 4"));
    assert!(cfg(
        4,
        0,
        Trigger::Step {
            signal: 2,
            min_step: 1.0
        },
        two()
    )
    .contains("signal 2 of 2"));
    let twice = vec![
        sig(ChannelKind::Command, "ppca_1"),
        sig(ChannelKind::Command, "ppca_1"),
    ];
    assert!(
        cfg(4, 0, Trigger::None, twice).contains("recorder.signals = cmd:ppca_1 is chosen twice")
    );
}

#[test]
fn the_dump_is_the_csv_discover_reads() {
    let signals = vec![
        sig(ChannelKind::Command, "ppca_1"),
        sig(ChannelKind::Measurement, "probe_1"),
        sig(ChannelKind::Aux, "error_x"),
    ];
    let mut r = DataRecorder::new(signals, 100, 10, Trigger::external()).unwrap();
    for i in 0..300 {
        if i == 50 {
            r.fire();
        }
        let t = i as f64 * DT;
        let c = 20e-6 * (std::f64::consts::TAU * 3.0 * t).sin();
        r.push(t, &[c, 1.1 * c + 3e-9, -0.1 * c]).unwrap();
    }
    let text = csv::write(&r.dump());
    assert!(
        text.starts_with("time,cmd:ppca_1[m],meas:probe_1[m],aux:error_x[m]\n"),
        "{}",
        &text[..80]
    );
    let back = csv::parse(&text, "dump.csv").unwrap();
    assert_eq!(back.len(), 100);
    assert!(
        (back.time[10] - 50.0 * DT).abs() < 1e-9,
        "trigger sample after the 10 pre-trigger ones"
    );
    let probe = &back
        .get(ChannelKind::Measurement, "probe_1")
        .unwrap()
        .values;
    let want = &r.dump().channels[1].values;
    assert!(probe
        .iter()
        .zip(want)
        .all(|(a, b)| (a - b).abs() <= 1e-12 * b.abs().max(1e-12)));
}

/// `recorder.*` parameters pick signals from a catalogue by name; the trigger watches the
/// named signal at its place in the chosen list (here probe_1 first, then setpoint_x).
#[test]
fn parameters_pick_signals_by_name_and_name_what_they_refuse() {
    use flexstage_core::data_recorder::RecorderParams;
    let catalogue = two();
    let off = RecorderParams::default();
    assert!(off.build(&catalogue).unwrap().is_none());
    let p = RecorderParams {
        enabled: true,
        signals: vec!["probe_1".into(), "setpoint_x".into()],
        points: 10,
        pre_trigger: 3,
        trigger: "threshold".into(),
        trigger_signal: "setpoint_x".into(),
        trigger_level: 0.5,
        trigger_rising: true,
        dump_path: String::new(),
    };
    let mut r = p.build(&catalogue).unwrap().expect("on");
    let names: Vec<&str> = r.signals().iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["probe_1", "setpoint_x"]);
    // probe_1 crosses 0.5 first (sample 2) but only setpoint_x (crossing at sample 6) counts.
    for i in 0..20 {
        let t = i as f64 * DT;
        r.push(
            t,
            &[
                if i >= 2 { 1.0 } else { 0.0 },
                if i >= 6 { 1.0 } else { 0.0 },
            ],
        )
        .unwrap();
    }
    assert_eq!(indices(&r), (3..13).collect::<Vec<_>>());
    let bad = |q: RecorderParams| q.build(&catalogue).unwrap_err().to_string();
    let e = bad(RecorderParams {
        signals: vec!["nonsense".into()],
        ..p.clone()
    });
    assert!(
        e.contains("recorder.signals") && e.contains("nonsense"),
        "{e}"
    );
    let e = bad(RecorderParams {
        signals: vec!["probe_1".into()],
        ..p.clone()
    });
    assert!(e.contains("recorder.trigger_signal"), "{e}");
    let e = bad(RecorderParams {
        trigger: "sometimes".into(),
        ..p.clone()
    });
    assert!(e.contains("recorder.trigger"), "{e}");
    let e = bad(RecorderParams {
        points: 300_000,
        ..p.clone()
    });
    assert!(e.contains("recorder.points"), "{e}");
    let e = bad(RecorderParams {
        pre_trigger: 10,
        ..p
    });
    assert!(e.contains("pre_trigger"), "{e}");
}
