//! A strip's rows and copies of its neighbours' rows, for the sweeps that
//! write in place (`pair`, `in_place`): a strip may overwrite only its own
//! rows, and reads its neighbours' from copies taken before anyone writes.

use super::Rows3;
use crate::Real;

/// One strip's view of an array: its own rows (mutable) and the halo rows
/// of `depth` on each side, by virtual row `r0 − depth .. r1 + depth`.
pub(super) struct View<'a, T> {
    pub(super) own: [&'a mut [T]; 5],
    pub(super) halo: &'a mut [Vec<T>; 5],
    pub(super) r0: isize,
    pub(super) r1: isize,
    pub(super) depth: isize,
    pub(super) ns: usize,
}

impl<T: Real> View<'_, T> {
    /// Where virtual row `v` lives: `(true, offset)` in the own rows,
    /// `(false, offset)` in the halo.
    #[inline(always)]
    fn place(&self, v: isize) -> (bool, usize) {
        let ns = self.ns;
        if v >= self.r0 && v < self.r1 {
            (true, (v - self.r0) as usize * ns)
        } else if v < self.r0 {
            debug_assert!(v >= self.r0 - self.depth);
            (false, (v - (self.r0 - self.depth)) as usize * ns)
        } else {
            debug_assert!(v < self.r1 + self.depth);
            (false, (self.depth + v - self.r1) as usize * ns)
        }
    }

    #[inline(always)]
    pub(super) fn row(&self, f: usize, v: isize) -> &[T] {
        let (own, lo) = self.place(v);
        if own {
            &self.own[f][lo..lo + self.ns]
        } else {
            &self.halo[f][lo..lo + self.ns]
        }
    }

    #[inline(always)]
    pub(super) fn row_mut(&mut self, f: usize, v: isize) -> &mut [T] {
        let (own, lo) = self.place(v);
        let ns = self.ns;
        if own {
            &mut self.own[f][lo..lo + ns]
        } else {
            &mut self.halo[f][lo..lo + ns]
        }
    }

    /// Rows `v − 1, v, v + 1` of every field, for pass A.
    #[inline(always)]
    pub(super) fn rows3(&self, v: isize) -> [Rows3<'_, T>; 5] {
        std::array::from_fn(|f| Rows3 {
            m: self.row(f, v - 1),
            c: self.row(f, v),
            p: self.row(f, v + 1),
        })
    }
}

/// The `depth` rows above strip `r0..r1` of `x` (periodic) into
/// `halo[..depth]`, the `depth` below into `halo[depth..]`.
pub(super) fn copy_halo<T: Real>(x: &[T], halo: &mut [T], r0: isize, r1: isize, depth: isize, nz: usize, ns: usize) {
    for (slot, v) in (r0 - depth..r0).chain(r1..r1 + depth).enumerate() {
        let i = v.rem_euclid(nz as isize) as usize;
        halo[slot * ns..(slot + 1) * ns].copy_from_slice(&x[i * ns..(i + 1) * ns]);
    }
}
