//! `gc`: move what no manifest reaches to the trash (see [`pipeline::gc`]),
//! each thing found printed as it is found.

use crate::flags::GcArgs;
use anyhow::Result;
use pipeline::context::Context;
use pipeline::gc::Event;

pub fn run(ctx: &Context, a: GcArgs) -> Result<i32> {
    pipeline::gc::collect(ctx, a.dry_run, a.purge, &mut print)?;
    Ok(0)
}

fn print(e: Event) {
    match e {
        Event::NoCache(p) => println!("gc: no cache at {}", p.display()),
        Event::Unreachable {
            hash,
            bytes,
            state,
            what,
        } => println!("unreachable {hash} {bytes:>12} bytes  {state} ({what})"),
        Event::Debris { path, bytes } => println!("debris      {} {bytes:>12} bytes", path.display()),
        Event::KeptRunning(h) => println!("kept        {h}: a run took it since"),
        Event::Summary {
            manifests,
            reachable,
            kept,
            unreachable,
            unreachable_bytes,
            debris,
            debris_bytes,
            dry_run,
            moved_to,
        } => {
            let summary = format!(
                "{manifests} manifests reach {reachable} hashes; {kept} cached results kept; {unreachable} unreachable ({unreachable_bytes} bytes); {debris} debris files ({debris_bytes} bytes)"
            );
            match (dry_run, moved_to) {
                (true, _) => println!("gc: {summary}; dry run: nothing moved or removed"),
                (false, None) => println!("gc: {summary}"),
                (false, Some(t)) => println!("gc: {summary}; unreachable moved to {}", t.display()),
            }
        }
        Event::Purged(bytes) => println!("gc --purge: trash emptied ({bytes} bytes)"),
        Event::TrashHolds(bytes) => println!("gc: the trash holds {bytes} bytes; `gc --purge` empties it"),
    }
}
