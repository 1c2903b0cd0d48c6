//! Planar 3-DOF stage (paper 000): paper values with tolerances, invariants, bad input.

mod common;

use flexstage_core::stages::planar_3dof::calibration::{self, targets};
use flexstage_core::stages::planar_3dof::circle_run::{run_circle, LoopMode};
use flexstage_core::stages::planar_3dof::dynamics;
use flexstage_core::stages::planar_3dof::fusion::ProbeLayout;
use flexstage_core::stages::planar_3dof::levers::{chain_losses, input_stiffness};
use flexstage_core::stages::planar_3dof::setup::{PlanarSetup, EMBEDDED_PARAMS, EMBEDDED_URDF};
use flexstage_core::stages::planar_3dof::PlanarModel;
use flexstage_core::urdf::StageUrdf;
use nalgebra::DVector;

const URDF_PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/planar_3dof.urdf");

fn setup() -> PlanarSetup {
    PlanarSetup::embedded().expect("shipped stage loads")
}

use common::rel;

#[test]
fn urdf_is_accepted_by_urdfdom_check_urdf() {
    common::check_urdf(URDF_PATH);
}

#[test]
fn urdf_has_21_circular_hinges_and_three_actuators() {
    let u = StageUrdf::parse(EMBEDDED_URDF, "planar_3dof.urdf").unwrap();
    let hinges = u
        .flexures
        .values()
        .filter(|f| f.kind == "circular_notch")
        .count();
    assert_eq!(hinges, 21);
    let ppcas = u
        .joints
        .iter()
        .filter(|j| j.joint_type == "prismatic")
        .count();
    assert_eq!(ppcas, 3);
    // The moving-plate 3RRR lengths of Table 1 are in the geometry: |AB| = |BC| = 55.2 mm, |Cp| = 30.143 mm, |Ap| = 117.298 mm.
    let s = setup();
    for g in &s.kin.chains {
        let d = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]);
        assert!((d(g.big_a, g.big_b) - 55.2e-3).abs() < 1e-9);
        assert!((d(g.big_b, g.big_c) - 55.2e-3).abs() < 1e-9);
        assert!((d(g.big_c, s.kin.plate_centre) - 30.143e-3).abs() < 1e-9);
        assert!((d(g.big_a, s.kin.plate_centre) - 117.298e-3).abs() < 1e-9);
        assert!(
            (d(g.b, g.c) - 58.0e-3).abs() < 1e-9,
            "link b-c is 58.0 mm (Sec. 5.2.2)"
        );
    }
}

#[test]
fn calibrated_quantities_match_the_paper_within_2_percent() {
    let s = setup();
    assert!(rel(s.springs.first_dlm(), 0.1543) < 0.02);
    assert!(rel(s.springs.second_dlm(), 0.3508) < 0.02);
    assert!(rel(s.losses.lever1.r_l(), 0.2576) < 0.02, "Table 3 r_l");
    assert!(rel(s.losses.lever2.r_l(), 0.0474) < 0.02, "Table 4 r_l");
    let f = dynamics::modes(&s.model, &s.springs)
        .unwrap()
        .frequencies_hz();
    assert!(
        rel(f[0], 280.38) < 0.02 && rel(f[2], 379.56) < 0.02,
        "{f:?}"
    );
}

#[test]
fn predictions_match_the_paper_where_the_model_claims_to() {
    let s = setup();
    // f2 = f1 by the three-fold symmetry; paper calc 280.48 Hz.
    let f = dynamics::modes(&s.model, &s.springs)
        .unwrap()
        .frequencies_hz();
    assert!(rel(f[1], 280.48) < 0.02);
    // The Guyan-condensed Eq. 24 model agrees with the full FE model within 0.5 %.
    let (_, _, f3) = dynamics::plate_model(&s.model, &s.springs).unwrap();
    assert!(rel(f3[0], f[0]) < 0.005 && rel(f3[2], f[2]) < 0.005);
    // Link b–c loss between the Table 3 outputs and Table 4 inputs: 0.56–1.22 %.
    let link = 1.0 - s.losses.link_transfer;
    assert!((0.0056..0.0122).contains(&link), "link loss {link}");
    // Workspace rotation within 5 % of Table 6 calc (7.01 mrad); x, y are reported misses (docs/planar_3dof.md).
    let w = s.kin.workspace(45e-6, 16).unwrap();
    assert!(rel(w[2], 7.01e-3) < 0.05, "θ range {}", w[2]);
    assert!(
        rel(w[0], 217.75e-6) < 0.20 && rel(w[1], 219.02e-6) < 0.20,
        "{w:?}"
    );
    // Hinge stress stays below the allowable stress [σ] = 228.79 MPa.
    let sigma = flexstage_core::stages::planar_3dof::reproduce::max_hinge_stress(&s).unwrap();
    assert!(sigma < 228.79e6, "σ_max {sigma}");
}

