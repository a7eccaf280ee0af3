//! Discrete free energy, dissipation and summary statistics of a state
//! (docs/model.md §3, "Discrete F"). The free energy is written out here
//! independently of the right-hand side in [`crate::rhs`], so that the
//! dissipation identity `dF/dt = −Σ(η u̇² + η v̇² + γ ẇ² + (2/Γ)(q̇1² + q̇2²)) dz ds`
//! tests one against the other.
//!
//! Reductions sum rows in parallel and then the row sums in order, so the
//! results do not depend on the thread count.

use crate::{Coefficients, Fields, Grid, ModelParams, Rhs, Sink};
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};

fn sum_rows(nz: usize, row: impl Fn(usize) -> f64 + Sync + Send) -> f64 {
    let [s] = sum_rows_n(nz, |i| [row(i)]);
    s
}

/// `K` row sums at once, each exactly as [`sum_rows`] would form it alone.
fn sum_rows_n<const K: usize>(nz: usize, row: impl Fn(usize) -> [f64; K] + Sync + Send) -> [f64; K] {
    let sums: Vec<[f64; K]> = (0..nz).into_par_iter().map(row).collect();
    std::array::from_fn(|k| sums.iter().map(|r| r[k]).sum())
}

/// Sums of `K` functions of a row's points in one pass, each in column order
/// from `-0.0` as `Iterator::sum` forms it: the same bits as `K` separate
/// sums, with `K` independent chains of additions for the CPU to overlap
/// instead of one (these sums are latency-bound, not bandwidth-bound).
#[inline(always)]
fn row_sums<const K: usize>(r: std::ops::Range<usize>, term: impl Fn(usize) -> [f64; K]) -> [f64; K] {
    r.fold([-0.0; K], |mut acc, k| {
        for (a, t) in acc.iter_mut().zip(term(k)) {
            *a += t;
        }
        acc
    })
}

/// `F = Σ [½D(Δ_h w)² + ½N_el:ε − ½A(1 − ½TrQ²)TrQ² + L(|D⁺q1|² + |D⁺q2|²) + hλ Q:ε − p w] dz ds`
/// with the `fd2` strains (central differences) and forward differences
/// `D⁺` in the Frank term, whose gradient is the 5-point Laplacian.
///
/// Each row's densities are formed by a vectorised loop into a buffer and
/// then added in column order, so the sum is the one a point-by-point loop
/// gives, bit for bit (the test `the_fast_reductions_are_the_plain_ones`), at
/// about half its cost (measured): a series row is recorded every `series_every` of an
/// adaptive run however long its steps, which made the rows a fifth of a
/// paper-profile run.
pub fn free_energy(f: &Fields, c: &Coefficients) -> f64 {
    let g = f.grid;
    let ns = g.ns;
    let sums: Vec<f64> = (0..g.nz)
        .into_par_iter()
        .map_init(
            || vec![0.0; ns],
            |buf, i| {
                let fields = [&f.u, &f.v, &f.w, &f.q1, &f.q2].map(|x| Rows3::of(x, i, g));
                energy_densities(c, g.dz(), g.ds(), &fields, buf);
                buf.iter().fold(0.0, |acc, x| acc + x)
            },
        )
        .collect();
    sums.iter().sum::<f64>() * g.cell_area()
}

