//! Resolve → hash → compute what is missing → store. Every point is a pure
//! function of its spec, so a cache hit is exactly as good as a recomputation.

use crate::context::Context;
use crate::job::Job;
use crate::resolved::Resolved;
use anyhow::{Context as _, Result};
use serde::Serialize;
use std::collections::HashMap;
use std::path::PathBuf;
use std::time::Instant;
use store::Store;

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
/// per thread on a one-thread kernel, when a batch has several missing;
/// larger ones go one after another with parallel kernels. Either way the
/// numbers are the same: kernels are bit-identical on any number of threads.
/// `cargo xtask bench --side-by-side` measured side by side at least as fast
/// on every grid from 77 × 307 to the paper's 614² (2026-12-22, 2 cores:
/// fd2-euler kernels 1.59× at 154², 1.10× at 307², 1.03× at 434², 1.18× at
/// 614²; whole sweeps through these executors 1.30× at 154², 1.17× at 307²),
/// so the bound is just above the largest grid measured.
pub const SIDE_BY_SIDE_MAX_POINTS: usize = 1 << 19;

fn side_by_side<'a>(specs: impl ExactSizeIterator<Item = &'a spec::RunSpec>, threads: usize) -> bool {
    let n = specs.len();
    let mut specs = specs;
    n > 1 && threads > 1 && specs.all(is_small)
}

fn is_small(spec: &spec::RunSpec) -> bool {
    match spec {
        spec::RunSpec::Simulation { sim, .. } => sim.grid.len() <= SIDE_BY_SIDE_MAX_POINTS,
        _ => true,
    }
}

/// `(experiment, point)` of each hash of `rs` that [`ensure_all`] computes:
/// every hash not cached (all with `force`), once, in the order of the
/// experiments and their points. The dry run (`status`, `reproduce-figure
/// -n`) lists exactly these.
///
/// A result counts as cached only when it may be served: present and
/// intact against its digest ([`crate::compute::served_from_cache`]); one that is not is
/// moved aside and counts as missing, so every command that goes through
/// here recomputes it rather than reporting it cached.
pub fn missing(store: &Store, rs: &[&Resolved], force: bool) -> Vec<(usize, usize)> {
    missing_by(rs, force, |h| crate::compute::served_from_cache(store, h))
}

/// [`missing`] with the cache looked up by `is_cached` (the dry run peeks
/// without creating a store).
pub(crate) fn missing_by(rs: &[&Resolved], force: bool, is_cached: impl Fn(&str) -> bool) -> Vec<(usize, usize)> {
    let mut missing: Vec<(usize, usize)> = vec![];
    for (e, r) in rs.iter().enumerate() {
        for (i, p) in r.points.iter().enumerate() {
            if (force || !is_cached(&p.hash)) && !missing.iter().any(|&(f, j)| rs[f].points[j].hash == p.hash) {
                missing.push((e, i));
            }
        }
    }
    missing
}

/// Whether [`ensure_all`] runs these missing points side by side on
/// `threads` threads.
pub(crate) fn batch_side_by_side(rs: &[&Resolved], missing: &[(usize, usize)], threads: usize) -> bool {
    side_by_side(missing.iter().map(|&(e, i)| &rs[e].points[i].spec), threads)
}

/// Makes every point of `r` present in `store`, computing the missing ones
/// (all of them with `force`); see [`ensure_all`].
pub fn ensure(ctx: &Context, store: &Store, r: &Resolved, force: bool) -> Result<Vec<Outcome>> {
    Ok(ensure_all(ctx, store, &[r], force)?.remove(0))
}

/// What computing one job gave: its result file, the wall time, and whether
/// this process computed it (`false`: another did while this one waited).
pub type Computed = Result<(PathBuf, f64, bool)>;

/// Makes every point of several experiments present, computing each missing
/// hash once (experiments and sweep points share results). Several small
/// missing points are computed side by side ([`SIDE_BY_SIDE_MAX_POINTS`]);
/// a failure of one does not stop the others, and the first error is
/// returned once all have ended. Larger points go one after another, and
/// the first failure stops the batch (what was computed stays cached).
pub fn ensure_all(ctx: &Context, store: &Store, rs: &[&Resolved], force: bool) -> Result<Vec<Vec<Outcome>>> {
    let missing = missing(store, rs, force);
    let executor: &dyn Executor = if batch_side_by_side(rs, &missing, ctx.control.threads) {
        &SideBySide
    } else {
        &OneAtATime
    };
    ensure_with(ctx, store, rs, &Job::all_of(rs, &missing, force), executor)
}

/// The execute and reduce stages with a given executor: it runs the jobs
/// (the missing points of `rs`, [`Job::all_of`]), and every point of `rs`
/// gets its outcome. The extension point for a new way of running jobs (docs/architecture.md,
/// "Extending"). A job the executor left out (not run, or still queued on a
/// cluster) has no outcome; the first failure, in the order of the
/// experiments and their points, is the error.
pub fn ensure_with(
    ctx: &Context,
    store: &Store,
    rs: &[&Resolved],
    jobs: &[Job],
    executor: &dyn Executor,
) -> Result<Vec<Vec<Outcome>>> {
    let mut done = executor.execute(ctx, store, jobs);
    let failed = jobs
        .iter()
        .map(|j| &j.hash)
        .find(|h| matches!(done.get(*h), Some(Err(_))))
        .cloned();
    if let Some(Some(Err(err))) = failed.map(|h| done.remove(&h)) {
        return Err(err);
    }
    Ok(outcomes(store, rs, jobs, &done))
}

