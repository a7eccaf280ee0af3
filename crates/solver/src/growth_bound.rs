//! The growth bound on adaptive steps: `h·σ ≤ GROWTH_STEP`, with `σ` the
//! pattern's own relative growth rate, measured from the state and its rate.
//!
//! Why: the local error estimate weighs errors by `tol·(1 + |y|)`, so while
//! a growing pattern is small (`w ~ 1e-4` after noise of 1e-3) it sees an
//! absolute error and lets a mode growing at `σ` take steps with `σh ~ 1`,
//! where `R(σh)` is off `e^{σh}` by per cents (docs/solver.md,
//! "Fast solver"). Bounding `σh` keeps each step's relative error of the
//! growing pattern small whatever its amplitude; once the pattern saturates
//! `σ → 0` and only the error estimate limits the step.

use model::{Field, Fields, Real};
use rayon::prelude::*;

/// The largest `σh` a step may take while the pattern grows.
pub(crate) const GROWTH_STEP: f64 = 0.05;

/// Points per reduction chunk: the sums are formed chunk by chunk in a fixed
/// order, so the bound, and with it every step, is the same on any number
/// of threads. The model's diagnostics do the same by rows
/// (`model::diagnostics`'s `sum_rows`), which this should share; the two
/// orders differ in rounding, and adaptive runs amplify that (measured: the
/// quick Fig. 2b run's final rms w moves by 1.4e-4, 2116 → 2111 steps), so
/// the change waits for the next `ADAPTIVE_NUMERICS_VERSION`.
const CHUNK: usize = 4096;

/// Chunks summed side by side by one task: each chunk's sums stay one chain
/// of additions in index order (the same bits as summing it alone), but
/// `LANES` independent chains let the CPU overlap what was one
/// latency-bound chain.
const LANES: usize = 4;

/// `σ = ⟨δy, δF⟩ / ⟨δy, δy⟩`, summed over the five fields, where `δ` removes
/// each field's mean: `d/dt ln |δy|`, the rate at which the pattern (what is
/// not uniform) grows. Negative while it decays; `0` for a uniform state.
///
/// Every sum is in f64, also for an f32 state.
///
/// Evaluated every adaptive step. Every sum is formed chunk by chunk as
/// [`CHUNK`] says, in index order within a chunk and then in chunk order;
/// the means of `y` and `F` in one pass and the products in a second, with
/// [`LANES`] chunks in lockstep: bit for bit the one-sum-at-a-time form
/// (test `the_lockstep_sums_are_the_plain_ones`) at a fraction of its cost.
pub(crate) fn pattern_growth_rate<T: Real>(state: &Fields<T>, rate: &Fields<T>) -> f64 {
    let (mut dot, mut norm) = (0.0, 0.0);
    for f in Field::ALL {
        let (y, r) = (state.get(f), rate.get(f));
        let n = y.len() as f64;
        // From −0.0, as `Iterator::sum` starts.
        let sums = chunk_folds(y, r, [-0.0; 2], |[a, b], y, r| [a + y, b + r]);
        let my = sums.iter().map(|s| s[0]).sum::<f64>() / n;
        let mr = sums.iter().map(|s| s[1]).sum::<f64>() / n;
        let parts = chunk_folds(y, r, [0.0; 2], |[d, q], a, b| {
            let (da, db) = (a - my, b - mr);
            [d + da * db, q + da * da]
        });
        for [d, q] in parts {
            dot += d;
            norm += q;
        }
    }
    if norm > 0.0 {
        dot / norm
    } else {
        0.0
    }
}

/// The fold of `step` from `init` over each [`CHUNK`]-point chunk of `y` and
/// `r` (equal lengths) in index order, the chunks' results in chunk order.
/// A task takes [`LANES`] chunks and, when they are all full, advances the
/// folds in lockstep, point `k` of each before point `k + 1` of any: every
/// chunk's fold is the same sequence of operations as alone.
fn chunk_folds<T: Real>(
    y: &[T],
    r: &[T],
    init: [f64; 2],
    step: impl Fn([f64; 2], f64, f64) -> [f64; 2] + Sync,
) -> Vec<[f64; 2]> {
    y.par_chunks(LANES * CHUNK)
        .zip(r.par_chunks(LANES * CHUNK))
        .flat_map_iter(|(y, r)| {
            if y.len() == LANES * CHUNK {
                let mut acc = [init; LANES];
                for k in 0..CHUNK {
                    for (l, a) in acc.iter_mut().enumerate() {
                        *a = step(*a, y[l * CHUNK + k].wide(), r[l * CHUNK + k].wide());
                    }
                }
                acc.to_vec()
            } else {
                y.chunks(CHUNK)
                    .zip(r.chunks(CHUNK))
                    .map(|(y, r)| y.iter().zip(r).fold(init, |a, (&y, &r)| step(a, y.wide(), r.wide())))
                    .collect()
            }
        })
        .collect()
}

