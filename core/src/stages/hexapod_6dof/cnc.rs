//! `cnc_coarse_axis`: the XYZ feed of the milling centre (the coarse feed of paper 002 Sec. 7)
//! following a programmed path, with the cumulative and cyclic errors the fine stage is meant
//! to compensate.
//!
//! Coordinates: the tool centre relative to the workpiece, as the part program states it; an
//! axis error e = actual − programmed in the same coordinates. Error model, per axis:
//!
//! 1. servo lag — a position loop of gain K_v with velocity feedforward f: the motor obeys
//!    ẋ = K_v·(c − x) + f·ċ for the (linearly interpolated) command c, exact per step;
//!    following error (1 − f)·v/K_v. Unequal K_v on X and Y turn a circle into a 45° ellipse
//!    (the classic contouring error);
//! 2. backlash — lost motion b between motor and table at each reversal: the table is the
//!    motor position through a play of half-width b/2 ([`crate::hysteresis`]'s play operator);
//! 3. ball-screw pitch error at the table position x — cumulative ε·x and cyclic
//!    A·sin(2πx/lead + φ);
//! 4. quadrant glitch — stick-slip after a reversal: −s·G·(τ/T)·e^{1−τ/T}, τ the time since
//!    the reversal, s the new direction (the table lags into its new direction, peak G at T);
//! 5. non-repeatable error — an Ornstein–Uhlenbeck process per axis (vibration, thermal):
//!    what no map of the machine can predict.
//!
//! Measurement: linear scales read the table (resolution, white noise); the error they give
//! reaches the fine stage's controller after a latency (a delay line of whole steps). The
//! simulator also returns the true error, for the cut profile and checks.

use std::collections::VecDeque;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use super::params::CncParams;
use super::HexapodError;
use crate::hysteresis::PrandtlIshlinskii;
use crate::rules::Section;
use crate::trajectory::ellipse::ProgrammedPath;

/// Time after a reversal beyond which the glitch is dropped, in glitch times [-].
const GLITCH_SPAN: f64 = 12.0;

/// One step of the coarse axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoarseSample {
    /// Time since the program started [s].
    pub t_s: f64,
    /// Programmed position [m].
    pub programmed: [f64; 3],
    /// Actual position [m].
    pub actual: [f64; 3],
    /// True error actual − programmed [m].
    pub error: [f64; 3],
    /// Error as the scales measured it, `latency` old [m].
    pub measured_error: [f64; 3],
}

/// The coarse axis with its state.
#[derive(Debug, Clone)]
pub struct CncCoarseAxis {
    path: ProgrammedPath,
    p: CncParams,
    dt_s: f64,
    k: u64,
    command: [f64; 3],
    motor: [f64; 3],
    play: Vec<PrandtlIshlinskii>,
    play_start: [f64; 3],
    start: [f64; 3],
    direction: [f64; 3],
    reversal: [Option<(f64, f64)>; 3],
    nonrep: [f64; 3],
    nr_phi: f64,
    nr_sigma: f64,
    rng: ChaCha8Rng,
    delay: VecDeque<[f64; 3]>,
    latency_steps: usize,
}

impl CncCoarseAxis {
    /// The axis at rest at the path's start, stepped every `dt_s` [s]; noise from `p.seed`
    /// combined with `stream` (a second pass over the same program is `stream + 1`).
    pub fn new(
        path: ProgrammedPath,
        p: &CncParams,
        dt_s: f64,
        stream: u64,
    ) -> Result<Self, HexapodError> {
        let start = path.position(0.0);
        let mut play = Vec::with_capacity(3);
        let mut play_start = [0.0; 3];
        for a in 0..3 {
            let mut op =
                PrandtlIshlinskii::new(vec![0.5 * p.backlash_m[a]], vec![1.0]).map_err(|e| {
                    Section::new("cnc_coarse_axis", "cnc_coarse_axis").bad(
                        "backlash_m",
                        format!("{:?}", p.backlash_m),
                        e.to_string(),
                    )
                })?;
            play_start[a] = op.output(start[a]);
            play.push(op);
        }
        let nr_phi = (-dt_s / p.non_repeatable_tau_s).exp();
        Ok(CncCoarseAxis {
            latency_steps: (p.latency_s / dt_s).round() as usize,
            path,
            dt_s,
            k: 0,
            command: start,
            motor: start,
            play,
            play_start,
            start,
            direction: [0.0; 3],
            reversal: [None; 3],
            nonrep: [0.0; 3],
            nr_phi,
            nr_sigma: p.non_repeatable_rms_m * (1.0 - nr_phi * nr_phi).sqrt(),
            rng: ChaCha8Rng::seed_from_u64(
                p.seed
                    .wrapping_mul(0x2545_F491_4F6C_DD1D)
                    .wrapping_add(stream),
            ),
            delay: VecDeque::new(),
            p: p.clone(),
        })
    }

