//! Driving a scheme from the initial state to `t_end`.
//!
//! Steps are counted, never accumulated: `t = step·dt`, so frame and series
//! times are exact multiples of their intervals. Frames are saved at `t = 0`,
//! every `save_every`, and at `t_end`; series rows every `series_every` and
//! at `t_end`. A checkpoint follows every frame (and every
//! `checkpoint_every` steps if asked), so a killed run resumes from its last
//! frame at worst and ends bit-identical to an uninterrupted one.

use crate::checkpoint::{Position, SeriesRow, WorkDir, WorkError};
use crate::growth_bound;
use crate::scheme::{entry, Make};
use crate::stepping::BLOWUP_LIMIT;
use model::diagnostics::{deformation_texture, dissipation_at, free_energy, kymograph_lines, summary, uniformity};
use model::initial::Initial;
use model::rhs::reference::mean_order;
use model::{Coefficients, Field, Fields, Grid, ModelParams, Pressure, Real, Rhs};
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TimeSpec {
    pub scheme: String,
    /// The step; with `tolerance`, the first step tried.
    pub dt: f64,
    pub t_end: f64,
    pub save_every: f64,
    pub series_every: f64,
    /// Adaptive stepping: local error tolerance (absolute and relative).
    /// Absent from the hash when absent, so fixed-step hashes are unchanged.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<f64>,
    /// Largest step an adaptive run may take.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dt_max: Option<f64>,
}

/// Everything that determines a simulation's numbers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimSpec {
    pub model: ModelParams,
    pub grid: Grid,
    pub time: TimeSpec,
    pub initial: Initial,
}

/// How a run is carried out, without effect on its numbers.
#[derive(Clone, Debug, Default)]
pub struct Control {
    /// Extra checkpoints every this many steps (one follows every frame anyway).
    pub checkpoint_every_steps: Option<u64>,
    /// Identifies the run in its checkpoint (the content hash), so a work
    /// directory is never resumed by another run.
    pub run_key: String,
    /// Polled every step: non-zero asks the run to checkpoint and stop
    /// with [`RunError::Interrupted`] (a signal's handler sets it).
    pub interrupt: Option<&'static std::sync::atomic::AtomicUsize>,
    /// The threads the right-hand side's strips are sized for (0: those of
    /// the rayon pool the run is called in). Results do not depend on it.
    pub threads: usize,
}

/// Called as the run advances. Steps are real, accepted steps: a fixed-step
/// run knows their number in advance (`n_steps`), an adaptive one does not,
/// and its progress is its simulated time out of `t_end`.
pub trait Progress {
    /// The run starts, or resumes, at `step` and `time`.
    fn started(&self, _step: u64, _time: f64, _t_end: f64, _n_steps: Option<u64>) {}
    fn advanced(&self, step: u64, time: f64);
    /// Something the user should know (damaged work files discarded).
    fn note(&self, _message: &str) {}
}

