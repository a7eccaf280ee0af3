//! `cargo xtask bench --exponential RESULT.h5`: the measurement that decides
//! whether an exponential integrator on the Fourier-diagonal linear part of
//! fd2 can beat adaptive `fd2-rkc2` (docs/solver.md, "Why there is
//! no exponential integrator").
//!
//! On the doubly periodic grid the linearisation of fd2 about the uniform
//! ordered state is one `5 × 5` block per discrete mode (docs/model.md §5,
//! `linear::discrete::operator`). Splitting `F(x) = L x + N(x)` with that `L`
//! makes bending, membrane and Frank stiffness exact, and leaves in `N` what
//! the pattern adds: the von Kármán terms of large slopes and the director's
//! local deviation from the uniform state. ETD2RK (Cox & Matthews 2002) is
//! explicit in `N`, so its step is bounded by `N`'s spectrum at the
//! saturated state, which this measures three ways: the split itself (its
//! `N` must vanish to first order at the uniform state), the spectral radius
//! of `∂N` at a saved state, and ETD2RK runs from that state.

use anyhow::{bail, Context as _, Result};
use linear::discrete::{operator, Spacing, Symbols};
use model::{Coefficients, Field, Fields, Grid, ModelParams, Rhs};
use nalgebra::{Matrix5, SMatrix};
use rayon::prelude::*;
use realfft::RealFftPlanner;
use rustfft::num_complex::Complex64 as Cx;
use rustfft::{Fft, FftPlanner};
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

/// Real 2D transforms of a row-major `nz × ns` array: real-to-complex
/// along `s`, complex along `z`, the spectrum stored by column `n` of
/// `ns/2 + 1`, then mode `m` (so the `z` transforms run on contiguous data).
struct RealFft2 {
    nz: usize,
    ns: usize,
    r2c: Arc<dyn realfft::RealToComplex<f64>>,
    c2r: Arc<dyn realfft::ComplexToReal<f64>>,
    col_f: Arc<dyn Fft<f64>>,
    col_i: Arc<dyn Fft<f64>>,
}

impl RealFft2 {
    fn new(nz: usize, ns: usize) -> RealFft2 {
        let mut rp = RealFftPlanner::<f64>::new();
        let mut cp = FftPlanner::new();
        RealFft2 {
            nz,
            ns,
            r2c: rp.plan_fft_forward(ns),
            c2r: rp.plan_fft_inverse(ns),
            col_f: cp.plan_fft_forward(nz),
            col_i: cp.plan_fft_inverse(nz),
        }
    }

    fn half(&self) -> usize {
        self.ns / 2 + 1
    }

    /// The unnormalised forward transform.
    fn forward(&self, x: &[f64]) -> Vec<Cx> {
        let (nz, ns, h) = (self.nz, self.ns, self.half());
        let mut rows = vec![Cx::new(0.0, 0.0); nz * h];
        rows.par_chunks_mut(h).zip(x.par_chunks(ns)).for_each(|(o, r)| {
            let mut r = r.to_vec();
            self.r2c.process(&mut r, o).expect("row lengths match the plan");
        });
        let mut spec = vec![Cx::new(0.0, 0.0); nz * h];
        spec.par_chunks_mut(nz).enumerate().for_each(|(j, c)| {
            for (i, x) in c.iter_mut().enumerate() {
                *x = rows[i * h + j];
            }
            self.col_f.process(c);
        });
        spec
    }

    /// The inverse of [`RealFft2::forward`], normalised, into `out`.
    fn inverse(&self, spec: &[Cx], out: &mut [f64]) {
        let (nz, ns, h) = (self.nz, self.ns, self.half());
        let mut cols = spec.to_vec();
        cols.par_chunks_mut(nz).for_each(|c| self.col_i.process(c));
        let k = 1.0 / (nz * ns) as f64;
        out.par_chunks_mut(ns).enumerate().for_each(|(i, o)| {
            let mut row: Vec<Cx> = (0..h).map(|j| cols[j * nz + i] * k).collect();
            // Bins 0 and ns/2 of a real row are real; what is left there is rounding.
            row[0].im = 0.0;
            if ns % 2 == 0 {
                row[h - 1].im = 0.0;
            }
            self.c2r.process(&mut row, o).expect("row lengths match the plan");
        });
    }
}

/// The five fields' spectra, in `Field::ALL` order.
type Spectra = [Vec<Cx>; 5];

