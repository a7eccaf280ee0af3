//! `run`: every point of a manifest anywhere on disk, computed or found in
//! the cache, optionally classified.

use crate::flags::RunArgs;
use anyhow::Result;
use pipeline::context::Context;
use pipeline::ensure::ensure;
use pipeline::resolved::resolve_set;
use std::path::Path;
use store::Store;

pub fn run(ctx: &Context, a: RunArgs) -> Result<i32> {
    run_manifest(ctx, &a.manifest, &a.profile, a.force, a.json, a.analyse, a.timeline)
}

fn run_manifest(
    ctx: &Context,
    manifest: &Path,
    profile: &str,
    force: bool,
    json: bool,
    analyse: bool,
    timeline: Option<usize>,
) -> Result<i32> {
    let m = spec::load_manifest(manifest)?;
    let r = resolve_set(&m, profile, &ctx.overrides)?;
    let store = Store::open(&ctx.cache)?;
    let outcomes = ensure(ctx, &store, &r, force)?;
    let analyses = outcomes
        .iter()
        .map(|o| {
            (analyse && o.kind == "simulation")
                .then(|| pipeline::analyse::analyse(&store.open_result(&o.hash)?))
                .transpose()
        })
        .collect::<Result<Vec<_>>>()?;
    let timelines = outcomes
        .iter()
        .map(|o| match timeline {
            Some(k) if o.kind == "simulation" => pipeline::analyse::timeline(&store.open_result(&o.hash)?, k).map(Some),
            _ => Ok(None),
        })
        .collect::<Result<Vec<_>>>()?;
    if json {
        let rows: Vec<_> = outcomes
            .iter()
            .zip(&analyses)
            .zip(&timelines)
            .map(|((o, a), tl)| {
                let mut v = serde_json::to_value(o).expect("serialisable");
                if let Some(a) = a {
                    v["analysis"] = serde_json::to_value(a).expect("serialisable");
                }
                if let Some(tl) = tl {
                    v["timeline"] = serde_json::to_value(tl).expect("serialisable");
                }
                v
            })
            .collect();
        crate::commands::print_json(Some("runs"), &rows)?;
    } else {
        for ((o, a), tl) in outcomes.iter().zip(&analyses).zip(&timelines) {
            println!("{}", o.path.display());
            if let Some(a) = a {
                println!("  {}", pipeline::analyse::one_line(a));
            }
            for r in tl.iter().flatten() {
                println!("    {}", pipeline::analyse::frame_line(r));
            }
            if let Some(t) = tl.as_deref().and_then(pipeline::analyse::diamonds_since) {
                println!("    diamonds in every frame read since t = {t}");
            }
        }
        let (computed, cached) = pipeline::reproduce::counts(&outcomes);
        ctx.say(format!("{}: {computed} computed, {cached} cached", r.experiment.id));
    }
    Ok(0)
}
