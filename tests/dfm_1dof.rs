//! Paper 003 (1-DOF DFM, VCM, encoder, ZN-PID): the simulated stage against the paper's
//! numbers (with tolerances), against invariants, and identification that recovers the
//! simulator's hidden parameters from generated signals only.
//!
//! The full reproduction runs once (≈ 0.2 s in release) and is shared by the tests.

mod common;

use std::sync::OnceLock;

use flexstage_core::stages::dfm_1dof::controller::{check_setpoint, DfmController, Step};
use flexstage_core::stages::dfm_1dof::experiments::{free_decay, static_test, swept_sine};
use flexstage_core::stages::dfm_1dof::feedforward::InverseModelFeedforward;
use flexstage_core::stages::dfm_1dof::reproduce::{self as repro, DfmReport, TABLE1};
use flexstage_core::stages::dfm_1dof::scan::{receptance_of, run_scan, ScanRun, ScanSpec};
use flexstage_core::stages::dfm_1dof::ziegler_nichols::find_ultimate_gain;
use flexstage_core::stages::dfm_1dof::{reproduce, DfmError, DfmSetup};

const URDF: &str = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/dfm_1dof.urdf"));
const PARAMS: &str = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/params/dfm_1dof.yaml"));

fn setup() -> &'static DfmSetup {
    static S: OnceLock<DfmSetup> = OnceLock::new();
    S.get_or_init(|| {
        DfmSetup::load(URDF, "urdf/dfm_1dof.urdf", PARAMS, "params/dfm_1dof.yaml").unwrap()
    })
}

fn report() -> &'static DfmReport {
    static R: OnceLock<DfmReport> = OnceLock::new();
    R.get_or_init(|| repro::run(setup()).unwrap())
}

use common::rel;

// ---------------------------------------------------------------- model from the URDF

#[test]
fn urdf_gives_four_becu_beams_in_two_series_parallelograms_and_10_mm_travel() {
    let m = &setup().model;
    assert_eq!(m.outer.beams + m.inner.beams, 4.0);
    assert_eq!(m.inner.material.youngs_modulus, 130e9);
    assert_eq!(
        (m.inner.length, m.inner.width, m.inner.thickness),
        (0.100, 0.020, 0.0005)
    );
    assert!((m.travel - 0.010).abs() < 1e-12);
    // 24EI/L³ at the paper's L = 100 mm is the paper's theoretical 0.65 N/mm (one parallelogram) …
    let k_par = m.inner.beams * m.inner.beam_stiffness_at(0.100);
    assert!((k_par - 650.0).abs() < 1e-9, "{k_par}");
    // … and the paper's Eq. (1), 12EI/L³, is the DFM: half of it.
    assert!((m.inner.beam_stiffness_at(0.100) - 325.0).abs() < 1e-9);
    // As built (free length calibrated): Table 1's mean 0.64635 N/mm within 0.1 %.
    let mean = TABLE1.iter().map(|r| r.1).sum::<f64>() / 4.0 * 1e3;
    assert!(
        rel(m.static_stiffness(), mean) < 1e-3,
        "{}",
        m.static_stiffness()
    );
}

#[test]
fn two_mass_chain_primary_mode_is_24_51_rad_s_and_secondary_mode_is_in_the_sweep_band() {
    let t = setup().truth().unwrap();
    assert!(rel(t.omega_undamped[0], 600.7f64.sqrt()) < 1e-3, "{:?}", t);
    let f2 = t.omega_undamped[1] / (2.0 * std::f64::consts::PI);
    assert!(f2 > 1.0 && f2 < 70.0, "secondary-stage mode {f2} Hz");
    // The model's damping explanation: coil open 0.0347 (decay), driven 0.0479 (G(s)).
    assert!(rel(t.zeta_open[0], 0.034724) < 1e-3);
    assert!(
        rel(t.zeta_driven[0], 2.346 / (2.0 * 600.7f64.sqrt())) < 5e-3,
        "{:?}",
        t
    );
}

// ---------------------------------------------------------------- Table 1

