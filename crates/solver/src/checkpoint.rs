//! The work directory of a run in progress, laid out so that a process
//! killed at any instant (SIGKILL, power loss) can be resumed and finish
//! bit-identical to an uninterrupted run:
//!
//! ```text
//! <work>/lock                 flock(2)-held while a process works here
//! <work>/checkpoint.bin       step, counts, state; replaced atomically (temp + rename)
//! <work>/frames/NNNNNN.bin    one saved frame each, written atomically
//! <work>/series.bin           fixed-size rows, appended; truncated on resume
//! ```
//!
//! The checkpoint records how many frames and series rows existed when it
//! was taken; anything beyond is discarded on resume and recomputed (with
//! the same bits). Every file ends with a SHA-256 of its contents, so a torn
//! write is detected rather than trusted.

use model::{Field, Fields, Grid};
use sha2::{Digest, Sha256};
use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

const MAGIC: &[u8; 8] = b"ASHCKPT4";
const FRAME_MAGIC: &[u8; 8] = b"ASHFRAM1";
/// Scalar series columns: time, free energy, dissipation, ⟨w⟩, rms w, ψ̄,
/// ⟨Tr Q²⟩, the step in use (the dt history of adaptive runs), the
/// deformation orientation φ̄ and anisotropy of ∇w's structure tensor, and
/// the order of the mean nematic tensor `√2·|⟨Q⟩|` (1 for a uniform director,
/// small for domains), and the director uniformity `|⟨Q⟩|/⟨|Q|⟩` (issue 10).
/// Each row is followed by `model::diagnostics::LINES` (`nz` or `ns` values
/// each), the kymograph lines.
pub const SERIES_COLUMNS: [&str; 12] = [
    "time",
    "free_energy",
    "dissipation",
    "w_mean",
    "w_rms",
    "psi_mean",
    "trq2_mean",
    "dt",
    "phi_w",
    "w_anisotropy",
    "mean_order",
    "uniformity",
];
/// One series row: the scalars, then the axial lines.
#[derive(Clone, Debug, PartialEq)]
pub struct SeriesRow {
    pub scalars: [f64; SERIES_COLUMNS.len()],
    pub lines: Vec<f64>,
}

/// Bytes of one stored row on `grid`.
fn row_bytes(grid: Grid) -> u64 {
    8 * (SERIES_COLUMNS.len() + model::diagnostics::lines_len(grid)) as u64
}

#[derive(Debug, thiserror::Error)]
pub enum WorkError {
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("{path}: {message}")]
    Corrupt { path: PathBuf, message: String },
    #[error("{path}: another process is computing this run (lock held)")]
    Busy { path: PathBuf },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> WorkError + '_ {
    move |source| WorkError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// A locked work directory.
pub struct WorkDir {
    pub path: PathBuf,
    _lock: File,
}

/// Where a run stands, besides its state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Position {
    /// Accepted steps.
    pub step: u64,
    pub frames: u64,
    pub series_rows: u64,
    /// Rejected attempts (adaptive runs).
    pub rejected: u64,
    pub time: f64,
    /// The step the next attempt will try.
    pub dt: f64,
}

/// What a valid checkpoint holds.
pub struct Checkpoint {
    pub at: Position,
    pub state: Fields,
}

fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), WorkError> {
    let tmp = path.with_extension("tmp");
    {
        let mut f = File::create(&tmp).map_err(io(&tmp))?;
        f.write_all(bytes).map_err(io(&tmp))?;
        f.sync_all().map_err(io(&tmp))?;
    }
    std::fs::rename(&tmp, path).map_err(io(path))
}

fn sealed(mut body: Vec<u8>) -> Vec<u8> {
    let digest = Sha256::digest(&body);
    body.extend_from_slice(&digest);
    body
}

fn unseal(path: &Path, bytes: &[u8]) -> Result<Vec<u8>, WorkError> {
    if bytes.len() < 32 {
        return Err(WorkError::Corrupt {
            path: path.to_path_buf(),
            message: "truncated".into(),
        });
    }
    let (body, digest) = bytes.split_at(bytes.len() - 32);
    if Sha256::digest(body).as_slice() != digest {
        return Err(WorkError::Corrupt {
            path: path.to_path_buf(),
            message: "checksum mismatch".into(),
        });
    }
    Ok(body.to_vec())
}

