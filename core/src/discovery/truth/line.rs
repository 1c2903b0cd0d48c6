//! A single actuator line in continuous time: the PPCA in its SGS servo (the second-order
//! closed loop the nominal model states), the APA and the hydraulic leg (quasi-static at
//! their nominal gains). Chain: held command → DAC / one-sided limit → nominal gain →
//! stiffening → the line's mode → seal friction band → stack hysteresis (relay plane) →
//! creep chain → a mode of the mechanism → the sensor. The dynamic parts are integrated by
//! RK4 in substeps; the rate-independent ones follow the state after every substep.

use super::inject::{condition, delay_of, pieces, Injection};
use super::rk4::integrate;

/// RK4 substeps per held piece.
const SUBSTEPS: usize = 10;

/// One actuator line.
#[derive(Debug, Clone, Copy)]
pub struct Line {
    /// Displacement per command unit [m per cmd unit].
    pub gain: f64,
    /// The line's mode (frequency [Hz], damping ratio [-]); None = quasi-static.
    pub mode: Option<(f64, f64)>,
}

/// Solve x + κx³/x_ref² = x_in (Newton from x_in; monotone for κ ≥ 0).
fn stiffened(x_in: f64, kappa: f64, x_ref: f64) -> f64 {
    let c = kappa / (x_ref * x_ref);
    let mut x = x_in;
    for _ in 0..30 {
        let f = x + c * x * x * x - x_in;
        let step = f / (1.0 + 3.0 * c * x * x);
        x -= step;
        if step.abs() <= 1e-15 * x_in.abs().max(1e-30) {
            break;
        }
    }
    x
}

/// Rate-independent elements of the line (friction band, relay plane).
struct Memory {
    band: Option<(f64, f64)>,
    plane: Option<super::preisach::Preisach>,
    dev: f64,
}

impl Memory {
    fn new(inj: &[Injection], x0: f64) -> Self {
        let band = inj.iter().find_map(|e| match e {
            Injection::Coulomb { band_m, .. } if *band_m > 0.0 => Some((*band_m, x0)),
            _ => None,
        });
        let mut plane = inj.iter().find_map(|e| match e {
            Injection::Preisach(p) => Some(p.clone()),
            _ => None,
        });
        if let Some(p) = plane.as_mut() {
            p.start(x0);
        }
        Memory {
            band,
            plane,
            dev: 0.0,
        }
    }

    /// The displacement after the band and the plane for the line's position `x` [m].
    fn follow(&mut self, x: f64) -> f64 {
        let mut y = x;
        if let Some((r, w)) = self.band.as_mut() {
            *w = w.clamp(x - *r, x + *r);
            y = *w;
        }
        if let Some(p) = self.plane.as_mut() {
            self.dev = p.update(y);
        }
        y + self.dev
    }
}

