//! The first stage: a manifest under a profile becomes an experiment whose
//! every point carries its content hash. Pure: nothing is read from or
//! written to the cache.

use anyhow::Result;
use spec::{Experiment, LoadedManifest};

/// An experiment under one profile, with the content hash of every point.
pub struct Resolved {
    pub experiment: Experiment,
    pub hashes: Vec<String>,
}

pub fn resolve(m: &LoadedManifest, profile: &str) -> Result<Resolved> {
    resolve_set(m, profile, &spec::Overrides::default())
}

/// [`resolve`] with command-line overrides (`--set`) after the profile.
pub fn resolve_set(m: &LoadedManifest, profile: &str, set: &spec::Overrides) -> Result<Resolved> {
    let experiment = m.resolve_with(profile, set)?;
    let hashes = experiment
        .points
        .iter()
        .map(|p| store::content_hash(&p.spec.hash_input()))
        .collect();
    Ok(Resolved { experiment, hashes })
}

impl Resolved {
    /// The point's sweep label; else the id (one point) or `id#i`.
    pub fn label(&self, i: usize) -> String {
        match &self.experiment.points[i].label {
            Some(l) => l.clone(),
            None if self.experiment.points.len() == 1 => self.experiment.id.clone(),
            None => format!("{}#{i}", self.experiment.id),
        }
    }
}
