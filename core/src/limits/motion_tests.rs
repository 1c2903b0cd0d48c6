//! Tests of [`super::Motion`]: slew and clamp, the divergence and saturation guards, on-target,
//! the settings per axis and a retune.

use super::*;

/// A proportional force law on one axis: u = kp·(r − y) [N], limited to ±`limit` [N].
/// `driver_clamped` stands for a driver downstream reporting its output at a range end.
struct Proportional {
    kp: f64,
    limit: f64,
    resets: u32,
    driver_clamped: bool,
}

impl Law for Proportional {
    type Measured = f64;
    type Command = f64;
    fn pose(&self, y: &f64) -> Vec<f64> {
        vec![*y]
    }
    fn outside(&self, y: &[f64]) -> Option<String> {
        (y[0].abs() > 1e-3).then(|| format!("|x| = {:.1e} m beyond 1 mm", y[0]))
    }
    fn safe(&self) -> f64 {
        0.0
    }
    fn update(&mut self, r: &[f64], y: &f64, _dt: f64) -> Result<f64, String> {
        Ok(self.kp * (r[0] - y))
    }
    fn clamp(&mut self, c: &f64) -> Option<f64> {
        (c.abs() > self.limit).then(|| c.clamp(-self.limit, self.limit))
    }
    fn saturated(&self) -> bool {
        self.driver_clamped
    }
    fn reset(&mut self) -> Result<(), String> {
        self.resets += 1;
        Ok(())
    }
}

fn one_axis(slew: f64, window: f64, bound: f64) -> (Motion, Proportional) {
    let l = MotionLimits {
        slew_rate: &[slew],
        window: &[window],
        settle_time_s: 0.01,
        divergence_error: &[bound],
        divergence_periods: 3,
    };
    let law = Proportional {
        kp: 1e4,
        limit: 0.055,
        resets: 0,
        driver_clamped: false,
    };
    (Motion::new(&l).unwrap(), law)
}

#[test]
fn the_reference_slews_at_the_rate_and_the_command_is_clamped() {
    // 1 mm/s at 1 kHz: 1 µm a period toward 10 µm; the stage held at 0.
    let (mut m, mut law) = one_axis(1e-3, 1e-6, 1.0);
    m.target = vec![10e-6];
    let p = m.step(&mut law, Some(&0.0), 1e-3).unwrap();
    assert!((p.reference[0] - 1e-6).abs() < 1e-15, "{:?}", p.reference);
    // 1e4 N/m × 1 µm = 10 mN, inside the 55 mN limit.
    assert!((p.command.unwrap() - 0.01).abs() < 1e-12 && !p.clamped);
    for _ in 0..4 {
        m.step(&mut law, Some(&0.0), 1e-3).unwrap();
    }
    // Period 6: 6 µm asks 60 mN; sent 55 mN.
    let p = m.step(&mut law, Some(&0.0), 1e-3).unwrap();
    assert!((p.reference[0] - 6e-6).abs() < 1e-15);
    assert_eq!((p.command, p.clamped), (Some(0.055), true));
    assert!(p.tripped.is_none() && p.on_target == vec![false]);
    // A stale period: the reference goes on, the law holds.
    let p = m.step(&mut law, None, 1e-3).unwrap();
    assert!((p.reference[0] - 7e-6).abs() < 1e-15 && p.command.is_none());
}

#[test]
fn a_persistent_error_trips_to_the_safe_command_once_and_a_rearm_resumes() {
    // No slew limit: the reference is at 10 µm at once, 5 µm above the 5 µm bound.
    let (mut m, mut law) = one_axis(f64::INFINITY, 1e-6, 5e-6);
    m.target = vec![10e-6];
    for _ in 0..2 {
        let p = m.step(&mut law, Some(&0.0), 1e-3).unwrap();
        assert!((p.command.unwrap() - 0.055).abs() < 1e-15 && p.tripped.is_none());
    }
    let p = m.step(&mut law, Some(&0.0), 1e-3).unwrap();
    let why = p.tripped.unwrap();
    assert!(why.contains("3 periods"), "{why}");
    assert_eq!((p.command, p.clamped, law.resets), (Some(0.0), false, 1));
    // Tripped: the safe command every period, with or without a pose; no second event.
    for y in [Some(&0.0), None] {
        let p = m.step(&mut law, y, 1e-3).unwrap();
        assert_eq!(
            (p.command, p.tripped, p.on_target),
            (Some(0.0), None, vec![false])
        );
    }
    assert_eq!(law.resets, 1);
    m.rearm_at(&[0.0]);
    m.target = vec![2e-6];
    let p = m.step(&mut law, Some(&0.0), 1e-3).unwrap();
    assert!((p.command.unwrap() - 0.02).abs() < 1e-15 && p.tripped.is_none());
    // Outside the hard limits trips at once.
    let p = m.step(&mut law, Some(&1.5e-3), 1e-3).unwrap();
    assert!(p.tripped.unwrap().contains("beyond 1 mm"));
    assert_eq!(law.resets, 2);
}

