//! `fd2-rkc2`: the damped second-order Runge–Kutta–Chebyshev method of
//! Sommeijer, Shampine & Verwer (1998) on the same `fd2` right-hand side as
//! `fd2-euler`, so it solves the same semi-discrete system. With `s` stages
//! its stability interval on the negative real axis is `[−β(s), 0]`,
//! `β ≈ 0.653 s²`, against Euler's `[−2, 0]`: the stiff, dissipative linear
//! terms (bending, in-plane elasticity, Frank) no longer set the step.
//!
//! ```text
//! Y0 = yₙ,  Y1 = Y0 + μ̃₁ h F(Y0),
//! Yⱼ = (1 − μⱼ − νⱼ) Y0 + μⱼ Yⱼ₋₁ + νⱼ Yⱼ₋₂ + μ̃ⱼ h F(Yⱼ₋₁) + γ̃ⱼ h F(Y0),  yₙ₊₁ = Yₛ
//! ```
//!
//! with `ε = 2/13`, `w₀ = 1 + ε/s²`, `w₁ = T′ₛ(w₀)/T″ₛ(w₀)`,
//! `bⱼ = T″ⱼ(w₀)/T′ⱼ(w₀)²` (`b₀ = b₁ = b₂`), `aⱼ = 1 − bⱼTⱼ(w₀)`,
//! `μ̃₁ = b₁w₁`, `μⱼ = 2bⱼw₀/bⱼ₋₁`, `νⱼ = −bⱼ/bⱼ₋₂`, `μ̃ⱼ = 2bⱼw₁/bⱼ₋₁`,
//! `γ̃ⱼ = −aⱼ₋₁μ̃ⱼ`. The number of stages follows from the spectral radius of
//! the Jacobian, estimated once per run by a power iteration on the actual
//! right-hand side (fixed start vector and iteration count: deterministic).
//! Each stage is one fused sweep: the kernel's rates go straight into the
//! stage combination, with no full-size temporary.

use crate::stepping::{beyond_limit, Scheme, StepFailure, BLOWUP_LIMIT, C};
use model::{Field, Fields, PairSink, Real, Rhs, Sink};

/// Damping parameter of the stability polynomial.
const EPSILON: f64 = 2.0 / 13.0;
/// Margin on the estimated spectral radius.
const RHO_SAFETY: f64 = 1.2;

/// `(T_j, T'_j, T''_j)(x)` for `j = 0..=s`.
fn chebyshev(s: usize, x: f64) -> Vec<(f64, f64, f64)> {
    let mut t = vec![(1.0, 0.0, 0.0), (x, 1.0, 0.0)];
    for j in 2..=s {
        let (a, da, dda) = t[j - 1];
        let (b, db, ddb) = t[j - 2];
        t.push((
            2.0 * x * a - b,
            2.0 * a + 2.0 * x * da - db,
            4.0 * da + 2.0 * x * dda - ddb,
        ));
    }
    t
}

/// Stage coefficients of the `s`-stage method.
#[derive(Clone, Debug, PartialEq)]
pub struct Coefficients {
    pub s: usize,
    pub mu_tilde_1: f64,
    /// `(μⱼ, νⱼ, μ̃ⱼ, γ̃ⱼ)` for `j = 2..=s` (index `j − 2`).
    pub stages: Vec<(f64, f64, f64, f64)>,
    /// Real stability interval `β = (1 + w₀)/w₁`.
    pub beta: f64,
}

impl Coefficients {
    pub fn new(s: usize) -> Coefficients {
        assert!(s >= 2, "RKC2 needs at least 2 stages");
        let w0 = 1.0 + EPSILON / (s * s) as f64;
        let t = chebyshev(s, w0);
        let w1 = t[s].1 / t[s].2;
        let b: Vec<f64> = (0..=s)
            .map(|j| {
                if j < 2 {
                    t[2].2 / (t[2].1 * t[2].1)
                } else {
                    t[j].2 / (t[j].1 * t[j].1)
                }
            })
            .collect();
        let a: Vec<f64> = (0..=s).map(|j| 1.0 - b[j] * t[j].0).collect();
        let stages = (2..=s)
            .map(|j| {
                let mu = 2.0 * b[j] * w0 / b[j - 1];
                let nu = -b[j] / b[j - 2];
                let mt = 2.0 * b[j] * w1 / b[j - 1];
                (mu, nu, mt, -a[j - 1] * mt)
            })
            .collect();
        Coefficients {
            s,
            mu_tilde_1: b[1] * w1,
            stages,
            beta: (1.0 + w0) / w1,
        }
    }

