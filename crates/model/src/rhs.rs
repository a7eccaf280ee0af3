//! The right-hand side of docs/model.md §3 in the paper's finite-difference
//! semi-discretisation, which we call `fd2`:
//!
//! - every first derivative is the 2-point central difference
//!   `D_z f = (f_{i+1} − f_{i−1})/(2dz)`, `D_s f = (f_{j+1} − f_{j−1})/(2ds)`:
//!   in the strains (von Kármán terms included), in `div N`, and as the outer
//!   derivative of the flux `N·∇w`;
//! - `∇²` is the 5-point Laplacian `Δ_h`, and `∇⁴ = Δ_h Δ_h`;
//!
//! so that, with `ε_zz = D_z u + ½(D_z w)²`, `ε_ss = D_s v − w/R + ½(D_s w)²`,
//! `ε_zs = ½(D_s u + D_z v) + ½ D_z w D_s w` and `N` of docs/model.md §2,
//!
//! ```text
//! η u̇  = D_z N_zz + D_s N_zs
//! η v̇  = D_z N_zs + D_s N_ss
//! γ ẇ  = −D Δ_h Δ_h w + D_z(N_zz D_z w + N_zs D_s w) + D_s(N_zs D_z w + N_ss D_s w) + N_ss/R + p
//! q̇1  = Γ [A(1 − 2|q|²) q1 + L Δ_h q1 − hλ ½(ε_zz − ε_ss)]
//! q̇2  = Γ [A(1 − 2|q|²) q2 + L Δ_h q2 − hλ ε_zs]
//! ```
//!
//! Each line, at one grid point, is one function (docs/model.md §2–§3
//! names the same ones):
//!
//! | discrete equation | function |
//! | --- | --- |
//! | strains `ε`, stress resultants `N` (docs/model.md §2), flux `N·∇w`, `Δ_h w` | [`stress_resultants`] |
//! | force balance: `η u̇`, `η v̇`, `γ ẇ` from `N`, the flux and `Δ_h w` | [`force_balance`] |
//! | nematic relaxation: `q̇1`, `q̇2` | [`nematic_relaxation`] |
//!
//! with `…_at` gathering a point's neighbours at a wrapped column and
//! [`stress_resultants_row`] a vectorised row of the first.
//!
//! This is exactly the gradient flow of the discrete free energy of
//! [`crate::diagnostics::free_energy`] when `ζ̃ = 0` (the central difference is
//! antisymmetric, `D⁺ᵀD⁺ = −Δ_h`), which the tests check to 1e-8.
//!
//! Implementation: one fused sweep in strips of rows. Pass A computes, for
//! the strip and one halo row on each side, the stress resultants, the flux
//! `N·∇w` and `Δ_h w` into scratch rows that stay in cache, and the
//! nematic rates of the strip's rows; pass B differentiates them into the
//! displacement rates. Main memory sees each field read once and each output
//! written once. Strips run in parallel; every value is computed by the same
//! arithmetic whatever the thread count, so results are bit-identical. The
//! kernel is compute-bound, not bandwidth-bound, on the machines we measured
//! (two threads are twice one, and 1228² states far beyond the L3 run at the
//! same rate per point as 614²), so what pays is vectorising every loop
//! and using the CPU's widest vectors: see [`strip_for_this_cpu`].

use crate::{Fields, Grid, ModelParams, Real};
use rayon::prelude::*;
use std::sync::Mutex;

mod halo;
mod in_place;
mod pair;
pub mod reference;
pub use in_place::UpdateSink;
pub use pair::PairSink;
pub use reference::Reference;

/// The constants of the equations, precomputed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coefficients<T: Real = f64> {
    /// Stretching stiffness `C = Eh/(1−ν²)`.
    pub c: T,
    /// Shear stiffness `Eh/(1+ν)`.
    pub g: T,
    pub nu: T,
    /// Flexural rigidity `D`.
    pub d: T,
    /// `ζ h`, with `ζ` the effective activity.
    pub zeta_h: T,
    /// `λ h`.
    pub lambda_h: T,
    pub inv_r: T,
    /// Radial pressure `p` (already resolved if "balanced").
    pub p: T,
    pub inv_eta: T,
    pub inv_gamma: T,
    pub big_gamma: T,
    pub a: T,
    pub l: T,
    /// The uniform state the f32 kernel measures `q` from ([`reference`]);
    /// none (zero) in f64 and in the constants as given.
    pub reference: Reference<T>,
}

impl Coefficients<f64> {
    pub fn new(m: &ModelParams, pressure: f64) -> Coefficients {
        Coefficients {
            c: m.E * m.h / (1.0 - m.nu * m.nu),
            g: m.E * m.h / (1.0 + m.nu),
            nu: m.nu,
            d: m.rigidity(),
            zeta_h: m.zeta * m.h,
            lambda_h: m.lambda * m.h,
            inv_r: 1.0 / m.R,
            p: pressure,
            inv_eta: 1.0 / m.eta,
            inv_gamma: 1.0 / m.gamma,
            big_gamma: m.Gamma,
            a: m.A,
            l: m.L,
            reference: Reference::none(pressure),
        }
    }

    /// The constants rounded to `T`, for the kernel in that precision.
    pub fn cast<T: Real>(&self) -> Coefficients<T> {
        Coefficients {
            c: T::of(self.c),
            g: T::of(self.g),
            nu: T::of(self.nu),
            d: T::of(self.d),
            zeta_h: T::of(self.zeta_h),
            lambda_h: T::of(self.lambda_h),
            inv_r: T::of(self.inv_r),
            p: T::of(self.p),
            inv_eta: T::of(self.inv_eta),
            inv_gamma: T::of(self.inv_gamma),
            big_gamma: T::of(self.big_gamma),
            a: T::of(self.a),
            l: T::of(self.l),
            reference: self.reference.cast(),
        }
    }
}

