//! Files that appear under their name complete and on disk, or not at all:
//! the workspace's one temporary-then-rename (results, checkpoints, frames,
//! figures, plans, regression data, movies all go through it), so a crash
//! or a full disk at any instant leaves either the old file or the new one
//! and, at worst, a `.partial` that `gc` knows how to clear.
//!
//! The temporary lives beside its target (a rename is atomic only within
//! one filesystem) and is named `.<file name>.<pid>.<nanos>.<k>.partial`:
//! hidden, never mistaken for a result, and naming the file it was for.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// What failed, and on which path.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {source}")]
pub struct Error {
    pub path: PathBuf,
    pub source: std::io::Error,
}

fn at(path: &Path) -> impl FnOnce(std::io::Error) -> Error + '_ {
    move |source| Error {
        path: path.to_path_buf(),
        source,
    }
}

/// A temporary file beside `target`, removed on drop unless committed.
/// Whatever writes it (HDF5, a PNG encoder, ffmpeg) gets its path.
#[derive(Debug)]
pub struct Partial {
    tmp: PathBuf,
    target: PathBuf,
    committed: bool,
}

impl Partial {
    /// Creates the target's directory if needed and names a fresh
    /// temporary beside it (the file itself is the writer's to create).
    pub fn beside(target: &Path) -> Result<Partial, Error> {
        static COUNT: AtomicU64 = AtomicU64::new(0);
        let dir = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&dir).map_err(at(&dir))?;
        let name = target
            .file_name()
            .map_or_else(|| "file".into(), |n| n.to_string_lossy());
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos());
        let k = COUNT.fetch_add(1, Ordering::Relaxed);
        let tmp = dir.join(format!(".{name}.{}.{nanos}.{k}.partial", std::process::id()));
        Ok(Partial {
            tmp,
            target: target.to_path_buf(),
            committed: false,
        })
    }

    /// Where to write.
    pub fn path(&self) -> &Path {
        &self.tmp
    }

    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Flushes the temporary to disk, renames it over the target and
    /// makes the rename durable (a failure of that last step loses nothing
    /// and is ignored: some filesystems cannot sync a directory).
    pub fn commit(mut self) -> Result<PathBuf, Error> {
        std::fs::File::open(&self.tmp)
            .and_then(|f| f.sync_all())
            .map_err(at(&self.tmp))?;
        std::fs::rename(&self.tmp, &self.target).map_err(at(&self.target))?;
        self.committed = true;
        if let Some(dir) = self.target.parent() {
            let _ = std::fs::File::open(dir).and_then(|d| d.sync_all());
        }
        Ok(self.target.clone())
    }
}

impl Drop for Partial {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Writes `bytes` to `target` through a [`Partial`].
pub fn write(target: &Path, bytes: &[u8]) -> Result<(), Error> {
    let p = Partial::beside(target)?;
    let mut f = std::fs::File::create(p.path()).map_err(at(p.path()))?;
    f.write_all(bytes).map_err(at(p.path()))?;
    drop(f);
    p.commit().map(|_| ())
}

/// Copies `from` to `to` through a [`Partial`] (a binary a batch job will
/// run must not be seen half-copied).
pub fn copy(from: &Path, to: &Path) -> Result<(), Error> {
    let p = Partial::beside(to)?;
    std::fs::copy(from, p.path()).map_err(at(from))?;
    p.commit().map(|_| ())
}

/// Why a path may not be read as a file of ours.
fn refused(path: &Path, what: &str) -> Error {
    Error {
        path: path.to_path_buf(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidInput, what.to_string()),
    }
}

/// Whether `path` names a regular file (through symbolic links), without
/// opening it: a FIFO, a device or a directory is an error that says what
/// it is. Opening a FIFO for reading blocks until a writer appears, so
/// nothing of ours opens a path that this has not passed.
pub fn regular_file(path: &Path) -> Result<std::fs::Metadata, Error> {
    let m = std::fs::metadata(path).map_err(at(path))?;
    if m.is_file() {
        return Ok(m);
    }
    Err(refused(
        path,
        &format!("not a regular file (a {})", kind(&m.file_type())),
    ))
}

/// A file type in words, for errors.
pub fn kind(t: &std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if t.is_dir() {
        "directory"
    } else if t.is_fifo() {
        "FIFO"
    } else if t.is_socket() {
        "socket"
    } else if t.is_block_device() || t.is_char_device() {
        "device"
    } else if t.is_symlink() {
        "symbolic link"
    } else {
        "regular file"
    }
}

/// The bytes of the regular file at `path`, at most `cap` of them: a FIFO,
/// a device (`/dev/zero`) or a file larger than `cap` is an error, never a
/// read that blocks or fills memory. The file is opened without blocking
/// and checked on the open descriptor, so a path swapped for a FIFO after
/// a check cannot block either.
pub fn read_capped(path: &Path, cap: u64) -> Result<Vec<u8>, Error> {
    use std::io::Read;
    use std::os::unix::fs::OpenOptionsExt;
    let f = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)
        .map_err(at(path))?;
    let m = f.metadata().map_err(at(path))?;
    if !m.is_file() {
        return Err(refused(
            path,
            &format!("not a regular file (a {})", kind(&m.file_type())),
        ));
    }
    if m.len() > cap {
        return Err(refused(
            path,
            &format!("{} bytes, more than the {cap} expected of it", m.len()),
        ));
    }
    let mut bytes = Vec::with_capacity(m.len() as usize);
    f.take(cap + 1).read_to_end(&mut bytes).map_err(at(path))?;
    if bytes.len() as u64 > cap {
        return Err(refused(
            path,
            &format!("grew beyond the {cap} bytes expected of it while read"),
        ));
    }
    Ok(bytes)
}

