//! `status`: the dry run of `reproduce-figure` (see [`pipeline::dry_run`]),
//! printed for a person or as JSON.

use crate::flags::StatusArgs;
use anyhow::Result;
use pipeline::dry_run::{duration, DryRun};
use pipeline::Context;
use store::Store;

pub fn run(ctx: &Context, a: StatusArgs) -> Result<i32> {
    show(ctx, &a.targets, &a.profile, false, a.json)
}

/// The dry run for a person.
fn print(d: &DryRun, slurm: Option<&pipeline::slurm::Progress>) {
    for e in &d.experiments {
        let role = match &e.needed_by {
            None => String::new(),
            Some(t) => format!(", drawn by {t}"),
        };
        println!(
            "{} (profile {}{role}): {} cached, {} to compute",
            e.id, d.profile, e.cached, e.to_compute
        );
        for p in &e.points {
            println!("  {:<10} {:<22} {}  {}", p.label, p.kind, p.hash, p.state);
        }
    }
    let sims = d.to_compute.iter().filter(|p| p.kind == "simulation").count();
    println!(
        "to compute: {} run(s) ({sims} simulation(s), {} other), each once",
        d.to_compute.len(),
        d.to_compute.len() - sims
    );
    match &d.estimate {
        Ok(e) => println!(
            "  estimated cost of what is missing: {} (from {} in this cache)",
            duration(e.seconds),
            e.basis.describe()
        ),
        Err(why) => println!("  estimated cost of what is missing: {why}"),
    }
    if let Some(p) = slurm {
        println!(
            "  slurm job {}: {} done, {} running, {} pending, {} failed{}",
            p.job_id,
            p.done,
            p.running,
            p.pending,
            p.failed,
            if p.squeue_available {
                ""
            } else {
                " (squeue unavailable: queued tasks count as failed)"
            }
        );
        for l in &p.failed_logs {
            println!("    failed task log: {}", l.display());
        }
    }
}

/// `status <targets>` and `reproduce-figure -n <targets>`.
pub fn show(ctx: &Context, targets: &[String], profile: &str, force: bool, json_out: bool) -> Result<i32> {
    let sel = pipeline::selection::Selection::resolve(ctx, targets, profile)?;
    let d = pipeline::dry_run::dry_run(ctx, &sel, targets, profile, force);
    // A Slurm submission is named after its one target.
    let slurm = match targets {
        [one] => {
            let name = pipeline::plan::name(one, &ctx.overrides.label(profile));
            pipeline::slurm::last_submission(ctx, &name).and_then(|sub| {
                let store = Store::open(&ctx.cache).ok()?;
                Some(pipeline::slurm::progress(ctx, &store, &name, &sub))
            })
        }
        _ => None,
    };
    if json_out {
        crate::terminal::print_json(None, d.to_json(slurm.as_ref()))?;
    } else {
        print(&d, slurm.as_ref());
    }
    Ok(0)
}