/// The largest step the growth bound allows at a state growing at `sigma`.
pub(crate) fn bounded_step(sigma: f64) -> f64 {
    if sigma > 0.0 {
        GROWTH_STEP / sigma
    } else {
        f64::INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use model::Grid;

    /// A uniform background plus a pattern `p`, with the rate of a pattern
    /// growing at `sigma` on a background drifting uniformly (the pattern's
    /// own small mean is background too: `δ` removes it from `y` and `F`
    /// alike). Five reduction chunks a field.
    fn growing(sigma: f64) -> (Fields, Fields) {
        let grid = Grid::new(128, 160, 128.0, 10.0);
        let (mut y, mut r) = (Fields::zeros(grid), Fields::zeros(grid));
        for (n, f) in Field::ALL.iter().enumerate() {
            let background = [0.0, 0.0, 0.3, -0.7, 0.01][n];
            for (k, (y, r)) in y.get_mut(*f).iter_mut().zip(r.get_mut(*f).iter_mut()).enumerate() {
                let p = 1e-4 * (((k * 7919 + n * 104729) % 1013) as f64 / 1013.0 - 0.5);
                *y = background + p;
                // The uniform part of the rate (here 0.2 on w) is no growth.
                *r = sigma * p + if n == 2 { 0.2 } else { 0.0 };
            }
        }
        (y, r)
    }

    #[test]
    fn the_rate_is_the_patterns_own_growth_rate() {
        for sigma in [1.7e-3, -0.5, 2.0] {
            let (y, r) = growing(sigma);
            let got = pattern_growth_rate(&y, &r);
            assert!((got - sigma).abs() <= 1e-9 * sigma.abs(), "σ = {sigma}: measured {got}");
        }
        let bound = bounded_step(1.7e-3);
        assert!(
            (bound * 1.7e-3 - GROWTH_STEP).abs() < 1e-15,
            "σh at the bound: {}",
            bound * 1.7e-3
        );
        assert_eq!(bounded_step(-0.5), f64::INFINITY, "a decaying pattern is not bounded");
    }

    /// The form `pattern_growth_rate` had before the lockstep sums: one
    /// chain per sum, three passes a field. Kept to compare against.
    fn plain_growth_rate(state: &Fields, rate: &Fields) -> f64 {
        let (mut dot, mut norm) = (0.0, 0.0);
        for f in Field::ALL {
            let (y, r) = (state.get(f), rate.get(f));
            let n = y.len() as f64;
            let mean = |x: &[f64]| {
                x.par_chunks(CHUNK)
                    .map(|c| c.iter().sum::<f64>())
                    .collect::<Vec<_>>()
                    .iter()
                    .sum::<f64>()
                    / n
            };
            let (my, mr) = (mean(y), mean(r));
            let parts: Vec<(f64, f64)> = y
                .par_chunks(CHUNK)
                .zip(r.par_chunks(CHUNK))
                .map(|(y, r)| {
                    y.iter().zip(r).fold((0.0, 0.0), |(d, q), (a, b)| {
                        let (da, db) = (a - my, b - mr);
                        (d + da * db, q + da * da)
                    })
                })
                .collect();
            for (d, q) in parts {
                dot += d;
                norm += q;
            }
        }
        if norm > 0.0 {
            dot / norm
        } else {
            0.0
        }
    }

    /// Bit for bit the plain form, on grids whose last group of chunks is
    /// full, ragged, a single short chunk, or the only one; and with a field
    /// of `−0.0` (the sign of an empty-looking sum).
    #[test]
    fn the_lockstep_sums_are_the_plain_ones() {
        for (nz, ns) in [(128, 128), (128, 160), (614, 614), (7, 9), (64, 256)] {
            let grid = Grid::new(nz, ns, nz as f64, 10.0);
            let (mut y, mut r) = (Fields::zeros(grid), Fields::zeros(grid));
            for (n, f) in Field::ALL.iter().enumerate() {
                for (k, (y, r)) in y.get_mut(*f).iter_mut().zip(r.get_mut(*f).iter_mut()).enumerate() {
                    let p = ((k * 7919 + n * 104729) % 1013) as f64 / 1013.0 - 0.5;
                    *y = [0.0, 1e-3, 0.3, -0.7, 0.01][n] + 1e-4 * p * (1.0 + (k % 37) as f64);
                    *r = 1.7e-3 * p + 1e-9 * ((k * 31) % 17) as f64;
                }
            }
            y.u.iter_mut().for_each(|x| *x = -0.0);
            let (fast, plain) = (pattern_growth_rate(&y, &r), plain_growth_rate(&y, &r));
            assert_eq!(fast.to_bits(), plain.to_bits(), "{nz}x{ns}: {fast:e} vs {plain:e}");
        }
    }

    #[test]
    fn a_uniform_state_has_no_growth() {
        let grid = Grid::new(8, 12, 8.0, 10.0);
        let mut y = Fields::zeros(grid);
        y.q1.iter_mut().for_each(|x| *x = -0.7);
        let mut r = Fields::zeros(grid);
        r.w.iter_mut().for_each(|x| *x = 0.3);
        assert_eq!(pattern_growth_rate(&y, &r), 0.0);
    }

    /// The sums are formed in fixed chunks: bit for bit the same on one
    /// thread and on four.
    #[test]
    fn the_rate_does_not_depend_on_the_thread_count() {
        let (y, r) = growing(1.7e-3);
        let on = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| pattern_growth_rate(&y, &r).to_bits())
        };
        assert_eq!(on(1), on(4));
    }
}
