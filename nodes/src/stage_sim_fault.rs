//! A stage simulator's live fault case: only its fault-case factors (`apa_wiring`,
//! `valve_wiring`: a miswired actuator put in or taken out while the node set runs) take
//! effect live. The plant is built from every other value at start, so a live change of any
//! other is refused, rather than accepted and silently ignored.

use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::params::LiveParams;

/// Follows the fault-case field of a stage_sim's live parameters.
pub struct LiveFault<T> {
    params: LiveParams<T>,
    version: u64,
}

impl<T> LiveFault<T>
where
    T: Serialize + DeserializeOwned + Clone + PartialEq + Send + 'static,
{
    /// Refuse every live set of `params` but one of the field `name`; `copy(to, from)` copies
    /// that field from `from` into `to`.
    pub fn new(params: &LiveParams<T>, name: &'static str, copy: fn(&mut T, &T)) -> Self {
        let (file, version) = params.get();
        params.set_rule(Box::new(move |q: &T| {
            let mut rest = q.clone();
            copy(&mut rest, &file);
            match rest == file {
                true => Ok(()),
                false => Err(format!(
                    "only {name} may be set live: the simulated plant is built from the other values at start"
                )),
            }
        }));
        LiveFault {
            params: params.clone(),
            version,
        }
    }

    /// The parameters, when a live set was accepted since the last call.
    pub fn changed(&mut self) -> Option<T> {
        let (p, v) = self.params.get();
        (v != self.version).then(|| {
            self.version = v;
            p
        })
    }
}
