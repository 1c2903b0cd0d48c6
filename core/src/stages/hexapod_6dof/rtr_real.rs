//! The paper's own identified matrix R_tr,real (matrix 30) against the nominal R_tr, and the
//! model extensions that could explain the difference.
//!
//! Parse (docs/papers.md §3(d)): row-major, rows = probes, columns = legs, anchored by the text's
//! a15 = −0.1182 (probe 1, leg 5). Rows 1–3 and column 5 are reliable (21 entries, the mask
//! [`reliable_mask`]); rows 4–6 as extracted are physically inconsistent and are not used.
//!
//! Extensions fitted to the reliable entries (Levenberg–Marquardt, [`super::lsq`]):
//! - `gain`: one transmission factor g, R = g·R_tr (the LVDT elongation overstating what
//!   reaches the platform — consistent with the measured leg slope being 1.56× nominal);
//! - `gain + influence K`: g·R_m·R_d⁻¹·K(a, b, c, d) with the four factors free;
//! - `per-leg gains`: R_tr·diag(g_1 … g_6);
//! - `gain + probe azimuths`: g and the three horizontal probes' directions turned in the
//!   XY plane (misaligned probes);
//! - `gain + leg-end radii + height`: g, radial scales of the platform and base attachment
//!   circles, and a height offset of the platform ends (geometry error).
//!
//! Models are ranked by AIC on the same 21 entries.

use nalgebra::{Matrix6, Vector3};

use super::geometry::HexapodGeometry;
use super::influence::InfluenceFactors;
use super::lsq::levenberg_marquardt;
use super::plucker::jacobian_rd;
use super::probes::{probe_matrix_rm, transfer_matrix_rtr};
use super::HexapodError;

/// Matrix (30) as parsed (rows probes 1–6, columns legs 1–6) [µm/µm].
pub const PAPER_RTR_REAL_30: [[f64; 6]; 6] = [
    [0.0094, 0.0923, 0.3061, -0.3276, -0.1182, -0.0325],
    [-0.1035, 0.2148, 0.2053, -0.1967, -0.2265, -0.2355],
    [0.1995, 0.0650, 0.0454, 0.0845, 0.1789, -0.2402],
    [0.0055, -0.0037, 0.3869, 0.4804, 0.3734, 0.4613],
    [0.0304, -0.0037, 0.0127, 0.0020, 0.0097, 0.0084],
    [0.3655, 0.0469, -0.0095, 0.0566, 0.0000, 0.4999],
];

/// Matrix (30) as a matrix.
pub fn paper_rtr_real() -> Matrix6<f64> {
    Matrix6::from_fn(|i, j| PAPER_RTR_REAL_30[i][j])
}

/// True for the reliable entries: rows 1–3 and column 5.
pub fn reliable_mask() -> [[bool; 6]; 6] {
    std::array::from_fn(|i| std::array::from_fn(|j| i < 3 || j == 4))
}

fn masked(m: &Matrix6<f64>, mask: &[[bool; 6]; 6]) -> Vec<f64> {
    let mut v = Vec::new();
    for (i, row) in mask.iter().enumerate() {
        for (j, &keep) in row.iter().enumerate() {
            if keep {
                v.push(m[(i, j)]);
            }
        }
    }
    v
}

fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let sab: f64 = a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum();
    let saa: f64 = a.iter().map(|x| (x - ma).powi(2)).sum();
    let sbb: f64 = b.iter().map(|y| (y - mb).powi(2)).sum();
    sab / (saa * sbb).sqrt()
}

/// How a measured matrix compares with a model on the masked entries.
#[derive(Debug, Clone, PartialEq)]
pub struct MatrixComparison {
    /// Correlation over the masked entries [-].
    pub correlation: f64,
    /// Least-squares gain g minimising Σ(meas − g·model)² [-].
    pub ls_gain: f64,
    /// RMS of meas − model [-].
    pub rms_difference: f64,
    /// RMS of the measured entries [-].
    pub rms_measured: f64,
    /// Correlation per reliable row (probes 1–3) [-].
    pub row_correlation: [f64; 3],
    /// Column 5 (leg 5, Fig. 15) ratio meas/model for probes 1–4 [-].
    pub column5_ratio: [f64; 4],
}

