//! Paper 001 (three-axis APA tripod, flatness control, hysteresis compensation): the simulated
//! stage against the paper's numbers (with tolerances), against invariants, and estimates
//! recovered from generated signals (simulated OMA, kick tests).
//!
//! The full reproduction runs once (≈ 2 s in release) and is shared by the tests.

mod common;

use std::sync::OnceLock;

use nalgebra::Vector3;

use flexstage_core::stages::tripod_3axis::experiments::{pyramid, run_loop, LoopMode};
use flexstage_core::stages::tripod_3axis::flatness::{state_from_flat, FlatnessGains};
use flexstage_core::stages::tripod_3axis::reference::{
    FlatReference, NonSmoothPolicy, RefSample, SampledReference,
};
use flexstage_core::stages::tripod_3axis::reproduce::{self as repro, TripodReport};
use flexstage_core::stages::tripod_3axis::restricted::{network_frequencies_hz, sizing_check};
use flexstage_core::stages::tripod_3axis::{reproduce, TripodError, TripodSetup};
use flexstage_core::trajectory::tanh_steps::TanhSteps;

const URDF: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/urdf/tripod_3axis.urdf"
));
const PARAMS: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/params/tripod_3axis.yaml"
));

fn setup() -> &'static TripodSetup {
    static S: OnceLock<TripodSetup> = OnceLock::new();
    S.get_or_init(|| {
        TripodSetup::load(
            URDF,
            "urdf/tripod_3axis.urdf",
            PARAMS,
            "params/tripod_3axis.yaml",
        )
        .unwrap()
    })
}

fn report() -> &'static TripodReport {
    static R: OnceLock<TripodReport> = OnceLock::new();
    R.get_or_init(|| repro::run(setup()).unwrap())
}

use common::rel;

/// (z, θx, θy) order of our arrays for Table 3's modes 3, 2, 1.
const TABLE3_MODEL: [f64; 3] = [211.0, 202.0, 185.0];
const TABLE3_OMA: [f64; 3] = [214.0, 200.0, 186.0];

// ------------------------------------------------------------------ model from the URDF

#[test]
fn params_file_equals_the_documented_defaults() {
    let p = &setup().params;
    assert_eq!(p.controller.k_fl_per_s, [200.0; 3]);
    assert_eq!(
        p.apa_driver,
        flexstage_core::actuator::apa::ApaParams::default()
    );
    assert_eq!(p.experiments.pyramid_duration_s, 50.0);
}

#[test]
fn table3_mechanical_model_within_2_percent_and_the_flexure_network_agrees() {
    let r = report();
    for (i, want) in TABLE3_MODEL.iter().enumerate() {
        let (m, n) = (r.mechanical_hz[i], r.network_hz.0[i]);
        assert!(rel(m, *want) < 0.02, "(17) DOF {i}: {m}");
        // The 3-D network (all six stiffnesses of every flexure) is an independent model of the
        // same URDF: within 2 % of Table 3 as well.
        assert!(rel(n, *want) < 0.02, "network DOF {i}: {n}");
    }
    // Mode order of Table 3: θy < θx < z.
    assert!(r.mechanical_hz[2] < r.mechanical_hz[1] && r.mechanical_hz[1] < r.mechanical_hz[0]);
}

#[test]
fn sizing_rules_hold_and_decide_the_table2_reading_of_k_b2_4() {
    let s = &report().sizing;
    assert!(s.rule1_holds(), "{s:?}");
    assert!(s.rule2_holds(), "{s:?}");
    assert!(s.principal_hz.iter().all(|f| *f > 100.0));
    assert!(s.stroke_loss_open_circuit < 0.2 && s.stroke_loss_voltage_driven < 0.2);
    // docs/papers.md §2(c): flexure 4's k_b2 reads 46032 or 4603.2. With 4603.2 the
    // restricted x/y resonances fall below the principal ones: rule 1 picks 46032.
    let alt = URDF.replace("k_b2=\"46032\"", "k_b2=\"4603.2\"");
    let a = TripodSetup::load(&alt, "alt.urdf", PARAMS, "p.yaml").unwrap();
    let k_e = a.params.apa_driver.short_circuit_stiffness_n_per_m();
    let sa = sizing_check(&a.geometry, &a.model.mech, k_e).unwrap();
    assert!(!sa.rule1_holds(), "{sa:?}");
}

