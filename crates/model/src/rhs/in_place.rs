//! A one-stage update written over its own input: the
//! paper's Euler step `y ← y + dt·F(y)` with one state array instead of two.
//! Out of place, a step streams the state in and a second array out, and
//! each line of that array is first read for ownership before it is
//! written (write-allocate): 45 MB a step at 614², twice the L3's worth
//! of states. In place, a row is overwritten as soon as no stencil needs its
//! old values: `u, v, w` of row `i − 1` right after pass A of row `i`, and
//! `q1, q2` of row `i`, whose old values pass A of row `i + 1` still reads,
//! one row later from a buffer. Across strips, each strip reads the two rows
//! on each side that its neighbours own from copies taken before anyone
//! writes. The point functions are the kernel's and the update is the
//! sink's, so every value is the same bit for bit as an out-of-place step
//! (test `an_in_place_update_is_the_out_of_place_one`).

use super::halo::{copy_halo, View};
use super::{strip_chunks, Rhs, Scratch, RING};
use crate::{Field, Fields, Real};
use rayon::prelude::*;

/// Rows of the state copied on each side of a strip: the depth of the
/// kernel's stencil, pass A and pass B together.
const DEPTH: usize = 2;

/// Updates one row of one field in place: `row` holds the old values (the
/// state the rates are of) and receives the new. Returns `false` if what it
/// wrote is not acceptable. Called exactly once for each row and field.
pub trait UpdateSink<T: Real = f64>: Sync {
    fn row(&self, field: Field, i: usize, rate: &[T], row: &mut [T]) -> bool;
}

/// A strip's scratch for [`Rhs::apply_in_place`].
pub(super) struct UpdateScratch<T> {
    sc: Scratch<T>,
    /// The neighbours' rows above (`0..DEPTH`) and below the strip.
    halo: [Vec<T>; 5],
    /// The updated `q1, q2` of the row whose old values are still read.
    q: [Vec<T>; 2],
}

impl<T: Real> UpdateScratch<T> {
    pub(super) fn new(ns: usize) -> UpdateScratch<T> {
        UpdateScratch {
            sc: Scratch::new(ns),
            halo: std::array::from_fn(|_| vec![T::ZERO; 2 * DEPTH * ns]),
            q: std::array::from_fn(|_| vec![T::ZERO; ns]),
        }
    }
}

/// An in-place strip, compiled also for AVX2 and AVX-512 and chosen at run
/// time, as [`super::strip_for_this_cpu`] is.
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl+avx2", "x86_64+avx2"))]
fn update_strip_for_this_cpu<T: Real, S: UpdateSink<T>>(
    rhs: &Rhs<T>,
    y: View<T>,
    sc: &mut Scratch<T>,
    q: &mut [Vec<T>; 2],
    sink: &S,
) -> bool {
    rhs.update_strip(y, sc, q, sink)
}

impl<T: Real> Rhs<T> {
    /// Evaluates the rates at `y` and hands each row, with the same row of
    /// `y`, to `sink`, which overwrites it: the same values, bit for bit, as
    /// [`Rhs::apply`] into a second array with a sink computing the same
    /// update from the old row. Returns `false` if any sink call did; then
    /// `y` is part old and part new (a caller that must keep the old state
    /// has to keep it itself). Allocates nothing.
    pub fn apply_in_place<S: UpdateSink<T>>(&self, y: &mut Fields<T>, sink: &S) -> bool {
        assert_eq!(y.grid, self.grid);
        let (nz, ns) = (self.grid.nz, self.grid.ns);
        let rows = self.strip_rows;
        let strips = nz.div_ceil(rows);
        // The neighbours' rows, before any strip writes.
        (0..strips).into_par_iter().for_each(|k| {
            let mut guard = self.update[k].lock().unwrap_or_else(|e| e.into_inner());
            let (r0, r1) = ((k * rows) as isize, ((k + 1) * rows).min(nz) as isize);
            for (f, x) in [&y.u, &y.v, &y.w, &y.q1, &y.q2].into_iter().enumerate() {
                copy_halo(x, &mut guard.halo[f], r0, r1, DEPTH as isize, nz, ns);
            }
        });
        strip_chunks(y, rows * ns)
            .enumerate()
            .map(|(k, own)| {
                let mut guard = self.update[k].lock().unwrap_or_else(|e| e.into_inner());
                let UpdateScratch { sc, halo, q } = &mut *guard;
                let (r0, r1) = ((k * rows) as isize, ((k + 1) * rows).min(nz) as isize);
                let view = View {
                    own,
                    halo,
                    r0,
                    r1,
                    depth: DEPTH as isize,
                    ns,
                };
                update_strip_for_this_cpu(self, view, sc, q, sink)
            })
            .reduce(|| true, |a, b| a && b)
    }

