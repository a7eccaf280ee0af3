//! `gc`: move what no manifest reaches to the trash (see [`crate::gc`]).

use crate::context::Context;
use crate::flags::GcArgs;
use anyhow::Result;

pub fn run(ctx: &Context, a: GcArgs) -> Result<i32> {
    crate::gc::run(ctx, a.dry_run, a.purge)
}
