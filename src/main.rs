//! `flexstage`: the command line of the flexstage suite (docs/cli.md).

use std::process::ExitCode;

mod cli_analyse;
mod cli_bag;
mod cli_discover;
mod cli_discover_plots;
mod cli_discover_validate;
mod cli_docs;
mod cli_eval_discovery;
mod cli_record;
mod cli_soak;
mod soak_bag;
mod soak_memory;
mod soak_report;

use clap::builder::PossibleValuesParser;
use clap::{Parser, Subcommand};
use flexstage_analyse::tables::{to_markdown, to_text};
use flexstage_core::reproduce::{to_json, Row};
use flexstage_core::stages;
use flexstage_core::stages::planar_3dof::circle_run::{run_circle, LoopMode};
use flexstage_core::stages::planar_3dof::setup::PlanarSetup;

#[derive(Parser)]
#[command(
    name = "flexstage",
    version,
    about = "Simulate, drive and identify flexure-based precision positioning stages"
)]
struct Cli {
    #[command(subcommand)]
    verb: Verb,
}

/// `<stage>` arguments: one of the ids in the stage descriptors' list.
fn stage_id() -> PossibleValuesParser {
    PossibleValuesParser::new(stages::ids())
}

#[derive(Subcommand)]
enum Verb {
    /// Planar stage, closed-loop PID circle (50 µm, 2 µm/s) in-process on the embedded
    /// default; prints the paper's metrics.
    Demo {
        /// Tangential speed [µm/s].
        #[arg(long, default_value_t = 2.0)]
        speed: f64,
        /// Run the semi-closed loop instead of the closed loop.
        #[arg(long)]
        semi_closed: bool,
        /// Noise seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Also write the run as a rosbag2 directory (MCAP) with the node suite's topics.
        #[arg(long)]
        bag: Option<std::path::PathBuf>,
    },
    /// Start a stage's ROS 2 node set: one process per node (`flexstage node <role>`, this
    /// binary) or threads of this process (--embedded). ROS arguments after `--`: `-p kp:=0.8`
    /// reaches every node that has `kp`; `-p controller:kp:=0.8`, `-r controller:__node:=ctl`
    /// or `-r controller:setpoint:=/sp` only the node named. A node that exits is reported and
    /// the others keep running, unless --respawn or --shutdown-on-exit names it.
    Launch {
        /// Stage id.
        #[arg(value_parser = stage_id())]
        stage: String,
        /// Run the nodes as threads of this process.
        #[arg(long)]
        embedded: bool,
        /// Stop after this many seconds (0 = run until SIGINT).
        #[arg(long, default_value_t = 0.0)]
        duration: f64,
        /// Restart this node when it exits (repeatable; `all` for every node).
        #[arg(long, value_name = "ROLE")]
        respawn: Vec<String>,
        /// Wait before a respawn [s].
        #[arg(long, default_value_t = 1.0)]
        respawn_delay: f64,
        /// Stop the whole set when this node exits (repeatable; `all` for any node).
        #[arg(long, value_name = "ROLE")]
        shutdown_on_exit: Vec<String>,
        /// ROS arguments (`--ros-args …`), per node or for every node.
        #[arg(last = true)]
        ros_args: Vec<String>,
    },
    /// Run one node of a stage as this process (what `launch` starts per node):
    /// `flexstage node controller --stage planar_3dof --ros-args -p kp:=0.8`.
    Node {
        /// Role, e.g. stage_sim, ppca_driver, controller.
        role: String,
        /// `--stage ID`, `--managed`, then `--ros-args …`.
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        args: Vec<String>,
    },
    /// Record a stage's topics from DDS into a rosbag2 directory (MCAP) until SIGINT.
    Record(Box<cli_record::RecordArgs>),
    /// Inspect a bag (rosbag2 directory or .mcap file).
    Bag(cli_bag::BagArgs),
    /// The papers' metrics of a recorded run (circle, steps, scan) and, with --plots, its figures.
    Analyse(cli_analyse::AnalyseArgs),
    /// What the model gets wrong in measured data: named causes, extended model, gain.
    Discover(cli_discover::DiscoverArgs),
    /// Randomised hidden-effect suite of `discover`: confusion matrix, FDR, errors, gain.
    EvalDiscovery(cli_eval_discovery::EvalArgs),
    /// The paper's tables side by side: paper calc | paper sim | paper test | ours.
    Reproduce {
        /// Stage id.
        #[arg(value_parser = stage_id())]
        stage: String,
        /// Write Markdown instead of a text table.
        #[arg(long)]
        markdown: bool,
        /// Write JSON rows {table, quantity, unit, paper_calc, paper_sim, paper_test, ours}.
        #[arg(long)]
        json: bool,
        /// Skip the time-domain circle runs (Tables 7-8 of the planar stage).
        #[arg(long)]
        no_circles: bool,
    },
    /// Long run of the embedded planar node set cycling circles with the recorder on: memory
    /// growth, lost messages, watchdog trips, metrics per revolution (docs/soak.md).
    Soak(cli_soak::SoakArgs),
    /// Write the generated reference pages: docs/nodes.md and docs/reproduction/<stage>.md.
    Docs(cli_docs::DocsArgs),
}