    /// One strip of [`Rhs::apply_in_place`]: pass A over virtual rows
    /// `r0 − 1 ..= r1`, pass B and the updates of the own rows.
    #[inline(always)]
    fn update_strip<S: UpdateSink<T>>(
        &self,
        mut y: View<T>,
        sc: &mut Scratch<T>,
        q: &mut [Vec<T>; 2],
        sink: &S,
    ) -> bool {
        let nz = self.grid.nz as isize;
        let (r0, r1) = (y.r0, y.r1);
        let mut ok = true;
        // The row whose updated q1, q2 wait in `q`.
        let mut pending: Option<isize> = None;
        for a in 0..((r1 - r0) as usize + 2) {
            let v = r0 - 1 + a as isize;
            let own = v >= r0 && v < r1;
            self.pass_a_row(&y.rows3(v), a % RING, own, sc);
            // Pass A of row v was the last to read the old q1, q2 of row v − 1.
            if let Some(p) = pending.take() {
                for (f, buf) in q.iter().enumerate() {
                    y.row_mut(3 + f, p).copy_from_slice(buf);
                }
            }
            if own {
                let i = v.rem_euclid(nz) as usize;
                for (f, buf) in q.iter_mut().enumerate() {
                    buf.copy_from_slice(y.row(3 + f, v));
                    ok &= sink.row(Field::ALL[3 + f], i, &sc.r[3 + f], buf);
                }
                pending = Some(v);
            }
            if a >= 2 {
                // No pass A after this one reads u, v, w of row v − 1.
                let o = v - 1;
                self.pass_b_row([(a - 2) % RING, (a - 1) % RING, a % RING], sc);
                let i = o.rem_euclid(nz) as usize;
                for f in 0..3 {
                    ok &= sink.row(Field::ALL[f], i, &sc.r[f], y.row_mut(f, o));
                }
            }
        }
        if let Some(p) = pending {
            for (f, buf) in q.iter().enumerate() {
                y.row_mut(3 + f, p).copy_from_slice(buf);
            }
        }
        ok
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::rough_state;
    use super::super::{Coefficients, Sink};
    use super::*;
    use crate::{Grid, ModelParams};

    /// An Euler-shaped update, the same arithmetic in both forms.
    #[inline(always)]
    fn update(old: &[f64], rate: &[f64], out: &mut [f64], dt: f64) -> bool {
        for j in 0..out.len() {
            out[j] = old[j] + dt * rate[j];
        }
        out.iter().all(|x| x.abs() <= 1e3)
    }

    struct InPlace(f64);

    impl UpdateSink for InPlace {
        fn row(&self, _: Field, _: usize, rate: &[f64], row: &mut [f64]) -> bool {
            let old = row.to_vec();
            update(&old, rate, row, self.0)
        }
    }

    struct OutOfPlace<'a>(&'a Fields, f64);

    impl Sink for OutOfPlace<'_> {
        fn q_row(&self, i: usize, rate: [&[f64]; 2], out: [&mut [f64]; 2]) -> bool {
            let ns = self.0.grid.ns;
            let mut ok = true;
            for ((f, r), o) in [Field::Q1, Field::Q2].into_iter().zip(rate).zip(out) {
                ok &= update(&self.0.get(f)[i * ns..(i + 1) * ns], r, o, self.1);
            }
            ok
        }
        fn uvw_row(&self, i: usize, rate: [&[f64]; 3], out: [&mut [f64]; 3]) -> bool {
            let ns = self.0.grid.ns;
            let mut ok = true;
            for ((f, r), o) in [Field::U, Field::V, Field::W].into_iter().zip(rate).zip(out) {
                ok &= update(&self.0.get(f)[i * ns..(i + 1) * ns], r, o, self.1);
            }
            ok
        }
    }

    /// In place against out of place, bit for bit, three steps, for strips
    /// of 1 to 16 rows (halos reaching two strips away), a ragged last
    /// strip, one strip wrapping onto itself and the smallest height; on one
    /// thread and on three. And a failing update is reported.
    #[test]
    fn an_in_place_update_is_the_out_of_place_one() {
        let params = ModelParams {
            zeta: -0.04,
            lambda: 0.01,
            ..ModelParams::default()
        };
        let coef = Coefficients::new(&params, 1e-3);
        for (nz, ns) in [(37, 29), (4, 9), (16, 12)] {
            let grid = Grid::new(nz, ns, nz as f64, 5.0);
            let start = rough_state(grid, 0.3);
            for rows in [1, 2, 3, 5, 16, nz] {
                for threads in [1, 3] {
                    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
                    let rhs = Rhs::with_strip_rows(grid, coef, rows);
                    let (mut a, mut b) = (start.clone(), start.clone());
                    let mut next = Fields::zeros(grid);
                    for _ in 0..3 {
                        assert!(pool.install(|| rhs.apply_in_place(&mut a, &InPlace(0.01))));
                        assert!(rhs.apply(&b, &mut next, &OutOfPlace(&b, 0.01)));
                        std::mem::swap(&mut b, &mut next);
                    }
                    for field in Field::ALL {
                        let same = a
                            .get(field)
                            .iter()
                            .zip(b.get(field))
                            .all(|(x, y)| x.to_bits() == y.to_bits());
                        assert!(
                            same,
                            "{nz}x{ns}, strips of {rows}, {threads} threads: {field:?} differs"
                        );
                    }
                    assert!(a.w.iter().zip(&start.w).any(|(x, y)| x != y), "the update wrote");
                    assert!(!rhs.apply_in_place(&mut a, &InPlace(1e9)), "a blow-up is reported");
                }
            }
        }
    }
}
