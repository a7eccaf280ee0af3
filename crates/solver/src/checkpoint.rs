//! The work directory of a run in progress, laid out so that a process
//! killed at any instant (SIGKILL, power loss) can be resumed and finish
//! bit-identical to an uninterrupted run:
//!
//! ```text
//! <work>/checkpoint.bin       position, state; replaced atomically (temp + rename)
//! <work>/frames/NNNNNN.bin    one saved frame each, with its position, written atomically
//! <work>/series.bin           fixed-size rows, each sealed, appended; truncated on resume
//! <work>/owner.bin            the run key (the content hash) the directory belongs to
//! ```
//!
//! A directory is bound to its run: one that names another run, or none
//! (a directory renamed from another hash's), is discarded whole before
//! anything in it is read as a resume point.
//!
//! The checkpoint records how many frames and series rows existed when it
//! was taken; anything beyond is discarded on resume and recomputed (with
//! the same bits). Every file, and every series row, ends with a SHA-256 of
//! its contents, so a torn write or a changed byte is detected rather than
//! trusted. Each frame also carries the run's position when it was saved, so
//! any frame is a checkpoint: when the checkpoint, a frame or a series row is
//! found damaged, [`WorkDir::recover`] falls back to the latest position
//! before the damage that every file up to it still vouches for, discards
//! the rest and says so, and the run recomputes from there.

use model::series::{Columns, COLUMNS};
use model::{Field, Fields, Grid};
use sha2::{Digest, Sha256};
use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::os::unix::fs::OpenOptionsExt;
use std::path::{Path, PathBuf};

const MAGIC: &[u8; 8] = b"ASHCKPT5";
const FRAME_MAGIC: &[u8; 8] = b"ASHFRAM2";
const OWNER_MAGIC: &[u8; 8] = b"ASHOWNR1";
/// The series is appended in place, so a link planted under its name
/// must not carry the writes elsewhere.
const NOFOLLOW: i32 = libc::O_NOFOLLOW;
/// One series row: the named scalars of [`model::series::COLUMNS`], stored
/// in that order, then `model::diagnostics::LINES` (`nz` or `ns` values
/// each), the kymograph lines, then the director's long waves
/// ([`model::modes::MODES_LEN`] values).
#[derive(Clone, Debug, PartialEq)]
pub struct SeriesRow {
    pub scalars: Columns<f64>,
    pub lines: Vec<f64>,
    pub modes: Vec<f64>,
}

/// Bytes of one stored row on `grid`: the values, then their SHA-256.
fn row_bytes(grid: Grid) -> u64 {
    8 * (COLUMNS.len() + model::diagnostics::lines_len(grid) + model::modes::MODES_LEN) as u64 + 32
}

#[derive(Debug, thiserror::Error)]
pub enum WorkError {
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("{path}: {message}")]
    Corrupt { path: PathBuf, message: String },
}

impl From<durable::Error> for WorkError {
    fn from(e: durable::Error) -> Self {
        WorkError::Io {
            path: e.path,
            source: e.source,
        }
    }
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
}

/// Where a run stands, besides its state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Position {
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
pub(crate) struct Checkpoint {
    pub at: Position,
    pub state: Fields,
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

fn push_position(out: &mut Vec<u8>, at: &Position) {
    for x in [
        at.step,
        at.frames,
        at.series_rows,
        at.rejected,
        at.time.to_bits(),
        at.dt.to_bits(),
    ] {
        out.extend_from_slice(&x.to_le_bytes());
    }
}

/// The six words of [`push_position`] at the start of `b`.
fn read_position(b: &[u8]) -> Position {
    let num = |k: usize| u64::from_le_bytes(b[8 * k..8 * k + 8].try_into().expect("8 bytes"));
    Position {
        step: num(0),
        frames: num(1),
        series_rows: num(2),
        rejected: num(3),
        time: f64::from_bits(num(4)),
        dt: f64::from_bits(num(5)),
    }
}

const POSITION_BYTES: usize = 48;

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
    /// Creates (or reopens) a work directory. Exclusive use is the
    /// caller's: the pipeline holds the run's hash lock (`store::lock`)
    /// from before it opens the directory until the result is committed.
    pub fn open(path: &Path) -> Result<WorkDir, WorkError> {
        // A planted link would carry every write of the run elsewhere.
        for p in [path.to_path_buf(), path.join("frames")] {
            if std::fs::symlink_metadata(&p).is_ok_and(|m| !m.is_dir()) {
                return Err(WorkError::Corrupt {
                    path: p,
                    message: "not a directory (a symbolic link or a file); refused: remove it".into(),
                });
            }
        }
        std::fs::create_dir_all(path.join("frames")).map_err(io(path))?;
        // A checkpoint being written when a process was killed: debris,
        // since only the holder of the hash's lock writes here.
        for e in std::fs::read_dir(path).map_err(io(path))?.flatten() {
            if e.file_name().to_string_lossy().ends_with(".partial") {
                let _ = std::fs::remove_file(e.path());
            }
        }
        Ok(WorkDir {
            path: path.to_path_buf(),
        })
    }

