//! Reproducing figures: compute what the targets and their figures' sources
//! miss (here, or as a Slurm job array), then draw each target, recomputing a
//! result found damaged on the way. The caller decides what to print: every
//! target's end is handed to it as it happens ([`Target`]), and the whole
//! comes back as a value ([`Reproduced`], [`SlurmOutcome`]).

use crate::context::Context;
use crate::ensure::{Outcome, Status};
use crate::render::Drawn;
use crate::resolved::Resolved;
use crate::selection::Selection;
use anyhow::{bail, Result};
use std::path::PathBuf;
use std::time::Instant;
use store::Store;

/// How a local reproduction treats failures and the cache.
#[derive(Clone, Copy, Debug, Default)]
pub struct Mode {
    /// Recompute even cached results, and redraw.
    pub force: bool,
    /// Finish the other targets when one fails.
    pub keep_going: bool,
    /// Compute nothing; redraw every target from the cache.
    pub redraw_only: bool,
}

/// One target, drawn.
#[derive(Debug)]
pub struct Target {
    pub id: String,
    /// Its results and those of the experiments its figure draws from.
    pub outcomes: Vec<Outcome>,
    pub drawn: Drawn,
    /// Seconds spent drawing (and recomputing what was damaged).
    pub draw_s: f64,
}

impl Target {
    /// `(computed, cached)` among the outcomes.
    pub fn counts(&self) -> (usize, usize) {
        counts(&self.outcomes)
    }

    /// Seconds of runs this call spent on the target's results.
    pub fn compute_s(&self) -> f64 {
        self.outcomes.iter().map(|o| o.wall_time_s).sum()
    }
}

/// `(computed, cached)` among `outcomes`.
pub fn counts(outcomes: &[Outcome]) -> (usize, usize) {
    let computed = outcomes.iter().filter(|o| o.status == Status::Computed).count();
    (computed, outcomes.len() - computed)
}

/// What a local reproduction did.
#[derive(Debug, Default)]
pub struct Reproduced {
    /// Targets drawn, in order.
    pub drawn: Vec<String>,
    /// Targets that failed under [`Mode::keep_going`], with why.
    pub failed: Vec<(String, anyhow::Error)>,
    /// Wall time of computing everything missing in one batch (`None`
    /// when each target computed its own).
    pub batch_s: Option<f64>,
}

/// Something that happened while reproducing, handed to the caller as it
/// happens (so that a long reproduction reports each target when it is done).
pub enum Event<'a> {
    Drawn(&'a Target),
    /// A target failed and [`Mode::keep_going`] goes on with the others.
    Failed(&'a str, &'a anyhow::Error),
    /// A result failed verification while drawing; it has been moved aside
    /// and is recomputed.
    Recomputing(&'a str, &'a anyhow::Error),
}

/// Computes what `targets` miss and draws them. Without
/// [`Mode::keep_going`] or [`Mode::redraw_only`] everything missing, from
/// every target and dependency, is computed first in one batch (small runs
/// side by side across experiments), and the first failure is the error;
/// with them each target computes its own, and (keep-going) a failed target
/// does not stop the others.
pub fn reproduce(
    ctx: &Context,
    targets: &[String],
    profile: &str,
    mode: Mode,
    on: &mut dyn FnMut(Event),
) -> Result<Reproduced> {
    let sel = Selection::resolve(ctx, targets, profile)?;
    let store = Store::open(&ctx.cache)?;
    let t0 = Instant::now();
    let batch = if mode.keep_going || mode.redraw_only {
        None
    } else {
        Some(crate::ensure::ensure_all(ctx, &store, &sel.batch(), mode.force)?)
    };
    let mut done = Reproduced {
        batch_s: batch.as_ref().map(|_| t0.elapsed().as_secs_f64()),
        ..Reproduced::default()
    };
    for (k, (r, deps)) in sel.targets.iter().zip(&sel.dependencies).enumerate() {
        ctx.control.check()?;
        let group: Vec<&Resolved> = std::iter::once(r).chain(deps).collect();
        let result = match &batch {
            Some(all) => Ok(outcomes_of(&sel, all, k)),
            None => target_outcomes(ctx, &store, &group, mode),
        }
        .and_then(|outcomes| draw_target(ctx, &store, r, deps, outcomes, mode, on));
        match result {
            Ok(t) => {
                on(Event::Drawn(&t));
                done.drawn.push(t.id);
            }
            Err(e) if mode.keep_going => {
                on(Event::Failed(&r.experiment.id, &e));
                done.failed.push((r.experiment.id.clone(), e));
            }
            Err(e) => return Err(e),
        }
    }
    Ok(done)
}

