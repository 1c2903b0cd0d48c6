//! Every stage's node-suite bag goes into `discover` (issue 13 part 6): `flexstage launch
//! <stage> --embedded` under simulated time (stage_sim owns /clock; the planar and DFM sets in
//! lockstep, the tripod and hexapod sets polling /clock) with a random program, recorded over
//! DDS by `flexstage record` (loopback, a private domain per case), then `flexstage discover
//! --stage <stage> --data <bag>`. A few seconds of simulated time per stage; the recordings
//! run one at a time (the lockstep's pace and the polling sets' jitter depend on the load).
//!
//! What each asserts (measured levels in docs/discovery.md, "Node-suite bags"):
//! - DFM, clean: the replay has the two-mass chain's secondary mode (a fixed resonance in the
//!   nominal model), so nothing is named and the record replays to ≤ 1.1 × its noise floor
//!   (on a record without lockstep misses).
//! - DFM, `stage_sim` `guide_friction_n` (an injected Coulomb friction): `friction` alone named
//!   at the VCM line, within 10 % of F/k, the record then replayed to ≤ 1.1 × its noise floor.
//! - tripod: the fused pose replaces the platform coordinates, jittered stamps are resampled
//!   with a warning, and a plate mode is named (`resonance` within 5 % of Table 3's 185 / 202 /
//!   211 Hz or Table 1's 1227 rad/s).
//! - hexapod: the probes and the measured leg pressures are taken as the model's channels and
//!   the replay runs; the record is far from quiet (the replay is Eq. 1 on the nominal R_d).
//!
//! Release only (`cargo test --release -p flexstage --test discovery_node_bags`).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;

use flexstage_core::discovery::node_bag::to_model_channels;
use flexstage_core::discovery::nominal::{build, StageFiles};
use flexstage_core::discovery::report::DiscoveryReport;
use flexstage_core::timeseries::{Channel, ChannelKind, TimeSeries};

/// One recording or one discovery at a time.
static SERIAL: Mutex<()> = Mutex::new(());

fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn exe() -> &'static str {
    env!("CARGO_BIN_EXE_flexstage")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("flexstage-nodebag-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Node-section overrides: stage_sim owns /clock (`stage_sim` lines go into its section), the
/// trajectory runs a band-limited random program of RMS `amplitude` [m] on the first axis.
fn overrides(dir: &Path, stage_sim: &str, amplitude: f64) -> PathBuf {
    let f = dir.join("overrides.yaml");
    std::fs::write(
        &f,
        format!(
            "stage_sim:\n  ros__parameters:\n    publish_clock: true\n{stage_sim}\
             trajectory:\n  ros__parameters:\n    enabled: true\n    program:\n      kind: random\n\
             \x20     amplitude: {amplitude:e}\n      band_hz: [1.0, 20.0]\n      duration_s: 30.0\n\
             \x20     approach_s: 0.2\n      dwell_s: 0.2\n"
        ),
    )
    .unwrap();
    f
}

/// Record `stage` for `wall_s` seconds of wall time into `dir/bag`; returns the bag.
///
/// A launch that does not end within `wall_s` + 60 s is killed and fails the test: a node
/// stuck while it starts. RustDDS 0.15.1 could deadlock creating endpoints (its discovery
/// thread held the discovery database while blocked on a full channel to the event loop,
/// which waited for the database); the vendored copy carries the fix (vendor/README.md), and
/// this is where a return of it shows.
fn record(stage: &str, dir: &Path, over: &Path, wall_s: u32, domain: u32, regex: &str) -> PathBuf {
    let _one = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let bag = dir.join("bag");
    record_once(stage, &bag, over, wall_s, domain, regex).unwrap_or_else(|| {
        panic!(
            "launch {stage}: no end within {} s (killed): a node hung (see vendor/README.md)",
            wall_s + 60
        )
    })
}

/// One recording into `bag`; None when the launch hangs (killed).
fn record_once(
    stage: &str,
    bag: &Path,
    over: &Path,
    wall_s: u32,
    domain: u32,
    regex: &str,
) -> Option<PathBuf> {
    let dom = (domain + std::process::id() % 50).to_string();
    let err_path = bag.with_extension("launch.err");
    let rec = Command::new(exe())
        .args(["record", "--stage", stage, "--regex", regex, "-o"])
        .arg(bag)
        .env("ROS_DOMAIN_ID", &dom)
        .env("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_secs(1));
    let mut launch = Command::new(exe())
        .current_dir(workspace())
        .args([
            "launch",
            stage,
            "--embedded",
            "--duration",
            &wall_s.to_string(),
        ])
        .args([
            "--",
            "--ros-args",
            "-p",
            "use_sim_time:=true",
            "--params-file",
        ])
        .arg(over)
        .env("ROS_DOMAIN_ID", &dom)
        .env("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        .stdout(Stdio::null())
        // To a file: a pipe nobody reads until the end could fill and stall the launch.
        .stderr(std::fs::File::create(&err_path).unwrap())
        .spawn()
        .unwrap();
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(wall_s as u64 + 60);
    let status = loop {
        if let Some(st) = launch.try_wait().unwrap() {
            break Some(st);
        }
        if std::time::Instant::now() > deadline {
            let _ = launch.kill();
            let _ = launch.wait();
            break None;
        }
        std::thread::sleep(std::time::Duration::from_millis(200));
    };
    let _ = Command::new("kill")
        .args(["-INT", &rec.id().to_string()])
        .status();
    let rec = rec.wait_with_output().unwrap();
    let status = status?;
    let err = std::fs::read_to_string(&err_path).unwrap_or_default();
    assert!(status.success(), "launch {stage}: {err}");
    assert!(
        rec.status.success(),
        "record {stage}: {}",
        String::from_utf8_lossy(&rec.stderr)
    );
    Some(bag.to_path_buf())
}

/// `discover` on `bag`: (report, stderr).
fn discover(stage: &str, bag: &Path) -> (DiscoveryReport, String) {
    // A discovery fits on every core: one running beside a recording would starve the node
    // set being recorded (a tripod bag then had no actuator commands yet).
    let _one = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let json = bag.with_extension("json");
    let out = Command::new(exe())
        .args(["discover", "--stage", stage, "--data"])
        .arg(bag)
        .arg("--json")
        .arg(&json)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "discover {stage}: {err}");
    eprintln!("{stage}: {stdout}{err}");
    let r = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    (r, err)
}

fn over_noise(r: &DiscoveryReport) -> (f64, f64) {
    let f = r.residual_before.noise_floor_rms;
    (
        r.residual_before.heldout_rms / f,
        r.residual_after.heldout_rms / f,
    )
}

const DFM_REGEX: &str = "/(actuator_command|sensors)$";

fn dfm_setup() -> flexstage_core::stages::dfm_1dof::DfmSetup {
    flexstage_core::stages::dfm_1dof::DfmSetup::load(
        include_str!("../urdf/dfm_1dof.urdf"),
        "dfm_1dof.urdf",
        include_str!("../params/dfm_1dof.yaml"),
        "dfm_1dof.yaml",
    )
    .unwrap()
}

/// A DFM bag recorded with `over` and its discovery, recorded again (at most three times in
/// all) while the conversion drops samples: a lockstep miss on a loaded machine repeats a
/// command stamp, and a record with a hole is not the experiment the case is about. Whether
/// it was whole is decided before and apart from what discovery names. Returns the report,
/// discover's stderr and whether the record is whole.
fn dfm_record_whole(dir: &Path, over: &Path, domain: u32) -> (DiscoveryReport, String, bool) {
    let mut last = None;
    for attempt in 1..=3 {
        let bag = record("dfm_1dof", dir, over, 12, domain + attempt, DFM_REGEX);
        let (r, err) = discover("dfm_1dof", &bag);
        if !err.contains("samples dropped") {
            return (r, err, true);
        }
        eprintln!("DFM bag, attempt {attempt}: samples dropped (a lockstep miss), recording again");
        let _ = std::fs::remove_dir_all(&bag);
        last = Some((r, err));
    }
    let (r, err) = last.expect("three attempts");
    (r, err, false)
}

#[test]
fn dfm_clean_bag_is_quiet() {
    let dir = scratch("dfm");
    let over = overrides(&dir, "", 50e-6);
    let (r, _, whole) = dfm_record_whole(&dir, &over, 101);
    let (before, after) = over_noise(&r);
    eprintln!(
        "DFM clean bag: held-out {before:.3} → {after:.3} × the noise floor, causes {:?}",
        r.causes.iter().map(|c| &c.id).collect::<Vec<_>>()
    );
    // Three records with holes (a heavily loaded machine): only bounded.
    if !whole {
        assert!(
            before <= 3.0,
            "DFM bag with drops: {before:.2} × the noise floor"
        );
    } else {
        assert!(r.causes.is_empty(), "{:?}", r.causes);
        assert!(
            before <= 1.1,
            "DFM clean bag: {before:.3} × the noise floor"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn dfm_bag_with_injected_guide_friction_names_friction() {
    let dir = scratch("dfm_friction");
    // 0.5 mN: F/k ≈ 0.77 µm of the 50 µm RMS motion, ~5 encoder counts.
    let force_n = 5.0e-4;
    let over = overrides(&dir, &format!("    guide_friction_n: {force_n:e}\n"), 50e-6);
    let (r, err, whole) = dfm_record_whole(&dir, &over, 111);
    assert!(
        whole,
        "three DFM records with holes (lockstep misses): {err}"
    );
    let ids: Vec<(&str, &str)> = r
        .causes
        .iter()
        .map(|c| (c.id.as_str(), c.component.as_str()))
        .collect();
    // The friction alone explains the record: nothing else named, the held-out residual to the
    // encoder's quantisation, the size within 10 % of F/k (measured: −0.2 to −0.3 %, 1.00–1.02 ×
    // the noise floor; docs/discovery.md, "Node-suite bags").
    assert_eq!(ids, [("friction", "vcm")], "injected friction alone");
    let truth_m = force_n / dfm_setup().model.static_stiffness();
    let got = r.causes[0].parameters["friction_m"].value;
    let (before, after) = over_noise(&r);
    eprintln!(
        "friction_m {got:.4e} vs F/k {truth_m:.4e}; held-out {before:.2} → {after:.3} × the floor"
    );
    assert!(
        (got / truth_m - 1.0).abs() < 0.1,
        "friction_m {got:.3e} vs F/k {truth_m:.3e}"
    );
    assert!(after <= 1.1, "{before:.2} → {after:.3} × the noise floor");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn tripod_bag_replays_from_the_fused_pose_and_names_the_plate_mode() {
    let dir = scratch("tripod");
    let over = overrides(&dir, "", 5e-6);
    let bag = record(
        "tripod_3axis",
        &dir,
        &over,
        12,
        121,
        "/(actuator_command|sensors|pose)$",
    );
    let (r, err) = discover("tripod_3axis", &bag);
    assert!(
        err.contains("meas:platform_z [m] taken from meas:z"),
        "{err}"
    );
    assert!(err.contains("resampled onto a uniform grid"), "{err}");
    // The plate's modes: Table 3's open-circuit 185 / 202 / 211 Hz and Table 1's z root,
    // 1227 rad/s = 195.3 Hz. Which one the
    // residual shows most depends on the run: the z mode at 200.9 Hz in one, the rotation
    // modes at 207.6 Hz on platform_theta_x/_y in another (a 5 µm RMS lift excites them
    // through the plate's asymmetry). A plate mode is named: within 5 % of one of them.
    let plate_modes_hz = [185.0, 1227.0 / (2.0 * std::f64::consts::PI), 202.0, 211.0];
    let found = r.causes.iter().any(|c| {
        c.id == "resonance"
            && c.parameters.get("freq_hz").is_some_and(|f| {
                plate_modes_hz
                    .iter()
                    .any(|m| (f.value / m - 1.0).abs() < 0.05)
            })
    });
    assert!(
        found,
        "no resonance within 5 % of a plate mode {plate_modes_hz:.1?} Hz: {:?}",
        r.causes
    );
    let (before, after) = over_noise(&r);
    assert!(after < before, "{before:.1} → {after:.1}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn hexapod_bag_replays_from_the_probes_and_the_leg_pressures() {
    let dir = scratch("hexapod");
    let over = overrides(&dir, "", 5e-6);
    let bag = record(
        "hexapod_6dof",
        &dir,
        &over,
        12,
        131,
        "/(actuator_command|sensors)$",
    );
    let (r, err) = discover("hexapod_6dof", &bag);
    for i in 1..=6 {
        assert!(
            err.contains(&format!(
                "cmd:leg{i}_actuator [Pa] taken from meas:gauge_{i}"
            )) && err.contains(&format!("meas:probe{i} [m] taken from meas:probe_{i}")),
            "{err}"
        );
    }
    let (before, _) = over_noise(&r);
    assert!(before.is_finite() && r.discrepancy_detected, "{before}");
    let _ = std::fs::remove_dir_all(&dir);
}

fn ch(kind: ChannelKind, name: &str, unit: &str, v: f64) -> Channel {
    Channel {
        kind,
        name: name.into(),
        unit: unit.into(),
        values: vec![v, v + 1.0],
    }
}

fn files() -> StageFiles<'static> {
    StageFiles {
        planar_urdf: include_str!("../urdf/planar_3dof.urdf"),
        planar_params: include_str!("../params/planar_3dof.yaml"),
        tripod_urdf: include_str!("../urdf/tripod_3axis.urdf"),
        dfm_urdf: include_str!("../urdf/dfm_1dof.urdf"),
        dfm_params: include_str!("../params/dfm_1dof.yaml"),
    }
}

/// The hexapod's legs are driven by the gauges' pressures; the elongation reference the
/// bag carries under the model's name (in m) is kept aside, not read as a pressure.
#[test]
fn hexapod_bag_channels_map_onto_the_replay() {
    use ChannelKind::*;
    let m = build("hexapod_6dof", &files()).unwrap();
    let mut channels = Vec::new();
    for i in 1..=6 {
        channels.push(ch(Command, &format!("leg{i}_actuator"), "m", 1e-5));
        channels.push(ch(Measurement, &format!("probe_{i}"), "m", i as f64));
        channels.push(ch(Measurement, &format!("gauge_{i}"), "Pa", 1e7 * i as f64));
    }
    let ts = TimeSeries {
        time: vec![0.0, 0.001],
        channels,
    };
    let (out, notes) = to_model_channels(&ts, &m);
    assert_eq!(notes.len(), 12, "{notes:?}");
    let leg3 = out.get(Command, "leg3_actuator").unwrap();
    assert_eq!((leg3.unit.as_str(), leg3.values[0]), ("Pa", 3e7));
    assert_eq!(
        out.get(Aux, "leg3_actuator.recorded").unwrap().values[0],
        1e-5
    );
    assert_eq!(out.get(Measurement, "probe5").unwrap().values[1], 6.0);
    // A record already on the model's channels is left as it is.
    let (again, notes) = to_model_channels(&out, &m);
    assert!(notes.is_empty(), "{notes:?}");
    assert_eq!(again.channels.len(), out.channels.len());
}

/// The tripod's fused pose is the replay's platform coordinates; a pose axis the bag does
/// not carry stays missing (the replay then names it).
#[test]
fn tripod_pose_becomes_the_platform_coordinates() {
    use ChannelKind::*;
    let m = build("tripod_3axis", &files()).unwrap();
    let ts = TimeSeries {
        time: vec![0.0, 0.001],
        channels: vec![
            ch(Command, "apa_a", "V", 1.0),
            ch(Measurement, "z", "m", 2e-6),
            ch(Measurement, "theta_x", "rad", 3e-6),
        ],
    };
    let (out, notes) = to_model_channels(&ts, &m);
    assert_eq!(notes.len(), 2, "{notes:?}");
    assert_eq!(out.get(Measurement, "platform_z").unwrap().values[0], 2e-6);
    assert!(out.get(Measurement, "platform_theta_y").is_none());
    let planar = build("planar_3dof", &files()).unwrap();
    assert!(to_model_channels(&ts, &planar).1.is_empty());
}