#[test]
fn shipped_urdf_is_at_the_calibration_optimum() {
    let u = StageUrdf::parse(EMBEDDED_URDF, "planar_3dof.urdf").unwrap();
    let c = calibration::calibrate(&u).unwrap();
    let now = calibration::current(&u, setup().springs.k_pr).unwrap();
    assert!(rel(c.hinge_thickness, now.hinge_thickness) < 5e-3);
    assert!(rel(c.lever1_height, now.lever1_height) < 5e-3);
    assert!(rel(c.lever2_height, now.lever2_height) < 5e-3);
    assert!(rel(c.k_pr, now.k_pr) < 5e-3);
    assert!(rel(c.plate_mass, now.plate_mass) < 5e-3);
    assert!(rel(c.plate_izz, now.plate_izz) < 5e-3);
    assert!(targets::K_PPCA == 19e6);
}

#[test]
fn three_fold_symmetry_reciprocity_and_positive_definite_stiffness() {
    let s = setup();
    let k: Vec<f64> = (0..3)
        .map(|i| input_stiffness(&s.model, i).unwrap())
        .collect();
    assert!(rel(k[1], k[0]) < 1e-6 && rel(k[2], k[0]) < 1e-6, "{k:?}");
    let l: Vec<f64> = (0..3)
        .map(|i| chain_losses(&s.model, i, 5e-6).unwrap().lever1.r_l())
        .collect();
    assert!((l[1] - l[0]).abs() < 1e-8 && (l[2] - l[0]).abs() < 1e-8);
    let r = dynamics::with_actuators(&s.model, &s.springs);
    assert!((&r.k - r.k.transpose()).norm() <= 1e-9 * r.k.norm());
    assert!(
        r.k.clone().cholesky().is_some(),
        "stiffness is positive definite"
    );
    // Maxwell–Betti: displacement at port j for a unit force at port i equals the converse.
    let n = s.model.mech.frame.node_count();
    let port = |i: usize| s.model.chains[i].port;
    let response = |i: usize, j: usize| {
        let mut f = DVector::zeros(3 * n);
        let (node, d) = port(i);
        f[3 * node] = d[0];
        f[3 * node + 1] = d[1];
        let disp = r.solve(&f).unwrap();
        let (nj, dj) = port(j);
        PlanarModel::along(&disp, nj, dj)
    };
    assert!(rel(response(0, 1), response(1, 0)) < 1e-9);
    // Zero input → zero output.
    assert_eq!(s.kin.forward([0.0; 3]).unwrap(), [0.0; 3]);
    assert!(r
        .solve(&DVector::zeros(3 * n))
        .unwrap()
        .iter()
        .all(|v| *v == 0.0));
}

#[test]
fn thinner_hinges_in_the_urdf_lower_the_frequencies() {
    let s = setup();
    let thinner = EMBEDDED_URDF.replace("thickness=\"0.0009374\"", "thickness=\"0.0008\"");
    assert_ne!(
        thinner, EMBEDDED_URDF,
        "the URDF carries the calibrated thickness"
    );
    let m = PlanarModel::from_urdf_text(&thinner, "thin.urdf").unwrap();
    let f_thin = dynamics::modes(&m, &s.springs).unwrap().frequencies_hz();
    let f = dynamics::modes(&s.model, &s.springs)
        .unwrap()
        .frequencies_hz();
    assert!(
        f_thin[0] < 0.97 * f[0] && f_thin[2] < 0.97 * f[2],
        "{f_thin:?} vs {f:?}"
    );
}

#[test]
fn kinematics_inverse_and_forward_agree() {
    let s = setup();
    let half = [22.5e-6; 3];
    let p = s.kin.forward(half).unwrap();
    let target = [p[0] + 20e-6, p[1] - 15e-6, p[2] + 1e-4];
    let q = s.kin.inverse(target).unwrap();
    let back = s.kin.forward(q).unwrap();
    for a in 0..3 {
        assert!(
            (back[a] - target[a]).abs() < 1e-13,
            "{back:?} vs {target:?}"
        );
    }
}

#[test]
fn three_probe_fusion_is_exact_inside_its_small_angle_error() {
    let s = setup();
    let lay = ProbeLayout::from_model(&s.model).unwrap();
    for pose in [
        [10e-6, -20e-6, 1e-3],
        [-30e-6, 5e-6, -3.6e-3],
        [0.0, 0.0, 7e-3],
    ] {
        let r = lay.readings(pose);
        let exact = lay.fuse_exact(r);
        let small = lay.fuse(r);
        for a in 0..3 {
            assert!(
                (exact[a] - pose[a]).abs() < 1e-12,
                "exact {exact:?} vs {pose:?}"
            );
        }
        // The small-angle form errs by O(θ²·d) with d the probe standoff (40 mm) plus O(θ·x).
        let bound = pose[2] * pose[2] * 0.04
            + (pose[2] * pose[0]).abs()
            + (pose[2] * pose[1]).abs()
            + 1e-12;
        for a in 0..2 {
            assert!(
                (small[a] - pose[a]).abs() <= bound,
                "small-angle {small:?} vs {pose:?}, bound {bound}"
            );
        }
    }
}