impl Line {
    /// The true displacement at each sample instant [m] for commands `cmd` held over `dt_s`
    /// [s] each; sample i reflects commands 0..i−1, and the line starts at rest on cmd[0].
    pub fn run(&self, cmd: &[f64], dt_s: f64, inj: &[Injection]) -> Vec<f64> {
        let n = cmd.len();
        if n == 0 {
            return vec![];
        }
        let delay = delay_of(inj);
        let (taus, gains) = inj
            .iter()
            .find_map(|e| match e {
                Injection::Creep { taus_s, gains } => Some((taus_s.clone(), gains.clone())),
                _ => None,
            })
            .unwrap_or_default();
        let stiff = inj.iter().find_map(|e| match e {
            Injection::Stiffening { kappa, x_ref_m, .. } => Some((*kappa, *x_ref_m)),
            _ => None,
        });
        let extra = inj.iter().find_map(|e| match e {
            Injection::Mode {
                freq_hz,
                zeta,
                weight,
            } => Some((2.0 * std::f64::consts::PI * freq_hz, *zeta, *weight)),
            _ => None,
        });
        let mode = self.mode.map(|(f, z)| {
            let z = inj
                .iter()
                .find_map(|e| match e {
                    Injection::Damping(z) => Some(*z),
                    _ => None,
                })
                .unwrap_or(z);
            (2.0 * std::f64::consts::PI * f, z)
        });
        let x_in = |u: f64| {
            let x = self.gain * condition(u, inj);
            stiff.map_or(x, |(k, r)| stiffened(x, k, r))
        };
        // State: [line x, line ẋ] (with a mode), creep zᵢ, extra mode [q, q̇].
        let nc = taus.len();
        let ic = if mode.is_some() { 2 } else { 0 };
        let iq = ic + nc;
        let ns = iq + if extra.is_some() { 2 } else { 0 };
        let x0 = x_in(cmd[0]);
        let mut mem = Memory::new(inj, x0);
        // dev: the rate-independent elements' offset y_h − x_line, held over a substep.
        let y0 = mem.follow(x0);
        let dev = std::cell::Cell::new(y0 - x0);
        let mut s = vec![0.0; ns];
        if mode.is_some() {
            s[0] = x0;
        }
        for k in 0..nc {
            s[ic + k] = y0;
        }
        let creep_out =
            |s: &[f64], yh: f64| yh + (0..nc).map(|k| gains[k] * s[ic + k]).sum::<f64>();
        if extra.is_some() {
            s[iq] = creep_out(&s, y0);
        }
        let out_of = |s: &[f64], yh: f64| {
            let y = creep_out(s, yh);
            match extra {
                Some((_, _, w)) => y + w * (s[iq] - y),
                None => y,
            }
        };
        let mut out = Vec::with_capacity(n);
        let mut line_x = x0;
        for i in 0..n {
            out.push(out_of(&s, line_x + dev.get()));
            for (dur, u) in pieces(cmd, i, dt_s, delay) {
                let target = x_in(u);
                if mode.is_none() {
                    line_x = target;
                    dev.set(mem.follow(target) - target);
                }
                if ns == 0 {
                    continue;
                }
                let mut rhs = |x: &[f64], d: &mut [f64]| {
                    let xl = match mode {
                        Some((w, z)) => {
                            d[0] = x[1];
                            d[1] = w * w * (target - x[0]) - 2.0 * z * w * x[1];
                            x[0]
                        }
                        None => target,
                    };
                    let yh = xl + dev.get();
                    let mut y = yh;
                    for k in 0..nc {
                        d[ic + k] = (yh - x[ic + k]) / taus[k];
                        y += gains[k] * x[ic + k];
                    }
                    if let Some((w, z, _)) = extra {
                        d[iq] = x[iq + 1];
                        d[iq + 1] = w * w * (y - x[iq]) - 2.0 * z * w * x[iq + 1];
                    }
                };
                let mut after = |x: &[f64]| {
                    if mode.is_some() {
                        dev.set(mem.follow(x[0]) - x[0]);
                    }
                };
                integrate(&mut s, dur, SUBSTEPS, &mut rhs, &mut after);
                if mode.is_some() {
                    line_x = s[0];
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quasi_static_line_reads_the_previous_command() {
        let l = Line {
            gain: 2.0,
            mode: None,
        };
        let x = l.run(&[1.0, 2.0, 3.0], 1e-3, &[]);
        assert_eq!(x, vec![2.0, 2.0, 4.0]);
    }

    #[test]
    fn held_step_through_the_mode_matches_the_closed_form() {
        let (f, z) = (50.0, 0.3);
        let l = Line {
            gain: 1.0,
            mode: Some((f, z)),
        };
        let mut u = vec![0.0; 40];
        u[1..].iter_mut().for_each(|v| *v = 1.0);
        let x = l.run(&u, 1e-3, &[]);
        let (w, wd) = (
            2.0 * std::f64::consts::PI * f,
            2.0 * std::f64::consts::PI * f * (1.0f64 - z * z).sqrt(),
        );
        for (i, xi) in x.iter().enumerate().skip(2) {
            let t = (i - 1) as f64 * 1e-3;
            let e = 1.0 - (-z * w * t).exp() * ((wd * t).cos() + z * w / wd * (wd * t).sin());
            assert!((xi - e).abs() < 1e-7, "sample {i}: {xi} vs {e}");
        }
    }
}