/// One real `5 × 5` matrix per mode in [`RealFft2`]'s layout, acting on
/// `(ũ, ṽ, ŵ, q̂1, q̂2)` with `û = i ũ`, `v̂ = i ṽ` (`linear::discrete`'s
/// convention, which makes the blocks real).
struct ModeBlocks {
    blocks: Vec<Matrix5<f64>>,
}

impl ModeBlocks {
    /// `L`: the fd2 linearisation about the uniform state `q0 (cos 2ψ, sin 2ψ)`.
    fn linearisation(p: &ModelParams, grid: Grid, q0: f64, psi: f64) -> ModeBlocks {
        let (nz, h) = (grid.nz, grid.ns / 2 + 1);
        let sp = Spacing {
            dz: grid.dz(),
            ds: grid.ds(),
            lz: grid.lz,
        };
        let signed = |k: usize, n: usize| if k <= n / 2 { k as i64 } else { k as i64 - n as i64 };
        let blocks = (0..nz * h)
            .into_par_iter()
            .map(|idx| {
                let (j, i) = (idx / nz, idx % nz);
                operator(p, q0, psi, &Symbols::fd2(&sp, p.R, signed(i, nz), j as i64))
            })
            .collect();
        ModeBlocks { blocks }
    }

    /// `h φ₁(hL)` and `h φ₂(hL)` of every block, from the exponential of the
    /// augmented `15 × 15` matrix `[[hL, I, 0], [0, 0, I], [0, 0, 0]]`, whose
    /// first block row is `[e^{hL}, φ₁(hL), φ₂(hL)]` (Higham 2008, §10.7.4).
    fn phi(&self, h: f64) -> (ModeBlocks, ModeBlocks) {
        let pairs: Vec<(Matrix5<f64>, Matrix5<f64>)> = self
            .blocks
            .par_iter()
            .map(|m| {
                let mut a = SMatrix::<f64, 15, 15>::zeros();
                for r in 0..5 {
                    for c in 0..5 {
                        a[(r, c)] = h * m[(r, c)];
                    }
                    a[(r, 5 + r)] = 1.0;
                    a[(5 + r, 10 + r)] = 1.0;
                }
                let e = a.exp();
                let block = |c0: usize| Matrix5::from_fn(|r, c| h * e[(r, c0 + c)]);
                (block(5), block(10))
            })
            .collect();
        let (p1, p2) = pairs.into_iter().unzip();
        (ModeBlocks { blocks: p1 }, ModeBlocks { blocks: p2 })
    }

    /// `y = D B D⁻¹ x` per mode, `D = diag(i, i, 1, 1, 1)`.
    fn apply(&self, x: &Spectra) -> Spectra {
        let i_ = Cx::new(0.0, 1.0);
        let per_mode: Vec<[Cx; 5]> = (0..self.blocks.len())
            .into_par_iter()
            .map(|k| {
                let xt = [x[0][k] * -i_, x[1][k] * -i_, x[2][k], x[3][k], x[4][k]];
                let b = &self.blocks[k];
                let y: [Cx; 5] = std::array::from_fn(|r| (0..5).map(|c| xt[c] * b[(r, c)]).sum());
                [y[0] * i_, y[1] * i_, y[2], y[3], y[4]]
            })
            .collect();
        std::array::from_fn(|f| per_mode.iter().map(|y| y[f]).collect())
    }
}

/// What the measurement needs of fd2 and the split.
struct Split {
    rhs: Rhs,
    fft: RealFft2,
    l: ModeBlocks,
}

impl Split {
    fn forward(&self, f: &Fields) -> Spectra {
        Field::ALL.map(|k| self.fft.forward(f.get(k)))
    }

    fn inverse(&self, s: &Spectra, out: &mut Fields) {
        for (k, spec) in Field::ALL.iter().zip(s) {
            self.fft.inverse(spec, out.get_mut(*k));
        }
    }

    fn rates(&self, x: &Fields) -> Fields {
        let mut r = Fields::zeros(x.grid);
        self.rhs.rates(x, &mut r);
        r
    }

    /// `L v`.
    fn linear(&self, v: &Fields) -> Fields {
        let mut out = Fields::zeros(v.grid);
        self.inverse(&self.l.apply(&self.forward(v)), &mut out);
        out
    }

