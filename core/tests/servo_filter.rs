//! Servo filters against the analytic response: the discrete filter, run sample by sample on
//! a sine, must show the continuous prototype's magnitude and phase at the bilinear-warped
//! frequency, and the notch its rejection exactly on its frequency.

use flexstage_core::control::biquad::{warped, Prototype};
use flexstage_core::control::servo_filter::{
    NotchParams, SensorLowpassParams, ServoFilterParams, ServoFilters,
};
use nalgebra::Complex;

const RATE: f64 = 1240.0;
const TAU: f64 = 2.0 * std::f64::consts::PI;

/// Amplitude and phase [rad] of the steady-state response of `filter` to sin(2πft), by a
/// least-squares fit of a·sin + b·cos over the second half of 4 s.
fn measured(f: f64, mut filter: impl FnMut(f64) -> f64) -> Complex<f64> {
    let n = (4.0 * RATE) as usize;
    let (mut ss, mut sc, mut cc, mut ys, mut yc) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for k in 0..n {
        let ph = TAU * f * k as f64 / RATE;
        let y = filter(ph.sin());
        if k >= n / 2 {
            let (s, c) = ph.sin_cos();
            ss += s * s;
            sc += s * c;
            cc += c * c;
            ys += y * s;
            yc += y * c;
        }
    }
    let det = ss * cc - sc * sc;
    let a = (ys * cc - yc * sc) / det;
    let b = (yc * ss - ys * sc) / det;
    // a·sin + b·cos = |H| sin(φ + arg H) with H = a + jb.
    Complex::new(a, b)
}

fn assert_close(got: Complex<f64>, want: Complex<f64>, what: &str) {
    let (gm, wm) = (got.norm(), want.norm());
    let dphi = (got / want).arg().to_degrees();
    assert!(
        (gm - wm).abs() < 2e-4 + 1e-3 * wm,
        "{what}: |H| {gm} vs analytic {wm}"
    );
    assert!(dphi.abs() < 0.1, "{what}: phase off by {dphi}°");
}

fn notch_at_280() -> ServoFilterParams {
    ServoFilterParams {
        notch1: NotchParams {
            frequency_hz: vec![280.0],
            rejection: vec![0.05],
            width_hz: vec![60.0],
        },
        ..Default::default()
    }
}

#[test]
fn notch_matches_the_analytic_response_and_rejects_exactly_on_its_frequency() {
    let w0 = TAU * 280.0;
    let proto = Prototype::notch(w0, 60.0 / (2.0 * 280.0), 0.05);
    for f in [5.0, 60.0, 200.0, 265.0, 280.0, 295.0, 400.0, 550.0] {
        let mut sf = ServoFilters::new(&notch_at_280(), 1, RATE).unwrap();
        let got = measured(f, |x| sf.output(0, x));
        let want = proto.response(warped(TAU * f, w0, 1.0 / RATE));
        assert_close(got, want, &format!("notch at {f} Hz"));
    }
    let sf = ServoFilters::new(&notch_at_280(), 1, RATE).unwrap();
    let (h, _) = sf.response(0, 280.0, 1.0 / RATE);
    assert!(
        (h.norm() - 0.05).abs() < 1e-9,
        "rejection at 280 Hz: {}",
        h.norm()
    );
    assert!(
        h.arg().abs() < 1e-9,
        "a symmetric notch has zero phase at its centre: {}",
        h.arg()
    );
    // Pole bandwidth 60 Hz: the notch is back above −3 dB (0.707) well outside ±30 Hz…
    assert!(sf.response(0, 200.0, 1.0 / RATE).0.norm() > 0.707);
    // …and its phase lead/lag near the band edges is that of the analytic prototype (checked
    // above), not zero: the cost of the notch in phase margin.
    assert!(sf.response(0, 265.0, 1.0 / RATE).0.arg().to_degrees() < -20.0);
}

