//! `plan`: the runs still missing, written where a cluster's tasks read them.

use crate::context::Context;
use crate::flags::PlanArgs;
use crate::selection::Selection;
use anyhow::Result;
use store::Store;

pub fn run(ctx: &Context, a: PlanArgs) -> Result<i32> {
    plan_cmd(ctx, &a.which, &a.profile, a.json)
}

fn plan_cmd(ctx: &Context, which: &str, profile: &str, json: bool) -> Result<i32> {
    let sel = Selection::resolve(ctx, &[which], profile)?;
    let store = Store::open(&ctx.cache)?;
    let batch = sel.batch();
    let p = crate::plan::plan(&store, which, &ctx.overrides.label(profile), &batch);
    let path = crate::plan::write(ctx, &p)?;
    if json {
        crate::commands::print_json(None, &p)?;
    } else {
        println!("{}", path.display());
        ctx.say(format!("{}: {} run(s) missing", p.name(), p.runs.len()));
    }
    Ok(0)
}