    fn checkpoint_path(&self) -> PathBuf {
        self.path.join("checkpoint.bin")
    }

    pub(crate) fn frame_path(&self, k: u64) -> PathBuf {
        self.path.join("frames").join(format!("{k:06}.bin"))
    }

    fn series_path(&self) -> PathBuf {
        self.path.join("series.bin")
    }

    fn owner_path(&self) -> PathBuf {
        self.path.join("owner.bin")
    }

    /// The run key the directory is bound to; `None` when it names none
    /// or its record is damaged.
    fn owner(&self) -> Option<String> {
        let p = self.owner_path();
        let body = unseal(&p, &std::fs::read(&p).ok()?).ok()?;
        (body.len() > 8 && &body[..8] == OWNER_MAGIC)
            .then(|| String::from_utf8(body[8..].to_vec()).ok())
            .flatten()
    }

    /// Binds the directory to `run_key` (before the run writes anything).
    pub(crate) fn claim(&self, run_key: &str) -> Result<(), WorkError> {
        if self.owner().as_deref() == Some(run_key) {
            return Ok(());
        }
        let mut b = OWNER_MAGIC.to_vec();
        b.extend_from_slice(run_key.as_bytes());
        Ok(durable::write(&self.owner_path(), &sealed(b))?)
    }

    /// Whether anything of a run is here (a checkpoint, a series, a frame).
    fn holds_anything(&self) -> bool {
        self.checkpoint_path().exists()
            || self.series_path().exists()
            || std::fs::read_dir(self.path.join("frames")).is_ok_and(|mut d| d.next().is_some())
    }

