//! The director's long waves, recorded at every series row: the Fourier
//! coefficients of `e^{2iψ} = (q1 + i q2)/|Q|` for `|m|, |n| ≤ MODE_MAX`.
//!
//! A director wave is a travelling pattern of the nematic angle; which way
//! it runs (along the axis, around the circumference, or helically) is its
//! wavevector, which one kymograph line cannot show. These coefficients are
//! the 2-D reading at the series' time resolution (every `series_every`, a
//! few hundred values a row), where saved frames are too sparse and too
//! large to hold it.
//!
//! Convention (the same as `initial.modes`): the coefficient `ĉ(m, n)` is
//! that of `e^{+i(2π m z/Lz + n s/R)}`,
//!
//! `ĉ(m, n) = (1/(nz·ns)) Σ_ij e^{2iψ_ij} e^{−2πi (m i/nz + n j/ns)}`,
//!
//! so `(m, n) = (1, 0)` is one wavelength along the whole axis and
//! `(0, 1)` one around the circumference. `e^{2iψ}` is 0 where `Q`
//! vanishes; the row also records `P = (1/N) Σ |e^{2iψ}|²`, the fraction of
//! points where it does not, which by Parseval is the sum of `|ĉ|²` over all
//! modes (so shares of power are shares of `P`, not of the modes kept).
//! Grids with fewer than `2·MODE_MAX + 1` points along an axis alias the
//! higher modes onto the lower ones (tests' tiny grids only).

use crate::Fields;
use rayon::prelude::*;
use std::f64::consts::PI;

/// Largest `|m|` and `|n|` recorded.
pub(crate) const MODE_MAX: usize = 8;
/// Modes along each axis: `−MODE_MAX ..= MODE_MAX`.
pub const MODE_SIDE: usize = 2 * MODE_MAX + 1;
/// Values of one row: `re, im` of every `(m, n)`, `m` slowest, then `P`.
pub const MODES_LEN: usize = 2 * MODE_SIDE * MODE_SIDE + 1;

/// The signed mode numbers `−MODE_MAX ..= MODE_MAX`, in stored order.
pub fn mode_numbers() -> Vec<i64> {
    (-(MODE_MAX as i64)..=MODE_MAX as i64).collect()
}

/// `(cos, sin)` of `−2π k l / n` for every `k` of [`mode_numbers`] and
/// `l < n`, `k` slowest; the angle is reduced to `(k·l) mod n` first so
/// that it stays exact for any grid.
fn twiddles(n: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(MODE_SIDE * n);
    for k in mode_numbers() {
        for l in 0..n {
            let r = (k * l as i64).rem_euclid(n as i64) as f64;
            let a = -2.0 * PI * r / n as f64;
            out.push((a.cos(), a.sin()));
        }
    }
    out
}

