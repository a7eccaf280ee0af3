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
    // A content hash (or a prefix of 8+ hex digits, as `status` prints
    // 12): the point of the catalog, under this profile, that hashes to it.
    if experiment.len() >= 8 && experiment.len() <= 64 && experiment.bytes().all(|b| b.is_ascii_hexdigit()) {
        let catalog = Catalog::load(&ctx.experiments)?;
        let mut found = vec![];
        for m in &catalog.manifests {
            let r = resolve_set(m, profile, &ctx.overrides)?;
            for (i, h) in r.hashes.iter().enumerate() {
                if h.starts_with(&experiment.to_ascii_lowercase()) {
                    found.push((m.clone(), r.label(i)));
                }
            }
        }
        found.dedup_by(|a, b| a.1 == b.1 && a.0.id() == b.0.id());
        let (m, label) = match &found[..] {
            [one] => one.clone(),
            [] => anyhow::bail!(
                "{command}: no point of any experiment in {} hashes to {experiment}… under profile {profile:?}",
                ctx.experiments.display()
            ),
            many => anyhow::bail!(
                "{command}: {experiment}… is the prefix of {} points' hashes; give more digits",
                many.len()
            ),
        };
        let id = m.id().to_string();
        let label = (label != id).then_some(label);
        return one_simulation_point_of(ctx, store, m, label.as_deref().or(point), profile);
    }
    let m = if experiment.ends_with(".toml") {
        spec::load_manifest(Path::new(experiment))?
    } else {
        let catalog = Catalog::load(&ctx.experiments)?;
        let mut sel = catalog.select(experiment)?;
        anyhow::ensure!(sel.len() == 1, "{command}: name one experiment, not {experiment:?}");
        sel.remove(0).clone()
    };
    one_simulation_point_of(ctx, store, m, point, profile)
}

fn one_simulation_point_of(
    ctx: &Context,
    store: &Store,
    m: spec::LoadedManifest,
    point: Option<&str>,
    profile: &str,
) -> Result<(Resolved, usize, Vec<String>, solver::SimSpec)> {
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