#[test]
fn restricted_stiffness_eq22_matches_the_network_and_k_t_dominates() {
    for l in &report().lines {
        assert!(
            rel(l.longitudinal_network, l.longitudinal_eq22) < 0.03,
            "{l:?}"
        );
        assert!(
            l.transversal_network > 20.0 * l.longitudinal_network,
            "{l:?}"
        );
    }
    let (p, r) = network_frequencies_hz(&setup().geometry, &setup().model.mech, 2.0e6).unwrap();
    let pmax = p.iter().cloned().fold(0.0, f64::max);
    assert!(
        r.iter().all(|f| *f > 1.2 * pmax),
        "restricted {r:?} vs principal {p:?}"
    );
}

// ------------------------------------------------------------------ Table 1

#[test]
fn table1_roots_electrical_mechanical_and_k_fl() {
    let r = report();
    let mut e = r.electrical_poles.clone();
    e.sort_by(|a, b| b.total_cmp(a));
    for (o, p) in e.iter().zip([-12694.0, -12696.0, -12698.0]) {
        assert!(rel(*o, p) < 5e-4, "electrical {o} vs {p}");
    }
    // Spread of the three electrical roots: the paper's 4 s⁻¹, from the coupling to the modes.
    assert!(
        (e[0] - e[2]).abs() > 2.0 && (e[0] - e[2]).abs() < 8.0,
        "{e:?}"
    );
    for (pole, (re, im)) in
        r.mechanical_poles
            .iter()
            .zip([(-7.0, 1075.0), (-8.0, 1162.0), (-9.0, 1227.0)])
    {
        assert!(rel(pole.s.im, im) < 0.015, "Im {} vs {im}", pole.s.im);
        // Real parts: the R_e shunt damping alone (C_v = 0) gives the paper's −7/−8/−9 within 15 %.
        assert!(rel(pole.s.re, re) < 0.15, "Re {} vs {re}", pole.s.re);
    }
    assert_eq!(r.k_fl_roots.len(), 3);
    assert!(
        r.k_fl_roots.iter().all(|k| (k + 200.0).abs() < 1e-6),
        "{:?}",
        r.k_fl_roots
    );
}

// ------------------------------------------------------------------ §2(g)1, OMA

#[test]
fn simulated_oma_recovers_the_voltage_held_poles_not_the_open_circuit_ones() {
    let r = report();
    // OMA with the APAs short-circuited: the peaks are the poles of (27) (the simulation knows
    // nothing else), 7–9 % below the open-circuit model (17).
    let mut want: Vec<f64> = r.mechanical_poles.iter().map(|p| p.f_hz).collect();
    want.reverse(); // (z, θx, θy) = descending frequency
    for (i, w) in want.iter().enumerate() {
        assert!(
            rel(r.oma.frequencies_hz[i], *w) < 0.005,
            "OMA {i}: {} vs {}",
            r.oma.frequencies_hz[i],
            w
        );
        let drop = 1.0 - r.oma.frequencies_hz[i] / r.mechanical_hz[i];
        assert!(drop > 0.05 && drop < 0.10, "drop {drop}");
    }
    // If the APA's 2 N/µm were its short-circuit stiffness, the OMA would find the paper's
    // 186/200/214 Hz within 1.5 % — the reading under which the paper's comparison holds.
    for (f, paper) in r
        .oma_if_short_circuit_kp
        .frequencies_hz
        .iter()
        .zip(TABLE3_OMA)
    {
        assert!(rel(*f, paper) < 0.015, "{f} vs {paper}");
    }
}

// ------------------------------------------------------------------ flatness

