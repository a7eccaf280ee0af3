//! A simulation's progress. On a terminal: a bar with the
//! real step count (of `n` for fixed steps; an adaptive run's count is not
//! known ahead), the simulated time, steps/s and the time left, the bar
//! itself measured in simulated time. Anywhere else — a Slurm log,
//! `2> file` — a plain line every [`PLAIN_EVERY_ENV`] seconds (default
//! [`PLAIN_EVERY_DEFAULT_S`]) and when the run ends, with no control
//! characters.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Seconds between plain progress lines when stderr is not a terminal.
pub const PLAIN_EVERY_ENV: &str = "ACTIVE_SHELL_PROGRESS_EVERY";
pub const PLAIN_EVERY_DEFAULT_S: f64 = 30.0;

/// Resolution of the terminal bar: thousandths of `t_end`.
const BAR_UNITS: f64 = 1000.0;

pub struct RunProgress {
    label: String,
    quiet: bool,
    /// Hidden unless stderr is a terminal.
    pb: ProgressBar,
    /// Plain lines instead of the bar.
    plain: Option<Duration>,
    state: Mutex<State>,
}

#[derive(Default)]
struct State {
    t0: Option<Instant>,
    first: (u64, f64),
    t_end: f64,
    n_steps: Option<u64>,
    last_line: Option<Instant>,
}

impl RunProgress {
    /// A run's progress; on a terminal, its bar is one of `bars` (so that
    /// runs side by side each keep a line of their own).
    pub fn new(label: &str, quiet: bool, bars: &indicatif::MultiProgress) -> RunProgress {
        let terminal = std::io::stderr().is_terminal();
        let pb = if quiet || !terminal {
            ProgressBar::hidden()
        } else {
            let pb = bars.add(ProgressBar::new(BAR_UNITS as u64));
            pb.set_style(
                ProgressStyle::with_template("{prefix} [{bar:28}] {msg} eta {eta}")
                    .expect("static template")
                    .progress_chars("=> "),
            );
            pb.set_prefix(label.to_string());
            pb
        };
        let every = std::env::var(PLAIN_EVERY_ENV)
            .ok()
            .and_then(|v| v.parse::<f64>().ok())
            .filter(|s| s.is_finite() && *s >= 0.0)
            .unwrap_or(PLAIN_EVERY_DEFAULT_S);
        RunProgress {
            label: label.to_string(),
            quiet,
            pb,
            plain: (!quiet && !terminal).then(|| Duration::from_secs_f64(every)),
            state: Mutex::new(State::default()),
        }
    }
}

impl pipeline::control::SimulationProgress for RunProgress {
    fn finish(&self) {
        self.pb.finish_and_clear();
    }
}

/// `step 120/500, t = 60.0 of 250 (24.0 %), 85 steps/s, 4 s left`.
fn line(s: &State, step: u64, time: f64) -> String {
    let elapsed = s.t0.map_or(0.0, |t| t.elapsed().as_secs_f64());
    let of = s.n_steps.map(|n| format!("/{n}")).unwrap_or_default();
    let pct = 100.0 * time / s.t_end.max(f64::MIN_POSITIVE);
    let rate = (step - s.first.0) as f64 / elapsed.max(1e-9);
    let done = time - s.first.1;
    let left = if done > 0.0 {
        format!("{} left", human(elapsed * (s.t_end - time) / done))
    } else {
        "time left unknown".into()
    };
    format!(
        "step {step}{of}, t = {time:.1} of {} ({pct:.1} %), {rate:.0} steps/s, {left}",
        s.t_end
    )
}

fn human(seconds: f64) -> String {
    let s = seconds.max(0.0).round() as u64;
    match s {
        0..=99 => format!("{s} s"),
        100..=5999 => format!("{} min {} s", s / 60, s % 60),
        _ => format!("{} h {} min", s / 3600, (s % 3600) / 60),
    }
}

impl solver::Progress for RunProgress {
    fn started(&self, step: u64, time: f64, t_end: f64, n_steps: Option<u64>) {
        let mut s = self.state.lock().expect("no panics while held");
        *s = State {
            t0: Some(Instant::now()),
            first: (step, time),
            t_end,
            n_steps,
            last_line: Some(Instant::now()),
        };
        self.pb.set_position((time / t_end * BAR_UNITS) as u64);
        self.pb.reset_eta();
    }

    fn advanced(&self, step: u64, time: f64) {
        let mut s = self.state.lock().expect("no panics while held");
        if !self.pb.is_hidden() {
            self.pb.set_position((time / s.t_end * BAR_UNITS) as u64);
            let of = s.n_steps.map(|n| format!("/{n}")).unwrap_or_default();
            let elapsed = s.t0.map_or(0.0, |t| t.elapsed().as_secs_f64()).max(1e-9);
            let rate = (step - s.first.0) as f64 / elapsed;
            self.pb
                .set_message(format!("step {step}{of} t = {time:.1} {rate:.0} steps/s"));
        }
        if let Some(every) = self.plain {
            let due = s.last_line.is_none_or(|l| l.elapsed() >= every) || time >= s.t_end;
            if due {
                s.last_line = Some(Instant::now());
                // In a log (Slurm, `2> file`) each line says when it was written.
                eprintln!(
                    "{} {}: {}",
                    store::provenance::now_utc(),
                    self.label,
                    line(&s, step, time)
                );
            }
        }
    }

    fn note(&self, message: &str) {
        if self.quiet {
            return;
        }
        let line = format!("{}: {message}", self.label);
        if self.pb.is_hidden() {
            eprintln!("{line}");
        } else {
            self.pb.println(line);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_says_the_real_steps_and_the_time_left() {
        let s = State {
            t0: Some(Instant::now() - Duration::from_secs(10)),
            first: (0, 0.0),
            t_end: 400.0,
            n_steps: None,
            last_line: None,
        };
        let l = line(&s, 37, 100.0);
        assert!(
            l.starts_with("step 37, t = 100.0 of 400 (25.0 %), 4 steps/s, 30 s left"),
            "{l}"
        );
        let fixed = State {
            n_steps: Some(8000),
            ..s
        };
        assert!(line(&fixed, 2000, 100.0).starts_with("step 2000/8000,"));
        assert_eq!(human(7300.0), "2 h 1 min");
    }
}
