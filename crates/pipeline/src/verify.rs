//! Every cached result against its content digest: a damaged one is moved
//! to the quarantine under its hash's lock (after a second look, since a
//! recompute may have replaced it meanwhile), a format-1 result is adopted
//! only when asked, and the ParaView sidecar of an intact one is rewritten
//! when missing or stale. One [`Verified`] row per result.

use crate::context::Context;
use anyhow::Result;
use serde::Serialize;
use std::path::PathBuf;
use store::Store;

/// What verifying one result found.
#[derive(Clone, Debug, Serialize)]
pub struct Verified {
    pub hash: String,
    pub kind: String,
    pub experiment: String,
    /// `intact`, `adopted`, `legacy`, `damaged`, `gone` or `running`.
    pub state: &'static str,
    pub reason: String,
    pub moved_to: Option<PathBuf>,
}

impl Verified {
    /// Whether this result needs attention: damaged, or format 1 and not
    /// adopted.
    pub fn bad(&self) -> bool {
        matches!(self.state, "damaged" | "legacy")
    }
}

/// Verifies every result of the cache (none when there is no cache),
/// handing each row to `on` as it is reached. With `adopt`, a format-1
/// result is given the digest of its present content.
pub fn verify_all(ctx: &Context, adopt: bool, on: &mut dyn FnMut(&Verified)) -> Result<Vec<Verified>> {
    if !ctx.cache.join("runs").is_dir() {
        return Ok(vec![]);
    }
    let store = Store::open(&ctx.cache)?;
    let mut rows = vec![];
    for h in store.hashes()? {
        let row = verify_one(&store, &h, adopt)?;
        on(&row);
        rows.push(row);
    }
    Ok(rows)
}

fn verify_one(store: &Store, h: &str, adopt: bool) -> Result<Verified> {
    let (kind, experiment) = store
        .open_unverified(h)
        .map(|r| {
            (
                r.attr_str("kind").unwrap_or_default(),
                r.attr_str("experiment_id").unwrap_or_default(),
            )
        })
        .unwrap_or_default();
    let (state, reason, moved_to) = match store.verify(h) {
        store::Verification::Intact => ("intact", String::new(), None),
        store::Verification::Legacy if adopt => match store.adopt(h) {
            Ok(()) => (
                "adopted",
                "format 1: given the digest of its present content".to_string(),
                None,
            ),
            Err(e) => ("legacy", e.to_string(), None),
        },
        store::Verification::Legacy => (
            "legacy",
            "format 1, no digest: `verify --adopt` vouches for it; using it moves it aside".into(),
            None,
        ),
        // Set aside under the hash's lock, after a second look: a
        // recompute may have replaced the file since the first.
        store::Verification::Damaged(r) => match store.set_aside(h)? {
            store::SetAside::Moved { reason, to } => ("damaged", reason, Some(to)),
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
        "intact" | "adopted" => match crate::xdmf::ensure_fields_xdmf(store, h) {
            Ok(Some(what)) if reason.is_empty() => what,
            Ok(Some(what)) => format!("{reason}; {what}"),
            Ok(None) => reason,
            Err(e) => format!("{reason}; its XDMF sidecar could not be written: {e:#}"),
        },
        _ => reason,
    };
    Ok(Verified {
        hash: h.to_string(),
        kind,
        experiment,
        state,
        reason,
        moved_to,
    })
}
