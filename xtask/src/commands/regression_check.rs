//! `regression-check`: recompute in a fresh cache (or read the cache) and
//! compare with `tests/regression/`; on a fresh cache it also checks, for
//! every experiment, that the dry run listed exactly what was computed.

use crate::context::Context;
use crate::flags::RegressionCheckArgs;
use crate::pipeline::Status;
use crate::regression::{self, RegressionFile};
use crate::resolved::Resolved;
use crate::selection::{resolve_targets, Selection};
use anyhow::Result;
use std::path::Path;
use store::Store;

pub fn run(ctx: &Context, a: RegressionCheckArgs) -> Result<i32> {
    regression_check(ctx, a.id.as_deref(), a.cached, &a.profile)
}

fn regression_check(ctx: &Context, id: Option<&str>, cached: bool, profile: &str) -> Result<i32> {
    let resolved = resolve_targets(ctx, &[id.unwrap_or("all")], profile)?;
    // The fresh cache is named for this process in a directory of ours, so
    // that `gc` clears one a kill left (an anonymous temporary directory was
    // never found again); an interruption says it is not resumable.
    let scratch = ctx.regression_scratch();
    std::fs::create_dir_all(&scratch)?;
    let fresh = tempfile::Builder::new()
        .prefix(&format!("{}.", std::process::id()))
        .tempdir_in(&scratch)?;
    crate::signals::on_interrupt(
        "regression-check interrupted; its fresh cache is removed, so a rerun starts afresh (nothing to resume)",
        fresh.path().to_path_buf(),
    );
    let store = Store::open(if cached { &ctx.cache } else { fresh.path() })?;
    let mut failures = 0;
    for r in &resolved {
        let id = &r.experiment.id;
        if cached {
            if let Some(h) = r.hashes.iter().find(|h| !store.is_cached(h)) {
                println!("{id}: FAIL: --cached, but result {h} is not in {}", ctx.cache.display());
                failures += 1;
                continue;
            }
        } else if !dry_run_matches(ctx, fresh.path(), &store, r, profile)? {
            failures += 1;
            continue;
        }
        let obs = crate::observables::observables(r, &store)?;
        let path = ctx.regression_file(id);
        let expected = match RegressionFile::read(&path) {
            Ok(f) => f,
            Err(e) => {
                println!("{id}: FAIL: {}", crate::terminal::describe(&e));
                failures += 1;
                continue;
            }
        };
        if expected.profile != r.experiment.profile {
            println!(
                "{id}: FAIL: {} holds profile {:?}, checked profile is {profile:?}",
                path.display(),
                expected.profile
            );
            failures += 1;
            continue;
        }
        let rows = regression::check(&expected, &obs);
        regression::print_table(id, &rows);
        let bad = rows.iter().filter(|r| !r.pass).count();
        println!(
            "{id}: {} of {} quantities pass{}",
            rows.len() - bad,
            rows.len(),
            if cached {
                " (cached results)"
            } else {
                " (recomputed in a fresh cache)"
            }
        );
        if bad > 0 {
            failures += 1;
        }
    }
    println!(
        "regression-check: {} passed, {failures} failed",
        resolved.len() - failures
    );
    Ok(if failures > 0 { 1 } else { 0 })
}

/// Computes `r` and the experiments its figure draws from into the fresh
/// cache at `cache`, and checks that the dry run listed beforehand exactly
/// what was then computed. Run for every experiment by
/// `regression-check`, so CI tests the dry run on all of them at no extra
/// cost.
fn dry_run_matches(ctx: &Context, cache: &Path, store: &Store, r: &Resolved, profile: &str) -> Result<bool> {
    let fresh = Context {
        cache: cache.to_path_buf(),
        ..ctx.clone()
    };
    let id = r.experiment.id.clone();
    let sel = Selection::resolve(&fresh, std::slice::from_ref(&id), profile)?;
    let listed = crate::dry_run::dry_run(&fresh, &sel, std::slice::from_ref(&id), profile, false);
    let mut listed: Vec<String> = listed.to_compute.into_iter().map(|p| p.hash).collect();
    let all = crate::pipeline::ensure_all(&fresh, store, &sel.batch(), false)?;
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
        println!(
            "{id}: the dry run listed {} run(s), and computing made exactly those",
            listed.len()
        );
        Ok(true)
    } else {
        let only = |a: &[String], b: &[String]| a.iter().filter(|h| !b.contains(h)).cloned().collect::<Vec<_>>();
        println!(
            "{id}: FAIL: the dry run listed {} run(s), computing made {}; listed only: {:?}; computed only: {:?}",
            listed.len(),
            computed.len(),
            only(&listed, &computed),
            only(&computed, &listed)
        );
        Ok(false)
    }
}
