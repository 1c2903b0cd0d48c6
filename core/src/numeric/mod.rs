//! Numerical methods shared by several models and fits.

pub mod levenberg_marquardt;
