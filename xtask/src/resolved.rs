//! The first stage: a manifest under a profile becomes an experiment whose
//! every point carries its content hash, and the provenance a computed
//! point is stored with. Pure: nothing is read from or written to the cache.

use crate::context::Context;
use anyhow::Result;
use spec::{Experiment, LoadedManifest};
use store::Provenance;

/// An experiment under one profile, with the content hash of every point.
pub struct Resolved {
    pub experiment: Experiment,
    pub hashes: Vec<String>,
}

pub fn resolve(m: &LoadedManifest, profile: &str) -> Result<Resolved> {
    let experiment = m.resolve(profile)?;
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

/// The provenance of point `i` of `r`, computed in `wall` seconds.
pub fn provenance(ctx: &Context, r: &Resolved, i: usize, wall: f64) -> Provenance {
    let spec = &r.experiment.points[i].spec;
    Provenance {
        hash: r.hashes[i].clone(),
        kind: spec.kind().into(),
        numerics_version: spec.numerics_version(),
        resolved_spec: store::canonical_json(&spec.hash_input()),
        experiment_id: r.experiment.id.clone(),
        profile: r.experiment.profile.clone(),
        manifest_path: r.experiment.manifest_path.display().to_string(),
        manifest_text: r.experiment.manifest_text.clone(),
        threads: rayon::current_num_threads(),
        wall_time_s: wall,
        created_utc: store::provenance::now_utc(),
        build: ctx.build.clone(),
    }
}