/// The free-energy density at one point from neighbour values `[north
/// (i+1), south (i−1), east (j+1), west (j−1)]`, the centre last for `w`;
/// `[north, east, centre]` for `q1`, `q2` (the forward differences).
#[inline(always)]
fn energy_density(c: &Coefficients, dz: f64, ds: f64, u: [f64; 4], v: [f64; 4], w: [f64; 5], q: [[f64; 3]; 2]) -> f64 {
    let cz = |x: &[f64]| (x[0] - x[1]) / (2.0 * dz);
    let cs = |x: &[f64]| (x[2] - x[3]) / (2.0 * ds);
    let (wz, ws, w0) = (cz(&w), cs(&w), w[4]);
    let ezz = cz(&u) + 0.5 * wz * wz;
    let ess = cs(&v) - w0 * c.inv_r + 0.5 * ws * ws;
    let ezs = 0.5 * (cs(&u) + cz(&v)) + 0.5 * wz * ws;
    let elastic = 0.5 * (c.c * (ezz + c.nu * ess) * ezz + c.c * (ess + c.nu * ezz) * ess + 2.0 * c.g * ezs * ezs);
    let lap = (w[0] + w[1] - 2.0 * w0) / (dz * dz) + (w[2] + w[3] - 2.0 * w0) / (ds * ds);
    let [r1, r2] = q;
    let (q1, q2) = (r1[2], r2[2]);
    let trq2 = 2.0 * (q1 * q1 + q2 * q2);
    let fwd = |x: [f64; 3]| {
        let (a, b) = ((x[0] - x[2]) / dz, (x[1] - x[2]) / ds);
        a * a + b * b
    };
    0.5 * c.d * lap * lap + elastic - 0.5 * c.a * (1.0 - 0.5 * trq2) * trq2
        + c.l * (fwd(r1) + fwd(r2))
        + c.lambda_h * (q1 * (ezz - ess) + 2.0 * q2 * ezs)
        - c.p * w0
}

/// The densities of a row into `out`: the two wrapped columns by the point
/// function directly, the interior over equal-length shifted slices (`east
/// = x[j+1]`, `west = x[j−1]`), so that the loop needs no bounds checks and
/// vectorises with the same arithmetic lane by lane. Not inlined, so that
/// `out` stays a no-alias argument and the loop needs no overlap checks.
#[inline(never)]
fn energy_densities(c: &Coefficients, dz: f64, ds: f64, [u, v, w, r1, r2]: &[Rows3; 5], out: &mut [f64]) {
    let ns = out.len();
    let at = |j: usize| {
        let (jp, jm) = neighbours(j, ns);
        let nsew = |x: &Rows3| [x.p[j], x.m[j], x.c[jp], x.c[jm]];
        let ww = nsew(w);
        let fwd = |x: &Rows3| [x.p[j], x.c[jp], x.c[j]];
        energy_density(
            c,
            dz,
            ds,
            nsew(u),
            nsew(v),
            [ww[0], ww[1], ww[2], ww[3], w.c[j]],
            [fwd(r1), fwd(r2)],
        )
    };
    out[0] = at(0);
    out[ns - 1] = at(ns - 1);
    let n = ns - 2; // a grid has at least 4 columns

    // Sub-rows of length n whose element j is column j + 1's neighbour.
    let (p, m, e, wst, ctr) = (1..=n, 1..=n, 2..ns, 0..n, 1..=n);
    let (up, um, ue, uw) = (&u.p[p.clone()], &u.m[m.clone()], &u.c[e.clone()], &u.c[wst.clone()]);
    let (vp, vm, ve, vw) = (&v.p[p.clone()], &v.m[m.clone()], &v.c[e.clone()], &v.c[wst.clone()]);
    let (wp, wm, we, ww, wc) = (&w.p[p.clone()], &w.m[m], &w.c[e.clone()], &w.c[wst], &w.c[ctr.clone()]);
    let (ap, ae, ac) = (&r1.p[p.clone()], &r1.c[e.clone()], &r1.c[ctr.clone()]);
    let (bp, be, bc) = (&r2.p[p], &r2.c[e], &r2.c[ctr]);
    for (j, o) in out[1..=n].iter_mut().enumerate() {
        *o = energy_density(
            c,
            dz,
            ds,
            [up[j], um[j], ue[j], uw[j]],
            [vp[j], vm[j], ve[j], vw[j]],
            [wp[j], wm[j], we[j], ww[j], wc[j]],
            [[ap[j], ae[j], ac[j]], [bp[j], be[j], bc[j]]],
        );
    }
}

/// Rows `i − 1`, `i`, `i + 1` (periodic) of a field. The diagnostics index
/// rows and columns like this instead of wrapping every access with `%`:
/// 60 integer divisions a point made a series row cost ~15 ms at 614²
/// The arithmetic, and so every bit of the result, is the same.
struct Rows3<'a> {
    m: &'a [f64],
    c: &'a [f64],
    p: &'a [f64],
}

