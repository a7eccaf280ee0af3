//! Garbage collection of the cache: what no manifest under the
//! experiments tree reaches (under any of its profiles; `studies/` and any
//! other sub-directory included) is moved to `<cache>/trash/<time>/`, and
//! `gc --purge` empties the trash. Refuses when the tree holds no manifest
//! or one fails to load — it could not tell what is reachable. Also clears
//! the debris of killed processes: `.partial` files and lock files no
//! process holds, and the work directories of hashes already committed.
//! Never touches a run in progress, `quarantine/`, or anything outside the
//! cache.

use crate::context::Context;
use crate::resolved::resolve;
use anyhow::{bail, Context as _, Result};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use store::{EntryState, Store};

/// Every `*.toml` under `dir`, recursively, sorted, each file once.
/// Directories are told apart by (device, inode), so a symbolic link that
/// loops back (or a second path to one directory) is listed once and the
/// walk ends; a manifest reached by two paths counts once.
fn manifests_under(dir: &Path) -> Result<Vec<PathBuf>> {
    use std::os::unix::fs::MetadataExt;
    let id = |p: &Path| std::fs::metadata(p).map(|m| (m.dev(), m.ino()));
    let mut out = vec![];
    let mut seen_dirs = std::collections::HashSet::new();
    let mut seen_files = std::collections::HashSet::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        if !seen_dirs.insert(id(&d).with_context(|| format!("{}: cannot list", d.display()))?) {
            continue;
        }
        for e in std::fs::read_dir(&d).with_context(|| format!("{}: cannot list", d.display()))? {
            let p = e?.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "toml") && id(&p).map_or(true, |i| seen_files.insert(i)) {
                out.push(p);
            }
        }
    }
    out.sort();
    Ok(out)
}

/// Every hash any manifest under `dir` reaches, under every profile.
fn reachable(dir: &Path) -> Result<(usize, BTreeSet<String>)> {
    let paths = manifests_under(dir)?;
    if paths.is_empty() {
        bail!(
            "gc: no manifest under {}; refusing, since every cached result would look unreachable",
            dir.display()
        );
    }
    let mut hashes = BTreeSet::new();
    for p in &paths {
        let m = spec::load_manifest(p)
            .map_err(|e| anyhow::anyhow!("{e}\ngc: refusing, since what this manifest reaches cannot be known"))?;
        for profile in m.profiles() {
            hashes.extend(resolve(&m, &profile)?.hashes());
        }
    }
    Ok((paths.len(), hashes))
}

/// Bytes under `p`, not following links (a link is its own few bytes:
/// removing it frees nothing of what it points at).
fn size_of(p: &Path) -> u64 {
    let Ok(m) = std::fs::symlink_metadata(p) else { return 0 };
    if m.file_type().is_symlink() {
        0
    } else if m.is_dir() {
        std::fs::read_dir(p)
            .into_iter()
            .flatten()
            .filter_map(|e| e.ok())
            .map(|e| size_of(&e.path()))
            .sum()
    } else {
        m.len()
    }
}

/// The hash a `.partial` name belongs to: `.<hash>.<pid>.<nanos>.partial`
/// (before `crates/durable`) or `.<hash>.<ext>.<pid>.<nanos>.<k>.partial`.
fn partial_hash(name: &str) -> Option<&str> {
    name.strip_prefix('.')?.strip_suffix(".partial")?.split('.').next()
}

/// The pid of the process writing a `.partial`: the first of the trailing
/// numeric components (`<pid>.<nanos>[.<k>]`).
fn partial_pid(name: &str) -> Option<u32> {
    let parts: Vec<&str> = name.strip_suffix(".partial")?.split('.').collect();
    let numeric = parts
        .iter()
        .rev()
        .take_while(|p| !p.is_empty() && p.bytes().all(|b| b.is_ascii_digit()))
        .count();
    (numeric >= 2)
        .then(|| parts[parts.len() - numeric].parse().ok())
        .flatten()
}

/// Whether process `pid` exists on this machine (a writer on another node
/// of a shared cache is not seen; its results are covered by the hash lock).
fn alive(pid: u32) -> bool {
    Path::new("/proc").join(pid.to_string()).exists()
}

struct Plan {
    /// Unreachable entries: the hash and its files.
    unreachable: Vec<(String, Vec<PathBuf>)>,
    /// Debris of killed processes.
    debris: Vec<PathBuf>,
    kept: usize,
}

