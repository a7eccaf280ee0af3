//! An f32 scheme behind the f64 interface of [`Scheme`], for code that
//! holds f64 states: the physics tests, which run every registered scheme
//! through the same checks, and tools. Each call narrows the state to f32,
//! steps the f32 scheme with the f32 twin of the right-hand side, and widens
//! the result back. Between steps the f64 state holds f32 values, which
//! narrow exactly, so the trajectory is the f32 scheme's own, bit for bit,
//! as in a run ([`crate::run`] steps the f32 state directly and widens only
//! what it writes).

use crate::stepping::{Scheme, StepFailure, C};
use model::rhs::reference::mean_order;
use model::{Coefficients, Fields, Grid, Rhs};

pub struct Widened {
    inner: Box<dyn Scheme<f32>>,
    /// The f32 twin of the last right-hand side seen, and what it was built from.
    rhs: Option<(Grid, Coefficients, Rhs<f32>)>,
    /// The kernel's reference, from the state prepared for or first
    /// stepped, as a run takes it from its initial state.
    reference: Option<[f64; 2]>,
    /// The f32 state and workspace, kept so that dense output and the rate
    /// after a step refer to the state last stepped.
    state: Option<Fields<f32>>,
    next: Option<Fields<f32>>,
    /// [`Scheme::rate_after_step`] of the inner scheme, widened.
    rate: Option<Fields>,
}

impl Widened {
    pub fn new(inner: Box<dyn Scheme<f32>>) -> Widened {
        Widened {
            inner,
            rhs: None,
            reference: None,
            state: None,
            next: None,
            rate: None,
        }
    }

    /// The f32 twin of `rhs` about the reference of `state` (the first one
    /// seen), rebuilt when the grid or the constants change.
    fn twin(&mut self, rhs: &Rhs, state: &Fields) -> &Rhs<f32> {
        let reference = *self.reference.get_or_insert_with(|| mean_order(state));
        if self
            .rhs
            .as_ref()
            .is_none_or(|(g, c, _)| *g != rhs.grid || *c != rhs.coef)
        {
            self.rhs = Some((rhs.grid, rhs.coef, rhs.twin().about(reference)));
        }
        &self.rhs.as_ref().expect("set above").2
    }

    /// Narrows `state` into the f32 state (allocated on first use).
    fn narrow(&mut self, state: &Fields) {
        let grid = state.grid;
        let s = self.state.get_or_insert_with(|| Fields::zeros(grid));
        if s.grid != grid {
            *s = Fields::zeros(grid);
        }
        state.cast_into(s);
        if self.next.as_ref().is_none_or(|n| n.grid != grid) {
            self.next = Some(Fields::zeros(grid));
        }
    }

    /// The f32 state and workspace back into `state` and `next`, and the
    /// inner scheme's rate after the step, widened.
    fn widen(&mut self, state: &mut Fields, next: &mut Fields) {
        self.state.as_ref().expect("narrowed").cast_into(state);
        self.next.as_ref().expect("narrowed").cast_into(next);
        self.rate = self.inner.rate_after_step().map(|r| r.cast());
    }
}

impl Scheme for Widened {
    fn prepare(&mut self, rhs: &Rhs, initial: &Fields, dt: f64) {
        self.rate = None;
        let narrow: Fields<f32> = initial.cast();
        self.reference = Some(mean_order(initial));
        self.rhs = None;
        self.twin(rhs, initial);
        let (_, _, r) = self.rhs.as_ref().expect("built");
        self.inner.prepare(r, &narrow, dt);
    }

    fn step(&mut self, rhs: &Rhs, state: &mut Fields, next: &mut Fields, dt: f64) -> Result<(), StepFailure> {
        self.twin(rhs, state);
        self.narrow(state);
        let (_, _, r) = self.rhs.as_ref().expect("built");
        let result = self.inner.step(
            r,
            self.state.as_mut().expect("narrowed"),
            self.next.as_mut().expect("narrowed"),
            dt,
        );
        self.widen(state, next);
        result
    }

    fn attempt(
        &mut self,
        rhs: &Rhs,
        state: &mut Fields,
        next: &mut Fields,
        dt: f64,
        tol: f64,
    ) -> Option<Result<f64, StepFailure>> {
        self.twin(rhs, state);
        self.narrow(state);
        let (_, _, r) = self.rhs.as_ref().expect("built");
        let result = self.inner.attempt(
            r,
            self.state.as_mut().expect("narrowed"),
            self.next.as_mut().expect("narrowed"),
            dt,
            tol,
        );
        self.widen(state, next);
        result
    }

    fn amplification(&self, z: C) -> C {
        self.inner.amplification(z)
    }

    fn stages(&self) -> Option<usize> {
        self.inner.stages()
    }

    fn rate_after_step(&self) -> Option<&Fields> {
        self.rate.as_ref()
    }

    fn dense_output(&self) -> bool {
        self.inner.dense_output()
    }

    fn interpolate(&self, _state: &Fields, theta: f64, out: &mut Fields) {
        let state = self.state.as_ref().expect("interpolate follows an attempt");
        let mut narrow = Fields::<f32>::zeros(state.grid);
        self.inner.interpolate(state, theta, &mut narrow);
        narrow.cast_into(out);
    }
}
