//! `regression-check`: [`pipeline::regression_check`] on a fresh cache (or
//! `--cached`), each experiment's verdict printed as it is reached.

use crate::flags::RegressionCheckArgs;
use crate::terminal::describe;
use anyhow::Result;
use pipeline::regression::Row;
use pipeline::regression_check::{fresh_cache, regression_check, Checked, Source, Verdict};
use pipeline::Context;

pub fn run(ctx: &Context, a: RegressionCheckArgs) -> Result<i32> {
    // An interruption says the fresh cache is not resumable, and removes it.
    let fresh = fresh_cache(ctx)?;
    crate::signals::on_interrupt(
        "regression-check interrupted; its fresh cache is removed, so a rerun starts afresh (nothing to resume)",
        fresh.path().to_path_buf(),
    );
    let source = if a.cached {
        Source::Cached
    } else {
        Source::Fresh(fresh.path())
    };
    let all = regression_check(ctx, a.id.as_deref(), source, &a.profile, &mut |c| {
        print(ctx, c, a.cached, &a.profile)
    })?;
    let failures = all.iter().filter(|c| !c.passed()).count();
    println!("regression-check: {} passed, {failures} failed", all.len() - failures);
    Ok(if failures > 0 { 1 } else { 0 })
}

fn print(ctx: &Context, c: &Checked, cached: bool, profile: &str) {
    let id = &c.id;
    if let Some(n) = c.dry_run_listed {
        println!("{id}: the dry run listed {n} run(s), and computing made exactly those");
    }
    match &c.verdict {
        Verdict::NotCached { hash } => {
            println!("{id}: FAIL: --cached, but result {hash} is not in {}", ctx.cache.display())
        }
        Verdict::DryRunDiffers {
            listed,
            computed,
            listed_only,
            computed_only,
        } => println!(
            "{id}: FAIL: the dry run listed {listed} run(s), computing made {computed}; listed only: {listed_only:?}; computed only: {computed_only:?}"
        ),
        Verdict::NoData(e) => println!("{id}: FAIL: {}", describe(e)),
        Verdict::OtherProfile { path, held } => println!(
            "{id}: FAIL: {} holds profile {held:?}, checked profile is {profile:?}",
            path.display()
        ),
        Verdict::Compared { rows } => {
            print_table(id, rows);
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
        }
    }
}

fn print_table(id: &str, rows: &[Row]) {
    let w = rows.iter().map(|r| r.name.len()).max().unwrap_or(8).max(8);
    println!("{id}:");
    println!(
        "  {:w$}  {:>15}  {:>15}  {:>9}  {:>9}  {:>9}  result",
        "quantity", "expected", "actual", "abs err", "rel err", "tol"
    );
    for r in rows {
        let actual = r.actual.map_or("missing".to_string(), |a| format!("{a:.9e}"));
        let expected = if r.expected.is_nan() {
            "missing".to_string()
        } else {
            format!("{:.9e}", r.expected)
        };
        println!(
            "  {:w$}  {:>15}  {:>15}  {:>9.2e}  {:>9.2e}  {:>9.2e}  {}",
            r.name,
            expected,
            actual,
            r.abs_err,
            r.rel_err,
            r.tolerance,
            if r.pass { "pass" } else { "FAIL" }
        );
    }
}
