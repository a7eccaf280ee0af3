//! Two stages of a stage recurrence in one sweep over memory. An RKC stage reads four states (`Y0`, `F(Y0)`, `Yⱼ₋₁`, `Yⱼ₋₂`)
//! and writes one, so alone it is bound by memory, not by the kernel
//! (`cargo xtask bench` prints both). Fused, stage `j + 1` follows stage `j`
//! down each strip two rows behind, while stage `j`'s rows are still in
//! cache: the pair reads `Y0`, `F(Y0)`, `Yⱼ₋₁`, `Yⱼ₋₂` once and writes two
//! states in place, 48 bytes a value where two single stages move 80.
//!
//! Arrays `a` (`Yⱼ₋₁`) and `b` (`Yⱼ₋₂`): stage `j` writes `Yⱼ` over `b`,
//! stage `j + 1` then writes `Yⱼ₊₁` over `a`. Within a strip every write
//! trails the reads of the same array by at least two rows (stage `j + 1`'s
//! outputs at row `i − 3` when stage `j`'s pass A is at row `i` and reads
//! rows `i − 1 ..= i + 1`). Across strips, stage `j + 1` of a strip needs
//! `Yⱼ` two rows beyond it, so each strip computes stage `j` for those four
//! halo rows itself, into its own buffers, from copies of the rows of `a`
//! (four each side) and `b` (two each side) that its neighbours own, taken
//! before any strip writes. Every value is computed by the same point
//! functions and the same stage formula as by two [`Rhs::apply`] calls, so
//! the result is the same bit for bit (test
//! `a_fused_pair_is_two_single_stages`), on any strip length and thread
//! count.

use super::halo::{copy_halo, View};
use super::{strip_chunks, Rhs, Scratch, RING};
use crate::{Field, Fields, Real};
use rayon::prelude::*;

/// Rows of `a` copied on each side of a strip: stage `j`'s halo outputs two
/// rows out need pass A one row further, whose stencils reach one more.
const A_DEPTH: usize = 4;
/// Rows of `b` (and of stage `j`'s output) on each side of a strip: the
/// depth of stage `j + 1`'s stencil, pass A and pass B together.
const B_DEPTH: usize = 2;

/// Receives each row of rates of the two stages and writes the stage's
/// value over `out`, which holds the stage's `Yⱼ₋₂` (for the first stage,
/// `b`'s row; for the second, `a`'s). `input` is the row of the state the
/// rates are of (`Yⱼ₋₁`, then `Yⱼ`), `i` the global row, `stage` 0 or 1.
/// Returns `false` if what it wrote is not acceptable. Called once for each
/// row, field and stage, and also for the halo rows of the first stage,
/// whose values are the same as those of the owning strip (same inputs,
/// same arithmetic).
pub trait PairSink<T: Real = f64>: Sync {
    fn row(&self, stage: usize, field: Field, i: usize, input: &[T], rate: &[T], out: &mut [T]) -> bool;
}

/// What a strip needs for a pair beyond the single-stage scratch: a second
/// ring, and the neighbours' rows.
pub(super) struct PairScratch<T> {
    first: Scratch<T>,
    second: Scratch<T>,
    /// Rows of `a` above (`0..A_DEPTH`) and below the strip.
    a_halo: [Vec<T>; 5],
    /// Rows of `b` above and below the strip; stage `j` turns them into
    /// its own output `Yⱼ` there.
    b_halo: [Vec<T>; 5],
}

impl<T: Real> PairScratch<T> {
    pub(super) fn new(ns: usize) -> PairScratch<T> {
        PairScratch {
            first: Scratch::new(ns),
            second: Scratch::new(ns),
            a_halo: std::array::from_fn(|_| vec![T::ZERO; 2 * A_DEPTH * ns]),
            b_halo: std::array::from_fn(|_| vec![T::ZERO; 2 * B_DEPTH * ns]),
        }
    }
}

