//! The scheme registry, and the paper's scheme. The trait every scheme
//! implements lives in [`crate::stepping`], so schemes in modules of their
//! own (`rkc`) import it without importing the registry that names them.

use model::{Field, Fields, Real, Rhs, Sink, UpdateSink};

use crate::stepping::beyond_limit;
pub use crate::stepping::{Scheme, StepFailure, C};

/// Forward Euler on the fd2 right-hand side: the paper's scheme.
///
/// Steps in place ([`Rhs::apply_in_place`]: one state array streamed
/// instead of two), so a failed step would leave the
/// state half updated; the scheme's contract (on failure `state` is the last
/// good state, `next` the bad one) is kept by a copy of the state every
/// [`BACKUP_EVERY`] steps: on failure the copy is stepped forward again, out
/// of place, to the last good state (the same arithmetic, so the same bits)
/// and the failing step repeated into `next`.
/// In the precision `T` of its state: `Fd2Euler<f32>` is `fd2-euler-f32`,
/// the same arithmetic with f32 values.
pub struct Fd2Euler<T: Real = f64> {
    /// The state some steps back, and the steps taken since.
    backup: Option<Fields<T>>,
    since: Vec<f64>,
}

impl<T: Real> Default for Fd2Euler<T> {
    fn default() -> Self {
        Fd2Euler {
            backup: None,
            since: Vec::new(),
        }
    }
}

/// Steps between copies of the state (one 15 MB copy per 64 steps at 614²,
/// and at most 64 steps recomputed after a blow-up).
const BACKUP_EVERY: usize = 64;

/// `to = from`, field by field into the existing arrays (`clone_from` of a
/// derived `Clone` allocates anew, and the time loop allocates nothing).
fn copy<T: Real>(from: &Fields<T>, to: &mut Fields<T>) {
    for f in Field::ALL {
        to.get_mut(f).copy_from_slice(from.get(f));
    }
}

/// The Euler update in place: the row holds `y` and receives `y + dt·F`.
struct EulerUpdate<T> {
    dt: T,
}

impl<T: Real> UpdateSink<T> for EulerUpdate<T> {
    #[inline(always)]
    fn row(&self, _: Field, _: usize, rate: &[T], row: &mut [T]) -> bool {
        let n = row.len();
        let rate = &rate[..n];
        let mut bad = 0u64;
        for j in 0..n {
            // `row[j] + dt·rate[j]`: the arithmetic of `EulerSink::write`.
            let x = row[j] + self.dt * rate[j];
            row[j] = x;
            bad |= beyond_limit(x);
        }
        bad == 0
    }
}

struct EulerSink<'a, T: Real> {
    old: &'a Fields<T>,
    dt: T,
}

impl<T: Real> EulerSink<'_, T> {
    #[inline(always)]
    fn write(&self, i: usize, old: &[T], r: &[T], out: &mut [T]) -> bool {
        let ns = self.old.grid.ns;
        let o = &old[i * ns..(i + 1) * ns];
        let mut bad = 0u64;
        for ((x, &a), &b) in out.iter_mut().zip(o).zip(r) {
            *x = a + self.dt * b;
            bad |= beyond_limit(*x);
        }
        bad == 0
    }
}

impl<T: Real> Sink<T> for EulerSink<'_, T> {
    #[inline(always)]
    fn q_row(&self, i: usize, [r1, r2]: [&[T]; 2], [o1, o2]: [&mut [T]; 2]) -> bool {
        self.write(i, &self.old.q1, r1, o1) & self.write(i, &self.old.q2, r2, o2)
    }
    #[inline(always)]
    fn uvw_row(&self, i: usize, [ru, rv, rw]: [&[T]; 3], [ou, ov, ow]: [&mut [T]; 3]) -> bool {
        self.write(i, &self.old.u, ru, ou) & self.write(i, &self.old.v, rv, ov) & self.write(i, &self.old.w, rw, ow)
    }
}

