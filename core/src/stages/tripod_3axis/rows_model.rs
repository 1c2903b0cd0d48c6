//! The tripod report's model rows: Appendix B, Tables 3 and 1, the sizing rules, the
//! restricted-DOF stiffness and the APA 120ML (display units: µm, N/µm, Hz, %).

use super::reproduce::TripodReport;
use super::restricted::{eq20_as_printed, projected_stiffness, restricted_frequencies_hz};
use super::{TripodError, TripodSetup};
use crate::reproduce::Rows;

/// App. B: the actuation line's stiffnesses and its coefficients A1, A2, B1, B2.
pub(super) fn appendix_b(v: &mut Rows, setup: &TripodSetup) {
    let l = &setup.model.mech.lines[0];
    let ab = "derived: Table 2, a = b = 40 mm, k_p = 2 N/µm";
    v.row(
        "App. B",
        "K_b = k_b2 + k_b3 + k_b4",
        "N·m/rad",
        [Some(424.8), None, None],
        l.k_bsum,
        "derived: Table 2",
    );
    v.row(
        "App. B",
        "k_e3 (pillar)",
        "N/µm",
        [Some(12.5), None, None],
        l.k_e3 * 1e-6,
        "derived: Table 2",
    );
    v.row(
        "App. B",
        "k_e1 (beam with APA)",
        "N/µm",
        [None; 3],
        l.k_e1 * 1e-6,
        ab,
    );
    v.row("App. B", "A1", "-", [None; 3], l.a1, ab);
    v.row("App. B", "A2", "µm/N", [None; 3], l.a2 * 1e6, ab);
    v.row("App. B", "B1", "-", [None; 3], l.b1, ab);
    v.row("App. B", "B2", "N/µm", [None; 3], l.b2 * 1e-6, ab);
}

/// Table 3: the three modes by model (17), the flexure network and simulated OMA.
pub(super) fn table_3(v: &mut Rows, r: &TripodReport) {
    // Table 3: mode 1 θy, mode 2 θx, mode 3 z; our arrays are (z, θx, θy).
    let modes = [
        ("mode 1 (θy)", 2, 185.0, 186.0),
        ("mode 2 (θx)", 1, 202.0, 200.0),
        ("mode 3 (z)", 0, 211.0, 214.0),
    ];
    for (name, i, calc, test) in modes {
        v.row(
            "Table 3",
            &format!("{name}, mechanical model (17)"),
            "Hz",
            [Some(calc), None, Some(test)],
            r.mechanical_hz[i],
            "calibrated: platform mass and inertias (URDF)",
        );
    }
    for (name, i, calc, _) in modes {
        v.row(
            "Table 3",
            &format!("{name}, 3-D flexure network"),
            "Hz",
            [Some(calc), None, None],
            r.network_hz.0[i],
            "prediction: every flexure's 6 stiffnesses, same masses",
        );
    }
    for (name, i, _, test) in modes {
        v.row(
            "Table 3",
            &format!("{name}, simulated OMA (APAs short-circuited)"),
            "Hz",
            [None, None, Some(test)],
            r.oma.frequencies_hz[i],
            "prediction: voltage-held = (27); §2(g)1",
        );
    }
    for (name, i, _, test) in modes {
        v.row(
            "Table 3",
            &format!("{name}, OMA if k_p were short-circuit"),
            "Hz",
            [None, None, Some(test)],
            r.oma_if_short_circuit_kp.frequencies_hz[i],
            "§2(g)1 alternative: k_p measured at 0 V",
        );
    }
}

/// Table 1: electrical, mechanical and closed-loop roots.
pub(super) fn table_1(v: &mut Rows, r: &TripodReport) {
    let elec_paper = [-12694.0, -12696.0, -12698.0];
    let mut elec = r.electrical_poles.clone();
    elec.sort_by(|a, b| b.total_cmp(a));
    for (k, (p, o)) in elec_paper.iter().zip(&elec).enumerate() {
        v.row(
            "Table 1",
            &format!("electrical root {}", k + 1),
            "1/ms",
            [Some(*p * 1e-3), None, None],
            *o * 1e-3,
            "calibrated: R_e (mean of the three)",
        );
    }
    let mech_paper = [(-7.0, 1075.0), (-8.0, 1162.0), (-9.0, 1227.0)];
    for (k, ((pre, pim), pole)) in mech_paper.iter().zip(&r.mechanical_poles).enumerate() {
        let note = if k == 2 {
            "calibrated: α_pzt²·C̄ on this imaginary part"
        } else {
            "prediction"
        };
        v.row(
            "Table 1",
            &format!("mechanical root {}: Im", k + 1),
            "rad/s",
            [Some(*pim), None, None],
            pole.s.im,
            note,
        );
        v.row(
            "Table 1",
            &format!("mechanical root {}: Re", k + 1),
            "1/s",
            [Some(*pre), None, None],
            pole.s.re,
            "prediction: R_e shunt damping alone (C_v = 0)",
        );
    }
    for (k, root) in r.k_fl_roots.iter().enumerate() {
        v.row(
            "Table 1",
            &format!("closed-loop root {} (K_fl)", k + 1),
            "1/s",
            [Some(-200.0), None, None],
            *root,
            "derived: eigenvalues of the 12-state closed loop",
        );
    }
}

