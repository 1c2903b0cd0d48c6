//! `analyse` on bags: the bag of `flexstage demo --bag` gives the live run's circle metrics;
//! synthetic bags with known responses give back their overshoot, settling, scan error and
//! 1st-DLM variation.

use std::f64::consts::PI;
use std::path::PathBuf;
use std::process::Command;

use flexstage_analyse::{analyse_bag, preload_ratio, Options};
use flexstage_core::stages::planar_3dof::circle_run::{run_circle, LoopMode};
use flexstage_core::stages::planar_3dof::setup::PlanarSetup;
use flexstage_msgs::{
    ActuatorCommand, ActuatorState, Header, JointState, Point, Pose, PoseStamped, Quaternion, Time,
};
use flexstage_rosbag::qos::Reliability;
use flexstage_rosbag::{read_bag, BagWriter, TopicId, WriterOptions};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("flexstage-analyse-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn demo_bag_gives_the_live_run_numbers() {
    let dir = scratch("demo");
    let bag_dir = dir.join("circle8");
    let exe = env!("CARGO_BIN_EXE_flexstage");
    let out = Command::new(exe)
        .args(["demo", "--speed", "8", "--seed", "3", "--bag"])
        .arg(&bag_dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The live run, exactly as `demo` runs it.
    let s = PlanarSetup::embedded().unwrap();
    let cal = s.calibrate(3).unwrap();
    let mut plant = s.plant(3).unwrap();
    let cfg = s.circle_config(LoopMode::Closed, 8e-6, Some(cal));
    let live = run_circle(&mut plant, &s.kin, &cfg).unwrap();
    let bag = read_bag(&bag_dir).unwrap();
    let a = analyse_bag(&bag, &Options::default()).unwrap();
    let c = a.circle.clone().expect("the demo bag holds a circle");
    let (m, l) = (c.metrics, live.metrics);
    for (what, got, want) in [
        ("accuracy", m.tracking_accuracy_m, l.tracking_accuracy_m),
        ("precision", m.tracking_precision_m, l.tracking_precision_m),
        ("std", m.radial_std_m, l.radial_std_m),
        ("homing", m.homing_accuracy_m, l.homing_accuracy_m),
    ] {
        // 1e-14 m = 0.00001 nm: the bag stores the same doubles relative to home.
        assert!(
            (got - want).abs() < 1e-14,
            "{what}: bag {got:e} m, live {want:e} m"
        );
    }
    assert_eq!(c.revolution, live.revolution);
    assert_eq!(c.window, 6200);
    assert!((c.speed_m_s / 8e-6 - 1.0).abs() < 1e-7, "{}", c.speed_m_s);
    assert!((c.radius_m - live.radius).abs() < 1e-15);
    // The demo bag has no actuator_state/joint_states: no 1st-DLM number is invented.
    assert_eq!(c.first_dlm_variation_m, None);
    assert!(a.steps.is_empty() && a.scans.is_empty());
    // The CLI prints the same numbers and writes the figures.
    let plots = dir.join("plots");
    let out = Command::new(exe)
        .arg("analyse")
        .arg(&bag_dir)
        .arg("--plots")
        .arg(&plots)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        text.contains(&format!(
            "tracking precision  {:10.3} nm",
            l.tracking_precision_m * 1e9
        )),
        "{text}"
    );
    for f in [
        "circle_radial_error",
        "circle_polar_radius",
        "circle_roundness",
    ] {
        for ext in ["svg", "png"] {
            let p = plots.join(format!("{f}.{ext}"));
            assert!(
                std::fs::metadata(&p)
                    .map(|m| m.len() > 5000)
                    .unwrap_or(false),
                "{}",
                p.display()
            );
        }
    }
    let out = Command::new(exe)
        .args(["bag", "info"])
        .arg(&bag_dir)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && text.contains("1240.00") && text.contains("zstd"),
        "{text}"
    );
    assert!(
        text.contains(&format!("{}", live.samples.len())) && text.contains("seed: 3"),
        "{text}"
    );
    let e = Command::new(exe)
        .args(["analyse"])
        .arg(dir.join("nothing"))
        .output()
        .unwrap();
    assert!(!e.status.success() && String::from_utf8_lossy(&e.stderr).contains("no such bag"));
    let _ = std::fs::remove_dir_all(&dir);
}