/// One row of [`MODES_LEN`] values for the state `f`. Rows of the grid are
/// transformed along `s` in parallel, then summed along `z` in row order, so
/// the values do not depend on the thread count.
pub fn director_modes(f: &Fields) -> Vec<f64> {
    let g = f.grid;
    let (nz, ns) = (g.nz, g.ns);
    let tw_s = twiddles(ns);
    // Per grid row: the unit director e^{2iψ} and its |n| ≤ MODE_MAX
    // coefficients along s.
    let rows: Vec<([f64; MODE_SIDE], [f64; MODE_SIDE], f64)> = (0..nz)
        .into_par_iter()
        .map(|i| {
            let (q1, q2) = (&f.q1[i * ns..(i + 1) * ns], &f.q2[i * ns..(i + 1) * ns]);
            let mut er = vec![0.0; ns];
            let mut ei = vec![0.0; ns];
            let mut power = 0.0;
            for j in 0..ns {
                let r = q1[j].hypot(q2[j]);
                if r > 0.0 {
                    er[j] = q1[j] / r;
                    ei[j] = q2[j] / r;
                    power += 1.0;
                }
            }
            let mut re = [0.0; MODE_SIDE];
            let mut im = [0.0; MODE_SIDE];
            for (k, (re, im)) in re.iter_mut().zip(im.iter_mut()).enumerate() {
                let tw = &tw_s[k * ns..(k + 1) * ns];
                let (mut sr, mut si) = (0.0, 0.0);
                for ((a, b), (c, s)) in er.iter().zip(&ei).zip(tw) {
                    sr += a * c - b * s;
                    si += a * s + b * c;
                }
                *re = sr;
                *im = si;
            }
            (re, im, power)
        })
        .collect();
    let tw_z = twiddles(nz);
    let norm = 1.0 / (nz * ns) as f64;
    let mut out = Vec::with_capacity(MODES_LEN);
    for m in 0..MODE_SIDE {
        let tw = &tw_z[m * nz..(m + 1) * nz];
        for n in 0..MODE_SIDE {
            let (mut sr, mut si) = (0.0, 0.0);
            for ((re, im, _), (c, s)) in rows.iter().zip(tw) {
                sr += re[n] * c - im[n] * s;
                si += re[n] * s + im[n] * c;
            }
            out.push(sr * norm);
            out.push(si * norm);
        }
    }
    out.push(rows.iter().map(|r| r.2).sum::<f64>() * norm);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Grid;

    /// A director wound as `2ψ = 2π(m z/Lz) + n s/R + θ0`: all its power
    /// in the one mode `(m, n)`, with the phase `θ0`.
    fn wound(g: Grid, m: i64, n: i64, theta0: f64) -> Fields {
        let mut f = Fields::zeros(g);
        for i in 0..g.nz {
            for j in 0..g.ns {
                let a = 2.0 * PI * (m as f64 * i as f64 / g.nz as f64 + n as f64 * j as f64 / g.ns as f64) + theta0;
                let k = i * g.ns + j;
                f.q1[k] = 0.5 * a.cos();
                f.q2[k] = 0.5 * a.sin();
            }
        }
        f
    }

    fn coefficient(row: &[f64], m: i64, n: i64) -> (f64, f64) {
        let at = |k: i64| (k + MODE_MAX as i64) as usize;
        let idx = 2 * (at(m) * MODE_SIDE + at(n));
        (row[idx], row[idx + 1])
    }

    #[test]
    fn a_wound_director_is_one_mode_with_its_phase() {
        let g = Grid::new(24, 30, 48.0, 10.0);
        for (m, n) in [(1, 0), (0, -2), (3, 5), (-8, 8)] {
            let row = director_modes(&wound(g, m, n, 0.7));
            let (re, im) = coefficient(&row, m, n);
            assert!(
                (re - 0.7f64.cos()).abs() < 1e-12 && (im - 0.7f64.sin()).abs() < 1e-12,
                "({m}, {n}): {re}, {im}"
            );
            let others: f64 = (0..MODE_SIDE * MODE_SIDE)
                .map(|k| row[2 * k].powi(2) + row[2 * k + 1].powi(2))
                .sum::<f64>()
                - 1.0;
            assert!(others.abs() < 1e-12, "({m}, {n}): power elsewhere {others}");
            assert_eq!(row[MODES_LEN - 1], 1.0);
        }
    }

    #[test]
    fn the_modes_do_not_depend_on_the_thread_count() {
        let g = Grid::new(37, 41, 61.0, 7.0);
        let mut f = wound(g, 2, -3, 0.1);
        for (k, q) in f.q1.iter_mut().enumerate() {
            *q += 0.3 * ((k * 7919 % 101) as f64 / 101.0 - 0.5);
        }
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let three = rayon::ThreadPoolBuilder::new().num_threads(3).build().unwrap();
        let a = one.install(|| director_modes(&f));
        let b = three.install(|| director_modes(&f));
        assert_eq!(
            a.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            b.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        );
    }
}
