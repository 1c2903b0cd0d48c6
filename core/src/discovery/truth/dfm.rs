//! The DFM (paper 003) in continuous time: GUI volts (or, for the node suite's `vcm`, the coil
//! current) → DAC → LCAM current amplifier with its output resistance (back-EMF damping) and
//! ± current limit → VCM force on the motion head → the mechanics → the 0.5 µm encoder. The
//! mechanics are the URDF's full two-mass chain (M, K and the modal damping of `DfmModel`);
//! the replay has its primary mode and the secondary one as an added mode in series, which
//! matches the modal sum at DC and at high frequency only.
//! A mode of the frame carrying the encoder ([`Injection::Mode`]) is the hidden "resonance".
//! Integrated by RK4 in substeps; forces of the hidden effects (Coulomb
//! friction of a guide or cable, cubic flexure stiffening, extra damping) act on the head.

use super::inject::{condition, delay_of, pieces, Injection};
use super::rk4::integrate;
use crate::stages::dfm_1dof::vcm::VcmChain;
use crate::stages::dfm_1dof::DfmSetup;

/// RK4 substeps per held piece (50 µs at 1 kHz: ω·h < 0.1 for the secondary mode).
const SUBSTEPS: usize = 20;

/// The DFM truth simulator.
#[derive(Debug, Clone)]
pub struct Dfm {
    /// [m_s, m_p] [kg].
    masses: [f64; 2],
    /// [k₁, k₂] [N/m].
    springs: [f64; 2],
    /// Modal mechanical damping of the two-mass chain [N·s/m].
    c2: [[f64; 2]; 2],
    /// Static stiffness at the head [N/m].
    pub k: f64,
    /// Effective mass of the primary mode [kg].
    pub m_eff: f64,
    /// Mechanical damping of the primary mode alone [N·s/m].
    c1: f64,
    /// The drive chain.
    pub chain: VcmChain,
    /// Commands are coil current [A] (the node suite's `vcm`), not GUI volts.
    pub current_cmd: bool,
}

impl Dfm {
    /// From the loaded stage (the same URDF and params the nominal model reads).
    pub fn new(setup: &DfmSetup, current_cmd: bool) -> Result<Self, String> {
        let m = &setup.model;
        let zeta = setup.params.stage_sim.mechanical_damping_ratio;
        let c = m.mechanical_damping(zeta).map_err(|e| e.to_string())?;
        let k = m.static_stiffness();
        let w1 = m.modes().map_err(|e| e.to_string())?;
        let w1 = w1.omega.iter().copied().fold(f64::INFINITY, f64::min);
        let m_eff = k / (w1 * w1);
        Ok(Dfm {
            masses: [m.secondary_mass, m.head_mass],
            springs: [m.outer.stiffness(), m.inner.stiffness()],
            c2: [[c[(0, 0)], c[(0, 1)]], [c[(1, 0)], c[(1, 1)]]],
            k,
            m_eff,
            c1: 2.0 * zeta * (k * m_eff).sqrt(),
            chain: setup.chain(),
            current_cmd,
        })
    }

    /// Damping ratio of the driven primary mode, mechanical plus back-EMF [-].
    pub fn primary_zeta(&self) -> f64 {
        (self.c1 + self.chain.electrical_damping()) / (2.0 * (self.k * self.m_eff).sqrt())
    }

    /// Current demand of the amplifier for a command [A]: through the drive's DAC (range and
    /// code step, [`crate::stages::dfm_1dof::VcmChain::dac`], as the stage's own simulator and
    /// the node suite's vcm_driver have it); a coil-current command is what the DAC is set to.
    fn demand(&self, u: f64) -> f64 {
        let c = &self.chain;
        let gui = if self.current_cmd {
            u / (c.amplifier_gain * c.dac_gain)
        } else {
            u
        };
        c.dac(gui) * c.amplifier_gain
    }

    /// The same without the code step (the static gain is that of the continuous chain).
    fn demand_continuous(&self, u: f64) -> f64 {
        let c = &self.chain;
        if self.current_cmd {
            u
        } else {
            (u * c.dac_gain).clamp(-c.dac_range, c.dac_range) * c.amplifier_gain
        }
    }

    /// Static head displacement per command unit [m per cmd unit].
    pub fn gain(&self) -> f64 {
        self.chain.force_constant * self.demand_continuous(1.0) / self.k
    }

