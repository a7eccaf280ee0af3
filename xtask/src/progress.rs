//! The terminal's progress display, the [`pipeline::Display`] that `xtask`
//! passes to the pipeline: bars with position, rate and time left on stderr
//! (so that `--json` output stays clean), shown only on a terminal; a
//! simulation's progress is [`crate::run_progress::RunProgress`], which also
//! writes plain lines into a log.

use indicatif::{ProgressBar, ProgressStyle};
use pipeline::control::{Count, SimulationProgress};
use std::io::IsTerminal;

pub fn bar(len: u64, what: &str, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new(len);
    pb.set_style(
        ProgressStyle::with_template("{msg:>28} [{bar:30}] {pos}/{len} {per_sec} eta {eta}")
            .expect("static template")
            .progress_chars("=> "),
    );
    pb.set_message(what.to_string());
    pb
}

/// Bars on a terminal, nothing with `--quiet`: every bar (a batch's count,
/// each run's steps) on a line of its own, so that runs side by side each
/// show their steps, rate and time left under the batch's count.
pub struct Terminal {
    pub quiet: bool,
    pub bars: indicatif::MultiProgress,
}

impl pipeline::Display for Terminal {
    fn simulation(&self, label: &str) -> Box<dyn SimulationProgress> {
        Box::new(crate::run_progress::RunProgress::new(label, self.quiet, &self.bars))
    }

    fn count(&self, len: u64, what: &str) -> Box<dyn Count> {
        // A hidden bar stays out of the group: `add` would give it the
        // group's (visible) target.
        let pb = bar(len, what, self.quiet);
        Box::new(Bar(if pb.is_hidden() { pb } else { self.bars.add(pb) }))
    }

    /// On stdout, `--quiet` or not: what a command did (a job submitted).
    fn note(&self, line: &str) {
        println!("{line}");
    }
}

struct Bar(ProgressBar);

impl Count for Bar {
    fn inc(&self, n: u64) {
        self.0.inc(n);
    }
    fn finish(&self) {
        self.0.finish_and_clear();
    }
}