    /// The fewest stages whose stability interval covers `dt·ρ`.
    pub(crate) fn for_stiffness(dt_rho: f64) -> Coefficients {
        let mut s = ((dt_rho / 0.653).sqrt().ceil() as usize).max(2);
        while Coefficients::new(s).beta < dt_rho {
            s += 1;
        }
        Coefficients::new(s)
    }

    /// The amplification `R(z)` of one step for `y′ = λy`, `z = hλ`, by the
    /// method's own stage recurrence (so it is exactly what a run does to a
    /// linear mode).
    pub fn amplification(&self, z: C) -> C {
        let y0 = C::ONE;
        let f0 = z * y0;
        let mut prev2 = y0;
        let mut prev = y0 + f0 * self.mu_tilde_1;
        for &(mu, nu, mt, gt) in &self.stages {
            let next = y0 * (1.0 - mu - nu) + prev * mu + prev2 * nu + z * prev * mt + f0 * gt;
            prev2 = prev;
            prev = next;
        }
        prev
    }
}

/// Writes `Yⱼ = c0·Y0 + μ·Yⱼ₋₁ + ν·Yⱼ₋₂ + μ̃h·F(Yⱼ₋₁) + γ̃h·F0` row by row
/// over the output row, which holds `Yⱼ₋₂` already from the third stage on:
/// `Yⱼ` takes the buffer of `Yⱼ₋₂`, which no later stage reads, and writing
/// over a row just read saves the write-allocate read of a fresh buffer (a
/// stage streams five arrays instead of six) and a third stage buffer. For
/// the second stage `Yⱼ₋₂ = Y0 = yₙ`, which must survive: `y2` holds it and
/// its row is first copied into the output row.
struct StageSink<'a, T: Real> {
    y0: &'a Fields<T>,
    y1: &'a Fields<T>,
    y2: Option<&'a Fields<T>>,
    f0: &'a Fields<T>,
    c: [T; 5],
}

impl<T: Real> StageSink<'_, T> {
    #[inline(always)]
    fn write(&self, f: Field, i: usize, rate: &[T], out: &mut [T]) -> bool {
        let ns = self.y0.grid.ns;
        let r = i * ns..(i + 1) * ns;
        if let Some(y2) = self.y2 {
            out.copy_from_slice(&y2.get(f)[r.clone()]);
        }
        combine(
            self.c,
            &self.y0.get(f)[r.clone()],
            &self.y1.get(f)[r.clone()],
            &self.f0.get(f)[r],
            rate,
            out,
        )
    }
}

/// One row of a stage, `out = c0·y0 + μ·y1 + ν·out + μ̃h·rate + γ̃h·f0` with
/// `out` holding `Yⱼ₋₂`; `false` if a value leaves the blow-up bound. The
/// one place the formula is written, for single stages and fused pairs
/// alike, so both give the same bits.
#[inline(always)]
fn combine<T: Real>(c: [T; 5], y0: &[T], y1: &[T], f0: &[T], rate: &[T], out: &mut [T]) -> bool {
    let n = out.len();
    let (a, b, d, rate) = (&y0[..n], &y1[..n], &f0[..n], &rate[..n]);
    let [c0, mu, nu, mth, gth] = c;
    let mut bad = 0u64;
    for j in 0..n {
        let x = c0 * a[j] + mu * b[j] + nu * out[j] + mth * rate[j] + gth * d[j];
        out[j] = x;
        bad |= beyond_limit(x);
    }
    bad == 0
}