    /// The last checkpoint, if there is a valid one for this grid and run.
    pub(crate) fn load_checkpoint(&self, grid: Grid, run_key: &str) -> Result<Option<Checkpoint>, WorkError> {
        let p = self.checkpoint_path();
        let bytes = match std::fs::read(&p) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(io(&p)(e)),
        };
        let body = unseal(&p, &bytes)?;
        let key = run_key.as_bytes();
        let header = 8 + 8 + key.len() + POSITION_BYTES;
        if body.len() != header + 40 * grid.len() || &body[..8] != MAGIC || &body[16..16 + key.len()] != key {
            return Err(WorkError::Corrupt {
                path: p,
                message: "checkpoint of another run or grid".into(),
            });
        }
        Ok(Some(Checkpoint {
            at: read_position(&body[16 + key.len()..]),
            state: read_fields(&body[header..], grid),
        }))
    }

    /// Writes a checkpoint after making the series durable up to `at.series_rows`.
    pub(crate) fn save_checkpoint(&self, run_key: &str, at: &Position, state: &Fields) -> Result<(), WorkError> {
        let sp = self.series_path();
        if let Ok(f) = File::open(&sp) {
            f.sync_all().map_err(io(&sp))?;
        }
        let mut b = Vec::with_capacity(80 + run_key.len() + 40 * state.grid.len());
        b.extend_from_slice(MAGIC);
        b.extend_from_slice(&(run_key.len() as u64).to_le_bytes());
        b.extend_from_slice(run_key.as_bytes());
        push_position(&mut b, at);
        push_fields(&mut b, state);
        Ok(durable::write(&self.checkpoint_path(), &sealed(b))?)
    }

    /// Frame `k` with the position of the run right after it was saved
    /// (`at.frames == k + 1`), so that it can serve as a checkpoint.
    pub(crate) fn write_frame(&self, k: u64, at: &Position, state: &Fields) -> Result<(), WorkError> {
        debug_assert_eq!(at.frames, k + 1, "a frame's position counts the frame itself");
        let mut b = Vec::with_capacity(8 + POSITION_BYTES + 40 * state.grid.len() + 32);
        b.extend_from_slice(FRAME_MAGIC);
        push_position(&mut b, at);
        push_fields(&mut b, state);
        Ok(durable::write(&self.frame_path(k), &sealed(b))?)
    }

    /// Frame `k` and the run's position when it was saved.
    pub(crate) fn read_frame_at(&self, k: u64, grid: Grid) -> Result<(Position, Fields), WorkError> {
        let p = self.frame_path(k);
        let body = unseal(&p, &std::fs::read(&p).map_err(io(&p))?)?;
        if body.len() != 8 + POSITION_BYTES + 40 * grid.len() || &body[..8] != FRAME_MAGIC {
            return Err(WorkError::Corrupt {
                path: p,
                message: "not a frame of this grid".into(),
            });
        }
        Ok((
            read_position(&body[8..]),
            read_fields(&body[8 + POSITION_BYTES..], grid),
        ))
    }

    /// `(time, fields)` of frame `k`.
    pub fn read_frame(&self, k: u64, grid: Grid) -> Result<(f64, Fields), WorkError> {
        self.read_frame_at(k, grid).map(|(at, f)| (at.time, f))
    }

    /// Appends one sealed row in a single write (a torn row lies beyond the
    /// checkpoint's count and is cut off on resume).
    pub(crate) fn append_series(&self, row: &SeriesRow) -> Result<(), WorkError> {
        let p = self.series_path();
        let mut f = OpenOptions::new()
            .create(true)
            .append(true)
            .custom_flags(NOFOLLOW)
            .open(&p)
            .map_err(io(&p))?;
        let mut b = Vec::with_capacity(8 * (COLUMNS.len() + row.lines.len() + row.modes.len()) + 32);
        for x in row.scalars.as_array().into_iter().chain(&row.lines).chain(&row.modes) {
            b.extend_from_slice(&x.to_le_bytes());
        }
        f.write_all(&sealed(b)).map_err(io(&p))
    }

    fn series_bytes(&self) -> Result<Vec<u8>, WorkError> {
        let p = self.series_path();
        let mut bytes = vec![];
        if let Ok(mut f) = File::open(&p) {
            f.read_to_end(&mut bytes).map_err(io(&p))?;
        }
        Ok(bytes)
    }

    /// How many leading rows of the series are whole and match their seal.
    fn valid_series_rows(&self, grid: Grid) -> Result<u64, WorkError> {
        let bytes = self.series_bytes()?;
        let width = row_bytes(grid) as usize;
        Ok(bytes
            .chunks_exact(width)
            .take_while(|c| Sha256::digest(&c[..width - 32]).as_slice() == &c[width - 32..])
            .count() as u64)
    }

    /// The rows of a run on `grid`; a row whose seal does not match is an
    /// error naming it.
    pub fn read_series(&self, grid: Grid) -> Result<Vec<SeriesRow>, WorkError> {
        let bytes = self.series_bytes()?;
        let num = |c: &[u8], k: usize| f64::from_le_bytes(c[8 * k..8 * k + 8].try_into().expect("8 bytes"));
        let width = row_bytes(grid) as usize;
        let values = (width - 32) / 8;
        bytes
            .chunks_exact(width)
            .enumerate()
            .map(|(r, c)| {
                if Sha256::digest(&c[..width - 32]).as_slice() != &c[width - 32..] {
                    return Err(WorkError::Corrupt {
                        path: self.series_path(),
                        message: format!("series row {r} does not match its checksum"),
                    });
                }
                let lines_end = values - model::modes::MODES_LEN;
                Ok(SeriesRow {
                    scalars: Columns::from_array(std::array::from_fn(|k| num(c, k))),
                    lines: (COLUMNS.len()..lines_end).map(|k| num(c, k)).collect(),
                    modes: (lines_end..values).map(|k| num(c, k)).collect(),
                })
            })
            .collect()
    }

    /// Where a run can resume: the checkpoint if it and everything it
    /// counts (frames, series rows) check out; else the latest frame before
    /// the first damage whose position the earlier files vouch for; else a
    /// fresh start. Returns the resume point and what was discarded, in
    /// words, for the user. Files beyond the resume point are left for
    /// [`WorkDir::rewind`] to cut off.
    pub(crate) fn recover(&self, grid: Grid, run_key: &str) -> Result<(Option<Checkpoint>, Vec<String>), WorkError> {
        let mut notes = vec![];
        if self.owner().as_deref() != Some(run_key) && self.holds_anything() {
            let whose = match self.owner() {
                Some(_) => "the work directory of another run",
                None => "a work directory that names no run",
            };
            notes.push(format!(
                "{}: {whose}; discarded whole, starting afresh",
                self.path.display()
            ));
            return Ok((None, notes));
        }
        let mut point = match self.load_checkpoint(grid, run_key) {
            Ok(c) => c,
            Err(WorkError::Corrupt { path, message }) => {
                notes.push(format!("{}: {message}; discarded", path.display()));
                None
            }
            Err(e) => return Err(e),
        };
        // Positions of the frames present, in order, up to the first missing
        // or damaged one (their states are read again only for the one
        // resumed from: a paper-grid run's frames do not fit in memory).
        let mut frames: Vec<Position> = vec![];
        loop {
            let k = frames.len() as u64;
            if !self.frame_path(k).exists() {
                break;
            }
            match self.read_frame_at(k, grid) {
                Ok((at, _)) if at.frames == k + 1 => frames.push(at),
                Ok(_) => {
                    notes.push(format!(
                        "frame {k}: position inconsistent with its number; discarded with what follows"
                    ));
                    break;
                }
                Err(WorkError::Corrupt { path, message }) => {
                    notes.push(format!("{}: {message}; discarded with what follows", path.display()));
                    break;
                }
                Err(e) => return Err(e),
            }
        }
        let rows = self.valid_series_rows(grid)?;
        let vouched = |at: &Position| at.frames <= frames.len() as u64 && at.series_rows <= rows;
        if point.as_ref().is_some_and(|c| !vouched(&c.at)) {
            let c = point.take().expect("checked");
            notes.push(format!(
                "the checkpoint at t = {} counts {} frames and {} series rows, of which {} and {} are intact; falling back",
                c.at.time,
                c.at.frames,
                c.at.series_rows,
                frames.len(),
                rows
            ));
        }
        if point.is_none() {
            if let Some(at) = frames.iter().rev().find(|at| vouched(at)).copied() {
                let (_, state) = self.read_frame_at(at.frames - 1, grid)?;
                point = Some(Checkpoint { at, state });
            }
            match &point {
                Some(c) if !notes.is_empty() => notes.push(format!("resuming from the frame at t = {}", c.at.time)),
                None if !notes.is_empty() => notes.push("starting afresh".into()),
                _ => {}
            }
        }
        Ok((point, notes))
    }

    /// Drops everything written after the checkpoint's counts.
    pub(crate) fn rewind(&self, frames: u64, series_rows: u64, grid: Grid) -> Result<(), WorkError> {
        self.truncate(frames, series_rows, series_rows * row_bytes(grid))
    }

    fn truncate(&self, frames: u64, series_rows: u64, series_bytes: u64) -> Result<(), WorkError> {
        let sp = self.series_path();
        if let Ok(f) = OpenOptions::new().write(true).custom_flags(NOFOLLOW).open(&sp) {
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

    /// Empties the directory for a fresh start.
    pub(crate) fn reset(&self) -> Result<(), WorkError> {
        let _ = std::fs::remove_file(self.checkpoint_path());
        let _ = std::fs::remove_file(self.series_path());
        self.truncate(0, 0, 0)
    }
}

#[cfg(test)]
mod tests {
    use super::WorkDir;

    /// A checkpoint temporary left by a kill mid-write is cleared when the
    /// next holder of the hash's lock opens the directory; finished files stay.
    #[test]
    fn opening_clears_temporaries_a_kill_left() {
        let dir = tempfile::tempdir().unwrap();
        WorkDir::open(dir.path()).unwrap();
        let debris = dir.path().join(".checkpoint.bin.4242.1.0.partial");
        std::fs::write(&debris, vec![0u8; 100]).unwrap();
        std::fs::write(dir.path().join("series.bin"), b"kept").unwrap();
        WorkDir::open(dir.path()).unwrap();
        assert!(!debris.exists());
        assert!(dir.path().join("series.bin").exists());
    }
}