/// Receives the rates row by row, with the same row of the output array
/// to write. [`Rhs::apply`] calls `q_row` and `uvw_row` exactly once for
/// every row index per application, possibly from several threads at once
/// for different rows; the output rows it hands out are disjoint `&mut`
/// slices of one [`Fields`], so a sink needs neither locks nor `unsafe`.
/// Each returns `false` if what it wrote is not acceptable (non-finite,
/// out of range).
pub trait Sink<T: Real = f64>: Sync {
    /// Row `i`: the rates of `q1, q2` and the rows of `out.q1, out.q2`.
    fn q_row(&self, i: usize, rate: [&[T]; 2], out: [&mut [T]; 2]) -> bool;
    /// Row `i`: the rates of `u, v, w` and the rows of `out.u, out.v, out.w`.
    fn uvw_row(&self, i: usize, rate: [&[T]; 3], out: [&mut [T]; 3]) -> bool;
}

/// Writes the rates themselves.
pub(crate) struct RateSink;

impl<T: Real> Sink<T> for RateSink {
    #[inline(always)]
    fn q_row(&self, _: usize, rate: [&[T]; 2], out: [&mut [T]; 2]) -> bool {
        copy_finite(&rate, out)
    }
    #[inline(always)]
    fn uvw_row(&self, _: usize, rate: [&[T]; 3], out: [&mut [T]; 3]) -> bool {
        copy_finite(&rate, out)
    }
}

fn copy_finite<T: Real, const N: usize>(rate: &[&[T]; N], out: [&mut [T]; N]) -> bool {
    let mut ok = true;
    for (o, r) in out.into_iter().zip(rate) {
        o.copy_from_slice(r);
        ok &= r.iter().all(|x| x.is_finite());
    }
    ok
}

/// One strip's rows of the five output arrays (`u, v, w, q1, q2`), rows
/// `r0..` of the whole; handed to one thread at a time.
struct OutStrip<'a, T> {
    r0: usize,
    ns: usize,
    rows: [&'a mut [T]; 5],
}

impl<T> OutStrip<'_, T> {
    /// Global row `i` of fields `K..K + N`.
    fn row<const K: usize, const N: usize>(&mut self, i: usize) -> [&mut [T]; N] {
        let lo = (i - self.r0) * self.ns;
        let ns = self.ns;
        let mut it = self.rows[K..K + N].iter_mut().map(|r| &mut r[lo..lo + ns]);
        std::array::from_fn(|_| it.next().expect("N rows"))
    }
}

/// Pass-A results for three rows (a ring: pass B of a row needs its
/// neighbours' only), and row buffers.
struct Scratch<T> {
    nzz: Vec<T>,
    nss: Vec<T>,
    nzs: Vec<T>,
    fz: Vec<T>,
    fs: Vec<T>,
    lapw: Vec<T>,
    /// Row buffers of `½(ε_zz − ε_ss)` and `ε_zs`.
    strain: [Vec<T>; 2],
    r: [Vec<T>; 5],
}

impl<T: Real> Scratch<T> {
    fn new(ns: usize) -> Scratch<T> {
        let halo = vec![T::ZERO; RING * ns];
        Scratch {
            nzz: halo.clone(),
            nss: halo.clone(),
            nzs: halo.clone(),
            fz: halo.clone(),
            fs: halo.clone(),
            lapw: halo,
            strain: std::array::from_fn(|_| vec![T::ZERO; ns]),
            r: std::array::from_fn(|_| vec![T::ZERO; ns]),
        }
    }
}

/// The `fd2` right-hand side with its scratch, allocated once.
pub struct Rhs<T: Real = f64> {
    pub grid: Grid,
    /// The constants as given (f64), for diagnostics.
    pub coef: Coefficients,
    /// The same rounded to `T`, as the kernel uses them.
    kc: Coefficients<T>,
    strip_rows: usize,
    scratch: Vec<Mutex<Scratch<T>>>,
    /// Per strip, for [`Rhs::apply_pair`].
    pair: Vec<Mutex<pair::PairScratch<T>>>,
    /// Per strip, for [`Rhs::apply_in_place`].
    update: Vec<Mutex<in_place::UpdateScratch<T>>>,
}

fn row_of<T>(x: &[T], r: usize, ns: usize) -> &[T] {
    &x[r * ns..(r + 1) * ns]
}

/// Rows `i−1`, `i`, `i+1` of an array.
struct Rows3<'a, T> {
    m: &'a [T],
    c: &'a [T],
    p: &'a [T],
}

fn rows3<T>(x: &[T], m: usize, c: usize, p: usize, ns: usize) -> Rows3<'_, T> {
    Rows3 {
        m: row_of(x, m, ns),
        c: row_of(x, c, ns),
        p: row_of(x, p, ns),
    }
}

/// Stencil weights of the grid.
#[derive(Clone, Copy)]
struct Stencil<T> {
    i2dz: T,
    i2ds: T,
    idz2: T,
    ids2: T,
}

impl<T: Real> Stencil<T> {
    fn new(g: &Grid) -> Stencil<T> {
        let (dz, ds) = (g.dz(), g.ds());
        Stencil {
            i2dz: T::of(0.5 / dz),
            i2ds: T::of(0.5 / ds),
            idz2: T::of(1.0 / (dz * dz)),
            ids2: T::of(1.0 / (ds * ds)),
        }
    }
}

/// Pass-A results at one point. With a reference ([`Real::PERTURBATIVE`]),
/// `nzz`, `nss`, `nzs` are `N − N_ref`; the flux is `N·∇w` either way.
struct StressPoint<T> {
    nzz: T,
    nss: T,
    nzs: T,
    fz: T,
    fs: T,
    lapw: T,
    /// `½(ε_zz − ε_ss)` and `ε_zs`, for the nematic coupling.
    edev: T,
    ezs: T,
}