impl<T: Real> Scheme<T> for Fd2Euler<T> {
    fn amplification(&self, z: C) -> C {
        C::ONE + z
    }

    fn prepare(&mut self, _rhs: &Rhs<T>, _initial: &Fields<T>, _dt: f64) {
        self.backup = None;
    }

    fn step(&mut self, rhs: &Rhs<T>, state: &mut Fields<T>, next: &mut Fields<T>, dt: f64) -> Result<(), StepFailure> {
        match self.backup.as_mut() {
            Some(b) if b.grid == state.grid => {
                if self.since.len() == BACKUP_EVERY {
                    copy(state, b);
                    self.since.clear();
                }
            }
            _ => {
                self.backup = Some(state.clone());
                self.since = Vec::with_capacity(BACKUP_EVERY);
            }
        }
        if rhs.apply_in_place(state, &EulerUpdate { dt: T::of(dt) }) {
            self.since.push(dt);
            return Ok(());
        }
        // Back to the last good state: the copy, stepped out of place.
        copy(self.backup.as_ref().expect("taken above"), state);
        for &h in &self.since {
            let ok = rhs.apply(
                state,
                next,
                &EulerSink {
                    old: state,
                    dt: T::of(h),
                },
            );
            assert!(ok, "a step that passed in place fails out of place");
            std::mem::swap(state, next);
        }
        if rhs.apply(
            state,
            next,
            &EulerSink {
                old: state,
                dt: T::of(dt),
            },
        ) {
            // Cannot happen (the same arithmetic as in place); if it did,
            // this is the step's well-defined result.
            std::mem::swap(state, next);
            self.since.push(dt);
            return Ok(());
        }
        Err(StepFailure)
    }
}

/// The float type a scheme's state and kernel use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Precision {
    F64,
    /// f32 state and point functions; sums, norms, the error estimate and
    /// the diagnostics in f64 (docs/solver.md, "Single precision").
    F32,
}

impl Precision {
    pub fn name(self) -> &'static str {
        match self {
            Precision::F64 => f64::NAME,
            Precision::F32 => f32::NAME,
        }
    }

    /// The unit roundoff of the state's type, which sets the tolerances
    /// the physics tests hold a scheme to.
    pub fn unit_roundoff(self) -> f64 {
        match self {
            Precision::F64 => f64::UNIT_ROUNDOFF,
            Precision::F32 => f32::UNIT_ROUNDOFF,
        }
    }
}

/// How to build a scheme: in the precision of its entry.
#[derive(Clone, Copy)]
pub enum Make {
    F64(fn() -> Box<dyn Scheme>),
    F32(fn() -> Box<dyn Scheme<f32>>),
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
    /// tests measure single-mode growth (docs/model.md §5, 64 × 256 grid).
    pub test_dt: f64,
    pub make: Make,
}

impl SchemeEntry {
    pub fn precision(&self) -> Precision {
        match self.make {
            Make::F64(_) => Precision::F64,
            Make::F32(_) => Precision::F32,
        }
    }

    /// The scheme behind the f64 interface: itself for an f64 scheme; an
    /// f32 one inside [`crate::widened::Widened`], which steps the f32
    /// scheme on f32 copies of the state (the same values as a run of it:
    /// an f32 state widens to f64 and back exactly). For tests and tools
    /// that hold f64 states; runs step f32 states directly.
    pub fn instantiate(&self) -> Box<dyn Scheme> {
        match self.make {
            Make::F64(make) => make(),
            Make::F32(make) => Box::new(crate::widened::Widened::new(make())),
        }
    }
}

