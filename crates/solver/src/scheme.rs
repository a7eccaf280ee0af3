//! The scheme registry, and the paper's scheme. The trait every scheme
//! implements lives in [`crate::stepping`], so schemes in modules of their
//! own (`rkc`) import it without importing the registry that names them.

use model::{Fields, Rhs, Sink};

use crate::stepping::BLOWUP_LIMIT;
pub use crate::stepping::{Scheme, StepFailure, C};

/// Forward Euler on the fd2 right-hand side: the paper's scheme.
pub struct Fd2Euler;

struct EulerSink<'a> {
    old: &'a Fields,
    dt: f64,
}

impl EulerSink<'_> {
    #[inline(always)]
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
    #[inline(always)]
    fn q_row(&self, i: usize, [r1, r2]: [&[f64]; 2], [o1, o2]: [&mut [f64]; 2]) -> bool {
        self.write(i, &self.old.q1, r1, o1) & self.write(i, &self.old.q2, r2, o2)
    }
    #[inline(always)]
    fn uvw_row(&self, i: usize, [ru, rv, rw]: [&[f64]; 3], [ou, ov, ow]: [&mut [f64]; 3]) -> bool {
        self.write(i, &self.old.u, ru, ou) & self.write(i, &self.old.v, rv, ov) & self.write(i, &self.old.w, rw, ow)
    }
}

impl Scheme for Fd2Euler {
    fn amplification(&self, z: C) -> C {
        C::ONE + z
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

/// One scheme as data: all that validation, the runner and the physics
/// tests need to know of it. A new scheme is a module implementing
/// [`Scheme`] and one entry in [`SCHEMES`]; `tests/physics.rs` then checks
/// it for growth, dissipation, symmetries, order and determinism.
pub struct SchemeEntry {
    /// Its `time.scheme` name.
    pub name: &'static str,
    /// Order of accuracy in time (the step controller's exponent is
    /// `1/(order + 1)`; the temporal-order test expects it).
    pub order: u32,
    /// Whether [`Scheme::attempt`] gives an error estimate, so that the
    /// scheme accepts `time.tolerance`.
    pub adaptive: bool,
    /// A step inside the scheme's stability region at which the physics
    /// tests measure single-mode growth (MODEL.md §5, 64 × 256 grid).
    pub test_dt: f64,
    pub make: fn() -> Box<dyn Scheme>,
}

/// Every scheme (a static: one address per entry).
pub static SCHEMES: &[SchemeEntry] = &[
    SchemeEntry {
        name: "fd2-euler",
        order: 1,
        adaptive: false,
        test_dt: 0.1,
        make: || Box::new(Fd2Euler),
    },
    SchemeEntry {
        name: "fd2-rkc2",
        order: 2,
        adaptive: true,
        test_dt: 1.0,
        make: || Box::new(crate::rkc::Rkc2::default()),
    },
];

pub fn entry(name: &str) -> Option<&'static SchemeEntry> {
    SCHEMES.iter().find(|e| e.name == name)
}

pub fn by_name(name: &str) -> Option<Box<dyn Scheme>> {
    entry(name).map(|e| (e.make)())
}

/// Names of the schemes that accept `time.tolerance`.
pub fn adaptive_names() -> Vec<&'static str> {
    SCHEMES.iter().filter(|e| e.adaptive).map(|e| e.name).collect()
}