#[test]
fn feedforward_alone_on_the_nominal_model_tracks_a_c3_reference_to_numerical_noise() {
    let s = setup();
    let r = TanhSteps::pyramid(&[25e-6, 100e-6, -100e-6], 2, 10.0, 10.0).unwrap();
    let g = FlatnessGains::new(&s.model).unwrap();
    let dt = s.params.controller.sample_time_s;
    let run = |ramp: bool| {
        let mut p = s.plant_of(s.model.clone(), 0, false).unwrap();
        let mut worst: f64 = 0.0;
        for k in 0..100_000 {
            let t = k as f64 * dt;
            worst = worst.max((p.truth().x - r.sample(t).y).abs().max());
            let v0 = g.voltage(&r.sample(t));
            if ramp {
                p.step_ramp(&v0, &g.voltage(&r.sample(t + dt)));
            } else {
                p.step(&v0, &Vector3::zeros());
            }
        }
        worst
    };
    // Voltage interpolated between samples: the inversion is exact, the residual is the
    // interpolation error of a C^∞ voltage (≈ 1e-12 m on a 25 µm / 100 µrad move).
    let exact = run(true);
    assert!(exact < 5e-12, "first-order hold: {exact:e}");
    // Voltage held (a DAC): the half-sample delay shows, a few nm — the test can fail.
    let held = run(false);
    assert!(held > 1e-9, "zero-order hold: {held:e}");
    // And the state of the flat map is the plant's state.
    let rs = r.sample(3.3);
    let (x, xd, q) = state_from_flat(&s.model, &rs).unwrap();
    assert_eq!((x, xd), (rs.y, rs.yd));
    assert!(q.iter().all(|c| c.is_finite()));
}

#[test]
fn non_c3_references_are_rejected_or_smoothed_never_differentiated() {
    let s = setup();
    let dt = s.params.controller.sample_time_s;
    let steps: Vec<Vector3<f64>> = (0..20_000)
        .map(|k| Vector3::new(if k >= 5000 { 10e-6 } else { 0.0 }, 0.0, 0.0))
        .collect();
    let e = SampledReference::new(&steps, dt, NonSmoothPolicy::Reject, 50.0, 50.0).unwrap_err();
    assert!(matches!(e, TripodError::Reference(_)));
    assert!(e.to_string().contains("sample 5000"), "{e}");
    let r = SampledReference::new(&steps, dt, NonSmoothPolicy::Smooth, 50.0, 50.0).unwrap();
    assert_eq!(r.warnings.len(), 1);
    // Closed loop on the smoothed step: the voltage stays in range, no spike at the step.
    let mut vmax: f64 = 0.0;
    let sum = run_loop(
        s,
        &r,
        LoopMode::Closed { compensator: true },
        1.9,
        3,
        None,
        &mut |x| {
            vmax = vmax.max(x.v.max());
        },
    )
    .unwrap();
    assert_eq!(sum.saturated_steps, 0);
    assert!(vmax < 40.0, "peak voltage {vmax}");
    // A non-finite reference sample is refused by the controller.
    let mut c = s.controller().unwrap();
    let bad = RefSample {
        yd: Vector3::new(f64::NAN, 0.0, 0.0),
        ..Default::default()
    };
    assert!(c.update(dt, &bad, &Default::default(), true).is_err());
}

// ------------------------------------------------------------------ Figs. 12/13

#[test]
fn open_loop_feedforward_is_good_at_small_amplitude_and_degrades_after_the_reversal() {
    let ol = &report().open_loop;
    let first = ol.plateaus[1];
    assert!((first.level[0] - 5e-6).abs() < 1e-12);
    assert!(
        first.max_err_measured[0] < 0.01 * 5e-6,
        "first plateau {:e}",
        first.max_err_measured[0]
    );
    let worst = ol.worst_z_after_reversal();
    assert!(
        worst > 20.0 * first.max_err_measured[0],
        "after reversal {worst:e}"
    );
    // The first plateau after the top (20 µm on the way down) is off by more than 2 %.
    let down_20 = ol.plateaus[ol.peak_index() + 1];
    assert!(down_20.max_err_measured[0] > 0.02 * down_20.level[0]);
}