#[test]
fn sensor_lowpass_matches_the_analytic_second_order_response() {
    for zeta in [0.3, std::f64::consts::FRAC_1_SQRT_2] {
        let p = ServoFilterParams {
            sensor_lowpass: SensorLowpassParams {
                cutoff_hz: vec![150.0],
                damping: vec![zeta],
            },
            ..Default::default()
        };
        let w0 = TAU * 150.0;
        let proto = Prototype::lowpass(w0, zeta);
        for f in [3.0, 80.0, 150.0, 300.0, 500.0] {
            let mut sf = ServoFilters::new(&p, 1, RATE).unwrap();
            let got = measured(f, |x| sf.sensor(0, x));
            let want = proto.response(warped(TAU * f, w0, 1.0 / RATE));
            assert_close(got, want, &format!("low-pass ζ {zeta} at {f} Hz"));
        }
        // Pre-warped: exactly the prototype's −90° and 1/(2ζ) at the cut-off.
        let sf = ServoFilters::new(&p, 1, RATE).unwrap();
        let h = sf.response(0, 150.0, 1.0 / RATE).1;
        assert!((h.norm() - 1.0 / (2.0 * zeta)).abs() < 1e-9, "{}", h.norm());
        assert!(
            (h.arg().to_degrees() + 90.0).abs() < 1e-7,
            "{}",
            h.arg().to_degrees()
        );
    }
}

#[test]
fn filters_are_per_axis_and_start_without_a_transient() {
    let p = ServoFilterParams {
        notch1: NotchParams {
            frequency_hz: vec![280.0, 0.0, 300.0],
            ..Default::default()
        },
        notch2: NotchParams {
            frequency_hz: vec![0.0, 0.0, 500.0],
            rejection: vec![0.1],
            width_hz: vec![50.0],
        },
        sensor_lowpass: SensorLowpassParams {
            cutoff_hz: vec![0.0, 200.0, 0.0],
            damping: vec![],
        },
    };
    let mut sf = ServoFilters::new(&p, 3, RATE).unwrap();
    // Axis 1 has no notch: its output passes bit for bit; axis 0 has no sensor low-pass.
    assert_eq!(sf.output(1, 0.123), 0.123);
    assert_eq!(sf.sensor(0, -4.5), -4.5);
    // Axis 2 has both notches (notch1 with the defaults: rejection 0.05, width 0.2·f):
    // its response is the product of the two warped prototypes.
    let dt = 1.0 / RATE;
    for f in [100.0, 300.0, 420.0, 500.0] {
        let (w1, w2, w) = (TAU * 300.0, TAU * 500.0, TAU * f);
        let want = Prototype::notch(w1, 0.1, 0.05).response(warped(w, w1, dt))
            * Prototype::notch(w2, 0.05, 0.1).response(warped(w, w2, dt));
        let got = sf.response(2, f, dt).0;
        assert!(
            (got - want).norm() < 1e-9,
            "axis 2 at {f} Hz: {got} vs {want}"
        );
    }
    // A constant away from zero passes unchanged from the first sample (preset).
    for _ in 0..50 {
        assert!((sf.output(0, 30e-6) - 30e-6).abs() < 1e-18);
        assert!((sf.sensor(1, 12e-6) - 12e-6).abs() < 1e-18);
    }
}

#[test]
fn bad_parameters_are_refused_with_the_field_named() {
    let mut p = notch_at_280();
    p.notch1.frequency_hz = vec![600.0]; // > 0.45 × 1240 = 558 Hz
    let e = ServoFilters::new(&p, 3, RATE).unwrap_err().to_string();
    assert!(
        e.contains("notch1.frequency_hz") && e.contains("558"),
        "{e}"
    );
    let mut p = notch_at_280();
    p.notch1.rejection = vec![0.0];
    assert!(ServoFilters::new(&p, 3, RATE)
        .unwrap_err()
        .to_string()
        .contains("notch1.rejection"));
    let mut p = notch_at_280();
    p.notch1.width_hz = vec![10.0, 20.0];
    let e = ServoFilters::new(&p, 3, RATE).unwrap_err().to_string();
    assert!(
        e.contains("notch1.width_hz") && e.contains("one per axis"),
        "{e}"
    );
    let p = ServoFilterParams {
        sensor_lowpass: SensorLowpassParams {
            cutoff_hz: vec![f64::NAN],
            damping: vec![],
        },
        ..Default::default()
    };
    assert!(ServoFilters::new(&p, 1, RATE)
        .unwrap_err()
        .to_string()
        .contains("sensor_lowpass.cutoff_hz"));
    assert!(!ServoFilters::new(&ServoFilterParams::default(), 3, RATE)
        .unwrap()
        .is_active());
}