/// Debris outside `runs/`: a killed drawing's or movie's `.partial` under
/// the figures directory, and a killed `regression-check`'s fresh cache
/// (`$TMPDIR/active-shell-regression-check/<pid>.<random>`), each only
/// when the process that made it is gone. Links are not followed.
fn other_debris(ctx: &Context) -> Vec<PathBuf> {
    let mut out = vec![];
    let mut stack = vec![ctx.figures.clone()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let (p, name) = (e.path(), e.file_name().to_string_lossy().into_owned());
            match e.file_type() {
                Ok(t) if t.is_dir() => stack.push(p),
                Ok(t) if t.is_file() && name.ends_with(".partial") && !partial_pid(&name).is_some_and(alive) => {
                    out.push(p)
                }
                _ => {}
            }
        }
    }
    let scratch = ctx.regression_scratch();
    for e in std::fs::read_dir(&scratch).into_iter().flatten().flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let pid = name.split('.').next().and_then(|p| p.parse::<u32>().ok());
        if e.file_type().is_ok_and(|t| t.is_dir()) && !pid.is_some_and(alive) {
            out.push(e.path());
        }
    }
    out
}

fn plan(store: &Store, reachable: &BTreeSet<String>) -> Result<Plan> {
    let mut unreachable = vec![];
    let mut kept = 0;
    for h in store.entries()? {
        if reachable.contains(&h) {
            kept += usize::from(store.is_cached(&h));
            continue;
        }
        if store.state_of(&h) == EntryState::Running {
            continue;
        }
        let [view, view_xmf] = store.view_paths(&h);
        let files: Vec<PathBuf> = [
            store.path_of(&h),
            store.xdmf_path(&h),
            store.failed_path(&h),
            store.work_dir(&h),
            view,
            view_xmf,
        ]
        .into_iter()
        .filter(|p| p.exists())
        .collect();
        unreachable.push((h, files));
    }
    let runs = store.root().join("runs");
    let mut debris = vec![];
    for e in std::fs::read_dir(&runs).with_context(|| runs.display().to_string())? {
        let p = e?.path();
        let name = p
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        if let Some(h) = partial_hash(&name) {
            // A commit in progress holds the hash's lock; a derived file
            // being written (a ParaView view) has a live writer.
            if !store::lock::held(&store.lock_path(h)) && !partial_pid(&name).is_some_and(alive) {
                debris.push(p);
            }
        } else if let Some(h) = name.strip_prefix('.').and_then(|n| n.strip_suffix(".lock")) {
            if !store::lock::held(&p) && !store.work_dir(h).exists() {
                debris.push(p);
            }
        } else if let Some(h) = name.strip_prefix('.').and_then(|n| n.strip_suffix(".work")) {
            // Left by a kill just after the commit.
            if reachable.contains(h) && store.is_cached(h) && store.state_of(h) != EntryState::Running {
                debris.push(p);
            }
        }
    }
    Ok(Plan {
        unreachable,
        debris,
        kept,
    })
}

fn remove(p: &Path) -> Result<()> {
    if std::fs::symlink_metadata(p).is_ok_and(|m| m.is_dir()) {
        std::fs::remove_dir_all(p)
    } else {
        std::fs::remove_file(p)
    }
    .with_context(|| format!("removing {}", p.display()))
}

/// What `gc` found and did, handed to the caller as it happens.
#[derive(Debug)]
pub enum Event {
    /// No cache at this path: nothing to do.
    NoCache(PathBuf),
    /// A hash no manifest reaches, its files' size, its state and what it is.
    Unreachable {
        hash: String,
        bytes: u64,
        state: &'static str,
        what: String,
    },
    /// A file a killed process left.
    Debris { path: PathBuf, bytes: u64 },
    /// The totals; `moved_to` is where the unreachable went (`None`: a dry
    /// run, or nothing unreachable).
    Summary {
        manifests: usize,
        reachable: usize,
        kept: usize,
        unreachable: usize,
        unreachable_bytes: u64,
        debris: usize,
        debris_bytes: u64,
        dry_run: bool,
        moved_to: Option<PathBuf>,
    },
    /// A hash planned for the trash that a run took since: kept.
    KeptRunning(String),
    /// `purge`: the trash emptied of this many bytes.
    Purged(u64),
    /// The trash holds this many bytes (without `purge`).
    TrashHolds(u64),
}

