//! `reproduce-figure`: compute what the targets and their figures' sources
//! miss (here, or as a Slurm job array), then draw; `-n` is the dry run.

use crate::commands::summary;
use crate::context::Context;
use crate::flags::{Executor, ReproduceFigureArgs};
use crate::pipeline::Outcome;
use crate::render::Drawn;
use crate::resolved::Resolved;
use crate::selection::Selection;
use anyhow::{bail, Result};
use std::time::Instant;
use store::Store;

pub fn run(ctx: &Context, a: ReproduceFigureArgs) -> Result<i32> {
    if a.dry_run {
        return crate::dry_run::run(ctx, &a.targets, &a.profile, a.force, a.json);
    }
    match a.executor {
        Executor::Local => reproduce_with(
            ctx,
            &a.targets,
            &a.profile,
            Mode {
                force: a.force,
                keep_going: a.keep_going,
                redraw_only: a.redraw_only,
            },
        ),
        Executor::Slurm => {
            if a.keep_going || a.redraw_only {
                bail!("--keep-going and --redraw-only are local: without --executor slurm");
            }
            if a.force {
                bail!("--force with --executor slurm: remove the results first (`gc`), or run locally");
            }
            let args: Vec<String> = a
                .sbatch_args
                .unwrap_or_default()
                .split_whitespace()
                .map(str::to_string)
                .collect();
            let [which] = &a.targets[..] else {
                bail!("--executor slurm: one target (an id or `all`), got {}", a.targets.len());
            };
            reproduce_slurm(ctx, which, &a.profile, a.chunk as usize, &args, a.wait)
        }
    }
}