impl<'a> Rows3<'a> {
    fn of(x: &'a [f64], i: usize, g: Grid) -> Rows3<'a> {
        let (nz, ns) = (g.nz, g.ns);
        let row = |r: usize| &x[r * ns..(r + 1) * ns];
        Rows3 {
            m: row((i + nz - 1) % nz),
            c: row(i),
            p: row((i + 1) % nz),
        }
    }
}

/// Columns `j + 1` and `j − 1` (periodic).
fn neighbours(j: usize, ns: usize) -> (usize, usize) {
    (if j + 1 == ns { 0 } else { j + 1 }, if j == 0 { ns - 1 } else { j - 1 })
}

/// `Σ(η u̇² + η v̇² + γ ẇ² + (2/Γ)(q̇1² + q̇2²)) dz ds` of the rates.
pub fn dissipation(rates: &Fields, m: &ModelParams) -> f64 {
    let g = rates.grid;
    let ns = g.ns;
    let Fields { u, v, w, q1, q2, .. } = rates;
    sum_rows(g.nz, |i| {
        let squares = row_sums(i * ns..(i + 1) * ns, |k| {
            [u[k], v[k], w[k], q1[k], q2[k]].map(|x| x * x)
        });
        row_dissipation(m, squares)
    }) * g.cell_area()
}

/// One row's dissipation from its sums of squared rates `[u, v, w, q1, q2]`.
fn row_dissipation(m: &ModelParams, [su, sv, sw, s1, s2]: [f64; 5]) -> f64 {
    m.eta * (su + sv) + m.gamma * sw + 2.0 / m.Gamma * (s1 + s2)
}

/// [`dissipation`] of the rates at `state`, without writing the rates out:
/// each row of rates is squared and summed as it leaves the kernel, then
/// the rows are combined exactly as [`dissipation`] combines them (the same
/// bits: test `the_fast_reductions_are_the_plain_ones`). `scratch` only lends
/// the kernel its output rows. Saves a series row the rates' 15 MB write
/// and re-read at 614².
pub fn dissipation_at(rhs: &Rhs, state: &Fields, scratch: &mut Fields, m: &ModelParams) -> f64 {
    let g = state.grid;
    let sink = SquareSums {
        rows: (0..g.nz).map(|_| std::array::from_fn(|_| AtomicU64::new(0))).collect(),
    };
    rhs.apply(state, scratch, &sink);
    let row = |i: usize| {
        sink.rows[i]
            .each_ref()
            .map(|x| f64::from_bits(x.load(Ordering::Relaxed)))
    };
    sum_rows(g.nz, |i| row_dissipation(m, row(i))) * g.cell_area()
}

/// The sum of squares of each row of each rate (`u, v, w, q1, q2`), as bits:
/// the kernel hands every row to one thread exactly once.
struct SquareSums {
    rows: Vec<[AtomicU64; 5]>,
}

impl SquareSums {
    fn put(&self, i: usize, first: usize, rates: &[&[f64]]) {
        for (k, r) in rates.iter().enumerate() {
            let [s] = row_sums(0..r.len(), |j| [r[j] * r[j]]);
            self.rows[i][first + k].store(s.to_bits(), Ordering::Relaxed);
        }
    }
}

impl Sink for SquareSums {
    fn q_row(&self, i: usize, rate: [&[f64]; 2], _: [&mut [f64]; 2]) -> bool {
        self.put(i, 3, &rate);
        true
    }
    fn uvw_row(&self, i: usize, rate: [&[f64]; 3], _: [&mut [f64]; 3]) -> bool {
        self.put(i, 0, &rate);
        true
    }
}

/// Spatial means the run files record as series.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    pub w_mean: f64,
    /// Root mean square of `w − ⟨w⟩`: the amplitude of the deformation pattern.
    pub w_rms: f64,
    pub q1_mean: f64,
    pub q2_mean: f64,
    /// Mean nematic orientation `ψ̄ = ½ atan2(⟨q2⟩, ⟨q1⟩)`.
    pub psi_mean: f64,
    /// `⟨Tr Q²⟩ = ⟨2(q1² + q2²)⟩`.
    pub trq2_mean: f64,
}