/// Strains `ε_zz = D_z u + ½(D_z w)²`, `ε_ss = D_s v − w/R + ½(D_s w)²`,
/// `ε_zs = ½(D_s u + D_z v) + ½ D_z w D_s w`, the stress resultants `N`
/// (docs/model.md §2), the flux `N·∇w` and `Δ_h w` at one point, from
/// neighbour values `[north (i+1), south (i−1), east (j+1), west (j−1)]`
/// (and the centre, for `w`).
#[inline(always)]
fn stress_resultants<T: Real>(
    c: &Coefficients<T>,
    k: &Stencil<T>,
    u: [T; 4],
    v: [T; 4],
    w: [T; 5],
    q1: T,
    q2: T,
) -> StressPoint<T> {
    let (half, two) = (T::of(0.5), T::of(2.0));
    let uz = (u[0] - u[1]) * k.i2dz;
    let us = (u[2] - u[3]) * k.i2ds;
    let vz = (v[0] - v[1]) * k.i2dz;
    let vs = (v[2] - v[3]) * k.i2ds;
    let wz = (w[0] - w[1]) * k.i2dz;
    let ws = (w[2] - w[3]) * k.i2ds;
    let w0 = w[4];
    let ezz = uz + half * wz * wz;
    let ess = vs - w0 * c.inv_r + half * ws * ws;
    let ezs = half * (us + vz) + half * wz * ws;
    let (nzz, nss, nzs, fz, fs) = if T::PERTURBATIVE {
        // N − N_ref, and N itself in the flux (see [`reference`]).
        let r = &c.reference;
        let (d1, d2) = (q1 - r.q[0], q2 - r.q[1]);
        let nzz = c.c * (ezz + c.nu * ess) - c.zeta_h * d1;
        let nss = c.c * (ess + c.nu * ezz) + c.zeta_h * d1;
        let nzs = c.g * ezs - c.zeta_h * d2;
        let (tzz, tss, tzs) = (r.n_zz + nzz, r.n_ss + nss, r.n_zs + nzs);
        (nzz, nss, nzs, tzz * wz + tzs * ws, tzs * wz + tss * ws)
    } else {
        let nzz = c.c * (ezz + c.nu * ess) - c.zeta_h * q1;
        let nss = c.c * (ess + c.nu * ezz) + c.zeta_h * q1;
        let nzs = c.g * ezs - c.zeta_h * q2;
        (nzz, nss, nzs, nzz * wz + nzs * ws, nzs * wz + nss * ws)
    };
    StressPoint {
        nzz,
        nss,
        nzs,
        fz,
        fs,
        lapw: (w[0] + w[1] - two * w0) * k.idz2 + (w[2] + w[3] - two * w0) * k.ids2,
        edev: half * (ezz - ess),
        ezs,
    }
}

/// Pass A's stress loop over the interior points of a row. Each slice is
/// an argument of its own, so LLVM marks them no-alias (and keeps that as
/// scoped metadata when it inlines the function): the eight outputs are
/// known apart from each other and from the fifteen inputs, and the loop
/// vectorises. Written inside `pass_a_row` over re-borrowed slices it stayed
/// scalar (checking 23 slices against each other at run time is beyond
/// LLVM's limit).
#[inline(always)]
#[allow(clippy::too_many_arguments)] // each slice its own argument: see above
fn stress_resultants_row<T: Real>(
    c: &Coefficients<T>,
    k: &Stencil<T>,
    u_north: &[T],
    u_south: &[T],
    u_east: &[T],
    u_west: &[T],
    v_north: &[T],
    v_south: &[T],
    v_east: &[T],
    v_west: &[T],
    w_north: &[T],
    w_south: &[T],
    w_east: &[T],
    w_west: &[T],
    w_centre: &[T],
    q1: &[T],
    q2: &[T],
    n_zz: &mut [T],
    n_ss: &mut [T],
    n_zs: &mut [T],
    flux_z: &mut [T],
    flux_s: &mut [T],
    lap_w: &mut [T],
    e_dev: &mut [T],
    e_zs: &mut [T],
) {
    let n = n_zz.len();
    let (u_north, u_south, u_east, u_west) = (&u_north[..n], &u_south[..n], &u_east[..n], &u_west[..n]);
    let (v_north, v_south, v_east, v_west) = (&v_north[..n], &v_south[..n], &v_east[..n], &v_west[..n]);
    let (w_north, w_south, w_east, w_west, w_centre) =
        (&w_north[..n], &w_south[..n], &w_east[..n], &w_west[..n], &w_centre[..n]);
    let (q1, q2) = (&q1[..n], &q2[..n]);
    let (n_ss, n_zs, flux_z, flux_s) = (&mut n_ss[..n], &mut n_zs[..n], &mut flux_z[..n], &mut flux_s[..n]);
    let (lap_w, e_dev, e_zs) = (&mut lap_w[..n], &mut e_dev[..n], &mut e_zs[..n]);
    for j in 0..n {
        let r = stress_resultants(
            c,
            k,
            [u_north[j], u_south[j], u_east[j], u_west[j]],
            [v_north[j], v_south[j], v_east[j], v_west[j]],
            [w_north[j], w_south[j], w_east[j], w_west[j], w_centre[j]],
            q1[j],
            q2[j],
        );
        (n_zz[j], n_ss[j], n_zs[j], flux_z[j]) = (r.nzz, r.nss, r.nzs, r.fz);
        (flux_s[j], lap_w[j], e_dev[j], e_zs[j]) = (r.fs, r.lapw, r.edev, r.ezs);
    }
}

