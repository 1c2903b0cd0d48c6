//! The test stage under the stage contract ([`crate::stages::contract`]).

use super::plant::FlexurePlant;
use super::{FlexureError, FlexureSetup, STAGE_ID};
pub use super::{PARAMS, URDF};
use crate::reproduce::Row;
use crate::stages::contract::{
    check, whole_steps, Plant, PlantError, Sample, Stage, StageDescriptor, StageError,
};

/// The test stage.
#[derive(Debug, Clone, Copy)]
pub struct Flexure1dof;

/// The descriptor of [`Flexure1dof`].
pub const DESCRIPTOR: StageDescriptor = StageDescriptor {
    id: STAGE_ID,
    title: "Test stage of the stage contract: one carriage on a leaf parallelogram",
    urdf: URDF,
    params: PARAMS,
    check: check::<Flexure1dof>,
    tables: |_circles| tables().map_err(|e| StageError::new(STAGE_ID, e)),
};

impl Stage for Flexure1dof {
    type Setup = FlexureSetup;
    type Plant = FlexurePlant;
    type Error = FlexureError;
    const DESCRIPTOR: StageDescriptor = DESCRIPTOR;

    fn load(u: &str, un: &str, p: &str, pn: &str) -> Result<FlexureSetup, FlexureError> {
        FlexureSetup::load(u, un, p, pn)
    }

    fn plant(setup: &FlexureSetup, _seed: u64) -> Result<FlexurePlant, FlexureError> {
        FlexurePlant::new(setup)
    }
}

impl Plant for FlexurePlant {
    /// Force on the carriage [N].
    type Input = f64;
    /// Carriage position [m] (a noiseless sensor).
    type Measured = f64;
    /// Carriage position [m] and velocity [m/s].
    type Truth = (f64, f64);
    type Error = FlexureError;

    fn fixed_step(&self) -> f64 {
        self.dt()
    }

    fn step(
        &mut self,
        dt: f64,
        force: &f64,
    ) -> Result<Sample<f64, (f64, f64)>, PlantError<FlexureError>> {
        for _ in 0..whole_steps(STAGE_ID, dt, self.dt())? {
            self.step_force(*force);
        }
        let truth = self.state();
        Ok(Sample {
            measured: truth.0,
            truth,
        })
    }
}

/// Damped frequency of the free response after a 1 ms force pulse, from its upward zero
/// crossings over 2 s, through the contract's `step` [Hz].
pub fn free_decay_frequency_hz(setup: &FlexureSetup) -> Result<f64, PlantError<FlexureError>> {
    let mut p = Flexure1dof::plant(setup, 0)?;
    let dt = 10.0 * p.fixed_step();
    let mut crossings = Vec::new();
    let mut last = p.step(1e-3, &1.0)?.measured;
    let mut t = 1e-3;
    while t < 2.0 {
        let x = p.step(dt, &0.0)?.measured;
        t += dt;
        if last < 0.0 && x >= 0.0 {
            crossings.push(t - dt * x / (x - last));
        }
        last = x;
    }
    match (crossings.first(), crossings.last()) {
        (Some(a), Some(b)) if crossings.len() >= 2 => Ok((crossings.len() - 1) as f64 / (b - a)),
        _ => Err(PlantError::Stage(FlexureError::Invalid {
            place: STAGE_ID.into(),
            message: "the free response did not oscillate".into(),
        })),
    }
}

/// The test stage's one table: the damped frequency, formula against simulation.
pub fn tables() -> Result<Vec<Row>, PlantError<FlexureError>> {
    let s = Flexure1dof::embedded()?;
    let calc = s.natural_frequency_hz() * (1.0 - s.sim.damping_ratio.powi(2)).sqrt();
    Ok(vec![Row::new(
        "Test",
        "f_d (damped natural frequency)",
        "Hz",
        [Some(calc), None, None],
        Some(free_decay_frequency_hz(&s)?),
        "simulated free decay",
    )])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stages::{by_id, STAGES};

    #[test]
    fn the_test_stage_is_enumerated_loads_and_reproduces_its_formula() {
        let d = by_id(STAGE_ID).expect("enumerated");
        assert_eq!(STAGES.len(), 5);
        (d.check)().unwrap();
        let s = Flexure1dof::embedded().unwrap();
        // 2·12·130 GPa·(0.02·0.0005³/12)/0.08³ = 1269.5 N/m; f1 = √(k/0.5 kg)/2π = 8.02 Hz.
        assert!(
            (s.stiffness_n_per_m - 1269.5).abs() < 0.1,
            "{}",
            s.stiffness_n_per_m
        );
        assert!((s.natural_frequency_hz() - 8.020).abs() < 1e-3);
        let rows = (d.tables)(false).unwrap();
        let dev = rows[0].deviation().unwrap();
        assert!(dev.abs() < 1e-3, "{rows:?}");
    }

    #[test]
    fn a_held_force_settles_at_f_over_k_and_a_bad_step_is_refused() {
        let s = Flexure1dof::embedded().unwrap();
        let mut p = Flexure1dof::plant(&s, 0).unwrap();
        let x = p.step(20.0, &0.1).unwrap();
        assert!((x.measured - 0.1 / s.stiffness_n_per_m).abs() < 1e-3 * 0.1 / s.stiffness_n_per_m);
        for bad in [0.0, -1e-4, 1.5e-4, f64::NAN] {
            let e = p.step(bad, &0.0).unwrap_err();
            assert!(
                matches!(
                    e,
                    PlantError::Step {
                        stage: STAGE_ID,
                        ..
                    }
                ),
                "{e}"
            );
        }
    }

    #[test]
    fn a_bad_value_names_its_file() {
        let p = PARAMS
            .text
            .replace("damping_ratio: 0.02", "damping_ratio: 1.5");
        let e = Flexure1dof::load(URDF.text, URDF.path, &p, "params/x.yaml").unwrap_err();
        assert!(e.to_string().contains("params/x.yaml"), "{e}");
        let u = URDF
            .text
            .replace("thickness=\"0.0005\"", "thickness=\"-1\"");
        let e = Flexure1dof::load(&u, "urdf/x.urdf", PARAMS.text, PARAMS.path).unwrap_err();
        assert!(e.to_string().contains("urdf/x.urdf"), "{e}");
    }
}