/// Stages `j` and `j + 1` (`j ≥ 3`, so that `Yⱼ₋₂` is a stage buffer, not
/// `yₙ`) for [`Rhs::apply_pair`]: the same formula as [`StageSink`], with
/// the stage's input row handed in (the pair's halo rows live in the
/// kernel's buffers, not in a [`Fields`]).
struct PairStages<'a, T: Real> {
    y0: &'a Fields<T>,
    f0: &'a Fields<T>,
    c: [[T; 5]; 2],
}

impl<T: Real> PairSink<T> for PairStages<'_, T> {
    #[inline(always)]
    fn row(&self, stage: usize, f: Field, i: usize, input: &[T], rate: &[T], out: &mut [T]) -> bool {
        let ns = self.y0.grid.ns;
        let r = i * ns..(i + 1) * ns;
        combine(
            self.c[stage],
            &self.y0.get(f)[r.clone()],
            input,
            &self.f0.get(f)[r],
            rate,
            out,
        )
    }
}

impl<T: Real> Sink<T> for StageSink<'_, T> {
    #[inline(always)]
    fn q_row(&self, i: usize, [r1, r2]: [&[T]; 2], [o1, o2]: [&mut [T]; 2]) -> bool {
        self.write(Field::Q1, i, r1, o1) & self.write(Field::Q2, i, r2, o2)
    }
    #[inline(always)]
    fn uvw_row(&self, i: usize, [ru, rv, rw]: [&[T]; 3], [ou, ov, ow]: [&mut [T]; 3]) -> bool {
        self.write(Field::U, i, ru, ou) & self.write(Field::V, i, rv, ov) & self.write(Field::W, i, rw, ow)
    }
}

/// `out = a + k·b` over all fields, rows in parallel (each value is its own
/// arithmetic, so the thread count cannot change it).
fn axpy<T: Real>(out: &mut Fields<T>, a: &Fields<T>, k: f64, b: &Fields<T>) {
    use rayon::prelude::*;
    let k = T::of(k);
    let ns = out.grid.ns;
    for f in Field::ALL {
        let (a, b) = (a.get(f), b.get(f));
        out.get_mut(f).par_chunks_mut(ns).enumerate().for_each(|(i, o)| {
            let r = i * ns..(i + 1) * ns;
            for ((o, x), y) in o.iter_mut().zip(&a[r.clone()]).zip(&b[r]) {
                *o = *x + k * *y;
            }
        });
    }
}

fn norm(f: &Fields) -> f64 {
    Field::ALL
        .iter()
        .map(|&fl| f.get(fl).iter().map(|x| x * x).sum::<f64>())
        .sum::<f64>()
        .sqrt()
}

/// Spectral radius of the Jacobian of `rhs` at `y` by a nonlinear power
/// iteration on difference quotients `(F(y + δv) − F(y))/δ`.
pub(crate) fn spectral_radius(rhs: &Rhs, y: &Fields) -> f64 {
    let g = y.grid;
    let mut v = Fields::zeros(g);
    // A fixed, rough start vector: every wavenumber present, no randomness.
    for f in Field::ALL {
        for (k, x) in v.get_mut(f).iter_mut().enumerate() {
            *x = (((k * 7919 + f as usize * 104729) % 1013) as f64 / 1013.0) - 0.5;
        }
    }
    let (mut fy, mut fp, mut yp) = (Fields::zeros(g), Fields::zeros(g), Fields::zeros(g));
    rhs.rates(y, &mut fy);
    let scale = norm(y).max(1.0) * 1e-7;
    let mut rho = 0.0;
    for _ in 0..60 {
        let nv = norm(&v);
        axpy(&mut yp, y, scale / nv, &v);
        rhs.rates(&yp, &mut fp);
        for f in Field::ALL {
            for ((o, a), b) in v.get_mut(f).iter_mut().zip(fp.get(f)).zip(fy.get(f)) {
                *o = (a - b) / (scale / nv);
            }
        }
        rho = norm(&v) / nv;
    }
    rho
}

