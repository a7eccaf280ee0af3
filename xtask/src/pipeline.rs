//! Resolve → hash → compute what is missing → store. Every point is a pure
//! function of its spec, so a cache hit is exactly as good as a recomputation.

use crate::context::Context;
use anyhow::{Context as _, Result};
use serde::Serialize;
use spec::{Experiment, LoadedManifest};
use std::path::PathBuf;
use std::time::Instant;
use store::{Provenance, Store};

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

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Status {
    Cached,
    Computed,
}

#[derive(Clone, Debug, Serialize)]
pub struct Outcome {
    pub label: String,
    pub kind: String,
    pub hash: String,
    pub path: PathBuf,
    pub status: Status,
    pub wall_time_s: f64,
}

/// Makes every point of `r` present in `store`, computing the missing ones
/// (all of them with `force`). Points are computed one after another; each
/// computation is itself parallel.
pub fn ensure(ctx: &Context, store: &Store, r: &Resolved, force: bool) -> Result<Vec<Outcome>> {
    let mut out = Vec::with_capacity(r.hashes.len());
    for (i, (point, hash)) in r.experiment.points.iter().zip(&r.hashes).enumerate() {
        let label = r.label(i);
        if !force && store.is_cached(hash) {
            out.push(Outcome {
                label,
                kind: point.spec.kind().into(),
                hash: hash.clone(),
                path: store.path_of(hash),
                status: Status::Cached,
                wall_time_s: 0.0,
            });
            continue;
        }
        let t0 = Instant::now();
        let path = crate::compute::compute_point(ctx, store, r, i, hash)
            .with_context(|| format!("computing {label} ({hash})"))?;
        let wall = t0.elapsed().as_secs_f64();
        out.push(Outcome {
            label,
            kind: point.spec.kind().into(),
            hash: hash.clone(),
            path,
            status: Status::Computed,
            wall_time_s: wall,
        });
    }
    Ok(out)
}
