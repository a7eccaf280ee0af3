//! Result files: `<root>/runs/<hash>.h5`, written under a hidden temporary
//! name in the same directory and renamed into place only after they are
//! complete and flushed, so no partial file ever carries a final name and an
//! interrupted write leaves the cache as it was.

use crate::digest::{content_digest, DIGEST_ATTR};
use crate::error::StoreError;
use crate::Provenance;
use hdf5::types::VarLenUnicode;
use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::{Arc, Mutex};

/// Layout version of result files. Not part of the hash: the numbers
/// inside do not change with it, and readers take every version.
///
/// - 1: named datasets and attributes, counts and flags stored as `f64`.
/// - 2: the content digest, Fletcher-32 on chunked datasets.
/// - 3: self-describing: `long_name` and `units` on
///   every dataset, dimension scales, counts as integers, flags as HDF5
///   booleans; the `results` crate writes and reads each kind.
/// - 4: the director's long waves (`/modes`).
/// - 5: every group holds its own coordinates (`/fields/{time,z,s}`,
///   `/lines/{time,z,s}`, `/modes/time`) in place of the root `/time` and
///   `/grid`, so that a netCDF reader opens each group on its own.
pub const FORMAT_VERSION: u64 = 5;

/// What checking a result against its digest found.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Verification {
    Intact,
    /// Written before results carried a digest (format 1): nothing to check
    /// it against.
    Legacy,
    Damaged(String),
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> StoreError + '_ {
    move |source| StoreError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn h5(path: &Path) -> impl FnOnce(hdf5::Error) -> StoreError + '_ {
    move |source| StoreError::Hdf5 {
        path: path.to_path_buf(),
        source,
    }
}

/// The dataset or group at `object` (`"/"` is the root group), where
/// attributes live.
fn location(file: &hdf5::File, path: &Path, object: &str) -> Result<hdf5::Location, StoreError> {
    let p = object.trim_matches('/');
    if p.is_empty() {
        return Ok((***file).clone());
    }
    if let Ok(d) = file.dataset(p) {
        return Ok((**d).clone());
    }
    Ok((*file.group(p).map_err(h5(path))?).clone())
}

/// How [`open_h5`] opens a file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum H5Mode {
    Read,
    ReadWrite,
    Create,
}

/// The one way every result file is opened (the store, the tools, the
/// tests: HDF5 refuses a second open of a file under another access list).
///
/// *Strong close degree*: closing (or dropping) a file closes every object
/// in it. Under HDF5's default (weak) degree a file whose last object
/// outlives it stays open in the library, which identifies files by inode:
/// a deleted file's inode reused by a new file would then be served from
/// the stale entry.
///
/// *HDF5's own file locking off*: HDF5 takes `flock` on the open file
/// description, which every child process forked while the file is open
/// shares, so a `git` or `ffmpeg` started from another thread keeps a
/// closed file locked until it exits and the next open of a good result
/// fails ("unable to lock file, errno = 11") and looks damaged. The store
/// does not rely on that lock: writers are serialised by the per-hash lock
/// ([`crate::lock`]), a result appears only by rename when complete, and
/// the one in-place change ([`Store::adopt`]) takes the hash lock.
///
/// *Regular files only*: a path to read is checked first (a FIFO would
/// block HDF5's open until a writer came, a device would be read without
/// end).
pub fn open_h5(path: &Path, mode: H5Mode) -> hdf5::Result<hdf5::File> {
    if mode != H5Mode::Create {
        durable::regular_file(path).map_err(|e| hdf5::Error::from(e.to_string().as_str()))?;
    }
    let mut b = hdf5::File::with_options();
    b.with_fapl(|p| p.fclose_degree(hdf5::file::FileCloseDegree::Strong).file_locking(false));
    match mode {
        H5Mode::Read => b.open(path),
        H5Mode::ReadWrite => b.open_rw(path),
        H5Mode::Create => b.create(path),
    }
}

/// Where a result stands in the store.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EntryState {
    Cached,
    /// A process holds the hash's lock and works in its work directory.
    Running,
    /// A work directory without a live process: the next attempt resumes it.
    Interrupted,
    /// The last attempt failed (`<hash>.failed.h5`).
    Failed,
    Missing,
}

impl EntryState {
    pub fn name(self) -> &'static str {
        match self {
            EntryState::Cached => "cached",
            EntryState::Running => "running",
            EntryState::Interrupted => "interrupted",
            EntryState::Failed => "failed",
            EntryState::Missing => "missing",
        }
    }
}

/// What [`Store::set_aside`] did with a result found not intact.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SetAside {
    /// Still not intact under the hash's lock: moved to the quarantine.
    Moved { reason: String, to: PathBuf },
    /// Replaced meanwhile by an intact result (a recompute committed it).
    Intact,
    /// Gone meanwhile (another process set it aside).
    Gone,
    /// A process holds the hash's lock: it is recomputing it, and its
    /// commit will replace the file; left alone.
    Busy,
}

/// Refuses a symbolic link where the cache keeps its own files: the
/// store writes, renames and removes only what is inside it, and a
/// planted link would carry those writes (a lock, a work directory, the
/// quarantine, an adopted digest) to wherever it points.
pub(crate) fn refuse_symlink(path: &Path) -> Result<(), StoreError> {
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => Err(StoreError::Format {
            path: path.to_path_buf(),
            message: "is a symbolic link inside the cache; refused (the cache follows no links: remove it)".into(),
        }),
        _ => Ok(()),
    }
}