/// The spectral radius of [`spectral_radius`] for a state of either
/// precision, always in f64: the f32 scheme takes the stage count of the
/// f64 one from the same (rounded) state. (Difference quotients at the
/// f64 step of `1e-7·|y|` would be below f32's resolution.)
fn spectral_radius_of<T: Real>(rhs: &Rhs<T>, y: &Fields<T>) -> f64 {
    match (T::rhs_f64(rhs), T::fields_f64(y)) {
        (Some(rhs), Some(y)) => spectral_radius(rhs, y),
        _ => spectral_radius(&rhs.twin(), &y.cast()),
    }
}

/// Fixed-step RKC2; stages chosen from the spectral radius of the initial
/// state (see [`Scheme::prepare`]) and `dt`. In the precision `T` of its
/// state: `Rkc2<f32>` is `fd2-rkc2-f32`, whose error norm is formed in f64.
pub struct Rkc2<T: Real = f64> {
    coef: Option<(f64, Coefficients)>,
    /// Spectral radius (with margin) from `prepare`, or from the first
    /// state stepped when the scheme is driven without it.
    rho: Option<f64>,
    /// `F(yₙ)` and two alternating stage buffers.
    f0: Option<Fields<T>>,
    stage: Vec<Fields<T>>,
    /// `F` at the candidate of an adaptive attempt; becomes `F(yₙ)` of the
    /// next step when accepted (first same as last).
    f1: Option<Fields<T>>,
    /// Whether `f0` holds `F(state)` already.
    f0_valid: bool,
    /// Coefficients by stage count, so adaptive steps allocate only when a
    /// stage count first appears.
    by_stages: Vec<Option<Coefficients>>,
    /// After an accepted attempt: the stage buffer that holds the step's
    /// start `yₙ`, and its length `h` (then `f1` holds `F(yₙ)` and `f0`
    /// `F(yₙ₊₁)`), for [`Scheme::interpolate`].
    accepted: Option<(usize, f64)>,
    /// Every stage its own sweep, as before [`Rhs::apply_pair`]: the same
    /// bits, for benchmarks and the test that says so.
    single_stages: bool,
}

impl<T: Real> Default for Rkc2<T> {
    fn default() -> Self {
        Rkc2 {
            coef: None,
            rho: None,
            f0: None,
            stage: Vec::new(),
            f1: None,
            f0_valid: false,
            by_stages: Vec::new(),
            accepted: None,
            single_stages: false,
        }
    }
}

impl<T: Real> Rkc2<T> {
    /// The scheme with every stage its own sweep over memory instead of two
    /// stages fused (the default): the same values bit for bit, slower where
    /// memory binds; `cargo xtask bench` compares the two.
    pub fn with_single_stages() -> Rkc2<T> {
        Rkc2 {
            single_stages: true,
            ..Rkc2::default()
        }
    }

    /// The coefficients in use (after the first step).
    pub(crate) fn coefficients(&self) -> Option<&Coefficients> {
        self.coef.as_ref().map(|(_, c)| c)
    }
}

impl<T: Real> Scheme<T> for Rkc2<T> {
    fn stages(&self) -> Option<usize> {
        self.coefficients().map(|c| c.s)
    }

    fn prepare(&mut self, rhs: &Rhs<T>, initial: &Fields<T>, dt: f64) {
        let rho = spectral_radius_of(rhs, initial) * RHO_SAFETY;
        self.coef = Some((dt, Coefficients::for_stiffness(dt * rho)));
        self.rho = Some(rho);
        self.f0 = Some(Fields::zeros(initial.grid));
        self.f1 = Some(Fields::zeros(initial.grid));
        self.f0_valid = false;
        self.stage = (0..2).map(|_| Fields::zeros(initial.grid)).collect();
    }

    fn amplification(&self, z: C) -> C {
        self.coefficients().expect("prepared").amplification(z)
    }

