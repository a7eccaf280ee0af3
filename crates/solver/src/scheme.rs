//! The scheme registry, and the paper's scheme. The trait every scheme
//! implements lives in [`crate::stepping`], so schemes in modules of their
//! own (`rkc`) import it without importing the registry that names them.

use model::{Fields, Rhs, Sink};

pub use crate::stepping::{Scheme, StepFailure, BLOWUP_LIMIT};

/// Forward Euler on the fd2 right-hand side: the paper's scheme.
pub struct Fd2Euler;

struct EulerSink<'a> {
    old: &'a Fields,
    dt: f64,
}

impl EulerSink<'_> {
    fn write(&self, i: usize, old: &[f64], r: &[f64], out: &mut [f64]) -> bool {
        let ns = self.old.grid.ns;
        let o = &old[i * ns..(i + 1) * ns];
        // `!(|x| ≤ limit)` is true for NaN, ±Inf and blow-ups alike in one
        // comparison; an OR of comparisons vectorises, where a floating-point
        // max or sum would be a serial chain.
        let mut bad = 0u64;
        for ((x, &a), &b) in out.iter_mut().zip(o).zip(r) {
            *x = a + self.dt * b;
            #[allow(clippy::neg_cmp_op_on_partial_ord)]
            let out_of_range = !(x.abs() <= BLOWUP_LIMIT);
            bad |= u64::from(out_of_range);
        }
        bad == 0
    }
}

impl Sink for EulerSink<'_> {
    fn q_row(&self, i: usize, [r1, r2]: [&[f64]; 2], [o1, o2]: [&mut [f64]; 2]) -> bool {
        self.write(i, &self.old.q1, r1, o1) & self.write(i, &self.old.q2, r2, o2)
    }
    fn uvw_row(&self, i: usize, [ru, rv, rw]: [&[f64]; 3], [ou, ov, ow]: [&mut [f64]; 3]) -> bool {
        self.write(i, &self.old.u, ru, ou) & self.write(i, &self.old.v, rv, ov) & self.write(i, &self.old.w, rw, ow)
    }
}

impl Scheme for Fd2Euler {
    fn name(&self) -> &'static str {
        "fd2-euler"
    }

    fn step(&mut self, rhs: &Rhs, state: &mut Fields, next: &mut Fields, dt: f64) -> Result<(), StepFailure> {
        let ok = rhs.apply(state, next, &EulerSink { old: state, dt });
        if !ok {
            return Err(StepFailure);
        }
        std::mem::swap(state, next);
        Ok(())
    }
}

/// Makes a fresh scheme.
pub type Constructor = fn() -> Box<dyn Scheme>;

/// Every scheme: `(time.scheme name, constructor)`.
pub const SCHEMES: &[(&str, Constructor)] = &[
    ("fd2-euler", || Box::new(Fd2Euler)),
    ("fd2-rkc2", || Box::new(crate::rkc::Rkc2::default())),
];

/// Schemes with an error estimate, which accept `time.tolerance`.
pub const ADAPTIVE: &[&str] = &["fd2-rkc2"];

pub fn by_name(name: &str) -> Option<Box<dyn Scheme>> {
    SCHEMES.iter().find(|(n, _)| *n == name).map(|(_, make)| make())
}