/// Refuses `out` as an output path of a command when it lies inside the
/// cache at `root`: the cache holds only what the store writes (a
/// `fixture` or `movie --out` aimed at `runs/<hash>.h5` replaced a good
/// result). Links are resolved: the nearest existing ancestor of `out` is
/// canonicalised and compared with the canonical root.
pub fn refuse_inside(root: &Path, out: &Path) -> Result<(), StoreError> {
    let Ok(root_c) = std::fs::canonicalize(root) else {
        return Ok(());
    };
    let abs = if out.is_absolute() {
        out.to_path_buf()
    } else {
        std::env::current_dir().map_err(io(out))?.join(out)
    };
    let mut probe = abs.as_path();
    let mut rest = vec![];
    let canon = loop {
        if let Ok(c) = std::fs::canonicalize(probe) {
            break c;
        }
        match (probe.parent(), probe.file_name()) {
            (Some(p), Some(n)) => {
                rest.push(n.to_os_string());
                probe = p;
            }
            _ => return Ok(()),
        }
    };
    let full = rest.iter().rev().fold(canon, |p, n| p.join(n));
    if full.starts_with(&root_c) {
        return Err(StoreError::Format {
            path: out.to_path_buf(),
            message: format!(
                "inside the cache {}; the cache holds only what the store writes: choose an output path outside it",
                root.display()
            ),
        });
    }
    Ok(())
}

/// A cache directory.
#[derive(Clone, Debug)]
pub struct Store {
    root: PathBuf,
    /// Results verified by this process: each is checked once per run of
    /// the tool, however often it is read.
    verified: Arc<Mutex<HashSet<String>>>,
}

fn is_hash(s: &str) -> bool {
    s.len() == 64 && s.bytes().all(|b| b.is_ascii_hexdigit() && !b.is_ascii_uppercase())
}

impl Store {
    pub fn open(root: &Path) -> Result<Store, StoreError> {
        let runs = root.join("runs");
        // The root may be a link (a cache on another disk); what is inside may not.
        for d in ["runs", "quarantine", "trash", "plans", "slurm"] {
            refuse_symlink(&root.join(d))?;
        }
        std::fs::create_dir_all(&runs).map_err(io(&runs))?;
        Ok(Store {
            root: root.to_path_buf(),
            verified: Arc::default(),
        })
    }

    pub fn root(&self) -> &Path {
        &self.root
    }

    pub fn path_of(&self, hash: &str) -> PathBuf {
        self.root.join("runs").join(format!("{hash}.h5"))
    }

    /// A result is cached when its file exists, opens, and says it is this
    /// hash; anything else (say, a file copied in by hand) is recomputed.
    pub fn is_cached(&self, hash: &str) -> bool {
        let path = self.path_of(hash);
        std::fs::symlink_metadata(&path).is_ok_and(|m| m.file_type().is_file())
            && ResultReader::open(&path)
                .and_then(|r| r.attr_str("hash"))
                .is_ok_and(|h| h == hash)
    }

    pub fn begin(&self, hash: &str) -> Result<PendingResult, StoreError> {
        self.begin_as(hash, self.path_of(hash))
    }

    /// The lock file of a hash ([`crate::lock`]).
    pub fn lock_path(&self, hash: &str) -> PathBuf {
        self.root.join("runs").join(format!(".{hash}.lock"))
    }

    /// Takes the hash's lock; with `wait`, blocks while another process
    /// holds it, else fails with [`StoreError::Busy`].
    pub fn lock(&self, hash: &str, wait: bool) -> Result<crate::lock::HashLock, StoreError> {
        refuse_symlink(&self.lock_path(hash))?;
        crate::lock::lock(&self.lock_path(hash), wait)
    }

    /// Recomputes a result's content digest and compares it with the one it
    /// carries. Reads the whole file: use [`Store::usable`] on the way to
    /// using a result, which checks each once per process.
    pub fn verify(&self, hash: &str) -> Verification {
        let path = self.path_of(hash);
        if let Err(e) = refuse_symlink(&path) {
            return Verification::Damaged(e.to_string());
        }
        verify_file(&path, Some(hash))
    }

    /// Where damaged results go: `<root>/quarantine/`, never deleted by the tool.
    pub(crate) fn quarantine_dir(&self) -> PathBuf {
        self.root.join("quarantine")
    }

    /// Moves a result (and its sidecar) out of the cache, under a name that
    /// says when; returns where it went.
    pub fn quarantine(&self, hash: &str) -> Result<PathBuf, StoreError> {
        let dir = self.quarantine_dir();
        refuse_symlink(&dir)?;
        std::fs::create_dir_all(&dir).map_err(io(&dir))?;
        // Seconds say when; a counter keeps two quarantines in one second apart.
        let stamp = crate::provenance::now_utc().replace(':', "");
        let to = (0..)
            .map(|k| dir.join(format!("{hash}.{stamp}.{k}.h5")))
            .find(|p| !p.exists())
            .expect("an unused name");
        let from = self.path_of(hash);
        std::fs::rename(&from, &to).map_err(io(&from))?;
        let x = self.xdmf_path(hash);
        if x.exists() {
            let _ = std::fs::rename(&x, to.with_extension("xmf"));
        }
        // A view derived from the damaged content goes with it.
        let [view, view_xmf] = self.view_paths(hash);
        for (p, ext) in [(view, "view.h5"), (view_xmf, "view.xmf")] {
            if p.exists() {
                let _ = std::fs::rename(&p, to.with_extension(ext));
            }
        }
        self.verified.lock().expect("no panics while held").remove(hash);
        Ok(to)
    }

    /// Whether a cached result may be used: present and intact (checked
    /// once per process). A damaged or unverifiable one is moved aside and
    /// the error says why and where; the caller recomputes it.
    pub fn usable(&self, hash: &str) -> Result<bool, StoreError> {
        self.usable_with(hash, None)
    }

    /// [`Store::usable`] for the holder of the hash's lock (a run that
    /// found the result present after waiting for the lock).
    pub fn usable_locked(&self, hash: &str, held: &crate::lock::HashLock) -> Result<bool, StoreError> {
        self.usable_with(hash, Some(held))
    }

    /// The one path of both: present, verified once per process, and if
    /// not intact set aside (taking the lock unless `held`).
    fn usable_with(&self, hash: &str, held: Option<&crate::lock::HashLock>) -> Result<bool, StoreError> {
        if !self.is_cached(hash) {
            return Ok(false);
        }
        if self.verified.lock().expect("no panics while held").contains(hash) {
            return Ok(true);
        }
        let s = match held {
            Some(h) => self.set_aside_locked(hash, h)?,
            // The first look without the lock: an intact result (the usual
            // case) never waits on a lock file.
            None if self.verify(hash) == Verification::Intact => {
                self.mark_verified(hash);
                return Ok(true);
            }
            None => self.set_aside(hash)?,
        };
        self.served(s, hash)
    }