pub fn summary(f: &Fields) -> Summary {
    let g = f.grid;
    let (nz, ns) = (g.nz, g.ns);
    let n = g.len() as f64;
    let (w, q1, q2) = (&f.w, &f.q1, &f.q2);
    let [sw, s1, s2, st] = sum_rows_n(nz, |i| {
        row_sums(i * ns..(i + 1) * ns, |k| {
            [w[k], q1[k], q2[k], q1[k] * q1[k] + q2[k] * q2[k]]
        })
    });
    let (w_mean, q1_mean, q2_mean, trq2_mean) = (sw / n, s1 / n, s2 / n, 2.0 * st / n);
    let var = sum_rows(nz, |i| {
        let [v] = row_sums(i * ns..(i + 1) * ns, |k| [(w[k] - w_mean) * (w[k] - w_mean)]);
        v
    }) / n;
    Summary {
        w_mean,
        w_rms: var.sqrt(),
        q1_mean,
        q2_mean,
        psi_mean: 0.5 * q2_mean.atan2(q1_mean),
        trq2_mean,
    }
}

/// Orientation of the deformation pattern from the structure tensor
/// `J = ⟨∇w ∇wᵀ⟩` (central differences), cheap enough to record at every
/// series row, unlike a structure factor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Texture {
    /// Angle of J's principal axis with the cylinder axis, in (−π/2, π/2]:
    /// for stripes `cos(α z + n s/R)` it is the wavevector angle
    /// `φ = atan(n/(αR))` of docs/model.md §5.
    pub phi: f64,
    /// `(λ₁ − λ₂)/(λ₁ + λ₂)` of J: 1 for stripes, `|cos 2φ|` for two mirror
    /// modes ±φ of equal weight (diamonds), 0 for no gradient at all.
    pub anisotropy: f64,
}

pub fn deformation_texture(f: &Fields) -> Texture {
    let g = f.grid;
    let (nz, ns) = (g.nz, g.ns);
    let (cz, cs) = (0.5 / g.dz(), 0.5 / g.ds());
    // One pass over the gradients: per-row sums of the three components,
    // then the rows in order (thread-count independent, as `sum_rows`).
    let rows: Vec<[f64; 3]> = (0..nz)
        .into_par_iter()
        .map(|i| {
            let w = Rows3::of(&f.w, i, g);
            (0..ns).fold([0.0; 3], |[zz, ss, zs], j| {
                let (jp, jm) = neighbours(j, ns);
                let (gz, gs) = ((w.p[j] - w.m[j]) * cz, (w.c[jp] - w.c[jm]) * cs);
                [zz + gz * gz, ss + gs * gs, zs + gz * gs]
            })
        })
        .collect();
    let total = |k: usize| rows.iter().map(|r| r[k]).sum::<f64>();
    let (jzz, jss, jzs) = (total(0), total(1), total(2));
    let trace = jzz + jss;
    let dev = ((jzz - jss).powi(2) + 4.0 * jzs * jzs).sqrt();
    Texture {
        phi: 0.5 * (2.0 * jzs).atan2(jzz - jss),
        anisotropy: if trace > 0.0 { dev / trace } else { 0.0 },
    }
}

/// Which way a kymograph line runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LineAxis {
    /// Along `z` (`nz` values): a wave along the cylinder axis.
    Z,
    /// Along `s` (`ns` values): a wave around the circumference.
    S,
}

/// Lines recorded at every series row for kymographs (Fig. 2d;
/// waves are looked for along both axes): `q1, q2, w` along `z`
/// averaged over `s` and on the line `s = 0`, then `q1, q2, w` along `s`
/// averaged over `z` and on the line `z = 0`, in this order.
pub const LINES: [(&str, LineAxis); 12] = [
    ("q1_savg", LineAxis::Z),
    ("q2_savg", LineAxis::Z),
    ("w_savg", LineAxis::Z),
    ("q1_s0", LineAxis::Z),
    ("q2_s0", LineAxis::Z),
    ("w_s0", LineAxis::Z),
    ("q1_zavg", LineAxis::S),
    ("q2_zavg", LineAxis::S),
    ("w_zavg", LineAxis::S),
    ("q1_z0", LineAxis::S),
    ("q2_z0", LineAxis::S),
    ("w_z0", LineAxis::S),
];