/// The same plan as a local run, executed by [`crate::slurm::Slurm`]; draws
/// when every run is stored (at once with `--wait`, else on a later call).
fn reproduce_slurm(
    ctx: &Context,
    which: &str,
    profile: &str,
    chunk: usize,
    sbatch_args: &[String],
    wait: bool,
) -> Result<i32> {
    let sel = Selection::resolve(ctx, &[which], profile)?;
    let store = Store::open(&ctx.cache)?;
    let batch = sel.batch();
    // Overrides (`--set`) are part of the plan's name, as of its figures'.
    let label = ctx.overrides.label(profile);
    let name = crate::plan::name(which, &label);
    let missing = crate::pipeline::missing(&store, &batch, false);
    if missing.is_empty() {
        ctx.say(format!("{name}: nothing missing; drawing from the cache"));
        return reproduce(ctx, &[which.to_string()], profile, false);
    }
    if let Some(last) = crate::slurm::last_submission(ctx, &name) {
        let queued = crate::slurm::queued_tasks(&last.job_id).unwrap_or_default();
        if !queued.is_empty() && missing.iter().any(|&(e, i)| last.hashes.contains(&batch[e].hashes[i])) {
            println!(
                "{name}: job {} still has {} task(s) queued or running; not submitting again (`status {which}` to follow)",
                last.job_id,
                queued.len()
            );
            return Ok(0);
        }
    }
    let slurm = crate::slurm::Slurm {
        selection: which.to_string(),
        profile: label.clone(),
        chunk,
        sbatch_args: sbatch_args.to_vec(),
        wait,
    };
    let jobs = crate::job::Job::all_of(&batch, &missing, false);
    match crate::pipeline::ensure_with(ctx, &store, &batch, &jobs, &slurm) {
        Ok(_) if !wait => {
            println!(
                "run the same command again when it has ended (or add --wait) to draw; `status {which}` to follow"
            );
            Ok(0)
        }
        Ok(_) => reproduce(ctx, &[which.to_string()], profile, false),
        Err(e) => {
            eprintln!("error: {}", crate::terminal::describe(&e));
            let still = crate::pipeline::missing(&store, &batch, false).len();
            let logs = crate::slurm::last_submission(ctx, &name)
                .map(|sub| crate::slurm::progress(ctx, &store, &name, &sub).failed_logs)
                .unwrap_or_default();
            let logs: Vec<String> = logs.iter().map(|l| l.display().to_string()).collect();
            println!(
                "{name}: {still} of {} run(s) failed; see {}; submitting again runs only those",
                missing.len(),
                logs.join(", ")
            );
            Ok(1)
        }
    }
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

/// Draws the figure; a result that fails verification on the way has
/// been moved aside: say so, recompute it, and draw again.
fn draw_recomputing_damaged(
    ctx: &Context,
    store: &Store,
    r: &Resolved,
    deps: &[Resolved],
    force: bool,
) -> Result<Drawn> {
    let mut attempts = r.hashes.len() + deps.iter().map(|d| d.hashes.len()).sum::<usize>() + 1;
    loop {
        match crate::render::draw(ctx, store, r, deps, force) {
            Err(e) if damaged(&e) && attempts > 0 => {
                attempts -= 1;
                eprintln!("{}: {}; recomputing it", r.experiment.id, crate::terminal::describe(&e));
                let batch: Vec<&Resolved> = std::iter::once(r).chain(deps).collect();
                crate::pipeline::ensure_all(ctx, store, &batch, false)?;
            }
            other => return other,
        }
    }
}

/// How a local reproduction treats failures and the cache.
#[derive(Clone, Copy, Debug, Default)]
struct Mode {
    force: bool,
    /// Finish the other targets when one fails; exit 2 at the end.
    keep_going: bool,
    /// Compute nothing; redraw every target from the cache.
    redraw_only: bool,
}

fn reproduce(ctx: &Context, targets: &[String], profile: &str, force: bool) -> Result<i32> {
    reproduce_with(
        ctx,
        targets,
        profile,
        Mode {
            force,
            ..Mode::default()
        },
    )
}

fn reproduce_with(ctx: &Context, targets: &[String], profile: &str, mode: Mode) -> Result<i32> {
    let sel = Selection::resolve(ctx, targets, profile)?;
    let store = Store::open(&ctx.cache)?;
    let t0 = Instant::now();
    // Everything missing, from every experiment and dependency, in one batch
    // (small runs side by side across experiments) — unless a failure must
    // not stop the other targets, when each target computes its own.
    let batch_outcomes = if mode.keep_going || mode.redraw_only {
        None
    } else {
        Some(crate::pipeline::ensure_all(ctx, &store, &sel.batch(), mode.force)?)
    };
    let t_batch = t0.elapsed().as_secs_f64();
    let mut failed = vec![];
    for (k, (r, deps)) in sel.targets.iter().zip(&sel.dependencies).enumerate() {
        crate::signals::check()?;
        let group: Vec<&Resolved> = std::iter::once(r).chain(deps).collect();
        let result = match &batch_outcomes {
            Some(all) => Ok(outcomes_of(&sel, all, k)),
            None => target_outcomes(ctx, &store, &group, mode),
        }
        .and_then(|outcomes| report(ctx, &store, r, deps, &outcomes, mode));
        if let Err(e) = result {
            if !mode.keep_going {
                return Err(e);
            }
            eprintln!("error: {}: {}", r.experiment.id, crate::terminal::describe(&e));
            failed.push(r.experiment.id.clone());
        }
    }
    if batch_outcomes.is_some() {
        ctx.say(format!("computing took {t_batch:.1} s of wall time in all"));
    }
    if !failed.is_empty() {
        eprintln!(
            "{} of {} target(s) failed: {} (the others are drawn)",
            failed.len(),
            sel.targets.len(),
            failed.join(", ")
        );
        return Ok(2);
    }
    Ok(0)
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

/// One target's results: computed as needed, or (`--redraw-only`) all
/// from the cache, naming what is missing.
fn target_outcomes(ctx: &Context, store: &Store, group: &[&Resolved], mode: Mode) -> Result<Vec<Outcome>> {
    if mode.redraw_only {
        let missing = crate::pipeline::missing(store, group, false);
        if !missing.is_empty() {
            let names: Vec<String> = missing.iter().map(|&(e, i)| group[e].label(i)).collect();
            bail!(
                "{} result(s) not in the cache ({}); --redraw-only computes nothing",
                names.len(),
                names.join(", ")
            );
        }
    }
    let force = mode.force && !mode.redraw_only;
    Ok(crate::pipeline::ensure_all(ctx, store, group, force)?.concat())
}

/// Draws one target and prints its line.
fn report(
    ctx: &Context,
    store: &Store,
    r: &Resolved,
    deps: &[Resolved],
    outcomes: &[Outcome],
    mode: Mode,
) -> Result<()> {
    let t0 = Instant::now();
    let t_compute: f64 = outcomes.iter().map(|o| o.wall_time_s).sum();
    let drawn = if mode.redraw_only {
        crate::render::draw(ctx, store, r, deps, true)?
    } else {
        draw_recomputing_damaged(ctx, store, r, deps, mode.force)?
    };
    let (computed, cached) = summary(outcomes);
    let t_draw = t0.elapsed().as_secs_f64();
    let figure = match &drawn {
        Drawn::Drawn(png, svg) => format!("drawn in {t_draw:.2} s → {}, {}", png.display(), svg.display()),
        Drawn::UpToDate(png, svg) => {
            format!("up to date → {}, {}", png.display(), svg.display())
        }
        Drawn::NoFigure => "no [figure] section".into(),
    };
    println!(
        "{}: {} result(s), {computed} computed, {cached} cached ({t_compute:.2} s of runs); figure {figure}",
        r.experiment.id,
        outcomes.len()
    );
    Ok(())
}
