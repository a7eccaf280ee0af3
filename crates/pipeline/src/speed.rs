//! The solver's measured speed on this machine, for cost estimates of what a
//! sweep still has to compute (`status`). Every finished simulation appends
//! one line to `<cache>/speed.jsonl`: scheme, adaptive or not, grid points,
//! simulated time and wall time. An estimate scales the median cost per
//! point and unit of simulated time of the same scheme (and stepping) to the
//! missing runs, from the closest measurements there are: runs of the same
//! experiment on the same grid, else any runs on the same grid, else runs on
//! other grids (the cost per point is not constant across grid sizes — cache
//! effects, and an adaptive step set by the stiffest mode — so the estimate
//! says which it used). With no measurement yet it says so rather than guess.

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
    /// The experiment the run belongs to (absent in older ledgers).
    #[serde(default)]
    pub experiment: Option<String>,
}

/// What an estimate is scaled from, closest first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Basis {
    /// Runs of the same experiment on the same grid.
    SameExperiment,
    /// Runs of other experiments on the same grid.
    SameGrid,
    /// Runs on other grids, scaled by the number of points.
    OtherGrids,
}

impl Basis {
    pub fn describe(self) -> &'static str {
        match self {
            Basis::SameExperiment => "measured runs of the same experiments on the same grids",
            Basis::SameGrid => "measured runs on the same grid sizes",
            Basis::OtherGrids => "measured runs on other grid sizes, scaled by points (cost per point varies with the grid: a rough guess)",
        }
    }
}

/// One run to estimate.
pub struct Query<'a> {
    pub scheme: &'a str,
    pub adaptive: bool,
    pub points: usize,
    pub t_end: f64,
    pub threads: usize,
    pub experiment: &'a str,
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
    // A line per run; a ledger past this size is not read (the estimate then has no samples).
    durable::read_text_capped(&ledger(cache), 64 << 20)
        .unwrap_or_default()
        .lines()
        .filter_map(|l| serde_json::from_str(l).ok())
        .collect()
}

/// Seconds for the run `q`: the median of the measured
/// `wall·threads / (points·t_end)` (core-seconds) of the closest [`Basis`]
/// with any measurement of the same scheme and stepping, spread over
/// `q.threads` cores. `None` without a measurement of the same scheme.
pub fn estimate(samples: &[Sample], q: &Query) -> Option<(f64, Basis)> {
    let usable: Vec<&Sample> = samples
        .iter()
        .filter(|s| s.scheme == q.scheme && s.adaptive == q.adaptive && s.points > 0 && s.t_end > 0.0)
        .collect();
    let keeps = |basis: Basis, s: &Sample| match basis {
        Basis::SameExperiment => s.points == q.points && s.experiment.as_deref() == Some(q.experiment),
        Basis::SameGrid => s.points == q.points,
        Basis::OtherGrids => true,
    };
    let tiers = [Basis::SameExperiment, Basis::SameGrid, Basis::OtherGrids];
    tiers.into_iter().find_map(|basis| {
        let mut rates: Vec<f64> = usable
            .iter()
            .filter(|s| keeps(basis, s))
            .map(|s| s.wall_s * s.threads.max(1) as f64 / (s.points as f64 * s.t_end))
            .collect();
        if rates.is_empty() {
            return None;
        }
        rates.sort_by(f64::total_cmp);
        let median = rates[rates.len() / 2];
        Some((median * q.points as f64 * q.t_end / q.threads.max(1) as f64, basis))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(points: usize, t_end: f64, wall_s: f64, threads: usize, experiment: Option<&str>) -> Sample {
        Sample {
            scheme: "fd2-rkc2".into(),
            adaptive: true,
            points,
            t_end,
            wall_s,
            threads,
            experiment: experiment.map(str::to_string),
        }
    }

    fn q(points: usize, t_end: f64, threads: usize, experiment: &str) -> Query<'_> {
        Query {
            scheme: "fd2-rkc2",
            adaptive: true,
            points,
            t_end,
            threads,
            experiment,
        }
    }

    #[test]
    fn estimates_scale_with_work_and_cores() {
        let d = tempfile::tempdir().unwrap();
        record(d.path(), &s(1000, 100.0, 2.0, 1, None));
        record(d.path(), &s(2000, 100.0, 2.0, 2, None));
        record(d.path(), &s(1000, 100.0, 50.0, 1, None));
        let all = samples(d.path());
        assert_eq!(all.len(), 3);
        // Other grids: core-seconds per point-time 2e-5, 2e-5, 5e-4 → median 2e-5.
        let (e, b) = estimate(&all, &q(10_000, 1000.0, 2, "x")).unwrap();
        assert!((e - 100.0).abs() < 1e-9, "{e}");
        assert_eq!(b, Basis::OtherGrids);
        let none = Query {
            scheme: "fd2-euler",
            ..q(1, 1.0, 1, "x")
        };
        assert_eq!(estimate(&all, &none), None);
        let fixed = Query {
            adaptive: false,
            ..q(1, 1.0, 1, "x")
        };
        assert_eq!(estimate(&all, &fixed), None);
    }

    /// The paper-profile estimate of fig2c was ~4× low when scaled from the
    /// quick grid: a measurement on the same grid, and
    /// better of the same experiment, wins over any other.
    #[test]
    fn the_closest_measurements_are_used() {
        let all = vec![
            s(1000, 100.0, 2.0, 1, Some("a")),   // 2e-5
            s(4000, 100.0, 32.0, 1, Some("b")),  // 8e-5
            s(4000, 100.0, 160.0, 1, Some("a")), // 4e-4
        ];
        let (e, b) = estimate(&all, &q(4000, 10.0, 1, "a")).unwrap();
        assert_eq!(b, Basis::SameExperiment);
        assert!((e - 16.0).abs() < 1e-9, "{e}");
        let (e, b) = estimate(&all, &q(4000, 10.0, 1, "c")).unwrap();
        assert_eq!(b, Basis::SameGrid);
        // Median of 8e-5 and 4e-4 (upper of two) → 4e-4.
        assert!((e - 16.0).abs() < 1e-9, "{e}");
        let (_, b) = estimate(&all, &q(1000, 10.0, 1, "b")).unwrap();
        assert_eq!(b, Basis::SameGrid);
        let (e, b) = estimate(&all, &q(9000, 10.0, 1, "a")).unwrap();
        assert_eq!(b, Basis::OtherGrids);
        assert!((e - 8e-5 * 9000.0 * 10.0).abs() < 1e-9, "{e}");
    }

    #[test]
    fn old_ledgers_without_an_experiment_still_read() {
        let d = tempfile::tempdir().unwrap();
        std::fs::write(
            d.path().join("speed.jsonl"),
            "{\"scheme\":\"fd2-euler\",\"adaptive\":false,\"points\":10,\"t_end\":1.0,\"wall_s\":1.0,\"threads\":1}\n",
        )
        .unwrap();
        assert_eq!(samples(d.path())[0].experiment, None);
    }
}