#[test]
fn closed_loop_circle_meets_the_paper_and_beats_semi_closed() {
    let s = setup();
    let cal = s.calibrate(3).unwrap();
    let mut plant = s.plant(3).unwrap();
    let closed = run_circle(
        &mut plant,
        &s.kin,
        &s.circle_config(LoopMode::Closed, 8e-6, Some(cal)),
    )
    .unwrap();
    let m = closed.metrics;
    assert!(
        m.tracking_accuracy_m < 5e-9,
        "accuracy {}",
        m.tracking_accuracy_m
    );
    assert!(m.homing_accuracy_m < 1e-9, "homing {}", m.homing_accuracy_m);
    // Precision is set by the probe noise model (40 nm per probe).
    assert!(
        (30e-9..50e-9).contains(&m.tracking_precision_m),
        "precision {}",
        m.tracking_precision_m
    );
    assert!(!closed.saturated);
    for x in &closed.samples {
        assert!(
            x.command.iter().all(|c| (0.0..=45e-6).contains(c)),
            "PPCA command out of range"
        );
    }
    let mut plant = s.plant(3).unwrap();
    let semi = run_circle(
        &mut plant,
        &s.kin,
        &s.circle_config(LoopMode::SemiClosed, 8e-6, Some(cal)),
    )
    .unwrap();
    assert!(
        semi.metrics.homing_accuracy_m > 5.0 * m.homing_accuracy_m,
        "semi {:?}",
        semi.metrics
    );
    assert!(semi.metrics.tracking_precision_m > m.tracking_precision_m);
    // Deterministic: the same seed gives bit-identical results.
    let mut plant = s.plant(3).unwrap();
    let again = run_circle(
        &mut plant,
        &s.kin,
        &s.circle_config(LoopMode::Closed, 8e-6, Some(cal)),
    )
    .unwrap();
    assert_eq!(again.metrics, closed.metrics);
}

#[test]
fn bad_urdf_and_params_are_clear_errors_naming_the_place() {
    let no_hinge = EMBEDDED_URDF
        .lines()
        .filter(|l| !l.contains("flexure joint=\"hinge_B2\""))
        .collect::<Vec<_>>()
        .join("\n");
    let e = PlanarModel::from_urdf_text(&no_hinge, "urdf/planar_3dof.urdf")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("urdf/planar_3dof.urdf") && e.contains("hinge_B2"),
        "{e}"
    );
    let negative = EMBEDDED_URDF.replacen("thickness=\"0.0009374\"", "thickness=\"-0.0009374\"", 1);
    let e = PlanarModel::from_urdf_text(&negative, "bad.urdf")
        .unwrap_err()
        .to_string();
    assert!(e.contains("bad.urdf") && e.contains("thickness"), "{e}");
    let unknown = EMBEDDED_PARAMS.replace("modal_damping:", "modal_dampign:");
    let e = PlanarSetup::load(EMBEDDED_URDF, "u.urdf", &unknown, "params/x.yaml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("params/x.yaml") && e.contains("modal_dampign"),
        "{e}"
    );
    let nan = EMBEDDED_PARAMS.replace("kp: 1.2 ", "kp: .nan ");
    let e = PlanarSetup::load(EMBEDDED_URDF, "u.urdf", &nan, "params/x.yaml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("params/x.yaml") && e.contains("kp"), "{e}");
    let bad_speed = s_err();
    assert!(bad_speed.contains("speed"), "{bad_speed}");
}

fn s_err() -> String {
    let s = setup();
    let mut plant = s.plant(1).unwrap();
    run_circle(
        &mut plant,
        &s.kin,
        &s.circle_config(LoopMode::Closed, f64::NAN, None),
    )
    .unwrap_err()
    .to_string()
}

#[test]
fn lever_equations_12_and_13_against_the_fe() {
    use flexstage_core::stages::planar_3dof::lever_model::lever1_inputs;
    let s = setup();
    let i = lever1_inputs(&s.model, 0, 5e-6).unwrap();
    let fe = s.losses.lever1.output / s.losses.lever1.input;
    // Eq. 12 is the lever's moment balance: with the FE's λ and stiffnesses it must give the
    // FE's transmission; Eq. 13 re-derived the same; Eq. 13 as printed is off by the factor
    // (|ab|/|ak|)² in its first term.
    assert!(rel(i.eq12(), fe) < 1e-9, "{} vs {fe}", i.eq12());
    assert!(rel(i.eq13_derived(), fe) < 1e-9);
    assert!(i.eq13_printed() > 10.0 * fe);
    // λ_a = δ_by/(|ab| δθ_a) < 1: the lever body bends (Eq. 14), which is the 3rd DLM.
    assert!(i.lambda[0] < 1.0 && i.lambda[0] > 0.5, "{:?}", i.lambda);
}
