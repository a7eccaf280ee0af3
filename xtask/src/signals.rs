//! SIGINT and SIGTERM: the first sets a flag that a
//! running simulation polls every step — it writes a checkpoint, returns,
//! and every temporary file is dropped on the way out — and the command
//! ends with "interrupted at t = …; rerun to resume", exit 130 (SIGINT) or
//! 143 (SIGTERM). Work that does not poll (drawing, committing a file) is
//! given a grace period; after it, or at a second signal, this process's
//! `.partial` files are removed and it exits at once with the same code.
//!
//! One policy for the whole process: drawing (figures, movie frames, the
//! gallery) polls the flag too ([`check`]) between files and frames, and
//! stops without committing what it was writing; a command that returns
//! after a signal exits 130/143 whatever it finished, never 0. A command
//! whose work is not resumable (`regression-check` computes in a temporary
//! cache) says so instead of "rerun to resume" ([`on_interrupt`]).

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Duration;

/// The signal received (0: none).
pub static RECEIVED: AtomicUsize = AtomicUsize::new(0);

/// How long work that does not poll the flag has to end by itself.
pub const GRACE: Duration = Duration::from_secs(20);

/// `128 + signal`, the shell's convention.
pub fn exit_code(signal: usize) -> i32 {
    128 + signal as i32
}

/// What to say when interrupted, and a directory to remove on the way out,
/// set by a command whose work does not survive an interruption.
static NOTE: Mutex<Option<(String, PathBuf)>> = Mutex::new(None);

/// Sets what an interruption says ("rerun to resume" unless set) and a
/// temporary directory it removes when the process exits at once.
pub fn on_interrupt(note: impl Into<String>, remove: PathBuf) {
    *NOTE.lock().expect("no panics while held") = Some((note.into(), remove));
}

/// What an interruption says, if a command set it.
pub fn note() -> Option<String> {
    NOTE.lock()
        .expect("no panics while held")
        .as_ref()
        .map(|(n, _)| n.clone())
}

/// An error once a signal has arrived: work that does not poll the solver's
/// flag (drawing a figure, a movie's frames, the gallery) calls this between
/// files and frames, and stops before committing what it was writing.
pub fn check() -> anyhow::Result<()> {
    match received() {
        Some(s) => anyhow::bail!("interrupted by signal {s} before this file was written"),
        None => Ok(()),
    }
}

pub fn received() -> Option<usize> {
    match RECEIVED.load(Ordering::SeqCst) {
        0 => None,
        s => Some(s),
    }
}

/// Removes the `.partial` files this process left in `dirs` (their names
/// carry its pid).
fn remove_partials(dirs: &[PathBuf]) {
    let pid = std::process::id().to_string();
    for d in dirs {
        let mut stack = vec![d.clone()];
        while let Some(dir) = stack.pop() {
            let Ok(entries) = std::fs::read_dir(&dir) else { continue };
            for e in entries.flatten() {
                let p = e.path();
                let name = e.file_name().to_string_lossy().into_owned();
                if p.is_dir() && !name.ends_with(".work") {
                    stack.push(p);
                } else if name.contains(".partial") && name.contains(&pid) {
                    let _ = std::fs::remove_file(&p);
                }
            }
        }
    }
}

/// Installs the handlers; `dirs` are where this process may leave
/// temporary files (the cache's runs, the figures).
pub fn install(dirs: Vec<PathBuf>) {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
        return;
    };
    std::thread::spawn(move || {
        let Some(first) = signals.forever().next() else { return };
        RECEIVED.store(first as usize, Ordering::SeqCst);
        // A second signal, or the grace period, ends it now.
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            if signals.forever().next().is_some() {
                let _ = tx.send(());
            }
        });
        let _ = rx.recv_timeout(GRACE);
        remove_partials(&dirs);
        let set = NOTE.lock().ok().and_then(|n| n.clone());
        if let Some((_, dir)) = &set {
            let _ = std::fs::remove_dir_all(dir);
        }
        eprintln!(
            "{}",
            set.map_or_else(|| "interrupted; rerun to resume".to_string(), |(n, _)| n)
        );
        std::process::exit(exit_code(first as usize));
    });
}
