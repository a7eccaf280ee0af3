//! `fixture`: a compact copy of a run for the classifier's tests (see
//! [`crate::fixture`]).

use crate::context::{workspace_root, Context};
use crate::flags::FixtureArgs;
use anyhow::Result;

pub fn run(ctx: &Context, a: FixtureArgs) -> Result<i32> {
    crate::fixture::export(&a.result, &a.out, a.every as usize, &workspace_root())?;
    ctx.say(format!("{} → {}", a.result.display(), a.out.display()));
    Ok(0)
}