/// Moves what no manifest reaches to the trash and removes debris (with
/// `dry_run`, only says what it would do); `purge` then empties the trash.
pub fn collect(ctx: &Context, dry_run: bool, purge: bool, on: &mut dyn FnMut(Event)) -> Result<()> {
    let (n_manifests, reachable) = reachable(&ctx.experiments)?;
    if !ctx.cache.join("runs").is_dir() {
        on(Event::NoCache(ctx.cache.clone()));
        return Ok(());
    }
    let store = Store::open(&ctx.cache)?;
    let mut p = plan(&store, &reachable)?;
    p.debris.extend(other_debris(ctx));
    let trash_root = ctx.cache.join("trash");
    let unreachable_bytes: u64 = p.unreachable.iter().flat_map(|(_, f)| f).map(|f| size_of(f)).sum();
    let debris_bytes: u64 = p.debris.iter().map(|f| size_of(f)).sum();
    for (h, files) in &p.unreachable {
        let what = store
            .open_unverified(h)
            .ok()
            .map(|r| {
                format!(
                    "{} of {}",
                    r.attr_str("kind").unwrap_or_default(),
                    r.attr_str("experiment_id").unwrap_or_default()
                )
            })
            .unwrap_or_else(|| "no result file".into());
        on(Event::Unreachable {
            hash: h.clone(),
            bytes: files.iter().map(|f| size_of(f)).sum(),
            state: store.state_of(h).name(),
            what,
        });
    }
    for d in &p.debris {
        on(Event::Debris {
            path: d.clone(),
            bytes: size_of(d),
        });
    }
    let summary = |moved_to| Event::Summary {
        manifests: n_manifests,
        reachable: reachable.len(),
        kept: p.kept,
        unreachable: p.unreachable.len(),
        unreachable_bytes,
        debris: p.debris.len(),
        debris_bytes,
        dry_run,
        moved_to,
    };
    if dry_run {
        on(summary(None));
        return Ok(());
    }
    for d in &p.debris {
        remove(d)?;
    }
    let moved_to = if p.unreachable.is_empty() {
        None
    } else {
        Some(move_to_trash(&store, &trash_root, &p.unreachable, on)?)
    };
    on(summary(moved_to));
    if purge && trash_root.is_dir() {
        let bytes = size_of(&trash_root);
        remove(&trash_root)?;
        on(Event::Purged(bytes));
    } else if trash_root.is_dir() {
        on(Event::TrashHolds(size_of(&trash_root)));
    }
    Ok(())
}

/// Moves the files of unreachable hashes into a new directory of the
/// trash, each hash under its lock: a run that started (or resumed) since
/// the plan keeps its files.
fn move_to_trash(
    store: &Store,
    trash_root: &Path,
    unreachable: &[(String, Vec<PathBuf>)],
    on: &mut dyn FnMut(Event),
) -> Result<PathBuf> {
    let stamp = store::provenance::now_utc().replace(':', "");
    let trash = (0..)
        .map(|k| trash_root.join(format!("{stamp}.{k}")))
        .find(|t| !t.exists())
        .expect("an unused name");
    std::fs::create_dir_all(&trash).with_context(|| trash.display().to_string())?;
    for (h, files) in unreachable {
        let _held = match store.lock(h, false) {
            Ok(l) => l,
            Err(store::StoreError::Busy { .. }) => {
                on(Event::KeptRunning(h.clone()));
                continue;
            }
            Err(e) => return Err(e.into()),
        };
        for f in files {
            let to = trash.join(f.file_name().expect("a file name"));
            std::fs::rename(f, &to).with_context(|| format!("moving {} to {}", f.display(), to.display()))?;
        }
    }
    Ok(trash)
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_partial_name_names_its_hash_and_writer() {
        assert_eq!(super::partial_pid(".abc.123.456.partial"), Some(123));
        assert_eq!(super::partial_pid(".abc.view.h5.77.456.0.partial"), Some(77));
        assert_eq!(super::partial_pid(".abc.h5.partial"), None);
        assert!(super::alive(std::process::id()));
        assert_eq!(super::partial_hash(".abc.123.456.partial"), Some("abc"));
        assert_eq!(super::partial_hash("abc.h5"), None);
    }
}
