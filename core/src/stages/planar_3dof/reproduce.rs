//! `flexstage reproduce planar_3dof`: paper 000's Tables 3–8 side by side with ours.

use nalgebra::DVector;

use super::circle_run::{run_circle, CircleResult, LoopMode};
use super::dlm::total_lever_loss;
use super::dynamics;
use super::model::{PlanarError, CHAINS};
use super::setup::PlanarSetup;
use crate::reproduce::Row;

/// Paper circle speeds [m/s].
pub const SPEEDS: [f64; 4] = [1e-6, 2e-6, 4e-6, 8e-6];

/// Table 7 (semi-closed loop) paper values per speed: accuracy, precision, homing, 1st DLM [nm].
const TABLE7: [[f64; 4]; 4] = [
    [24.0, 7.5, 28.5, 35.7],
    [49.8, 57.4, 92.1, 197.4],
    [114.8, 53.0, 37.9, 19.7],
    [793.0, 793.0, 794.0, 783.0],
];
/// Table 8 (closed-loop PID).
const TABLE8: [[f64; 4]; 4] = [
    [0.8, 1.6, 2.9, 4.4],
    [40.5, 39.4, 39.6, 39.9],
    [0.05, 0.16, 0.71, 0.21],
    [740.0, 738.0, 734.0, 745.0],
];

/// Maximum hinge stress [Pa] with every PPCA at full stroke (the largest hinge rotations in
/// the workspace corner), from the FE solution with the actuator springs.
pub fn max_hinge_stress(s: &PlanarSetup) -> Result<f64, PlanarError> {
    let r = dynamics::with_actuators(&s.model, &s.springs);
    let n = s.model.mech.frame.node_count();
    let mut worst: f64 = 0.0;
    for pattern in [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [1.0, 1.0, 1.0]] {
        let mut f = DVector::zeros(3 * n);
        for i in 0..CHAINS {
            let (node, d) = s.model.chains[i].port;
            let force =
                s.springs.actuator_stiffness() * s.sim.ppca.closed_loop_stroke_m * pattern[i];
            f[3 * node] += force * d[0];
            f[3 * node + 1] += force * d[1];
        }
        let d = r.solve(&f)?;
        for h in s.model.mech.hinges.values() {
            let (p, c) = (h.parent_node, h.child_node);
            let rot = d[3 * c + 2] - d[3 * p + 2];
            let stretch = (d[3 * c] - d[3 * p]) * h.direction[0]
                + (d[3 * c + 1] - d[3 * p + 1]) * h.direction[1];
            let axial = stretch / h.hinge.compliance().c_x_f;
            worst = worst.max(h.hinge.max_stress(rot, axial));
        }
    }
    Ok(worst)
}

/// Run both loops at the four speeds (seeded).
pub fn circle_tables(
    s: &PlanarSetup,
    seed: u64,
) -> Result<Vec<(LoopMode, f64, CircleResult)>, PlanarError> {
    let cal = s.calibrate(seed)?;
    let mut out = Vec::new();
    for mode in [LoopMode::SemiClosed, LoopMode::Closed] {
        for (k, &v) in SPEEDS.iter().enumerate() {
            let mut plant = s.plant(seed.wrapping_add(10 * k as u64 + 1))?;
            let r = run_circle(&mut plant, &s.kin, &s.circle_config(mode, v, Some(cal)))?;
            out.push((mode, v, r));
        }
    }
    Ok(out)
}

/// All rows. `circles` = false skips Tables 7–8 (the time-domain runs, ≈ 20 s).
pub fn reproduce(s: &PlanarSetup, circles: bool) -> Result<Vec<Row>, PlanarError> {
    let mut rows = Vec::new();
    tables_3_4(&mut rows, s);
    table_5(&mut rows, s);
    eqs_12_13(&mut rows, s)?;
    table_6(&mut rows, s)?;
    hinge_stress(&mut rows, s)?;
    if circles {
        tables_7_8(&mut rows, s)?;
    }
    Ok(rows)
}

/// Percent of a fraction.
fn pct(x: f64) -> f64 {
    100.0 * x
}

