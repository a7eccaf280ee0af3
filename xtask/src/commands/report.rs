//! `report`: the gallery page of a profile's figures ([`pipeline::report`]).

use crate::flags::ReportArgs;
use anyhow::Result;
use pipeline::context::Context;

pub fn run(ctx: &Context, a: ReportArgs) -> Result<i32> {
    let (path, missing) = pipeline::report::write(ctx, &a.profile)?;
    println!("{}", path.display());
    if missing > 0 {
        eprintln!(
            "report: {missing} panel(s) have no figure yet; `cargo xtask reproduce-figure all --profile {}` draws them",
            a.profile
        );
    }
    Ok(0)
}