/// No progress reporting.
pub struct Silent;
impl Progress for Silent {
    fn advanced(&self, _: u64, _: f64) {}
}

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Work(#[from] WorkError),
    #[error("unknown scheme {0:?}")]
    UnknownScheme(String),
    #[error("{0} has no error estimate: time.tolerance needs one of {adaptive:?}", adaptive = crate::scheme::adaptive_names())]
    NoErrorEstimate(&'static str),
    /// Stopped on request after a checkpoint at `time`.
    #[error("interrupted at t = {time}; rerun to resume")]
    Interrupted { time: f64 },
    #[error("blow-up at step {step} (t = {time}): {field} = {value} at grid point (i = {i}, j = {j}); the last good state is step {} (t = {})", step - 1, time - dt)]
    BlowUp {
        step: u64,
        time: f64,
        dt: f64,
        field: &'static str,
        i: usize,
        j: usize,
        value: f64,
        last_good: Box<Fields>,
    },
}

/// What a finished run left in its work directory.
#[derive(Clone, Debug, PartialEq)]
pub struct Finished {
    pub steps: u64,
    /// Rejected attempts (adaptive runs).
    pub rejected: u64,
    pub frames: u64,
    pub series_rows: u64,
    /// The step a checkpoint resumed from, if any.
    pub resumed_from: Option<u64>,
    /// The pressure actually applied (resolved from "balanced").
    pub pressure: f64,
}

/// `interval / dt` as a whole number of steps (the manifest layer checks it is one).
pub fn steps_of(interval: f64, dt: f64) -> u64 {
    ((interval / dt).round() as u64).max(1)
}

/// `p` of docs/model.md §4: a number, or `−ζ h ⟨q1⟩/R` of the initial state.
pub fn resolve_pressure(m: &ModelParams, initial: &Fields) -> f64 {
    match m.pressure {
        Pressure::Value(p) => p,
        Pressure::Balanced => {
            let q1_mean = initial.q1.iter().sum::<f64>() / initial.q1.len() as f64;
            -m.zeta * m.h * q1_mean / m.R
        }
    }
}

/// One series row ([`model::series::Columns`]).
pub(crate) fn series_row(
    rhs: &Rhs,
    m: &ModelParams,
    state: &Fields,
    scratch: &mut Fields,
    time: f64,
    dt: f64,
) -> SeriesRow {
    let dissipation = dissipation_at(rhs, state, scratch, m);
    let s = summary(state);
    let tex = deformation_texture(state);
    SeriesRow {
        scalars: model::series::Columns {
            time,
            free_energy: free_energy(state, &rhs.coef),
            dissipation,
            w_mean: s.w_mean,
            w_rms: s.w_rms,
            psi_mean: s.psi_mean,
            trq2_mean: s.trq2_mean,
            dt,
            phi_w: tex.phi,
            w_anisotropy: tex.anisotropy,
            mean_order: std::f64::consts::SQRT_2 * s.q1_mean.hypot(s.q2_mean),
            uniformity: uniformity(state, &s),
        },
        lines: kymograph_lines(state),
        modes: model::modes::director_modes(state),
    }
}

/// The step-size controller's tuning (Hairer–Nørsett–Wanner's standard
/// choices): the next step is `dt·clamp(safety·err^(−1/(p+1)), shrink, grow)`
/// for a method of order `p`. These move the numbers of adaptive runs, so
/// making them configurable means making them part of the hashed
/// [`TimeSpec`]; until then they are fixed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct StepControl {
    safety: f64,
    /// Smallest factor a step may shrink by at once.
    shrink: f64,
    /// Largest factor a step may grow by at once (also after `err = 0`).
    grow: f64,
}

impl Default for StepControl {
    fn default() -> Self {
        StepControl {
            safety: 0.8,
            shrink: 0.2,
            grow: 5.0,
        }
    }
}

impl StepControl {
    fn next_dt(&self, dt: f64, err: f64, order: u32) -> f64 {
        let factor = if err > 0.0 {
            self.safety * err.powf(-1.0 / (order as f64 + 1.0))
        } else {
            self.grow
        };
        dt * factor.clamp(self.shrink, self.grow)
    }
}

fn interrupted(control: &Control) -> bool {
    control
        .interrupt
        .is_some_and(|f| f.load(std::sync::atomic::Ordering::Relaxed) != 0)
}

/// What falls due after an accepted step.
struct Due {
    series: bool,
    frame: bool,
    /// The control's checkpoint interval has passed (a frame always
    /// checkpoints).
    checkpoint: bool,
    last: bool,
    /// Report the progress (every step of an adaptive run, every
    /// thousandth of a fixed-step one).
    report: bool,
}

/// The one output schedule of fixed and adaptive stepping alike: the series
/// row and the frame when due, a checkpoint with every frame and at the
/// control's interval, progress, and the stop on request (after a
/// checkpoint) — so both kinds of run write the same files the same way.
///
/// Whatever the precision `T` of the state, what is written is f64: an f32
/// state is widened (exactly) into `wide` first, its series row evaluated
/// by the f64 twin of the right-hand side (`diagnostics`), and its
/// checkpoint, holding f32 values widened, resumes it exactly.
struct Outputs<'a, T: Real> {
    work: &'a WorkDir,
    control: &'a Control,
    progress: &'a dyn Progress,
    rhs: &'a Rhs<T>,
    /// The f64 twin of `rhs` when `T` is not f64.
    diagnostics: Option<Rhs<f64>>,
    model: &'a ModelParams,
    rates: Fields,
    /// The state widened, when `T` is not f64.
    wide: Option<Fields>,
}