/// Nematic relaxation `q̇1 = Γ[A(1 − 2|q|²) q1 + L Δ_h q1 − hλ ½(ε_zz −
/// ε_ss)]`, `q̇2 = Γ[A(1 − 2|q|²) q2 + L Δ_h q2 − hλ ε_zs]` at one point,
/// from `[north, south, east, west, centre]` (docs/model.md §3).
#[inline(always)]
fn nematic_relaxation<T: Real>(c: &Coefficients<T>, k: &Stencil<T>, q1: [T; 5], q2: [T; 5], edev: T, ezs: T) -> (T, T) {
    let (a, b) = (q1[4], q2[4]);
    let two = T::of(2.0);
    let (lap1, lap2) = if T::PERTURBATIVE {
        // Neighbour minus centre first: exact (Sterbenz) where `q` is smooth,
        // where `q_n + q_s` would round away a small perturbation's bits.
        let lap = |q: [T; 5], c: T| ((q[0] - c) + (q[1] - c)) * k.idz2 + ((q[2] - c) + (q[3] - c)) * k.ids2;
        (lap(q1, a), lap(q2, b))
    } else {
        (
            (q1[0] + q1[1] - two * a) * k.idz2 + (q1[2] + q1[3] - two * a) * k.ids2,
            (q2[0] + q2[1] - two * b) * k.idz2 + (q2[2] + q2[3] - two * b) * k.ids2,
        )
    };
    let bulk = if T::PERTURBATIVE {
        // 1 − 2|q|² = (1 − 2|q_ref|²) − 2 δq·(2 q_ref + δq) (see [`reference`]).
        let r = &c.reference;
        let (da, db) = (a - r.q[0], b - r.q[1]);
        c.a * (r.bulk - two * (da * (r.two_q[0] + da) + db * (r.two_q[1] + db)))
    } else {
        c.a * (T::of(1.0) - two * (a * a + b * b))
    };
    (
        c.big_gamma * (bulk * a + c.l * lap1 - c.lambda_h * edev),
        c.big_gamma * (bulk * b + c.l * lap2 - c.lambda_h * ezs),
    )
}

/// Force balance at one point (docs/model.md §3): `u̇, v̇` from `div N`,
/// `ẇ` from bending `−D Δ_h Δ_h w`, the flux `div(N·∇w)`, the hoop term
/// `N_ss/R` and `p`, from pass-A values at the neighbours each derivative
/// needs: `n_zz`, `flux_z` at `[north, south]`; `n_ss` at `[east, west,
/// centre]`; `flux_s` at `[east, west]`; `n_zs` at `[north, south, east,
/// west]`; `lap_w` at all five.
#[inline(always)]
#[allow(clippy::too_many_arguments)] // one stencil neighbourhood per input field
fn force_balance<T: Real>(
    c: &Coefficients<T>,
    k: &Stencil<T>,
    n_zz: [T; 2],
    n_ss: [T; 3],
    n_zs: [T; 4],
    flux_z: [T; 2],
    flux_s: [T; 2],
    lap_w: [T; 5],
) -> (T, T, T) {
    let (north, south, east, west, centre) = (0, 1, 2, 3, 4);
    // n_zz: [north, south]; n_ss: [east, west, centre]; flux_z: [north,
    // south]; flux_s: [east, west] (only the neighbours each derivative needs).
    let (n_ss_east, n_ss_west, n_ss_centre) = (n_ss[0], n_ss[1], n_ss[2]);
    let (flux_s_east, flux_s_west) = (flux_s[0], flux_s[1]);
    // η u̇ = D_z N_zz + D_s N_zs
    let ru = ((n_zz[north] - n_zz[south]) * k.i2dz + (n_zs[east] - n_zs[west]) * k.i2ds) * c.inv_eta;
    // η v̇ = D_z N_zs + D_s N_ss
    let rv = ((n_zs[north] - n_zs[south]) * k.i2dz + (n_ss_east - n_ss_west) * k.i2ds) * c.inv_eta;
    // γ ẇ = −D Δ_h(Δ_h w) + D_z(N·∇w)_z + D_s(N·∇w)_s + N_ss/R + p
    let two = T::of(2.0);
    let bilaplacian_w = (lap_w[north] + lap_w[south] - two * lap_w[centre]) * k.idz2
        + (lap_w[east] + lap_w[west] - two * lap_w[centre]) * k.ids2;
    let div_flux = (flux_z[north] - flux_z[south]) * k.i2dz + (flux_s_east - flux_s_west) * k.i2ds;
    // With a reference, `n_ss` is `N_ss − N_ss,ref` and `hoop` is `p + N_ss,ref/R`;
    // without one `hoop` is `p` (see [`reference`]).
    let rw = (-c.d * bilaplacian_w + div_flux + n_ss_centre * c.inv_r + c.reference.hoop) * c.inv_gamma;
    (ru, rv, rw)
}

/// [`stress_resultants`] at column `j` of row-triples `[u, v, w]`, its west and
/// east neighbours `jm`, `jp` given (the wrapped columns). A function, not a
/// closure, so that it is inlined into the vectorised strip: as closures the
/// two wrapped columns of each row were out-of-line calls, ~2.5 % of a
/// paper-scale run (`perf`).
#[inline(always)]
fn stress_resultants_at<T: Real>(
    c: &Coefficients<T>,
    k: &Stencil<T>,
    [u, v, w]: [&Rows3<T>; 3],
    [q1, q2]: [&[T]; 2],
    [j, jm, jp]: [usize; 3],
) -> StressPoint<T> {
    stress_resultants(
        c,
        k,
        [u.p[j], u.m[j], u.c[jp], u.c[jm]],
        [v.p[j], v.m[j], v.c[jp], v.c[jm]],
        [w.p[j], w.m[j], w.c[jp], w.c[jm], w.c[j]],
        q1[j],
        q2[j],
    )
}

/// [`nematic_relaxation`] at a wrapped column (see [`stress_resultants_at`]).
#[inline(always)]
fn nematic_relaxation_at<T: Real>(
    c: &Coefficients<T>,
    k: &Stencil<T>,
    [a, b]: [&Rows3<T>; 2],
    [j, jm, jp]: [usize; 3],
    [edev, ezs]: [T; 2],
) -> (T, T) {
    nematic_relaxation(
        c,
        k,
        [a.p[j], a.m[j], a.c[jp], a.c[jm], a.c[j]],
        [b.p[j], b.m[j], b.c[jp], b.c[jm], b.c[j]],
        edev,
        ezs,
    )
}

