//! Discrete free energy, dissipation and summary statistics of a state
//! (MODEL.md §3, "Discrete F"). The free energy is written out here
//! independently of the right-hand side in [`crate::rhs`], so that the
//! dissipation identity `dF/dt = −Σ(η u̇² + η v̇² + γ ẇ² + (2/Γ)(q̇1² + q̇2²)) dz ds`
//! tests one against the other.
//!
//! Reductions sum rows in parallel and then the row sums in order, so the
//! results do not depend on the thread count.

use crate::{Coefficients, Fields, Grid, ModelParams};
use rayon::prelude::*;

fn sum_rows(nz: usize, row: impl Fn(usize) -> f64 + Sync + Send) -> f64 {
    let sums: Vec<f64> = (0..nz).into_par_iter().map(row).collect();
    sums.iter().sum()
}

/// `F = Σ [½D(Δ_h w)² + ½N_el:ε − ½A(1 − ½TrQ²)TrQ² + L(|D⁺q1|² + |D⁺q2|²) + hλ Q:ε − p w] dz ds`
/// with the `fd2` strains (central differences) and forward differences
/// `D⁺` in the Frank term, whose gradient is the 5-point Laplacian.
pub fn free_energy(f: &Fields, c: &Coefficients) -> f64 {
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

/// Rows `i − 1`, `i`, `i + 1` (periodic) of a field. The diagnostics index
/// rows and columns like this instead of wrapping every access with `%`:
/// 60 integer divisions a point made a series row cost ~15 ms at 614²
/// (issue 14); the arithmetic, and so every bit of the result, is the same.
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
    sum_rows(g.nz, |i| {
        let r = i * ns..(i + 1) * ns;
        let sq = |x: &[f64]| x[r.clone()].iter().map(|v| v * v).sum::<f64>();
        m.eta * (sq(&rates.u) + sq(&rates.v)) + m.gamma * sq(&rates.w) + 2.0 / m.Gamma * (sq(&rates.q1) + sq(&rates.q2))
    }) * g.cell_area()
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

/// Orientation of the deformation pattern from the structure tensor
/// `J = ⟨∇w ∇wᵀ⟩` (central differences), cheap enough to record at every
/// series row, unlike a structure factor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Texture {
    /// Angle of J's principal axis with the cylinder axis, in (−π/2, π/2]:
    /// for stripes `cos(α z + n s/R)` it is the wavevector angle
    /// `φ = atan(n/(αR))` of MODEL.md §5.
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

/// Lines recorded at every series row for kymographs (issue 5, Fig. 2d;
/// issue 10: waves are looked for along both axes): `q1, q2, w` along `z`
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

/// Director uniformity `A = |⟨Q⟩| / ⟨|Q|⟩` (issue 10): 1 for a uniform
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