/// The fields `0..3` (`u, v, w`) or `3..5` (`q1, q2`) of a stage's rows of
/// rates into the sink, at virtual row `v`: the input row from `input`, the
/// output row from `out`.
#[inline(always)]
#[allow(clippy::too_many_arguments)] // two views, a range of fields and the row's place
fn emit<T: Real, S: PairSink<T>>(
    sink: &S,
    stage: usize,
    fields: std::ops::Range<usize>,
    v: isize,
    nz: usize,
    rates: &[Vec<T>; 5],
    input: &View<T>,
    out: &mut View<T>,
) -> bool {
    let i = v.rem_euclid(nz as isize) as usize;
    let mut ok = true;
    for f in fields {
        ok &= sink.row(stage, Field::ALL[f], i, input.row(f, v), &rates[f], out.row_mut(f, v));
    }
    ok
}

/// A fused pair's strip, compiled also for AVX2 and AVX-512 and chosen at
/// run time, as [`super::strip_for_this_cpu`] is.
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl+avx2", "x86_64+avx2"))]
fn pair_strip_for_this_cpu<T: Real, S: PairSink<T>>(
    rhs: &Rhs<T>,
    a: View<T>,
    b: View<T>,
    first: &mut Scratch<T>,
    second: &mut Scratch<T>,
    sink: &S,
) -> bool {
    rhs.pair_strip(a, b, first, second, sink)
}

impl<T: Real> Rhs<T> {
    /// Two stages in one sweep: with `a = Yⱼ₋₁` and `b = Yⱼ₋₂`, stage `j`
    /// (the sink's stage 0) has the rates `F(a)` and writes `Yⱼ` over `b`;
    /// stage `j + 1` (stage 1) has `F(Yⱼ)` and writes `Yⱼ₊₁` over `a`. The
    /// same values, bit for bit, as `apply(a, b, stage 0)` followed by
    /// `apply(b, a, stage 1)` with sinks writing the same formula. Returns
    /// `false` if any sink call did; then `a` and `b` hold what was written.
    /// Allocates nothing.
    pub fn apply_pair<S: PairSink<T>>(&self, a: &mut Fields<T>, b: &mut Fields<T>, sink: &S) -> bool {
        assert_eq!(a.grid, self.grid);
        assert_eq!(b.grid, self.grid);
        let (nz, ns) = (self.grid.nz, self.grid.ns);
        let rows = self.strip_rows;
        let strips = nz.div_ceil(rows);
        // The neighbours' rows, before any strip writes (a rayon pass of
        // its own: the next one starts when every copy is done).
        (0..strips).into_par_iter().for_each(|k| {
            let mut guard = self.pair[k].lock().unwrap_or_else(|e| e.into_inner());
            let sc = &mut *guard;
            let (r0, r1) = ((k * rows) as isize, ((k + 1) * rows).min(nz) as isize);
            for (f, x) in [&a.u, &a.v, &a.w, &a.q1, &a.q2].into_iter().enumerate() {
                copy_halo(x, &mut sc.a_halo[f], r0, r1, A_DEPTH as isize, nz, ns);
            }
            for (f, x) in [&b.u, &b.v, &b.w, &b.q1, &b.q2].into_iter().enumerate() {
                copy_halo(x, &mut sc.b_halo[f], r0, r1, B_DEPTH as isize, nz, ns);
            }
        });
        strip_chunks(a, rows * ns)
            .zip(strip_chunks(b, rows * ns))
            .enumerate()
            .map(|(k, (a_own, b_own))| {
                let mut guard = self.pair[k].lock().unwrap_or_else(|e| e.into_inner());
                let PairScratch {
                    first,
                    second,
                    a_halo,
                    b_halo,
                } = &mut *guard;
                let (r0, r1) = ((k * rows) as isize, ((k + 1) * rows).min(nz) as isize);
                let view = |own, halo, depth: usize| View {
                    own,
                    halo,
                    r0,
                    r1,
                    depth: depth as isize,
                    ns,
                };
                let a = view(a_own, a_halo, A_DEPTH);
                let b = view(b_own, b_halo, B_DEPTH);
                pair_strip_for_this_cpu(self, a, b, first, second, sink)
            })
            .reduce(|| true, |x, y| x && y)
    }

