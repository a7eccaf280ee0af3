//! The floating-point types the `fd2` kernel runs in: `f64`, the
//! reference, and `f32`, half the bytes and twice the SIMD lanes per step
//! (docs/solver.md, "Single precision"). Everything the kernel computes is
//! written once over [`Real`]; for `f64` every operation is the one it was
//! before the kernel became generic (`Real::of(0.5)` is the literal `0.5`
//! after inlining), so f64 results are unchanged bit for bit.

use crate::{Fields, Rhs};
use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub};

/// A float the kernel can run in. Sums, norms and diagnostics are formed
/// in f64 whatever the state's type ([`Real::wide`]).
pub trait Real:
    Copy
    + Send
    + Sync
    + Default
    + PartialEq
    + PartialOrd
    + Debug
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
{
    /// `"f64"` or `"f32"`, as results and benchmarks name the precision.
    const NAME: &'static str;
    /// Bytes per value, for the traffic floors of the benchmarks.
    const BYTES: usize;
    /// The unit roundoff `2^−p` (half the machine epsilon).
    const UNIT_ROUNDOFF: f64;
    /// Whether the kernel forms the stresses and the bulk term of the
    /// nematic as deviations from a uniform reference state
    /// ([`crate::rhs::Reference`]). In f32 the base stress `ζh q` and
    /// `|q|² ≈ ½` would hold a small perturbation in their last bits
    /// otherwise; f64 keeps the direct form, and its bits.
    const PERTURBATIVE: bool;
    const ZERO: Self;
    /// The nearest value to `x` (exact for f64).
    fn of(x: f64) -> Self;
    /// The value as f64 (always exact).
    fn wide(self) -> f64;
    fn abs(self) -> Self;
    fn is_finite(self) -> bool;
    /// The raw bits, widened, for bit-for-bit comparisons.
    fn bits(self) -> u64;
    /// `f` itself when it is f64 already, so that code writing diagnostics
    /// of a state of either precision copies only an f32 one.
    fn fields_f64(f: &Fields<Self>) -> Option<&Fields<f64>>;
    /// The same for the right-hand side the diagnostics evaluate.
    fn rhs_f64(r: &Rhs<Self>) -> Option<&Rhs<f64>>;
}

impl Real for f64 {
    const NAME: &'static str = "f64";
    const BYTES: usize = 8;
    const UNIT_ROUNDOFF: f64 = f64::EPSILON / 2.0;
    const PERTURBATIVE: bool = false;
    const ZERO: f64 = 0.0;
    #[inline(always)]
    fn of(x: f64) -> f64 {
        x
    }
    #[inline(always)]
    fn wide(self) -> f64 {
        self
    }
    #[inline(always)]
    fn abs(self) -> f64 {
        f64::abs(self)
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
    #[inline(always)]
    fn bits(self) -> u64 {
        self.to_bits()
    }
    fn fields_f64(f: &Fields<f64>) -> Option<&Fields<f64>> {
        Some(f)
    }
    fn rhs_f64(r: &Rhs<f64>) -> Option<&Rhs<f64>> {
        Some(r)
    }
}

impl Real for f32 {
    const NAME: &'static str = "f32";
    const BYTES: usize = 4;
    const UNIT_ROUNDOFF: f64 = f32::EPSILON as f64 / 2.0;
    const PERTURBATIVE: bool = true;
    const ZERO: f32 = 0.0;
    #[inline(always)]
    fn of(x: f64) -> f32 {
        x as f32
    }
    #[inline(always)]
    fn wide(self) -> f64 {
        f64::from(self)
    }
    #[inline(always)]
    fn abs(self) -> f32 {
        f32::abs(self)
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        f32::is_finite(self)
    }
    #[inline(always)]
    fn bits(self) -> u64 {
        u64::from(self.to_bits())
    }
    fn fields_f64(_: &Fields<f32>) -> Option<&Fields<f64>> {
        None
    }
    fn rhs_f64(_: &Rhs<f32>) -> Option<&Rhs<f64>> {
        None
    }
}
