//! `verify`: every cached result against its content digest; damaged ones are moved to the quarantine.

use crate::context::Context;
use crate::flags::VerifyArgs;
use anyhow::Result;
use serde_json::json;
use store::Store;

pub fn run(ctx: &Context, a: VerifyArgs) -> Result<i32> {
    verify(ctx, a.adopt, a.json)
}

/// `cargo xtask verify`: every result against its digest. Exit 1 if any is damaged, or is a format-1 result not adopted.
fn verify(ctx: &Context, adopt: bool, json_out: bool) -> Result<i32> {
    if !ctx.cache.join("runs").is_dir() {
        ctx.say(format!("{}: no cache", ctx.cache.display()));
        return Ok(0);
    }
    let store = Store::open(&ctx.cache)?;
    let mut rows = vec![];
    let mut bad = 0;
    for h in store.hashes()? {
        let (kind, id) = store
            .open_unverified(&h)
            .map(|r| {
                (
                    r.attr_str("kind").unwrap_or_default(),
                    r.attr_str("experiment_id").unwrap_or_default(),
                )
            })
            .unwrap_or_default();
        let (state, reason, moved_to) = match store.verify(&h) {
            store::Verification::Intact => ("intact", String::new(), None),
            store::Verification::Legacy if adopt => match store.adopt(&h) {
                Ok(()) => (
                    "adopted",
                    "format 1: given the digest of its present content".to_string(),
                    None,
                ),
                Err(e) => {
                    bad += 1;
                    ("legacy", e.to_string(), None)
                }
            },
            store::Verification::Legacy => {
                bad += 1;
                (
                    "legacy",
                    "format 1, no digest: `verify --adopt` vouches for it; using it moves it aside".into(),
                    None,
                )
            }
            // Set aside under the hash's lock, after a second look: a
            // recompute may have replaced the file since the first.
            store::Verification::Damaged(r) => match store.set_aside(&h)? {
                store::SetAside::Moved { reason, to } => {
                    bad += 1;
                    ("damaged", reason, Some(to))
                }
                store::SetAside::Intact => (
                    "intact",
                    format!("replaced by an intact result while checked ({r})"),
                    None,
                ),
                store::SetAside::Gone => ("gone", format!("removed while checked ({r})"), None),
                store::SetAside::Busy => (
                    "running",
                    format!("{r}; a process is recomputing it (its lock is held), so it is left to that run"),
                    None,
                ),
            },
        };
        // The ParaView sidecar is derived from the result: rewritten when
        // missing or not what the intact result gives.
        let reason = match state {
            "intact" | "adopted" => match crate::xdmf::ensure_fields_xdmf(&store, &h) {
                Ok(Some(what)) if reason.is_empty() => what,
                Ok(Some(what)) => format!("{reason}; {what}"),
                Ok(None) => reason,
                Err(e) => format!("{reason}; its XDMF sidecar could not be written: {e:#}"),
            },
            _ => reason,
        };
        if !json_out {
            println!(
                "{state:<8} {h} {kind:<22} {id}{}{}",
                if reason.is_empty() {
                    String::new()
                } else {
                    format!(": {reason}")
                },
                moved_to
                    .as_ref()
                    .map_or(String::new(), |p| format!(" → {}", p.display()))
            );
        }
        rows.push(
            json!({"hash": h, "kind": kind, "experiment": id, "state": state, "reason": reason, "moved_to": moved_to}),
        );
    }
    if json_out {
        crate::commands::print_json(Some("results"), &rows)?;
    }
    ctx.say(format!("verify: {} results, {bad} not intact", rows.len()));
    Ok(i32::from(bad > 0))
}
