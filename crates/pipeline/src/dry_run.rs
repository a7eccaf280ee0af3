//! The dry run: `status` and `reproduce-figure -n` list
//! exactly what `reproduce-figure` would compute for the same targets — the
//! targets' points and those of the experiments their figures draw from,
//! each hash once — because they call the same function the real run calls
//! to decide ([`crate::ensure::missing_by`]). Nothing is written: the
//! cache is only peeked at.

use crate::context::Context;
use crate::resolved::Resolved;
use crate::selection::Selection;
use crate::speed::{Basis, Query};
use serde::Serialize;
use serde_json::json;
use store::{EntryState, Store};

/// The state of an entry without creating the store: listing must not write.
pub fn peek(ctx: &Context, hash: &str) -> EntryState {
    if !ctx.cache.join("runs").is_dir() {
        return EntryState::Missing;
    }
    Store::open(&ctx.cache).map_or(EntryState::Missing, |s| s.state_of(hash))
}

#[derive(Clone, Debug, Serialize)]
pub struct Point {
    pub experiment: String,
    pub label: String,
    pub kind: String,
    pub hash: String,
    pub cached: bool,
    pub state: &'static str,
    pub path: String,
}

#[derive(Clone, Debug)]
pub struct ExperimentRows {
    pub id: String,
    /// The target whose figure draws this experiment; `None` for a target.
    pub needed_by: Option<String>,
    pub cached: usize,
    pub to_compute: usize,
    pub points: Vec<Point>,
}

/// The cost of what is missing, or why there is no estimate.
#[derive(Clone, Debug)]
pub struct Estimate {
    pub seconds: f64,
    /// The weakest basis any run's estimate used.
    pub basis: Basis,
}

pub struct DryRun {
    pub profile: String,
    pub targets: Vec<String>,
    pub experiments: Vec<ExperimentRows>,
    /// What `reproduce-figure` would compute, each hash once, in the order
    /// it would compute them.
    pub to_compute: Vec<Point>,
    /// Distinct hashes of the batch already cached.
    pub cached: usize,
    pub estimate: std::result::Result<Estimate, String>,
}

/// The dry run of `reproduce-figure <targets>` (with `force`: everything).
pub fn dry_run(ctx: &Context, sel: &Selection, targets: &[String], profile: &str, force: bool) -> DryRun {
    let batch = sel.batch();
    let state_of = |h: &str| peek(ctx, h);
    let point = |r: &Resolved, i: usize| {
        let state = state_of(&r.points[i].hash);
        Point {
            experiment: r.experiment.id.clone(),
            label: r.points[i].label.clone(),
            kind: r.points[i].spec.kind().into(),
            hash: r.points[i].hash.clone(),
            cached: state == EntryState::Cached,
            state: state.name(),
            path: ctx
                .cache
                .join("runs")
                .join(format!("{}.h5", r.points[i].hash))
                .display()
                .to_string(),
        }
    };
    // An experiment that is both a target and a dependency is listed once.
    let mut seen: Vec<&str> = vec![];
    let experiments: Vec<ExperimentRows> = batch
        .iter()
        .zip(sel.needed_by())
        .filter(|(r, _)| {
            let id = r.experiment.id.as_str();
            let first = !seen.contains(&id);
            seen.push(id);
            first
        })
        .map(|(r, by)| {
            let points: Vec<Point> = (0..r.points.len()).map(|i| point(r, i)).collect();
            let cached = points.iter().filter(|p| p.cached).count();
            ExperimentRows {
                id: r.experiment.id.clone(),
                needed_by: by.map(str::to_string),
                cached: if force { 0 } else { cached },
                to_compute: if force { points.len() } else { points.len() - cached },
                points,
            }
        })
        .collect();
    let missing = crate::ensure::missing_by(&batch, force, |h| state_of(h) == EntryState::Cached);
    let to_compute: Vec<Point> = missing.iter().map(|&(e, i)| point(batch[e], i)).collect();
    let mut distinct: Vec<&str> = batch
        .iter()
        .flat_map(|r| r.points.iter().map(|p| p.hash.as_str()))
        .collect();
    distinct.sort_unstable();
    distinct.dedup();
    let cached = distinct.len() - crate::ensure::missing_by(&batch, false, |h| state_of(h) == EntryState::Cached).len();
    DryRun {
        profile: profile.into(),
        targets: targets.to_vec(),
        experiments,
        to_compute,
        cached: if force { 0 } else { cached },
        estimate: estimate(ctx, &batch, &missing),
    }
}