#[test]
fn closed_loop_static_errors_are_below_the_papers_18_nm_and_0_21_urad() {
    let r = report();
    for run in [&r.closed_comp, &r.closed_plain] {
        let (z, rot) = run.max_static_error(true);
        assert!(z < 18e-9, "{:?}: z {z:e}", run.mode);
        assert!(rot < 0.21e-6, "{:?}: rotation {rot:e}", run.mode);
        let (zt, rt) = run.max_static_error(false);
        assert!(zt < 18e-9 && rt < 0.21e-6);
        assert_eq!(run.summary.saturated_steps, 0);
    }
    // The feedback removes the open loop's micrometre errors: three orders of magnitude.
    let (zo, _) = r.open_loop.max_static_error(true);
    assert!(zo > 100.0 * r.closed_comp.max_static_error(true).0);
}

// ------------------------------------------------------------------ Fig. 16

#[test]
fn tracking_error_grows_with_frequency_without_the_compensator_and_is_much_lower_with_it() {
    let r = report();
    let mean =
        |run: &flexstage_core::stages::tripod_3axis::experiments::TrackingRun, lo: f64, hi: f64| {
            let v: Vec<f64> = run
                .points
                .iter()
                .filter(|p| p.f_hz >= lo && p.f_hz <= hi)
                .map(|p| p.ratio)
                .collect();
            v.iter().sum::<f64>() / v.len() as f64
        };
    let (lo, hi) = (
        mean(&r.tracking_plain, 1.0, 5.0),
        mean(&r.tracking_plain, 20.0, 25.0),
    );
    assert!(hi > 2.0 * lo, "no compensator: 1–5 Hz {lo}, 20–25 Hz {hi}");
    for (a, b) in r.tracking_plain.points.iter().zip(&r.tracking_comp.points) {
        if a.f_hz >= 5.0 {
            assert!(
                b.ratio < 0.2 * a.ratio,
                "{} Hz: {} vs {}",
                a.f_hz,
                b.ratio,
                a.ratio
            );
        }
    }
    assert!(r.tracking_comp.rms_error < 0.3 * r.tracking_plain.rms_error);
    assert_eq!(
        r.tracking_plain.summary.saturated_steps + r.tracking_comp.summary.saturated_steps,
        0
    );
    let svg = flexstage_analyse::tripod_fig16::fig16_svg(r);
    assert!(svg.starts_with("<svg") && svg.contains("polyline"));
}

// ------------------------------------------------------------------ damping from kick tests

/// Damping ratio of the θx mode estimated from the envelope of a kicked closed loop (no
/// noise, no hysteresis): two windows of the true θx, 0.3 s apart.
fn kicked_theta_x_damping(compensator: bool, filter_hz: f64, zeta_mech: f64) -> f64 {
    let mut p = setup().params.clone();
    p.controller.compensator_filter_hz = filter_hz;
    p.stage_sim.mechanical_damping_ratio = zeta_mech;
    p.stage_sim.hysteresis = false;
    p.apa_driver.sg_noise_rms_m = 0.0;
    p.stage_sim.accelerometer.noise_rms_m_per_s2 = 0.0;
    let s = TripodSetup::new(setup().geometry.clone(), p).unwrap();
    let still = TanhSteps::pyramid(&[0.0, 0.0, 0.0], 1, 1.0, 10.0).unwrap();
    let kick = |t: f64| {
        if t < 1e-3 {
            Vector3::new(0.0, 0.01, 0.0)
        } else {
            Vector3::zeros()
        }
    };
    let mut peaks = [0.0f64; 2];
    run_loop(
        &s,
        &still,
        LoopMode::Closed { compensator },
        0.5,
        0,
        Some(&kick),
        &mut |x| {
            let w = if (0.1..0.15).contains(&x.t_s) {
                0
            } else if (0.4..0.45).contains(&x.t_s) {
                1
            } else {
                2
            };
            if w < 2 {
                peaks[w] = peaks[w].max(x.truth.x[1].abs());
            }
        },
    )
    .unwrap();
    let omega = s.model.mechanical_poles().unwrap()[1].s.im;
    (peaks[0] / peaks[1]).ln() / (0.3 * omega)
}