/// [`force_balance`] at a wrapped column from the pass-A rows
/// `[nzz, nss, nzs, fz, fs, Δ_h w]` (see [`stress_resultants_at`]).
#[inline(always)]
fn force_balance_at<T: Real>(
    c: &Coefficients<T>,
    k: &Stencil<T>,
    pa: [&Rows3<T>; 6],
    [j, jm, jp]: [usize; 3],
) -> (T, T, T) {
    let [nzz, nss, nzs, fz, fs, lw] = pa;
    force_balance(
        c,
        k,
        [nzz.p[j], nzz.m[j]],
        [nss.c[jp], nss.c[jm], nss.c[j]],
        [nzs.p[j], nzs.m[j], nzs.c[jp], nzs.c[jm]],
        [fz.p[j], fz.m[j]],
        [fs.c[jp], fs.c[jm]],
        [lw.p[j], lw.m[j], lw.c[jp], lw.c[jm], lw.c[j]],
    )
}

/// The five arrays of `x` in chunks of `n` values (a strip's rows), side
/// by side, for the strips to run in parallel.
fn strip_chunks<T: Real>(x: &mut Fields<T>, n: usize) -> impl IndexedParallelIterator<Item = [&mut [T]; 5]> {
    let Fields { u, v, w, q1, q2, .. } = x;
    (
        u.par_chunks_mut(n),
        v.par_chunks_mut(n),
        w.par_chunks_mut(n),
        q1.par_chunks_mut(n),
        q2.par_chunks_mut(n),
    )
        .into_par_iter()
        .map(|(u, v, w, q1, q2)| [u, v, w, q1, q2])
}

/// A function computing one strip of [`Rhs::apply`].
type StripFn<T, S> = fn(&Rhs<T>, usize, &Fields<T>, &mut Scratch<T>, &S, OutStrip<T>) -> bool;

/// One strip of [`Rhs::apply`], compiled also for AVX2 and AVX-512 and
/// chosen at run time by the CPU (`multiversion`), the portable build
/// otherwise: the AVX2 version takes 0.73 of the portable step time at 614²
/// on the development VM (whose CPU reports AVX2 but no AVX-512).
/// Wider vectors do the same IEEE operations lane by
/// lane and Rust never contracts `a·b + c` into a fused multiply-add, so
/// every version gives bit-identical rates (the test
/// `every_instruction_set_gives_the_same_bits` compares them).
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl+avx2", "x86_64+avx2"))]
fn strip_for_this_cpu<T: Real, S: Sink<T>>(
    rhs: &Rhs<T>,
    k: usize,
    f: &Fields<T>,
    sc: &mut Scratch<T>,
    sink: &S,
    out: OutStrip<T>,
) -> bool {
    rhs.strip(k, f, sc, sink, out)
}

/// Fewest rows per strip (the unit of parallel work). Each strip recomputes
/// pass A on one row above and below it, so longer strips recompute less;
/// the scratch is a ring of three rows whatever the length.
const MIN_STRIP_ROWS: usize = 16;
/// Strips per worker thread, so that rayon can even out the load.
const STRIPS_PER_THREAD: usize = 4;

/// Rows per strip for `nz` rows on this many threads: four strips a thread
/// (614 rows on 2 threads: 8 strips of 77, 2.6 % of pass A recomputed
/// instead of 12.5 % with 16-row strips), never under 16 rows. Results do
/// not depend on it: every point is computed the same way in any strip.
fn strip_rows(nz: usize, threads: usize) -> usize {
    nz.div_ceil(STRIPS_PER_THREAD * threads.max(1))
        .max(MIN_STRIP_ROWS)
        .min(nz)
}
/// Slots of the pass-A ring: a row and its two neighbours.
const RING: usize = 3;

impl<T: Real> Rhs<T> {
    /// The right-hand side on `grid`, its rows cut into strips for
    /// `threads` worker threads ([`strip_rows`]); the rates do not depend on
    /// the count, only the work's balance does.
    pub fn new(grid: Grid, coef: Coefficients, threads: usize) -> Rhs<T> {
        Rhs::with_strip_rows(grid, coef, strip_rows(grid.nz, threads))
    }

    /// The same right-hand side in precision `U`, cut into the same strips
    /// and about the same reference (the f64 twin of an f32 kernel
    /// evaluates its diagnostics, in the direct form).
    pub fn twin<U: Real>(&self) -> Rhs<U> {
        Rhs::with_strip_rows(self.grid, self.coef, self.strip_rows).about(self.reference())
    }

    /// The kernel about the uniform reference `q` ([`reference`]), for a
    /// kernel that forms its stresses about one ([`Real::PERTURBATIVE`]);
    /// the others stay in the direct form. The rates are the same up to
    /// rounding, so a run's reference is a choice of its numerics: it comes
    /// from the initial state ([`reference::mean_order`]).
    pub fn about(mut self, q: [f64; 2]) -> Rhs<T> {
        if T::PERTURBATIVE {
            self.kc.reference = Reference::about(&self.coef, q);
        }
        self
    }

    /// The reference `q` of the kernel (zero in the direct form).
    pub fn reference(&self) -> [f64; 2] {
        self.kc.reference.q.map(Real::wide)
    }

    fn with_strip_rows(grid: Grid, coef: Coefficients, strip_rows: usize) -> Rhs<T> {
        let strips = grid.nz.div_ceil(strip_rows);
        let ns = grid.ns;
        let scratch = (0..strips).map(|_| Mutex::new(Scratch::new(ns))).collect();
        let pair = (0..strips).map(|_| Mutex::new(pair::PairScratch::new(ns))).collect();
        let update = (0..strips)
            .map(|_| Mutex::new(in_place::UpdateScratch::new(ns)))
            .collect();
        Rhs {
            grid,
            coef,
            kc: coef.cast(),
            strip_rows,
            scratch,
            pair,
            update,
        }
    }

    /// Evaluates the right-hand side at `f`, handing every row of rates
    /// with the same row of `out` to `sink`. Returns `false` if any sink
    /// call did. Allocates nothing.
    pub fn apply<S: Sink<T>>(&self, f: &Fields<T>, out: &mut Fields<T>, sink: &S) -> bool {
        self.apply_with(f, out, sink, strip_for_this_cpu)
    }

