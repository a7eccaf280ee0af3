//! Growth-rate fit: the slope of `ln A(t)` over an automatically chosen
//! window where it is a straight line (the linear phase of docs/model.md §5).
//!
//! The window is a run of consecutive samples, at least `min_points` long,
//! whose least-squares line leaves an rms residual of at most
//! `max_rms_residual` in `ln A` (0.02: amplitudes within 2 % of an
//! exponential); of those, the one that ends **latest**, then the longest,
//! then the smallest residual. Latest, because from noise every mode starts
//! at once and the quickly decaying ones dominate the early amplitude: the
//! asymptotic linear regime — the fastest-growing or slowest-decaying mode,
//! the one that decides stability — comes last. Only samples before `A`
//! first exceeds `saturation_fraction` of its maximum are eligible, so the
//! saturated, nonlinear plateau (also a straight line in `ln A`, of slope
//! ≈ 0) is never mistaken for the linear phase; a decaying signal has its
//! maximum at the start and keeps every sample.

use serde::Serialize;

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct GrowthFit {
    /// `d ln A/dt`.
    pub rate: f64,
    /// Standard error of the slope.
    pub stderr: f64,
    pub t_start: f64,
    pub t_end: f64,
    pub points: usize,
    /// rms residual of `ln A` about the line.
    pub rms_residual: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct GrowthSettings {
    pub min_points: usize,
    pub max_rms_residual: f64,
    pub saturation_fraction: f64,
}

impl Default for GrowthSettings {
    fn default() -> Self {
        GrowthSettings {
            min_points: 6,
            max_rms_residual: 0.02,
            saturation_fraction: 0.1,
        }
    }
}

/// Least-squares line through `(x, y)` from prefix sums: (slope, rss, sxx).
fn line(n: f64, sx: f64, sy: f64, sxx: f64, sxy: f64, syy: f64) -> (f64, f64, f64) {
    let cxx = sxx - sx * sx / n;
    let cxy = sxy - sx * sy / n;
    let cyy = syy - sy * sy / n;
    let slope = cxy / cxx;
    ((slope), (cyy - slope * cxy).max(0.0), cxx)
}

/// The fit, or `None` if no window qualifies (too few positive samples, or
/// nothing straight enough).
pub fn fit_growth(t: &[f64], amplitude: &[f64], s: &GrowthSettings) -> Option<GrowthFit> {
    assert_eq!(t.len(), amplitude.len());
    let max = amplitude.iter().copied().fold(0.0, f64::max);
    let eligible = amplitude
        .iter()
        .position(|&a| a > s.saturation_fraction * max && a > amplitude[0])
        .map_or(amplitude.len(), |k| k + 1);
    let eligible = amplitude[..eligible].iter().take_while(|&&a| a > 0.0).count();
    if eligible < s.min_points.max(3) {
        return None;
    }
    // Shift times for conditioning.
    let t0 = t[0];
    let x: Vec<f64> = t[..eligible].iter().map(|v| v - t0).collect();
    let y: Vec<f64> = amplitude[..eligible].iter().map(|a| a.ln()).collect();
    let prefix = |f: &dyn Fn(usize) -> f64| {
        let mut p = vec![0.0; eligible + 1];
        for k in 0..eligible {
            p[k + 1] = p[k] + f(k);
        }
        p
    };
    let (px, py) = (prefix(&|k| x[k]), prefix(&|k| y[k]));
    let (pxx, pxy, pyy) = (
        prefix(&|k| x[k] * x[k]),
        prefix(&|k| x[k] * y[k]),
        prefix(&|k| y[k] * y[k]),
    );
    let mut best: Option<(usize, usize, f64, GrowthFit)> = None;
    for a in 0..eligible {
        for b in (a + s.min_points.max(3))..=eligible {
            let n = (b - a) as f64;
            let d = |p: &[f64]| p[b] - p[a];
            let (slope, rss, cxx) = line(n, d(&px), d(&py), d(&pxx), d(&pxy), d(&pyy));
            let rms = (rss / n).sqrt();
            if rms > s.max_rms_residual || cxx <= 0.0 {
                continue;
            }
            let len = b - a;
            let better = match &best {
                None => true,
                Some((e, l, r, _)) => b > *e || (b == *e && (len > *l || (len == *l && rss < *r))),
            };
            if better {
                let stderr = (rss / (n - 2.0).max(1.0) / cxx).sqrt();
                best = Some((
                    b,
                    len,
                    rss,
                    GrowthFit {
                        rate: slope,
                        stderr,
                        t_start: t[a],
                        t_end: t[b - 1],
                        points: len,
                        rms_residual: rms,
                    },
                ));
            }
        }
    }
    best.map(|(_, _, _, f)| f)
}