/// The outcomes of target `k` and its dependencies, from the whole batch's.
fn outcomes_of(sel: &Selection, all: &[Vec<Outcome>], k: usize) -> Vec<Outcome> {
    let first_dep = sel.targets.len() + sel.dependencies[..k].iter().map(Vec::len).sum::<usize>();
    let mut out = all[k].clone();
    for d in &all[first_dep..first_dep + sel.dependencies[k].len()] {
        out.extend(d.iter().cloned());
    }
    out
}

/// One target's results: computed as needed, or (`redraw_only`) all from
/// the cache, naming what is missing.
fn target_outcomes(ctx: &Context, store: &Store, group: &[&Resolved], mode: Mode) -> Result<Vec<Outcome>> {
    if mode.redraw_only {
        let missing = crate::ensure::missing(store, group, false);
        if !missing.is_empty() {
            let names: Vec<String> = missing.iter().map(|&(e, i)| group[e].points[i].label.clone()).collect();
            bail!(
                "{} result(s) not in the cache ({}); --redraw-only computes nothing",
                names.len(),
                names.join(", ")
            );
        }
    }
    let force = mode.force && !mode.redraw_only;
    Ok(crate::ensure::ensure_all(ctx, store, group, force)?.concat())
}

fn draw_target(
    ctx: &Context,
    store: &Store,
    r: &Resolved,
    deps: &[Resolved],
    outcomes: Vec<Outcome>,
    mode: Mode,
    on: &mut dyn FnMut(Event),
) -> Result<Target> {
    let t0 = Instant::now();
    let drawn = if mode.redraw_only {
        crate::render::draw(ctx, store, r, deps, true)?
    } else {
        draw_recomputing_damaged(ctx, store, r, deps, mode.force, on)?
    };
    Ok(Target {
        id: r.experiment.id.clone(),
        outcomes,
        drawn,
        draw_s: t0.elapsed().as_secs_f64(),
    })
}

/// Whether an error chain holds a result that failed verification (and
/// has been moved aside).
fn damaged(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        matches!(
            c.downcast_ref::<store::StoreError>(),
            Some(store::StoreError::Damaged { .. })
        )
    })
}

/// Draws the figure; a result that fails verification on the way has been
/// moved aside: say so, recompute it, and draw again (at most once per
/// result, so a store that damages everything it writes cannot loop).
fn draw_recomputing_damaged(
    ctx: &Context,
    store: &Store,
    r: &Resolved,
    deps: &[Resolved],
    force: bool,
    on: &mut dyn FnMut(Event),
) -> Result<Drawn> {
    let mut attempts = r.points.len() + deps.iter().map(|d| d.points.len()).sum::<usize>() + 1;
    loop {
        match crate::render::draw(ctx, store, r, deps, force) {
            Err(e) if damaged(&e) && attempts > 0 => {
                attempts -= 1;
                on(Event::Recomputing(&r.experiment.id, &e));
                let batch: Vec<&Resolved> = std::iter::once(r).chain(deps).collect();
                crate::ensure::ensure_all(ctx, store, &batch, false)?;
            }
            other => return other,
        }
    }
}

