//! `run-hash`: compute runs by hash — what a Slurm array task runs.

use crate::catalog::Catalog;
use crate::context::Context;
use crate::flags::RunHashArgs;
use crate::job::Job;
use crate::resolved::resolve_set;
use anyhow::{bail, Result};
use std::path::Path;
use store::Store;

pub fn run(ctx: &Context, a: RunHashArgs) -> Result<i32> {
    run_hash_cmd(
        ctx,
        &a.hashes,
        a.plan.as_deref(),
        a.task_index,
        a.chunk as usize,
        &a.profile,
    )
}

/// Finds `hash` among the points of every experiment under `profile`
/// (cached or not: `run-hash` then reports it cached).
fn find_job(ctx: &Context, hash: &str, profile: &str) -> Result<Job> {
    let catalog = Catalog::load(&ctx.experiments)?;
    for m in &catalog.manifests {
        let r = resolve_set(m, profile, &ctx.overrides)?;
        if let Some(i) = r.hashes.iter().position(|h| h == hash) {
            return Ok(Job::of(&r, i));
        }
    }
    bail!(
        "no point of any experiment in {} hashes to {hash} under profile {profile:?}",
        ctx.experiments.display()
    )
}

fn run_hash_cmd(
    ctx: &Context,
    hashes: &[String],
    plan: Option<&Path>,
    task: Option<usize>,
    chunk: usize,
    profile: &str,
) -> Result<i32> {
    let store = Store::open(&ctx.cache)?;
    let runs: Vec<Job> = match (plan, task) {
        (Some(p), Some(t)) => {
            let plan = crate::plan::read(p)?;
            crate::slurm::task_runs(&plan, t, chunk)?.to_vec()
        }
        (Some(p), None) => {
            let plan = crate::plan::read(p)?;
            hashes
                .iter()
                .map(|h| {
                    plan.runs
                        .iter()
                        .find(|r| &r.hash == h)
                        .cloned()
                        .ok_or_else(|| anyhow::anyhow!("{}: no run with hash {h}", p.display()))
                })
                .collect::<Result<_>>()?
        }
        (None, _) => hashes
            .iter()
            .map(|h| find_job(ctx, h, profile))
            .collect::<Result<_>>()?,
    };
    if runs.is_empty() {
        bail!("run-hash: nothing to run (give hashes, or --plan with --task-index)");
    }
    let mut failed = 0;
    for run in &runs {
        match crate::slurm::run_hash(ctx, &store, run) {
            Ok(o) => println!(
                "{} {}: {}",
                run.hash,
                run.label,
                if o == crate::slurm::RunOutcome::Computed {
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
