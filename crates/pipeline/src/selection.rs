//! What a command is asked to work on: targets (ids, globs, `all`) resolved
//! under a profile, with the experiments their figures draw from
//! (`figure.simulations`). Everything is loaded and resolved before anything
//! is written, so one bad manifest stops a command up front.

use crate::catalog::Catalog;
use crate::context::Context;
use crate::resolved::{resolve_set, Resolved};
use anyhow::{bail, Result};

/// The targets, resolved, in catalog order.
pub fn resolve_targets<S: AsRef<str>>(ctx: &Context, targets: &[S], profile: &str) -> Result<Vec<Resolved>> {
    let catalog = Catalog::load(&ctx.experiments)?;
    catalog
        .select_many(targets)?
        .into_iter()
        .map(|m| resolve_set(m, profile, &ctx.overrides))
        .collect()
}

/// The targets, and for each the experiments its figure depends on.
pub struct Selection {
    pub targets: Vec<Resolved>,
    pub dependencies: Vec<Vec<Resolved>>,
}

impl Selection {
    pub fn resolve<S: AsRef<str>>(ctx: &Context, targets: &[S], profile: &str) -> Result<Selection> {
        let targets = resolve_targets(ctx, targets, profile)?;
        let dependencies = targets
            .iter()
            .map(|r| dependencies(ctx, r, profile))
            .collect::<Result<Vec<_>>>()?;
        Ok(Selection { targets, dependencies })
    }

    /// The targets followed by their dependencies, as one batch (what
    /// `reproduce-figure` computes and the dry run lists).
    pub fn batch(&self) -> Vec<&Resolved> {
        self.targets.iter().chain(self.dependencies.iter().flatten()).collect()
    }

    /// For each experiment of [`Selection::batch`]: the target it is a
    /// dependency of, or `None` for a target.
    pub fn needed_by(&self) -> Vec<Option<&str>> {
        let own = self.targets.iter().map(|_| None);
        let deps = self
            .targets
            .iter()
            .zip(&self.dependencies)
            .flat_map(|(t, ds)| ds.iter().map(move |_| Some(t.experiment.id.as_str())));
        own.chain(deps).collect()
    }
}

/// The experiments a figure draws besides its own (`figure.simulations`),
/// resolved under the same profile.
pub fn dependencies(ctx: &Context, r: &Resolved, profile: &str) -> Result<Vec<Resolved>> {
    let Some(id) = r.experiment.figure.as_ref().and_then(|f| f.simulations.as_ref()) else {
        return Ok(vec![]);
    };
    let file = r.experiment.manifest_path.display();
    if id == &r.experiment.id {
        bail!(
            "{file}: key `figure.simulations`: names this experiment itself; expected the id of a sweep of simulations"
        );
    }
    let catalog = Catalog::load(&ctx.experiments)?;
    let Some(m) = catalog.manifests.iter().find(|m| &m.manifest.experiment.id == id) else {
        bail!(
            "{file}: key `figure.simulations`: no experiment with id {id:?} in {}",
            ctx.experiments.display()
        )
    };
    let dep = resolve_set(m, profile, &ctx.overrides)?;
    // Checked here, before anything runs: the markers are drawn from
    // simulations, and finding out after computing the map wasted it.
    if let Some(p) = dep
        .points
        .iter()
        .find(|p| !matches!(p.spec, spec::RunSpec::Simulation { .. }))
    {
        bail!(
            "{file}: key `figure.simulations`: {id:?} ({}) resolves to a {} point; expected a sweep of simulations",
            m.path.display(),
            p.spec.kind()
        );
    }
    Ok(vec![dep])
}
