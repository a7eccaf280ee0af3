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

/// Simulations on grids of at most this many points run side by side, one
/// per core on a one-thread kernel, when a sweep has several missing:
/// their kernels are too small to keep two cores busy (a 77 × 307 step is
/// ~0.1 ms). Larger runs go one after another with parallel kernels. Either
/// way the numbers are the same: kernels are bit-identical on any number of
/// threads.
pub const SIDE_BY_SIDE_MAX_POINTS: usize = 1 << 17;

/// Whether the missing points of a sweep would run side by side.
pub fn runs_side_by_side(r: &Resolved, missing: &[usize]) -> bool {
    missing.len() > 1
        && rayon::current_num_threads() > 1
        && missing.iter().all(|&i| is_small(&r.experiment.points[i].spec))
}

fn is_small(spec: &spec::RunSpec) -> bool {
    match spec {
        spec::RunSpec::Simulation { sim, .. } => sim.grid.len() <= SIDE_BY_SIDE_MAX_POINTS,
        _ => true,
    }
}

/// Makes every point of `r` present in `store`, computing the missing ones
/// (all of them with `force`). Several small missing points are computed
/// side by side ([`SIDE_BY_SIDE_MAX_POINTS`]); a failure of one does not
/// stop the others, and the first error is returned once all have ended.
pub fn ensure(ctx: &Context, store: &Store, r: &Resolved, force: bool) -> Result<Vec<Outcome>> {
    // Each missing hash once: two points with one spec share a result.
    let mut missing: Vec<usize> = vec![];
    for i in 0..r.hashes.len() {
        if (force || !store.is_cached(&r.hashes[i])) && !missing.iter().any(|&j| r.hashes[j] == r.hashes[i]) {
            missing.push(i);
        }
    }
    let cores = rayon::current_num_threads();
    let side_by_side = runs_side_by_side(r, &missing);
    let compute = |i: usize, ctx: &Context| -> Result<(PathBuf, f64)> {
        let hash = &r.hashes[i];
        let t0 = Instant::now();
        let path = crate::compute::compute_point(ctx, store, r, i, hash)
            .with_context(|| format!("computing {} ({hash})", r.label(i)))?;
        Ok((path, t0.elapsed().as_secs_f64()))
    };
    let mut done: Vec<Option<Result<(PathBuf, f64)>>> = (0..r.hashes.len()).map(|_| None).collect();
    if side_by_side {
        // One bar for the sweep instead of interleaved per-run bars.
        let quiet_ctx = Context {
            quiet: true,
            ..ctx.clone()
        };
        let bar = crate::progress::bar(missing.len() as u64, &format!("{} runs", r.experiment.id), ctx.quiet);
        let next = std::sync::atomic::AtomicUsize::new(0);
        let results = std::sync::Mutex::new(Vec::new());
        std::thread::scope(|scope| {
            for _ in 0..cores.min(missing.len()) {
                scope.spawn(|| {
                    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build();
                    loop {
                        let k = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                        let Some(&i) = missing.get(k) else { break };
                        let res = match &pool {
                            Ok(p) => p.install(|| compute(i, &quiet_ctx)),
                            Err(e) => Err(anyhow::anyhow!("a one-thread pool: {e}")),
                        };
                        bar.inc(1);
                        results.lock().expect("no panics while held").push((i, res));
                    }
                });
            }
        });
        bar.finish_and_clear();
        for (i, res) in results.into_inner().expect("threads joined") {
            done[i] = Some(res);
        }
    } else {
        for &i in &missing {
            let res = compute(i, ctx);
            let failed = res.is_err();
            done[i] = Some(res);
            if failed {
                break;
            }
        }
    }
    let mut out = Vec::with_capacity(r.hashes.len());
    for (i, (point, hash)) in r.experiment.points.iter().zip(&r.hashes).enumerate() {
        let (path, status, wall) = match done[i].take() {
            None if !missing.iter().any(|&j| r.hashes[j] == *hash) => (store.path_of(hash), Status::Cached, 0.0),
            None if !missing.contains(&i) => (store.path_of(hash), Status::Computed, 0.0),
            None => continue,
            Some(Ok((p, w))) => (p, Status::Computed, w),
            Some(Err(e)) => return Err(e),
        };
        out.push(Outcome {
            label: r.label(i),
            kind: point.spec.kind().into(),
            hash: hash.clone(),
            path,
            status,
            wall_time_s: wall,
        });
    }
    Ok(out)
}
