//! `gc`: move what no manifest reaches to the trash (see [`pipeline::gc`]).

use crate::flags::GcArgs;
use anyhow::Result;
use pipeline::context::Context;

pub fn run(ctx: &Context, a: GcArgs) -> Result<i32> {
    pipeline::gc::run(ctx, a.dry_run, a.purge)
}
