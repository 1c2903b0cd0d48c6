//! The transfer function of a sampled single-input single-output state-space model
//! x_{k+1} = A·x_k + B·u_k, y_k = C·x_k, as the ratio of polynomials in q = z⁻¹ that the
//! stability check works on. Faddeev–LeVerrier gives det(zI − A) = Σ c_j z^j and the adjugate
//! adj(zI − A) = Σ_k M_k z^{n−k} together, so C·adj(zI − A)·B is read off the same recursion
//! (no root finding, exact for the small models of a stage's loop).

use nalgebra::{DMatrix, DVector};

use super::stability::{Poly, Tf};

/// C·(zI − A)⁻¹·B as N(q)/D(q), q = z⁻¹ (one sample of delay is in the structure: N(0) = 0).
/// Errors name a shape mismatch or a non-finite model.
pub fn transfer_function(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    c: &DVector<f64>,
) -> Result<Tf, String> {
    let n = a.nrows();
    if a.ncols() != n || b.len() != n || c.len() != n || n == 0 {
        return Err(format!(
            "state-space model: A is {}×{}, B has {} rows, C {} columns (need n×n, n, n with n > 0)",
            a.nrows(),
            a.ncols(),
            b.len(),
            c.len()
        ));
    }
    if !(a.iter().chain(b.iter()).chain(c.iter())).all(|v| v.is_finite()) {
        return Err("state-space model: non-finite entry".into());
    }
    // In q: D(q) = Σ_k d_k q^k with d_k the coefficient of z^{n−k}; N likewise.
    let mut den = vec![1.0; n + 1];
    let mut num = vec![0.0; n + 1];
    let mut m = DMatrix::<f64>::zeros(n, n);
    for k in 1..=n {
        m = a * &m + DMatrix::identity(n, n) * den[k - 1];
        num[k] = (c.transpose() * &m * b)[0];
        den[k] = -(a * &m).trace() / k as f64;
    }
    Ok(Tf {
        num: Poly(num),
        den: Poly(den),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn impulse_response_matches_stepping_the_state() {
        let a = DMatrix::from_row_slice(3, 3, &[0.9, 0.2, 0.0, -0.3, 0.8, 0.1, 0.05, 0.0, 0.5]);
        let b = DVector::from_vec(vec![1.0, 0.0, 0.5]);
        let c = DVector::from_vec(vec![0.0, 2.0, 1.0]);
        let tf = transfer_function(&a, &b, &c).unwrap();
        let (mut x, mut y_tf) = (DVector::zeros(3), vec![0.0; 30]);
        for k in 0..30 {
            let u = if k == 0 { 1.0 } else { 0.0 };
            let y_ss = c.dot(&x);
            let mut acc = tf.num.0.get(k).copied().unwrap_or(0.0);
            for (i, d) in tf.den.0.iter().enumerate().skip(1).filter(|(i, _)| k >= *i) {
                acc -= d * y_tf[k - i];
            }
            y_tf[k] = acc;
            assert!(
                (y_tf[k] - y_ss).abs() < 1e-12,
                "sample {k}: {} vs {y_ss}",
                y_tf[k]
            );
            x = &a * x + &b * u;
        }
        // The denominator is the characteristic polynomial: its value at q = 1 is det(I − A).
        let det = (DMatrix::identity(3, 3) - &a).determinant();
        assert!((tf.den.0.iter().sum::<f64>() - det).abs() < 1e-12);
        assert!(transfer_function(&a, &b, &DVector::zeros(2)).is_err());
    }
}
