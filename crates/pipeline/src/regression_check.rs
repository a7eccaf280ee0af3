//! Checking results against the stored regression data: recompute every
//! experiment in a fresh cache (or read the user's cache) and compare its
//! observables with `tests/regression/<id>.json`. On a fresh cache it also
//! checks that the dry run listed beforehand exactly what was then computed,
//! so CI tests the dry run on every experiment at no extra cost. The
//! verdicts are values ([`Verdict`]); printing them is the caller's.

use crate::context::Context;
use crate::ensure::Status;
use crate::regression::{RegressionFile, Row};
use crate::resolved::Resolved;
use crate::selection::{resolve_targets, Selection};
use anyhow::Result;
use std::path::{Path, PathBuf};
use store::Store;

/// Where the results come from.
pub enum Source<'a> {
    /// The user's cache, as it is (`--cached`).
    Cached,
    /// A fresh cache in this directory, empty at the start ([`fresh_cache`]).
    Fresh(&'a Path),
}

/// One experiment's verdict.
#[derive(Debug)]
pub enum Verdict {
    /// `Source::Cached`, but this result is not in the cache.
    NotCached { hash: String },
    /// The dry run listed other runs than computing made.
    DryRunDiffers {
        listed: usize,
        computed: usize,
        listed_only: Vec<String>,
        computed_only: Vec<String>,
    },
    /// The regression file cannot be read.
    NoData(anyhow::Error),
    /// The regression file holds another profile than the one checked.
    OtherProfile { path: PathBuf, held: String },
    /// Compared quantity by quantity.
    Compared { rows: Vec<Row> },
}

#[derive(Debug)]
pub struct Checked {
    pub id: String,
    /// On a fresh cache, once the dry run listed exactly the runs computing
    /// then made: how many.
    pub dry_run_listed: Option<usize>,
    pub verdict: Verdict,
}

impl Checked {
    pub fn passed(&self) -> bool {
        matches!(&self.verdict, Verdict::Compared { rows, .. } if rows.iter().all(|r| r.pass))
    }
}

/// A fresh, empty cache for one check, `<pid>.<random>` under the context's
/// scratch directory, so that `gc` clears one a kill left.
pub fn fresh_cache(ctx: &Context) -> Result<tempfile::TempDir> {
    let scratch = ctx.regression_scratch();
    std::fs::create_dir_all(&scratch)?;
    Ok(tempfile::Builder::new()
        .prefix(&format!("{}.", std::process::id()))
        .tempdir_in(&scratch)?)
}

/// Checks experiment `id` (every experiment with `None`) under `profile`,
/// handing each verdict to `on` as it is reached; returns them all.
pub fn regression_check(
    ctx: &Context,
    id: Option<&str>,
    source: Source,
    profile: &str,
    on: &mut dyn FnMut(&Checked),
) -> Result<Vec<Checked>> {
    let resolved = resolve_targets(ctx, &[id.unwrap_or("all")], profile)?;
    let store = Store::open(match source {
        Source::Cached => &ctx.cache,
        Source::Fresh(dir) => dir,
    })?;
    let mut all = vec![];
    for r in &resolved {
        let (dry_run_listed, verdict) = check_one(ctx, &store, &source, r, profile)?;
        let checked = Checked {
            id: r.experiment.id.clone(),
            dry_run_listed,
            verdict,
        };
        on(&checked);
        all.push(checked);
    }
    Ok(all)
}

fn check_one(
    ctx: &Context,
    store: &Store,
    source: &Source,
    r: &Resolved,
    profile: &str,
) -> Result<(Option<usize>, Verdict)> {
    let dry_run_listed = match source {
        Source::Cached => {
            if let Some(p) = r.points.iter().find(|p| !store.is_cached(&p.hash)) {
                return Ok((None, Verdict::NotCached { hash: p.hash.clone() }));
            }
            None
        }
        Source::Fresh(dir) => match dry_run_matches(ctx, dir, store, r, profile)? {
            Ok(n) => Some(n),
            Err(differs) => return Ok((None, differs)),
        },
    };
    let obs = crate::observables::observables(r, store)?;
    let path = ctx.regression_file(&r.experiment.id);
    let expected = match RegressionFile::read(&path) {
        Ok(f) => f,
        Err(e) => return Ok((dry_run_listed, Verdict::NoData(e))),
    };
    if expected.profile != r.experiment.profile {
        let held = expected.profile;
        return Ok((dry_run_listed, Verdict::OtherProfile { path, held }));
    }
    let rows = crate::regression::check(&expected, &obs);
    Ok((dry_run_listed, Verdict::Compared { rows }))
}

/// Computes `r` and the experiments its figure draws from into the fresh
/// cache at `cache`: the number of runs, when the dry run listed beforehand
/// exactly what was then computed, else the verdict that says how they
/// differ.
fn dry_run_matches(
    ctx: &Context,
    cache: &Path,
    store: &Store,
    r: &Resolved,
    profile: &str,
) -> Result<Result<usize, Verdict>> {
    let fresh = Context {
        cache: cache.to_path_buf(),
        ..ctx.clone()
    };
    let id = r.experiment.id.clone();
    let sel = Selection::resolve(&fresh, std::slice::from_ref(&id), profile)?;
    let listed = crate::dry_run::dry_run(&fresh, &sel, std::slice::from_ref(&id), profile, false);
    let mut listed: Vec<String> = listed.to_compute.into_iter().map(|p| p.hash).collect();
    let all = crate::ensure::ensure_all(&fresh, store, &sel.batch(), false)?;
    let mut computed: Vec<String> = all
        .iter()
        .flatten()
        .filter(|o| o.status == Status::Computed)
        .map(|o| o.hash.clone())
        .collect();
    listed.sort();
    computed.sort();
    computed.dedup();
    if listed == computed {
        return Ok(Ok(listed.len()));
    }
    let only = |a: &[String], b: &[String]| a.iter().filter(|h| !b.contains(h)).cloned().collect::<Vec<_>>();
    Ok(Err(Verdict::DryRunDiffers {
        listed: listed.len(),
        computed: computed.len(),
        listed_only: only(&listed, &computed),
        computed_only: only(&computed, &listed),
    }))
}
