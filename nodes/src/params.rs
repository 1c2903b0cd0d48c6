//! Node parameters: params files + `-p` overrides → a typed core params struct, declared to
//! the ROS parameter services with live, validated updates.
//!
//! Nested params become dotted ROS names (`ppca.stiffness_n_per_m`), as rclcpp does.

use std::sync::{Arc, Mutex};

use ros2_client::ParameterValue;
use serde::de::DeserializeOwned;
use serde::Serialize;
use serde_yaml::{Mapping, Value};

use crate::ros_args::RosArgs;
use crate::NodeError;

/// A validation rule beyond the types: the message says which value and why.
pub type Validate<T> = fn(&T) -> Result<(), String>;

/// A rule a node adds at run time (it needs what the node built at start: the hardware
/// values of the params file, a loop model): checked on every live set after `Validate`.
pub type LiveRule<T> = Box<dyn Fn(&T) -> Result<(), String> + Send>;

/// The live rule of a stage's limits `l`: `check(l, file, new)` against the params file's
/// values `file` (each stage's `live_check` in `flexstage_core::limits`).
pub fn live_rule<T, L>(l: &L, file: &T, check: fn(&L, &T, &T) -> Result<(), String>) -> LiveRule<T>
where
    T: Clone + Send + 'static,
    L: Clone + Send + 'static,
{
    let (l, file) = (l.clone(), file.clone());
    Box::new(move |p: &T| check(&l, &file, p))
}

/// Live parameters shared between the parameter services and the node loop.
pub struct LiveParams<T> {
    mapping: Arc<Mutex<Mapping>>,
    current: Arc<Mutex<(T, u64)>>,
    validate: Validate<T>,
    rule: Arc<Mutex<Option<LiveRule<T>>>>,
    refused: Arc<Mutex<(u64, String)>>,
    node: String,
}

impl<T> Clone for LiveParams<T> {
    fn clone(&self) -> Self {
        LiveParams {
            mapping: self.mapping.clone(),
            current: self.current.clone(),
            validate: self.validate,
            rule: self.rule.clone(),
            refused: self.refused.clone(),
            node: self.node.clone(),
        }
    }
}

fn set_dotted(m: &mut Mapping, dotted: &str, v: Value) {
    let mut parts = dotted.splitn(2, '.');
    let head = parts.next().unwrap_or_default().to_string();
    match parts.next() {
        None => {
            m.insert(Value::String(head), v);
        }
        Some(rest) => {
            let e = m
                .entry(Value::String(head))
                .or_insert_with(|| Value::Mapping(Mapping::new()));
            if !e.is_mapping() {
                *e = Value::Mapping(Mapping::new());
            }
            set_dotted(e.as_mapping_mut().expect("mapping"), rest, v);
        }
    }
}

fn flatten(prefix: &str, v: &Value, out: &mut Vec<(String, ParameterValue)>) {
    match v {
        Value::Mapping(m) => {
            for (k, x) in m {
                let key = k.as_str().unwrap_or_default();
                let name = if prefix.is_empty() {
                    key.to_string()
                } else {
                    format!("{prefix}.{key}")
                };
                flatten(&name, x, out);
            }
        }
        Value::Bool(b) => out.push((prefix.into(), ParameterValue::Boolean(*b))),
        Value::Number(n) if n.is_i64() || n.is_u64() => out.push((
            prefix.into(),
            ParameterValue::Integer(n.as_i64().unwrap_or(i64::MAX)),
        )),
        Value::Number(n) => out.push((
            prefix.into(),
            ParameterValue::Double(n.as_f64().unwrap_or(f64::NAN)),
        )),
        Value::String(s) => out.push((prefix.into(), ParameterValue::String(s.clone()))),
        Value::Sequence(s) if s.iter().all(|x| x.is_number()) => out.push((
            prefix.into(),
            ParameterValue::DoubleArray(s.iter().filter_map(|x| x.as_f64()).collect()),
        )),
        // Lists of names (e.g. the wave's segment kinds) are live parameters too.
        Value::Sequence(s) if s.iter().all(|x| x.is_string()) => out.push((
            prefix.into(),
            ParameterValue::StringArray(
                s.iter()
                    .filter_map(|x| x.as_str().map(String::from))
                    .collect(),
            ),
        )),
        _ => {}
    }
}

fn to_yaml(v: &ParameterValue) -> Value {
    match v {
        ParameterValue::Boolean(b) => Value::Bool(*b),
        ParameterValue::Integer(i) => Value::Number((*i).into()),
        ParameterValue::Double(d) => serde_yaml::to_value(d).unwrap_or(Value::Null),
        ParameterValue::String(s) => Value::String(s.clone()),
        ParameterValue::DoubleArray(a) => serde_yaml::to_value(a).unwrap_or(Value::Null),
        ParameterValue::IntegerArray(a) => serde_yaml::to_value(a).unwrap_or(Value::Null),
        ParameterValue::BooleanArray(a) => serde_yaml::to_value(a).unwrap_or(Value::Null),
        ParameterValue::StringArray(a) => serde_yaml::to_value(a).unwrap_or(Value::Null),
        _ => Value::Null,
    }
}

