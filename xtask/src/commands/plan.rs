//! `plan`: the runs still missing, written where a cluster's tasks read them.

use crate::flags::PlanArgs;
use anyhow::Result;
use pipeline::context::Context;
use pipeline::selection::Selection;
use store::Store;

pub fn run(ctx: &Context, a: PlanArgs) -> Result<i32> {
    plan_cmd(ctx, &a.which, &a.profile, a.json)
}

fn plan_cmd(ctx: &Context, which: &str, profile: &str, json: bool) -> Result<i32> {
    let sel = Selection::resolve(ctx, &[which], profile)?;
    let store = Store::open(&ctx.cache)?;
    let batch = sel.batch();
    let p = pipeline::plan::plan(&store, which, &ctx.overrides.label(profile), &batch);
    let path = pipeline::plan::write(ctx, &p)?;
    if json {
        crate::commands::print_json(None, &p)?;
    } else {
        println!("{}", path.display());
        ctx.say(format!("{}: {} run(s) missing", p.name(), p.runs.len()));
    }
    Ok(0)
}