fn pose(t: f64, p: [f64; 3]) -> PoseStamped {
    PoseStamped {
        header: Header {
            stamp: Time::from_secs(t),
            frame_id: "home".into(),
        },
        pose: Pose {
            position: Point {
                x: p[0],
                y: p[1],
                z: p[2],
            },
            orientation: Quaternion::default(),
        },
    }
}

fn write_pair(w: &mut BagWriter, ids: (TopicId, TopicId), t: f64, r: [f64; 3], y: [f64; 3]) {
    let ns = (t * 1e9).round() as u64;
    w.write(ids.0, ns, &pose(t, r)).unwrap();
    w.write(ids.1, ns, &pose(t, y)).unwrap();
}

fn topics(w: &mut BagWriter, ns: &str) -> (TopicId, TopicId) {
    (
        w.add_topic::<PoseStamped>(&format!("/{ns}/setpoint"), Reliability::Reliable, 10)
            .unwrap(),
        w.add_topic::<PoseStamped>(&format!("/{ns}/pose"), Reliability::BestEffort, 5)
            .unwrap(),
    )
}

#[test]
fn known_step_and_scan_responses_are_recovered() {
    let dir = scratch("synthetic");
    // Steps on z: 0 → 10 µm at 0.5 s → 0 at 2.5 s; y an underdamped second-order response
    // (ζ = 0.3, f_n = 20 Hz). Sampled at 1 kHz.
    let (zeta, wn, d) = (0.3, 2.0 * PI * 20.0, 10e-6);
    let wd = wn * (1.0f64 - zeta * zeta).sqrt();
    let unit = |t: f64| {
        if t <= 0.0 {
            0.0
        } else {
            1.0 - (-zeta * wn * t).exp() * ((wd * t).cos() + zeta * wn / wd * (wd * t).sin())
        }
    };
    let mut w = BagWriter::create(&dir.join("steps"), WriterOptions::default()).unwrap();
    let ids = topics(&mut w, "tripod_3axis");
    for k in 0..4500 {
        let t = k as f64 * 1e-3;
        let r = if (0.5..2.5).contains(&t) { d } else { 0.0 };
        let y = d * (unit(t - 0.5) - unit(t - 2.5));
        write_pair(&mut w, ids, t, [0.0, 0.0, r], [0.0, 0.0, y]);
    }
    w.finish().unwrap();
    let a = analyse_bag(&read_bag(&dir.join("steps")).unwrap(), &Options::default()).unwrap();
    assert!(a.circle.is_none() && a.scans.is_empty());
    assert_eq!(a.steps.len(), 2, "{:?}", a.steps);
    let overshoot = (-PI * zeta / (1.0f64 - zeta * zeta).sqrt()).exp(); // 37.23 %
                                                                        // On target: at least from the settling on, plus the in-band passes of the ringing.
                                                                        // 2 % band: the envelope e^(−ζω_n t)/√(1−ζ²) reaches 0.02 at 0.105 s; the response
                                                                        // last leaves the band within the last half-period before that.
    let t_env = (1.0 / (0.02 * (1.0f64 - zeta * zeta).sqrt())).ln() / (zeta * wn);
    for st in &a.steps {
        assert!(
            (st.metrics.overshoot / overshoot - 1.0).abs() < 0.005,
            "{st:?}"
        );
        let ts = st.metrics.settling_s.expect("settles");
        assert!(
            ts <= t_env + 1e-3 && ts >= t_env - PI / wd,
            "settling {ts} s, envelope {t_env} s"
        );
        assert!(
            st.on_target_s >= st.plateau_s - ts - 1e-3
                && st.on_target_s <= st.plateau_s - ts + 0.03,
            "{st:?}"
        );
        assert!((st.metrics.band - 0.02 * d).abs() < 1e-18);
    }
    assert_eq!((a.steps[0].from, a.steps[0].to), (0.0, d));
    // A scan r = A sin(2π f t), y = g·A sin(2π f t − φ) + a decaying start-up transient.
    let (amp, f, g, phi) = (100e-6, 5.0, 0.98, 0.05);
    let mut w = BagWriter::create(&dir.join("scan"), WriterOptions::default()).unwrap();
    let ids = topics(&mut w, "dfm_1dof");
    for k in 0..8000 {
        let t = k as f64 * 1e-3;
        let r = amp * (2.0 * PI * f * t).sin();
        let y = g * amp * (2.0 * PI * f * t - phi).sin() + 20e-6 * (-t / 0.3).exp();
        write_pair(&mut w, ids, t, [r, 0.0, 0.0], [y, 0.0, 0.0]);
    }
    w.finish().unwrap();
    let a = analyse_bag(&read_bag(&dir.join("scan")).unwrap(), &Options::default()).unwrap();
    assert_eq!(a.scans.len(), 1, "{:?}", a.scans);
    let sc = &a.scans[0];
    let steady = amp * (1.0 + g * g - 2.0 * g * phi.cos()).sqrt(); // A·|1 − g e^(−jφ)|
    assert!(
        (sc.max_error / steady - 1.0).abs() < 1e-3,
        "{} vs {steady}",
        sc.max_error
    );
    assert!((sc.frequency_hz - f).abs() < 1e-6);
    // First rising crossing at t = 0.2 s (t = 0 is no crossing), 15 periods of start-up.
    assert!((sc.from_s - 3.2).abs() < 1e-6 && sc.periods == 23, "{sc:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn circle_metrics_and_first_dlm_from_a_recorded_style_bag() {
    // A node-style bag: set-point circle (R = 25 µm at 8 µm/s, 6 s dwells), pose 5 nm outside
    // it, actuator outputs and joint ports whose difference is a known δ_pr per chain.
    let dir = scratch("dlm");
    let mut w = BagWriter::create(&dir.join("planar"), WriterOptions::default()).unwrap();
    let ids = topics(&mut w, "planar_3dof");
    let st = w
        .add_topic::<ActuatorState>("/planar_3dof/actuator_state", Reliability::BestEffort, 5)
        .unwrap();
    let js = w
        .add_topic::<JointState>("/planar_3dof/joint_states", Reliability::BestEffort, 5)
        .unwrap();
    let ac = w
        .add_topic::<ActuatorCommand>("/planar_3dof/actuator_command", Reliability::Reliable, 10)
        .unwrap();
    let (r, v, dt) = (25e-6, 8e-6, 1.0 / 1240.0);
    let period = 2.0 * PI * r / v;
    let t_c = 7.0;
    let n = ((t_c + period + 6.0) / dt) as usize;
    let peak = [700e-9, 790e-9, 750e-9];
    let ratio = {
        let s = PlanarSetup::embedded().unwrap();
        s.springs.actuator_stiffness() / s.springs.k_pr
    };
    for k in 0..n {
        let t = k as f64 * dt;
        let phase = if t < t_c {
            0.0
        } else {
            ((t - t_c) / period).min(1.0) * 2.0 * PI
        };
        let sp = [r * phase.cos(), r * phase.sin(), 0.0];
        let y = [(r + 5e-9) * phase.cos(), (r + 5e-9) * phase.sin(), 0.0];
        write_pair(&mut w, ids, t, sp, y);
        let port = 20e-6;
        let dpr: Vec<f64> = peak.iter().map(|p| p * 0.5 * (1.0 - phase.cos())).collect();
        let h = Header {
            stamp: Time::from_secs(t),
            frame_id: String::new(),
        };
        let names: Vec<String> = (1..=3).map(|i| format!("ppca_{i}")).collect();
        let ns = (t * 1e9).round() as u64;
        w.write(
            st,
            ns,
            &ActuatorState {
                header: h.clone(),
                name: names.clone(),
                output: dpr.iter().map(|d| port + d / ratio).collect(),
                sensor: vec![port; 3],
                drive: vec![50.0; 3],
                status: vec![0; 3],
            },
        )
        .unwrap();
        let setpoint = (1..=3)
            .map(|i| port + 1e-9 * i as f64 * phase.sin())
            .collect();
        w.write(
            ac,
            ns,
            &ActuatorCommand {
                header: h.clone(),
                name: names.clone(),
                setpoint,
            },
        )
        .unwrap();
        w.write(
            js,
            ns,
            &JointState {
                header: h,
                name: names,
                position: vec![port; 3],
                ..Default::default()
            },
        )
        .unwrap();
    }
    w.finish().unwrap();
    let bag = read_bag(&dir.join("planar")).unwrap();
    assert!((preload_ratio(&bag).unwrap() - ratio).abs() < 1e-15);
    let a = analyse_bag(&bag, &Options::default()).unwrap();
    let c = a.circle.clone().unwrap();
    assert!(
        (c.metrics.tracking_accuracy_m - 5e-9).abs() < 1e-14,
        "{:?}",
        c.metrics
    );
    assert!((c.metrics.tracking_precision_m - 5e-9).abs() < 1e-14);
    // One circle sample more or less in a 6200-sample window moves the mean by ≤ 6.5 nm/6200.
    assert!(
        c.metrics.homing_accuracy_m < 2e-12,
        "{:e}",
        c.metrics.homing_accuracy_m
    );
    assert!((c.period_s - period).abs() < 1e-6 && (c.start_s - t_c).abs() < 1e-6);
    let dlm = c.first_dlm_variation_m.unwrap();
    assert!((dlm - 790e-9).abs() < 1e-12, "{dlm:e}");
    // Figures for this bag include δ_pr and the driving error.
    let files = flexstage_analyse::figures::write_figures(&a, &dir.join("plots")).unwrap();
    for f in [
        "preload_displacement.png",
        "driving_error.png",
        "circle_roundness.svg",
    ] {
        assert!(
            files.iter().any(|p| p.ends_with(f)),
            "{f} missing: {files:?}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The three reference bags of the node suite (scripts/record_reference_bags.sh: the same
/// 50 µm circle at 8 µm/s in open, semi-closed and closed loop) through `analyse`: each loop
/// removes what the one before leaves. Open loop (PPCA servos off) carries the stacks'
/// hysteresis (12 % of a ~10 µm swing) and creep into the motion, micrometres; the SGS servos
/// cut that by orders of magnitude (bound asserted: 10×); probe feedback leaves the probes'
/// noise (closed loop ≤ semi-closed, and within paper 000's closed-loop 39.9 nm + 25 %).
#[test]
fn reference_bags_rank_open_semi_closed_and_closed_loop() {
    let m = |mode: &str| {
        let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join(format!("bags/planar_circle_8um_s_{mode}"));
        let bag = read_bag(&dir).unwrap_or_else(|e| panic!("{mode}: {e}"));
        let a = analyse_bag(&bag, &Options::default()).unwrap();
        let c = a.circle.unwrap_or_else(|| panic!("{mode}: no circle"));
        let m = c.metrics;
        println!(
            "{mode}: accuracy {:.3} nm, precision {:.3} nm, homing {:.3} nm",
            m.tracking_accuracy_m * 1e9,
            m.tracking_precision_m * 1e9,
            m.homing_accuracy_m * 1e9
        );
        m
    };
    let (open, semi, closed) = (m("open_loop"), m("semi_closed"), m("closed"));
    assert!(open.tracking_precision_m > 10.0 * semi.tracking_precision_m);
    assert!(open.tracking_accuracy_m > 10.0 * semi.tracking_accuracy_m);
    assert!(open.homing_accuracy_m > 10.0 * semi.homing_accuracy_m);
    assert!(open.tracking_precision_m > 0.5e-6, "µm-scale hysteresis");
    assert!(closed.tracking_precision_m <= semi.tracking_precision_m);
    assert!(closed.tracking_precision_m < 1.25 * 39.9e-9);
}
