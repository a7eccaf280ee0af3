//! `reproduce-figure`: compute what the targets and their figures' sources
//! miss (here, or as a Slurm job array), then draw; `-n` is the dry run.

use crate::commands::summary;
use crate::context::Context;
use crate::flags::{Executor, ReproduceFigureArgs};
use crate::render::Drawn;
use crate::resolved::Resolved;
use crate::selection::Selection;
use anyhow::{bail, Result};
use std::time::Instant;
use store::Store;

pub fn run(ctx: &Context, a: ReproduceFigureArgs) -> Result<i32> {
    if a.dry_run {
        return crate::dry_run::run(ctx, &a.targets, &a.profile, a.force, false);
    }
    match a.executor {
        Executor::Local => reproduce(ctx, &a.targets, &a.profile, a.force),
        Executor::Slurm => {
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
    let name = format!("{which}-{profile}");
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
        profile: profile.to_string(),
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
            eprintln!("error: {e:#}");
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

/// Draws the figure; a result that fails verification on the way (issue
/// 11, item 2) has been moved aside: say so, recompute it, and draw again.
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
                eprintln!("{}: {e:#}; recomputing it", r.experiment.id);
                let batch: Vec<&Resolved> = std::iter::once(r).chain(deps).collect();
                crate::pipeline::ensure_all(ctx, store, &batch, false)?;
            }
            other => return other,
        }
    }
}

fn reproduce(ctx: &Context, targets: &[String], profile: &str, force: bool) -> Result<i32> {
    let sel = Selection::resolve(ctx, targets, profile)?;
    let (resolved, deps) = (&sel.targets, &sel.dependencies);
    let store = Store::open(&ctx.cache)?;
    // Everything missing, from every experiment and dependency, in one batch
    // (small runs side by side across experiments).
    let t0 = Instant::now();
    let batch = sel.batch();
    let all = crate::pipeline::ensure_all(ctx, &store, &batch, force)?;
    let t_batch = t0.elapsed().as_secs_f64();
    let mut dep_outcomes = all[resolved.len()..].iter();
    for ((r, deps), own) in resolved.iter().zip(deps).zip(&all) {
        let t0 = Instant::now();
        let mut outcomes = own.clone();
        for _ in deps {
            outcomes.extend(dep_outcomes.next().expect("one per dependency").iter().cloned());
        }
        let t_compute: f64 = outcomes.iter().map(|o| o.wall_time_s).sum();
        let drawn = draw_recomputing_damaged(ctx, &store, r, deps, force)?;
        let (computed, cached) = summary(&outcomes);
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
    }
    ctx.say(format!("computing took {t_batch:.1} s of wall time in all"));
    Ok(0)
}