    fn attempt(
        &mut self,
        rhs: &Rhs<T>,
        state: &mut Fields<T>,
        next: &mut Fields<T>,
        dt: f64,
        tol: f64,
    ) -> Option<Result<f64, StepFailure>> {
        if self.f0.as_ref().is_none_or(|f| f.grid != state.grid) {
            self.prepare(rhs, state, dt);
        }
        let rho = self.rho.expect("set by prepare");
        let s = Coefficients::for_stiffness(dt * rho).s;
        if self.by_stages.len() <= s {
            self.by_stages.resize(s + 1, None);
        }
        let coef = self.by_stages[s].get_or_insert_with(|| Coefficients::new(s)).clone();
        self.coef = Some((dt, coef));
        self.accepted = None;
        let Ok(k) = self.stages_into(rhs, state, next, dt, !self.f0_valid) else {
            return Some(Err(StepFailure));
        };
        // Error estimate of Sommeijer, Shampine & Verwer (1998):
        // est = (12(yₙ − yₙ₊₁) + 6h(F(yₙ) + F(yₙ₊₁)))/15.
        let f1 = self.f1.as_mut().expect("set by prepare");
        if !rhs.rates(&self.stage[k], f1) {
            next.clone_from(&self.stage[k]);
            return Some(Err(StepFailure));
        }
        let err = weighted_error(state, &self.stage[k], self.f0.as_ref().expect("set"), f1, dt, tol);
        if err <= 1.0 {
            std::mem::swap(state, &mut self.stage[k]);
            std::mem::swap(&mut self.f0, &mut self.f1);
            self.f0_valid = true;
            self.accepted = Some((k, dt));
        } else {
            self.f0_valid = true; // F(yₙ) is still the state's
        }
        Some(Ok(err))
    }

    fn step(&mut self, rhs: &Rhs<T>, state: &mut Fields<T>, next: &mut Fields<T>, dt: f64) -> Result<(), StepFailure> {
        if self.f0.as_ref().is_none_or(|f| f.grid != state.grid) {
            self.prepare(rhs, state, dt);
        }
        if self.coef.as_ref().is_none_or(|(h, _)| *h != dt) {
            let rho = self.rho.expect("set by prepare");
            self.coef = Some((dt, Coefficients::for_stiffness(dt * rho)));
        }
        self.accepted = None;
        let k = self.stages_into(rhs, state, next, dt, true)?;
        std::mem::swap(state, &mut self.stage[k]);
        self.f0_valid = false;
        Ok(())
    }

    fn dense_output(&self) -> bool {
        true
    }

    fn rate_after_step(&self) -> Option<&Fields<T>> {
        self.accepted.and(self.f0.as_ref())
    }

    /// The cubic Hermite interpolant through `yₙ, F(yₙ)` and `yₙ₊₁, F(yₙ₊₁)`,
    /// the dense output of Sommeijer, Shampine & Verwer's RKC code: third
    /// order locally, beyond the method's second, and free, since the error
    /// estimate already needs `F(yₙ₊₁)`.
    fn interpolate(&self, state: &Fields<T>, theta: f64, out: &mut Fields<T>) {
        use rayon::prelude::*;
        let (k, h) = self.accepted.expect("interpolate follows an accepted attempt");
        let (y0, f0, f1) = (
            &self.stage[k],
            self.f1.as_ref().expect("set by prepare"),
            self.f0.as_ref().expect("set by prepare"),
        );
        // The ends exactly (the polynomial gives them up to the sign of zero).
        if theta == 0.0 || theta == 1.0 {
            out.clone_from(if theta == 0.0 { y0 } else { state });
            return;
        }
        let (t2, t3) = (theta * theta, theta * theta * theta);
        let c = [
            2.0 * t3 - 3.0 * t2 + 1.0,
            h * (t3 - 2.0 * t2 + theta),
            3.0 * t2 - 2.0 * t3,
            h * (t3 - t2),
        ]
        .map(T::of);
        let ns = state.grid.ns;
        for f in Field::ALL {
            let (a, b, p, q) = (y0.get(f), f0.get(f), state.get(f), f1.get(f));
            out.get_mut(f).par_chunks_mut(ns).enumerate().for_each(|(i, row)| {
                let r = i * ns..(i + 1) * ns;
                let (a, b, p, q) = (&a[r.clone()], &b[r.clone()], &p[r.clone()], &q[r]);
                for j in 0..ns {
                    row[j] = c[0] * a[j] + c[1] * b[j] + c[2] * p[j] + c[3] * q[j];
                }
            });
        }
    }
}

