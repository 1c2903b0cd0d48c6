//! Isotropic linear-elastic materials of the stages' monolithic flexure bodies.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::rules::Rule;

/// An isotropic material.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Young's modulus E [Pa].
    pub youngs_modulus: f64,
    /// Poisson's ratio ν [-].
    pub poisson_ratio: f64,
    /// Density ρ [kg/m³].
    pub density: f64,
    /// Yield strength σ_y [Pa].
    pub yield_strength: f64,
}

impl Material {
    /// AA7075-T651, the planar stage's plate (paper 000). Standard handbook values, as
    /// suggested in docs/papers.md §1(f): E 71.7 GPa, ν 0.33, ρ 2810 kg/m³, σ_y 503 MPa.
    pub const AA7075_T651: Material = Material {
        youngs_modulus: 71.7e9,
        poisson_ratio: 0.33,
        density: 2810.0,
        yield_strength: 503e6,
    };

    /// Shear modulus G = E / (2(1 + ν)) [Pa].
    pub fn shear_modulus(&self) -> f64 {
        self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))
    }

    /// Look a material up by its URDF/params name.
    pub fn by_name(name: &str) -> Option<Material> {
        match name {
            "AA7075-T651" => Some(Self::AA7075_T651),
            "BeCu-C17200" => Some(Self::BECU_C17200),
            _ => None,
        }
    }

    /// Check that every property is finite and physical; the error names the property.
    pub fn validate(&self) -> Result<(), MaterialError> {
        let checks = [
            ("youngs_modulus", self.youngs_modulus, Rule::Positive, "Pa"),
            (
                "poisson_ratio",
                self.poisson_ratio,
                Rule::from_below(0.0, 0.5),
                "",
            ),
            ("density", self.density, Rule::Positive, "kg/m³"),
            ("yield_strength", self.yield_strength, Rule::Positive, "Pa"),
        ];
        for (property, value, rule, unit) in checks {
            if !rule.holds(value) {
                return Err(MaterialError {
                    property,
                    value,
                    reason: rule.describe(unit),
                });
            }
        }
        Ok(())
    }
}

/// A material property that is not physical.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("material property {property} = {value} {reason}")]
pub struct MaterialError {
    /// The property (URDF attribute) name.
    pub property: &'static str,
    /// Its value.
    pub value: f64,
    /// The rule it breaks, with the unit.
    pub reason: String,
}

impl Material {
    /// Beryllium copper C17200 (paper 003's DFM beams). E = 130 GPa (handbook 128–131 GPa;
    /// docs/papers.md §4(f)), ν 0.30, ρ 8250 kg/m³; strength the paper's σ_ut = 500 MPa.
    pub const BECU_C17200: Material = Material {
        youngs_modulus: 130e9,
        poisson_ratio: 0.30,
        density: 8250.0,
        yield_strength: 500e6,
    };
}
