//! The active nematic shell model of MODEL.md §1–4: parameters and their
//! defaults (§4). The equations of motion arrive with the nonlinear solver.

pub mod params;

pub use params::{ModelParams, Pressure};
