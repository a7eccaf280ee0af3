//! One lock file per content hash: whoever computes a
//! hash holds `<root>/runs/.<hash>.lock` (`flock`, exclusive) from before
//! it checks the cache until the result is committed, so two processes
//! asked for the same hash never both compute it — the second waits, then
//! finds it cached.
//!
//! It is the only lock of a run: the run's work directory is used only by
//! the holder of its hash's lock, which is also how `status` tells a
//! running entry from an interrupted one.
//!
//! The file is removed by its holder before the lock is released. A waiter
//! that then gets the lock holds it on a file no longer linked under the
//! name, so after locking it compares the name's inode with its file's and
//! starts over if they differ: whoever holds the lock on the file the name
//! points at holds the hash.

use crate::error::StoreError;
use std::fs::File;
use std::os::unix::fs::{MetadataExt, OpenOptionsExt};
use std::os::unix::io::AsRawFd;
use std::path::{Path, PathBuf};

/// The held lock of one hash; released (and its file removed) on drop.
#[derive(Debug)]
pub struct HashLock {
    path: PathBuf,
    file: Option<File>,
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> StoreError + '_ {
    move |source| StoreError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Takes the lock at `path`: waits for it when `wait`, else fails with
/// [`StoreError::Busy`] while another process holds it. [`held`] probes by
/// taking the lock for an instant, so a refusal is retried for 200 ms
/// before it counts as "held".
pub fn lock(path: &Path, wait: bool) -> Result<HashLock, StoreError> {
    let mut tries = 0;
    loop {
        // Never through a link planted under the lock's name.
        let file = std::fs::OpenOptions::new()
            .custom_flags(libc::O_NOFOLLOW)
            .create(true)
            .truncate(false)
            .write(true)
            .open(path)
            .map_err(io(path))?;
        let mode = if wait {
            libc::LOCK_EX
        } else {
            libc::LOCK_EX | libc::LOCK_NB
        };
        if let Err(source) = flock(&file, mode) {
            if source.kind() == std::io::ErrorKind::WouldBlock && tries < 10 {
                tries += 1;
                std::thread::sleep(std::time::Duration::from_millis(20));
                continue;
            }
            return Err(if source.kind() == std::io::ErrorKind::WouldBlock {
                StoreError::Busy {
                    path: path.to_path_buf(),
                }
            } else if source.kind() == std::io::ErrorKind::Interrupted {
                // A signal while waiting: the caller stops (and says why).
                StoreError::Io {
                    path: path.to_path_buf(),
                    source,
                }
            } else {
                // ENOLCK on some network filesystems: not "held elsewhere".
                StoreError::LockUnavailable {
                    path: path.to_path_buf(),
                    source,
                }
            });
        }
        let ours = file.metadata().map_err(io(path))?.ino();
        match std::fs::metadata(path) {
            Ok(m) if m.ino() == ours => {
                return Ok(HashLock {
                    path: path.to_path_buf(),
                    file: Some(file),
                })
            }
            // Removed (or replaced) by the holder we waited for: again.
            _ => continue,
        }
    }
}

/// Whether a process holds the lock at `path` now. A filesystem without
/// locks (ENOLCK) says no: nobody can hold one there, and the next taker
/// gets [`StoreError::LockUnavailable`].
pub fn held(path: &Path) -> bool {
    let Ok(f) = File::open(path) else { return false };
    // Released when `f` closes.
    matches!(flock(&f, libc::LOCK_EX | libc::LOCK_NB), Err(e) if e.kind() == std::io::ErrorKind::WouldBlock)
}

/// The workspace's one `flock(2)` call. Files opened by Rust are
/// close-on-exec, so a lock taken here never leaks into a child process.
fn flock(file: &File, mode: i32) -> std::io::Result<()> {
    // SAFETY: flock on a descriptor owned by `file`, alive for the call.
    if unsafe { libc::flock(file.as_raw_fd(), mode) } == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

impl Drop for HashLock {
    fn drop(&mut self) {
        // Unlink while still holding, then release by closing.
        let _ = std::fs::remove_file(&self.path);
        drop(self.file.take());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_taker_waits_and_a_busy_one_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join(".h.lock");
        let first = lock(&p, false).unwrap();
        assert!(held(&p));
        assert!(matches!(lock(&p, false), Err(StoreError::Busy { .. })));
        let p2 = p.clone();
        let waiter = std::thread::spawn(move || {
            let t0 = std::time::Instant::now();
            let l = lock(&p2, true).unwrap();
            (t0.elapsed(), l)
        });
        std::thread::sleep(std::time::Duration::from_millis(200));
        drop(first);
        let (waited, second) = waiter.join().unwrap();
        assert!(waited >= std::time::Duration::from_millis(150), "{waited:?}");
        // The waiter holds the file the name points at.
        assert!(p.exists() && held(&p));
        drop(second);
        assert!(!p.exists() && !held(&p));
    }

    /// A lock held for an instant (as `held` probes it) is not "busy".
    #[test]
    fn a_lock_held_for_an_instant_is_taken_not_refused() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join(".h.lock");
        let probe = lock(&p, false).unwrap();
        let releaser = std::thread::spawn(move || {
            std::thread::sleep(std::time::Duration::from_millis(50));
            drop(probe);
        });
        std::thread::sleep(std::time::Duration::from_millis(10));
        assert!(lock(&p, false).is_ok(), "refused while held for 50 ms");
        releaser.join().unwrap();
    }
}
