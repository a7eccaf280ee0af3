//! A simulation point: the solver runs in its work directory
//! (`runs/.<hash>.work`, resumable), then the run file is assembled under a
//! temporary name and renamed into place, with an XDMF sidecar for ParaView.
//! A blow-up leaves `runs/<hash>.failed.h5` holding the last good state and
//! the error, and is never a cache hit. Layout: docs/results.md.

use crate::context::Context;
use crate::job::Job;
use anyhow::{Context as _, Result};
use results::simulation::{Failure, Outcome, RunAttrs};
use solver::checkpoint::WorkDir;
use solver::run::{Finished, RunError};
use solver::{Control, SimSpec};
use std::path::PathBuf;
use std::time::Instant;
use store::{ResultWriter, Store};

/// The run file from a finished work directory, frame by frame (one frame
/// in memory at a time), in the layout of [`results::simulation`].
fn write_run(w: &ResultWriter, sim: &SimSpec, work: &WorkDir, fin: &Finished) -> Result<()> {
    let out = results::simulation::Writer::new(w, &RunAttrs::of(sim))?;
    let n = fin.frames as usize;
    let mut times = Vec::with_capacity(n);
    let frames = out.frames(n)?;
    for k in 0..n {
        let (t, fields) = work.read_frame(k as u64, sim.grid)?;
        frames.write(k, &fields)?;
        times.push(t);
    }
    out.times(&times)?;
    frames.finish()?;
    out.series_rows(&work.read_series(sim.grid)?)?;
    out.outcome(&Outcome {
        steps: fin.steps,
        rejected_steps: fin.rejected,
        pressure: fin.pressure,
        resumed_from_step: fin.resumed_from,
    })?;
    Ok(())
}

/// Runs the simulation `sim` of `job` in its work directory (resuming a
/// checkpoint) and stores the run file, or the failure of a blow-up.
pub(crate) fn simulate(ctx: &Context, store: &Store, job: &Job, sim: &SimSpec) -> Result<PathBuf> {
    let hash = &job.hash;
    let t0 = Instant::now();
    let work_path = store.work_dir(hash);
    let work = WorkDir::open(&work_path)?;
    let bar = ctx.control.display.simulation(&job.label);
    let control = Control {
        checkpoint_every_steps: job.checkpoint_every_steps,
        run_key: hash.clone(),
        interrupt: Some(ctx.control.interrupt),
        threads: ctx.control.threads,
    };
    let outcome = solver::run(sim, &work, &control, bar.as_ref());
    bar.finish();
    match outcome {
        Ok(fin) => {
            if let Some(s) = fin.resumed_from {
                ctx.say(format!("{}: resumed from the checkpoint at step {s}", job.label));
            }
            if fin.resumed_from.is_none() {
                crate::speed::record(
                    store.root(),
                    &crate::speed::Sample {
                        scheme: sim.time.scheme.clone(),
                        adaptive: sim.time.tolerance.is_some(),
                        points: sim.grid.len(),
                        t_end: sim.time.t_end,
                        wall_s: t0.elapsed().as_secs_f64(),
                        threads: ctx.control.threads,
                        experiment: Some(job.experiment.clone()),
                    },
                );
            }
            let pending = store.begin(hash)?;
            write_run(&pending.writer(), sim, &work, &fin)?;
            let path = pending.commit(&job.provenance(ctx, t0.elapsed().as_secs_f64()))?;
            crate::xdmf::write_fields_xdmf(store, hash)?;
            drop(work);
            std::fs::remove_dir_all(&work_path).with_context(|| format!("removing {}", work_path.display()))?;
            let _ = std::fs::remove_file(store.failed_path(hash));
            Ok(path)
        }
        Err(err @ RunError::BlowUp { .. }) => {
            let failed = write_failure(store, job, sim, &work, &err)
                .and_then(|pending| Ok(pending.commit(&job.provenance(ctx, t0.elapsed().as_secs_f64()))?))?;
            drop(work);
            let _ = std::fs::remove_dir_all(&work_path);
            anyhow::bail!(
                "{err}; recorded as failed (not cached) with the last good state in {}",
                failed.display()
            )
        }
        Err(e) => Err(e.into()),
    }
}

/// The failed record of a blow-up, ready to commit: the last good state as
/// its one frame, the series so far, and where and how the run blew up.
fn write_failure(
    store: &Store,
    job: &Job,
    sim: &SimSpec,
    work: &WorkDir,
    err: &RunError,
) -> Result<store::PendingResult> {
    let RunError::BlowUp {
        step,
        time,
        dt,
        field,
        i,
        j,
        value,
        last_good,
    } = err
    else {
        unreachable!("only a blow-up leaves a failed record")
    };
    let pending = store.begin_failed(&job.hash)?;
    {
        // The writer's handles close at the end of this block, before the commit.
        let w = pending.writer();
        let out = results::simulation::Writer::new(&w, &RunAttrs::of(sim))?;
        let frames = out.frames(1)?;
        frames.write(0, last_good)?;
        out.times(&[time - dt])?;
        frames.finish()?;
        out.series_rows(&work.read_series(sim.grid)?)?;
        out.failure(&Failure {
            error: err.to_string(),
            step: *step,
            time: *time,
            field: field.to_string(),
            i: *i as u64,
            j: *j as u64,
            value: *value,
        })?;
    }
    Ok(pending)
}
