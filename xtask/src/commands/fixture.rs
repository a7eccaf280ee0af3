//! `fixture`: a compact copy of a run for the classifier's tests (see
//! [`pipeline::fixture`]).

use super::workspace_root;
use crate::flags::FixtureArgs;
use anyhow::Result;
use pipeline::context::Context;

pub fn run(ctx: &Context, a: FixtureArgs) -> Result<i32> {
    store::refuse_inside(&ctx.cache, &a.out)?;
    // A fixture carries a fresh digest of what it copies: a damaged input
    // would leave laundered.
    match store::verify_file(&a.result, None) {
        store::Verification::Intact => {}
        store::Verification::Legacy => anyhow::bail!(
            "{}: written without a content digest (format 1); `cargo xtask verify --adopt` vouches for it first",
            a.result.display()
        ),
        store::Verification::Damaged(why) => {
            anyhow::bail!("{}: {why}; not copied into a fixture", a.result.display())
        }
    }
    pipeline::fixture::export(&a.result, &a.out, a.every as usize, &workspace_root())?;
    ctx.say(format!("{} → {}", a.result.display(), a.out.display()));
    Ok(0)
}