    /// True head position at each sample instant [m]; sample i reflects commands 0..i−1; the
    /// stage starts at rest at the static deflection of cmd[0].
    pub fn run(&self, cmd: &[f64], dt_s: f64, inj: &[Injection]) -> Vec<f64> {
        let n = cmd.len();
        if n == 0 {
            return vec![];
        }
        let delay = delay_of(inj);
        let c = &self.chain;
        let i_lim = inj
            .iter()
            .find_map(|e| match e {
                Injection::CurrentLimit(l) => Some(*l),
                _ => None,
            })
            .unwrap_or(c.current_limit);
        let (mut f_c, mut v_s, mut k3, mut zeta_total) = (0.0, 1.0, 0.0, None);
        for e in inj {
            match e {
                Injection::Coulomb {
                    force_n, v_s: v, ..
                } => (f_c, v_s) = (*force_n, *v),
                Injection::Stiffening { k3_n_per_m3, .. } => k3 = *k3_n_per_m3,
                Injection::Damping(z) => zeta_total = Some(*z),
                _ => {}
            }
        }
        let c_e = c.electrical_damping();
        // Extra damping on the head brings the primary mode's total ratio to `zeta_total`.
        let c_extra = zeta_total.map_or(0.0, |z| {
            2.0 * z * (self.k * self.m_eff).sqrt() - self.c1 - c_e
        });
        let [ms, mp] = self.masses;
        let [k1, k2] = self.springs;
        let cc = self.c2;
        let k = self.k;
        let head_force = |x: f64, v: f64, demand: f64| {
            let i = (demand - c.back_emf_constant * v / c.output_resistance).clamp(-i_lim, i_lim);
            c.force_constant * i - f_c * (v / v_s).tanh() - k3 * x * x * x - c_extra * v
        };
        // A mode of the frame the encoder is mounted on, driven by the head: q̈ = ω²(x_p − q)
        // − 2ζωq̇, read as x_p + w(q − x_p).
        let frame = inj.iter().find_map(|e| match e {
            Injection::Mode {
                freq_hz,
                zeta,
                weight,
            } => Some((2.0 * std::f64::consts::PI * freq_hz, *zeta, *weight)),
            _ => None,
        });
        // State: the two masses [x_s, x_p, v_s, v_p], then the frame [q, q̇].
        let f0 = c.force_constant * self.demand(condition(cmd[0], inj)).clamp(-i_lim, i_lim);
        let mut s: Vec<f64> = vec![f0 / k1, f0 / k, 0.0, 0.0];
        let (ip, iq) = (1, s.len());
        // With stiffening the rest position solves k x + k₃x³ = F (Newton).
        if k3 != 0.0 {
            let mut x = f0 / k;
            for _ in 0..50 {
                x -= (k * x + k3 * x * x * x - f0) / (k + 3.0 * k3 * x * x);
            }
            s[ip] = x;
            s[0] = x * k2 / (k1 + k2);
        }
        if frame.is_some() {
            s.extend([s[ip], 0.0]);
        }
        let read = |s: &[f64]| match frame {
            Some((_, _, w)) => s[ip] + w * (s[iq] - s[ip]),
            None => s[ip],
        };
        let mut out = Vec::with_capacity(n);
        for i in 0..n {
            out.push(read(&s));
            for (dur, u) in pieces(cmd, i, dt_s, delay) {
                let demand = self.demand(condition(u, inj));
                let mut rhs = |x: &[f64], d: &mut [f64]| {
                    let fh = head_force(x[1], x[3], demand);
                    let fs = -(k1 + k2) * x[0] + k2 * x[1] - cc[0][0] * x[2] - cc[0][1] * x[3];
                    let fp = k2 * x[0] - k2 * x[1] - cc[1][0] * x[2] - cc[1][1] * x[3] + fh;
                    d[0] = x[2];
                    d[1] = x[3];
                    d[2] = fs / ms;
                    d[3] = fp / mp;
                    if let Some((w, z, _)) = frame {
                        d[iq] = x[iq + 1];
                        d[iq + 1] = w * w * (x[ip] - x[iq]) - 2.0 * z * w * x[iq + 1];
                    }
                };
                integrate(&mut s, dur, SUBSTEPS, &mut rhs, &mut |_| {});
            }
        }
        out
    }
}
