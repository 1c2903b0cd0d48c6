//! The planar closed loop through the node graph (embedded: one thread and one DDS Context per
//! node) at 1.24 kHz for `FLEXSTAGE_BENCH_SECONDS` (default 60 s): missed cycles and period
//! jitter of the controller (from the arrival times of its task commands), and the latency from
//! publishing a set-point step to the first actuator command that moves (p50/p99).
//! Run: `cargo bench -p flexstage-nodes --bench loop_jitter`.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use flexstage_msgs::{ActuatorCommand, PoseStamped, TaskCommand};
use flexstage_nodes::shell::{reliable_qos, Shell};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(default)]
struct NoParams {}

fn pct(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q).round() as usize]
}

fn main() {
    std::env::set_var("ROS_DOMAIN_ID", "173");
    let seconds: f64 = std::env::var("FLEXSTAGE_BENCH_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(60.0);
    let stop = Arc::new(AtomicBool::new(false));
    let s = stop.clone();
    let launcher = std::thread::spawn(move || {
        flexstage_nodes::launch::embedded("planar_3dof", &[], &Default::default(), s)
    });
    let (mut sh, _) =
        Shell::start::<NoParams>("bench", "/planar_3dof", &[], |_| Ok(()), stop.clone())
            .expect("bench node");
    let task = sh
        .subscription::<TaskCommand>("task_command", &reliable_qos())
        .expect("sub");
    let act = sh
        .subscription::<ActuatorCommand>("actuator_command", &reliable_qos())
        .expect("sub");
    let sp = sh
        .publisher::<PoseStamped>("setpoint", &reliable_qos())
        .expect("pub");
    // Start-up calibration and discovery.
    let t_wait = Instant::now();
    while task.take().ok().flatten().is_none() && t_wait.elapsed() < Duration::from_secs(30) {
        std::thread::sleep(Duration::from_millis(10));
    }
    let period = 1.0 / 1240.0;
    let t0 = Instant::now();
    let (mut arrivals, mut latencies) = (Vec::new(), Vec::new());
    let mut last_act: Option<Vec<f64>> = None;
    let mut step: Option<Instant> = None;
    let mut next_step = t0 + Duration::from_millis(500);
    let mut sign = 1.0;
    while t0.elapsed().as_secs_f64() < seconds {
        while let Ok(Some(_)) = task.take() {
            arrivals.push(t0.elapsed().as_secs_f64());
        }
        while let Ok(Some((m, _))) = act.take() {
            if let (Some(t), Some(prev)) = (step, &last_act) {
                if m.setpoint
                    .iter()
                    .zip(prev)
                    .any(|(a, b)| (a - b).abs() > 1e-9)
                {
                    latencies.push(t.elapsed().as_secs_f64() * 1e6);
                    step = None;
                }
            }
            last_act = Some(m.setpoint);
        }
        if Instant::now() >= next_step {
            let mut m = PoseStamped::default();
            m.pose.position.x = sign * 5e-6;
            m.pose.orientation.w = 1.0;
            sign = -sign;
            let _ = sp.publish(m);
            step = Some(Instant::now());
            next_step += Duration::from_millis(500);
        }
        std::thread::sleep(Duration::from_micros(50));
    }
    stop.store(true, Ordering::Relaxed);
    let _ = launcher.join();
    let mut gaps: Vec<f64> = arrivals.windows(2).map(|w| w[1] - w[0]).collect();
    let missed = gaps.iter().filter(|g| **g > 1.5 * period).count();
    let expected = (seconds * 1240.0) as usize;
    let mut dev: Vec<f64> = gaps.iter().map(|g| (g - period).abs() * 1e6).collect();
    println!(
        "planar closed loop through the node graph, {seconds} s at 1.24 kHz (embedded, 6 nodes):"
    );
    println!(
        "  task commands received {} of {} periods; gaps > 1.5 periods: {missed}",
        arrivals.len(),
        expected
    );
    if !dev.is_empty() {
        println!(
            "  period jitter |Δt − T|: p50 {:.0} µs, p99 {:.0} µs (T = {:.0} µs)",
            pct(&mut dev, 0.5),
            pct(&mut dev, 0.99),
            period * 1e6
        );
        let _ = &mut gaps;
    }
    if !latencies.is_empty() {
        println!(
            "  set-point → first moving actuator command: p50 {:.0} µs, p99 {:.0} µs ({} steps)",
            pct(&mut latencies, 0.5),
            pct(&mut latencies, 0.99),
            latencies.len()
        );
    }
}