fn push_fields(out: &mut Vec<u8>, f: &Fields) {
    for fl in Field::ALL {
        for x in f.get(fl) {
            out.extend_from_slice(&x.to_le_bytes());
        }
    }
}

fn read_fields(bytes: &[u8], grid: Grid) -> Fields {
    let mut f = Fields::zeros(grid);
    let n = grid.len();
    for (k, fl) in Field::ALL.into_iter().enumerate() {
        let dst = f.get_mut(fl);
        for (idx, x) in dst.iter_mut().enumerate() {
            let at = 8 * (k * n + idx);
            *x = f64::from_le_bytes(bytes[at..at + 8].try_into().expect("8 bytes"));
        }
    }
    f
}

impl WorkDir {
    /// Creates (or reopens) and locks a work directory.
    pub fn open(path: &Path) -> Result<WorkDir, WorkError> {
        std::fs::create_dir_all(path.join("frames")).map_err(io(path))?;
        let lock_path = path.join("lock");
        let lock = OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&lock_path)
            .map_err(io(&lock_path))?;
        use std::os::unix::io::AsRawFd;
        // SAFETY: flock on a file descriptor we own.
        if unsafe { libc::flock(lock.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) } != 0 {
            return Err(WorkError::Busy {
                path: path.to_path_buf(),
            });
        }
        Ok(WorkDir {
            path: path.to_path_buf(),
            _lock: lock,
        })
    }

    fn checkpoint_path(&self) -> PathBuf {
        self.path.join("checkpoint.bin")
    }

    pub fn frame_path(&self, k: u64) -> PathBuf {
        self.path.join("frames").join(format!("{k:06}.bin"))
    }

    fn series_path(&self) -> PathBuf {
        self.path.join("series.bin")
    }

    /// The last checkpoint, if there is a valid one for this grid and run.
    pub fn load_checkpoint(&self, grid: Grid, run_key: &str) -> Result<Option<Checkpoint>, WorkError> {
        let p = self.checkpoint_path();
        let bytes = match std::fs::read(&p) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(io(&p)(e)),
        };
        let body = unseal(&p, &bytes)?;
        let key = run_key.as_bytes();
        let header = 8 + 8 + key.len() + 6 * 8;
        if body.len() != header + 40 * grid.len() || &body[..8] != MAGIC || &body[16..16 + key.len()] != key {
            return Err(WorkError::Corrupt {
                path: p,
                message: "checkpoint of another run or grid".into(),
            });
        }
        let num = |at: usize| u64::from_le_bytes(body[at..at + 8].try_into().expect("8 bytes"));
        let base = 16 + key.len();
        let at = Position {
            step: num(base),
            frames: num(base + 8),
            series_rows: num(base + 16),
            rejected: num(base + 24),
            time: f64::from_bits(num(base + 32)),
            dt: f64::from_bits(num(base + 40)),
        };
        Ok(Some(Checkpoint {
            at,
            state: read_fields(&body[header..], grid),
        }))
    }

    /// Writes a checkpoint after making the series durable up to `at.series_rows`.
    pub fn save_checkpoint(&self, run_key: &str, at: &Position, state: &Fields) -> Result<(), WorkError> {
        let sp = self.series_path();
        if let Ok(f) = File::open(&sp) {
            f.sync_all().map_err(io(&sp))?;
        }
        let mut b = Vec::with_capacity(80 + run_key.len() + 40 * state.grid.len());
        b.extend_from_slice(MAGIC);
        b.extend_from_slice(&(run_key.len() as u64).to_le_bytes());
        b.extend_from_slice(run_key.as_bytes());
        for x in [
            at.step,
            at.frames,
            at.series_rows,
            at.rejected,
            at.time.to_bits(),
            at.dt.to_bits(),
        ] {
            b.extend_from_slice(&x.to_le_bytes());
        }
        push_fields(&mut b, state);
        write_atomic(&self.checkpoint_path(), &sealed(b))
    }

    pub fn write_frame(&self, k: u64, time: f64, state: &Fields) -> Result<(), WorkError> {
        let mut b = Vec::with_capacity(24 + 40 * state.grid.len());
        b.extend_from_slice(FRAME_MAGIC);
        b.extend_from_slice(&time.to_le_bytes());
        push_fields(&mut b, state);
        write_atomic(&self.frame_path(k), &sealed(b))
    }

    /// `(time, fields)` of frame `k`.
    pub fn read_frame(&self, k: u64, grid: Grid) -> Result<(f64, Fields), WorkError> {
        let p = self.frame_path(k);
        let body = unseal(&p, &std::fs::read(&p).map_err(io(&p))?)?;
        if body.len() != 16 + 40 * grid.len() || &body[..8] != FRAME_MAGIC {
            return Err(WorkError::Corrupt {
                path: p,
                message: "not a frame of this grid".into(),
            });
        }
        let t = f64::from_le_bytes(body[8..16].try_into().expect("8 bytes"));
        Ok((t, read_fields(&body[16..], grid)))
    }

    /// Appends one row in a single write (a torn row lies beyond the
    /// checkpoint's count and is cut off on resume).
    pub fn append_series(&self, row: &SeriesRow) -> Result<(), WorkError> {
        let p = self.series_path();
        let mut f = OpenOptions::new().create(true).append(true).open(&p).map_err(io(&p))?;
        let mut b = Vec::with_capacity(8 * (row.scalars.len() + row.lines.len()));
        for x in row.scalars.iter().chain(&row.lines) {
            b.extend_from_slice(&x.to_le_bytes());
        }
        f.write_all(&b).map_err(io(&p))
    }

    /// The rows of a run on `grid`.
    pub fn read_series(&self, grid: Grid) -> Result<Vec<SeriesRow>, WorkError> {
        let p = self.series_path();
        let mut bytes = vec![];
        if let Ok(mut f) = File::open(&p) {
            f.read_to_end(&mut bytes).map_err(io(&p))?;
        }
        let num = |c: &[u8], k: usize| f64::from_le_bytes(c[8 * k..8 * k + 8].try_into().expect("8 bytes"));
        let width = (row_bytes(grid) / 8) as usize;
        Ok(bytes
            .chunks_exact(8 * width)
            .map(|c| SeriesRow {
                scalars: std::array::from_fn(|k| num(c, k)),
                lines: (SERIES_COLUMNS.len()..width).map(|k| num(c, k)).collect(),
            })
            .collect())
    }

    /// Drops everything written after the checkpoint's counts.
    pub fn rewind(&self, frames: u64, series_rows: u64, grid: Grid) -> Result<(), WorkError> {
        self.truncate(frames, series_rows, series_rows * row_bytes(grid))
    }

    fn truncate(&self, frames: u64, series_rows: u64, series_bytes: u64) -> Result<(), WorkError> {
        let sp = self.series_path();
        if let Ok(f) = OpenOptions::new().write(true).open(&sp) {
            f.set_len(series_bytes).map_err(io(&sp))?;
            let mut f = f;
            f.seek(SeekFrom::End(0)).map_err(io(&sp))?;
        } else if series_rows > 0 {
            return Err(WorkError::Corrupt {
                path: sp,
                message: "series missing behind a checkpoint".into(),
            });
        }
        let dir = self.path.join("frames");
        for e in std::fs::read_dir(&dir).map_err(io(&dir))? {
            let e = e.map_err(io(&dir))?;
            let name = e.file_name().to_string_lossy().to_string();
            let keep = name
                .strip_suffix(".bin")
                .and_then(|n| n.parse::<u64>().ok())
                .is_some_and(|k| k < frames);
            if !keep {
                std::fs::remove_file(e.path()).map_err(io(&e.path()))?;
            }
        }
        Ok(())
    }

    /// Empties the directory for a fresh start (keeps the lock).
    pub fn reset(&self) -> Result<(), WorkError> {
        let _ = std::fs::remove_file(self.checkpoint_path());
        let _ = std::fs::remove_file(self.series_path());
        self.truncate(0, 0, 0)
    }
}
