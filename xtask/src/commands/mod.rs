//! One module per command, each with `run(ctx, args)` returning the exit
//! code; `crate::flags` declares their arguments and `crate::cli` only
//! parses and dispatches. Helpers two commands share live here.

pub mod bench;
pub mod bless;
pub mod fixture;
pub mod gc;
pub mod list;
pub mod movie;
pub mod paraview;
pub mod plan;
pub mod regression_check;
pub mod report;
pub mod reproduce;
pub mod run;
pub mod run_hash;
pub mod status;
pub mod verify;

use crate::catalog::Catalog;
use crate::context::Context;
use crate::pipeline::{ensure, Outcome, Status};
use crate::resolved::{resolve_set, Resolved};
use anyhow::Result;
use std::path::Path;
use store::Store;

pub(crate) use crate::terminal::print_json;

/// `(computed, cached)` among the outcomes.
pub(crate) fn summary(outcomes: &[Outcome]) -> (usize, usize) {
    let computed = outcomes.iter().filter(|o| o.status == Status::Computed).count();
    (computed, outcomes.len() - computed)
}

/// One simulation point of an experiment (an id in the catalog, or a
/// manifest path), computed if missing: `(its experiment, its index,
/// labels, spec)`.
pub(crate) fn one_simulation_point(
    ctx: &Context,
    store: &Store,
    command: &str,
    experiment: &str,
    point: Option<&str>,
    profile: &str,
) -> Result<(Resolved, usize, Vec<String>, solver::SimSpec)> {
    let m = if experiment.ends_with(".toml") {
        spec::load_manifest(Path::new(experiment))?
    } else {
        let catalog = Catalog::load(&ctx.experiments)?;
        let mut sel = catalog.select(experiment)?;
        anyhow::ensure!(sel.len() == 1, "{command}: name one experiment, not {experiment:?}");
        sel.remove(0).clone()
    };
    let r = resolve_set(&m, profile, &ctx.overrides)?;
    let labels: Vec<String> = (0..r.hashes.len()).map(|i| r.label(i)).collect();
    let i = match point {
        Some(p) => labels.iter().position(|l| l == p).ok_or_else(|| {
            anyhow::anyhow!(
                "{}: no point labelled {p:?}; the points are {}",
                r.experiment.id,
                labels.join(", ")
            )
        })?,
        None if r.hashes.len() == 1 => 0,
        None => anyhow::bail!(
            "{}: a sweep of {} points; choose one with --point (one of {})",
            r.experiment.id,
            r.hashes.len(),
            labels.join(", ")
        ),
    };
    let spec::RunSpec::Simulation { sim, .. } = &r.experiment.points[i].spec else {
        anyhow::bail!("{}: point {} is not a simulation", r.experiment.id, labels[i]);
    };
    let sim = (**sim).clone();
    let one = Resolved {
        experiment: spec::Experiment {
            points: vec![r.experiment.points[i].clone()],
            ..r.experiment.clone()
        },
        hashes: vec![r.hashes[i].clone()],
    };
    ensure(ctx, store, &one, false)?;
    Ok((r, i, labels, sim))
}