impl<T: Real> Rkc2<T> {
    /// Runs the stages of one step of `dt` from `state` with the current
    /// coefficients; returns the index of the stage buffer holding `yₙ₊₁`.
    /// Recomputes `F(yₙ)` unless told it is current.
    fn stages_into(
        &mut self,
        rhs: &Rhs<T>,
        state: &Fields<T>,
        next: &mut Fields<T>,
        dt: f64,
        fresh_f0: bool,
    ) -> Result<usize, StepFailure> {
        let (_, c) = self.coef.as_ref().expect("set by the caller");
        let f0 = self.f0.as_mut().expect("set by prepare");
        if fresh_f0 && !rhs.rates(state, f0) {
            next.clone_from(f0);
            return Err(StepFailure);
        }
        let f0 = &*f0;
        // Y1 = yₙ + μ̃₁ h F0 into buffer 0; Y2 into buffer 1 (its Yⱼ₋₂ is Y0 =
        // yₙ, which must survive); from Y3 on each stage overwrites its
        // Yⱼ₋₂, so the two buffers alternate.
        axpy(&mut self.stage[0], state, c.mu_tilde_1 * dt, f0);
        // `c0 = 1 − μ − ν` from the rounded `μ, ν`, so that the stage keeps a
        // uniform state uniform to `u·|c0|` rather than `u`: rounded
        // independently, the three weights of `Y0, Yⱼ₋₁, Yⱼ₋₂` summed to
        // `1 ± u` in f32, a per-stage amplification error that biased every
        // measured f32 growth rate by ~`s·u/dt` (3e-5 of σ in the physics
        // tests; 2e-6 once consistent). Exact in f64: the same values as
        // `1 − μ − ν`.
        let coef = |&(mu, nu, mt, gt): &(f64, f64, f64, f64)| {
            let (mu, nu) = (T::of(mu), T::of(nu));
            [
                T::of(1.0 - mu.wide() - nu.wide()),
                mu,
                nu,
                T::of(mt * dt),
                T::of(gt * dt),
            ]
        };
        let mut j = 0;
        while j < c.stages.len() {
            // Stage j + 2 reads Yⱼ₊₁ from buffer j % 2 and writes buffer (j + 1) % 2.
            let (first, second) = self.stage.split_at_mut(1);
            let (y1, target) = if j % 2 == 0 {
                (&mut first[0], &mut second[0])
            } else {
                (&mut second[0], &mut first[0])
            };
            if j >= 1 && j + 1 < c.stages.len() && !self.single_stages {
                // Stages j + 2 and j + 3 in one sweep: Yⱼ₊₂ over `target`
                // (which holds Yⱼ), then Yⱼ₊₃ over `y1`; the buffers end as
                // two single stages leave them.
                let pair = PairStages {
                    y0: state,
                    f0,
                    c: [coef(&c.stages[j]), coef(&c.stages[j + 1])],
                };
                if !rhs.apply_pair(y1, target, &pair) {
                    let bad = if target.find_bad(BLOWUP_LIMIT).is_some() {
                        target
                    } else {
                        y1
                    };
                    next.clone_from(bad);
                    return Err(StepFailure);
                }
                j += 2;
                continue;
            }
            let sink = StageSink {
                y0: state,
                y1,
                y2: (j == 0).then_some(state),
                f0,
                c: coef(&c.stages[j]),
            };
            if !rhs.apply(y1, target, &sink) {
                next.clone_from(target);
                return Err(StepFailure);
            }
            j += 1;
        }
        Ok(c.stages.len() % 2)
    }
}

