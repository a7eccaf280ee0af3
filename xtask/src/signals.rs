//! SIGINT and SIGTERM (issue 11, item 7): the first sets a flag that a
//! running simulation polls every step — it writes a checkpoint, returns,
//! and every temporary file is dropped on the way out — and the command
//! ends with "interrupted at t = …; rerun to resume", exit 130 (SIGINT) or
//! 143 (SIGTERM). Work that does not poll (drawing, committing a file) is
//! given a grace period; after it, or at a second signal, this process's
//! `.partial` files are removed and it exits at once with the same code.

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

/// The signal received (0: none).
pub static RECEIVED: AtomicUsize = AtomicUsize::new(0);

/// How long work that does not poll the flag has to end by itself.
pub const GRACE: Duration = Duration::from_secs(20);

/// `128 + signal`, the shell's convention.
pub fn exit_code(signal: usize) -> i32 {
    128 + signal as i32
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
        eprintln!("interrupted; rerun to resume");
        std::process::exit(exit_code(first as usize));
    });
}
