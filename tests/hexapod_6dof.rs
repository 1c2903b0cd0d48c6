//! Paper 002 (6-DOF hydraulic hexapod and its CNC fine-feed use): the stage against the
//! paper's matrices and numbers (with tolerances), against invariants, identification that
//! recovers the simulator's hidden truth from generated signals only, and the fine-feed
//! correction's limits (pressure range, travel diagnostics).
//!
//! The full reproduction runs once (≈ 1.5 s in release) and is shared by the tests.

mod common;

use std::sync::OnceLock;

use flexstage_core::actuator::hydraulic_leg::{HydraulicLeg, PA_PER_BAR};
use flexstage_core::stages::hexapod_6dof::cnc::CncCoarseAxis;
use flexstage_core::stages::hexapod_6dof::fine_feed::{
    run_fine_feed, Correction, ErrorMap, FineFeedBlocks, FineFeedConfig,
};
use flexstage_core::stages::hexapod_6dof::geometry::{TABLE1_MM, TABLE2};
use flexstage_core::stages::hexapod_6dof::identification::{identify, Staircase};
use flexstage_core::stages::hexapod_6dof::influence::PAPER_FE;
use flexstage_core::stages::hexapod_6dof::leg_control::LegLoopMode;
use flexstage_core::stages::hexapod_6dof::plucker::{from_mm_moments, PAPER_RD_28_MM};
use flexstage_core::stages::hexapod_6dof::probes::{PAPER_RM_29_PRINTED_MM, RM_44_CORRECTED_MM};
use flexstage_core::stages::hexapod_6dof::reproduce::{self as repro, HexapodReport, RUNS};
use flexstage_core::stages::hexapod_6dof::valve::s_min_paper_mm;
use flexstage_core::stages::hexapod_6dof::{reproduce, HexapodError, HexapodSetup};
use flexstage_core::trajectory::ellipse::ProgrammedPath;
use flexstage_core::trajectory::Trajectory;
use nalgebra::{Matrix6, Vector3};

const URDF: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/urdf/hexapod_6dof.urdf"
));
const URDF_PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/hexapod_6dof.urdf");
const PARAMS: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/params/hexapod_6dof.yaml"
));

fn setup() -> &'static HexapodSetup {
    static S: OnceLock<HexapodSetup> = OnceLock::new();
    S.get_or_init(|| {
        HexapodSetup::load(
            URDF,
            "urdf/hexapod_6dof.urdf",
            PARAMS,
            "params/hexapod_6dof.yaml",
        )
        .unwrap()
    })
}

fn report() -> &'static HexapodReport {
    static R: OnceLock<HexapodReport> = OnceLock::new();
    R.get_or_init(|| repro::run(setup()).unwrap())
}

use common::rel;

// ---------------------------------------------------------------- URDF and kinematics

#[test]
fn urdf_is_accepted_by_urdfdom_check_urdf() {
    let text = common::check_urdf(URDF_PATH);
    assert!(
        text.contains("Successfully Parsed XML") && text.contains("root Link: base"),
        "{text}"
    );
}

#[test]
fn urdf_gives_table1_table2_the_cylinder_and_the_welds() {
    let m = &setup().model;
    for (i, row) in TABLE1_MM.iter().enumerate() {
        for c in 0..3 {
            assert!(
                (m.geometry.leg_top[i][c] * 1e3 - row[c]).abs() < 1e-6,
                "N{} {c}",
                i + 1
            );
            assert!(
                (m.geometry.leg_base[i][c] * 1e3 - row[3 + c]).abs() < 1e-6,
                "M{} {c}",
                i + 1
            );
        }
    }
    assert_eq!(TABLE1_MM[1][4], 124.0); // the y_M2 correction
    for (k, row) in TABLE2.iter().enumerate() {
        let p = &m.geometry.probes[k];
        assert!((p.point * 1e3 - Vector3::new(row[0], row[1], row[2])).norm() < 1e-6);
        // Table 2 rounds √3/2 to 0.866; the URDF carries the exact unit vector.
        assert!((p.direction - Vector3::new(row[3], row[4], row[5])).norm() < 1e-4);
        assert!((p.direction.norm() - 1.0).abs() < 1e-12);
    }
    let c = &m.cylinders[2];
    assert_eq!(
        (c.length_m, c.d_out_m, c.d_in_m, c.youngs_modulus),
        (0.07, 0.035, 0.03, 2.1e11)
    );
    assert_eq!(m.platform_mass_kg, 15.0);
    assert!((m.platform_com_m - Vector3::new(0.0, 0.0, 0.04)).norm() < 1e-9);
    assert!(m
        .legs
        .iter()
        .all(|l| l.base_weld.bending > 0.0 && l.top_weld.axial > 0.0));
}

