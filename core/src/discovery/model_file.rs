//! A discovery params file: the [`ReplayModel`] under its `discovery_model:` key, read, checked
//! whole and written back. The whole check needs the closed-loop block's rules and the
//! replay's resolution of every effect's component, which the model type itself does not
//! import (they import it).

use serde::{Deserialize, Serialize};

use super::model::ReplayModel;
use super::DiscoveryError;

/// Top-level key of a discovery params file.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ParamsFile {
    discovery_model: ReplayModel,
}

impl ReplayModel {
    /// Checks the model whole: its fields ([`ReplayModel::validate_fields`]), its closed-loop
    /// block against it, and that the replay resolves every effect's component with a
    /// regular Jacobian.
    pub fn validate(&self) -> Result<(), DiscoveryError> {
        self.validate_fields()?;
        if let Some(cl) = &self.closed_loop {
            cl.validate(self)?;
        }
        if super::simulate::Compiled::new(self, &self.effects).is_none() {
            return Err(DiscoveryError::Model {
                model: self.id.clone(),
                what: "jacobian is singular or an effect names an unknown component".into(),
            });
        }
        Ok(())
    }

    /// Reads a discovery params file (`discovery_model:` top-level key); `source_name` names
    /// the file in errors.
    pub fn from_yaml(text: &str, source_name: &str) -> Result<Self, DiscoveryError> {
        let de = serde_yaml::Deserializer::from_str(text);
        let f: ParamsFile =
            serde_path_to_error::deserialize(de).map_err(|e| DiscoveryError::Params {
                source_name: source_name.into(),
                message: format!("{}: {}", e.path(), e.inner()),
            })?;
        f.discovery_model.validate()?;
        Ok(f.discovery_model)
    }

    /// The params file text of this model (with its effects).
    pub fn to_yaml(&self) -> String {
        serde_yaml::to_string(&ParamsFile {
            discovery_model: self.clone(),
        })
        .unwrap_or_default()
    }
}