    /// The programmed path.
    pub fn path(&self) -> &ProgrammedPath {
        &self.path
    }

    /// Advance one step.
    pub fn step(&mut self) -> CoarseSample {
        self.k += 1;
        let t = self.k as f64 * self.dt_s;
        let next = self.path.position(t);
        let mut actual = [0.0; 3];
        for a in 0..3 {
            // Servo: exact response of ẋ = K_v(c − x) + f·ċ to the command ramp over the step.
            let kv = self.p.kv_per_s[a];
            let v = (next[a] - self.command[a]) / self.dt_s;
            let lag = (1.0 - self.p.velocity_feedforward) * v / kv;
            let decay = (-kv * self.dt_s).exp();
            self.motor[a] = next[a] - lag + (self.motor[a] - self.command[a] + lag) * decay;
            self.command[a] = next[a];
            // Reversals of the commanded motion start a glitch.
            let s = if v > 1e-12 {
                1.0
            } else if v < -1e-12 {
                -1.0
            } else {
                0.0
            };
            if s != 0.0 {
                if self.direction[a] != 0.0 && s != self.direction[a] {
                    self.reversal[a] = Some((t, s));
                }
                self.direction[a] = s;
            }
            let table = self.start[a] + self.play[a].output(self.motor[a]) - self.play_start[a];
            let x = table - self.start[a];
            let pitch = self.p.pitch_cumulative[a] * x
                + self.p.cyclic_amplitude_m[a]
                    * ((2.0 * std::f64::consts::PI * table / self.p.screw_lead_m[a]
                        + self.p.cyclic_phase_rad[a])
                        .sin()
                        - (2.0 * std::f64::consts::PI * self.start[a] / self.p.screw_lead_m[a]
                            + self.p.cyclic_phase_rad[a])
                            .sin());
            let glitch = match self.reversal[a] {
                Some((tr, s)) => {
                    let tau = (t - tr) / self.p.glitch_time_s[a];
                    if tau > GLITCH_SPAN {
                        self.reversal[a] = None;
                        0.0
                    } else {
                        -s * self.p.glitch_amplitude_m[a] * tau * (1.0 - tau).exp()
                    }
                }
                None => 0.0,
            };
            let w: f64 = self.rng.sample(StandardNormal);
            self.nonrep[a] = self.nr_phi * self.nonrep[a] + self.nr_sigma * w;
            actual[a] = table + pitch + glitch + self.nonrep[a];
        }
        let error: [f64; 3] = std::array::from_fn(|a| actual[a] - next[a]);
        let measured: [f64; 3] = std::array::from_fn(|a| {
            let n: f64 = self.rng.sample(StandardNormal);
            let reading = actual[a] + self.p.scale_noise_rms_m * n;
            let q = self.p.scale_resolution_m;
            let reading = if q > 0.0 {
                (reading / q).round() * q
            } else {
                reading
            };
            reading - next[a]
        });
        self.delay.push_back(measured);
        let measured_error = if self.delay.len() > self.latency_steps {
            self.delay.pop_front().unwrap_or(measured)
        } else {
            *self.delay.front().unwrap_or(&measured)
        };
        CoarseSample {
            t_s: t,
            programmed: next,
            actual,
            error,
            measured_error,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quiet() -> CncParams {
        CncParams {
            pitch_cumulative: [0.0; 3],
            cyclic_amplitude_m: [0.0; 3],
            backlash_m: [0.0; 3],
            glitch_amplitude_m: [0.0; 3],
            non_repeatable_rms_m: 0.0,
            scale_noise_rms_m: 0.0,
            scale_resolution_m: 0.0,
            latency_s: 0.0,
            kv_per_s: [1e6; 3],
            velocity_feedforward: 0.0,
            ..CncParams::default()
        }
    }

    fn line(feed: f64) -> ProgrammedPath {
        ProgrammedPath::new(
            vec![crate::trajectory::ellipse::PathSegment::Line {
                from: [0.0, 0.0, 0.0],
                to: [0.05, 0.0, 0.0],
            }],
            feed,
        )
        .unwrap()
    }

    #[test]
    fn servo_lag_is_v_over_kv_and_pitch_error_is_cumulative_plus_cyclic() {
        let mut p = quiet();
        p.kv_per_s = [25.0, 30.0, 30.0];
        let f = 2e-3;
        let mut c = CncCoarseAxis::new(line(f), &p, 1e-3, 0).unwrap();
        let mut s = c.step();
        for _ in 0..2000 {
            s = c.step();
        }
        assert!((s.error[0] + f / 25.0).abs() < 1e-12, "{:?}", s.error);
        let mut p = quiet();
        p.pitch_cumulative = [10e-6, 0.0, 0.0];
        p.cyclic_amplitude_m = [1e-6, 0.0, 0.0];
        p.cyclic_phase_rad = [0.0; 3];
        let mut c = CncCoarseAxis::new(line(f), &p, 1e-3, 0).unwrap();
        for _ in 0..5000 {
            s = c.step();
        }
        let x = s.programmed[0] + 0.0;
        let expect = 10e-6 * x + 1e-6 * (2.0 * std::f64::consts::PI * x / 5e-3).sin();
        // Lag of the 10⁶/s loop: f/K_v = 2 nm.
        assert!(
            (s.error[0] - expect).abs() < 3e-9,
            "{} vs {expect}",
            s.error[0]
        );
    }

    #[test]
    fn backlash_shows_at_a_reversal_and_the_glitch_peaks_after_it() {
        let mut p = quiet();
        p.backlash_m = [4e-6, 0.0, 0.0];
        let path = ProgrammedPath::new(
            vec![
                crate::trajectory::ellipse::PathSegment::Line {
                    from: [0.0; 3],
                    to: [1e-3, 0.0, 0.0],
                },
                crate::trajectory::ellipse::PathSegment::Line {
                    from: [1e-3, 0.0, 0.0],
                    to: [0.0; 3],
                },
            ],
            1e-3,
        )
        .unwrap();
        let mut c = CncCoarseAxis::new(path.clone(), &p, 1e-3, 0).unwrap();
        let mut errs = vec![];
        for _ in 0..2000 {
            errs.push(c.step().error[0]);
        }
        // The play starts centred: moving + the table is b/2 behind (error −2 µm); after the
        // reversal it is b/2 behind the other way (+2 µm): a 4 µm jump of the error.
        assert!(
            (errs[900] + 2e-6).abs() < 2e-9 && (errs[1900] - 2e-6).abs() < 2e-9,
            "{} {}",
            errs[900],
            errs[1900]
        );
        let mut p = quiet();
        p.glitch_amplitude_m = [3e-6, 0.0, 0.0];
        p.glitch_time_s = [0.1, 0.1, 0.1];
        let mut c = CncCoarseAxis::new(path, &p, 1e-3, 0).unwrap();
        let e: Vec<f64> = (0..2000).map(|_| c.step().error[0]).collect();
        // Reversal at t = 1 s, new direction −: the table lags, error +3 µm at 1.1 s.
        let (k, peak) = e
            .iter()
            .enumerate()
            .fold((0, 0.0), |a, (k, &v)| if v > a.1 { (k, v) } else { a });
        assert!(
            (peak - 3e-6).abs() < 1e-8 && (k as f64 - 1100.0).abs() <= 2.0,
            "{k} {peak}"
        );
    }

    #[test]
    fn measured_error_is_delayed_and_quantised() {
        let mut p = quiet();
        p.kv_per_s = [20.0; 3];
        p.latency_s = 4e-3;
        p.scale_resolution_m = 0.1e-6;
        let mut c = CncCoarseAxis::new(line(2e-3), &p, 1e-3, 0).unwrap();
        let s: Vec<CoarseSample> = (0..100).map(|_| c.step()).collect();
        for k in 10..100 {
            // The error of four steps earlier, quantised to the scale's 0.1 µm.
            let late = s[k].measured_error[0];
            let truth = s[k - 4].error[0];
            assert!((late - truth).abs() <= 0.05e-6 + 1e-12, "k {k}");
        }
    }
}