/// `flexstage reproduce <stage>`: the stage's tables and its discovery paper cases.
fn reproduce(stage: &str, circles: bool) -> Result<Vec<Row>, String> {
    let d = stages::by_id(stage).ok_or_else(|| format!("unknown stage {stage:?}"))?;
    flexstage_core::reproduction::reproduce(d, circles).map_err(|e| e.to_string())
}

/// Write an in-process circle run as a bag with the node suite's topic names and types.
fn write_bag(
    dir: &std::path::Path,
    r: &flexstage_core::stages::planar_3dof::circle_run::CircleResult,
    layout: &flexstage_core::stages::planar_3dof::fusion::ProbeLayout,
    seed: u64,
    mode: LoopMode,
) -> Result<(), String> {
    use flexstage_msgs::{
        ActuatorCommand, Header, Point, Pose, PoseStamped, Quaternion, SensorReadings, Time,
    };
    use flexstage_rosbag::qos::Reliability;
    use std::collections::BTreeMap;
    let provenance = BTreeMap::from([
        (
            "urdf".to_string(),
            stages::planar_3dof::stage::URDF.text.to_string(),
        ),
        (
            "params".to_string(),
            stages::planar_3dof::stage::PARAMS.text.to_string(),
        ),
        ("seed".to_string(), seed.to_string()),
        (
            "git_revision".to_string(),
            option_env!("FLEXSTAGE_GIT_REV")
                .unwrap_or("unknown")
                .to_string(),
        ),
        (
            "run".to_string(),
            format!("flexstage demo, planar_3dof, {mode:?} loop"),
        ),
    ]);
    let mut b = flexstage_rosbag::BagWriter::create(
        dir,
        flexstage_rosbag::WriterOptions {
            provenance,
            ..Default::default()
        },
    )
    .map_err(|e| e.to_string())?;
    let pose_t = b
        .add_topic::<PoseStamped>("/planar_3dof/pose", Reliability::BestEffort, 5)
        .map_err(|e| e.to_string())?;
    let sp_t = b
        .add_topic::<PoseStamped>("/planar_3dof/setpoint", Reliability::Reliable, 10)
        .map_err(|e| e.to_string())?;
    let act_t = b
        .add_topic::<ActuatorCommand>("/planar_3dof/actuator_command", Reliability::Reliable, 10)
        .map_err(|e| e.to_string())?;
    let sensors_t = b
        .add_topic::<SensorReadings>("/planar_3dof/sensors", Reliability::BestEffort, 5)
        .map_err(|e| e.to_string())?;
    let probe_names: Vec<String> = vec!["probe_1".into(), "probe_2".into(), "probe_3".into()];
    // Home: the circle's centre at the working pose's rotation (the reference's final θ).
    let home = [
        r.centre[0],
        r.centre[1],
        r.samples.last().map(|x| x.reference[2]).unwrap_or(0.0),
    ];
    let pose = |t: f64, p: [f64; 3], frame: &str| PoseStamped {
        header: Header {
            stamp: Time::from_secs(t),
            frame_id: frame.into(),
        },
        pose: Pose {
            position: Point {
                x: p[0],
                y: p[1],
                z: 0.0,
            },
            orientation: Quaternion::from_yaw(p[2]),
        },
    };
    for x in &r.samples {
        let ns = (x.t * 1e9).round() as u64;
        // The node suite's poses are relative to home (the working pose).
        let rel = |p: [f64; 3]| [p[0] - home[0], p[1] - home[1], p[2] - home[2]];
        b.write(pose_t, ns, &pose(x.t, rel(x.measured), "planar_3dof_home"))
            .map_err(|e| e.to_string())?;
        b.write(sp_t, ns, &pose(x.t, rel(x.reference), "planar_3dof_home"))
            .map_err(|e| e.to_string())?;
        let cmd = ActuatorCommand {
            header: Header {
                stamp: Time::from_secs(x.t),
                frame_id: String::new(),
            },
            name: vec!["ppca_1".into(), "ppca_2".into(), "ppca_3".into()],
            setpoint: x.command.to_vec(),
        };
        b.write(act_t, ns, &cmd).map_err(|e| e.to_string())?;
        // The raw probe readings as stage_sim publishes them (absolute gaps changes from
        // rest): the fused pose came from them exactly, so they are its readings.
        let raw = SensorReadings {
            header: Header {
                stamp: Time::from_secs(x.t),
                frame_id: "base".into(),
            },
            name: probe_names.clone(),
            value: layout.readings(x.measured).to_vec(),
        };
        b.write(sensors_t, ns, &raw).map_err(|e| e.to_string())?;
    }
    let out = b.finish().map_err(|e| e.to_string())?;
    println!("  bag written: {}", out.display());
    Ok(())
}