#[test]
fn on_target_after_the_settle_time_counted_from_the_references_arrival() {
    // 1 µm window, 10 ms settle at 1 kHz; the stage sits 0.5 µm off the 10 µm target.
    let (mut m, mut law) = one_axis(f64::INFINITY, 1e-6, 1.0);
    m.target = vec![10e-6];
    for k in 1..=10 {
        let p = m.step(&mut law, Some(&10.5e-6), 1e-3).unwrap();
        assert_eq!(p.on_target, vec![k == 10], "period {k}");
    }
    assert!((m.error[0] + 0.5e-6).abs() < 1e-18);
    // One stale period breaks it; ten fresh ones again.
    assert_eq!(m.step(&mut law, None, 1e-3).unwrap().on_target, vec![false]);
    for k in 1..=10 {
        let p = m.step(&mut law, Some(&10.5e-6), 1e-3).unwrap();
        assert_eq!(p.on_target, vec![k == 10], "period {k} after the break");
    }
    // Slewed at 1 mm/s from 0 to 10 µm: the clock starts when the reference arrives.
    let (mut m, mut law) = one_axis(1e-3, 1e-6, 1.0);
    m.target = vec![10e-6];
    let (mut arrived, mut first_on) = (None, None);
    for k in 1..=40 {
        let p = m.step(&mut law, Some(&10e-6), 1e-3).unwrap();
        if arrived.is_none() && m.slew.arrived(&m.target) {
            arrived = Some(k);
        }
        if first_on.is_none() && p.on_target[0] {
            first_on = Some(k);
        }
    }
    let a = arrived.unwrap();
    assert!((10..=11).contains(&a), "arrived in period {a}");
    assert_eq!(first_on, Some(a + 9));
}

#[test]
fn motion_limits_maps_a_number_or_an_array_per_axis() {
    struct One {
        slew_rate: f64,
        on_target_window: f64,
        settle_time_s: f64,
        divergence_error: f64,
        divergence_periods: u32,
    }
    let p = One {
        slew_rate: 2e-3,
        on_target_window: 1e-6,
        settle_time_s: 0.02,
        divergence_error: 50e-6,
        divergence_periods: 4,
    };
    let l = crate::motion_limits!(&p);
    assert_eq!((l.slew_rate, l.window), (&[2e-3][..], &[1e-6][..]));
    assert_eq!(
        (l.divergence_error, l.divergence_periods),
        (&[50e-6][..], 4)
    );
}

#[test]
fn a_retune_keeps_the_reference_and_the_trip() {
    let l = MotionLimits {
        slew_rate: &[1e-3, 1e-3, 0.05],
        window: &[0.2e-6, 0.2e-6, 10e-6],
        settle_time_s: 0.02,
        divergence_error: &[30e-6, 30e-6, 1e-3],
        divergence_periods: 2,
    };
    let mut m = Motion::new(&l).unwrap();
    m.target = vec![10e-6, 0.0, 0.0];
    let r = m.slew.step(&m.target, 1e-3).to_vec();
    // 1 mm/s for 1 ms: 1 µm of the 10 µm.
    assert!((r[0] - 1e-6).abs() < 1e-15, "{r:?}");
    for _ in 0..3 {
        let _ = m.guard.update(&[1e-3, 0.0, 0.0], &[0.0; 3], None);
    }
    assert!(m.guard.tripped().is_some());
    m.retune(&MotionLimits {
        settle_time_s: 0.05,
        ..l
    })
    .unwrap();
    assert_eq!(m.slew.reference()[0], r[0]);
    assert!(m.guard.tripped().is_some());
}

#[test]
fn a_clamped_loop_held_off_its_reference_trips_the_saturation_guard_and_a_rearm_restarts_it() {
    // The divergence bound (1 m) never trips; the saturation guard: 1 µm, 5 periods.
    let (mut m, mut law) = one_axis(f64::INFINITY, 1e-6, 1.0);
    m.guard_saturation(&[1e-6], 5).unwrap();
    // A stage that does not follow (a swapped actuator held at 0): 10 µm asks 100 mN of the
    // 55 mN limit, so the command is clamped every period with the error 10 µm off.
    m.target = vec![10e-6];
    for k in 1..5 {
        let p = m.step(&mut law, Some(&0.0), 1e-3).unwrap();
        assert!(p.clamped && p.tripped.is_none(), "period {k}");
    }
    // A stale period neither counts nor breaks the count.
    assert!(m.step(&mut law, None, 1e-3).unwrap().tripped.is_none());
    let p = m.step(&mut law, Some(&0.0), 1e-3).unwrap();
    let why = p.tripped.unwrap();
    assert!(
        why.contains("5 periods") && why.contains("1.000e-5"),
        "{why}"
    );
    assert_eq!((p.command, p.clamped, law.resets), (Some(0.0), false, 1));
    assert!(m.guard.tripped().unwrap().contains("following error"));
    // Held in the safe state until re-armed.
    assert_eq!(
        m.step(&mut law, Some(&0.0), 1e-3).unwrap().command,
        Some(0.0)
    );
    m.rearm_at(&[0.0]);
    // A target the loop reaches unclamped (2 µm: 20 mN) and a stage on it: no trip, however
    // long the driver reports a clamp of its own.
    m.target = vec![2e-6];
    law.driver_clamped = true;
    for _ in 0..50 {
        let p = m.step(&mut law, Some(&2e-6), 1e-3).unwrap();
        assert!(p.tripped.is_none() && !p.clamped);
    }
    // The driver's clamp with the stage off the reference counts as the law's own does.
    for k in 1..5 {
        let p = m.step(&mut law, Some(&0.0), 1e-3).unwrap();
        assert!(!p.clamped && p.tripped.is_none(), "period {k}");
    }
    assert!(m
        .step(&mut law, Some(&0.0), 1e-3)
        .unwrap()
        .tripped
        .is_some());
    assert_eq!(law.resets, 2);
    assert!(m.guard_saturation(&[1e-6], 0).is_err());
}