#[test]
fn flatness_feedback_keeps_the_shunt_damping_and_the_raw_compensator_removes_it() {
    let table1 = 8.0 / 1162.0; // ζ of Table 1's θx root
    let plain = kicked_theta_x_damping(false, 0.0, 0.0);
    assert!(
        rel(plain, table1) < 0.2,
        "no compensator: ζ {plain} vs {table1}"
    );
    // The paper's compensator (no filter) enforces q/C̄ + αF1 = V1 every sample: the R_e·q̇
    // drop and its shunt damping vanish; with C_v = 0 the θx mode is left undamped.
    let raw = kicked_theta_x_damping(true, 0.0, 0.0);
    assert!(raw.abs() < 0.001, "raw compensator: ζ {raw}");
    // Our default (150 Hz low-pass on the compensation) keeps most of it.
    let filtered =
        kicked_theta_x_damping(true, setup().params.controller.compensator_filter_hz, 0.0);
    assert!(filtered > 0.003, "filtered compensator: ζ {filtered}");
    // So does a little structural damping with the raw compensator.
    assert!(kicked_theta_x_damping(true, 0.0, 0.003) > 0.001);
}

// ------------------------------------------------------------------ limits, bad input, determinism

#[test]
fn apa_voltage_never_leaves_its_range_even_for_an_impossible_reference() {
    let s = setup();
    // 300 µm in z: far beyond the ≈ 100 µm stroke.
    let r = TanhSteps::pyramid(&[300e-6, 0.0, 0.0], 1, 2.0, 10.0).unwrap();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let sum = run_loop(
        s,
        &r,
        LoopMode::Closed { compensator: true },
        2.0,
        4,
        None,
        &mut |x| {
            lo = lo.min(x.v.min());
            hi = hi.max(x.v.max());
        },
    )
    .unwrap();
    assert!(lo >= -20.0 && hi <= 150.0, "{lo} … {hi}");
    assert!(sum.saturated_steps > 0);
}

#[test]
fn bad_urdf_and_params_name_the_place() {
    let bad = URDF.replacen("k_b=\"104.7\"", "k_b=\"-104.7\"", 1);
    let e = reproduce(&bad, "urdf/tripod_3axis.urdf", PARAMS, "p.yaml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("urdf/tripod_3axis.urdf") && e.contains("flexure_1_a") && e.contains("k_b"),
        "{e}"
    );
    let bad = PARAMS.replace(
        "k_fl_per_s: [200.0, 200.0, 200.0]",
        "k_fl_per_s: [200.0, 0.0, 200.0]",
    );
    let e = TripodSetup::load(URDF, "u", &bad, "params/tripod_3axis.yaml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("params/tripod_3axis.yaml")
            && e.contains("controller")
            && e.contains("k_fl_per_s"),
        "{e}"
    );
    let bad = PARAMS.replace(
        "observer_bandwidth_hz: 100.0",
        "observer_bandwith_hz: 100.0",
    );
    let e = TripodSetup::load(URDF, "u", &bad, "p.yaml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("sensor_fusion") && e.contains("observer_bandwith_hz"),
        "{e}"
    );
}

#[test]
fn same_seed_is_bit_identical_and_another_stream_differs() {
    let s = setup();
    let a = pyramid(s, LoopMode::Closed { compensator: true }, 7).unwrap();
    let b = pyramid(s, LoopMode::Closed { compensator: true }, 7).unwrap();
    let c = pyramid(s, LoopMode::Closed { compensator: true }, 8).unwrap();
    let bits = |r: &flexstage_core::stages::tripod_3axis::experiments::PyramidRun| -> Vec<u64> {
        r.trace.iter().map(|p| p.measured.to_bits()).collect()
    };
    assert_eq!(bits(&a), bits(&b));
    assert_ne!(bits(&a), bits(&c));
}