    fn mark_verified(&self, hash: &str) {
        self.verified
            .lock()
            .expect("no panics while held")
            .insert(hash.to_string());
    }

    fn served(&self, s: SetAside, hash: &str) -> Result<bool, StoreError> {
        match s {
            SetAside::Intact => Ok(true),
            SetAside::Gone | SetAside::Busy => Ok(false),
            SetAside::Moved { reason, to } => Err(StoreError::Damaged {
                path: self.path_of(hash),
                reason,
                moved_to: to,
            }),
        }
    }

    /// Moves a result that failed [`Store::verify`] to the quarantine —
    /// under the hash's lock and after verifying it again there, so that a
    /// result a recompute committed since the first look is never the one
    /// moved (a `verify` racing a recompute lost good results). While
    /// another process holds the lock the file is left to it.
    pub fn set_aside(&self, hash: &str) -> Result<SetAside, StoreError> {
        match self.lock(hash, false) {
            Ok(held) => self.set_aside_locked(hash, &held),
            Err(StoreError::Busy { .. }) => Ok(SetAside::Busy),
            Err(e) => Err(e),
        }
    }

    /// [`Store::set_aside`] for the holder of the hash's lock.
    pub(crate) fn set_aside_locked(&self, hash: &str, _held: &crate::lock::HashLock) -> Result<SetAside, StoreError> {
        if std::fs::symlink_metadata(self.path_of(hash)).is_err() {
            return Ok(SetAside::Gone);
        }
        let reason = match self.verify(hash) {
            Verification::Intact => {
                self.mark_verified(hash);
                return Ok(SetAside::Intact);
            }
            Verification::Legacy => {
                "written without a content digest (format 1; `cargo xtask verify --adopt` vouches for such files)"
                    .to_string()
            }
            Verification::Damaged(r) => r,
        };
        let to = self.quarantine(hash)?;
        Ok(SetAside::Moved { reason, to })
    }

    /// Gives a format-1 result (no digest) the digest of its present
    /// content: the user vouches for it. Refuses a file that does not open
    /// or does not say it is this hash.
    pub fn adopt(&self, hash: &str) -> Result<(), StoreError> {
        let path = self.path_of(hash);
        // Never a digest written through a link into a file elsewhere.
        refuse_symlink(&path)?;
        // Under the hash's lock: no run commits this hash meanwhile.
        let _held = self.lock(hash, true)?;
        if self.verify(hash) != Verification::Legacy {
            return Err(StoreError::Format {
                path,
                message: "not a format-1 result that opens and names its hash".into(),
            });
        }
        let file = open_h5(&path, H5Mode::ReadWrite).map_err(h5(&path))?;
        let digest = content_digest(&file).map_err(|message| StoreError::Format {
            path: path.clone(),
            message,
        })?;
        write_str_attr(&file, &path, DIGEST_ATTR, &digest)?;
        file.close().map_err(h5(&path))?;
        std::fs::File::open(&path).and_then(|f| f.sync_all()).map_err(io(&path))
    }

    pub fn state_of(&self, hash: &str) -> EntryState {
        if self.is_cached(hash) {
            EntryState::Cached
        } else if self.work_dir(hash).is_dir() {
            if crate::lock::held(&self.lock_path(hash)) {
                EntryState::Running
            } else {
                EntryState::Interrupted
            }
        } else if self.failed_path(hash).is_file() {
            EntryState::Failed
        } else {
            EntryState::Missing
        }
    }

    /// Every hash with anything in the store (results, failures, work).
    pub fn entries(&self) -> Result<Vec<String>, StoreError> {
        let runs = self.root.join("runs");
        let mut out = std::collections::BTreeSet::new();
        for entry in std::fs::read_dir(&runs).map_err(io(&runs))? {
            let name = entry.map_err(io(&runs))?.file_name().to_string_lossy().to_string();
            let stem = name
                .strip_suffix(".failed.h5")
                .or_else(|| name.strip_suffix(".view.h5"))
                .or_else(|| name.strip_suffix(".view.xmf"))
                .or_else(|| name.strip_suffix(".h5"))
                .or_else(|| name.strip_suffix(".xmf"))
                .or_else(|| name.strip_prefix('.').and_then(|n| n.strip_suffix(".work")));
            if let Some(h) = stem.filter(|h| is_hash(h)) {
                out.insert(h.to_string());
            }
        }
        Ok(out.into_iter().collect())
    }

    /// Where a run of this hash keeps its checkpoints while in progress.
    pub fn work_dir(&self, hash: &str) -> PathBuf {
        self.root.join("runs").join(format!(".{hash}.work"))
    }

    /// The record of a failed attempt: never a cache hit.
    pub fn failed_path(&self, hash: &str) -> PathBuf {
        self.root.join("runs").join(format!("{hash}.failed.h5"))
    }

    /// The XDMF sidecar of a result with fields.
    pub fn xdmf_path(&self, hash: &str) -> PathBuf {
        self.root.join("runs").join(format!("{hash}.xmf"))
    }

    /// The ParaView view of a simulation (`cargo xtask paraview`): its data
    /// and its XDMF, derived from the result on demand.
    pub fn view_paths(&self, hash: &str) -> [PathBuf; 2] {
        let runs = self.root.join("runs");
        [
            runs.join(format!("{hash}.view.h5")),
            runs.join(format!("{hash}.view.xmf")),
        ]
    }

    pub fn begin_failed(&self, hash: &str) -> Result<PendingResult, StoreError> {
        self.begin_as(hash, self.failed_path(hash))
    }

    fn begin_as(&self, hash: &str, final_path: PathBuf) -> Result<PendingResult, StoreError> {
        assert!(is_hash(hash), "not a content hash: {hash:?}");
        PendingResult::at(&final_path)
    }

    /// A cached result, verified against its digest first (once per
    /// process, [`Store::usable`]): a damaged one is moved aside and the
    /// error says so.
    pub fn open_result(&self, hash: &str) -> Result<ResultReader, StoreError> {
        if !self.usable(hash)? {
            return Err(StoreError::Format {
                path: self.path_of(hash),
                message: "not in the cache".into(),
            });
        }
        ResultReader::open(&self.path_of(hash))
    }

