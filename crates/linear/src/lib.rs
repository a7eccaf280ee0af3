//! Linear stability of the uniform ordered state of an active nematic shell:
//! docs/model.md §5, the paper's eqs. (9)–(15) and its flat-plate End Matter.
//!
//! Everything here is dimensionless in the paper's units (`ζ' = ζ/E`,
//! `h' = (h/R)²/(12(1−ν²))`, `k' = kR`, `σ' = σγR²/(hE)`) except
//! [`growth::growth_rate_dimensional`], which is eq. (10) in model units and is
//! tested to reduce to the dimensionless form.

pub mod discrete;
pub mod domain;
pub mod growth;
pub mod onset;
pub mod optimise;
pub mod spectra;
pub mod stability_map;

pub use growth::{Activity, Geometry, Shell};

/// Bumped whenever a change in this crate can move a stored number, so that
/// content hashes of cached linear results change with it.
pub const NUMERICS_VERSION: u32 = 1;

/// Wraps an angle to `(−π/2, π/2]`: modes `φ` and `φ + π` are the same
/// wave, and directors `ψ` and `ψ + π` the same nematic.
pub fn wrap_half_turn(angle: f64) -> f64 {
    use std::f64::consts::PI;
    let mut a = angle - PI * (angle / PI).round();
    if a <= -PI / 2.0 {
        a += PI;
    }
    a
}