    /// `∂F(x) v` by central differences (`F` is a cubic polynomial: the
    /// error is `O(ε²)` relative).
    fn jacobian(&self, x: &Fields, v: &Fields) -> Fields {
        let eps = 1e-6 * rms(x).max(1.0) / rms(v);
        let plus = self.rates(&lin(1.0, x, eps, v));
        let minus = self.rates(&lin(1.0, x, -eps, v));
        lin(0.5 / eps, &plus, -0.5 / eps, &minus)
    }

    /// One ETD2RK step of `h` (Cox & Matthews 2002, eq. (22)) with
    /// `p1 = hφ₁(hL)`, `p2 = hφ₂(hL)`; `x̂` is the state's spectrum, kept
    /// between steps so that each step costs two rate evaluations, ten
    /// forward and ten inverse transforms. With `e^{hL} = I + hLφ₁(hL)`:
    /// `â = x̂ + p1 F̂(x)`, `x̂′ = â + p2 (F̂(a) − F̂(x) − L(â − x̂))`.
    fn etd2rk(&self, p1: &ModeBlocks, p2: &ModeBlocks, x: &mut Fields, xs: &mut Spectra) {
        let fx = self.forward(&self.rates(x));
        let inc = p1.apply(&fx);
        let a_s: Spectra = std::array::from_fn(|k| add(&xs[k], 1.0, &inc[k]));
        let mut a = Fields::zeros(x.grid);
        self.inverse(&a_s, &mut a);
        let fa = self.forward(&self.rates(&a));
        let l_inc = self.l.apply(&inc);
        let d: Spectra = std::array::from_fn(|k| {
            fa[k]
                .iter()
                .zip(&fx[k])
                .zip(&l_inc[k])
                .map(|((a, b), c)| a - b - c)
                .collect()
        });
        let corr = p2.apply(&d);
        *xs = std::array::from_fn(|k| add(&a_s[k], 1.0, &corr[k]));
        self.inverse(xs, x);
    }
}

fn add(a: &[Cx], k: f64, b: &[Cx]) -> Vec<Cx> {
    a.iter().zip(b).map(|(x, y)| x + y * k).collect()
}

/// `a x + b y`.
fn lin(a: f64, x: &Fields, b: f64, y: &Fields) -> Fields {
    let mut o = Fields::zeros(x.grid);
    for k in Field::ALL {
        for ((o, x), y) in o.get_mut(k).iter_mut().zip(x.get(k)).zip(y.get(k)) {
            *o = a * x + b * y;
        }
    }
    o
}

fn rms(f: &Fields) -> f64 {
    let s: f64 = Field::ALL
        .iter()
        .map(|k| f.get(*k).iter().map(|x| x * x).sum::<f64>())
        .sum();
    (s / (5 * f.grid.len()) as f64).sqrt()
}

/// A deterministic state of uniform noise in `[−½, ½)`.
fn noise(grid: Grid, seed: u64) -> Fields {
    let mut f = Fields::zeros(grid);
    let mut s = seed;
    for k in Field::ALL {
        for x in f.get_mut(k).iter_mut() {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            *x = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        }
    }
    f
}

/// `|A v| / |v|` after `iters` power iterations: the spectral radius of `A`.
fn spectral_radius(grid: Grid, iters: usize, op: impl Fn(&Fields) -> Fields) -> f64 {
    let mut v = noise(grid, 7);
    let mut growth = 0.0;
    for _ in 0..iters {
        let y = op(&v);
        growth = rms(&y) / rms(&v);
        v = lin(1.0 / rms(&y), &y, 0.0, &y);
    }
    growth
}

/// The uniform state `q0 (cos 2ψ, sin 2ψ)` that frame 0 of a run starts
/// from, as `(q0, ψ)`: the means of its `q1, q2`.
fn base_state(initial: &Fields) -> (f64, f64) {
    let n = initial.grid.len() as f64;
    let q1 = initial.q1.iter().sum::<f64>() / n;
    let q2 = initial.q2.iter().sum::<f64>() / n;
    (q1.hypot(q2), 0.5 * q2.atan2(q1))
}