    /// A result without verification (the writer's own, just committed).
    pub fn open_unverified(&self, hash: &str) -> Result<ResultReader, StoreError> {
        ResultReader::open(&self.path_of(hash))
    }

    /// Hashes of every complete result in the store, sorted.
    pub fn hashes(&self) -> Result<Vec<String>, StoreError> {
        let runs = self.root.join("runs");
        let mut out = Vec::new();
        for entry in std::fs::read_dir(&runs).map_err(io(&runs))? {
            let name = entry.map_err(io(&runs))?.file_name().to_string_lossy().to_string();
            if let Some(h) = name.strip_suffix(".h5") {
                if is_hash(h) {
                    out.push(h.to_string());
                }
            }
        }
        out.sort();
        Ok(out)
    }

    pub fn remove(&self, hash: &str) -> Result<(), StoreError> {
        let p = self.path_of(hash);
        std::fs::remove_file(&p).map_err(io(&p))
    }
}

/// Checks the result file at `path` against the content digest it
/// carries (and, given `hash`, that it names that hash): what serving a
/// result from the cache checks, for a file anywhere (`fixture` checks its
/// input, so a damaged result never leaves with a fresh digest).
pub fn verify_file(path: &Path, hash: Option<&str>) -> Verification {
    let file = match open_h5(path, H5Mode::Read) {
        Ok(f) => f,
        Err(e) => return Verification::Damaged(format!("does not open: {e}")),
    };
    let attr = |name: &str| -> Option<String> {
        file.attr(name)
            .ok()?
            .read_scalar::<VarLenUnicode>()
            .ok()
            .map(|v| v.as_str().to_string())
    };
    match (attr("hash"), hash) {
        (Some(h), Some(want)) if h != want => return Verification::Damaged(format!("says it is {h}")),
        (Some(_), _) => {}
        (None, _) => return Verification::Damaged("has no hash attribute".into()),
    }
    // A failed attempt's record (`<hash>.failed.h5`) names its hash and
    // carries a digest too, but it is never a result.
    if file.attr("error").is_ok() {
        return Verification::Damaged("is the record of a failed attempt (it carries `error`), not a result".into());
    }
    let Some(stored) = attr(DIGEST_ATTR) else {
        return Verification::Legacy;
    };
    match content_digest(&file) {
        Ok(d) if d == stored => Verification::Intact,
        Ok(_) => Verification::Damaged("content differs from its digest".into()),
        Err(e) => Verification::Damaged(format!("unreadable: {e}")),
    }
}

/// A result being written. Dropped without [`PendingResult::commit`], its
/// temporary file is deleted.
pub struct PendingResult {
    // Fields drop in order: the file is closed before its temporary is removed.
    file: Option<hdf5::File>,
    tmp: durable::Partial,
}

impl PendingResult {
    /// A result file outside any store (test fixtures, exports), written
    /// beside `path` and renamed to it on commit.
    pub fn standalone(path: &Path) -> Result<PendingResult, StoreError> {
        PendingResult::at(path)
    }

    fn at(final_path: &Path) -> Result<PendingResult, StoreError> {
        let tmp = durable::Partial::beside(final_path)?;
        let file = open_h5(tmp.path(), H5Mode::Create).map_err(h5(tmp.path()))?;
        Ok(PendingResult { file: Some(file), tmp })
    }

    pub fn writer(&self) -> ResultWriter<'_> {
        ResultWriter {
            file: self.file.as_ref().expect("open until commit"),
            path: self.tmp.path(),
        }
    }

    /// Writes the provenance, then the content digest of everything
    /// written (read back through HDF5), closes, flushes to disk, and
    /// renames into place.
    pub fn commit(mut self, prov: &Provenance) -> Result<PathBuf, StoreError> {
        {
            let w = self.writer();
            prov.write(&w)?;
            w.attr_u64("/", "format_version", FORMAT_VERSION)?;
        }
        {
            let file = self.file.as_ref().expect("open until commit");
            let tmp = self.tmp.path();
            file.flush().map_err(h5(tmp))?;
            let digest = content_digest(file).map_err(|message| StoreError::Format {
                path: tmp.to_path_buf(),
                message,
            })?;
            write_str_attr(file, tmp, DIGEST_ATTR, &digest)?;
        }
        if let Some(f) = self.file.take() {
            f.close().map_err(h5(self.tmp.path()))?;
        }
        Ok(self.tmp.commit()?)
    }
}

fn write_str_attr(file: &hdf5::File, path: &Path, name: &str, value: &str) -> Result<(), StoreError> {
    let v = VarLenUnicode::from_str(value).map_err(|e| StoreError::Format {
        path: path.to_path_buf(),
        message: format!("attribute {name}: {e}"),
    })?;
    let a = file
        .new_attr::<VarLenUnicode>()
        .shape(())
        .create(name)
        .map_err(h5(path))?;
    a.write_scalar(&v).map_err(h5(path))
}

/// Writes datasets (`"group/name"` paths; groups are created) and attributes.
pub struct ResultWriter<'a> {
    file: &'a hdf5::File,
    path: &'a Path,
}