impl LineAxis {
    /// Points of a line along this axis.
    pub fn len(self, grid: Grid) -> usize {
        match self {
            LineAxis::Z => grid.nz,
            LineAxis::S => grid.ns,
        }
    }
}

/// Values of all [`LINES`] of one series row.
pub fn lines_len(grid: Grid) -> usize {
    LINES.iter().map(|(_, a)| a.len(grid)).sum()
}

/// Offset of each of [`LINES`] in a row of [`kymograph_lines`].
pub fn line_offsets(grid: Grid) -> [usize; LINES.len()] {
    let mut at = 0;
    std::array::from_fn(|k| {
        let o = at;
        at += LINES[k].1.len(grid);
        o
    })
}

/// The [`LINES`] of a state, concatenated.
pub fn kymograph_lines(f: &Fields) -> Vec<f64> {
    let g = f.grid;
    let (nz, ns) = (g.nz, g.ns);
    let mut out = Vec::with_capacity(lines_len(g));
    let fields = [&f.q1, &f.q2, &f.w];
    // Row means, the rows in parallel: each is its own sum, as alone.
    let row_means: Vec<[f64; 3]> = (0..nz)
        .into_par_iter()
        .map(|i| row_sums(i * ns..(i + 1) * ns, |k| fields.map(|x| x[k])).map(|s| s / ns as f64))
        .collect();
    for k in 0..3 {
        out.extend(row_means.iter().map(|m| m[k]));
    }
    for x in fields {
        out.extend((0..nz).map(|i| x[i * ns]));
    }
    for x in fields {
        // Column sums over the rows in order (the same bits whatever the
        // thread count), blocks of columns in parallel.
        let mut acc = vec![0.0; ns];
        acc.par_chunks_mut(COLUMN_BLOCK).enumerate().for_each(|(b, acc)| {
            let lo = b * COLUMN_BLOCK;
            for row in x.chunks_exact(ns) {
                for (a, v) in acc.iter_mut().zip(&row[lo..]) {
                    *a += v;
                }
            }
        });
        out.extend(acc.iter().map(|a| a / nz as f64));
    }
    for x in fields {
        out.extend_from_slice(&x[..ns]);
    }
    out
}

/// Columns per parallel block of the kymograph's column sums.
const COLUMN_BLOCK: usize = 128;