fn best_of(n: usize, mut f: impl FnMut()) -> f64 {
    (0..n)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

/// A saved simulation state and the split about its initial uniform state.
struct Measured {
    grid: Grid,
    state: Fields,
    t_state: f64,
    q0: f64,
    psi: f64,
    split: Split,
}

/// The measurement from a saved state of a simulation result.
pub(crate) fn run(result: &Path, steps: &[f64], span: f64) -> Result<i32> {
    let reader = store::ResultReader::open(result)?;
    let m = load(result, &reader)?;
    costs(&m, &reader)?;
    split_check(&m);
    accuracy(&m, steps, span)?;
    Ok(0)
}

/// The last frame of `result`, and the split linearised about its first.
fn load(result: &Path, reader: &store::ResultReader) -> Result<Measured> {
    let sim = results::simulation::Run::open(reader)?;
    let grid = sim.grid();
    let params = results::simulation::model_params(reader)?;
    let frame = |k: isize| -> Result<Fields> {
        let mut f = Fields::zeros(grid);
        for field in Field::ALL {
            *f.get_mut(field) = sim.frame(field, k)?;
        }
        Ok(f)
    };
    let (initial, state) = (frame(0)?, frame(-1)?);
    let t_state = *sim.times().last().context("a result without frames")?;
    let (q0, psi) = base_state(&initial);
    if q0 < 1e-3 {
        bail!("{}: the initial nematic is disordered (q0 = {q0:.1e}); the split linearises about an ordered uniform state", result.display());
    }
    let pressure = solver::run::resolve_pressure(&params, &initial);
    let split = Split {
        rhs: Rhs::new(grid, Coefficients::new(&params, pressure), rayon::current_num_threads()),
        fft: RealFft2::new(grid.nz, grid.ns),
        l: ModeBlocks::linearisation(&params, grid, q0, psi),
    };
    println!(
        "exponential-split measurement: {} × {} grid, ζ = {}, λ = {}, split about q0 = {q0:.4}, ψ = {:.1}°",
        grid.nz,
        grid.ns,
        params.zeta,
        params.lambda,
        psi.to_degrees()
    );
    Ok(Measured {
        grid,
        state,
        t_state,
        q0,
        psi,
        split,
    })
}

/// What one step's pieces cost: the rates, real 2-D transforms at three
/// sizes, the floor of an ETD2RK step, and the result's own run.
fn costs(m: &Measured, reader: &store::ResultReader) -> Result<()> {
    let grid = m.grid;
    println!(
        "  cost of one piece ({} thread(s), best of 5):",
        rayon::current_num_threads()
    );
    let rate_s = best_of(5, || {
        std::hint::black_box(m.split.rates(&m.state));
    });
    println!("    fd2 rates at {}×{}: {:.2} ms", grid.nz, grid.ns, rate_s * 1e3);
    let mut fft_s = f64::NAN;
    for n in [grid.ns, 616, 640] {
        let f2 = RealFft2::new(n, n);
        let x = noise(Grid::new(n, n, n as f64, 100.0), 3).u;
        let mut back = vec![0.0; x.len()];
        let fwd = best_of(5, || {
            std::hint::black_box(f2.forward(&x));
        });
        let spec = f2.forward(&x);
        let inv = best_of(5, || f2.inverse(&spec, &mut back));
        if n == grid.ns {
            fft_s = 0.5 * (fwd + inv);
        }
        println!(
            "    real 2D FFT {n}×{n}: forward {:.2} ms, inverse {:.2} ms ({:.2} ns a point each way)",
            fwd * 1e3,
            inv * 1e3,
            0.5 * (fwd + inv) * 1e9 / (n * n) as f64
        );
    }
    let step_floor = 2.0 * rate_s + 20.0 * fft_s;
    println!(
        "    an ETD2RK step at {}×{} costs at least 2 rates + 20 transforms = {:.1} ms",
        grid.nz,
        grid.ns,
        step_floor * 1e3
    );
    if reader.has_attr("/", "wall_time_s") && reader.has_attr("/", "steps") {
        let (wall, t_end, n) = (
            reader.attr_f64("wall_time_s")?,
            reader.attr_f64("t_end")?,
            reader.attr_u64("steps")?,
        );
        println!(
            "    this result's own run ({}): {n} steps in {wall:.0} s, {:.2} ms per unit of model time",
            reader.attr_str("scheme")?,
            wall / t_end * 1e3
        );
    }
    Ok(())
}

/// Whether L is the linearisation at the uniform state, and the spectral
/// radii of L, ∂F and what the split leaves to the explicit part.
fn split_check(m: &Measured) {
    let (grid, split, state) = (m.grid, &m.split, &m.state);
    let uniform = {
        let mut f = Fields::zeros(grid);
        f.q1.iter_mut().for_each(|x| *x = m.q0 * (2.0 * m.psi).cos());
        f.q2.iter_mut().for_each(|x| *x = m.q0 * (2.0 * m.psi).sin());
        f
    };
    let v = noise(grid, 1);
    let (jv, lv) = (split.jacobian(&uniform, &v), split.linear(&v));
    println!(
        "  the split at the uniform state: |∂F v − L v| / |∂F v| = {:.1e} (noise v; finite differences)",
        rms(&lin(1.0, &jv, -1.0, &lv)) / rms(&jv)
    );
    let rho_l = spectral_radius(grid, 60, |v| split.linear(v));
    let rho_f = spectral_radius(grid, 60, |v| split.jacobian(state, v));
    let rho_n = spectral_radius(grid, 60, |v| {
        lin(1.0, &split.jacobian(state, v), -1.0, &split.linear(v))
    });
    println!(
        "  spectral radii (60 power iterations) at the last frame (t = {}): L {rho_l:.3}, ∂F {rho_f:.3}, ∂N = ∂F − L {rho_n:.3}",
        m.t_state
    );
}

/// ETD2RK at each step `h` over `span` against fd2-rkc2 at dt = 1 (its
/// error ∝ dt²: 2500× below that of dt = 50), beside what the paper
/// profile's dt = 50 gives.
fn accuracy(m: &Measured, steps: &[f64], span: f64) -> Result<()> {
    let (grid, split, state) = (m.grid, &m.split, &m.state);
    let rkc = |dt: f64| -> Result<(Fields, f64)> {
        let mut scheme = solver::scheme::by_name("fd2-rkc2").context("fd2-rkc2 is registered")?;
        let (mut x, mut next) = (state.clone(), Fields::zeros(grid));
        scheme.prepare(&split.rhs, &x, dt);
        let n = (span / dt).round().max(1.0) as usize;
        let t0 = Instant::now();
        for _ in 0..n {
            if scheme.step(&split.rhs, &mut x, &mut next, dt).is_err() {
                bail!("fd2-rkc2 at dt = {dt} failed from the last frame");
            }
        }
        Ok((x, t0.elapsed().as_secs_f64() / n as f64))
    };
    let (reference, _) = rkc(1.0)?;
    let w_error = |x: &Fields| {
        let d: f64 = x.w.iter().zip(&reference.w).map(|(a, b)| (a - b).powi(2)).sum();
        let c: f64 = reference.w.iter().zip(&state.w).map(|(a, b)| (a - b).powi(2)).sum();
        (d / c).sqrt()
    };
    println!(
        "  over {span} model time units from the last frame; error = rms of w − w_ref over rms of w_ref − w(start), \
         w_ref from fd2-rkc2 at dt = 1:"
    );
    let (coarse, per) = rkc(50.0)?;
    println!(
        "    fd2-rkc2 dt = 50 (the paper profile's bound): error {:.1e}; {:.0} ms a step",
        w_error(&coarse),
        per * 1e3
    );
    for &h in steps {
        let (p1, p2) = split.l.phi(h);
        let mut x = state.clone();
        let mut xs = split.forward(&x);
        let n = (span / h).round().max(1.0) as usize;
        let t0 = Instant::now();
        let mut blew = None;
        for k in 0..n {
            split.etd2rk(&p1, &p2, &mut x, &mut xs);
            // |w| of 10³ is a hundred times the saturated pattern's.
            if x.w.iter().any(|v| v.is_nan() || v.abs() > 1e3) {
                blew = Some(k + 1);
                break;
            }
        }
        let per = t0.elapsed().as_secs_f64() / blew.unwrap_or(n) as f64;
        let verdict = match blew {
            Some(k) => format!("blew up (|w| > 10³) at step {k} of {n}"),
            None => format!("bounded, error {:.1e}", w_error(&x)),
        };
        println!("    ETD2RK h = {h:<5} {verdict}; {:.0} ms a step", per * 1e3);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small() -> (ModelParams, Grid) {
        let params = ModelParams {
            zeta: -0.04,
            lambda: 0.01,
            R: 10.0,
            ..ModelParams::default()
        };
        (params, Grid::new(24, 30, 24.0, params.R))
    }

    fn split_about(params: &ModelParams, grid: Grid, q0: f64, psi: f64) -> Split {
        Split {
            rhs: Rhs::new(
                grid,
                Coefficients::new(params, -params.zeta * params.h * q0 * (2.0 * psi).cos() / params.R),
                rayon::current_num_threads(),
            ),
            fft: RealFft2::new(grid.nz, grid.ns),
            l: ModeBlocks::linearisation(params, grid, q0, psi),
        }
    }

    /// `L` is fd2's own linearisation (docs/model.md §5): `∂F v = L v` at the
    /// uniform state for noise `v`, every mode at once; a block built about
    /// another director angle fails by orders of magnitude.
    #[test]
    fn the_fourier_blocks_are_the_linearisation_of_fd2() {
        let (params, grid) = small();
        let (q0, psi): (f64, f64) = (std::f64::consts::FRAC_1_SQRT_2, 0.3);
        let mut uniform = Fields::zeros(grid);
        uniform.q1.iter_mut().for_each(|x| *x = q0 * (2.0 * psi).cos());
        uniform.q2.iter_mut().for_each(|x| *x = q0 * (2.0 * psi).sin());
        let v = noise(grid, 11);
        let mismatch = |s: &Split| {
            let jv = s.jacobian(&uniform, &v);
            rms(&lin(1.0, &jv, -1.0, &s.linear(&v))) / rms(&jv)
        };
        let right = mismatch(&split_about(&params, grid, q0, psi));
        let wrong = mismatch(&split_about(&params, grid, q0, psi + 0.05));
        assert!(right < 1e-8, "∂F v − L v relative to ∂F v: {right:e}");
        assert!(wrong > 1e-4, "a block about the wrong angle went unnoticed: {wrong:e}");
    }

    /// The inverse transform undoes the forward one, on an odd and an even
    /// row length.
    #[test]
    fn the_real_transforms_invert_each_other() {
        for (nz, ns) in [(12, 15), (14, 16)] {
            let f2 = RealFft2::new(nz, ns);
            let x = noise(Grid::new(nz, ns, 1.0, 1.0), 5).u;
            let mut back = vec![0.0; x.len()];
            f2.inverse(&f2.forward(&x), &mut back);
            let err = x.iter().zip(&back).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(err < 1e-14, "{nz}×{ns}: round trip off by {err:e}");
        }
    }

    /// For `L` alone (`N ≡ 0` on a linear problem) ETD2RK is exact: one
    /// step of `h` is `e^{hL}`, so a mode grows by the exponential of its
    /// block, checked against the block's leading eigenvalue on the uniform
    /// state plus a small single mode (whose `N` is second order).
    #[test]
    fn etd2rk_grows_a_single_mode_by_the_exponential_of_its_block() {
        let (params, grid) = small();
        let (q0, psi) = (std::f64::consts::FRAC_1_SQRT_2, std::f64::consts::FRAC_PI_2);
        let split = split_about(&params, grid, q0, psi);
        let h = 20.0;
        let (p1, p2) = split.l.phi(h);
        // Mode (m, n) = (1, 2) of w only.
        let (m, n) = (1usize, 2usize);
        let sp = Spacing {
            dz: grid.dz(),
            ds: grid.ds(),
            lz: grid.lz,
        };
        let block = operator(&params, q0, psi, &Symbols::fd2(&sp, params.R, m as i64, n as i64));
        let e = (block * h).exp();
        let amp = 1e-9;
        let mut x = Fields::zeros(grid);
        x.q1.iter_mut().for_each(|v| *v = q0 * (2.0 * psi).cos());
        for i in 0..grid.nz {
            for j in 0..grid.ns {
                let phase = 2.0
                    * std::f64::consts::PI
                    * (m as f64 * i as f64 / grid.nz as f64 + n as f64 * j as f64 / grid.ns as f64);
                x.w[i * grid.ns + j] = amp * phase.cos();
            }
        }
        let mut xs = split.forward(&x);
        split.etd2rk(&p1, &p2, &mut x, &mut xs);
        let k = n * grid.nz + m;
        // ŵ after the step over ŵ before, against (e^{hM})_ww (the block
        // maps ŵ to itself and the other fields; starting from ŵ only, the
        // new ŵ is the ww entry).
        let got = xs[2][k].re / (0.5 * (grid.len() as f64) * amp);
        let want = e[(2, 2)];
        assert!((got / want - 1.0).abs() < 1e-6, "ŵ grew by {got}, e^{{hM}}_ww = {want}");
    }
}