impl ResultWriter<'_> {
    fn parent_group(&self, dataset_path: &str) -> Result<(hdf5::Group, String), StoreError> {
        let mut group: hdf5::Group = (**self.file).clone();
        let parts: Vec<&str> = dataset_path.trim_matches('/').split('/').collect();
        let (name, dirs) = parts.split_last().expect("non-empty dataset path");
        for d in dirs {
            group = if group.link_exists(d) {
                group.group(d)
            } else {
                group.create_group(d)
            }
            .map_err(h5(self.path))?;
        }
        Ok((group, name.to_string()))
    }

    fn object(&self, path: &str) -> Result<hdf5::Location, StoreError> {
        location(self.file, self.path, path)
    }

    /// A 1-D `f64` dataset.
    pub fn array_1d(&self, path: &str, data: &[f64]) -> Result<(), StoreError> {
        self.array_nd(path, &[data.len()], data)
    }

    /// An n-D row-major dataset (`f64` in results; `f32` where a copy may be
    /// lossy, e.g. test fixtures: readers convert); large ones are chunked,
    /// shuffled and deflated (shuffle must precede deflate in the filter
    /// pipeline).
    /// A 1-D flag dataset (HDF5 booleans).
    pub fn array_bool(&self, path: &str, data: &[bool]) -> Result<(), StoreError> {
        self.array_nd(path, &[data.len()], data)
    }

    pub fn array_nd<T: hdf5::H5Type>(&self, path: &str, shape: &[usize], data: &[T]) -> Result<(), StoreError> {
        assert_eq!(
            shape.iter().product::<usize>(),
            data.len(),
            "{path}: shape does not match data"
        );
        let (group, name) = self.parent_group(path)?;
        let view = ndarray::ArrayViewD::from_shape(shape, data).expect("checked shape");
        let builder = group.new_dataset_builder();
        let ds = if data.len() >= 4096 {
            let mut chunk = shape.to_vec();
            chunk[0] = chunk[0].min(64.max(4096 / shape[1..].iter().product::<usize>().max(1)));
            builder
                .with_data(&view)
                .chunk(chunk)
                .shuffle()
                .deflate(4)
                .fletcher32()
                .create(name.as_str())
        } else {
            builder.with_data(&view).create(name.as_str())
        };
        ds.map_err(h5(self.path))?;
        Ok(())
    }

    /// A `[frames, rows, cols]` dataset written one frame at a time, chunked
    /// by frame and compressed (shuffle, then deflate).
    pub fn frames(&self, path: &str, frames: usize, rows: usize, cols: usize) -> Result<FrameWriter, StoreError> {
        let (group, name) = self.parent_group(path)?;
        let ds = group
            .new_dataset::<f64>()
            .chunk((1, rows, cols))
            .shuffle()
            .deflate(4)
            .fletcher32()
            .shape((frames, rows, cols))
            .create(name.as_str())
            .map_err(h5(self.path))?;
        Ok(FrameWriter {
            ds,
            rows,
            cols,
            path: self.path.to_path_buf(),
        })
    }

    pub fn attr_str(&self, object: &str, name: &str, value: &str) -> Result<(), StoreError> {
        let v = VarLenUnicode::from_str(value).map_err(|e| StoreError::Format {
            path: self.path.to_path_buf(),
            message: format!("attribute {name}: {e}"),
        })?;
        let obj = self.object(object)?;
        let a = obj
            .new_attr::<VarLenUnicode>()
            .shape(())
            .create(name)
            .map_err(h5(self.path))?;
        a.write_scalar(&v).map_err(h5(self.path))
    }

    pub fn attr_f64(&self, object: &str, name: &str, value: f64) -> Result<(), StoreError> {
        self.attr(object, name, value)
    }

    /// A count or an index.
    pub fn attr_u64(&self, object: &str, name: &str, value: u64) -> Result<(), StoreError> {
        self.attr(object, name, value)
    }

    /// A signed integer (a mode number).
    pub(crate) fn attr_i64(&self, object: &str, name: &str, value: i64) -> Result<(), StoreError> {
        self.attr(object, name, value)
    }

    /// A flag (HDF5's boolean: an 8-bit enum `FALSE`/`TRUE`, numpy's `bool`).
    pub fn attr_bool(&self, object: &str, name: &str, value: bool) -> Result<(), StoreError> {
        self.attr(object, name, value)
    }

    fn attr<T: hdf5::H5Type>(&self, object: &str, name: &str, value: T) -> Result<(), StoreError> {
        let obj = self.object(object)?;
        let a = obj.new_attr::<T>().shape(()).create(name).map_err(h5(self.path))?;
        a.write_scalar(&value).map_err(h5(self.path))
    }

    /// A dataset's `long_name` and `units` (CF names, which xarray and
    /// Panoply show).
    pub fn describe(&self, path: &str, long_name: &str, units: &str) -> Result<(), StoreError> {
        self.attr_str(path, "long_name", long_name)?;
        self.attr_str(path, "units", units)
    }

    fn dataset(&self, path: &str) -> Result<hdf5::Dataset, StoreError> {
        self.file.dataset(path.trim_matches('/')).map_err(h5(self.path))
    }

    /// Makes the 1-D dataset at `path` a dimension scale named `name`.
    pub fn set_scale(&self, path: &str, name: &str) -> Result<(), StoreError> {
        crate::scales::set_scale(&self.dataset(path)?, name).map_err(|message| self.format(path, message))
    }

    /// Attaches the scale at `scale` to dimension `dim` of `path`.
    pub fn attach_scale(&self, path: &str, dim: usize, scale: &str) -> Result<(), StoreError> {
        crate::scales::attach(&self.dataset(path)?, &self.dataset(scale)?, dim)
            .map_err(|message| self.format(path, message))
    }

    fn format(&self, path: &str, message: String) -> StoreError {
        StoreError::Format {
            path: self.path.to_path_buf(),
            message: format!("{path}: {message}"),
        }
    }
}

/// Writes frames of a 3-D dataset (see [`ResultWriter::frames`]).
pub struct FrameWriter {
    ds: hdf5::Dataset,
    rows: usize,
    cols: usize,
    path: PathBuf,
}

impl FrameWriter {
    pub fn write(&self, k: usize, data: &[f64]) -> Result<(), StoreError> {
        let view =
            ndarray::ArrayView3::from_shape((1, self.rows, self.cols), data).expect("frame of the dataset's shape");
        self.ds
            .write_slice(&view, ndarray::s![k..k + 1, .., ..])
            .map_err(h5(&self.path))
    }
}

/// Reads a complete result file.
pub struct ResultReader {
    file: hdf5::File,
    path: PathBuf,
}