/// Tables 3–4: the levers' losses (r_l, pivot drift, bending) and the link between them.
fn tables_3_4(rows: &mut Vec<Row>, s: &PlanarSetup) {
    let l = s.losses;
    rows.extend([
        Row::new(
            "Table 3",
            "lever 1 r_l (mean)",
            "%",
            [None, Some(25.76), None],
            Some(pct(l.lever1.r_l())),
            "calibrated (lever-1 height)",
        ),
        Row::new(
            "Table 3",
            "lever 1 r_ld pivot drift (mean)",
            "%",
            [None, Some(1.257), None],
            Some(pct(l.lever1.r_ld())),
            "prediction",
        ),
        Row::new(
            "Table 3",
            "lever 1 r_lb bending (mean)",
            "%",
            [None, Some(24.50), None],
            Some(pct(l.lever1.r_lb())),
            "prediction",
        ),
        Row::new(
            "Table 3",
            "lever 1 amplification output/input",
            "-",
            [None, Some(4.823), None],
            Some(l.lever1.output / l.lever1.input),
            "derived",
        ),
        Row::new(
            "Table 4",
            "lever 2 r_l (mean)",
            "%",
            [None, Some(4.74), None],
            Some(pct(l.lever2.r_l())),
            "calibrated (lever-2 height)",
        ),
        Row::new(
            "Table 4",
            "lever 2 r_ld pivot drift (mean)",
            "%",
            [None, Some(0.103), None],
            Some(pct(l.lever2.r_ld())),
            "prediction",
        ),
        Row::new(
            "Tables 3-4",
            "link b-c loss (T3 output → T4 input, mean)",
            "%",
            [None, Some(0.80), None],
            Some(pct(1.0 - l.link_transfer)),
            "prediction",
        ),
    ]);
}

/// Sec. 3.2 and Table 5: the platform input and preload stiffnesses and the DLMs.
fn table_5(rows: &mut Vec<Row>, s: &PlanarSetup) {
    let l = s.losses;
    rows.extend([
        Row::new(
            "Sec. 3.2",
            "platform input stiffness k_k",
            "N/µm",
            [Some(13.47), None, Some(8.31)],
            Some(s.springs.k_k / 1e6),
            "calibrated (hinge thickness; value implied by Table 5)",
        ),
        Row::new(
            "Sec. 3.2",
            "preload stiffness k_pr",
            "N/µm",
            [Some(43.2), None, Some(29.9)],
            Some(s.springs.k_pr / 1e6),
            "calibrated (Table 5 1st DLM)",
        ),
        Row::new(
            "Table 5",
            "1st DLM",
            "%",
            [Some(15.43), Some(15.23), Some(16.22)],
            Some(pct(s.springs.first_dlm())),
            "calibrated",
        ),
        Row::new(
            "Table 5",
            "2nd DLM",
            "%",
            [Some(35.08), Some(34.64), Some(25.49)],
            Some(pct(s.springs.second_dlm())),
            "calibrated (through k_k)",
        ),
        Row::new(
            "Table 5",
            "3rd DLM lever 1",
            "%",
            [Some(20.92), Some(25.85), Some(9.54)],
            Some(pct(l.lever1.r_l())),
            "FE (compare sim column)",
        ),
        Row::new(
            "Table 5",
            "3rd DLM lever 2",
            "%",
            [Some(14.00), Some(5.50), Some(7.00)],
            Some(pct(l.lever2.r_l())),
            "FE (compare sim column)",
        ),
        Row::new(
            "Table 5",
            "3rd DLM total",
            "%",
            [Some(32.00), Some(29.92), Some(15.87)],
            Some(pct(total_lever_loss(&[l.lever1.r_l(), l.lever2.r_l()]))),
            "derived 1 − Π(1 − r_l)",
        ),
    ]);
}

/// Eqs. 12–13: lever 1's loss from the paper's formulas (λ from FE, as assumed, as printed).
fn eqs_12_13(rows: &mut Vec<Row>, s: &PlanarSetup) -> Result<(), PlanarError> {
    let li = super::lever_model::lever1_inputs(&s.model, 0, 5e-6)?;
    let n1 = s.model.chains[0].ratio1;
    let loss = |ratio: f64| pct(1.0 - ratio / n1);
    rows.push(Row::new(
        "Eq. 12",
        "lever 1 r_l from Eq. 12 (λ from FE)",
        "%",
        [Some(20.92), Some(25.85), None],
        Some(loss(li.eq12())),
        "derived; equals the FE by construction of Eq. 11",
    ));
    rows.push(Row::new(
        "Eq. 12",
        "lever 1 r_l from Eq. 12 (paper: λ_k = λ_b = 1)",
        "%",
        [Some(20.92), None, None],
        Some(loss(li.paper_assumption().eq12())),
        "prediction with the paper's assumption",
    ));
    rows.push(Row::new(
        "Eq. 13",
        "lever 1 r_l from Eq. 13 as printed (|ab|²)",
        "%",
        [Some(20.92), None, None],
        Some(loss(li.eq13_printed())),
        "misprint: nonsensical ratio",
    ));
    rows.push(Row::new(
        "Eq. 13",
        "lever 1 r_l from Eq. 13 re-derived (|ak|²)",
        "%",
        [Some(20.92), None, None],
        Some(loss(li.eq13_derived())),
        "derived; equals Eq. 12",
    ));
    Ok(())
}