/// `sqrt(mean((est/(tol·(1 + max(|yₙ|, |yₙ₊₁|))))²))` over every value, summed
/// by rows in order so the result does not depend on the thread count.
/// A row's terms are formed by a vectorised loop into a buffer and then
/// added in order (fields, then columns), the sum a point-by-point loop
/// forms, bit for bit (test `the_error_norm_is_the_plain_one`).
fn weighted_error<T: Real>(y0: &Fields<T>, y1: &Fields<T>, f0: &Fields<T>, f1: &Fields<T>, dt: f64, tol: f64) -> f64 {
    use rayon::prelude::*;
    let g = y0.grid;
    let ns = g.ns;
    let rows: Vec<f64> = (0..g.nz)
        .into_par_iter()
        .map_init(
            || vec![0.0; ns],
            |buf, i| {
                let mut acc = 0.0;
                for f in Field::ALL {
                    let r = i * ns..(i + 1) * ns;
                    let rows = [y0, y1, f0, f1].map(|x| &x.get(f)[r.clone()]);
                    error_terms(rows, dt, tol, buf);
                    acc = buf.iter().fold(acc, |acc, t| acc + t);
                }
                acc
            },
        )
        .collect();
    (rows.iter().sum::<f64>() / (5 * g.len()) as f64).sqrt()
}