#[test]
fn rd_equals_matrix_28_within_1e_4_relative() {
    let rd = setup().rd();
    let p = from_mm_moments(&PAPER_RD_28_MM);
    for i in 0..6 {
        for j in 0..6 {
            let r = (rd[(i, j)] - p[(i, j)]).abs() / p[(i, j)].abs();
            assert!(r < 1e-4, "R_d[{i},{j}] {} vs {}", rd[(i, j)], p[(i, j)]);
        }
    }
}

#[test]
fn rm_equals_matrix_29_with_the_row_4_correction_and_rtr_is_physical() {
    let s = setup();
    let rm = s.rm();
    let printed = from_mm_moments(&PAPER_RM_29_PRINTED_MM);
    for i in 0..6 {
        for j in 0..6 {
            let unit = if j < 3 { 1.0 } else { 1e-3 };
            let d = (rm[(i, j)] - printed[(i, j)]).abs() / unit;
            if (i, j) == (3, 3) {
                assert!((rm[(3, 3)] * 1e3 - RM_44_CORRECTED_MM).abs() < 1e-6);
            } else {
                // (29) prints some moments as integers (81, −35, 1).
                assert!(d < 2.5e-3, "R_m[{i},{j}]");
            }
        }
    }
    let rtr = s.rtr().unwrap();
    // Probe 5 above legs 1–2, probe 6 above 3–4, probe 4 above 5–6: 0.74–0.75 each.
    for (probe, legs) in [(4, [0, 1]), (5, [2, 3]), (3, [4, 5])] {
        for l in legs {
            assert!(
                (rtr[(probe, l)] - 0.745).abs() < 0.01,
                "{probe} {l} {}",
                rtr[(probe, l)]
            );
        }
    }
    // Eq. 18 with the FE factors changes R_tr by ≤ 0.018.
    let rtr_k = flexstage_core::stages::hexapod_6dof::probes::transfer_matrix_rtr(
        &rm,
        &s.rd_real_fe().unwrap(),
    )
    .unwrap();
    assert!((rtr_k - rtr).abs().max() < 0.018);
    assert!((rtr_k - rtr * PAPER_FE.k_matrix()).abs().max() < 1e-12);
}

#[test]
fn welded_leg_model_gives_the_fe_influence_signs_and_frequencies_in_the_papers_range() {
    let r = report();
    let (f, spread) = r.welded_influence;
    // a calibrated (weld bending stiffness); c, b predicted; d is dominated by plate bending.
    assert!(rel(f.a, PAPER_FE.a) < 0.02, "{f:?}");
    assert!(rel(f.c, PAPER_FE.c) < 0.10, "{f:?}");
    assert!(rel(f.b, PAPER_FE.b) < 0.35, "{f:?}");
    assert!(f.d > 0.0 && f.d < 4.0 * PAPER_FE.d);
    assert!(spread < 2e-3);
    let w = &r.natural_frequencies;
    assert!(w[0] > 4e3 && w[5] < 14e3, "{w:?}");
}

// ---------------------------------------------------------------- legs and valve

#[test]
fn eq1_and_the_leg_lines_keep_the_nominal_model_nominal() {
    let r = report();
    assert!(rel(r.kp_eq1 * 1e6 * PA_PER_BAR, 0.09231) < 2e-3);
    let l1 = &r.identification.legs[0];
    // Identified from the simulated staircase: the nominal 0.09187 µm/bar, not the rig's 0.1430.
    assert!(
        rel(l1.rising.slope * 1e6 * PA_PER_BAR, 0.09187) < 5e-3,
        "{l1:?}"
    );
    assert!((l1.rising.intercept * 1e6 + 0.82).abs() < 0.05);
    assert!((l1.hysteresis - 0.0224).abs() < 0.003, "{}", l1.hysteresis);
    assert!(r
        .identification
        .legs
        .iter()
        .all(|l| l.rising.r > 0.997 && l.falling.r > 0.997));
}

