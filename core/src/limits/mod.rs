//! Limits a stage cannot leave, whatever its input: set-points checked for reachability against
//! the actuator strokes, gains checked against the loop's stability margin, per-axis soft
//! limits and slew-rate limits, a divergence guard and the on-target status. Pure functions and
//! small state machines; the node shells call them on every set-point, parameter and period.

pub mod dfm;
pub mod dfm_loop;
pub mod divergence;
pub mod hexapod;
pub mod hexapod_loop;
pub mod hexapod_margin;
pub mod hexapod_reach;
pub mod motion;
pub mod on_target;
pub mod planar;
pub mod planar_loop;
pub mod reach;
pub mod sampled_loop;
pub mod saturation;
pub mod setpoint;
pub mod settings;
pub mod slew;
pub mod soft;
pub mod stability;
pub mod state_feedback;
pub mod state_space;
pub mod tripod;
pub mod tripod_loop;
pub mod tripod_reach;