/// Seconds the missing simulations would take at the solver speed measured
/// in this cache (`speed.jsonl`), run as [`crate::ensure::ensure_all`]
/// runs them (side by side on one thread each, or one after another on all
/// cores); linear results cost about a second and are not counted. `Err`
/// says in full why there is no number (nothing missing, nothing but linear
/// results, or no run of a scheme measured yet), never a made-up 0 s.
fn estimate(ctx: &Context, batch: &[&Resolved], missing: &[(usize, usize)]) -> std::result::Result<Estimate, String> {
    let simulations = missing
        .iter()
        .filter(|&&(e, i)| matches!(batch[e].points[i].spec, spec::RunSpec::Simulation { .. }))
        .count();
    if missing.is_empty() {
        return Err("none: nothing to compute".into());
    }
    if simulations == 0 {
        return Err(format!(
            "about {} s: only linear results are missing (about a second each), no simulation",
            missing.len()
        ));
    }
    let samples = crate::speed::samples(&ctx.cache);
    let together = crate::ensure::batch_side_by_side(batch, missing, ctx.control.threads);
    let cores = ctx.control.threads;
    let mut total = Estimate {
        seconds: 0.0,
        basis: Basis::SameExperiment,
    };
    for &(e, i) in missing {
        let r = batch[e];
        if let spec::RunSpec::Simulation { sim, .. } = &r.points[i].spec {
            let adaptive = sim.time.tolerance.is_some();
            let q = Query {
                scheme: &sim.time.scheme,
                adaptive,
                points: sim.grid.len(),
                t_end: sim.time.t_end,
                threads: if together { 1 } else { cores },
                experiment: &r.experiment.id,
            };
            let (s, basis) = crate::speed::estimate(&samples, &q).ok_or_else(|| {
                format!(
                    "unknown: no {} {} run measured in {} yet (each finished run is timed; the next status will have a number)",
                    if adaptive { "adaptive" } else { "fixed-step" },
                    sim.time.scheme,
                    ctx.cache.display()
                )
            })?;
            total.seconds += if together { s / cores as f64 } else { s };
            total.basis = total.basis.max(basis);
        }
    }
    Ok(total)
}

pub fn duration(s: f64) -> String {
    if s < 90.0 {
        format!("{s:.0} s")
    } else if s < 5400.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}

impl DryRun {
    fn count(&self, state: &str) -> usize {
        self.to_compute.iter().filter(|p| p.state == state).count()
    }

    /// The `--json` shape (schema 2): each run once under `points`, with
    /// the experiments and labels that use it; the experiments name their
    /// points by hash; `runs_to_compute` is the order of computation, by
    /// hash. (Schema 1 repeated every point three times.)
    pub fn to_json(&self, slurm: Option<&crate::slurm::Progress>) -> serde_json::Value {
        let mut points: Vec<serde_json::Value> = vec![];
        let mut at: std::collections::HashMap<&str, usize> = Default::default();
        for e in &self.experiments {
            for p in &e.points {
                let used = json!({ "experiment": p.experiment, "label": p.label });
                match at.get(p.hash.as_str()) {
                    Some(&k) => points[k]["uses"].as_array_mut().expect("an array").push(used),
                    None => {
                        at.insert(&p.hash, points.len());
                        points.push(json!({
                            "hash": p.hash,
                            "kind": p.kind,
                            "state": p.state,
                            "cached": p.cached,
                            "path": p.path,
                            "uses": [used],
                        }));
                    }
                }
            }
        }
        let experiments: Vec<serde_json::Value> = self
            .experiments
            .iter()
            .map(|e| {
                json!({
                    "id": e.id,
                    "needed_by": e.needed_by,
                    "cached": e.cached,
                    "to_compute": e.to_compute,
                    "points": e.points.iter().map(|p| json!({ "label": p.label, "hash": p.hash })).collect::<Vec<_>>(),
                })
            })
            .collect();
        json!({
            "targets": self.targets,
            "profile": self.profile,
            "cached": self.cached,
            "to_compute": self.to_compute.len(),
            "failed": self.count("failed"),
            "running": self.count("running"),
            "interrupted": self.count("interrupted"),
            "estimated_seconds": self.estimate.as_ref().ok().map(|e| e.seconds),
            "estimate_basis": self.estimate.as_ref().ok().map(|e| e.basis),
            "estimate_note": self.estimate.as_ref().err(),
            "slurm": slurm,
            "runs_to_compute": self.to_compute.iter().map(|p| p.hash.as_str()).collect::<Vec<_>>(),
            "experiments": experiments,
            "points": points,
        })
    }
}