    /// [`Rhs::apply`] with the strip function given (the tests pass the
    /// portable one to compare it with what this CPU runs).
    fn apply_with<S: Sink<T>>(&self, f: &Fields<T>, out: &mut Fields<T>, sink: &S, strip: StripFn<T, S>) -> bool {
        assert_eq!(f.grid, self.grid);
        assert_eq!(out.grid, self.grid);
        let ns = self.grid.ns;
        let n = self.strip_rows * ns;
        strip_chunks(out, n)
            .enumerate()
            .map(|(k, [u, v, w, q1, q2])| {
                let mut guard = self.scratch[k].lock().unwrap_or_else(|e| e.into_inner());
                let out_strip = OutStrip {
                    r0: k * self.strip_rows,
                    ns,
                    rows: [u, v, w, q1, q2],
                };
                strip(self, k, f, &mut guard, sink, out_strip)
            })
            .reduce(|| true, |a, b| a && b)
    }

    #[inline(always)]
    fn strip<S: Sink<T>>(&self, k: usize, f: &Fields<T>, sc: &mut Scratch<T>, sink: &S, mut out: OutStrip<T>) -> bool {
        let nz = self.grid.nz;
        let r0 = k * self.strip_rows;
        let r1 = (r0 + self.strip_rows).min(nz);
        let mut ok = true;
        // Pass A over local rows a = 0 ..= rows+1, i.e. global r0−1 ..= r1,
        // into ring slot a mod 3; pass B of local row a − 1 as soon as its
        // upper neighbour is in, so pass A's results are read while in cache.
        for a in 0..(r1 - r0 + 2) {
            let i = (r0 + nz + a - 1) % nz;
            let own = a >= 1 && a <= r1 - r0;
            let (im, ip) = ((i + nz - 1) % nz, (i + 1) % nz);
            let rows = [&f.u, &f.v, &f.w, &f.q1, &f.q2].map(|x| rows3(x, im, i, ip, self.grid.ns));
            self.pass_a_row(&rows, a % RING, own, sc);
            if own {
                let [_, _, _, q1, q2] = &sc.r;
                ok &= sink.q_row(i, [q1, q2], out.row::<3, 2>(i));
            }
            if a >= 2 {
                let i = r0 + a - 2;
                self.pass_b_row([(a - 2) % RING, (a - 1) % RING, a % RING], sc);
                let [u, v, w, _, _] = &sc.r;
                ok &= sink.uvw_row(i, [u, v, w], out.row::<0, 3>(i));
            }
        }
        ok
    }

    /// Stresses, flux, `Δ_h w` of a row into ring slot `a`, from the rows
    /// below, at and above it of `u, v, w, q1, q2`; the nematic rates of the
    /// row into `sc.r[3..]` when `own`.
    ///
    /// Each loop runs over equal-length shifted slices (`west = x[j−1]`,
    /// `east = x[j+1]`) so the compiler drops bounds checks and vectorises;
    /// the two wrapped columns reuse the same point function.
    #[inline(always)]
    fn pass_a_row(&self, [u, v, w, q1r, q2r]: &[Rows3<T>; 5], a: usize, own: bool, sc: &mut Scratch<T>) {
        let g = &self.grid;
        let c = self.kc;
        let ns = g.ns;
        let k = Stencil::new(g);
        let lo = a * ns;
        let out = [
            &mut sc.nzz[lo..lo + ns],
            &mut sc.nss[lo..lo + ns],
            &mut sc.nzs[lo..lo + ns],
            &mut sc.fz[lo..lo + ns],
            &mut sc.fs[lo..lo + ns],
            &mut sc.lapw[lo..lo + ns],
        ];
        let (q1c, q2c) = (q1r.c, q2r.c);
        let [edev, ezs_row] = &mut sc.strain;
        let [o_zz, o_ss, o_zs, o_fz, o_fs, o_lw] = out;
        let mut put = |j: usize, r: StressPoint<T>| {
            (o_zz[j], o_ss[j], o_zs[j], o_fz[j]) = (r.nzz, r.nss, r.nzs, r.fz);
            (o_fs[j], o_lw[j], edev[j], ezs_row[j]) = (r.fs, r.lapw, r.edev, r.ezs);
        };
        let q = [q1c, q2c];
        put(0, stress_resultants_at(&c, &k, [u, v, w], q, [0, ns - 1, 1]));
        put(ns - 1, stress_resultants_at(&c, &k, [u, v, w], q, [ns - 1, ns - 2, 0]));
        let n = ns - 2;
        let (up, um, ue, uw) = (&u.p[1..=n], &u.m[1..=n], &u.c[2..], &u.c[..n]);
        let (vp, vm, ve, vw) = (&v.p[1..=n], &v.m[1..=n], &v.c[2..], &v.c[..n]);
        let (wp, wm, we, ww, wc) = (&w.p[1..=n], &w.m[1..=n], &w.c[2..], &w.c[..n], &w.c[1..=n]);
        let (q1, q2) = (&q1c[1..=n], &q2c[1..=n]);
        let (a_zz, a_ss, a_zs) = (&mut o_zz[1..=n], &mut o_ss[1..=n], &mut o_zs[1..=n]);
        let (a_fz, a_fs, a_lw) = (&mut o_fz[1..=n], &mut o_fs[1..=n], &mut o_lw[1..=n]);
        let (a_ed, a_ez) = (&mut edev[1..=n], &mut ezs_row[1..=n]);
        stress_resultants_row(
            &c, &k, up, um, ue, uw, vp, vm, ve, vw, wp, wm, we, ww, wc, q1, q2, a_zz, a_ss, a_zs, a_fz, a_fs, a_lw,
            a_ed, a_ez,
        );
        if own {
            let [_, _, _, rq1, rq2] = &mut sc.r;
            let e = |j: usize| [edev[j], ezs_row[j]];
            (rq1[0], rq2[0]) = nematic_relaxation_at(&c, &k, [q1r, q2r], [0, ns - 1, 1], e(0));
            (rq1[ns - 1], rq2[ns - 1]) = nematic_relaxation_at(&c, &k, [q1r, q2r], [ns - 1, ns - 2, 0], e(ns - 1));
            let (ap, am, ae, aw, ac) = (&q1r.p[1..=n], &q1r.m[1..=n], &q1r.c[2..], &q1r.c[..n], &q1r.c[1..=n]);
            let (bp, bm, be, bw, bc) = (&q2r.p[1..=n], &q2r.m[1..=n], &q2r.c[2..], &q2r.c[..n], &q2r.c[1..=n]);
            let (ed, ez) = (&edev[1..=n], &ezs_row[1..=n]);
            let (o1, o2) = (&mut rq1[1..=n], &mut rq2[1..=n]);
            for j in 0..n {
                (o1[j], o2[j]) = nematic_relaxation(
                    &c,
                    &k,
                    [ap[j], am[j], ae[j], aw[j], ac[j]],
                    [bp[j], bm[j], be[j], bw[j], bc[j]],
                    ed[j],
                    ez[j],
                );
            }
        }
    }

