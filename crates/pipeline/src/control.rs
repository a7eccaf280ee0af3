//! How the caller steers long work: when to stop, how many threads, and
//! where progress goes. The pipeline draws no progress bar and installs no
//! signal handler; `xtask` passes its own (the SIGINT/SIGTERM flag, an
//! indicatif display), a test or a notebook passes [`Control::quiet`] or its
//! own [`Display`]. What the library still writes to stderr itself: status
//! lines (`Context::say`, silenced by `quiet`) and the warning when a damaged
//! result is set aside. The solver is steered the same way (`solver::Control`,
//! `solver::Progress`).

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

/// Never set: the interrupt flag of work that nobody can interrupt.
static NEVER: AtomicUsize = AtomicUsize::new(0);

#[derive(Clone)]
pub struct Control {
    /// Non-zero asks work to stop: a run writes a checkpoint and returns
    /// `solver::RunError::Interrupted`, drawing stops before committing the
    /// file it was writing ([`Control::check`]). The value is the signal
    /// number, so a caller can exit `128 + signal`.
    pub interrupt: &'static AtomicUsize,
    /// Worker threads for simulations and maps. Results do not depend on it
    /// (the kernels are bit-identical on any count); it decides whether small
    /// runs go side by side and how the grid is cut into strips.
    pub threads: usize,
    pub display: Arc<dyn Display>,
}

impl std::fmt::Debug for Control {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Control")
            .field("interrupt", &self.interrupt.load(Ordering::SeqCst))
            .field("threads", &self.threads)
            .finish_non_exhaustive()
    }
}

impl Control {
    /// No progress shown, never interrupted, on the threads of the current
    /// rayon pool.
    pub fn quiet() -> Control {
        Control {
            interrupt: &NEVER,
            threads: rayon::current_num_threads(),
            display: Arc::new(Quiet),
        }
    }

    /// The signal that asked work to stop, if one has.
    pub fn interrupted(&self) -> Option<usize> {
        match self.interrupt.load(Ordering::SeqCst) {
            0 => None,
            s => Some(s),
        }
    }

    /// An error once work has been asked to stop: work that does not poll
    /// the solver's flag (a figure, a movie's frames, the gallery) calls
    /// this between files and frames, and stops before committing what it
    /// was writing.
    pub fn check(&self) -> anyhow::Result<()> {
        match self.interrupted() {
            Some(s) => anyhow::bail!("interrupted by signal {s} before this file was written"),
            None => Ok(()),
        }
    }

    /// Runs `f` on [`Control::threads`] threads: in the current rayon pool
    /// when it has that many, else in a pool of that size built for it.
    pub fn install<T: Send>(&self, f: impl FnOnce() -> T + Send) -> anyhow::Result<T> {
        anyhow::ensure!(
            self.threads > 0,
            "Control::threads: expected a positive number of threads, got 0"
        );
        if rayon::current_num_threads() == self.threads {
            return Ok(f());
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(self.threads)
            .build()
            .map_err(|e| anyhow::anyhow!("a pool of {} threads: {e}", self.threads))?;
        Ok(pool.install(f))
    }
}

/// Where progress goes. Every method has a silent default, so a display
/// shows only what it cares about.
pub trait Display: Send + Sync {
    /// The progress of one simulation, labelled `label`.
    fn simulation(&self, _label: &str) -> Box<dyn SimulationProgress> {
        Box::new(Quiet)
    }
    /// A count of `len` things (a map's rows, a batch's runs, a movie's
    /// frames), described by `what`.
    fn count(&self, _len: u64, _what: &str) -> Box<dyn Count> {
        Box::new(Quiet)
    }
    /// A line for the person running the work that is not an error: what
    /// was submitted to a cluster and where its logs go.
    fn note(&self, _line: &str) {}
}

/// A simulation's progress: the solver's callbacks, and the end.
pub trait SimulationProgress: solver::Progress + Send + Sync {
    fn finish(&self) {}
}

pub trait Count: Send + Sync {
    fn inc(&self, _n: u64) {}
    fn finish(&self) {}
}

/// Shows nothing.
pub struct Quiet;

impl Display for Quiet {}
impl Count for Quiet {}
impl SimulationProgress for Quiet {}
impl solver::Progress for Quiet {
    fn advanced(&self, _: u64, _: f64) {}
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn install_runs_on_the_thread_count_asked_for() {
        let c = Control {
            threads: 3,
            ..Control::quiet()
        };
        assert_eq!(c.install(rayon::current_num_threads).unwrap(), 3);
        let one = Control { threads: 1, ..c };
        assert_eq!(one.install(rayon::current_num_threads).unwrap(), 1);
    }

    #[test]
    fn check_fails_once_the_flag_is_set() {
        static FLAG: AtomicUsize = AtomicUsize::new(0);
        let c = Control {
            interrupt: &FLAG,
            ..Control::quiet()
        };
        assert!(c.check().is_ok());
        FLAG.store(15, Ordering::SeqCst);
        assert_eq!(c.interrupted(), Some(15));
        assert!(c.check().unwrap_err().to_string().contains("signal 15"));
    }
}
