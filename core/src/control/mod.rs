//! Controllers: discrete PID with anti-windup (generic over the number of channels), the
//! biquads they use (output low-pass, servo notches, sensor low-pass), and iterative learning
//! control for repeated motion.

pub mod biquad;
pub mod filter_error;
pub mod ilc;
pub mod ilc_lifted;
pub mod lowpass;
pub mod pid;
pub mod servo_filter;
