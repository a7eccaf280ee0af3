//! Time behaviour of a scalar series (an orientation, an amplitude): steady,
//! oscillating (period, amplitude, phase lag), drifting, or irregular.

use serde::Serialize;
use std::f64::consts::PI;

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Oscillation {
    pub period: f64,
    /// Half the peak-to-peak range over the detected cycles.
    pub amplitude: f64,
    pub mean: f64,
    /// Whole cycles detected.
    pub cycles: usize,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum Behaviour {
    /// Range within the tolerance.
    Steady {
        mean: f64,
    },
    Oscillating(Oscillation),
    /// Close to a straight line of this slope.
    Drifting {
        rate: f64,
    },
    Irregular,
}

/// Upward crossings of the mean with a Schmitt trigger (re-armed only after
/// the signal falls a quarter of a standard deviation below the mean), so
/// that noise on a slow signal does not count as cycles. Times are
/// interpolated linearly between samples.
fn upward_crossings(t: &[f64], x: &[f64], mean: f64, band: f64) -> Vec<f64> {
    let mut out = vec![];
    let mut armed = false;
    for k in 1..x.len() {
        if x[k - 1] < mean - band {
            armed = true;
        }
        if armed && x[k - 1] < mean && x[k] >= mean {
            let f = (mean - x[k - 1]) / (x[k] - x[k - 1]);
            out.push(t[k - 1] + f * (t[k] - t[k - 1]));
            armed = false;
        }
    }
    out
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// A regular oscillation about the mean: at least `min_cycles` whole cycles
/// whose lengths have a coefficient of variation ≤ `max_period_cv`.
pub fn oscillation(t: &[f64], x: &[f64], min_cycles: usize, max_period_cv: f64) -> Option<Oscillation> {
    if x.len() < 8 {
        return None;
    }
    let m = mean(x);
    let sd = (x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / x.len() as f64).sqrt();
    if sd == 0.0 {
        return None;
    }
    let c = upward_crossings(t, x, m, 0.25 * sd);
    if c.len() < min_cycles + 1 {
        return None;
    }
    let periods: Vec<f64> = c.windows(2).map(|w| w[1] - w[0]).collect();
    let p = mean(&periods);
    let cv = (periods.iter().map(|v| (v - p) * (v - p)).sum::<f64>() / periods.len() as f64).sqrt() / p;
    if cv > max_period_cv {
        return None;
    }
    let (a, b) = (c[0], *c.last().expect("two crossings"));
    let inside: Vec<f64> = t
        .iter()
        .zip(x)
        .filter(|(ti, _)| **ti >= a && **ti <= b)
        .map(|(_, v)| *v)
        .collect();
    let (lo, hi) = inside
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(*v), h.max(*v)));
    Some(Oscillation {
        period: p,
        amplitude: 0.5 * (hi - lo),
        mean: m,
        cycles: periods.len(),
    })
}

/// Phase of `x ≈ c + A cos(ω t − θ)` by least squares at a known `ω`.
fn phase_at(t: &[f64], x: &[f64], omega: f64) -> f64 {
    // Normal equations of [1, cos, sin].
    let mut ata = [[0.0; 3]; 3];
    let mut atb = [0.0; 3];
    for (&ti, &xi) in t.iter().zip(x) {
        let r = [1.0, (omega * ti).cos(), (omega * ti).sin()];
        for i in 0..3 {
            atb[i] += r[i] * xi;
            for j in 0..3 {
                ata[i][j] += r[i] * r[j];
            }
        }
    }
    let sol = solve3(ata, atb);
    sol[2].atan2(sol[1])
}

fn solve3(mut a: [[f64; 3]; 3], mut b: [f64; 3]) -> [f64; 3] {
    for c in 0..3 {
        let p = (c..3)
            .max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))
            .expect("rows");
        a.swap(c, p);
        b.swap(c, p);
        let pivot = a[c];
        for r in c + 1..3 {
            let f = a[r][c] / pivot[c];
            for (x, p) in a[r].iter_mut().zip(pivot).skip(c) {
                *x -= f * p;
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = [0.0; 3];
    for r in (0..3).rev() {
        x[r] = (b[r] - (r + 1..3).map(|k| a[r][k] * x[k]).sum::<f64>()) / a[r][r];
    }
    x
}

/// How long `y` lags behind `x` at the common `period`, in
/// (−period/2, period/2]: positive when `y`'s extrema follow `x`'s.
pub fn phase_lag(t: &[f64], x: &[f64], y: &[f64], period: f64) -> f64 {
    let omega = 2.0 * PI / period;
    let d = phase_at(t, y, omega) - phase_at(t, x, omega);
    let d = d - 2.0 * PI * (d / (2.0 * PI)).round();
    let d = if d <= -PI { d + 2.0 * PI } else { d };
    d / omega
}

/// Steady if the range is at most `steady_range`; else a regular
/// oscillation (≥ 2 cycles, period CV ≤ 0.25); else drifting if a straight
/// line leaves an rms residual ≤ 10 % of the range; else irregular.
pub fn behaviour(t: &[f64], x: &[f64], steady_range: f64) -> Behaviour {
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(*v), h.max(*v)));
    if hi - lo <= steady_range {
        return Behaviour::Steady { mean: mean(x) };
    }
    if let Some(o) = oscillation(t, x, 2, 0.25) {
        return Behaviour::Oscillating(o);
    }
    let (mt, mx) = (mean(t), mean(x));
    let sxy: f64 = t.iter().zip(x).map(|(a, b)| (a - mt) * (b - mx)).sum();
    let sxx: f64 = t.iter().map(|a| (a - mt) * (a - mt)).sum();
    let rate = sxy / sxx;
    let rms = (t
        .iter()
        .zip(x)
        .map(|(a, b)| (b - mx - rate * (a - mt)).powi(2))
        .sum::<f64>()
        / x.len() as f64)
        .sqrt();
    if rms <= 0.1 * (hi - lo) {
        Behaviour::Drifting { rate }
    } else {
        Behaviour::Irregular
    }
}
