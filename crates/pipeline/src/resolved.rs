//! The first stage: a manifest under a profile becomes an experiment whose
//! every point carries its content hash and label. Pure: nothing is read
//! from or written to the cache.

use anyhow::Result;
use spec::{Experiment, LoadedManifest, RunSpec};

/// An experiment under one profile, one [`ResolvedPoint`] per point.
#[derive(Clone, Debug)]
pub struct Resolved {
    /// The experiment as resolved, its points moved into [`Resolved::points`]
    /// (`experiment.points` is empty, so that nothing reads a point without
    /// its hash).
    pub experiment: Experiment,
    pub points: Vec<ResolvedPoint>,
}

/// One point of an experiment: what it computes, its content hash and the
/// label it is known by.
#[derive(Clone, Debug)]
pub struct ResolvedPoint {
    pub spec: RunSpec,
    /// The content hash of [`RunSpec::hash_input`]: the result's name in
    /// the cache.
    pub hash: String,
    /// The sweep label; else the id (one point) or `id#i`.
    pub label: String,
    /// Extra checkpoints every this many steps (simulations; not hashed).
    pub checkpoint_every_steps: Option<u64>,
}

pub fn resolve(m: &LoadedManifest, profile: &str) -> Result<Resolved> {
    resolve_set(m, profile, &spec::Overrides::default())
}

/// [`resolve`] with command-line overrides (`--set`) after the profile.
pub fn resolve_set(m: &LoadedManifest, profile: &str, set: &spec::Overrides) -> Result<Resolved> {
    let mut experiment = m.resolve_with(profile, set)?;
    let points = std::mem::take(&mut experiment.points);
    let n = points.len();
    let points = points
        .into_iter()
        .enumerate()
        .map(|(i, p)| ResolvedPoint {
            hash: store::content_hash(&p.spec.hash_input()),
            label: match p.label {
                Some(l) => l,
                None if n == 1 => experiment.id.clone(),
                None => format!("{}#{i}", experiment.id),
            },
            spec: p.spec,
            checkpoint_every_steps: p.checkpoint_every_steps,
        })
        .collect();
    Ok(Resolved { experiment, points })
}

impl Resolved {
    /// The content hashes of the points, in order.
    pub fn hashes(&self) -> Vec<String> {
        self.points.iter().map(|p| p.hash.clone()).collect()
    }

    /// This experiment with only its point `i`.
    pub fn only(&self, i: usize) -> Resolved {
        Resolved {
            experiment: self.experiment.clone(),
            points: vec![self.points[i].clone()],
        }
    }
}
