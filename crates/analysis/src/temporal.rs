//! Time behaviour of a scalar series (an orientation, an amplitude): steady,
//! oscillating (period, amplitude, phase lag), drifting, or irregular.

use serde::Serialize;
use std::f64::consts::PI;

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Oscillation {
    pub period: f64,
    /// Half the peak-to-peak range over the detected cycles.
    #[serde(rename = "amplitude_deg", serialize_with = "crate::units::deg")]
    pub amplitude: f64,
    #[serde(rename = "mean_deg", serialize_with = "crate::units::deg")]
    pub mean: f64,
    /// Whole cycles detected.
    pub cycles: usize,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Behaviour {
    /// Range within the tolerance.
    Steady {
        #[serde(rename = "mean_deg", serialize_with = "crate::units::deg")]
        mean: f64,
    },
    Oscillating(Oscillation),
    /// Close to a straight line of this slope.
    Drifting {
        #[serde(rename = "rate_deg_per_time", serialize_with = "crate::units::deg")]
        rate: f64,
    },
    Irregular,
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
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

/// Steady if the range is at most `steady_range`; else an oscillation about
/// a fixed mean ([`oscillation_about_mean`] with the classifier's defaults:
/// ≥ 4 half-cycles, half-period CV ≤ 0.35, trend ≤ ½ the range); else
/// drifting if a straight line leaves an rms residual ≤ 10 % of the range;
/// else irregular.
pub fn behaviour(t: &[f64], x: &[f64], steady_range: f64) -> Behaviour {
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(*v), h.max(*v)));
    if hi - lo <= steady_range {
        return Behaviour::Steady { mean: mean(x) };
    }
    if let Some(o) = oscillation_about_mean(t, x, 3, 0.35, 0.5) {
        return Behaviour::Oscillating(o);
    }
    let (rate, rms) = trend(t, x);
    if rms <= 0.1 * (hi - lo) {
        Behaviour::Drifting { rate }
    } else {
        Behaviour::Irregular
    }
}

/// Least-squares line `x ≈ mean + rate·(t − t̄)`: `(rate, rms residual)`.
pub(crate) fn trend(t: &[f64], x: &[f64]) -> (f64, f64) {
    let (mt, mx) = (mean(t), mean(x));
    let sxy: f64 = t.iter().zip(x).map(|(a, b)| (a - mt) * (b - mx)).sum();
    let sxx: f64 = t.iter().map(|a| (a - mt) * (a - mt)).sum();
    let rate = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    let rms = (t
        .iter()
        .zip(x)
        .map(|(a, b)| (b - mx - rate * (a - mt)).powi(2))
        .sum::<f64>()
        / x.len() as f64)
        .sqrt();
    (rate, rms)
}

/// A steady turning of an (unwrapped) angle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Rotation {
    /// Mean rate (radians per time), from a least-squares line.
    #[serde(rename = "rate_deg_per_time", serialize_with = "crate::units::deg")]
    pub rate: f64,
    /// `rate ×` the window's span.
    #[serde(rename = "turned_deg", serialize_with = "crate::units::deg")]
    pub turned: f64,
    /// `π/|rate|`: a nematic angle repeats after half a turn.
    pub half_turn_period: f64,
    /// rms residual about the line (radians).
    #[serde(rename = "residual_deg", serialize_with = "crate::units::deg")]
    pub residual: f64,
}

/// A rotation when the line through `x(t)` turns by at least `min_turn`
/// over the window and the residual about it is at most `max_residual` of
/// that turn (a jerky but steady rotation qualifies; a swing back and forth
/// does not).
pub fn rotation(t: &[f64], x: &[f64], min_turn: f64, max_residual: f64) -> Option<Rotation> {
    if x.len() < 3 {
        return None;
    }
    let (rate, residual) = trend(t, x);
    let turned = rate * (t[t.len() - 1] - t[0]);
    (turned.abs() >= min_turn && residual <= max_residual * turned.abs()).then(|| Rotation {
        rate,
        turned,
        half_turn_period: PI / rate.abs(),
        residual,
    })
}

/// Alternating crossings of `level` with hysteresis: a crossing counts only
/// after the signal has been at least `band` on the other side.
fn crossings(t: &[f64], x: &[f64], level: f64, band: f64) -> Vec<f64> {
    let mut out = vec![];
    // +1: last seen clearly above, −1: clearly below, 0: not yet.
    let mut side = 0i8;
    for k in 0..x.len() {
        let now = if x[k] > level + band {
            1
        } else if x[k] < level - band {
            -1
        } else {
            0
        };
        if now != 0 && side != 0 && now != side {
            // Interpolate where the signal last passed the level.
            let mut j = k;
            while j > 0 && (x[j - 1] - level).signum() == (x[k] - level).signum() {
                j -= 1;
            }
            let (a, b) = (j.saturating_sub(1), j);
            let f = if x[b] != x[a] {
                (level - x[a]) / (x[b] - x[a])
            } else {
                0.0
            };
            out.push(t[a] + f.clamp(0.0, 1.0) * (t[b] - t[a]));
        }
        if now != 0 {
            side = now;
        }
    }
    out
}