/// Table 6 and Eq. 24: the workspace and the natural frequencies, full and condensed.
fn table_6(rows: &mut Vec<Row>, s: &PlanarSetup) -> Result<(), PlanarError> {
    let w = s.kin.workspace(s.sim.ppca.closed_loop_stroke_m, 16)?;
    rows.push(Row::new(
        "Table 6",
        "workspace x",
        "µm",
        [Some(217.75), Some(230.97), Some(283.13)],
        Some(w[0] * 1e6),
        "prediction (DLM-compensated kinematics)",
    ));
    rows.push(Row::new(
        "Table 6",
        "workspace y",
        "µm",
        [Some(219.02), Some(232.32), Some(284.78)],
        Some(w[1] * 1e6),
        "prediction",
    ));
    rows.push(Row::new(
        "Table 6",
        "workspace θz",
        "mrad",
        [Some(7.01), Some(7.18), Some(8.73)],
        Some(w[2] * 1e3),
        "prediction",
    ));
    let f = dynamics::modes(&s.model, &s.springs)?.frequencies_hz();
    rows.push(Row::new(
        "Table 6",
        "f1",
        "Hz",
        [Some(280.38), Some(301.14), Some(243.09)],
        Some(f[0]),
        "calibrated (plate mass)",
    ));
    rows.push(Row::new(
        "Table 6",
        "f2",
        "Hz",
        [Some(280.48), Some(316.24), Some(243.09)],
        Some(f[1]),
        "prediction (symmetry)",
    ));
    rows.push(Row::new(
        "Table 6",
        "f3",
        "Hz",
        [Some(379.56), Some(419.65), Some(405.52)],
        Some(f[2]),
        "calibrated (plate inertia)",
    ));
    let (_, _, f3dof) = dynamics::plate_model(&s.model, &s.springs)?;
    rows.push(Row::new(
        "Eq. 24",
        "f1 of the 3-DOF condensed model",
        "Hz",
        [Some(280.38), None, None],
        Some(f3dof[0]),
        "prediction (Guyan onto plate)",
    ));
    rows.push(Row::new(
        "Eq. 24",
        "f3 of the 3-DOF condensed model",
        "Hz",
        [Some(379.56), None, None],
        Some(f3dof[2]),
        "prediction (Guyan onto plate)",
    ));
    Ok(())
}

/// Sec. 3.5: the largest hinge stress at full stroke.
fn hinge_stress(rows: &mut Vec<Row>, s: &PlanarSetup) -> Result<(), PlanarError> {
    rows.push(Row::new(
        "Sec. 3.5",
        "max hinge stress σ_max (full stroke)",
        "MPa",
        [Some(107.07), None, None],
        Some(max_hinge_stress(s)? / 1e6),
        "prediction; allowable [σ] 228.79",
    ));
    Ok(())
}

/// Tables 7–8: the circle runs' metrics per loop mode and speed.
fn tables_7_8(rows: &mut Vec<Row>, s: &PlanarSetup) -> Result<(), PlanarError> {
    for (mode, v, r) in circle_tables(s, s.sim.seed)? {
        let (table, paper) = match mode {
            LoopMode::SemiClosed => ("Table 7", &TABLE7),
            LoopMode::Closed => ("Table 8", &TABLE8),
        };
        let k = SPEEDS.iter().position(|x| *x == v).expect("speed");
        let m = &r.metrics;
        let vals = [
            m.tracking_accuracy_m,
            m.tracking_precision_m,
            m.homing_accuracy_m,
            r.first_dlm_variation,
        ];
        for (q, (name, val)) in [
            "tracking accuracy",
            "tracking precision",
            "homing accuracy",
            "1st DLM variation",
        ]
        .iter()
        .zip(vals)
        .enumerate()
        {
            rows.push(Row::new(
                table,
                &format!("{name} @ {} µm/s", v * 1e6),
                "nm",
                [None, None, Some(paper[q][k])],
                Some(val * 1e9),
                "prediction (seeded run)",
            ));
        }
    }
    Ok(())
}
