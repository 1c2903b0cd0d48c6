//! Wave generator: trigger ticks computed by hand, derivative continuity at the joins
//! checked against finite differences, the reused paper shapes where they must be.

use flexstage_core::wave::params::WaveParams;
use flexstage_core::wave::{Segment, TriggerKind, WaveGenerator, WaveTable};

fn params(kinds: &[&str], dur: &[f64], amp: &[f64]) -> WaveParams {
    WaveParams {
        segments: kinds.iter().map(|s| s.to_string()).collect(),
        duration_s: dur.to_vec(),
        amplitude: amp.to_vec(),
        ..Default::default()
    }
}

#[test]
fn triggers_fire_on_the_first_servo_tick_at_or_after_their_time() {
    // 1 s sine table, stretched ×2, three cycles at 1240 Hz: a cycle is 2480 ticks; the
    // point at 0.25 s of table time is 0.5 s = tick 620 of each cycle, 0.6 s → 1.2 s = 1488.
    let mut p = params(&["sine"], &[1.0], &[4e-6]);
    p.table_rate = 2.0;
    p.cycles = 3;
    p.trigger_points_s = vec![0.6, 0.25];
    let g = p.generator(1240.0, 3).unwrap();
    let mut got = Vec::new();
    for k in 0..8000 {
        for e in g.sample(k).events {
            got.push((k, e.kind, e.cycle));
        }
    }
    let mut want = Vec::new();
    for c in 0..3u64 {
        want.push((2480 * c, TriggerKind::CycleStart, c));
        want.push((2480 * c + 620, TriggerKind::Point(1), c));
        want.push((2480 * c + 1488, TriggerKind::Point(0), c));
    }
    want.push((7440, TriggerKind::End, 2));
    assert_eq!(got, want);
    // The 0.25 s point of a 1 Hz sine is its crest.
    let s = g.sample(620);
    assert!((s.d[0][0] - 4e-6).abs() < 1e-15 && !s.finished);
    assert!(g.sample(7440).finished && g.sample(7440).d[0][0].abs() < 1e-15);
    // Off the grid: 0.4 ms at 1 kHz falls between ticks 0 and 1 and fires on tick 1.
    let mut p = params(&["ramp"], &[0.01], &[1e-6]);
    p.trigger_points_s = vec![0.0004];
    let g = p.generator(1000.0, 1).unwrap();
    assert!(g
        .sample(0)
        .events
        .iter()
        .all(|e| e.kind == TriggerKind::CycleStart));
    assert_eq!(g.sample(1).events[0].kind, TriggerKind::Point(0));
    assert!(g.sample(1).events.len() == 1 && g.sample(2).events.is_empty());
}

/// Central difference of derivative `o` of component 0 at table time `t`.
fn fd(t: &WaveTable, tau: f64, o: usize, h: f64) -> f64 {
    (t.at(tau + h).d[0][o] - t.at(tau - h).d[0][o]) / (2.0 * h)
}

#[test]
fn tanh_tables_are_c3_across_joins_and_the_wrap_and_a_sine_to_ramp_join_is_not() {
    // Up 10 µm, down 10 µm: a closed table, C³ everywhere (paper 001's flatness input).
    let mut p = params(&["tanh_step", "tanh_step"], &[0.5, 0.5], &[10e-6, -10e-6]);
    p.lambda_per_s = vec![40.0, 40.0];
    p.require_c3 = true;
    p.cycles = 0;
    let t = p.table().unwrap();
    assert_eq!(t.joins(true), vec![Some(3), Some(3)]);
    assert!(t.drift()[0].abs() < 1e-18);
    // The analytic derivatives agree with finite differences of the one below, on both
    // sides of the join at 0.5 s and inside the segments.
    for tau in [0.2, 0.25, 0.49, 0.5, 0.51, 0.7] {
        for o in 0..3 {
            let h = 1e-5;
            let (num, ana) = (fd(&t, tau, o, h), t.at(tau).d[0][o + 1]);
            let scale = 10e-6 * 40f64.powi(o as i32 + 1);
            assert!(
                (num - ana).abs() < 1e-4 * scale,
                "τ {tau} d{}: {num} vs {ana}",
                o + 1
            );
        }
    }
    // A sine of whole periods then a ramp: the value is continuous, the slope is not.
    let mut p = params(&["sine", "ramp"], &[1.0, 0.5], &[2e-6, 1e-6]);
    let t = p.table().unwrap();
    assert_eq!(t.joins(false), vec![Some(0)]);
    let left = t.at(1.0 - 1e-9).d[0][1];
    let right = t.at(1.0 + 1e-9).d[0][1];
    assert!((left - 2e-6 * std::f64::consts::TAU).abs() < 1e-12 && (right - 2e-6).abs() < 1e-15);
    p.require_c3 = true;
    let e = p.table().unwrap_err().to_string();
    assert!(e.contains("segment 0 → 1") && e.contains("only C0"), "{e}");
    // Repeated, each pass starts where the last ended: a repeated tanh step is paper 001's
    // staircase, C³ across the wrap too; a repeated sine-then-ramp is C0 on the wrap.
    let mut p = params(&["tanh_step"], &[0.5], &[5e-6]);
    p.lambda_per_s = vec![40.0];
    p.cycles = 4;
    assert_eq!(p.table().unwrap().joins(true), vec![Some(3)]);
    let mut p = params(&["sine", "ramp"], &[1.0, 0.5], &[2e-6, 1e-6]);
    p.cycles = 0;
    assert_eq!(p.table().unwrap().joins(true), vec![Some(0), Some(0)]);
    p.segments.reverse();
    p.require_c3 = true;
    let e = p.table().unwrap_err().to_string();
    assert!(e.contains("segment 0 → 1"), "{e}");
}