#[test]
fn valve_fit_reproduces_the_papers_bode_numbers_and_s_min() {
    let r = report();
    assert!(
        (r.link.t1_s - 0.1343).abs() < 1e-3 && (r.link.t2_s - 0.1443).abs() < 1e-3,
        "{:?}",
        r.link
    );
    assert!(
        (r.margins.0 - 11.0).abs() < 0.01 && (r.margins.1 - 50.0).abs() < 0.1,
        "{:?}",
        r.margins
    );
    // ≈ 1 s transient; an overshoot between the bare W1's and the paper's ≈ 20 %.
    assert!(
        r.step_w1
            .settling_s
            .is_some_and(|ts| (0.6..1.2).contains(&ts)),
        "{:?}",
        r.step_w1
    );
    assert!((0.10..0.25).contains(&r.step_w1.overshoot));
    // w_max of the loop near the paper's 8 rad/s; s_min = 1.3 mm.
    assert!(rel(r.w_max, 8.0) < 0.1, "{}", r.w_max);
    assert!((s_min_paper_mm(100.0, 8.0) - 1.3).abs() < 0.01);
}

// ---------------------------------------------------------------- identification

#[test]
fn identification_recovers_the_simulators_true_rtr_within_the_noise() {
    let r = report();
    let id = &r.identification;
    let err = (id.rtr - r.rtr_true).abs();
    let sigma = id.rtr_std.max();
    assert!(
        err.max() < 6.0 * sigma && err.max() < 2e-4,
        "{} vs σ {}",
        err.max(),
        sigma
    );
    // And the truth is measurably off nominal (geometry errors + K): 50× the estimation error.
    assert!((r.rtr_true - r.rtr_nominal).abs().max() > 50.0 * err.max());
}

#[test]
fn identification_recovers_a_different_hidden_platform_too() {
    let s0 = setup();
    let mut p = s0.params.clone();
    p.stage_sim.seed = 77;
    p.stage_sim.geometry_error_rms_m = 1e-3;
    p.stage_sim.influence = [-0.05, 0.02, -0.01, 0.01];
    let s = HexapodSetup::from_parts(s0.model.clone(), p).unwrap();
    let mut plant = s.plant(3).unwrap();
    let i = &s.params.identification;
    let stairs = Staircase::up_and_down(i.max_pressure_pa, 6, i.ramp_s, i.hold_s, i.average_s);
    let id = identify(&mut plant, &s.driver, &stairs).unwrap();
    let err = (id.rtr - plant.truth().rtr).abs().max();
    assert!(err < 3e-4, "{err}");
    assert!((plant.truth().rtr - s.rtr().unwrap()).abs().max() > 0.03);
}

#[test]
fn prediction_deviation_is_within_the_papers_band_or_better() {
    let r = report();
    let (lo, hi) = r.prediction.band;
    assert!(hi <= 0.0279, "largest {}", hi);
    assert!(
        lo >= 0.0 && hi > 0.005,
        "the deviation comes from the pressures, not zero"
    );
    assert!(r.prediction.points.iter().filter(|p| p.counted).count() >= 30);
}

#[test]
fn papers_matrix_30_is_about_0_42_of_nominal_and_the_extensions_are_ranked() {
    let r = report();
    let c = &r.paper30;
    assert!((c.ls_gain - 0.421).abs() < 0.005 && (c.row_correlation[0] - 0.967).abs() < 0.005);
    assert_eq!(r.extensions.len(), 5);
    let gain = r.extensions.iter().find(|e| e.name == "gain").unwrap();
    assert!(
        gain.rms < 0.7 * c.rms_difference,
        "a gain alone explains half the misfit"
    );
    assert!(r.extensions[0].aic <= gain.aic);
}