/// Every scheme (a static: one address per entry).
pub static SCHEMES: &[SchemeEntry] = &[
    SchemeEntry {
        name: "fd2-euler",
        order: 1,
        adaptive: false,
        test_dt: 0.1,
        make: Make::F64(|| Box::new(Fd2Euler::<f64>::default())),
    },
    SchemeEntry {
        name: "fd2-rkc2",
        order: 2,
        adaptive: true,
        test_dt: 1.0,
        make: Make::F64(|| Box::new(crate::rkc::Rkc2::<f64>::default())),
    },
    SchemeEntry {
        name: "fd2-euler-f32",
        order: 1,
        adaptive: false,
        test_dt: 0.1,
        make: Make::F32(|| Box::new(Fd2Euler::<f32>::default())),
    },
    SchemeEntry {
        name: "fd2-rkc2-f32",
        order: 2,
        adaptive: true,
        test_dt: 1.0,
        make: Make::F32(|| Box::new(crate::rkc::Rkc2::<f32>::default())),
    },
];

pub fn entry(name: &str) -> Option<&'static SchemeEntry> {
    SCHEMES.iter().find(|e| e.name == name)
}

/// The scheme of that name behind the f64 interface ([`SchemeEntry::instantiate`]).
pub fn by_name(name: &str) -> Option<Box<dyn Scheme>> {
    entry(name).map(SchemeEntry::instantiate)
}

/// Names of the schemes that accept `time.tolerance`.
pub fn adaptive_names() -> Vec<&'static str> {
    SCHEMES.iter().filter(|e| e.adaptive).map(|e| e.name).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use model::{Coefficients, Grid, ModelParams};

    /// The step as it was before it went in place: out of place, then swap.
    fn out_of_place(rhs: &Rhs, state: &mut Fields, next: &mut Fields, dt: f64) -> bool {
        let ok = rhs.apply(state, next, &EulerSink { old: state, dt });
        if ok {
            std::mem::swap(state, next);
        }
        ok
    }

    fn bits(f: &Fields) -> Vec<u64> {
        Field::ALL
            .iter()
            .flat_map(|&x| f.get(x).iter().map(|v| v.to_bits()))
            .collect()
    }

    /// Stepped in place, fd2-euler gives the out-of-place steps' bits, and
    /// when a step fails (here an unstable `dt`, after more than one backup
    /// interval) `state` is the last good state and `next` the bad one,
    /// exactly as out of place.
    #[test]
    fn in_place_steps_keep_the_failure_contract() {
        let grid = Grid::new(24, 32, 24.0, 10.0);
        let params = ModelParams {
            zeta: -0.04,
            lambda: 0.01,
            ..ModelParams::default()
        };
        let rhs = Rhs::new(grid, Coefficients::new(&params, 0.0), rayon::current_num_threads());
        let mut start = Fields::zeros(grid);
        for (n, fl) in Field::ALL.iter().enumerate() {
            for (k, x) in start.get_mut(*fl).iter_mut().enumerate() {
                let base = [0.0, 0.0, 0.0, 0.0, std::f64::consts::FRAC_1_SQRT_2][n];
                *x = base + 1e-6 * (((k * 7919 + n * 104729) % 1013) as f64 / 1013.0 - 0.5);
            }
        }
        // Just past the stability limit of this grid: the blow-up comes at
        // step 255, after three backup refreshes.
        let dt = 0.66;
        let (mut a, mut b) = (start.clone(), start.clone());
        let (mut na, mut nb) = (Fields::zeros(grid), Fields::zeros(grid));
        let mut euler = Fd2Euler::default();
        let mut steps = 0;
        loop {
            let (fine, reference) = (
                euler.step(&rhs, &mut a, &mut na, dt).is_ok(),
                out_of_place(&rhs, &mut b, &mut nb, dt),
            );
            assert_eq!(fine, reference, "step {steps}: one failed, the other did not");
            assert!(bits(&a) == bits(&b), "step {steps}: the states differ");
            if !fine {
                assert!(bits(&na) == bits(&nb), "step {steps}: the bad states differ");
                break;
            }
            steps += 1;
            assert!(steps < 2000, "dt = {dt} did not blow up");
        }
        assert!(
            steps > BACKUP_EVERY,
            "the blow-up came after {steps} steps, within the first backup interval"
        );
    }
}