impl<'a, T: Real> Outputs<'a, T> {
    fn new(
        work: &'a WorkDir,
        control: &'a Control,
        progress: &'a dyn Progress,
        rhs: &'a Rhs<T>,
        model: &'a ModelParams,
    ) -> Self {
        let narrow = T::rhs_f64(rhs).is_none();
        Outputs {
            work,
            control,
            progress,
            rhs,
            diagnostics: narrow.then(|| rhs.twin()),
            model,
            rates: Fields::zeros(rhs.grid),
            wide: narrow.then(|| Fields::zeros(rhs.grid)),
        }
    }

    /// `state` as f64: itself, or widened into `wide`.
    fn widened<'s>(wide: &'s mut Option<Fields>, state: &'s Fields<T>) -> &'s Fields {
        match T::fields_f64(state) {
            Some(f) => f,
            None => {
                let w = wide.as_mut().expect("allocated for a narrow state");
                state.cast_into(w);
                w
            }
        }
    }

    fn series(&mut self, at: &mut Position, state: &Fields<T>, dt: f64) -> Result<(), RunError> {
        self.series_at(at, state, at.time, dt)
    }

    /// A series row of `state` at `time` (a dense-output row inside a step).
    fn series_at(&mut self, at: &mut Position, state: &Fields<T>, time: f64, dt: f64) -> Result<(), RunError> {
        let rhs = match (&self.diagnostics, T::rhs_f64(self.rhs)) {
            (_, Some(r)) | (Some(r), None) => r,
            (None, None) => unreachable!("a narrow state has its f64 twin"),
        };
        let state = Self::widened(&mut self.wide, state);
        let row = series_row(rhs, self.model, state, &mut self.rates, time, dt);
        self.work.append_series(&row)?;
        at.series_rows += 1;
        Ok(())
    }

    fn frame(&mut self, at: &mut Position, state: &Fields<T>) -> Result<(), RunError> {
        at.frames += 1;
        let state = Self::widened(&mut self.wide, state);
        self.work.write_frame(at.frames - 1, at, state)?;
        Ok(())
    }

    fn checkpoint(&mut self, at: &Position, state: &Fields<T>) -> Result<(), RunError> {
        let state = Self::widened(&mut self.wide, state);
        self.work.save_checkpoint(&self.control.run_key, at, state)?;
        Ok(())
    }

    fn after_step(&mut self, at: &mut Position, state: &Fields<T>, dt: f64, due: Due) -> Result<(), RunError> {
        if due.series {
            self.series(at, state, dt)?;
        }
        if due.frame {
            self.frame(at, state)?;
        }
        if due.frame || due.checkpoint {
            self.checkpoint(at, state)?;
        }
        if due.report {
            self.progress.advanced(at.step, at.time);
        }
        if !due.last && interrupted(self.control) {
            self.checkpoint(at, state)?;
            return Err(RunError::Interrupted { time: at.time });
        }
        Ok(())
    }
}

/// The state to start from: the last good checkpoint of the work directory
/// (later files discarded, and said so), or `initial` in an emptied one.
fn start<T: Real>(
    work: &WorkDir,
    control: &Control,
    progress: &dyn Progress,
    initial: Fields<T>,
    dt: f64,
) -> Result<(Fields<T>, Position, Option<u64>), RunError> {
    let grid = initial.grid;
    let (checkpoint, notes) = work.recover(grid, &control.run_key)?;
    for n in &notes {
        progress.note(n);
    }
    let resumed = match checkpoint {
        Some(c) => {
            work.rewind(c.at.frames, c.at.series_rows, grid)?;
            (c.state.cast(), c.at, Some(c.at.step))
        }
        None => {
            work.reset()?;
            let at = Position {
                step: 0,
                frames: 0,
                series_rows: 0,
                rejected: 0,
                time: 0.0,
                dt,
            };
            (initial, at, None)
        }
    };
    work.claim(&control.run_key)?;
    Ok(resumed)
}

