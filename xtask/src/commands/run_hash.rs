//! `run-hash`: compute runs by hash — what a Slurm array task runs.

use crate::flags::RunHashArgs;
use anyhow::{bail, Result};
use pipeline::context::Context;
use store::Store;

pub fn run(ctx: &Context, a: RunHashArgs) -> Result<i32> {
    let store = Store::open(&ctx.cache)?;
    let runs = pipeline::slurm::jobs_to_run(
        ctx,
        &a.hashes,
        a.plan.as_deref(),
        a.task_index,
        a.chunk as usize,
        &a.profile,
    )?;
    if runs.is_empty() {
        bail!("run-hash: nothing to run (give hashes, or --plan with --task-index)");
    }
    let mut failed = 0;
    for run in &runs {
        match pipeline::slurm::run_hash(ctx, &store, run) {
            Ok(o) => println!(
                "{} {}: {}",
                run.hash,
                run.label,
                if o == pipeline::slurm::RunOutcome::Computed {
                    "computed"
                } else {
                    "already cached"
                }
            ),
            Err(e) => {
                failed += 1;
                eprintln!("error: {}", crate::terminal::describe(&e));
            }
        }
    }
    Ok(if failed > 0 { 1 } else { 0 })
}
