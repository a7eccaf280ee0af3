//! What a time-stepping scheme is: the [`Scheme`] trait, its failure and the
//! blow-up bound every scheme checks. A scheme advances the state by one step
//! of its own choosing and says how far it went.

use model::{Fields, Real, Rhs};

pub use complex::C;

/// Values beyond this magnitude (or non-finite) stop a run as a blow-up:
/// displacements of 10⁸ model lengths or nematic order of 10⁸ are no
/// physical state of the shell, and Euler instabilities cross it within a
/// few steps of appearing.
pub(crate) const BLOWUP_LIMIT: f64 = 1e8;

/// `1` if `x` is beyond [`BLOWUP_LIMIT`] or not finite, else `0`: one
/// comparison (`!(|x| ≤ limit)` is true for NaN and ±Inf too), to be ORed
/// over a row, which vectorises where a floating-point max or sum would be
/// a serial chain. Every scheme's row update checks its values with it.
#[inline(always)]
pub(crate) fn beyond_limit<T: Real>(x: T) -> u64 {
    // 1e8 is exact in f32 too (390625 · 2⁸).
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    let out = !(x.abs() <= T::of(BLOWUP_LIMIT));
    u64::from(out)
}

/// Why a step was refused.
#[derive(Debug)]
pub struct StepFailure;

/// A scheme in the precision `T` of its state (f64, or f32 for the
/// single-precision entries); times, steps and tolerances are f64 always.
pub trait Scheme<T: Real = f64>: Send {
    /// Called once before stepping with the run's *initial* state (also
    /// when a run resumes from a checkpoint), so that anything a scheme
    /// derives from the state, such as a stiffness estimate, is the same
    /// in an interrupted and an uninterrupted run.
    fn prepare(&mut self, _rhs: &Rhs<T>, _initial: &Fields<T>, _dt: f64) {}
    /// Advances `state` by `dt`, using `next` as workspace. On failure
    /// `state` still holds the last good state and `next` the bad one.
    fn step(&mut self, rhs: &Rhs<T>, state: &mut Fields<T>, next: &mut Fields<T>, dt: f64) -> Result<(), StepFailure>;
    /// An adaptive attempt of step `dt` with error tolerance `tol`: the
    /// weighted RMS norm of the local error estimate (`≤ 1` means accepted,
    /// and then `state` has advanced; otherwise it is unchanged). `None` for
    /// schemes without an error estimate.
    fn attempt(
        &mut self,
        _rhs: &Rhs<T>,
        _state: &mut Fields<T>,
        _next: &mut Fields<T>,
        _dt: f64,
        _tol: f64,
    ) -> Option<Result<f64, StepFailure>> {
        None
    }
    /// The amplification `R(z)` of one step for `y′ = λy`, `z = dt·λ`
    /// (after [`Scheme::prepare`]): what the scheme does to a linear mode,
    /// which the physics tests compare with a measured single-mode growth.
    fn amplification(&self, z: C) -> C;
    /// Right-hand-side evaluations per step, for multi-stage schemes (after
    /// the first step, when it may depend on the state).
    fn stages(&self) -> Option<usize> {
        None
    }
    /// After an accepted [`Scheme::attempt`]: `F` at the new state, where the
    /// scheme has it already (first same as last), for the runner's growth
    /// bound. A scheme without it is bounded by its error estimate alone.
    fn rate_after_step(&self) -> Option<&Fields<T>> {
        None
    }
    /// Whether [`Scheme::interpolate`] gives the state inside an accepted
    /// adaptive step, so that the runner need not end steps at series times.
    fn dense_output(&self) -> bool {
        false
    }
    /// Dense output: writes into `out` the state at `t + θ·h` of the last
    /// accepted [`Scheme::attempt`] (from `t` to `t + h`, `state` its end,
    /// `0 ≤ θ ≤ 1`). Only called when [`Scheme::dense_output`] says so.
    fn interpolate(&self, _state: &Fields<T>, _theta: f64, _out: &mut Fields<T>) {
        unreachable!("a scheme without dense output was asked to interpolate")
    }
}

/// A minimal complex number, so stability polynomials need no dependency.
pub mod complex {
    #[derive(Clone, Copy, Debug, PartialEq)]
    pub struct C {
        pub re: f64,
        pub im: f64,
    }
    impl C {
        pub const ONE: C = C { re: 1.0, im: 0.0 };
        pub fn norm(self) -> f64 {
            self.re.hypot(self.im)
        }
    }
    impl std::ops::Add for C {
        type Output = C;
        fn add(self, o: C) -> C {
            C {
                re: self.re + o.re,
                im: self.im + o.im,
            }
        }
    }
    impl std::ops::Mul for C {
        type Output = C;
        fn mul(self, o: C) -> C {
            C {
                re: self.re * o.re - self.im * o.im,
                im: self.re * o.im + self.im * o.re,
            }
        }
    }
    impl std::ops::Mul<f64> for C {
        type Output = C;
        fn mul(self, k: f64) -> C {
            C {
                re: self.re * k,
                im: self.im * k,
            }
        }
    }
}