impl<T: Serialize + DeserializeOwned + Clone + Send + 'static> LiveParams<T> {
    /// Load `node`'s parameters in namespace `ns`: every `--params-file` in order, then `-p`
    /// overrides; unknown keys, wrong types and rule violations fail naming file and key.
    pub fn load(
        node: &str,
        ns: &str,
        args: &RosArgs,
        validate: Validate<T>,
    ) -> Result<Self, NodeError> {
        let mut m = Mapping::new();
        for f in &args.params_files {
            let text = std::fs::read_to_string(f)
                .map_err(|e| NodeError::Params(format!("{f}: cannot read params file: {e}")))?;
            let sec = flexstage_core::params::node_section(&text, f, node, ns)
                .map_err(|e| NodeError::Params(e.to_string()))?;
            for (k, v) in sec {
                m.insert(k, v);
            }
            // Type-check this file's contribution on its own so the error names the file.
            flexstage_core::params::from_mapping::<T>(m.clone(), f, node)
                .map_err(|e| NodeError::Params(e.to_string()))?;
        }
        let known = Self::known_names(node);
        let launch = args
            .launch_params
            .iter()
            .filter(|(k, _)| known.as_ref().is_none_or(|n| n.contains(k)));
        for (k, v) in args.params.iter().chain(launch) {
            let val: Value = serde_yaml::from_str(v)
                .map_err(|e| NodeError::Params(format!("command line: -p {k}:={v}: {e}")))?;
            set_dotted(&mut m, k, val);
        }
        let t: T =
            flexstage_core::params::from_mapping(m.clone(), "command line / params files", node)
                .map_err(|e| NodeError::Params(e.to_string()))?;
        validate(&t).map_err(|e| {
            // Name where the values came from: the files, then the -p overrides.
            let mut from: Vec<String> = args.params_files.clone();
            if !args.params.is_empty() {
                from.push("-p overrides".into());
            }
            let from = if from.is_empty() {
                "defaults".to_string()
            } else {
                from.join(", ")
            };
            NodeError::Params(format!("{from}: node \"{node}\": {e}"))
        })?;
        // Keep the complete mapping (defaults included) so that any declared name can be set.
        let full = match serde_yaml::to_value(&t) {
            Ok(Value::Mapping(full)) => full,
            _ => m,
        };
        Ok(LiveParams {
            mapping: Arc::new(Mutex::new(full)),
            current: Arc::new(Mutex::new((t, 0))),
            validate,
            rule: Arc::new(Mutex::new(None)),
            refused: Arc::new(Mutex::new((0, String::new()))),
            node: node.into(),
        })
    }

    /// The dotted names of `T`'s parameters, from its defaults (None if `T` has no defaults;
    /// then every launcher override is applied and a foreign one fails naming the key).
    fn known_names(node: &str) -> Option<Vec<String>> {
        let t: T = flexstage_core::params::from_mapping(Mapping::new(), "defaults", node).ok()?;
        let mut out = Vec::new();
        flatten("", &serde_yaml::to_value(&t).ok()?, &mut out);
        Some(out.into_iter().map(|(k, _)| k).collect())
    }

    /// Current value and its version (incremented on every accepted set).
    pub fn get(&self) -> (T, u64) {
        self.current.lock().expect("params lock").clone()
    }

    /// All parameters as dotted ROS names and values.
    pub fn declared(&self) -> Vec<(String, ParameterValue)> {
        let mut out = Vec::new();
        flatten(
            "",
            &Value::Mapping(self.mapping.lock().expect("params lock").clone()),
            &mut out,
        );
        out
    }

    /// Check a set request; Err names the parameter and the reason.
    pub fn check(&self, name: &str, value: &ParameterValue) -> Result<T, String> {
        let r = self.check_uncounted(name, value);
        if let Err(e) = &r {
            let mut c = self.refused.lock().expect("params lock");
            c.0 += 1;
            c.1 = e.clone();
        }
        r
    }

    fn check_uncounted(&self, name: &str, value: &ParameterValue) -> Result<T, String> {
        let mut m = self.mapping.lock().expect("params lock").clone();
        set_dotted(&mut m, name, to_yaml(value));
        let t: T = flexstage_core::params::from_mapping(m, "parameter service", &self.node)
            .map_err(|e| e.to_string())?;
        (self.validate)(&t).map_err(|e| format!("{name}: {e}"))?;
        if let Some(rule) = self.rule.lock().expect("params lock").as_ref() {
            rule(&t).map_err(|e| format!("{name}: {e}"))?;
        }
        Ok(t)
    }

    /// Add the node's run-time rule (replacing any earlier one).
    pub fn set_rule(&self, rule: LiveRule<T>) {
        *self.rule.lock().expect("params lock") = Some(rule);
    }

    /// Set the live rule of a stage's limits `l` (its `live_check` against the start-up values
    /// `file`, [`live_rule`]) and give `l` back.
    pub fn limited<L>(&self, l: L, file: &T, check: fn(&L, &T, &T) -> Result<(), String>) -> L
    where
        L: Clone + Send + 'static,
    {
        self.set_rule(live_rule(&l, file, check));
        l
    }

    /// Live sets refused so far and the last reason.
    pub fn refused(&self) -> (u64, String) {
        self.refused.lock().expect("params lock").clone()
    }

    /// Apply a set request (after `check`).
    pub fn apply(&self, name: &str, value: &ParameterValue) -> Result<(), String> {
        let t = self.check_uncounted(name, value)?;
        set_dotted(
            &mut self.mapping.lock().expect("params lock"),
            name,
            to_yaml(value),
        );
        let mut c = self.current.lock().expect("params lock");
        c.0 = t;
        c.1 += 1;
        Ok(())
    }
}

/// Helpers for the stages' params-file tests.
#[cfg(test)]
pub(crate) mod test_util {
    use super::LiveParams;
    use crate::ros_args;
    use crate::NodeError;

    /// ROS arguments with one `--params-file`.
    pub fn with_file(f: &str) -> ros_args::RosArgs {
        ros_args::parse(&["--ros-args", "--params-file", f]).unwrap()
    }

    /// The error of a load that must fail.
    pub fn load_err<T>(r: Result<LiveParams<T>, NodeError>) -> String {
        match r {
            Ok(_) => panic!("loaded"),
            Err(e) => e.to_string(),
        }
    }
}
