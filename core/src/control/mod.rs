//! Controllers: discrete PID with anti-windup (generic over the number of channels), the
//! output low-pass, and iterative learning control for repeated motion.

pub mod ilc;
pub mod ilc_lifted;
pub mod lowpass;
pub mod pid;