/// Computes `job` here, into `store`, under its hash's lock: what the local
/// executors run for every job, and a Slurm task for its own.
pub fn run_job(ctx: &Context, store: &Store, job: &Job) -> Computed {
    let t0 = Instant::now();
    let (path, done) = crate::compute::compute_job(ctx, store, job)
        .with_context(|| format!("computing {} ({})", job.label, job.hash))?;
    Ok((path, t0.elapsed().as_secs_f64(), done == crate::compute::Done::Computed))
}

/// A way of running jobs (each a distinct hash that was not cached when
/// planned): here one after another, here side by side, or on a cluster
/// (`slurm::Slurm`). Returns what every job it ran gave, by hash.
pub trait Executor {
    fn execute(&self, ctx: &Context, store: &Store, jobs: &[Job]) -> HashMap<String, Computed>;
}

/// One job after another, each on every core; stops at the first failure.
pub struct OneAtATime;

impl Executor for OneAtATime {
    fn execute(&self, ctx: &Context, store: &Store, jobs: &[Job]) -> HashMap<String, Computed> {
        let mut done = HashMap::new();
        for job in jobs {
            let res = ctx.control.install(|| run_job(ctx, store, job)).and_then(|r| r);
            let failed = res.is_err();
            done.insert(job.hash.clone(), res);
            if failed {
                break;
            }
        }
        done
    }
}

/// Jobs side by side, one per [`crate::Control::threads`], each on a
/// one-thread kernel (bit-identical to [`OneAtATime`]: the kernels do not
/// depend on the thread count); a count of the batch's runs, and each run's
/// own progress, on the caller's display.
pub struct SideBySide;

impl Executor for SideBySide {
    fn execute(&self, ctx: &Context, store: &Store, jobs: &[Job]) -> HashMap<String, Computed> {
        // Each job on a one-thread kernel, and recorded as such; its
        // progress shown by the caller's display (a bar of its own on a
        // terminal, its own lines in a log), its `ctx.say` status lines not.
        let mut quiet_ctx = Context {
            quiet: true,
            ..ctx.clone()
        };
        quiet_ctx.control.threads = 1;
        let mut experiments: Vec<&str> = jobs.iter().map(|j| j.experiment.as_str()).collect();
        experiments.sort_unstable();
        experiments.dedup();
        let what = match experiments[..] {
            [one] => one.to_string(),
            _ => format!("{} experiments", experiments.len()),
        };
        let bar = ctx.control.display.count(jobs.len() as u64, &format!("{what}: runs"));
        let next = std::sync::atomic::AtomicUsize::new(0);
        let results = std::sync::Mutex::new(HashMap::new());
        std::thread::scope(|scope| {
            for _ in 0..ctx.control.threads.min(jobs.len()) {
                scope.spawn(|| {
                    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build();
                    loop {
                        let k = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                        let Some(job) = jobs.get(k) else { break };
                        let res = match &pool {
                            Ok(p) => p.install(|| run_job(&quiet_ctx, store, job)),
                            Err(e) => Err(anyhow::anyhow!("a one-thread pool: {e}")),
                        };
                        bar.inc(1);
                        results
                            .lock()
                            .expect("no panics while held")
                            .insert(job.hash.clone(), res);
                    }
                });
            }
        });
        bar.finish();
        results.into_inner().expect("threads joined")
    }
}

/// The reduce stage: every point of every experiment with where its result
/// is and whether this call computed it.
fn outcomes(store: &Store, rs: &[&Resolved], jobs: &[Job], done: &HashMap<String, Computed>) -> Vec<Vec<Outcome>> {
    let mut all = Vec::with_capacity(rs.len());
    for r in rs {
        let mut out = Vec::with_capacity(r.points.len());
        for (i, point) in r.points.iter().enumerate() {
            let hash = &point.hash;
            let job = jobs.iter().find(|j| j.hash == *hash);
            let (path, status, wall) = match (job, done.get(hash)) {
                (None, _) => (store.path_of(hash), Status::Cached, 0.0),
                // Another process computed it while this one waited.
                (Some(_), Some(Ok((p, _, false)))) => (p.clone(), Status::Cached, 0.0),
                // The point that computed it carries the wall time; others share.
                (Some(j), Some(Ok((p, w, true)))) => {
                    let own = j.experiment == r.experiment.id && j.point == i;
                    (p.clone(), Status::Computed, if own { *w } else { 0.0 })
                }
                // Not run: the batch stopped at an earlier failure, or the
                // job is queued on a cluster.
                (Some(_), _) => continue,
            };
            out.push(Outcome {
                label: point.label.clone(),
                kind: point.spec.kind().into(),
                hash: hash.clone(),
                path,
                status,
                wall_time_s: wall,
            });
        }
        all.push(out);
    }
    all
}