#[test]
fn table1_stiffness_matches_the_paper_within_1_5_percent() {
    let st = &report().static_test;
    assert_eq!(st.points.len(), 4);
    for &(f, kexp, _) in &TABLE1 {
        let p = st.points.iter().find(|p| p.force_nominal == f).unwrap();
        // Tolerance: the 16-bit DAC rounds 2.5 N by up to one 42 mN code (0.85 %), plus the
        // paper's own ±0.3 % scatter.
        assert!(
            rel(p.stiffness / 1e3, kexp) < 0.015,
            "F {f}: ours {} N/mm, paper {kexp}",
            p.stiffness / 1e3
        );
    }
    let mean = TABLE1.iter().map(|r| r.1).sum::<f64>() / 4.0 * 1e3;
    assert!(
        rel(st.forward_slope, mean) < 0.005 && rel(st.reverse_slope, mean) < 0.005,
        "{st:?}"
    );
}

#[test]
fn static_deflection_equals_applied_force_over_stiffness() {
    let s = setup();
    let k = s.model.static_stiffness();
    for p in &report().static_test.points {
        // Invariant: δ = F/k with the force the DAC code really commands; the encoder averages
        // a quantised constant, so half a count bounds the difference (plus the current noise).
        let expect = p.force_applied / k;
        assert!(
            (p.deflection - expect).abs() <= 0.5 * s.params.stage_sim.encoder_resolution + 0.05e-6,
            "{p:?} vs {expect}"
        );
    }
}

// ---------------------------------------------------------------- Fig. 8 free decay

#[test]
fn free_decay_reproduces_the_papers_decrement_and_damping_factor() {
    let d = &report().decay_open;
    assert!(rel(d.decrement, 0.218308) < 0.01, "δ {}", d.decrement);
    assert!(rel(d.zeta, 0.034785) < 0.01, "ξ {}", d.zeta);
    assert!(d.n_periods >= 8);
}

#[test]
fn decay_peaks_follow_the_envelope_of_the_simulated_zeta() {
    let s = setup();
    let t = s.truth().unwrap();
    let (w, z) = (t.omega_driven[0], t.zeta_open[0]);
    let d = &report().decay_open;
    let p0 = d.peaks[0];
    for p in &d.peaks[1..] {
        let env = p0.value * (-z * w * (p.t - p0.t)).exp();
        assert!(
            rel(p.value, env) < 5e-3,
            "t {} peak {} envelope {env}",
            p.t,
            p.value
        );
    }
}

#[test]
fn damping_differs_between_open_decay_and_driven_sweep_because_of_back_emf() {
    let r = report();
    let zg = 2.346 / (2.0 * 600.7f64.sqrt());
    // Coil open: the paper's decay value; amplifier driving: the paper's G(s) value, both from
    // the decay and from the sweep.
    assert!(rel(r.decay_open.zeta, 0.034785) < 0.01);
    assert!(
        rel(r.decay_driven.zeta, zg) < 0.02,
        "{}",
        r.decay_driven.zeta
    );
    assert!(rel(r.sweep.fit.zeta(), zg) < 0.02, "{}", r.sweep.fit.zeta());
    assert!(rel(r.decay_driven.zeta / r.decay_open.zeta, 0.0479 / 0.0348) < 0.03);
}

// ---------------------------------------------------------------- Fig. 9 sweep and G(s)

#[test]
fn sweep_fit_reproduces_the_papers_transfer_function() {
    let f = &report().sweep.fit;
    assert!(rel(f.omega_n(), 24.51) < 0.005, "ω_n {}", f.omega_n());
    assert!(rel(f.a0, 600.7) < 0.005, "a₀ {}", f.a0);
    assert!(rel(f.a1, 2.346) < 0.02, "a₁ {}", f.a1);
    // b = 1/m_eff in N → m: the paper's unit numerator is 7 % high (its fit fixed b = 1).
    assert!(f.b > 0.85 && f.b < 1.0, "b {}", f.b);
    let sw = &report().sweep;
    assert!(
        sw.peak_displacement < 0.005 && sw.peak_current < 0.01,
        "{} m, {} A",
        sw.peak_displacement,
        sw.peak_current
    );
}

fn hidden_variant() -> DfmSetup {
    // A plant the paper never saw: heavier head, less mechanical damping, a stiffer
    // amplifier output; the estimators get only the generated signals.
    let u = URDF.replace("<mass value=\"1.0325\"/>", "<mass value=\"1.4\"/>");
    let p = PARAMS
        .replace(
            "mechanical_damping_ratio: 0.034724",
            "mechanical_damping_ratio: 0.021",
        )
        .replace("output_resistance: 6845.0", "output_resistance: 3000.0");
    assert!(u != URDF && p != PARAMS);
    DfmSetup::load(&u, "variant.urdf", &p, "variant.yaml").unwrap()
}

