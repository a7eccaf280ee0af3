//! Analysis of simulation runs: pure functions of the
//! arrays a run file holds — fields `[nz, ns]` in row-major order with `z`
//! along rows, series sampled at the series times, kymograph lines along
//! `z` and `s`, and the director's long waves at every series row — that
//! turn a run into the quantities the paper's panels show. Each is tested on
//! synthetic fields with a known answer (`tests/synthetic.rs`).
//!
//! Angle conventions follow docs/model.md: the director angle with the cylinder
//! axis is `ψ = ½ atan2(q2, q1)` (§1), a wavevector `(α, n/R)` has angle
//! `φ = atan(n/(αR))` (§5), both defined modulo π.

pub mod classify;
pub mod colour_vision;
pub mod director_waves;
pub mod fft;
pub mod growth;
pub mod kymograph;
pub mod local;
pub mod orientation;
pub mod spectrum;
pub mod states;
pub mod temporal;
pub mod units;

/// The periodic `(z, s)` plane a field lives on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    pub nz: usize,
    pub ns: usize,
    /// Axial length `Lz`.
    pub lz: f64,
    /// Circumference `2πR`.
    pub ls: f64,
}

impl Plane {
    pub fn len(&self) -> usize {
        self.nz * self.ns
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}