/// A Slurm reproduction's options (`reproduce-figure --executor slurm`).
#[derive(Clone, Debug)]
pub struct SlurmRequest {
    /// One target: an id or `all` (the submission is named after it).
    pub which: String,
    pub profile: String,
    /// Runs per array task.
    pub chunk: usize,
    pub sbatch_args: Vec<String>,
    /// Block until the job has ended, then draw.
    pub wait: bool,
}

/// What a Slurm reproduction did.
#[derive(Debug)]
pub enum SlurmOutcome {
    /// Nothing was missing, or the job ran to the end (`wait`): drawn.
    Drawn { name: String, reproduced: Reproduced },
    /// The previous job still has tasks for these runs: nothing submitted.
    StillQueued { name: String, job_id: String, tasks: usize },
    /// Submitted; a later call (or `wait`) draws.
    Submitted { name: String },
    /// The job ended with runs not stored: how many, of how many, why, and
    /// the failed tasks' logs. Submitting again runs only those.
    RunsFailed {
        name: String,
        still_missing: usize,
        of: usize,
        error: anyhow::Error,
        logs: Vec<PathBuf>,
    },
}

/// The plan a local run would make, executed by [`crate::slurm::Slurm`]:
/// submits what is missing unless the previous submission still has tasks
/// for it queued or running, and draws when every run is stored (at once
/// with `wait`, else on a later call).
pub fn reproduce_slurm(ctx: &Context, req: &SlurmRequest, on: &mut dyn FnMut(Event)) -> Result<SlurmOutcome> {
    let sel = Selection::resolve(ctx, &[req.which.as_str()], &req.profile)?;
    let store = Store::open(&ctx.cache)?;
    let batch = sel.batch();
    // Overrides (`--set`) are part of the plan's name, as of its figures'.
    let label = ctx.overrides.label(&req.profile);
    let name = crate::plan::name(&req.which, &label);
    let draw = |on: &mut dyn FnMut(Event)| -> Result<Reproduced> {
        reproduce(ctx, std::slice::from_ref(&req.which), &req.profile, Mode::default(), on)
    };
    let missing = crate::ensure::missing(&store, &batch, false);
    if missing.is_empty() {
        ctx.say(format!("{name}: nothing missing; drawing from the cache"));
        return Ok(SlurmOutcome::Drawn {
            reproduced: draw(on)?,
            name,
        });
    }
    if let Some(last) = crate::slurm::last_submission(ctx, &name) {
        let queued = crate::slurm::queued_tasks(&last.job_id).unwrap_or_default();
        if !queued.is_empty()
            && missing
                .iter()
                .any(|&(e, i)| last.hashes.contains(&batch[e].points[i].hash))
        {
            return Ok(SlurmOutcome::StillQueued {
                name,
                job_id: last.job_id,
                tasks: queued.len(),
            });
        }
    }
    let slurm = crate::slurm::Slurm {
        selection: req.which.clone(),
        profile: label,
        chunk: req.chunk,
        sbatch_args: req.sbatch_args.clone(),
        wait: req.wait,
    };
    let jobs = crate::job::Job::all_of(&batch, &missing, false);
    match crate::ensure::ensure_with(ctx, &store, &batch, &jobs, &slurm) {
        Ok(_) if !req.wait => Ok(SlurmOutcome::Submitted { name }),
        Ok(_) => Ok(SlurmOutcome::Drawn {
            reproduced: draw(on)?,
            name,
        }),
        Err(error) => {
            let still_missing = crate::ensure::missing(&store, &batch, false).len();
            let logs = crate::slurm::last_submission(ctx, &name)
                .map(|sub| crate::slurm::progress(ctx, &store, &name, &sub).failed_logs)
                .unwrap_or_default();
            Ok(SlurmOutcome::RunsFailed {
                name,
                still_missing,
                of: missing.len(),
                error,
                logs,
            })
        }
    }
}