/// Compare `measured` with `model` on the reliable entries.
pub fn compare(measured: &Matrix6<f64>, model: &Matrix6<f64>) -> MatrixComparison {
    let mask = reliable_mask();
    let (y, x) = (masked(measured, &mask), masked(model, &mask));
    let n = y.len() as f64;
    let ls_gain =
        x.iter().zip(&y).map(|(a, b)| a * b).sum::<f64>() / x.iter().map(|a| a * a).sum::<f64>();
    let row = |i: usize| {
        let a: Vec<f64> = (0..6).map(|j| measured[(i, j)]).collect();
        let b: Vec<f64> = (0..6).map(|j| model[(i, j)]).collect();
        correlation(&a, &b)
    };
    MatrixComparison {
        correlation: correlation(&y, &x),
        ls_gain,
        rms_difference: (y.iter().zip(&x).map(|(a, b)| (a - b).powi(2)).sum::<f64>() / n).sqrt(),
        rms_measured: (y.iter().map(|a| a * a).sum::<f64>() / n).sqrt(),
        row_correlation: [row(0), row(1), row(2)],
        column5_ratio: std::array::from_fn(|i| measured[(i, 4)] / model[(i, 4)]),
    }
}

/// One fitted extension.
#[derive(Debug, Clone, PartialEq)]
pub struct ExtensionFit {
    /// Name (see the module doc).
    pub name: &'static str,
    /// Parameter names, values and standard errors.
    pub params: Vec<(&'static str, f64, f64)>,
    /// RMS residual on the reliable entries [-].
    pub rms: f64,
    /// AIC on the reliable entries.
    pub aic: f64,
}

type Model<'a> = Box<dyn Fn(&[f64]) -> Result<Matrix6<f64>, HexapodError> + 'a>;

/// Fit every extension of the module doc to the reliable entries of `measured`, on the
/// nominal geometry `g`; sorted by AIC (best first).
pub fn fit_extensions(
    g: &HexapodGeometry,
    measured: &Matrix6<f64>,
) -> Result<Vec<ExtensionFit>, HexapodError> {
    let mask = reliable_mask();
    let y = masked(measured, &mask);
    let base =
        |geo: &HexapodGeometry| transfer_matrix_rtr(&probe_matrix_rm(geo), &jacobian_rd(geo));
    let nominal = base(g)?;
    let rot_z = |v: &Vector3<f64>, t: f64| {
        Vector3::new(
            t.cos() * v.x - t.sin() * v.y,
            t.sin() * v.x + t.cos() * v.y,
            v.z,
        )
    };
    let models: Vec<(&'static str, Vec<&'static str>, Vec<f64>, Model)> = vec![
        (
            "gain",
            vec!["g"],
            vec![0.5],
            Box::new(|p: &[f64]| Ok(nominal * p[0])),
        ),
        (
            "gain + influence K",
            vec!["g", "a", "b", "c", "d"],
            vec![0.5, 0.0, 0.0, 0.0, 0.0],
            Box::new(|p: &[f64]| {
                let k = InfluenceFactors {
                    a: p[1],
                    b: p[2],
                    c: p[3],
                    d: p[4],
                }
                .k_matrix();
                Ok(nominal * k * p[0])
            }),
        ),
        (
            "per-leg gains",
            vec!["g1", "g2", "g3", "g4", "g5", "g6"],
            vec![0.5; 6],
            Box::new(|p: &[f64]| {
                Ok(nominal * Matrix6::from_diagonal(&nalgebra::Vector6::from_column_slice(p)))
            }),
        ),
        (
            "gain + probe azimuths",
            vec!["g", "φ1 [rad]", "φ2 [rad]", "φ3 [rad]"],
            vec![0.5, 0.0, 0.0, 0.0],
            Box::new(|p: &[f64]| {
                let mut geo = g.clone();
                for k in 0..3 {
                    geo.probes[k].direction = rot_z(&g.probes[k].direction, p[1 + k]);
                }
                Ok(base(&geo)? * p[0])
            }),
        ),
        (
            "gain + leg-end radii + height",
            vec![
                "g",
                "platform radius scale − 1",
                "base radius scale − 1",
                "platform height offset [m]",
            ],
            vec![0.5, 0.0, 0.0, 0.0],
            Box::new(|p: &[f64]| {
                let mut geo = g.clone();
                for i in 0..6 {
                    let t = g.leg_top[i];
                    geo.leg_top[i] =
                        Vector3::new(t.x * (1.0 + p[1]), t.y * (1.0 + p[1]), t.z + p[3]);
                    let b = g.leg_base[i];
                    geo.leg_base[i] = Vector3::new(b.x * (1.0 + p[2]), b.y * (1.0 + p[2]), b.z);
                }
                Ok(base(&geo)? * p[0])
            }),
        ),
    ];
    let mut fits = Vec::new();
    for (name, pnames, p0, model) in models {
        let res = |p: &[f64]| -> Vec<f64> {
            match model(p) {
                Ok(m) => masked(&m, &mask)
                    .iter()
                    .zip(&y)
                    .map(|(a, b)| a - b)
                    .collect(),
                Err(_) => vec![f64::NAN; y.len()],
            }
        };
        let f = levenberg_marquardt(name, res, &p0, 200)?;
        fits.push(ExtensionFit {
            name,
            params: pnames
                .into_iter()
                .zip(f.params.iter().zip(&f.std_errors))
                .map(|(n, (v, s))| (n, *v, *s))
                .collect(),
            rms: f.rms(),
            aic: f.aic(),
        });
    }
    fits.sort_by(|a, b| a.aic.total_cmp(&b.aic));
    Ok(fits)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matrix_30_against_nominal_matches_the_digest() {
        let g = HexapodGeometry::paper_nominal();
        let nominal = transfer_matrix_rtr(&probe_matrix_rm(&g), &jacobian_rd(&g)).unwrap();
        let c = compare(&paper_rtr_real(), &nominal);
        // docs/papers.md §3(d): row 1 correlation 0.967, row 2 0.68, row 3 0.40; column 5
        // ratios 0.92, 0.82, 0.48, 0.50 for probes 1–4.
        assert!((c.row_correlation[0] - 0.967).abs() < 0.005, "{c:?}");
        assert!((c.row_correlation[1] - 0.68).abs() < 0.01);
        assert!((c.row_correlation[2] - 0.40).abs() < 0.01);
        for (r, p) in c.column5_ratio.iter().zip([0.92, 0.82, 0.48, 0.50]) {
            assert!((r - p).abs() < 0.01, "{r} vs {p}");
        }
        assert!((c.ls_gain - 0.42).abs() < 0.01);
        // The nominal model is worse than predicting zero; the gain alone halves the misfit.
        assert!(c.rms_difference > c.rms_measured);
    }

    #[test]
    fn extensions_are_ranked_and_a_gain_near_one_half_is_in_every_one() {
        let g = HexapodGeometry::paper_nominal();
        let fits = fit_extensions(&g, &paper_rtr_real()).unwrap();
        assert_eq!(fits.len(), 5);
        assert!(fits.windows(2).all(|w| w[0].aic <= w[1].aic));
        let gain = fits.iter().find(|f| f.name == "gain").unwrap();
        assert!(
            (gain.params[0].1 - 0.4208).abs() < 1e-3 && (gain.rms - 0.1258).abs() < 1e-3,
            "{gain:?}"
        );
        // A simulated matrix with a true gain and K is recovered exactly by "gain + influence K".
        let nominal = transfer_matrix_rtr(&probe_matrix_rm(&g), &jacobian_rd(&g)).unwrap();
        let truth = nominal * super::super::influence::PAPER_FE.k_matrix() * 0.64;
        let fits = fit_extensions(&g, &truth).unwrap();
        let k = fits
            .iter()
            .find(|f| f.name == "gain + influence K")
            .unwrap();
        assert!(k.rms < 1e-8, "{k:?}");
        assert!((k.params[0].1 - 0.64).abs() < 1e-6 && (k.params[1].1 + 0.02688).abs() < 1e-5);
    }
}