    /// One strip of [`Rhs::apply_pair`]: stage `j`'s pass A runs over virtual
    /// rows `r0 − 3 ..= r1 + 2`, its outputs `r0 − 2 ..= r1 + 1` (the halo
    /// rows into `b`'s halo buffers); stage `j + 1` two rows behind, pass A
    /// over `r0 − 1 ..= r1`, outputs the strip's own rows.
    #[inline(always)]
    fn pair_strip<S: PairSink<T>>(
        &self,
        a: View<T>,
        mut b: View<T>,
        s1: &mut Scratch<T>,
        s2: &mut Scratch<T>,
        sink: &S,
    ) -> bool {
        let nz = self.grid.nz;
        let (r0, r1) = (a.r0, a.r1);
        let mut a = a;
        let mut ok = true;
        let first_rows = (r1 - r0) as usize + 6;
        for a1 in 0..first_rows {
            let v1 = r0 - 3 + a1 as isize;
            let own1 = v1 >= r0 - 2 && v1 < r1 + 2;
            self.pass_a_row(&a.rows3(v1), a1 % RING, own1, s1);
            if own1 {
                ok &= emit(sink, 0, 3..5, v1, nz, &s1.r, &a, &mut b);
            }
            if a1 >= 2 {
                self.pass_b_row([(a1 - 2) % RING, (a1 - 1) % RING, a1 % RING], s1);
                ok &= emit(sink, 0, 0..3, v1 - 1, nz, &s1.r, &a, &mut b);
            }
            // Stage j + 1 at v1 − 2: Yⱼ is complete up to row v1 − 1.
            let v2 = v1 - 2;
            if v2 < r0 - 1 {
                continue;
            }
            let a2 = (v2 - (r0 - 1)) as usize;
            let own2 = v2 >= r0 && v2 < r1;
            self.pass_a_row(&b.rows3(v2), a2 % RING, own2, s2);
            if own2 {
                ok &= emit(sink, 1, 3..5, v2, nz, &s2.r, &b, &mut a);
            }
            if a2 >= 2 {
                self.pass_b_row([(a2 - 2) % RING, (a2 - 1) % RING, a2 % RING], s2);
                ok &= emit(sink, 1, 0..3, v2 - 1, nz, &s2.r, &b, &mut a);
            }
        }
        ok
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::rough_seeded;
    use super::super::{Coefficients, Sink};
    use super::*;
    use crate::{Grid, ModelParams};

    /// A stage formula of the RKC shape, the same arithmetic in both forms.
    #[inline(always)]
    fn stage_row(c: [f64; 5], y0: &[f64], input: &[f64], f0: &[f64], rate: &[f64], out: &mut [f64]) -> bool {
        for j in 0..out.len() {
            out[j] = c[0] * y0[j] + c[1] * input[j] + c[2] * out[j] + c[3] * rate[j] + c[4] * f0[j];
        }
        out.iter().all(|x| x.is_finite())
    }

    struct Stages<'a> {
        y0: &'a Fields,
        f0: &'a Fields,
        c: [[f64; 5]; 2],
    }