fn demo(
    speed_um_s: f64,
    semi: bool,
    seed: u64,
    bag: Option<&std::path::Path>,
) -> Result<(), String> {
    if !(speed_um_s.is_finite() && speed_um_s > 0.0 && speed_um_s <= 1000.0) {
        return Err(format!("--speed {speed_um_s} µm/s must be in (0, 1000]"));
    }
    let s = PlanarSetup::embedded().map_err(|e| e.to_string())?;
    let mode = if semi {
        LoopMode::SemiClosed
    } else {
        LoopMode::Closed
    };
    println!("flexstage demo: planar_3dof (paper 000), {mode:?} loop, 50 µm circle at {speed_um_s} µm/s, 1.24 kHz control");
    println!(
        "  model: k_k {:.2} N/µm, 1st DLM {:.2} %, 2nd DLM {:.2} %, lever losses {:.2} % / {:.2} %",
        s.springs.k_k / 1e6,
        100.0 * s.springs.first_dlm(),
        100.0 * s.springs.second_dlm(),
        100.0 * s.losses.lever1.r_l(),
        100.0 * s.losses.lever2.r_l()
    );
    let cal = s.calibrate(seed).map_err(|e| e.to_string())?;
    let mut plant = s.plant(seed).map_err(|e| e.to_string())?;
    let cfg = s.circle_config(mode, speed_um_s * 1e-6, Some(cal));
    let r = run_circle(&mut plant, &s.kin, &cfg).map_err(|e| e.to_string())?;
    let m = r.metrics;
    println!(
        "  simulated {:.1} s ({} control periods)",
        r.samples.last().map(|x| x.t).unwrap_or(0.0),
        r.samples.len()
    );
    println!(
        "  tracking accuracy   {:8.2} nm   (paper closed loop < 5 nm)",
        m.tracking_accuracy_m * 1e9
    );
    println!(
        "  tracking precision  {:8.2} nm   (paper ≈ 40 nm, sensor-noise limited)",
        m.tracking_precision_m * 1e9
    );
    println!(
        "  homing accuracy     {:8.2} nm   (paper < 1 nm)",
        m.homing_accuracy_m * 1e9
    );
    println!(
        "  1st DLM variation   {:8.1} nm   (paper 734-794 nm)",
        r.first_dlm_variation * 1e9
    );
    println!(
        "  PPCA commands clipped after the approach: {}",
        if r.saturated { "yes" } else { "no" }
    );
    if let Some(dir) = bag {
        let layout = flexstage_core::stages::planar_3dof::fusion::ProbeLayout::from_model(&s.model)
            .map_err(|e| e.to_string())?;
        write_bag(dir, &r, &layout, seed, mode)?;
    }
    Ok(())
}