    /// Displacement rates of the row whose pass-A results are in ring slot
    /// `c`, its neighbours below and above in `m` and `p`, into `sc.r[..3]`.
    #[inline(always)]
    fn pass_b_row(&self, [m, c_slot, p]: [usize; 3], sc: &mut Scratch<T>) {
        let g = &self.grid;
        let c = self.kc;
        let ns = g.ns;
        let k = Stencil::new(g);
        let rows = |x| rows3(x, m, c_slot, p, ns);
        let (nzz, nss, nzs, fz, fs, lw) = (
            rows(&sc.nzz),
            rows(&sc.nss),
            rows(&sc.nzs),
            rows(&sc.fz),
            rows(&sc.fs),
            rows(&sc.lapw),
        );
        let [ru, rv, rw, _, _] = &mut sc.r;
        let pa = [&nzz, &nss, &nzs, &fz, &fs, &lw];
        (ru[0], rv[0], rw[0]) = force_balance_at(&c, &k, pa, [0, ns - 1, 1]);
        (ru[ns - 1], rv[ns - 1], rw[ns - 1]) = force_balance_at(&c, &k, pa, [ns - 1, ns - 2, 0]);
        let n = ns - 2;
        let (zzp, zzm) = (&nzz.p[1..=n], &nzz.m[1..=n]);
        let (sse, ssw, ssc) = (&nss.c[2..], &nss.c[..n], &nss.c[1..=n]);
        let (zsp, zsm, zse, zsw) = (&nzs.p[1..=n], &nzs.m[1..=n], &nzs.c[2..], &nzs.c[..n]);
        let (fzp, fzm) = (&fz.p[1..=n], &fz.m[1..=n]);
        let (fse, fsw) = (&fs.c[2..], &fs.c[..n]);
        let (lp, lm, le, lwst, lc) = (&lw.p[1..=n], &lw.m[1..=n], &lw.c[2..], &lw.c[..n], &lw.c[1..=n]);
        let (ou, ov, ow) = (&mut ru[1..=n], &mut rv[1..=n], &mut rw[1..=n]);
        for j in 0..n {
            (ou[j], ov[j], ow[j]) = force_balance(
                &c,
                &k,
                [zzp[j], zzm[j]],
                [sse[j], ssw[j], ssc[j]],
                [zsp[j], zsm[j], zse[j], zsw[j]],
                [fzp[j], fzm[j]],
                [fse[j], fsw[j]],
                [lp[j], lm[j], le[j], lwst[j], lc[j]],
            );
        }
    }

    /// The rates at `f` into `rates` (for diagnostics and multi-stage schemes).
    pub fn rates(&self, f: &Fields<T>, rates: &mut Fields<T>) -> bool {
        self.apply(f, rates, &RateSink)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Field, ModelParams};

    /// Every field excited at every wavenumber, deterministically, with
    /// values in `[−amplitude/2, amplitude/2)`.
    pub(super) fn rough_state(grid: Grid, amplitude: f64) -> Fields {
        rough_seeded(grid, amplitude, 0)
    }

    /// [`rough_state`], a different one for each `seed`.
    pub(super) fn rough_seeded(grid: Grid, amplitude: f64, seed: usize) -> Fields {
        let mut f = Fields::zeros(grid);
        for (n, field) in Field::ALL.iter().enumerate() {
            for (k, x) in f.get_mut(*field).iter_mut().enumerate() {
                *x = amplitude * (((k * 7919 + n * 104729 + seed * 31) % 1013) as f64 / 1013.0 - 0.5);
            }
        }
        f
    }

    /// The strip length is a performance choice only: rates are bit-identical
    /// for strips of 1, 5, 16 and all rows (ring slots, halo rows and the
    /// periodic wrap all exercised), so results cannot depend on the thread
    /// count through it.
    #[test]
    fn rates_do_not_depend_on_the_strip_length() {
        let grid = Grid::new(37, 29, 37.0, 5.0);
        let coef = Coefficients::new(&ModelParams::default(), 0.0);
        let f = rough_state(grid, 1e-2);
        let rates = |rows: usize| {
            let mut out = Fields::zeros(grid);
            assert!(Rhs::with_strip_rows(grid, coef, rows).rates(&f, &mut out));
            out
        };
        let reference = rates(16);
        for rows in [1, 5, 37] {
            let other = rates(rows);
            for field in Field::ALL {
                assert!(
                    reference
                        .get(field)
                        .iter()
                        .zip(other.get(field))
                        .all(|(a, b)| a.to_bits() == b.to_bits()),
                    "{field:?} differs with strips of {rows} rows"
                );
            }
        }
        assert!(reference.get(Field::W).iter().any(|x| *x != 0.0), "a nontrivial state");
    }

