//! Time integration of the `fd2` semi-discretisation of the model crate.
//!
//! Schemes sit in one registry ([`scheme::SCHEMES`], entries of data) behind the [`Scheme`]
//! trait and are chosen by the manifest's `time.scheme`; tests loop over all
//! of them. [`run::run`] drives a scheme from an initial state to `t_end`
//! with field frames, series, checkpoints and blow-up detection, in a work
//! directory that survives being killed at any moment.

pub mod checkpoint;
mod growth_bound;
pub mod rkc;
pub mod run;
pub mod scheme;
pub mod stepping;
pub mod widened;

pub use run::{run, Control, Progress, RunError, SimSpec, TimeSpec};
pub use scheme::{Scheme, SCHEMES};

/// Bumped whenever a change can move the numbers of a simulation, so
/// content hashes of cached runs change with it (2: series gained φ̄,
/// anisotropy, mean order and the axial kymograph lines; 3: the director
/// uniformity, lines along `s`, disordered initial nematics).
pub const NUMERICS_VERSION: u32 = 3;

/// The same for adaptive runs (`time.tolerance`), which moved on their own
/// (4: steps no longer end at series rows, whose rows are the scheme's
/// dense output; 5: the growth bound of [`growth_bound`]). Fixed-step runs
/// are bit-identical to version 3, so their cached results, hours of
/// `fd2-euler` each at the paper's scale, stay valid.
pub(crate) const ADAPTIVE_NUMERICS_VERSION: u32 = 5;

/// The single-precision schemes' versions: `SINGLE_NUMERICS_OFFSET` plus
/// the f64 version of the same kind of run, so that a change to the shared
/// code (runner, series, initial states) moves them with the f64 ones, and
/// no f32 version equals an f64 one. The thousands count the f32 kernel's
/// own changes (1003/1005: the first; 2003: fixed-step f32, 2005: adaptive,
/// since the stresses and the bulk term are formed about a reference,
/// `model::rhs::reference`).
pub(crate) const SINGLE_NUMERICS_OFFSET: u32 = 2000;

/// The version of the code that turns `spec` into numbers, for its hash.
pub fn numerics_version(spec: &SimSpec) -> u32 {
    let base = if spec.time.tolerance.is_some() {
        ADAPTIVE_NUMERICS_VERSION
    } else {
        NUMERICS_VERSION
    };
    let single = scheme::entry(&spec.time.scheme).is_some_and(|e| e.precision() == scheme::Precision::F32);
    if single {
        SINGLE_NUMERICS_OFFSET + base
    } else {
        base
    }
}