#[test]
fn amplitude_offset_table_rate_and_endless_ramps() {
    let t = WaveTable::new(vec![Segment::ramp(1e-6, 0.5, 0).unwrap()], 1).unwrap();
    // ×3, +2 µm, table rate 4 (a 0.5 s table lasts 2 s), endless, at 100 Hz.
    let g = WaveGenerator::new(t, 3.0, vec![2e-6], 4.0, 0, vec![], 100.0).unwrap();
    let s = g.sample(100); // 1 s: half-way through cycle 0
    assert!((s.d[0][0] - (2e-6 + 1.5e-6)).abs() < 1e-18, "{}", s.d[0][0]);
    // Slope 1 µm / 0.5 s of table time → 2 µm/s ×3 /4 in servo time.
    assert!((s.d[0][1] - 1.5e-6).abs() < 1e-18, "{}", s.d[0][1]);
    // Endless: cycle 2 starts where cycle 1 ended, 2 × 3 µm up.
    let s = g.sample(450);
    assert!((s.d[0][0] - (2e-6 + 6e-6 + 0.75e-6)).abs() < 1e-17 && !s.finished);
    let bad = WaveGenerator::new(
        WaveTable::new(vec![Segment::ramp(1e-6, 0.5, 0).unwrap()], 1).unwrap(),
        1.0,
        vec![],
        1.0,
        1,
        vec![0.5],
        100.0,
    );
    assert!(bad.unwrap_err().to_string().contains("trigger point 0.5"));
}

#[test]
fn paper_ellipse_and_random_segments_close_on_themselves() {
    // Paper 002's ellipse at constant feed: half the time is half the arc, the far vertex.
    let mut p = params(&["ellipse"], &[2.0], &[30e-6]);
    p.radius_b_m = vec![10e-6];
    let t = p.table().unwrap();
    assert_eq!(t.components(), 2);
    let half = t.at(1.0).d.clone();
    assert!(
        (half[0][0] + 60e-6).abs() < 1e-10 && half[1][0].abs() < 1e-10,
        "{half:?}"
    );
    assert!(t.drift().iter().all(|d| d.abs() < 1e-12));
    // Arc-length timing gives no analytic 2nd/3rd derivative: the table cannot claim C³.
    p.require_c3 = true;
    p.cycles = 0;
    let e = p.table().unwrap_err().to_string();
    assert!(e.contains("only C1"), "{e}");
    // The random segment is periodic over its duration: no drift, C³ on the wrap.
    let mut p = params(&["random"], &[2.0], &[1e-6]);
    p.frequency_hz = vec![10.0];
    p.require_c3 = true;
    p.cycles = 0;
    let t = p.table().unwrap();
    assert!(t.drift()[0].abs() < 1e-15);
    let x: Vec<f64> = (0..2000).map(|k| t.at(k as f64 * 1e-3).d[0][0]).collect();
    let mean = x.iter().sum::<f64>() / 2000.0;
    let rms = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / 2000.0).sqrt();
    assert!((rms - 1e-6).abs() < 0.3e-6, "rms {rms}"); // paper 001's RMS, 1 µm
}

#[test]
fn bad_wave_parameters_name_the_segment_and_field() {
    let p = params(&["sine", "square"], &[1.0, 1.0], &[]);
    assert!(p
        .table()
        .unwrap_err()
        .to_string()
        .contains("segment 1: kind `square`"));
    let p = params(&["sine", "ramp"], &[1.0], &[]);
    assert!(p
        .table()
        .unwrap_err()
        .to_string()
        .contains("`duration_s` has 1 entries for 2"));
    let p = params(&["sine"], &[-1.0], &[1e-6]);
    assert!(p
        .table()
        .unwrap_err()
        .to_string()
        .contains("segment 0 (sine)"));
    let mut p = params(&["ellipse"], &[1.0], &[1e-6]);
    p.component = vec![2];
    assert!(p
        .generator(1240.0, 3)
        .unwrap_err()
        .to_string()
        .contains("axis 3"));
}