/// Fixed steps, counted: `t = step·dt` exactly.
fn fixed_steps<T: Real>(
    scheme: &mut dyn crate::Scheme<T>,
    out: &mut Outputs<T>,
    at: &mut Position,
    mut state: Fields<T>,
    t: &TimeSpec,
) -> Result<(), RunError> {
    let n_steps = steps_of(t.t_end, t.dt);
    let per_save = steps_of(t.save_every, t.dt);
    let per_series = steps_of(t.series_every, t.dt);
    out.progress.started(at.step, at.time, t.t_end, Some(n_steps));
    let report_every = (n_steps / 1000).max(1);
    let mut next = Fields::zeros(state.grid);
    while at.step < n_steps {
        if scheme.step(out.rhs, &mut state, &mut next, t.dt).is_err() {
            return Err(blow_up(at.step + 1, (at.step + 1) as f64 * t.dt, t.dt, &next, state));
        }
        at.step += 1;
        at.time = at.step as f64 * t.dt;
        let last = at.step == n_steps;
        let due = Due {
            series: at.step.is_multiple_of(per_series) || last,
            frame: at.step.is_multiple_of(per_save) || last,
            checkpoint: out
                .control
                .checkpoint_every_steps
                .is_some_and(|c| at.step.is_multiple_of(c)),
            last,
            report: at.step.is_multiple_of(report_every) || last,
        };
        out.after_step(at, &state, t.dt, due)?;
    }
    Ok(())
}

/// Adaptive steps: each attempt is clipped so that frame times
/// (`k·save_every`, `t_end`) are hit exactly. Series rows stay at exact
/// multiples of `series_every` (a uniform time axis for the analysis) but do
/// not cut steps short: a row inside a step is the scheme's dense output at
/// its time ([`Scheme::interpolate`]), a row at a step's end is the state
/// itself. A scheme without dense output ends steps at series times too.
/// (Before `ADAPTIVE_NUMERICS_VERSION` 4 every scheme did, which capped the step at
/// `series_every`.) Besides the error estimate, `time.dt_max`
/// and the growth bound ([`growth_bound`]) limit each step.
fn adaptive_steps<T: Real>(
    scheme: &mut dyn crate::Scheme<T>,
    entry: &crate::scheme::SchemeEntry,
    out: &mut Outputs<T>,
    at: &mut Position,
    mut state: Fields<T>,
    t: &TimeSpec,
    tol: f64,
) -> Result<(), RunError> {
    let dt_max = t.dt_max.unwrap_or(f64::INFINITY);
    out.progress.started(at.step, at.time, t.t_end, None);
    let checkpoint_interval = out.control.checkpoint_every_steps.map(|c| c as f64 * t.dt);
    let mut last_checkpoint = at.time;
    let mut next = Fields::zeros(state.grid);
    let dense = scheme.dense_output();
    let mut inside = if dense { Some(Fields::zeros(state.grid)) } else { None };
    let series_time = |rows: u64| (rows as f64 * t.series_every).min(t.t_end);
    while at.time < t.t_end {
        let next_frame = (at.frames as f64 * t.save_every).min(t.t_end);
        let target = if dense {
            next_frame
        } else {
            next_frame.min(series_time(at.series_rows))
        };
        let h = at.dt.min(dt_max).min(target - at.time);
        let clipped = h < at.dt.min(dt_max);
        let err = match scheme.attempt(out.rhs, &mut state, &mut next, h, tol) {
            None => unreachable!("{} is registered as adaptive", entry.name),
            Some(Err(_)) => return Err(blow_up(at.step + 1, at.time + h, h, &next, state)),
            Some(Ok(e)) => e,
        };
        let proposal = StepControl::default().next_dt(h, err, entry.order).min(dt_max);
        if err > 1.0 {
            at.rejected += 1;
            at.dt = proposal;
            continue;
        }
        at.step += 1;
        let start = at.time;
        at.time = if (at.time + h - target).abs() <= 1e-12 * target.max(1.0) {
            target
        } else {
            at.time + h
        };
        at.dt = if clipped { at.dt.max(proposal) } else { proposal };
        if let Some(rate) = scheme.rate_after_step() {
            at.dt = at.dt.min(growth_bound::bounded_step(growth_bound::pattern_growth_rate(
                &state, rate,
            )));
        }
        if let Some(inside) = inside.as_mut() {
            // Rows due up to the step's end, each at its exact time; one
            // within rounding of the end is the end state itself.
            loop {
                let ts = series_time(at.series_rows);
                if (ts - at.time).abs() <= 1e-12 * at.time.max(1.0) {
                    out.series_at(at, &state, ts, h)?;
                    break;
                } else if ts > at.time {
                    break;
                }
                scheme.interpolate(&state, (ts - start) / h, inside);
                out.series_at(at, inside, ts, h)?;
            }
        }
        let due = Due {
            series: !dense && at.time == series_time(at.series_rows),
            frame: at.time == next_frame,
            checkpoint: checkpoint_interval.is_some_and(|c| at.time - last_checkpoint >= c),
            last: at.time >= t.t_end,
            report: true,
        };
        if due.frame || due.checkpoint {
            last_checkpoint = at.time;
        }
        out.after_step(at, &state, h, due)?;
    }
    Ok(())
}

