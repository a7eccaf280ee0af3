//! The active nematic shell model of docs/model.md §1–4: parameters and their
//! defaults (§4), and the paper's finite-difference semi-discretisation
//! (`fd2`): the right-hand side of the equations of motion (§3) on the doubly
//! periodic grid, its discrete free energy and dissipation, diagnostics, and
//! initial conditions. Time stepping lives in the `solver` crate.

pub mod diagnostics;
pub mod fields;
pub mod grid;
pub mod initial;
pub mod modes;
pub mod params;
pub mod real;
pub mod rhs;
pub mod series;

pub use fields::{Field, Fields};
pub use grid::Grid;
pub use params::{ModelParams, Pressure};
pub use real::Real;
pub use rhs::{Coefficients, PairSink, Rhs, Sink, UpdateSink};
