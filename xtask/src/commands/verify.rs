//! `verify`: every cached result against its content digest
//! ([`pipeline::verify`]); damaged ones are moved to the quarantine. Exit 1
//! if any is damaged, or is a format-1 result not adopted.

use crate::flags::VerifyArgs;
use anyhow::Result;
use pipeline::context::Context;

pub fn run(ctx: &Context, a: VerifyArgs) -> Result<i32> {
    if !ctx.cache.join("runs").is_dir() {
        ctx.say(format!("{}: no cache", ctx.cache.display()));
        return Ok(0);
    }
    let rows = pipeline::verify::verify_all(ctx, a.adopt, &mut |v| {
        if !a.json {
            let reason = if v.reason.is_empty() {
                String::new()
            } else {
                format!(": {}", v.reason)
            };
            let moved = v
                .moved_to
                .as_ref()
                .map_or(String::new(), |p| format!(" → {}", p.display()));
            println!(
                "{:<8} {} {:<22} {}{reason}{moved}",
                v.state, v.hash, v.kind, v.experiment
            );
        }
    })?;
    if a.json {
        crate::commands::print_json(Some("results"), &rows)?;
    }
    let bad = rows.iter().filter(|v| v.bad()).count();
    ctx.say(format!("verify: {} results, {bad} not intact", rows.len()));
    Ok(i32::from(bad > 0))
}
