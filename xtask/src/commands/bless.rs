//! `bless`: rewrite an experiment's regression data from its results.

use crate::flags::BlessArgs;
use anyhow::Result;
use pipeline::context::Context;
use pipeline::ensure::ensure;
use pipeline::regression::{self, Header, RegressionFile};
use pipeline::selection::resolve_targets;
use store::Store;

pub fn run(ctx: &Context, a: BlessArgs) -> Result<i32> {
    bless(ctx, &a.which, &a.profile)
}

fn bless(ctx: &Context, which: &str, profile: &str) -> Result<i32> {
    let resolved = resolve_targets(ctx, &[which], profile)?;
    let store = Store::open(&ctx.cache)?;
    for r in &resolved {
        ensure(ctx, &store, r, false)?;
        let obs = pipeline::observables::observables(r, &store)?;
        let path = ctx.regression_file(&r.experiment.id);
        let previous = RegressionFile::read(&path).ok();
        let b = &ctx.build;
        let header = Header {
            blessed_utc: store::provenance::now_utc(),
            git_commit: b.git_commit.clone(),
            git_dirty: b.git_dirty,
            crate_version: b.crate_version.clone(),
            rustc_version: b.rustc_version.clone(),
            host: b.host.clone(),
            result_hashes: r.hashes(),
        };
        regression::bless(&r.experiment.id, profile, header, &obs, previous.as_ref()).write(&path)?;
        println!("{}: {} quantities → {}", r.experiment.id, obs.len(), path.display());
    }
    Ok(0)
}
