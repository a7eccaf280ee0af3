//! The solver's measured speed on this machine, for cost estimates of what a
//! sweep still has to compute (`status`). Every finished simulation appends
//! one line to `<cache>/speed.jsonl`: scheme, adaptive or not, grid points,
//! simulated time and wall time. An estimate scales the median cost per
//! point and unit of simulated time of the same scheme (and stepping) to the
//! missing runs; with no measurement yet it says so rather than guess.

use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::Path;

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Sample {
    pub scheme: String,
    pub adaptive: bool,
    pub points: usize,
    pub t_end: f64,
    pub wall_s: f64,
    /// Threads the run had (1 when sweeps run side by side).
    pub threads: usize,
}

fn ledger(cache: &Path) -> std::path::PathBuf {
    cache.join("speed.jsonl")
}

/// Appends one measurement; a failure to record it only loses an estimate.
pub fn record(cache: &Path, s: &Sample) {
    let line = serde_json::to_string(s).expect("serialisable");
    if let Ok(mut f) = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(ledger(cache))
    {
        // One write of a whole line: concurrent appenders do not interleave.
        let _ = f.write_all(format!("{line}\n").as_bytes());
    }
}

pub fn samples(cache: &Path) -> Vec<Sample> {
    std::fs::read_to_string(ledger(cache))
        .unwrap_or_default()
        .lines()
        .filter_map(|l| serde_json::from_str(l).ok())
        .collect()
}

/// Seconds for a run of `points × t_end` with this scheme: the median of
/// the measured `wall·threads / (points·t_end)` (core-seconds), spread over
/// `threads` cores. `None` without a measurement of the same scheme.
pub fn estimate(
    samples: &[Sample],
    scheme: &str,
    adaptive: bool,
    points: usize,
    t_end: f64,
    threads: usize,
) -> Option<f64> {
    let mut rates: Vec<f64> = samples
        .iter()
        .filter(|s| s.scheme == scheme && s.adaptive == adaptive && s.points > 0 && s.t_end > 0.0)
        .map(|s| s.wall_s * s.threads.max(1) as f64 / (s.points as f64 * s.t_end))
        .collect();
    if rates.is_empty() {
        return None;
    }
    rates.sort_by(f64::total_cmp);
    let median = rates[rates.len() / 2];
    Some(median * points as f64 * t_end / threads.max(1) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(points: usize, t_end: f64, wall_s: f64, threads: usize) -> Sample {
        Sample {
            scheme: "fd2-rkc2".into(),
            adaptive: true,
            points,
            t_end,
            wall_s,
            threads,
        }
    }

    #[test]
    fn estimates_scale_with_work_and_cores() {
        let d = tempfile::tempdir().unwrap();
        record(d.path(), &s(1000, 100.0, 2.0, 1));
        record(d.path(), &s(2000, 100.0, 2.0, 2));
        record(d.path(), &s(1000, 100.0, 50.0, 1));
        let all = samples(d.path());
        assert_eq!(all.len(), 3);
        // Core-seconds per point-time: 2e-5, 2e-5, 5e-4 → median 2e-5.
        let e = estimate(&all, "fd2-rkc2", true, 10_000, 1000.0, 2).unwrap();
        assert!((e - 100.0).abs() < 1e-9, "{e}");
        assert_eq!(estimate(&all, "fd2-euler", false, 1, 1.0, 1), None);
        assert_eq!(estimate(&all, "fd2-rkc2", false, 1, 1.0, 1), None);
    }
}
