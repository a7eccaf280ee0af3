//! Finding one simulation point from what a person types (an id, a
//! manifest, a hash prefix, a sweep label), for the commands that work on one
//! run: `movie`, `paraview`.

use crate::catalog::Catalog;
use crate::context::Context;
use crate::ensure::ensure;
use crate::resolved::{resolve_set, Resolved};
use anyhow::Result;
use std::path::Path;
use store::Store;

/// A simulation point, stored: its experiment (every point), which point it
/// is, the labels of all, and its spec.
pub struct SimulationPoint {
    pub resolved: Resolved,
    pub index: usize,
    pub labels: Vec<String>,
    pub sim: solver::SimSpec,
}

impl SimulationPoint {
    pub fn hash(&self) -> &str {
        &self.resolved.points[self.index].hash
    }
    pub fn label(&self) -> &str {
        &self.labels[self.index]
    }
}

/// One simulation point of an experiment, computed if missing:
/// `experiment` is an id in the catalog, a manifest path, or a content hash
/// (a prefix of 8 or more hex digits, as `status` prints 12); `point` its
/// label in a sweep. `command` names the asker in errors.
pub fn one_simulation_point(
    ctx: &Context,
    store: &Store,
    command: &str,
    experiment: &str,
    point: Option<&str>,
    profile: &str,
) -> Result<SimulationPoint> {
    // A content hash (or a prefix of 8+ hex digits, as `status` prints
    // 12): the point of the catalog, under this profile, that hashes to it.
    if experiment.len() >= 8 && experiment.len() <= 64 && experiment.bytes().all(|b| b.is_ascii_hexdigit()) {
        let catalog = Catalog::load(&ctx.experiments)?;
        let mut found = vec![];
        for m in &catalog.manifests {
            let r = resolve_set(m, profile, &ctx.overrides)?;
            for p in &r.points {
                if p.hash.starts_with(&experiment.to_ascii_lowercase()) {
                    found.push((m.clone(), p.label.clone()));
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
) -> Result<SimulationPoint> {
    let r = resolve_set(&m, profile, &ctx.overrides)?;
    let labels: Vec<String> = r.points.iter().map(|p| p.label.clone()).collect();
    let i = match point {
        Some(p) => labels.iter().position(|l| l == p).ok_or_else(|| {
            anyhow::anyhow!(
                "{}: no point labelled {p:?}; the points are {}",
                r.experiment.id,
                labels.join(", ")
            )
        })?,
        None if r.points.len() == 1 => 0,
        None => anyhow::bail!(
            "{}: a sweep of {} points; choose one with --point (one of {})",
            r.experiment.id,
            r.points.len(),
            labels.join(", ")
        ),
    };
    let spec::RunSpec::Simulation { sim, .. } = &r.points[i].spec else {
        anyhow::bail!("{}: point {} is not a simulation", r.experiment.id, labels[i]);
    };
    let sim = (**sim).clone();
    ensure(ctx, store, &r.only(i), false)?;
    Ok(SimulationPoint {
        resolved: r,
        index: i,
        labels,
        sim,
    })
}
