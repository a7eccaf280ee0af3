//! A job: one content hash with everything that computing it needs — the
//! run spec it is the hash of, and the names its provenance records.
//! Executors run jobs; a plan is a list of them on disk, so a cluster task
//! computes from the plan alone and never resolves a manifest again (as DVC
//! rebuilds a stage from its cache entry).

use crate::context::Context;
use crate::resolved::Resolved;
use anyhow::{bail, Result};
use serde::{Deserialize, Serialize};
use spec::RunSpec;
use std::path::PathBuf;
use store::Provenance;

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Job {
    pub hash: String,
    pub label: String,
    pub experiment: String,
    pub profile: String,
    /// Index of the point in its experiment.
    pub point: usize,
    pub manifest_path: PathBuf,
    /// The manifest as it was when the job was made (provenance).
    pub manifest_text: String,
    /// Command-line overrides applied after the profile (`key=value`).
    #[serde(default)]
    pub overrides: Vec<String>,
    pub spec: RunSpec,
    /// Extra checkpoints every this many steps; changes no number.
    pub checkpoint_every_steps: Option<u64>,
    /// Computed even when already cached (`--force`).
    #[serde(default)]
    pub recompute: bool,
}

impl Job {
    /// Point `i` of `r`.
    pub fn of(r: &Resolved, i: usize) -> Job {
        let point = &r.points[i];
        Job {
            hash: r.points[i].hash.clone(),
            label: r.points[i].label.clone(),
            experiment: r.experiment.id.clone(),
            profile: r.experiment.profile.clone(),
            point: i,
            manifest_path: r.experiment.manifest_path.clone(),
            manifest_text: r.experiment.manifest_text.clone(),
            overrides: r.experiment.overrides.clone(),
            spec: point.spec.clone(),
            checkpoint_every_steps: point.checkpoint_every_steps,
            recompute: false,
        }
    }

    /// The jobs of `(experiment, point)` pairs of `rs`, recomputed even if
    /// cached with `force`.
    pub fn all_of(rs: &[&Resolved], points: &[(usize, usize)], force: bool) -> Vec<Job> {
        points
            .iter()
            .map(|&(e, i)| Job {
                recompute: force,
                ..Job::of(rs[e], i)
            })
            .collect()
    }

    pub fn kind(&self) -> &'static str {
        self.spec.kind()
    }

    /// Refuses a job whose spec does not hash to its hash: a plan written by
    /// code of another numerical version, or edited, would otherwise store
    /// numbers under a name they are not the hash of.
    pub fn check(&self) -> Result<()> {
        let actual = store::content_hash(&self.spec.hash_input());
        if actual != self.hash {
            bail!(
                "{} ({}): its spec hashes to {actual} with this build (numerics version {}); \
                 the plan was made by other code or edited; plan again",
                self.label,
                self.hash,
                self.spec.numerics_version()
            );
        }
        Ok(())
    }

    /// The provenance of this job computed in `wall` seconds.
    pub fn provenance(&self, ctx: &Context, wall: f64) -> Provenance {
        Provenance {
            hash: self.hash.clone(),
            kind: self.kind().into(),
            numerics_version: self.spec.numerics_version(),
            resolved_spec: store::canonical_json(&self.spec.hash_input()),
            experiment_id: self.experiment.clone(),
            profile: self.profile.clone(),
            manifest_path: self.manifest_path.display().to_string(),
            manifest_text: self.manifest_text.clone(),
            overrides: self.overrides.join("\n"),
            threads: ctx.control.threads,
            wall_time_s: wall,
            created_utc: store::provenance::now_utc(),
            build: ctx.build.clone(),
        }
    }
}
