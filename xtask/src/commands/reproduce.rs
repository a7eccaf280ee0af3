//! `reproduce-figure`: [`pipeline::reproduce`] here or as a Slurm job
//! array, each target's line printed as it is drawn; `-n` is the dry run.

use crate::flags::{Executor, ReproduceFigureArgs};
use crate::terminal::describe;
use anyhow::{bail, Result};
use pipeline::render::Drawn;
use pipeline::reproduce::{Event, Mode, Reproduced, SlurmOutcome, SlurmRequest};
use pipeline::Context;

pub fn run(ctx: &Context, a: ReproduceFigureArgs) -> Result<i32> {
    if a.dry_run {
        return super::status::show(ctx, &a.targets, &a.profile, a.force, a.json);
    }
    match a.executor {
        Executor::Local => {
            let mode = Mode {
                force: a.force,
                keep_going: a.keep_going,
                redraw_only: a.redraw_only,
            };
            let done = pipeline::reproduce::reproduce(ctx, &a.targets, &a.profile, mode, &mut print_event)?;
            Ok(summary(ctx, &done))
        }
        Executor::Slurm => {
            if a.keep_going || a.redraw_only {
                bail!("--keep-going and --redraw-only are local: without --executor slurm");
            }
            if a.force {
                bail!("--force with --executor slurm: remove the results first (`gc`), or run locally");
            }
            let [which] = &a.targets[..] else {
                bail!("--executor slurm: one target (an id or `all`), got {}", a.targets.len());
            };
            let req = SlurmRequest {
                which: which.clone(),
                profile: a.profile.clone(),
                chunk: a.chunk as usize,
                sbatch_args: a
                    .sbatch_args
                    .unwrap_or_default()
                    .split_whitespace()
                    .map(str::to_string)
                    .collect(),
                wait: a.wait,
            };
            slurm(ctx, &req)
        }
    }
}

fn slurm(ctx: &Context, req: &SlurmRequest) -> Result<i32> {
    let which = &req.which;
    match pipeline::reproduce::reproduce_slurm(ctx, req, &mut print_event)? {
        SlurmOutcome::Drawn { reproduced, .. } => Ok(summary(ctx, &reproduced)),
        SlurmOutcome::StillQueued { name, job_id, tasks } => {
            println!(
                "{name}: job {job_id} still has {tasks} task(s) queued or running; not submitting again (`status {which}` to follow)"
            );
            Ok(0)
        }
        SlurmOutcome::Submitted { .. } => {
            println!(
                "run the same command again when it has ended (or add --wait) to draw; `status {which}` to follow"
            );
            Ok(0)
        }
        SlurmOutcome::RunsFailed {
            name,
            still_missing,
            of,
            error,
            logs,
        } => {
            eprintln!("error: {}", describe(&error));
            let logs: Vec<String> = logs.iter().map(|l| l.display().to_string()).collect();
            println!(
                "{name}: {still_missing} of {of} run(s) failed; see {}; submitting again runs only those",
                logs.join(", ")
            );
            Ok(1)
        }
    }
}

/// Each target's line as it is drawn, and what went wrong on the way.
fn print_event(e: Event) {
    match e {
        Event::Drawn(t) => {
            let (computed, cached) = t.counts();
            let figure = match &t.drawn {
                Drawn::Drawn(png, svg) => {
                    format!("drawn in {:.2} s → {}, {}", t.draw_s, png.display(), svg.display())
                }
                Drawn::UpToDate(png, svg) => format!("up to date → {}, {}", png.display(), svg.display()),
                Drawn::NoFigure => "no [figure] section".into(),
            };
            println!(
                "{}: {} result(s), {computed} computed, {cached} cached ({:.2} s of runs); figure {figure}",
                t.id,
                t.outcomes.len(),
                t.compute_s()
            );
        }
        Event::Failed(id, e) => eprintln!("error: {id}: {}", describe(e)),
        Event::Recomputing(id, e) => eprintln!("{id}: {}; recomputing it", describe(e)),
    }
}

/// The batch's time and the failed targets; the exit code (2: some failed).
fn summary(ctx: &Context, done: &Reproduced) -> i32 {
    if let Some(s) = done.batch_s {
        ctx.say(format!("computing took {s:.1} s of wall time in all"));
    }
    if done.failed.is_empty() {
        return 0;
    }
    let ids: Vec<&str> = done.failed.iter().map(|(id, _)| id.as_str()).collect();
    eprintln!(
        "{} of {} target(s) failed: {} (the others are drawn)",
        ids.len(),
        ids.len() + done.drawn.len(),
        ids.join(", ")
    );
    2
}
