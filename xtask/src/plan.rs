//! Plans: the runs an experiment (or `all`) still needs, written to a file
//! that a cluster's tasks can execute hash by hash (issue 6). A plan names,
//! for every missing hash, the manifest and profile it comes from, so that
//! `run-hash` resolves it again on the node — and refuses if the manifest
//! has changed since (the hash would differ). Decisions use hashes only,
//! never modification times, so a cache shared across nodes stays honest.

use crate::context::Context;
use crate::resolved::{resolve, Resolved};
use anyhow::{bail, Context as _, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use store::Store;

pub const PLAN_FORMAT: &str = "active-shell-plan/1";

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct PlannedRun {
    pub hash: String,
    pub experiment: String,
    pub label: String,
    pub kind: String,
    pub manifest_path: PathBuf,
    pub profile: String,
    /// Index of the point in its experiment.
    pub point: usize,
    /// The resolved spec that is hashed (for people and tools; `run-hash`
    /// re-resolves from the manifest and checks the hash).
    pub spec: serde_json::Value,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Plan {
    pub format: String,
    /// What was asked for: an experiment id or `all`.
    pub selection: String,
    pub profile: String,
    pub created_utc: String,
    pub runs: Vec<PlannedRun>,
}

impl Plan {
    /// `<selection>-<profile>`: the name of this plan's files.
    pub fn name(&self) -> String {
        format!("{}-{}", self.selection, self.profile)
    }
}

/// Point `i` of `r` as a planned run.
pub fn planned_run(r: &Resolved, i: usize) -> PlannedRun {
    let spec = &r.experiment.points[i].spec;
    PlannedRun {
        hash: r.hashes[i].clone(),
        experiment: r.experiment.id.clone(),
        label: r.label(i),
        kind: spec.kind().into(),
        manifest_path: r.experiment.manifest_path.clone(),
        profile: r.experiment.profile.clone(),
        point: i,
        spec: spec.hash_input(),
    }
}

/// The missing runs of `rs` (each hash once, in order: what
/// [`crate::pipeline::ensure_all`] would compute), as a plan.
pub fn plan(store: &Store, selection: &str, profile: &str, rs: &[&Resolved]) -> Plan {
    let runs = crate::pipeline::missing(store, rs, false)
        .into_iter()
        .map(|(e, i)| planned_run(rs[e], i))
        .collect();
    Plan {
        format: PLAN_FORMAT.into(),
        selection: selection.into(),
        profile: profile.into(),
        created_utc: store::provenance::now_utc(),
        runs,
    }
}

pub fn plans_dir(ctx: &Context) -> PathBuf {
    ctx.cache.join("plans")
}

/// Writes the plan atomically to `<cache>/plans/<name>.json`.
pub fn write(ctx: &Context, p: &Plan) -> Result<PathBuf> {
    let dir = plans_dir(ctx);
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let path = dir.join(format!("{}.json", p.name()));
    durable::write(&path, serde_json::to_string_pretty(p)?.as_bytes())?;
    Ok(path)
}

pub fn read(path: &Path) -> Result<Plan> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading the plan {}", path.display()))?;
    let p: Plan = serde_json::from_str(&text).with_context(|| format!("{}: not a plan", path.display()))?;
    if p.format != PLAN_FORMAT {
        bail!(
            "{}: plan format {:?}, expected {PLAN_FORMAT:?}",
            path.display(),
            p.format
        );
    }
    Ok(p)
}

/// The planned run resolved again from its manifest, checked against the
/// plan's hash.
pub fn resolve_run(run: &PlannedRun) -> Result<Resolved> {
    let m = spec::load_manifest(&run.manifest_path)?;
    let r = resolve(&m, &run.profile)?;
    match r.hashes.get(run.point) {
        Some(h) if *h == run.hash => Ok(r),
        Some(h) => bail!(
            "{}: point {} ({}) now hashes to {h}, not the planned {}: the manifest or the code changed since planning; plan again",
            run.manifest_path.display(),
            run.point,
            run.label,
            run.hash
        ),
        None => bail!(
            "{}: has {} point(s), the plan expects point {}; plan again",
            run.manifest_path.display(),
            r.hashes.len(),
            run.point
        ),
    }
}
