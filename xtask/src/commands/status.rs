//! `status`: the dry run of `reproduce-figure` (see [`crate::dry_run`]).

use crate::context::Context;
use crate::flags::StatusArgs;
use anyhow::Result;

pub fn run(ctx: &Context, a: StatusArgs) -> Result<i32> {
    crate::dry_run::run(ctx, &a.targets, &a.profile, false, a.json)
}