#[test]
fn identification_recovers_omega_n_and_zeta_within_1_percent_from_sweep_and_decay() {
    for s in [setup().clone(), hidden_variant()] {
        let t = s.truth().unwrap();
        let sw = swept_sine(&s, 11).unwrap();
        assert!(
            rel(sw.fit.omega_n(), t.omega_driven[0]) < 0.01,
            "ω_n {} vs {}",
            sw.fit.omega_n(),
            t.omega_driven[0]
        );
        assert!(
            rel(sw.fit.zeta(), t.zeta_driven[0]) < 0.01,
            "ζ {} vs {}",
            sw.fit.zeta(),
            t.zeta_driven[0]
        );
        let d = free_decay(&s, false, 12).unwrap();
        assert!(
            rel(d.zeta, t.zeta_open[0]) < 0.01,
            "ζ decay {} vs {}",
            d.zeta,
            t.zeta_open[0]
        );
        let wn = 2.0 * std::f64::consts::PI / d.period / (1.0 - d.zeta * d.zeta).sqrt();
        assert!(rel(wn, t.omega_driven[0]) < 0.01, "ω_n decay {wn}");
        let dd = free_decay(&s, true, 13).unwrap();
        assert!(
            rel(dd.zeta, t.zeta_driven[0]) < 0.01,
            "ζ driven decay {} vs {}",
            dd.zeta,
            t.zeta_driven[0]
        );
        let st = static_test(&s, 14).unwrap();
        assert!(rel(st.forward_slope, t.static_stiffness) < 0.005);
    }
}

// ---------------------------------------------------------------- Ziegler–Nichols and scans

#[test]
fn ziegler_nichols_search_on_the_simulated_loop_matches_the_analytic_ultimate_gain() {
    let r = report();
    let (ku, tu) = r.ultimate_analytic.unwrap();
    assert!(rel(r.ultimate.ku, ku) < 0.02, "{} vs {ku}", r.ultimate.ku);
    assert!(rel(r.ultimate.tu, tu) < 0.02, "{} vs {tu}", r.ultimate.tu);
    // Classic rule.
    assert!(rel(r.gains.kp, 0.6 * r.ultimate.ku) < 1e-12);
    assert!(rel(r.gains.ki, r.gains.kp / (r.ultimate.tu / 2.0)) < 1e-12);
    assert!(rel(r.gains.kd, r.gains.kp * r.ultimate.tu / 8.0) < 1e-12);
    // The same search on a different hidden plant still lands on its analytic value.
    let v = hidden_variant();
    let u = find_ultimate_gain(&v, 21).unwrap();
    let t = v.truth().unwrap();
    let c = v
        .model
        .total_damping(
            v.params.stage_sim.mechanical_damping_ratio,
            t.electrical_damping,
        )
        .unwrap();
    let (kv, _) = flexstage_core::stages::dfm_1dof::ziegler_nichols::analytic_ultimate_gain(
        &v.model, &c, 1.5e-4,
    )
    .unwrap();
    assert!(rel(u.ku, kv) < 0.02, "{} vs {kv}", u.ku);
}

#[test]
fn plain_zn_pid_misses_the_papers_scan_claims() {
    let r = report();
    // Honest result: plain ZN-PID leaves tens of µm at 5 Hz (docs/papers.md estimate ≈ 85 µm for
    // a one-mass plant; the secondary-stage mode raises K_u here) and > 2 µm at 0.75 Hz.
    assert!(
        r.fast.zn_pid.max_error > 8e-6,
        "{}",
        r.fast.zn_pid.max_error
    );
    assert!(
        r.fast.zn_pid.max_error > 20e-6 && r.fast.zn_pid.max_error < 150e-6,
        "{}",
        r.fast.zn_pid.max_error
    );
    assert!(
        r.slow.zn_pid.max_error > 2e-6,
        "{}",
        r.slow.zn_pid.max_error
    );
    assert!(!r.fast.zn_pid.travel_exceeded && !r.slow.zn_pid.travel_exceeded);
}