fn launch(
    id: &str,
    embedded: bool,
    duration: f64,
    policy: &flexstage_nodes::launch::ExitPolicy,
    ros_args: &[String],
) -> Result<(), String> {
    use flexstage_nodes::launch::Programs;
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::Arc;
    let stop = Arc::new(AtomicBool::new(false));
    let s = stop.clone();
    ctrlc::set_handler(move || s.store(true, Ordering::Relaxed))
        .map_err(|e| format!("signal handler: {e}"))?;
    if duration > 0.0 {
        let s = stop.clone();
        std::thread::spawn(move || {
            std::thread::sleep(std::time::Duration::from_secs_f64(duration));
            s.store(true, Ordering::Relaxed);
        });
    }
    // The launcher adds params/<stage>.yaml (nodes/src/launch/args.rs).
    let r = if embedded {
        flexstage_nodes::launch::embedded(id, ros_args, policy, stop)
    } else {
        // The nodes are this binary's `node` verb, started from its own path.
        let exe = std::env::current_exe().map_err(|e| format!("own path: {e}"))?;
        flexstage_nodes::launch::processes(id, &Programs::MultiCall(exe), ros_args, policy, stop)
    };
    r.map_err(|e| e.to_string())
}

fn main() -> ExitCode {
    flexstage_nodes::allocator::configure();
    let cli = Cli::parse();
    let res = match cli.verb {
        Verb::Demo {
            speed,
            semi_closed,
            seed,
            bag,
        } => demo(speed, semi_closed, seed, bag.as_deref()),
        Verb::Launch {
            stage,
            embedded,
            duration,
            respawn,
            respawn_delay,
            shutdown_on_exit,
            ros_args,
        } => {
            let policy = flexstage_nodes::launch::ExitPolicy {
                respawn,
                respawn_delay_s: respawn_delay,
                shutdown_on_exit,
            };
            launch(&stage, embedded, duration, &policy, &ros_args)
        }
        Verb::Node { role, args } => return flexstage_nodes::node_main(&role, &args),
        Verb::Record(a) => cli_record::run(*a),
        Verb::Bag(a) => cli_bag::run(a),
        Verb::Analyse(a) => cli_analyse::run(a),
        Verb::Discover(a) => cli_discover::run(a),
        Verb::EvalDiscovery(a) => cli_eval_discovery::run(a),
        Verb::Reproduce {
            stage,
            markdown,
            json,
            no_circles,
        } => reproduce(&stage, !no_circles).map(|rows| {
            if json {
                println!("{}", to_json(&rows));
            } else if markdown {
                print!("{}", to_markdown(&rows));
            } else {
                print!("{}", to_text(&rows));
            }
        }),
        Verb::Docs(a) => cli_docs::run(&a),
        Verb::Soak(a) => cli_soak::run(a),
    };
    match res {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("flexstage: error: {e}");
            ExitCode::FAILURE
        }
    }
}