/// An oscillation about a fixed mean, long periods included: at
/// least `min_half_cycles` alternating crossings of the mean (hysteresis
/// ±¼ standard deviation) apart — the classifier asks for four, two whole
/// periods, so a period up to half the window is measured — half-periods with a
/// coefficient of variation ≤ `max_cv`, and between the first and last
/// crossing a trend of at most `max_trend` of the peak-to-peak range (a
/// rotation or drift is not an oscillation). Returns the period (twice the
/// mean half-period), the amplitude (half the range between the first and
/// last crossing), the mean, and the whole cycles seen.
pub fn oscillation_about_mean(
    t: &[f64],
    x: &[f64],
    min_half_cycles: usize,
    max_cv: f64,
    max_trend: f64,
) -> Option<Oscillation> {
    if x.len() < 8 {
        return None;
    }
    let m = mean(x);
    let sd = (x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / x.len() as f64).sqrt();
    if sd == 0.0 {
        return None;
    }
    let c = crossings(t, x, m, 0.25 * sd);
    if c.len() < min_half_cycles + 1 {
        return None;
    }
    let halves: Vec<f64> = c.windows(2).map(|w| w[1] - w[0]).collect();
    let h = mean(&halves);
    let cv = (halves.iter().map(|v| (v - h) * (v - h)).sum::<f64>() / halves.len() as f64).sqrt() / h;
    if cv > max_cv {
        return None;
    }
    let (a, b) = (c[0], *c.last().expect("two crossings"));
    let (ti, xi): (Vec<f64>, Vec<f64>) = t
        .iter()
        .zip(x)
        .filter(|(ti, _)| **ti >= a && **ti <= b)
        .map(|(t, x)| (*t, *x))
        .unzip();
    let (lo, hi) = xi
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(*v), h.max(*v)));
    let (rate, _) = trend(&ti, &xi);
    if (rate * (b - a)).abs() > max_trend * (hi - lo) {
        return None;
    }
    Some(Oscillation {
        period: 2.0 * h,
        amplitude: 0.5 * (hi - lo),
        mean: mean(&xi),
        cycles: halves.len() / 2,
    })
}

/// How long `y` trails `x` (positive: `y` follows), from the peak of the
/// cross-correlation of the two series with their own linear trends
/// removed, over lags up to `max_lag`: for two angles turning at about the
/// same mean rate, the jerks of one reappear in the other. `None` unless the
/// peak correlation reaches `min_correlation`, or for a non-uniform time
/// axis. Returns `(lag, peak correlation)`.
pub fn cross_lag(t: &[f64], x: &[f64], y: &[f64], max_lag: f64, min_correlation: f64) -> Option<(f64, f64)> {
    let n = t.len();
    if n < 8 {
        return None;
    }
    let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
    if t.windows(2).any(|w| ((w[1] - w[0]) - dt).abs() > 1e-6 * dt) {
        return None;
    }
    let detrend = |v: &[f64]| {
        let (rate, _) = trend(t, v);
        let (mt, mv) = (mean(t), mean(v));
        t.iter()
            .zip(v)
            .map(|(a, b)| b - mv - rate * (a - mt))
            .collect::<Vec<f64>>()
    };
    let (a, b) = (detrend(x), detrend(y));
    let max_shift = ((max_lag / dt).round() as usize).min(n / 2);
    let corr = |shift: isize| {
        // y(t + shift·dt) against x(t).
        let (xa, yb): (&[f64], &[f64]) = if shift >= 0 {
            let s = shift as usize;
            (&a[..n - s], &b[s..])
        } else {
            let s = (-shift) as usize;
            (&a[s..], &b[..n - s])
        };
        let (mx, my) = (mean(xa), mean(yb));
        let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
        for (p, q) in xa.iter().zip(yb) {
            sxy += (p - mx) * (q - my);
            sxx += (p - mx) * (p - mx);
            syy += (q - my) * (q - my);
        }
        if sxx > 0.0 && syy > 0.0 {
            sxy / (sxx * syy).sqrt()
        } else {
            0.0
        }
    };
    let (shift, c) = (-(max_shift as isize)..=max_shift as isize)
        .map(|s| (s, corr(s)))
        .max_by(|p, q| p.1.total_cmp(&q.1))?;
    (c >= min_correlation).then_some((shift as f64 * dt, c))
}
