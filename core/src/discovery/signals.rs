//! What the replay takes and gives: the recorded inputs on the model's actuator order and the
//! simulated channels. Plain data, apart from the simulator ([`super::simulate`]) so that the
//! closed-loop axis replay, which the simulator calls, can use them without importing it.

/// The recorded inputs on the model's actuator order.
#[derive(Debug, Clone, PartialEq)]
pub struct Signals {
    /// Sample times [s].
    pub time: Vec<f64>,
    /// Mean sample interval [s].
    pub dt_s: f64,
    /// Commands per actuator [SI cmd unit].
    pub cmd: Vec<Vec<f64>>,
}

/// Simulated channels.
#[derive(Debug, Clone, PartialEq)]
pub struct Sim {
    /// Per sensor [sensor unit].
    pub meas: Vec<Vec<f64>>,
    /// Per actuator, the displacement before the DLM (what an SGS reads) [m].
    pub actuator: Vec<Vec<f64>>,
}
