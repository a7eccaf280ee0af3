//! The scheme registry. A scheme advances the state by one step of its own
//! choosing and says how far it went.

use model::rhs::{shared_fields, SharedRows};
use model::{Fields, Rhs, Sink};

/// Values beyond this magnitude (or non-finite) stop a run as a blow-up:
/// displacements of 10⁸ model lengths or nematic order of 10⁸ are no
/// physical state of the shell, and Euler instabilities cross it within a
/// few steps of appearing.
pub const BLOWUP_LIMIT: f64 = 1e8;

/// Why a step was refused.
#[derive(Debug)]
pub struct StepFailure;

pub trait Scheme: Send {
    fn name(&self) -> &'static str;
    /// Called once before stepping with the run's *initial* state (also
    /// when a run resumes from a checkpoint), so that anything a scheme
    /// derives from the state, such as a stiffness estimate, is the same
    /// in an interrupted and an uninterrupted run.
    fn prepare(&mut self, _rhs: &Rhs, _initial: &Fields, _dt: f64) {}
    /// Advances `state` by `dt`, using `next` as workspace. On failure
    /// `state` still holds the last good state and `next` the bad one.
    fn step(&mut self, rhs: &Rhs, state: &mut Fields, next: &mut Fields, dt: f64) -> Result<(), StepFailure>;
    /// An adaptive attempt of step `dt` with error tolerance `tol`: the
    /// weighted RMS norm of the local error estimate (`≤ 1` means accepted,
    /// and then `state` has advanced; otherwise it is unchanged). `None` for
    /// schemes without an error estimate.
    fn attempt(
        &mut self,
        _rhs: &Rhs,
        _state: &mut Fields,
        _next: &mut Fields,
        _dt: f64,
        _tol: f64,
    ) -> Option<Result<f64, StepFailure>> {
        None
    }
    /// Order of the method (the step controller's exponent is `1/(order + 1)`).
    fn order(&self) -> u32 {
        1
    }
    /// Right-hand-side evaluations per step, for multi-stage schemes (after
    /// the first step, when it may depend on the state).
    fn stages(&self) -> Option<usize> {
        None
    }
}

/// Forward Euler on the fd2 right-hand side: the paper's scheme.
pub struct Fd2Euler;

struct EulerSink<'a> {
    old: &'a Fields,
    new: [SharedRows; 5],
    dt: f64,
}

impl EulerSink<'_> {
    fn write(&self, k: usize, i: usize, old: &[f64], r: &[f64]) -> bool {
        let ns = self.old.grid.ns;
        let o = &old[i * ns..(i + 1) * ns];
        // SAFETY: the Sink contract gives this call exclusive use of row i.
        let out = unsafe { self.new[k].row_mut(i) };
        // `!(|x| ≤ limit)` is true for NaN, ±Inf and blow-ups alike in one
        // comparison; an OR of comparisons vectorises, where a floating-point
        // max or sum would be a serial chain.
        let mut bad = 0u64;
        for ((x, &a), &b) in out.iter_mut().zip(o).zip(r) {
            *x = a + self.dt * b;
            #[allow(clippy::neg_cmp_op_on_partial_ord)]
            let out_of_range = !(x.abs() <= BLOWUP_LIMIT);
            bad |= u64::from(out_of_range);
        }
        bad == 0
    }
}

impl Sink for EulerSink<'_> {
    fn q_row(&self, i: usize, rq1: &[f64], rq2: &[f64]) -> bool {
        self.write(3, i, &self.old.q1, rq1) & self.write(4, i, &self.old.q2, rq2)
    }
    fn uvw_row(&self, i: usize, ru: &[f64], rv: &[f64], rw: &[f64]) -> bool {
        self.write(0, i, &self.old.u, ru) & self.write(1, i, &self.old.v, rv) & self.write(2, i, &self.old.w, rw)
    }
}

impl Scheme for Fd2Euler {
    fn name(&self) -> &'static str {
        "fd2-euler"
    }

    fn step(&mut self, rhs: &Rhs, state: &mut Fields, next: &mut Fields, dt: f64) -> Result<(), StepFailure> {
        let ok = rhs.apply(
            state,
            &EulerSink {
                old: state,
                new: shared_fields(next),
                dt,
            },
        );
        if !ok {
            return Err(StepFailure);
        }
        std::mem::swap(state, next);
        Ok(())
    }
}

/// Makes a fresh scheme.
pub type Constructor = fn() -> Box<dyn Scheme>;

/// Every scheme: `(time.scheme name, constructor)`.
pub const SCHEMES: &[(&str, Constructor)] = &[
    ("fd2-euler", || Box::new(Fd2Euler)),
    ("fd2-rkc2", || Box::new(crate::rkc::Rkc2::default())),
];

/// Schemes with an error estimate, which accept `time.tolerance`.
pub const ADAPTIVE: &[&str] = &["fd2-rkc2"];

pub fn by_name(name: &str) -> Option<Box<dyn Scheme>> {
    SCHEMES.iter().find(|(n, _)| *n == name).map(|(_, make)| make())
}
