//! The store's one error type, shared by the result files and the hash
//! locks (so neither module imports the other).

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("{path}: HDF5: {source}")]
    Hdf5 { path: PathBuf, source: hdf5::Error },
    #[error("{path}: {message}")]
    Format { path: PathBuf, message: String },
    #[error("{path}: another process is computing this hash (its lock is held)")]
    Busy { path: PathBuf },
    /// The filesystem refused the lock itself (ENOLCK on some network
    /// mounts), which says nothing about other processes.
    #[error(
        "{path}: cannot lock here ({source}); put the cache on a filesystem with flock(2), e.g. `--cache /tmp/cache`"
    )]
    LockUnavailable { path: PathBuf, source: std::io::Error },
    /// A result that failed verification, moved out of the cache.
    #[error("{path}: {reason}; moved aside to {moved_to}")]
    Damaged {
        path: PathBuf,
        reason: String,
        moved_to: PathBuf,
    },
}

impl From<durable::Error> for StoreError {
    fn from(e: durable::Error) -> Self {
        StoreError::Io {
            path: e.path,
            source: e.source,
        }
    }
}