    impl Stages<'_> {
        fn row(&self, stage: usize, f: Field, i: usize, input: &[f64], rate: &[f64], out: &mut [f64]) -> bool {
            let ns = self.y0.grid.ns;
            let r = i * ns..(i + 1) * ns;
            stage_row(
                self.c[stage],
                &self.y0.get(f)[r.clone()],
                input,
                &self.f0.get(f)[r],
                rate,
                out,
            )
        }
    }

    impl PairSink for Stages<'_> {
        fn row(&self, stage: usize, f: Field, i: usize, input: &[f64], rate: &[f64], out: &mut [f64]) -> bool {
            Stages::row(self, stage, f, i, input, rate, out)
        }
    }

    /// One stage through [`Rhs::apply`]: `input` is the kernel's input.
    struct Single<'a> {
        stages: &'a Stages<'a>,
        stage: usize,
        input: &'a Fields,
    }

    impl Sink for Single<'_> {
        fn q_row(&self, i: usize, rate: [&[f64]; 2], out: [&mut [f64]; 2]) -> bool {
            let mut ok = true;
            for ((f, r), o) in [Field::Q1, Field::Q2].into_iter().zip(rate).zip(out) {
                let ns = self.input.grid.ns;
                ok &= self
                    .stages
                    .row(self.stage, f, i, &self.input.get(f)[i * ns..(i + 1) * ns], r, o);
            }
            ok
        }
        fn uvw_row(&self, i: usize, rate: [&[f64]; 3], out: [&mut [f64]; 3]) -> bool {
            let mut ok = true;
            for ((f, r), o) in [Field::U, Field::V, Field::W].into_iter().zip(rate).zip(out) {
                let ns = self.input.grid.ns;
                ok &= self
                    .stages
                    .row(self.stage, f, i, &self.input.get(f)[i * ns..(i + 1) * ns], r, o);
            }
            ok
        }
    }

    /// The fused pair against two single stages, bit for bit, for strips of
    /// 1 to 16 rows (halos reaching two and four strips away), a ragged last
    /// strip, one strip wrapping onto itself, and the grid's smallest
    /// height; on one thread and on three.
    #[test]
    fn a_fused_pair_is_two_single_stages() {
        let params = ModelParams {
            zeta: -0.04,
            lambda: 0.01,
            ..ModelParams::default()
        };
        let coef = Coefficients::new(&params, 1e-3);
        let c = [[0.1, 2.1, -1.2, 0.05, -0.04], [-0.2, 2.0, -0.8, 0.06, -0.03]];
        for (nz, ns) in [(37, 29), (4, 9), (16, 12)] {
            let grid = Grid::new(nz, ns, nz as f64, 5.0);
            let (y0, f0) = (rough_seeded(grid, 0.3, 1), rough_seeded(grid, 0.01, 2));
            let (a0, b0) = (rough_seeded(grid, 0.3, 3), rough_seeded(grid, 0.3, 4));
            let stages = Stages { y0: &y0, f0: &f0, c };
            for rows in [1, 2, 3, 4, 5, 16, nz] {
                for threads in [1, 3] {
                    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
                    let rhs = Rhs::with_strip_rows(grid, coef, rows);
                    let (mut a, mut b) = (a0.clone(), b0.clone());
                    assert!(pool.install(|| rhs.apply_pair(&mut a, &mut b, &stages)));
                    let (mut a1, mut b1) = (a0.clone(), b0.clone());
                    let first = Single {
                        stages: &stages,
                        stage: 0,
                        input: &a0,
                    };
                    assert!(rhs.apply(&a0, &mut b1, &first));
                    let second = Single {
                        stages: &stages,
                        stage: 1,
                        input: &b1,
                    };
                    assert!(rhs.apply(&b1.clone(), &mut a1, &second));
                    for field in Field::ALL {
                        for (name, got, want) in [("Yj", &b, &b1), ("Yj+1", &a, &a1)] {
                            let same = got
                                .get(field)
                                .iter()
                                .zip(want.get(field))
                                .all(|(x, y)| x.to_bits() == y.to_bits());
                            assert!(
                                same,
                                "{nz}x{ns}, strips of {rows}, {threads} threads: {name} {field:?} differs"
                            );
                        }
                    }
                    assert!(a.w.iter().zip(&a0.w).any(|(x, y)| x != y), "the pair wrote");
                }
            }
        }
    }
}
