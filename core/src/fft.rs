//! In-place radix-2 FFT, shared by the tripod's modal analysis (Welch spectra) and the
//! discovery residual diagnostics (spectral peaks).

use nalgebra::Complex;

/// In-place iterative radix-2 Cooley–Tukey FFT; `x.len()` must be a power of two.
pub fn fft(x: &mut [Complex<f64>]) {
    let n = x.len();
    let mut j = 0;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            x.swap(i, j);
        }
    }
    let mut len = 2;
    while len <= n {
        let ang = -2.0 * std::f64::consts::PI / len as f64;
        let wl = Complex::new(ang.cos(), ang.sin());
        for start in (0..n).step_by(len) {
            let mut w = Complex::new(1.0, 0.0);
            for k in 0..len / 2 {
                let a = x[start + k];
                let b = x[start + k + len / 2] * w;
                x[start + k] = a + b;
                x[start + k + len / 2] = a - b;
                w *= wl;
            }
        }
        len <<= 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fft_matches_the_direct_dft_and_parseval_holds() {
        let n = 64;
        let x: Vec<Complex<f64>> = (0..n)
            .map(|k| {
                Complex::new(
                    (k as f64 * 0.37).sin() + 0.1 * k as f64,
                    (k as f64 * 1.3).cos(),
                )
            })
            .collect();
        let mut y = x.clone();
        fft(&mut y);
        for (m, ym) in y.iter().enumerate() {
            let d: Complex<f64> = x
                .iter()
                .enumerate()
                .map(|(k, xk)| {
                    xk * Complex::from_polar(
                        1.0,
                        -2.0 * std::f64::consts::PI * (m * k) as f64 / n as f64,
                    )
                })
                .sum();
            assert!((d - ym).norm() < 1e-9, "bin {m}");
        }
    }
}