#[test]
fn feedforward_from_the_identified_plant_meets_both_claims_with_encoder_and_delay() {
    let r = report();
    for (p, claim) in [(&r.slow, 2e-6), (&r.fast, 8e-6)] {
        assert!(p.zn_pid_ff.max_error < claim, "{:?}", p);
        // Also on what the encoder shows.
        assert!(p.zn_pid_ff.max_error_measured < claim, "{:?}", p);
        assert!(p.zn_pid_ff.max_error < 0.5 * p.zn_pid.max_error);
        assert!(p.zn_pid_ff.peak_current <= setup().chain().current_limit);
    }
}

#[test]
fn same_seed_is_bit_identical_and_another_seed_is_not() {
    let s = setup();
    let r = report();
    let ff = InverseModelFeedforward::new(r.sweep.fit, 1, s.params.controller.sample_time);
    let c = DfmController::pid(
        r.gains,
        s.params.controller.sample_time,
        s.chain().max_force(),
        s.model.travel,
    )
    .with_feedforward(ff);
    let spec = ScanSpec {
        amplitude: 3e-3,
        frequency: 5.0,
    };
    let rec = receptance_of(&r.sweep.fit, 5.0);
    let a = run_scan(s, c.clone(), spec, rec, "scan", 7).unwrap();
    let b = run_scan(s, c.clone(), spec, rec, "scan", 7).unwrap();
    assert_eq!(a.max_error.to_bits(), b.max_error.to_bits());
    assert_eq!(a.rms_error.to_bits(), b.rms_error.to_bits());
    assert_eq!(a, r.fast.zn_pid_ff);
    let other = run_scan(s, c, spec, rec, "scan", 8).unwrap();
    assert_ne!(a.rms_error.to_bits(), other.rms_error.to_bits());
}

// ---------------------------------------------------------------- bad input

#[test]
fn setpoint_beyond_travel_is_rejected_with_a_clear_message() {
    let s = setup();
    let e = check_setpoint("setpoint", 0.0125, s.model.travel)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("12.500 mm") && e.contains("±10.000 mm") && e.contains("travel"),
        "{e}"
    );
    let r = report();
    let c = DfmController::pid(r.gains, 1e-4, s.chain().max_force(), s.model.travel);
    let spec = ScanSpec {
        amplitude: 0.012,
        frequency: 1.0,
    };
    let e = run_scan(s, c, spec, receptance_of(&r.sweep.fit, 1.0), "big scan", 1).unwrap_err();
    assert!(matches!(e, DfmError::BeyondTravel { .. }), "{e}");
    assert!(e.to_string().starts_with("big scan: 12.000 mm"), "{e}");
}

#[test]
fn scan_beyond_the_current_limit_is_rejected_with_a_clear_message() {
    let s = setup();
    let r = report();
    let c = DfmController::pid(r.gains, 1e-4, s.chain().max_force(), s.model.travel);
    // 3 mm at 40 Hz needs ≈ 200 N of inertia force: 2.9 A against the 1 A limit.
    let spec = ScanSpec {
        amplitude: 3e-3,
        frequency: 40.0,
    };
    let e = run_scan(
        s,
        c,
        spec,
        receptance_of(&r.sweep.fit, 40.0),
        "fast scan",
        1,
    )
    .unwrap_err();
    let msg = e.to_string();
    assert!(
        matches!(e, DfmError::BeyondCurrentLimit { required_a, .. } if required_a > 2.0),
        "{msg}"
    );
    assert!(
        msg.contains("current limit of 1.000 A") && msg.contains("fast scan"),
        "{msg}"
    );
}

#[test]
fn vcm_current_never_exceeds_its_limit_and_setpoints_are_clamped_to_travel() {
    let s = setup();
    let r = report();
    // A live setpoint far beyond the travel: the controller clamps it to 10 mm; the 10 mm step
    // saturates the amplifier (K_p·10 mm = 178 N > 68.9 N) — the current stays within ±1 A,
    // and anti-windup lets the head settle at the travel without overshooting beyond it much.
    let mut plant = s.plant(30).unwrap();
    let mut c = DfmController::pid(r.gains, 1e-4, s.chain().max_force(), s.model.travel);
    let step = Step(0.05);
    let mut limited = 0;
    for _ in 0..30_000 {
        let y = plant.measure();
        let f = c.update(plant.time(), &step, y);
        let out = plant.step(s.chain().gui_volts_for_force(f));
        assert!(out.current.abs() <= s.chain().current_limit);
        limited += out.current_limited as u32;
    }
    assert!(limited > 0, "the test must actually hit the limit");
    assert!(plant.peak_current() <= s.chain().current_limit);
    assert!(c.clamped_samples() == 30_000);
    assert!(
        (plant.position() - s.model.travel).abs() < 2e-6,
        "{}",
        plant.position()
    );
    // Raw commands of ±1378 N go straight to the chain: still within the limit.
    let mut p2 = s.plant(31).unwrap();
    for k in 0..5000 {
        p2.step(if (k / 500) % 2 == 0 { 1.0 } else { -1.0 });
    }
    assert!(p2.peak_current() <= s.chain().current_limit && p2.peak_current() > 0.99);
}