#[test]
fn closed_loop_is_better_than_0_1_um_and_open_loop_is_not() {
    let a = report().accuracy;
    assert!(a.closed_loop_m < 0.1e-6, "{a:?}");
    assert!(
        a.open_loop_m > 0.1e-6 && a.open_loop_m > 2.0 * a.closed_loop_m,
        "{a:?}"
    );
}

// ---------------------------------------------------------------- milling

#[test]
fn milled_circle_reproduces_fig_18_and_feedforward_beats_the_paper() {
    let r = report();
    let ron = |n: &str| r.milling(n).unwrap().roundness.peak_to_valley_m * 1e6;
    let (off, paper, valve, ff, both) = (
        ron(RUNS[0]),
        ron(RUNS[1]),
        ron(RUNS[2]),
        ron(RUNS[3]),
        ron(RUNS[4]),
    );
    assert!(rel(off, 14.25) < 0.05, "uncorrected {off}");
    assert!(rel(paper, 8.55) < 0.15, "paper's correction {paper}");
    assert!(valve < 0.7 * paper, "5× valve {valve}");
    assert!(ff < paper, "feedforward {ff}");
    assert!(both < 0.2 * paper, "both {both}");
    // The floor of a perfect stage on the measured error (scale noise, latency) is below all.
    assert!(r.ideal_floor_m * 1e6 < both);
}

#[test]
fn programmed_ellipse_is_cut_into_the_profile() {
    let r = report();
    let (a, ph) = r.distortion_harmonic;
    assert!(rel(a, 2.5e-6) < 0.1, "{a}");
    assert!((ph - r.distortion.phi0_rad).abs() < 0.2, "{ph}");
}

#[test]
fn correction_never_commands_a_leg_beyond_its_pressure_range() {
    let r = report();
    for m in &r.milling {
        assert!(m.max_demand_pa <= 250.0 * PA_PER_BAR + 1e-6, "{}", m.name);
        assert!(m.pressure_range_pa.0 >= 0.0 && m.pressure_range_pa.1 <= 250.0 * PA_PER_BAR);
        assert_eq!(m.travel_events, 0, "{}", m.name);
    }
    // A violent coarse error (60 µm backlash, 40 µm glitches) through the paper's loop and the
    // feedforward: the runs complete (no leg ever refuses a pressure), demands stay in range.
    for ff in [false, true] {
        let run = violent_run(ff);
        let (run, _) = run;
        assert!(run.max_demand_pa <= setup().p_max_pa() + 1e-6);
        assert!(run.pressure_range_pa.1 <= 250.0 * PA_PER_BAR);
    }
}

#[test]
fn coarse_error_beyond_the_fine_stages_travel_is_reported_not_silently_clipped() {
    let (run, limits) = violent_run(false);
    assert!(!run.travel_events.is_empty() && run.steps_beyond_travel > 0);
    for e in &run.travel_events {
        assert!((1..=6).contains(&e.leg));
        assert!(e.required_m < limits.0 || e.required_m > limits.1, "{e:?}");
        assert!(e.limit_m == limits.0 || e.limit_m == limits.1);
    }
}