/// The squared weighted error estimates of one row of one field into `out`
/// (not inlined: `out` stays a no-alias argument, so the loop vectorises).
#[inline(never)]
fn error_terms<T: Real>([a, b, c, d]: [&[T]; 4], dt: f64, tol: f64, out: &mut [f64]) {
    let n = out.len();
    let (a, b, c, d) = (&a[..n], &b[..n], &c[..n], &d[..n]);
    for j in 0..n {
        // In f64 whatever the state's type: `yₙ − yₙ₊₁` is formed from the
        // widened values, exact, so an f32 state's estimate is not rounded twice.
        let (a, b, c, d) = (a[j].wide(), b[j].wide(), c[j].wide(), d[j].wide());
        let est = (12.0 * (a - b) + 6.0 * dt * (c + d)) / 15.0;
        let w = tol * (1.0 + a.abs().max(b.abs()));
        out[j] = (est / w) * (est / w);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stepping::C;

    /// The error norm as first written, before it was vectorised: one point at
    /// a time into one running sum.
    fn plain_weighted_error(y0: &Fields, y1: &Fields, f0: &Fields, f1: &Fields, dt: f64, tol: f64) -> f64 {
        let g = y0.grid;
        let ns = g.ns;
        let rows: Vec<f64> = (0..g.nz)
            .map(|i| {
                let mut acc = 0.0;
                for f in Field::ALL {
                    let r = i * ns..(i + 1) * ns;
                    let (a, b, c, d) = (
                        &y0.get(f)[r.clone()],
                        &y1.get(f)[r.clone()],
                        &f0.get(f)[r.clone()],
                        &f1.get(f)[r],
                    );
                    for j in 0..ns {
                        let est = (12.0 * (a[j] - b[j]) + 6.0 * dt * (c[j] + d[j])) / 15.0;
                        let w = tol * (1.0 + a[j].abs().max(b[j].abs()));
                        acc += (est / w) * (est / w);
                    }
                }
                acc
            })
            .collect();
        (rows.iter().sum::<f64>() / (5 * g.len()) as f64).sqrt()
    }

    /// Fused stage pairs against single stages, bit for bit, over fixed
    /// steps with odd and even stage counts (2 to 9 stages: stage 2 alone,
    /// then pairs, and a last single stage when the count is odd) and over
    /// adaptive attempts, accepted and rejected, with their FSAL rates.
    #[test]
    fn fused_pairs_give_the_bits_of_single_stages() {
        let grid = model::Grid::new(24, 32, 24.0, 10.0);
        let params = model::ModelParams {
            zeta: -0.04,
            lambda: 0.01,
            ..model::ModelParams::default()
        };
        let rhs = Rhs::new(
            grid,
            model::Coefficients::new(&params, 0.0),
            rayon::current_num_threads(),
        );
        let mut start = Fields::zeros(grid);
        for (n, fl) in Field::ALL.iter().enumerate() {
            for (k, x) in start.get_mut(*fl).iter_mut().enumerate() {
                let base = [0.0, 0.0, 0.0, 0.0, std::f64::consts::FRAC_1_SQRT_2][n];
                *x = base + 1e-2 * (((k * 7919 + n * 104729) % 1013) as f64 / 1013.0 - 0.5);
            }
        }
        let same = |a: &Fields, b: &Fields| {
            Field::ALL
                .iter()
                .all(|&f| a.get(f).iter().zip(b.get(f)).all(|(x, y)| x.to_bits() == y.to_bits()))
        };
        let mut counts = Vec::new();
        for dt in [0.3, 0.6, 1.0, 2.0, 5.0, 9.0] {
            let (mut fused, mut single) = (Rkc2::default(), Rkc2::with_single_stages());
            let (mut a, mut b) = (start.clone(), start.clone());
            let mut next = Fields::zeros(grid);
            for _ in 0..3 {
                fused.step(&rhs, &mut a, &mut next, dt).expect("stable");
                single.step(&rhs, &mut b, &mut next, dt).expect("stable");
            }
            counts.push(fused.stages().expect("stepped"));
            assert!(
                same(&a, &b),
                "dt = {dt}, {} stages: the fused pairs differ",
                counts.last().unwrap()
            );
            for tol in [1e-3, 1e-9] {
                let (ra, rb) = (
                    fused
                        .attempt(&rhs, &mut a, &mut next, dt, tol)
                        .expect("adaptive")
                        .expect("finite"),
                    single
                        .attempt(&rhs, &mut b, &mut next, dt, tol)
                        .expect("adaptive")
                        .expect("finite"),
                );
                assert_eq!(ra.to_bits(), rb.to_bits(), "dt = {dt}, tolerance {tol}: error norms");
                assert!(same(&a, &b), "dt = {dt}, tolerance {tol}: states");
            }
        }
        assert!(
            counts.iter().any(|s| s % 2 == 1) && counts.iter().any(|s| s % 2 == 0) && counts.iter().any(|&s| s >= 6),
            "stage counts {counts:?}"
        );
    }

    #[test]
    fn the_error_norm_is_the_plain_one() {
        let grid = model::Grid::new(23, 31, 17.0, 4.3);
        let field = |seed: usize, scale: f64| {
            let mut f = Fields::zeros(grid);
            for (n, fl) in Field::ALL.iter().enumerate() {
                for (k, x) in f.get_mut(*fl).iter_mut().enumerate() {
                    *x = scale * (((k * 7919 + n * 104729 + seed * 31) % 1013) as f64 / 1013.0 - 0.5);
                }
            }
            f
        };
        let (y0, y1, f0, f1) = (field(0, 1.0), field(1, 1.0), field(2, 3.0), field(3, 3.0));
        for dt in [0.1, 7.3] {
            let (a, b) = (
                weighted_error(&y0, &y1, &f0, &f1, dt, 1e-5),
                plain_weighted_error(&y0, &y1, &f0, &f1, dt, 1e-5),
            );
            assert_eq!(a.to_bits(), b.to_bits(), "dt = {dt}: {a:e} vs {b:e}");
        }
    }

    #[test]
    fn stability_interval_grows_like_0653_s_squared() {
        for s in [2, 5, 10, 20, 40] {
            let c = Coefficients::new(s);
            let (beta, ratio) = (c.beta, c.beta / (s * s) as f64);
            // β/s² rises from 0.49 (s = 2) towards its asymptote 0.653.
            assert!(ratio > 0.45 && ratio < 0.66, "s = {s}: β = {beta}");
            if s >= 20 {
                assert!((ratio - 0.653).abs() < 0.01, "s = {s}: β/s² = {ratio}");
            }
            // |R| ≤ 1 on the whole interval, and R is second order at 0.
            for k in 0..=400 {
                let z = C {
                    re: -beta * k as f64 / 400.0,
                    im: 0.0,
                };
                assert!(c.amplification(z).norm() <= 1.0 + 1e-12, "s = {s}, z = {}", z.re);
            }
            let z = 1e-3;
            let r = c.amplification(C { re: z, im: 0.0 }).re;
            assert!(
                (r - (1.0 + z + z * z / 2.0)).abs() < 1e-9 * 50.0,
                "s = {s}: R(z) − e^z = {}",
                r - z.exp()
            );
        }
    }
}