/// The blow-up of the step to `time`: where `next` first went bad, and the
/// last good `state`.
fn blow_up<T: Real>(step: u64, time: f64, dt: f64, next: &Fields<T>, state: Fields<T>) -> RunError {
    let (field, i, j, value) = next.find_bad(BLOWUP_LIMIT).unwrap_or((Field::W, 0, 0, f64::NAN));
    RunError::BlowUp {
        step,
        time,
        dt,
        field: field.name(),
        i,
        j,
        value,
        last_good: Box::new(state.cast()),
    }
}

pub fn run(spec: &SimSpec, work: &WorkDir, control: &Control, progress: &dyn Progress) -> Result<Finished, RunError> {
    let t = &spec.time;
    let entry = entry(&t.scheme).ok_or_else(|| RunError::UnknownScheme(t.scheme.clone()))?;
    if t.tolerance.is_some() && !entry.adaptive {
        return Err(RunError::NoErrorEstimate(entry.name));
    }
    match entry.make {
        Make::F64(make) => run_in(make(), entry, spec, work, control, progress),
        Make::F32(make) => run_in(make(), entry, spec, work, control, progress),
    }
}

/// [`run`] with the scheme's state in `T`: the initial state is built in
/// f64 and rounded to `T` (its pressure resolved from the f64 state), and a
/// checkpoint resumes exactly, since it holds the `T` values widened.
fn run_in<T: Real>(
    mut scheme: Box<dyn crate::Scheme<T>>,
    entry: &crate::scheme::SchemeEntry,
    spec: &SimSpec,
    work: &WorkDir,
    control: &Control,
    progress: &dyn Progress,
) -> Result<Finished, RunError> {
    let grid = spec.grid;
    let t = &spec.time;
    let initial = spec.initial.build(grid);
    let pressure = resolve_pressure(&spec.model, &initial);
    let threads = match control.threads {
        0 => rayon::current_num_threads(),
        n => n,
    };
    let rhs = Rhs::<T>::new(grid, Coefficients::new(&spec.model, pressure), threads).about(mean_order(&initial));
    let initial: Fields<T> = initial.cast();
    scheme.prepare(&rhs, &initial, t.dt);
    let (state, mut at, resumed_from) = start(work, control, progress, initial, t.dt)?;
    let mut out = Outputs::new(work, control, progress, &rhs, &spec.model);
    if at.step == 0 && at.frames == 0 {
        out.series(&mut at, &state, t.dt)?;
        out.frame(&mut at, &state)?;
    }
    match t.tolerance {
        None => fixed_steps(scheme.as_mut(), &mut out, &mut at, state, t)?,
        Some(tol) => adaptive_steps(scheme.as_mut(), entry, &mut out, &mut at, state, t, tol)?,
    }
    Ok(Finished {
        steps: at.step,
        rejected: at.rejected,
        frames: at.frames,
        series_rows: at.series_rows,
        resumed_from,
        pressure,
    })
}
