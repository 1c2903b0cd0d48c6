//! Hidden effects as the truth simulators inject them, each where a lab meets it. These are
//! physical settings of the simulated hardware, not replay effects: a Coulomb force on the
//! moving mass, a relay plane in the stack, an amplifier that clips its current, an encoder
//! with coarser counts, and so on.

use super::preisach::Preisach;

/// One physically injected hidden effect.
#[derive(Debug, Clone)]
pub enum Injection {
    /// Preisach hysteresis in the stack, on its displacement.
    Preisach(Preisach),
    /// Kelvin–Voigt creep chain in the stack: τᵢżᵢ + zᵢ = x, displacement x + Σ gᵢzᵢ.
    Creep {
        /// Element time constants [s].
        taus_s: Vec<f64>,
        /// Element gains [-].
        gains: Vec<f64>,
    },
    /// Coulomb friction F·tanh(v/v_s) opposing the moving mass (guide, cable drag) [N], or
    /// on a quasi-static line (seal friction on a hydraulic leg) the deflection band ±F/k it
    /// leaves, as `band_m`.
    Coulomb {
        /// Friction force [N] (mass-carrying lines).
        force_n: f64,
        /// Velocity of the smooth sign [m/s].
        v_s: f64,
        /// Half-width of the stick band F/k of a quasi-static line [m].
        band_m: f64,
    },
    /// Flexure stiffening: a cubic spring force k₃x³ on a mass-carrying line [N/m³], or on a
    /// quasi-static line x + κx³/x_ref² = x_nominal.
    Stiffening {
        /// Cubic stiffness [N/m³].
        k3_n_per_m3: f64,
        /// Relative stiffening κ at x_ref [-].
        kappa: f64,
        /// Reference deflection [m].
        x_ref_m: f64,
    },
    /// Symmetric ± current limit of the bipolar VCM amplifier [A].
    CurrentLimit(f64),
    /// One-sided upper limit of a unipolar drive (stack voltage, servo stroke, relief valve)
    /// [cmd unit].
    UpperLimit(f64),
    /// Quantisation of the command by the output DAC, one step [cmd unit].
    DacStep(f64),
    /// Quantisation of the sensor (encoder count, conditioner step) [sensor unit].
    SensorStep(f64),
    /// Transport delay of the command [s].
    Delay(f64),
    /// Total damping ratio of the line's mode (extra damping in the mechanism) [-].
    Damping(f64),
    /// A mode of the mechanism on the line's output: y = x + w·(H x − x), H a second-order
    /// low-pass [Hz, -, -].
    Mode {
        /// Frequency [Hz].
        freq_hz: f64,
        /// Damping ratio [-].
        zeta: f64,
        /// Weight w [-].
        weight: f64,
    },
    /// Sensor scale error y(1 + g) [-].
    SensorGain(f64),
    /// Sensor zero offset [sensor unit].
    SensorOffset(f64),
    /// Thermal drift D(1 − e^{−t/τ}) of the sensor zero [sensor unit, s].
    Drift {
        /// Amplitude [sensor unit].
        amplitude: f64,
        /// Thermal time constant [s].
        tau_s: f64,
    },
}

/// The held command pieces of sample interval `i` ([t_i, t_{i+1})) with a transport delay:
/// (duration [s], command) — one piece, or two when the delayed command changes inside it.
/// Before the first sample the first command is held (the record starts at rest on it).
pub fn pieces(cmd: &[f64], i: usize, dt_s: f64, delay_s: f64) -> Vec<(f64, f64)> {
    let at = |k: i64| cmd[k.clamp(0, cmd.len() as i64 - 1) as usize];
    if !(delay_s > 0.0) {
        return vec![(dt_s, cmd[i])];
    }
    let whole = (delay_s / dt_s).floor();
    let frac = delay_s - whole * dt_s;
    let d = whole as i64;
    let i = i as i64;
    if frac <= 1e-12 * dt_s {
        return vec![(dt_s, at(i - d))];
    }
    vec![(frac, at(i - d - 1)), (dt_s - frac, at(i - d))]
}

/// The command as the DAC and the drive's one-sided limit leave it [cmd unit].
pub fn condition(u: f64, inj: &[Injection]) -> f64 {
    let mut v = u;
    for e in inj {
        match e {
            Injection::DacStep(q) if *q > 0.0 => v = (v / q).round() * q,
            Injection::UpperLimit(l) => v = v.min(*l),
            _ => {}
        }
    }
    v
}

/// The transport delay among `inj` [s] (0 when none).
pub fn delay_of(inj: &[Injection]) -> f64 {
    inj.iter()
        .find_map(|e| match e {
            Injection::Delay(d) => Some(*d),
            _ => None,
        })
        .unwrap_or(0.0)
}
