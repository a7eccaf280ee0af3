//! Plans: the runs an experiment (or `all`) still needs, written to a file
//! that a cluster's tasks execute hash by hash. Every run is a
//! [`Job`] with its spec, so `run-hash` computes it from the plan alone: a
//! manifest edited after planning does not change what a queued task
//! computes, and a spec that no longer hashes to its job's hash (other
//! code) is refused. Decisions use hashes only, never modification times,
//! so a cache shared across nodes stays honest.

use crate::context::Context;
use crate::job::Job;
use crate::resolved::Resolved;
use anyhow::{bail, Context as _, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use store::Store;

/// Version 2: runs are [`Job`]s that carry their spec and manifest text,
/// so a task computes from the plan alone (version 1 named the manifest).
pub(crate) const PLAN_FORMAT: &str = "active-shell-plan/2";

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Plan {
    pub format: String,
    /// What was asked for: an experiment id or `all`.
    pub selection: String,
    pub profile: String,
    pub created_utc: String,
    pub runs: Vec<Job>,
}

/// `<selection>-<profile>`: the name of a plan's files (and of its Slurm
/// directory and submissions).
pub fn name(selection: &str, profile: &str) -> String {
    format!("{selection}-{profile}")
}

impl Plan {
    pub fn new(selection: &str, profile: &str, runs: Vec<Job>) -> Plan {
        Plan {
            format: PLAN_FORMAT.into(),
            selection: selection.into(),
            profile: profile.into(),
            created_utc: store::provenance::now_utc(),
            runs,
        }
    }

    pub fn name(&self) -> String {
        name(&self.selection, &self.profile)
    }
}

/// The missing runs of `rs` (each hash once, in order: what
/// [`crate::ensure::ensure_all`] would compute), as a plan.
pub fn plan(store: &Store, selection: &str, profile: &str, rs: &[&Resolved]) -> Plan {
    let runs = crate::ensure::missing(store, rs, false)
        .into_iter()
        .map(|(e, i)| Job::of(rs[e], i))
        .collect();
    Plan::new(selection, profile, runs)
}

pub(crate) fn plans_dir(ctx: &Context) -> PathBuf {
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

/// A plan lists runs and their specs, a few KiB each: a path to
/// `/dev/zero` or a runaway file must not be read until memory runs out.
pub(crate) const MAX_PLAN_BYTES: u64 = 64 << 20;

pub fn read(path: &Path) -> Result<Plan> {
    let text = durable::read_text_capped(path, MAX_PLAN_BYTES)
        .with_context(|| format!("reading the plan {}", path.display()))?;
    let value: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("{}: not a plan (not JSON)", path.display()))?;
    // The format first, so an old plan is named as one rather than failing on a field.
    let format = value.get("format").and_then(|f| f.as_str()).unwrap_or("none");
    if format != PLAN_FORMAT {
        bail!(
            "{}: plan format {format:?}, expected {PLAN_FORMAT:?}; plan again",
            path.display()
        );
    }
    serde_json::from_value(value).with_context(|| format!("{}: not a plan", path.display()))
}