#[test]
fn reproduce_rows_cover_the_papers_tables() {
    let rows = flexstage_core::stages::tripod_3axis::rows::rows(setup(), report()).unwrap();
    for t in [
        "App. B",
        "Table 1",
        "Table 3",
        "§5.1 sizing",
        "Eq. 20",
        "Eq. 22",
        "APA 120ML",
        "Fig. 12",
        "Fig. 13",
        "Fig. 16",
    ] {
        assert!(rows.iter().any(|r| r.table == t), "no rows for {t}");
    }
    assert!(rows
        .iter()
        .all(|r| r.ours.map(|v| v.is_finite()).unwrap_or(false)));
}

/// Regenerates the material of docs/tripod_3axis.md: prints the reproduction table, the Fig. 16
/// table and the sensitivity notes, and writes docs/tripod_3axis_fig16.svg. Run explicitly:
/// `cargo test --release --test tripod_3axis -- --ignored --nocapture`.
#[test]
#[ignore]
fn regenerate_docs_material() {
    let s = setup();
    let r = report();
    let rows = flexstage_core::stages::tripod_3axis::rows::rows(s, r).unwrap();
    println!("{}", flexstage_analyse::tables::to_markdown(&rows));
    println!("{}", flexstage_analyse::tripod_fig16::fig16_markdown(r));
    let svg = flexstage_analyse::tripod_fig16::fig16_svg(r);
    std::fs::write(
        concat!(env!("CARGO_MANIFEST_DIR"), "/docs/tripod_3axis_fig16.svg"),
        svg,
    )
    .unwrap();
    let l = &s.model.mech.lines[0];
    let (g, gf) = l.sg_position_gains();
    println!("strain gauge → x: g_sg = {g:.5} (paper b/a = {:.5}, gain error {:+.2} %), g_F = {gf:.3e} m/N", l.b / l.a, 100.0 * (l.b / l.a / g - 1.0));
    // Sensitivity of k_t to the APA-mount and k_s assumptions.
    for (what, f) in [("APA mount ×0.5", 0.5), ("APA mount ×2", 2.0)] {
        let mut geo = s.geometry.clone();
        for line in &mut geo.lines {
            line.apa_mount.k_lateral *= f;
            line.apa_mount.k_bend *= f;
            line.apa_mount.k_torsion *= f;
        }
        let lr =
            flexstage_core::stages::tripod_3axis::restricted::line_restricted(&geo, 2.0e6).unwrap();
        println!(
            "{what}: k_t = {:.3} N/µm (nominal {:.3})",
            lr[0].transversal_network * 1e-6,
            r.lines[0].transversal_network * 1e-6
        );
    }
    for (what, f) in [("k_s ×0.5", 0.5), ("k_s ×2", 2.0)] {
        let mut geo = s.geometry.clone();
        for line in &mut geo.lines {
            for fl in &mut line.flexures {
                fl.stiffness.k_s *= f;
            }
        }
        let lr =
            flexstage_core::stages::tripod_3axis::restricted::line_restricted(&geo, 2.0e6).unwrap();
        let mech =
            flexstage_core::stages::tripod_3axis::MechanicalModel::new(&geo, 2.0e6, 0.0, 0.0)
                .unwrap();
        let (p, rr) = network_frequencies_hz(&geo, &mech, 2.0e6).unwrap();
        println!(
            "{what}: k_t = {:.3} N/µm, network principal {p:.1?} restricted {rr:.1?}",
            lr[0].transversal_network * 1e-6
        );
    }
    for (c, f) in [
        (false, 0.0),
        (true, 0.0),
        (true, 50.0),
        (true, 150.0),
        (true, 300.0),
    ] {
        println!(
            "kick ζ(θx): compensator {c}, filter {f} Hz: {:.5}",
            kicked_theta_x_damping(c, f, 0.0)
        );
    }
    println!("OMA spectra peaks {:?}", r.oma.frequencies_hz);
    println!("open loop plateaus (level µm, measured error nm):");
    for p in &r.open_loop.plateaus {
        println!(
            "  {:.1} {:.1}",
            p.level[0] * 1e6,
            p.max_err_measured[0] * 1e9
        );
    }
}
