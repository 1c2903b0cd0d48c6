//! The learning law of `control::ilc` and its lifted-system check: the Q filter against its
//! analytic response, the spectral radius against the triangular case's closed form, the
//! monotonic bound trial by trial on a model, and the gains that break it.

use flexstage_core::control::ilc::{gaussian_q, IlcError, IlcLaw, IlcSettings};
use flexstage_core::control::ilc_lifted::{check_monotonic, Lifted, MAX_DENSE};
use std::f64::consts::PI;

#[test]
fn gaussian_q_has_its_cut_off_at_minus_3_db_and_unit_dc() {
    let dt = 1e-3;
    let q = gaussian_q(5.0, dt).unwrap();
    let resp = |f: f64| {
        q[0] + 2.0
            * q[1..]
                .iter()
                .enumerate()
                .map(|(i, c)| c * (2.0 * PI * f * (i + 1) as f64 * dt).cos())
                .sum::<f64>()
    };
    assert!((resp(0.0) - 1.0).abs() < 1e-12);
    assert!((resp(5.0) - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-3);
    // A Gaussian's response is 2^(−(f/f_c)²/2): 2⁻⁸ at four times the cut-off.
    assert!((resp(20.0) - 2f64.powi(-8)).abs() < 1e-4, "{}", resp(20.0));
}

#[test]
fn bad_settings_and_inputs_are_errors() {
    let s = IlcSettings {
        gain: 0.5,
        lead: 2,
        q_cutoff_hz: Some(10.0),
        dt: 1e-3,
    };
    assert!(IlcLaw::new(&IlcSettings { gain: -1.0, ..s }).is_err());
    assert!(IlcLaw::new(&IlcSettings {
        q_cutoff_hz: Some(600.0),
        ..s
    })
    .is_err());
    assert!(IlcLaw::new(&IlcSettings {
        q_cutoff_hz: Some(1e-9),
        ..s
    })
    .is_err());
    let law = IlcLaw::new(&s).unwrap();
    assert!(law.update(&[0.0; 3], &[0.0; 4]).is_err());
    let e = law.update(&[0.0; 3], &[0.0, f64::NAN, 0.0]).unwrap_err();
    assert!(e.to_string().contains("error[1]"), "{e}");
}

/// Impulse response of the sampled first-order lag y[k+1] = a y[k] + (1 − a) u[k].
fn lag(a: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| {
            if k == 0 {
                0.0
            } else {
                (1.0 - a) * a.powi(k as i32 - 1)
            }
        })
        .collect()
}

fn law(gain: f64, q: Option<f64>) -> IlcLaw {
    IlcLaw::new(&IlcSettings {
        gain,
        lead: 1,
        q_cutoff_hz: q,
        dt: 1e-3,
    })
    .unwrap()
}

fn norm(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// Trials of `law` on the model `h` tracking `r`: the table increments ‖u_{j+1} − u_j‖.
fn increments(h: &[f64], law: &IlcLaw, r: &[f64], trials: usize) -> Vec<f64> {
    let lifted = Lifted::new(h, law, r.len()).unwrap();
    let mut u = vec![0.0; r.len()];
    let mut out = Vec::new();
    for _ in 0..trials {
        let y = lifted.model(&u);
        let e: Vec<f64> = r.iter().zip(&y).map(|(a, b)| a - b).collect();
        let next = law.update(&u, &e).unwrap();
        out.push(norm(
            &next.iter().zip(&u).map(|(a, b)| a - b).collect::<Vec<_>>(),
        ));
        u = next;
    }
    out
}

fn reference(n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| {
            (2.0 * std::f64::consts::PI * k as f64 / n as f64)
                .sin()
                .powi(3)
        })
        .collect()
}

#[test]
fn lead_one_lifted_matrix_is_triangular_with_diagonal_one_minus_gain_times_h1() {
    // With lead = relative degree 1 and Q = I, I − LP is lower triangular with diagonal
    // 1 − γ h[1]: its spectral radius is the classical ILC condition |1 − γ h[1]| < 1. (The
    // matrix is defective, so a QR eigen-solver cannot recover that value; what it returns
    // must still lie below the norm.)
    let h = lag(0.9, 400);
    let n = 60;
    for gain in [0.5, 5.0, 25.0] {
        let l = law(gain, None);
        let lifted = Lifted::new(&h, &l, n).unwrap();
        let mut e = vec![0.0; n];
        for j in 0..n {
            e[j] = 1.0;
            let col = lifted.apply(&e);
            e[j] = 0.0;
            for (i, v) in col.iter().enumerate() {
                if i < j {
                    assert_eq!(*v, 0.0, "gain {gain}: above the diagonal at ({i}, {j})");
                }
            }
            // The last sample's error lies beyond the trial: it is never learned (diagonal 1).
            let want = if j + 1 < n { 1.0 - gain * h[1] } else { 1.0 };
            assert!((col[j] - want).abs() < 1e-12, "gain {gain} at {j}");
        }
        let rho = lifted.spectral_radius().unwrap();
        assert!(
            rho <= lifted.norm(400) * (1.0 + 1e-6) + 1e-9,
            "gain {gain}: ρ {rho}"
        );
    }
}

#[test]
fn monotonic_bound_holds_trial_by_trial_and_a_large_gain_breaks_it() {
    let h = lag(0.5, 400);
    let r = reference(300);
    // With Q = I the never-learned last sample keeps the norm at exactly 1; Q blends it in.
    for q in [Some(40.0)] {
        let good = law(0.5, q);
        let c = check_monotonic(&h, &good, r.len()).unwrap();
        assert!(c.norm < 1.0 && c.frequency_bound < 1.0, "{q:?}: {c:?}");
        let d = increments(&h, &good, &r, 30);
        for j in 1..d.len() {
            assert!(
                d[j] <= c.norm * d[j - 1] * (1.0 + 1e-9),
                "{q:?} trial {j}: {} > {} · {}",
                d[j],
                c.norm,
                d[j - 1]
            );
        }
        assert!(d[29] < 1e-2 * d[0], "{q:?}: {d:?}");
    }
    // γ = 3: |1 − γ G(0)| = 2, the lifted norm exceeds one and the check refuses it.
    let bad = law(3.0, None);
    let e = check_monotonic(&h, &bad, r.len()).unwrap_err();
    assert!(matches!(e, IlcError::Divergent(_)), "{e}");
    // γ = 25: |1 − γ h[1]| = 11.5, the table blows up.
    let d = increments(&h, &law(25.0, None), &r, 40);
    assert!(d[39] > 1e3 * d[0], "{d:?}");
}

#[test]
fn bad_models_are_errors() {
    let l = law(0.5, None);
    assert!(Lifted::new(&[], &l, 10).is_err());
    assert!(Lifted::new(&[0.0, f64::NAN], &l, 10).is_err());
    assert!(Lifted::new(&[0.0, 1.0], &l, MAX_DENSE + 1)
        .unwrap()
        .spectral_radius()
        .is_err());
}