    /// The strip compiled for this CPU (AVX-512 or AVX2 where present)
    /// against the portable build of the same code, bit for bit, on a
    /// state with every term of docs/model.md §3 active, in both
    /// precisions. On a CPU without AVX2 both sides are the portable build
    /// and the test cannot fail: it says so.
    #[test]
    fn every_instruction_set_gives_the_same_bits() {
        same_bits_on_every_instruction_set::<f64>();
        same_bits_on_every_instruction_set::<f32>();
        #[cfg(target_arch = "x86_64")]
        if !std::arch::is_x86_feature_detected!("avx2") {
            eprintln!("no AVX2 on this CPU: both sides ran the portable kernel");
        }
    }

    fn same_bits_on_every_instruction_set<T: Real>() {
        let grid = Grid::new(24, 61, 24.0, 5.0);
        let params = ModelParams {
            zeta: -0.04,
            lambda: 0.01,
            ..ModelParams::default()
        };
        // About a reference, so that the f32 kernel's perturbative form runs.
        let rhs =
            Rhs::<T>::new(grid, Coefficients::new(&params, 1e-3), rayon::current_num_threads()).about([0.25, -0.5]);
        let f: Fields<T> = rough_state(grid, 0.3).cast();
        let run = |strip: StripFn<T, RateSink>| {
            let mut out = Fields::zeros(grid);
            assert!(rhs.apply_with(&f, &mut out, &RateSink, strip));
            out
        };
        let (dispatched, portable) = (
            run(strip_for_this_cpu),
            run(|r, k, f, sc, s, o| r.strip(k, f, sc, s, o)),
        );
        for field in Field::ALL {
            let (a, b) = (dispatched.get(field), portable.get(field));
            assert!(
                a.iter().zip(b).all(|(x, y)| x.bits() == y.bits()),
                "{field:?} in {}: the dispatched kernel differs from the portable one",
                T::NAME
            );
            assert!(a.iter().any(|x| *x != T::ZERO));
        }
    }

    /// The grid and constants of the f32 kernel tests: every term active.
    fn f32_test_problem() -> (Grid, Coefficients) {
        let params = ModelParams {
            zeta: -0.04,
            lambda: 0.01,
            ..ModelParams::default()
        };
        (Grid::new(24, 61, 24.0, 5.0), Coefficients::new(&params, 1e-3))
    }

    /// The largest difference of f32 rates `a` from f64 rates `b`, in units
    /// of f32 roundoff of the largest of `b`.
    fn error_units(a: &[f32], b: &[f64]) -> f64 {
        let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let worst = a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x.wide() - y).abs()));
        worst / (f32::UNIT_ROUNDOFF * scale)
    }

    /// The f32 kernel is the f64 one rounded: on a rough state (every term
    /// active, every wavenumber), its rates agree with the f64 rates of the
    /// same (rounded) state to within 16 units of f32 roundoff of each
    /// field's largest rate (measured: 1.8–3.1 units, w the largest, where
    /// bending's differences cancel). A wrong constant or a term dropped in
    /// only one precision is off by far more.
    #[test]
    fn the_f32_kernel_is_the_f64_kernel_rounded() {
        let (grid, coef) = f32_test_problem();
        let narrow: Fields<f32> = rough_state(grid, 0.3).cast();
        let wide: Fields<f64> = narrow.cast();
        let (mut r32, mut r64) = (Fields::<f32>::zeros(grid), Fields::<f64>::zeros(grid));
        assert!(Rhs::<f32>::new(grid, coef, 1).rates(&narrow, &mut r32));
        assert!(Rhs::<f64>::new(grid, coef, 1).rates(&wide, &mut r64));
        for field in Field::ALL {
            assert!(r64.get(field).iter().any(|x| *x != 0.0));
            let units = error_units(r32.get(field), r64.get(field));
            assert!(
                units <= 16.0,
                "{field:?}: f32 rates off by {units:.1} units of a largest rate"
            );
        }
    }

    /// The reason for [`reference`]: near the ordered state the f32 kernel
    /// about the state's mean order resolves a perturbation of 1e-5 to a
    /// few units of roundoff of its own rates (measured: 2.4 units), where
    /// the direct form (reference zero) loses it in the base stress `ζh q`
    /// in `1 − 2|q|²` and in `q_n + q_s` (measured: 2.5e4 units). Errors are of each
    /// field's largest f64 rate, at the same rounded state.
    #[test]
    fn the_f32_kernel_resolves_a_small_perturbation_of_the_ordered_state() {
        let (grid, coef) = f32_test_problem();
        let mut ordered = rough_state(grid, 1e-5);
        // On the ordered circle |q|² = ½, where the base rates vanish.
        for (q, base) in [(&mut ordered.q1, 0.4), (&mut ordered.q2, -(0.5f64 - 0.16).sqrt())] {
            q.iter_mut().for_each(|x| *x += base);
        }
        let narrow: Fields<f32> = ordered.cast();
        let wide: Fields<f64> = narrow.cast();
        let mut r64 = Fields::<f64>::zeros(grid);
        assert!(Rhs::<f64>::new(grid, coef, 1).rates(&wide, &mut r64));
        let worst_units = |q_ref: [f64; 2]| {
            let mut r32 = Fields::<f32>::zeros(grid);
            assert!(Rhs::<f32>::new(grid, coef, 1).about(q_ref).rates(&narrow, &mut r32));
            Field::ALL
                .iter()
                .map(|&field| error_units(r32.get(field), r64.get(field)))
                .fold(0.0f64, f64::max)
        };
        let (about_mean, direct) = (worst_units(reference::mean_order(&wide)), worst_units([0.0, 0.0]));
        eprintln!("f32 rates off by {about_mean:.1} units about the mean, {direct:.0} in the direct form");
        assert!(about_mean <= 16.0, "about the mean order: {about_mean:.1} units");
        assert!(
            direct > 1e3,
            "the direct form should lose the perturbation: {direct:.1} units"
        );
    }

    #[test]
    fn long_grids_get_four_strips_a_thread_and_short_ones_16_rows() {
        assert_eq!(strip_rows(614, 2), 77);
        assert_eq!(strip_rows(77, 2), 16);
        assert_eq!(strip_rows(8, 2), 8);
    }
}
