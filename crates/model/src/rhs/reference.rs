//! The uniform reference state the single-precision kernel measures the
//! nematic order from (docs/solver.md, "Single precision").
//!
//! On the ordered state the stress resultants carry the base stress
//! `∓ζh q` (`|q| ≈ 0.7`) and the bulk term `1 − 2|q|²` is a difference of
//! numbers near 1. A perturbation of amplitude `a` then lives in the last
//! `log2(0.7/a)` bits of every f32 stress: at `a = 1e-4` it is resolved to
//! ~3e-4 of itself, and a slowly growing mode's rate was off by up to 1e-4
//! relative (fd2-euler-f32, (ζ, ψ) = (0.04, 30°), mode (2, 30)). Written
//! about a uniform reference `q_ref`, with `δq = q − q_ref` (exact by
//! Sterbenz's lemma where `q` is within a factor 2 of `q_ref`),
//!
//! ```text
//! N   = N_ref + [C(ε + ν ε') ∓ ζh δq]     N_ref = (−ζh q1_ref, +ζh q1_ref, −ζh q2_ref)
//! 1 − 2|q|² = (1 − 2|q_ref|²) − 2 δq·(2 q_ref + δq)
//! N_ss/R + p = [N_ss − N_ss,ref]/R + (p + N_ss,ref/R)
//! ```
//!
//! the kernel differentiates `N − N_ref` (whose derivatives are those of
//! `N`), adds `N_ref` only where `N` itself is needed (the flux `N·∇w`),
//! and takes the constants in brackets on the right from f64. The algebra
//! is exact: only where the roundings fall changes. The f64 kernel keeps
//! its direct form ([`crate::Real::PERTURBATIVE`]), so its results are the
//! same bits as before.

use crate::{Fields, Real};

/// The reference `q_ref` and the constants of the equations at it, in the
/// kernel's precision. Zero for the f64 kernel (then `hoop = p`, `bulk = 1`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reference<T> {
    pub q: [T; 2],
    /// `2 q_ref`.
    pub two_q: [T; 2],
    /// `N_ref = (N_zz, N_ss, N_zs)` at `ε = 0`.
    pub n_zz: T,
    pub n_ss: T,
    pub n_zs: T,
    /// `1 − 2|q_ref|²`.
    pub bulk: T,
    /// `p + N_ss,ref/R`, the constant part of the hoop term.
    pub hoop: T,
}

impl<T: Real> Reference<T> {
    /// No reference: the direct form.
    pub(crate) fn none(pressure: f64) -> Reference<T> {
        Reference {
            q: [T::ZERO; 2],
            two_q: [T::ZERO; 2],
            n_zz: T::ZERO,
            n_ss: T::ZERO,
            n_zs: T::ZERO,
            bulk: T::of(1.0),
            hoop: T::of(pressure),
        }
    }

    /// The same constants rounded to `U`.
    pub(crate) fn cast<U: Real>(&self) -> Reference<U> {
        let of = |x: T| U::of(x.wide());
        Reference {
            q: self.q.map(of),
            two_q: self.two_q.map(of),
            n_zz: of(self.n_zz),
            n_ss: of(self.n_ss),
            n_zs: of(self.n_zs),
            bulk: of(self.bulk),
            hoop: of(self.hoop),
        }
    }

    /// The reference `q` (values of `T`), its constants formed in f64 from
    /// the f64 coefficients `c` and rounded once.
    pub(crate) fn about(c: &super::Coefficients, q: [f64; 2]) -> Reference<T> {
        let (n_zz, n_ss, n_zs) = (-c.zeta_h * q[0], c.zeta_h * q[0], -c.zeta_h * q[1]);
        Reference {
            q: q.map(T::of),
            two_q: q.map(|x| T::of(2.0 * x)),
            n_zz: T::of(n_zz),
            n_ss: T::of(n_ss),
            n_zs: T::of(n_zs),
            bulk: T::of(1.0 - 2.0 * (q[0] * q[0] + q[1] * q[1])),
            hoop: T::of(c.p + n_ss * c.inv_r),
        }
    }
}

/// The mean of `q1` and `q2` over `state`, rounded to f32 (so that `q_ref`
/// is the same number in the kernel and in the f64 constants): the
/// reference of a run, taken from its initial state, and so the same when
/// it resumes. Summed in order, so independent of threads.
pub fn mean_order(state: &Fields) -> [f64; 2] {
    let n = state.grid.len() as f64;
    [&state.q1, &state.q2].map(|q| f64::from((q.iter().sum::<f64>() / n) as f32))
}