impl ResultReader {
    pub fn open(path: &Path) -> Result<ResultReader, StoreError> {
        let file = open_h5(path, H5Mode::Read).map_err(h5(path))?;
        Ok(ResultReader {
            file,
            path: path.to_path_buf(),
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// A dataset of any rank, flattened row-major, with its shape.
    pub fn array(&self, path: &str) -> Result<(Vec<usize>, Vec<f64>), StoreError> {
        let ds = self.file.dataset(path.trim_matches('/')).map_err(h5(&self.path))?;
        let shape = ds.shape();
        let data = ds.read_raw::<f64>().map_err(h5(&self.path))?;
        Ok((shape, data))
    }

    /// Frame `k` of a `[frames, rows, cols]` dataset, row-major.
    pub fn frame(&self, path: &str, k: usize) -> Result<Vec<f64>, StoreError> {
        let ds = self.file.dataset(path.trim_matches('/')).map_err(h5(&self.path))?;
        let a: ndarray::Array3<f64> = ds.read_slice(ndarray::s![k..k + 1, .., ..]).map_err(h5(&self.path))?;
        Ok(a.iter().copied().collect())
    }

    pub fn array_1d(&self, path: &str) -> Result<Vec<f64>, StoreError> {
        let (shape, data) = self.array(path)?;
        if shape.len() != 1 {
            return Err(StoreError::Format {
                path: self.path.clone(),
                message: format!("{path}: expected 1-D, found shape {shape:?}"),
            });
        }
        Ok(data)
    }

    fn location(&self, object: &str) -> Result<hdf5::Location, StoreError> {
        location(&self.file, &self.path, object)
    }

    pub(crate) fn attr_str_at(&self, object: &str, name: &str) -> Result<String, StoreError> {
        let a = self.location(object)?.attr(name).map_err(h5(&self.path))?;
        let v: VarLenUnicode = a.read_scalar().map_err(h5(&self.path))?;
        Ok(v.as_str().to_string())
    }

    pub(crate) fn attr_f64_at(&self, object: &str, name: &str) -> Result<f64, StoreError> {
        let a = self.location(object)?.attr(name).map_err(h5(&self.path))?;
        a.read_scalar().map_err(h5(&self.path))
    }

    /// A string attribute of the root group.
    pub fn attr_str(&self, name: &str) -> Result<String, StoreError> {
        self.attr_str_at("/", name)
    }

    /// A numeric attribute of the root group.
    pub fn attr_f64(&self, name: &str) -> Result<f64, StoreError> {
        self.attr_f64_at("/", name)
    }

    fn format(&self, message: String) -> StoreError {
        StoreError::Format {
            path: self.path.clone(),
            message,
        }
    }

    /// Whether a dataset (or group) exists at `path`.
    pub fn has_dataset(&self, path: &str) -> bool {
        self.file.link_exists(path.trim_matches('/'))
    }

    pub fn has_attr(&self, object: &str, name: &str) -> bool {
        self.location(object).is_ok_and(|l| l.attr(name).is_ok())
    }

    /// A count: an integer attribute, or (formats 1 and 2) an `f64` that
    /// holds a non-negative integer.
    pub(crate) fn attr_u64_at(&self, object: &str, name: &str) -> Result<u64, StoreError> {
        use hdf5::types::TypeDescriptor as T;
        let a = self.location(object)?.attr(name).map_err(h5(&self.path))?;
        let td = a.dtype().and_then(|d| d.to_descriptor()).map_err(h5(&self.path))?;
        match td {
            T::Unsigned(_) => a.read_scalar::<u64>().map_err(h5(&self.path)),
            T::Integer(_) => {
                let v = a.read_scalar::<i64>().map_err(h5(&self.path))?;
                u64::try_from(v).map_err(|_| self.format(format!("{object}@{name}: {v} is not a count")))
            }
            T::Float(_) => {
                let v = a.read_scalar::<f64>().map_err(h5(&self.path))?;
                if v >= 0.0 && v.fract() == 0.0 && v < 2f64.powi(53) {
                    Ok(v as u64)
                } else {
                    Err(self.format(format!("{object}@{name}: {v} is not a count")))
                }
            }
            other => Err(self.format(format!("{object}@{name}: {other:?} where a count was expected"))),
        }
    }

    pub fn attr_u64(&self, name: &str) -> Result<u64, StoreError> {
        self.attr_u64_at("/", name)
    }

    /// A signed integer of the root group: an integer attribute, or
    /// (formats 1 and 2) an integral `f64`.
    pub(crate) fn attr_i64(&self, name: &str) -> Result<i64, StoreError> {
        use hdf5::types::TypeDescriptor as T;
        let a = self.location("/")?.attr(name).map_err(h5(&self.path))?;
        let td = a.dtype().and_then(|d| d.to_descriptor()).map_err(h5(&self.path))?;
        match td {
            T::Integer(_) | T::Unsigned(_) => a.read_scalar::<i64>().map_err(h5(&self.path)),
            T::Float(_) => {
                let v = a.read_scalar::<f64>().map_err(h5(&self.path))?;
                if v.fract() == 0.0 && v.abs() < 2f64.powi(53) {
                    Ok(v as i64)
                } else {
                    Err(self.format(format!("@{name}: {v} is not an integer")))
                }
            }
            other => Err(self.format(format!("@{name}: {other:?} where an integer was expected"))),
        }
    }

    /// A flag: an HDF5 boolean, or (formats 1 and 2) the string
    /// `"true"`/`"false"`.
    pub fn attr_bool(&self, name: &str) -> Result<bool, StoreError> {
        use hdf5::types::TypeDescriptor as T;
        let a = self.location("/")?.attr(name).map_err(h5(&self.path))?;
        let td = a.dtype().and_then(|d| d.to_descriptor()).map_err(h5(&self.path))?;
        match td {
            T::Boolean => a.read_scalar::<bool>().map_err(h5(&self.path)),
            T::VarLenUnicode => match self.attr_str(name)?.as_str() {
                "true" => Ok(true),
                "false" => Ok(false),
                other => Err(self.format(format!("@{name}: {other:?} is not a flag"))),
            },
            other => Err(self.format(format!("@{name}: {other:?} where a flag was expected"))),
        }
    }

    /// The file's layout version: 1 for files that do not say.
    pub fn format_version(&self) -> Result<u64, StoreError> {
        if self.has_attr("/", "format_version") {
            self.attr_u64("format_version")
        } else {
            Ok(1)
        }
    }

    /// A 1-D flag dataset: HDF5 booleans, or (formats 1 and 2) `f64` 0/1.
    pub fn array_bool(&self, path: &str) -> Result<Vec<bool>, StoreError> {
        use hdf5::types::TypeDescriptor as T;
        let ds = self.file.dataset(path.trim_matches('/')).map_err(h5(&self.path))?;
        let td = ds.dtype().and_then(|d| d.to_descriptor()).map_err(h5(&self.path))?;
        match td {
            T::Boolean => ds.read_raw::<bool>().map_err(h5(&self.path)),
            T::Float(_) => ds
                .read_raw::<f64>()
                .map_err(h5(&self.path))?
                .into_iter()
                .map(|v| match v {
                    0.0 => Ok(false),
                    1.0 => Ok(true),
                    _ => Err(self.format(format!("{path}: {v} is not a flag"))),
                })
                .collect(),
            other => Err(self.format(format!("{path}: {other:?} where flags were expected"))),
        }
    }

    /// The scales attached to each dimension of a dataset.
    pub fn scales_of(&self, path: &str) -> Result<Vec<Vec<String>>, StoreError> {
        let ds = self.file.dataset(path.trim_matches('/')).map_err(h5(&self.path))?;
        crate::scales::attached(&ds).map_err(|m| self.format(format!("{path}: {m}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{BuildInfo, Provenance};

    fn prov(hash: &str) -> Provenance {
        Provenance {
            hash: hash.into(),
            kind: "test".into(),
            numerics_version: 1,
            resolved_spec: "{}".into(),
            experiment_id: "t".into(),
            profile: "quick".into(),
            manifest_path: "m.toml".into(),
            manifest_text: "[experiment]\nid = \"t\"\n".into(),
            overrides: String::new(),
            threads: 2,
            wall_time_s: 0.5,
            created_utc: crate::provenance::now_utc(),
            build: BuildInfo::collect(Path::new(".")),
        }
    }

    #[test]
    fn round_trip_and_atomic_commit() {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(dir.path()).unwrap();
        let hash = crate::content_hash(&serde_json::json!({"x": 1}));
        assert!(!store.is_cached(&hash));
        let pending = store.begin(&hash).unwrap();
        let big: Vec<f64> = (0..10_000).map(|i| i as f64 * 0.5).collect();
        pending.writer().array_nd("maps/sigma", &[100, 100], &big).unwrap();
        pending.writer().array_1d("psi", &[1.0, 2.0]).unwrap();
        pending.writer().attr_f64("psi", "unit_is_rad", 1.0).unwrap();
        // Nothing under the final name before commit.
        assert!(!store.path_of(&hash).exists());
        assert!(store.hashes().unwrap().is_empty());
        let path = pending.commit(&prov(&hash)).unwrap();
        assert_eq!(path, store.path_of(&hash));
        assert!(store.is_cached(&hash));
        let r = store.open_result(&hash).unwrap();
        let (shape, data) = r.array("maps/sigma").unwrap();
        assert_eq!(shape, vec![100, 100]);
        assert_eq!(data, big);
        assert_eq!(r.array_1d("psi").unwrap(), vec![1.0, 2.0]);
        assert_eq!(r.attr_f64_at("psi", "unit_is_rad").unwrap(), 1.0);
        assert_eq!(r.attr_str("profile").unwrap(), "quick");
        assert_eq!(r.attr_f64("threads").unwrap(), 2.0);
        assert_eq!(store.hashes().unwrap(), vec![hash.clone()]);
        // Only the final file is left: the temporary name is gone.
        assert_eq!(std::fs::read_dir(dir.path().join("runs")).unwrap().count(), 1);
    }

    /// A committed result with a chunked (compressed) dataset and attributes.
    fn committed(store: &Store, tag: &str) -> String {
        let hash = crate::content_hash(&serde_json::json!({ "verify": tag }));
        let pending = store.begin(&hash).unwrap();
        let big: Vec<f64> = (0..20_000).map(|i| (i as f64 * 0.37).sin()).collect();
        pending.writer().array_nd("fields/w", &[200, 100], &big).unwrap();
        pending.writer().array_1d("series/w_rms", &[1.0, 2.0, 3.0]).unwrap();
        pending.writer().attr_f64("/", "steps", 42.0).unwrap();
        pending.commit(&prov(&hash)).unwrap();
        hash
    }

    #[test]
    fn a_committed_result_verifies_and_any_change_is_caught() {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(dir.path()).unwrap();
        let hash = committed(&store, "changes");
        assert_eq!(store.verify(&hash), Verification::Intact);
        let path = store.path_of(&hash);
        let rw = || open_h5(&path, H5Mode::ReadWrite).unwrap();
        // A changed value of a small (contiguous) dataset.
        {
            let f = rw();
            f.dataset("series/w_rms").unwrap().write_raw(&[1.0, 2.5, 3.0]).unwrap();
        }
        assert!(matches!(store.verify(&hash), Verification::Damaged(r) if r.contains("differs")));
        // Back, then a changed attribute.
        {
            let f = rw();
            f.dataset("series/w_rms").unwrap().write_raw(&[1.0, 2.0, 3.0]).unwrap();
        }
        assert_eq!(store.verify(&hash), Verification::Intact);
        {
            let f = rw();
            f.attr("steps").unwrap().write_scalar(&43.0).unwrap();
        }
        assert!(matches!(store.verify(&hash), Verification::Damaged(_)));
        {
            let f = rw();
            f.attr("steps").unwrap().write_scalar(&42.0).unwrap();
            f.unlink("series/w_rms").unwrap();
        }
        assert!(matches!(store.verify(&hash), Verification::Damaged(r) if r.contains("differs")));
    }

    #[test]
    fn a_result_replaced_or_locked_while_checked_is_not_set_aside() {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(dir.path()).unwrap();
        let hash = committed(&store, "race");
        let good = std::fs::read(store.path_of(&hash)).unwrap();
        let damage = || {
            let f = open_h5(&store.path_of(&hash), H5Mode::ReadWrite).unwrap();
            f.dataset("series/w_rms").unwrap().write_raw(&[1.0, 2.5, 3.0]).unwrap();
        };
        damage();
        assert!(matches!(store.verify(&hash), Verification::Damaged(_)));
        // A recompute commits an intact result between the first look and
        // the move: the second look, under the lock, keeps it.
        std::fs::write(store.path_of(&hash), &good).unwrap();
        assert_eq!(store.set_aside(&hash).unwrap(), SetAside::Intact);
        assert_eq!(std::fs::read(store.path_of(&hash)).unwrap(), good);
        // A process holds the hash (a recompute in progress): left to it.
        damage();
        let held = crate::lock::lock(&store.lock_path(&hash), false).unwrap();
        let other = Store::open(dir.path()).unwrap();
        assert_eq!(other.set_aside(&hash).unwrap(), SetAside::Busy);
        assert!(store.path_of(&hash).exists());
        // Its holder sets it aside.
        assert!(matches!(
            store.set_aside_locked(&hash, &held).unwrap(),
            SetAside::Moved { .. }
        ));
        assert!(!store.path_of(&hash).exists());
    }

    #[test]
    fn a_failed_record_under_a_result_name_and_a_link_are_not_intact() {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(dir.path()).unwrap();
        let hash = committed(&store, "failed");
        let f = open_h5(&store.path_of(&hash), H5Mode::ReadWrite).unwrap();
        write_str_attr(&f, &store.path_of(&hash), "error", "blow-up").unwrap();
        drop(f);
        assert!(matches!(store.verify(&hash), Verification::Damaged(r) if r.contains("failed attempt")));
        let other = committed(&store, "linked");
        let elsewhere = dir.path().join("elsewhere.h5");
        std::fs::rename(store.path_of(&other), &elsewhere).unwrap();
        std::os::unix::fs::symlink(&elsewhere, store.path_of(&other)).unwrap();
        assert!(!store.is_cached(&other));
        assert!(matches!(store.verify(&other), Verification::Damaged(r) if r.contains("symbolic link")));
        assert!(store.adopt(&other).is_err());
    }

    #[test]
    fn a_flipped_byte_in_a_compressed_chunk_fails_its_fletcher32_check() {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(dir.path()).unwrap();
        let hash = committed(&store, "chunk");
        let path = store.path_of(&hash);
        // The chunks are the bulk of the file: flip a byte in the middle.
        let mut bytes = std::fs::read(&path).unwrap();
        let k = bytes.len() / 2;
        bytes[k] ^= 0x01;
        std::fs::write(&path, bytes).unwrap();
        match store.verify(&hash) {
            Verification::Damaged(r) => assert!(r.contains("unreadable") || r.contains("differs"), "{r}"),
            v => panic!("{v:?}"),
        }
        // On the way to use, it is moved aside, not deleted.
        let e = store.usable(&hash).unwrap_err();
        let StoreError::Damaged { moved_to, .. } = e else {
            panic!("{e}")
        };
        assert!(moved_to.starts_with(store.quarantine_dir()) && moved_to.is_file());
        assert!(!store.is_cached(&hash));
    }

    #[test]
    fn a_result_without_a_digest_is_legacy_until_adopted() {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(dir.path()).unwrap();
        let hash = committed(&store, "legacy");
        {
            let f = open_h5(&store.path_of(&hash), H5Mode::ReadWrite).unwrap();
            f.delete_attr(crate::digest::DIGEST_ATTR).unwrap();
        }
        assert_eq!(store.verify(&hash), Verification::Legacy);
        store.adopt(&hash).unwrap();
        assert_eq!(store.verify(&hash), Verification::Intact);
        assert!(store.usable(&hash).unwrap());
        // An intact result is not adopted again.
        assert!(store.adopt(&hash).is_err());
    }

    /// A child process started while a result is open read-write (from
    /// another thread, as `git` for provenance or `ffmpeg` for a movie)
    /// shares the open file; had HDF5 locked it, the lock would outlive
    /// the close until the child exits and the good result would not open.
    #[test]
    fn a_child_process_started_while_a_result_is_open_does_not_lock_it() {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(dir.path()).unwrap();
        let hash = committed(&store, "child");
        let file = open_h5(&store.path_of(&hash), H5Mode::ReadWrite).unwrap();
        let mut child = std::process::Command::new("sleep").arg("5").spawn().unwrap();
        file.close().unwrap();
        let seen = store.verify(&hash);
        child.kill().unwrap();
        child.wait().unwrap();
        assert_eq!(seen, Verification::Intact);
    }

    /// The hash's lock is the run's only lock: held with a work directory
    /// the entry is running, released it is interrupted.
    #[test]
    fn a_work_directory_is_running_while_its_hash_lock_is_held() {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(dir.path()).unwrap();
        let hash = crate::content_hash(&serde_json::json!({"state": 1}));
        assert_eq!(store.state_of(&hash), EntryState::Missing);
        std::fs::create_dir_all(store.work_dir(&hash)).unwrap();
        let held = store.lock(&hash, false).unwrap();
        assert_eq!(store.state_of(&hash), EntryState::Running);
        drop(held);
        assert_eq!(store.state_of(&hash), EntryState::Interrupted);
    }

    #[test]
    fn abandoned_write_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(dir.path()).unwrap();
        let hash = crate::content_hash(&serde_json::json!({"y": 2}));
        {
            let pending = store.begin(&hash).unwrap();
            pending.writer().array_1d("a", &[1.0]).unwrap();
        }
        assert_eq!(std::fs::read_dir(dir.path().join("runs")).unwrap().count(), 0);
        assert!(!store.is_cached(&hash));
    }

    #[test]
    fn a_file_under_a_wrong_name_is_not_a_cache_hit() {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(dir.path()).unwrap();
        let (h1, h2) = (
            crate::content_hash(&serde_json::json!(1)),
            crate::content_hash(&serde_json::json!(2)),
        );
        let p = store.begin(&h1).unwrap();
        p.writer().array_1d("a", &[1.0]).unwrap();
        p.commit(&prov(&h1)).unwrap();
        std::fs::copy(store.path_of(&h1), store.path_of(&h2)).unwrap();
        assert!(!store.is_cached(&h2));
        std::fs::write(store.path_of(&h1), b"not hdf5").unwrap();
        assert!(!store.is_cached(&h1));
    }
}