/// [`read_capped`] as UTF-8 text.
pub fn read_text_capped(path: &Path, cap: u64) -> Result<String, Error> {
    String::from_utf8(read_capped(path, cap)?).map_err(|e| refused(path, &format!("not UTF-8 text ({e})")))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_fifo_a_device_and_an_oversized_file_are_refused_without_blocking() {
        let d = tempfile::tempdir().unwrap();
        let fifo = d.path().join("plan.json");
        let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
        // SAFETY: mkfifo on a path we own.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        let e = read_capped(&fifo, 1 << 20).unwrap_err();
        assert!(e.source.to_string().contains("FIFO"), "{e}");
        assert!(regular_file(&fifo).is_err());
        let e = read_capped(Path::new("/dev/zero"), 1 << 20).unwrap_err();
        assert!(e.source.to_string().contains("device"), "{e}");
        let big = d.path().join("big");
        std::fs::write(&big, vec![b'x'; 101]).unwrap();
        assert!(read_capped(&big, 100).is_err());
        assert_eq!(read_capped(&big, 101).unwrap().len(), 101);
    }

    #[test]
    fn a_write_replaces_whole_and_leaves_no_temporary() {
        let d = tempfile::tempdir().unwrap();
        let t = d.path().join("sub/a.json");
        write(&t, b"one").unwrap();
        write(&t, b"two").unwrap();
        assert_eq!(std::fs::read(&t).unwrap(), b"two");
        assert_eq!(names(&d.path().join("sub")), ["a.json"]);
    }

    #[test]
    fn an_abandoned_partial_leaves_the_old_file_and_nothing_else() {
        let d = tempfile::tempdir().unwrap();
        let t = d.path().join("r.h5");
        write(&t, b"old").unwrap();
        {
            let p = Partial::beside(&t).unwrap();
            std::fs::write(p.path(), b"half").unwrap();
            assert!(p.path().file_name().unwrap().to_string_lossy().starts_with(".r.h5."));
            assert!(p.path().to_string_lossy().ends_with(".partial"));
        }
        assert_eq!(std::fs::read(&t).unwrap(), b"old");
        assert_eq!(names(d.path()), ["r.h5"]);
    }

    #[test]
    fn temporaries_of_one_target_never_collide() {
        let d = tempfile::tempdir().unwrap();
        let t = d.path().join("x");
        let a = Partial::beside(&t).unwrap();
        let b = Partial::beside(&t).unwrap();
        assert_ne!(a.path(), b.path());
    }

    #[test]
    fn a_failed_commit_names_the_path() {
        let d = tempfile::tempdir().unwrap();
        let p = Partial::beside(&d.path().join("never-written")).unwrap();
        let e = p.commit().unwrap_err();
        assert!(e.to_string().contains(".never-written."), "{e}");
    }
}