/// Director uniformity `A = |⟨Q⟩| / ⟨|Q|⟩`: 1 for a uniform
/// director whatever its order, near 0 for a mosaic of domains or a
/// disordered nematic; 0 when `Q` vanishes everywhere. `s` is the state's
/// [`summary`] (its means of `q1, q2`).
pub fn uniformity(f: &Fields, s: &Summary) -> f64 {
    let g = f.grid;
    let ns = g.ns;
    let n = g.len() as f64;
    let mean_norm = sum_rows(g.nz, |i| (i * ns..(i + 1) * ns).map(|k| f.q1[k].hypot(f.q2[k])).sum()) / n;
    if mean_norm > 0.0 {
        s.q1_mean.hypot(s.q2_mean) / mean_norm
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Field;

    /// The reductions as they were first written, before they were
    /// vectorised:
    /// one point at a time, one sum at a time. Kept only to check that the
    /// fast ones give the same bits.
    mod plain {
        use super::super::{lines_len, neighbours, sum_rows, Rows3, Summary};
        use crate::{Coefficients, Fields, ModelParams};

        pub(super) fn free_energy(f: &Fields, c: &Coefficients) -> f64 {
            let g = f.grid;
            let (nz, ns) = (g.nz, g.ns);
            let (dz, ds) = (g.dz(), g.ds());
            sum_rows(nz, |i| {
                let (u, v, w) = (Rows3::of(&f.u, i, g), Rows3::of(&f.v, i, g), Rows3::of(&f.w, i, g));
                let (r1, r2) = (Rows3::of(&f.q1, i, g), Rows3::of(&f.q2, i, g));
                let mut acc = 0.0;
                for j in 0..ns {
                    let (jp, jm) = neighbours(j, ns);
                    let cz = |x: &Rows3| (x.p[j] - x.m[j]) / (2.0 * dz);
                    let cs = |x: &Rows3| (x.c[jp] - x.c[jm]) / (2.0 * ds);
                    let (wz, ws, w0) = (cz(&w), cs(&w), w.c[j]);
                    let ezz = cz(&u) + 0.5 * wz * wz;
                    let ess = cs(&v) - w0 * c.inv_r + 0.5 * ws * ws;
                    let ezs = 0.5 * (cs(&u) + cz(&v)) + 0.5 * wz * ws;
                    let elastic =
                        0.5 * (c.c * (ezz + c.nu * ess) * ezz + c.c * (ess + c.nu * ezz) * ess + 2.0 * c.g * ezs * ezs);
                    let lap = (w.p[j] + w.m[j] - 2.0 * w0) / (dz * dz) + (w.c[jp] + w.c[jm] - 2.0 * w0) / (ds * ds);
                    let (q1, q2) = (r1.c[j], r2.c[j]);
                    let trq2 = 2.0 * (q1 * q1 + q2 * q2);
                    let fwd = |x: &Rows3| {
                        let (a, b) = ((x.p[j] - x.c[j]) / dz, (x.c[jp] - x.c[j]) / ds);
                        a * a + b * b
                    };
                    acc += 0.5 * c.d * lap * lap + elastic - 0.5 * c.a * (1.0 - 0.5 * trq2) * trq2
                        + c.l * (fwd(&r1) + fwd(&r2))
                        + c.lambda_h * (q1 * (ezz - ess) + 2.0 * q2 * ezs)
                        - c.p * w0;
                }
                acc
            }) * g.cell_area()
        }

        pub(super) fn dissipation(rates: &Fields, m: &ModelParams) -> f64 {
            let g = rates.grid;
            let ns = g.ns;
            sum_rows(g.nz, |i| {
                let r = i * ns..(i + 1) * ns;
                let sq = |x: &[f64]| x[r.clone()].iter().map(|v| v * v).sum::<f64>();
                m.eta * (sq(&rates.u) + sq(&rates.v))
                    + m.gamma * sq(&rates.w)
                    + 2.0 / m.Gamma * (sq(&rates.q1) + sq(&rates.q2))
            }) * g.cell_area()
        }

        pub(super) fn summary(f: &Fields) -> Summary {
            let g = f.grid;
            let (nz, ns) = (g.nz, g.ns);
            let n = g.len() as f64;
            let mean = |x: &[f64]| sum_rows(nz, |i| x[i * ns..(i + 1) * ns].iter().sum()) / n;
            let w_mean = mean(&f.w);
            let var = sum_rows(nz, |i| {
                f.w[i * ns..(i + 1) * ns]
                    .iter()
                    .map(|w| (w - w_mean) * (w - w_mean))
                    .sum()
            }) / n;
            let (q1_mean, q2_mean) = (mean(&f.q1), mean(&f.q2));
            let trq2_mean =
                2.0 * sum_rows(nz, |i| {
                    (i * ns..(i + 1) * ns)
                        .map(|k| f.q1[k] * f.q1[k] + f.q2[k] * f.q2[k])
                        .sum()
                }) / n;
            Summary {
                w_mean,
                w_rms: var.sqrt(),
                q1_mean,
                q2_mean,
                psi_mean: 0.5 * q2_mean.atan2(q1_mean),
                trq2_mean,
            }
        }

        pub(super) fn kymograph_lines(f: &Fields) -> Vec<f64> {
            let g = f.grid;
            let (nz, ns) = (g.nz, g.ns);
            let mut out = Vec::with_capacity(lines_len(g));
            for x in [&f.q1, &f.q2, &f.w] {
                out.extend((0..nz).map(|i| x[i * ns..(i + 1) * ns].iter().sum::<f64>() / ns as f64));
            }
            for x in [&f.q1, &f.q2, &f.w] {
                out.extend((0..nz).map(|i| x[i * ns]));
            }
            for x in [&f.q1, &f.q2, &f.w] {
                // Rows in order: the same sums whatever the thread count.
                let mut acc = vec![0.0; ns];
                for row in x.chunks_exact(ns) {
                    for (a, v) in acc.iter_mut().zip(row) {
                        *a += v;
                    }
                }
                out.extend(acc.iter().map(|a| a / nz as f64));
            }
            for x in [&f.q1, &f.q2, &f.w] {
                out.extend_from_slice(&x[..ns]);
            }
            out
        }
    }

    /// Every field excited at every wavenumber, and `q2 = −0.0` everywhere in
    /// `signed_zero` (the sign of a zero sum decides `ψ̄ = ½ atan2(⟨q2⟩, ⟨q1⟩)`).
    fn rough(grid: Grid, signed_zero: bool) -> Fields {
        let mut f = Fields::zeros(grid);
        for (n, field) in Field::ALL.iter().enumerate() {
            for (k, x) in f.get_mut(*field).iter_mut().enumerate() {
                *x = 1e-2 * (((k * 7919 + n * 104729) % 1013) as f64 / 1013.0 - 0.5);
            }
        }
        if signed_zero {
            f.q2.iter_mut().for_each(|x| *x = -0.0);
            f.q1.iter_mut().for_each(|x| *x -= 1.0);
        }
        f
    }

    #[test]
    fn the_fast_reductions_are_the_plain_ones() {
        let params = ModelParams {
            zeta: -0.04,
            lambda: 0.3,
            ..ModelParams::default()
        };
        let coef = Coefficients::new(&params, 1e-3);
        let same = |a: f64, b: f64, what: &str| assert_eq!(a.to_bits(), b.to_bits(), "{what}: {a:e} vs {b:e}");
        for (nz, ns) in [(37, 29), (16, 40), (5, 4), (4, 5)] {
            for signed_zero in [false, true] {
                // Spacings that are not powers of two, so that reordered arithmetic shows.
                let f = rough(Grid::new(nz, ns, 0.73 * nz as f64, 5.3), signed_zero);
                let at = format!("{nz}x{ns}, signed zero {signed_zero}");
                same(
                    free_energy(&f, &coef),
                    plain::free_energy(&f, &coef),
                    &format!("free energy, {at}"),
                );
                same(
                    dissipation(&f, &params),
                    plain::dissipation(&f, &params),
                    &format!("dissipation, {at}"),
                );
                let rhs = Rhs::new(f.grid, coef, rayon::current_num_threads());
                let mut rates = Fields::zeros(f.grid);
                rhs.rates(&f, &mut rates);
                let fused = dissipation_at(&rhs, &f, &mut Fields::zeros(f.grid), &params);
                same(
                    fused,
                    plain::dissipation(&rates, &params),
                    &format!("dissipation of the rates, {at}"),
                );
                let (a, b) = (summary(&f), plain::summary(&f));
                for (x, y, name) in [
                    (a.w_mean, b.w_mean, "w mean"),
                    (a.w_rms, b.w_rms, "w rms"),
                    (a.q1_mean, b.q1_mean, "q1 mean"),
                    (a.q2_mean, b.q2_mean, "q2 mean"),
                    (a.psi_mean, b.psi_mean, "psi mean"),
                    (a.trq2_mean, b.trq2_mean, "TrQ² mean"),
                ] {
                    same(x, y, &format!("{name}, {at}"));
                }
                let (a, b) = (kymograph_lines(&f), plain::kymograph_lines(&f));
                assert_eq!(a.len(), b.len());
                for (k, (x, y)) in a.iter().zip(&b).enumerate() {
                    same(*x, *y, &format!("kymograph value {k}, {at}"));
                }
            }
        }
    }
}