/// §5.1: the sizing rules checked on our model.
pub(super) fn sizing(v: &mut Rows, r: &TripodReport) {
    let s = &r.sizing;
    let pmin = s.principal_hz.iter().cloned().fold(f64::INFINITY, f64::min);
    v.row(
        "§5.1 sizing",
        "lowest principal resonance (rule: > 100)",
        "Hz",
        [None; 3],
        pmin,
        "check: mechanical model (17)",
    );
    for (k, name) in ["x", "y", "θz"].iter().enumerate() {
        v.row(
            "§5.1 sizing",
            &format!("restricted resonance {name} (rule: > 211)"),
            "Hz",
            [None; 3],
            s.restricted_hz[k],
            "prediction: 3-D flexure network",
        );
    }
    v.row(
        "§5.1 sizing",
        "stroke loss, APA at constant charge (rule: < 20)",
        "%",
        [None; 3],
        100.0 * s.stroke_loss_open_circuit,
        "check: 1 − A1·a/b",
    );
    v.row(
        "§5.1 sizing",
        "stroke loss, APA voltage-driven (rule: < 20)",
        "%",
        [None; 3],
        100.0 * s.stroke_loss_voltage_driven,
        "check: k_p → k_E",
    );
}

/// Eqs. 20, 22, 24: the actuation lines' stiffness and its projection on the restricted DOF.
pub(super) fn restricted_stiffness(
    v: &mut Rows,
    setup: &TripodSetup,
    r: &TripodReport,
) -> Result<(), TripodError> {
    let lr = &r.lines[0];
    v.row(
        "Eq. 22",
        "k_l^al, closed form",
        "N/µm",
        [None; 3],
        lr.longitudinal_eq22 * 1e-6,
        "derived: Eq. 22 (ã = 40 mm)",
    );
    v.row(
        "Eq. 22",
        "k_l^al, flexure network",
        "N/µm",
        [None; 3],
        lr.longitudinal_network * 1e-6,
        "derived: network",
    );
    v.row(
        "Eq. 24",
        "k_t^al, flexure network (closed form lost)",
        "N/µm",
        [None; 3],
        lr.transversal_network * 1e-6,
        "derived: network replaces Eq. 24",
    );
    let kl = r.lines.map(|x| x.longitudinal_network);
    let kt = r.lines.map(|x| x.transversal_network);
    let kr = projected_stiffness(&setup.geometry, &kl, &kt);
    let (px, py, pz) = eq20_as_printed(kl[0], kt[0]);
    v.row(
        "Eq. 20",
        "k_x, consistent projection",
        "N/µm",
        [None; 3],
        kr[(0, 0)] * 1e-6,
        "derived: Σ J_iᵀ k J_i",
    );
    v.row(
        "Eq. 20",
        "k_y, consistent projection",
        "N/µm",
        [None; 3],
        kr[(1, 1)] * 1e-6,
        "derived: isotropic",
    );
    v.row(
        "Eq. 20",
        "k_θz, consistent projection",
        "N·m/mrad",
        [None; 3],
        kr[(2, 2)] * 1e-3,
        "derived: 3r²·k_t",
    );
    v.row(
        "Eq. 20",
        "k_x as printed",
        "N/µm",
        [None; 3],
        px * 1e-6,
        "as printed (linear in cos/sin)",
    );
    v.row(
        "Eq. 20",
        "k_y as printed",
        "N/µm",
        [None; 3],
        py * 1e-6,
        "as printed (≠ k_x: not 3-fold symmetric)",
    );
    v.row(
        "Eq. 20",
        "k_θz as printed (lacks r²)",
        "N/µm",
        [None; 3],
        pz * 1e-6,
        "as printed; units flagged",
    );
    let fr = restricted_frequencies_hz(&setup.geometry, &kr)?;
    v.row(
        "Eq. 20",
        "restricted resonance θz from the projection",
        "Hz",
        [None; 3],
        fr[2],
        "derived",
    );
    Ok(())
}

/// The APA 120ML's parameters as we use them.
pub(super) fn apa_120ml(v: &mut Rows, setup: &TripodSetup, r: &TripodReport) {
    let apa = &setup.params.apa_driver;
    v.row(
        "APA 120ML",
        "free stroke −20…150 V",
        "µm",
        [None; 3],
        apa.free_stroke_m() * 1e6,
        "calibrated: 120 µm (catalogue name)",
    );
    v.row(
        "APA 120ML",
        "k_p (constant charge)",
        "N/µm",
        [None; 3],
        apa.stiffness_n_per_m * 1e-6,
        "assumption: catalogue order, unverified",
    );
    v.row(
        "APA 120ML",
        "k_E (voltage-driven)",
        "N/µm",
        [None; 3],
        apa.short_circuit_stiffness_n_per_m() * 1e-6,
        "derived: 1/k_p + α²C̄",
    );
    v.row(
        "APA 120ML",
        "blocked force",
        "N",
        [None; 3],
        apa.blocked_force_n(),
        "derived: k_E × stroke",
    );
    v.row(
        "APA 120ML",
        "small-signal capacitance C̄",
        "µF",
        [None; 3],
        apa.capacitance_f * 1e6,
        "calibrated: Table 1 drop + stroke",
    );
    v.row(
        "APA 120ML",
        "large-signal capacitance (2 − a)·C̄",
        "µF",
        [None; 3],
        apa.large_signal_capacitance_f() * 1e6,
        "derived: hysteresis model",
    );
    v.row(
        "APA 120ML",
        "α_pzt",
        "m/C",
        [None; 3],
        apa.charge_gain_m_per_c,
        "calibrated: Table 1 drop + stroke",
    );
    v.row(
        "APA 120ML",
        "R_e",
        "Ω",
        [None; 3],
        apa.resistance_ohm,
        "calibrated: Table 1 electrical roots",
    );
    v.row(
        "APA 120ML",
        "loaded electrical time constant",
        "µs",
        [Some(1e6 / 12696.0), None, None],
        -1e6 / (r.electrical_poles.iter().sum::<f64>() / 3.0),
        "derived: Table 1 roots",
    );
}
