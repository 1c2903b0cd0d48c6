//! Unit tests of the programmed CNC paths and the elliptical distortion.

use super::*;

#[test]
fn circle_runs_at_constant_feed_and_closes() {
    let f = 100e-3 / 60.0; // 100 mm/min
    let p = ProgrammedPath::circle([0.01, -0.02, 0.003], 0.025, f, 0.3, 1.0).unwrap();
    assert!((p.length_m() - 2.0 * PI * 0.025).abs() < 1e-15);
    // 2π·25 mm at 100 mm/min = 94.25 s.
    assert!((p.duration_s() - 94.2478).abs() < 1e-3);
    let dt = 0.01;
    for k in 1..9000 {
        let t = k as f64 * dt;
        let a = p.position(t - dt);
        let b = p.position(t + dt);
        let v = distance3(a, b) / (2.0 * dt);
        assert!((v / f - 1.0).abs() < 1e-6, "t {t}: {v}");
        let x = p.position(t);
        let r = ((x[0] - 0.01).powi(2) + (x[1] + 0.02).powi(2)).sqrt();
        assert!((r - 0.025).abs() < 1e-15 && x[2] == 0.003);
        let vel = p.velocity(t);
        let num = [(b[0] - a[0]) / (2.0 * dt), (b[1] - a[1]) / (2.0 * dt)];
        assert!((vel[0] - num[0]).abs() < 1e-9 && (vel[1] - num[1]).abs() < 1e-9);
    }
    assert!(distance3(p.position(0.0), p.position(1e3)) < 1e-15);
    assert_eq!(p.velocity(1e3), [0.0; 3]);
    assert_eq!(p.position(-1.0), p.position(0.0));
}

#[test]
fn line_segments_and_ellipse_arc_join_and_keep_the_feed() {
    let (a, b) = (0.03, 0.02);
    let seg = vec![
        PathSegment::Line {
            from: [-0.01, -b, 0.0],
            to: [0.0, -b, 0.0],
        },
        PathSegment::Ellipse {
            centre: [0.0, 0.0, 0.0],
            semi_major_m: a,
            semi_minor_m: b,
            rotation_rad: 0.0,
            start_param_rad: -PI / 2.0,
            sweep_rad: PI,
        },
        PathSegment::Line {
            from: [0.0, b, 0.0],
            to: [-0.01, b, 0.0],
        },
    ];
    let f = 2e-3;
    let p = ProgrammedPath::new(seg, f).unwrap();
    // Half-ellipse perimeter (Ramanujan II is exact to ~1e-10 here) + 2 × 10 mm.
    let h = ((a - b) / (a + b)).powi(2);
    let half = PI * (a + b) * (1.0 + 3.0 * h / (10.0 + (4.0 - 3.0 * h).sqrt())) / 2.0;
    assert!(
        (p.length_m() - (half + 0.02)).abs() < 1e-9,
        "{}",
        p.length_m()
    );
    let dt = 1e-3;
    let n = (p.duration_s() / dt) as usize;
    for k in 1..n - 1 {
        let t = k as f64 * dt;
        let v = distance3(p.position(t - dt), p.position(t + dt)) / (2.0 * dt);
        // Chords shorten at the ellipse's tightest curvature by ~1e-8; the table adds less.
        assert!((v / f - 1.0).abs() < 1e-6, "t {t}: {v}");
    }
    let mid = p.position((0.01 + half / 2.0) / f);
    assert!((mid[0] - a).abs() < 1e-6 && mid[1].abs() < 1e-6, "{mid:?}");
    assert!(distance3(p.position(1e9), [-0.01, b, 0.0]) < 1e-15);
}

#[test]
fn broken_chain_and_bad_values_are_named() {
    let e = ProgrammedPath::new(
        vec![
            PathSegment::Line {
                from: [0.0; 3],
                to: [1e-3, 0.0, 0.0],
            },
            PathSegment::Line {
                from: [1.1e-3, 0.0, 0.0],
                to: [2e-3, 0.0, 0.0],
            },
        ],
        1e-3,
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("segment 1") && e.to_string().contains("join"),
        "{e}"
    );
    let e = ProgrammedPath::circle([0.0; 3], -1.0, 1e-3, 0.0, 1.0).unwrap_err();
    assert!(e.to_string().contains("radius_m"), "{e}");
    assert!(ProgrammedPath::circle([0.0; 3], 1.0, 0.0, 0.0, 1.0).is_err());
    assert!(ProgrammedPath::new(vec![], 1.0).is_err());
    assert!(EllipticalDistortion::new(0.025, 0.7, 0.0).is_err());
}

#[test]
fn distortion_is_two_lobed_and_the_papers_omega_is_two_pi_times_the_feed_rate() {
    let d = EllipticalDistortion::new(0.025, 1e-4, 0.0).unwrap();
    assert!((d.out_of_roundness_m() - 5e-6).abs() < 1e-18);
    assert!((d.radius_m(PI / 4.0) - 0.025 * (1.0 + 1e-4)).abs() < 1e-15);
    assert!((d.radius_m(3.0 * PI / 4.0) - 0.025 * (1.0 - 1e-4)).abs() < 1e-15);
    // Two maxima per revolution.
    let n = 3600;
    let r: Vec<f64> = (0..n)
        .map(|k| d.radius_m(2.0 * PI * k as f64 / n as f64))
        .collect();
    let maxima = (0..n)
        .filter(|&k| r[k] > r[(k + n - 1) % n] && r[k] >= r[(k + 1) % n])
        .count();
    assert_eq!(maxima, 2);
    let f = 100e-3 / 60.0;
    let om = EllipticalDistortion::paper_omega_rad_s(f, 0.025);
    let w = EllipticalDistortion::feed_angular_velocity_rad_s(f, 0.025);
    assert!((om / w - 2.0 * PI).abs() < 1e-12, "{om} {w}");
}