#[test]
fn bad_urdf_and_params_name_the_place() {
    let u = URDF.replace("kind=\"beam_parallelogram\" material=\"BeCu-C17200\"\n      beams=\"2\" length=\"0.100\" width=\"0.020\" thickness=\"0.0005\" clamp_length=\"0.01024\"/>\n  <!-- Inner", "kind=\"circular_notch\" material=\"BeCu-C17200\"\n      beams=\"2\" length=\"0.100\" width=\"0.020\" thickness=\"0.0005\" clamp_length=\"0.01024\"/>\n  <!-- Inner");
    assert_ne!(u, URDF);
    let e = DfmSetup::load(&u, "bad.urdf", PARAMS, "p.yaml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("bad.urdf") && e.contains("secondary_slide") && e.contains("beam_parallelogram"),
        "{e}"
    );
    let u = URDF.replace("thickness=\"0.0005\"", "thickness=\"-0.0005\"");
    let e = DfmSetup::load(&u, "bad.urdf", PARAMS, "p.yaml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("bad.urdf") && e.contains("thickness"), "{e}");
    let p = PARAMS.replace("current_limit: 1.0", "current_limit: 0.0");
    let e = DfmSetup::load(URDF, "u", &p, "bad.yaml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("bad.yaml") && e.contains("vcm_driver") && e.contains("current_limit"),
        "{e}"
    );
    let p = PARAMS.replace("encoder_resolution:", "encoder_res:");
    let e = DfmSetup::load(URDF, "u", &p, "bad.yaml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("bad.yaml") && e.contains("stage_sim") && e.contains("encoder_res"),
        "{e}"
    );
}

// ---------------------------------------------------------------- the reproduce entry point

#[test]
fn reproduce_gives_paper_and_ours_side_by_side() {
    let rows = reproduce(URDF, "urdf/dfm_1dof.urdf", PARAMS, "params/dfm_1dof.yaml").unwrap();
    assert!(rows.len() > 30);
    assert!(
        rows.iter().all(|r| r.ours.is_some_and(f64::is_finite)),
        "{rows:#?}"
    );
    let find = |q: &str| {
        rows.iter()
            .find(|r| r.quantity.contains(q))
            .unwrap_or_else(|| panic!("no row {q}"))
    };
    assert_eq!(find("k at F = +5 N").paper_test, Some(0.64842433));
    assert!(find("ω_n").deviation().unwrap().abs() < 0.005);
    let ff_fast = find("max abs(r − y), 3000 µm at 5 Hz, ZN-PID + feedforward");
    assert!(ff_fast.ours.unwrap() < ff_fast.paper_test.unwrap());
    let json: serde_json::Value =
        serde_json::from_str(&flexstage_core::reproduce::to_json(&rows)).unwrap();
    assert_eq!(json.as_array().unwrap().len(), rows.len());
    // The reproduction is deterministic.
    assert_eq!(
        rows,
        reproduce(URDF, "urdf/dfm_1dof.urdf", PARAMS, "params/dfm_1dof.yaml").unwrap()
    );
}

#[test]
fn scan_run_steps_period_by_period_like_run_scan() {
    // The benchmark's unit of work: one period of a ScanRun.
    let s = setup();
    let r = report();
    let ff = InverseModelFeedforward::new(r.sweep.fit, 1, 1e-4);
    let c = DfmController::pid(r.gains, 1e-4, s.chain().max_force(), s.model.travel)
        .with_feedforward(ff);
    let mut run = ScanRun::new(
        s.plant(7).unwrap(),
        c,
        ScanSpec {
            amplitude: 3e-3,
            frequency: 5.0,
        },
    );
    assert_eq!(run.samples_per_period(), 2000);
    run.run(15 * 2000);
    let e = run.run(3 * 2000);
    assert_eq!(e.to_bits(), r.fast.zn_pid_ff.max_error.to_bits());
}