/// 10 s of the paper's correction against an exaggerated coarse error; with the leg travel.
fn violent_run(
    feedforward: bool,
) -> (
    flexstage_core::stages::hexapod_6dof::fine_feed::FineFeedRun,
    (f64, f64),
) {
    let s = setup();
    let mut p = s.params.cnc.clone();
    p.backlash_m = [60e-6, 50e-6, 0.0];
    p.glitch_amplitude_m = [40e-6, 30e-6, 0.0];
    let f = &s.params.fine_feed;
    let dt = s.dt_s();
    let path = ProgrammedPath::circle([0.0; 3], f.radius_m, f.feed_m_per_s, f.start_angle_rad, 0.6)
        .unwrap();
    let steps = (path.duration_s() / dt) as usize;
    let correction = if feedforward {
        let mut cal = CncCoarseAxis::new(path.clone(), &p, dt, 1).unwrap();
        Correction::ProgramFeedforward(ErrorMap::learn(&mut cal, steps, 4, dt, 0.02))
    } else {
        Correction::MeasuredError
    };
    let mut plant = s.plant(40).unwrap();
    let mut legs = s.leg_controller(LegLoopMode::Closed, &s.paper_loop, feedforward);
    let mut cnc = CncCoarseAxis::new(path, &p, dt, 0).unwrap();
    let leg = &s.params.valve_driver.leg;
    let c = &s.params.controller;
    let cfg = FineFeedConfig {
        correction,
        distortion: None,
        centre: [0.0, 0.0],
        workpiece_point: Vector3::from(f.workpiece_point_m),
        warmup_s: 5.0,
        bias_pressure_pa: c.bias_pressure_pa,
        travel_margin_pa: c.travel_margin_pa,
        record_every: 50,
    };
    let line = |pa: f64| leg.kp_m_per_pa * pa + leg.rising_offset_m;
    let limits = (
        line(c.travel_margin_pa),
        line(s.p_max_pa() - c.travel_margin_pa),
    );
    let pose_to_legs: Matrix6<f64> = s.rtr().unwrap().try_inverse().unwrap() * s.rm();
    let run = run_fine_feed(
        FineFeedBlocks {
            plant: &mut plant,
            legs: &mut legs,
            driver: &s.driver,
            cnc: &mut cnc,
            pose_to_legs,
            leg,
            p_max_pa: s.p_max_pa(),
        },
        &cfg,
        steps,
    )
    .unwrap();
    (run, limits)
}

// ---------------------------------------------------------------- errors, report, determinism

#[test]
fn bad_input_is_refused_naming_the_place() {
    let bad = PARAMS.replace(
        "    lead_in_revolutions: 0.25",
        "    lead_in_revolution: 0.25",
    );
    let e = HexapodSetup::load(URDF, "u.urdf", &bad, "p.yaml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("p.yaml") && e.contains("fine_feed") && e.contains("lead_in_revolution"),
        "{e}"
    );
    let bad = PARAMS.replace("bias_pressure_pa: 125.0e5", "bias_pressure_pa: 245.0e5");
    let e = HexapodSetup::load(URDF, "u.urdf", &bad, "p.yaml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("controller") && e.contains("bias_pressure_pa"),
        "{e}"
    );
    let bad = PARAMS.replace("relief_pressure_pa: 250.0e5", "relief_pressure_pa: 300.0e5");
    assert!(matches!(
        HexapodSetup::load(URDF, "u.urdf", &bad, "p.yaml"),
        Err(HexapodError::BadParam(_))
    ));
    let bad = URDF.replace(
        "kind=\"hydraulic_cylinder\" material=\"steel_S355\" length=\"0.07\"",
        "kind=\"hydraulic_cylinder\" material=\"steel_S355\"",
    );
    let e = HexapodSetup::load(&bad, "h.urdf", PARAMS, "p.yaml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("h.urdf") && e.contains("leg1_actuator") && e.contains("length"),
        "{e}"
    );
    let mut leg = HydraulicLeg::new(s_leg(3)).unwrap();
    let e = leg.apply(260.0 * PA_PER_BAR).unwrap_err().to_string();
    assert!(e.contains("leg 3") && e.contains("260"), "{e}");
}

fn s_leg(i: usize) -> flexstage_core::actuator::hydraulic_leg::HydraulicLegParams {
    setup().nominal_leg(i - 1)
}

#[test]
fn reproduce_gives_finite_rows_for_the_papers_tables() {
    let rows = reproduce(
        URDF,
        "urdf/hexapod_6dof.urdf",
        PARAMS,
        "params/hexapod_6dof.yaml",
    )
    .unwrap();
    for t in [
        "(28) R_d", "(29) R_m", "Eq. 17", "Fig. 13", "Fig. 16", "Fig. 18a", "Fig. 18b", "Fig. 17",
        "(30)",
    ] {
        assert!(rows.iter().any(|r| r.table == t), "{t}");
    }
    assert!(rows.iter().all(|r| r.ours.is_some_and(f64::is_finite)));
    let json: serde_json::Value =
        serde_json::from_str(&flexstage_core::reproduce::to_json(&rows)).unwrap();
    assert_eq!(json.as_array().unwrap().len(), rows.len());
    // Same seeds → the same numbers (bit-identical).
    assert_eq!(
        rows,
        flexstage_core::stages::hexapod_6dof::rows::rows(setup(), report())
    );
}
