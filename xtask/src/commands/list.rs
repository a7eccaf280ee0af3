//! `list`: the experiments with their cache status (nothing is written).

use crate::flags::ListArgs;
use anyhow::Result;
use pipeline::catalog::Catalog;
use pipeline::context::Context;
use pipeline::resolved::resolve_set;
use serde_json::json;

pub fn run(ctx: &Context, a: ListArgs) -> Result<i32> {
    list(ctx, &a.profile, a.json)
}

fn peek_cached(ctx: &Context, hash: &str) -> bool {
    pipeline::dry_run::peek(ctx, hash) == store::EntryState::Cached
}

fn list(ctx: &Context, profile: &str, json: bool) -> Result<i32> {
    let catalog = Catalog::load(&ctx.experiments)?;
    let mut rows = vec![];
    for m in &catalog.manifests {
        let r = resolve_set(m, profile, &ctx.overrides)?;
        let cached = r.points.iter().filter(|p| peek_cached(ctx, &p.hash)).count();
        let state = if cached == r.points.len() {
            "cached".to_string()
        } else if cached == 0 {
            "missing".to_string()
        } else {
            format!("partial {cached}/{}", r.points.len())
        };
        rows.push(json!({
            "id": r.experiment.id,
            "paper_figure": r.experiment.paper_figure,
            "title": r.experiment.title,
            "manifest": m.path.display().to_string(),
            "points": r.points.len(),
            "cached": cached,
            "status": state,
            "profiles": m.profiles(),
        }));
    }
    if json {
        crate::commands::print_json(Some("experiments"), &rows)?;
    } else {
        println!("{:<24} {:<6} {:>6}  {:<12} title", "id", "panel", "points", "status");
        for r in &rows {
            println!(
                "{:<24} {:<6} {:>6}  {:<12} {}",
                r["id"].as_str().unwrap_or(""),
                r["paper_figure"].as_str().unwrap_or("-"),
                r["points"],
                r["status"].as_str().unwrap_or(""),
                r["title"].as_str().unwrap_or("")
            );
        }
    }
    Ok(0)
}
