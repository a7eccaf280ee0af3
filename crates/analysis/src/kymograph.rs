//! Kymographs along `z` (issue 5, Fig. 2d) and the wave speed read from them.
//!
//! A kymograph is `[nt, nz]`: one line along `z` (at fixed `s`, or averaged
//! over `s`) per series time. The wave speed is that of the strongest axial
//! Fourier mode `m ≥ 1` of the lines: its phase `θ(t) = arg ĉ_m(t)` is
//! unwrapped and fitted by a line; for `f = cos(k z − ω t)`, `ĉ_m ∝ e^{−iωt}`,
//! so `c = ω/k = −(dθ/dt)/k` (positive: travelling towards `+z`).

use crate::fft::forward_1d;
use crate::orientation::{unwrap, wrap_half_turn};
use serde::Serialize;
use std::f64::consts::PI;

#[derive(Clone, Debug, PartialEq)]
pub struct Kymograph {
    pub t: Vec<f64>,
    pub lz: f64,
    pub nz: usize,
    /// `[nt, nz]`.
    pub values: Vec<f64>,
}

impl Kymograph {
    pub fn nt(&self) -> usize {
        self.t.len()
    }

    pub fn row(&self, k: usize) -> &[f64] {
        &self.values[k * self.nz..(k + 1) * self.nz]
    }

    /// The rows whose time is at least `t0`.
    pub fn since(&self, t0: f64) -> Kymograph {
        let first = self.t.iter().position(|&t| t >= t0).unwrap_or(self.nt());
        Kymograph {
            t: self.t[first..].to_vec(),
            lz: self.lz,
            nz: self.nz,
            values: self.values[first * self.nz..].to_vec(),
        }
    }
}

/// The nematic orientation `ψ = ½ atan2(q2, q1)` along the lines, in
/// (−π/2, π/2].
pub fn orientation_kymograph(t: &[f64], lz: f64, nz: usize, q1: &[f64], q2: &[f64]) -> Kymograph {
    assert_eq!(q1.len(), t.len() * nz);
    Kymograph {
        t: t.to_vec(),
        lz,
        nz,
        values: q1
            .iter()
            .zip(q2)
            .map(|(a, b)| wrap_half_turn(0.5 * b.atan2(*a)))
            .collect(),
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct WaveSpeed {
    /// Phase velocity (length/time), positive towards `+z`.
    pub speed: f64,
    pub mode: usize,
    pub wavelength: f64,
    /// Wavelengths the pattern moved over the kymograph's time span.
    pub travelled_wavelengths: f64,
    /// rms residual of the unwrapped phase about its line (radians).
    pub phase_residual: f64,
    /// Fraction of the non-uniform power in the chosen mode.
    pub coherence: f64,
}

/// The wave speed of the strongest axial mode, or `None` for fewer than
/// three rows or lines with no axial structure.
pub fn wave_speed(k: &Kymograph) -> Option<WaveSpeed> {
    let (nt, nz) = (k.nt(), k.nz);
    if nt < 3 || nz < 3 {
        return None;
    }
    let spectra: Vec<_> = (0..nt).map(|r| forward_1d(k.row(r))).collect();
    let half = nz / 2;
    let power: Vec<f64> = (0..=half)
        .map(|m| spectra.iter().map(|s| s[m].norm_sqr()).sum())
        .collect();
    let total: f64 = power[1..].iter().sum();
    if total <= 0.0 {
        return None;
    }
    let mode = (1..=half)
        .max_by(|&a, &b| power[a].total_cmp(&power[b]))
        .expect("nz ≥ 3");
    let phase: Vec<f64> = spectra.iter().map(|s| s[mode].arg()).collect();
    let theta = unwrap(&phase, 2.0 * PI);
    let n = nt as f64;
    let mt = k.t.iter().sum::<f64>() / n;
    let mp = theta.iter().sum::<f64>() / n;
    let sxy: f64 = k.t.iter().zip(&theta).map(|(a, b)| (a - mt) * (b - mp)).sum();
    let sxx: f64 = k.t.iter().map(|a| (a - mt) * (a - mt)).sum();
    let slope = sxy / sxx;
    let residual =
        (k.t.iter()
            .zip(&theta)
            .map(|(a, b)| (b - mp - slope * (a - mt)).powi(2))
            .sum::<f64>()
            / n)
            .sqrt();
    let wavenumber = 2.0 * PI * mode as f64 / k.lz;
    let span = k.t[nt - 1] - k.t[0];
    Some(WaveSpeed {
        speed: -slope / wavenumber,
        mode,
        wavelength: k.lz / mode as f64,
        travelled_wavelengths: (slope * span / (2.0 * PI)).abs(),
        phase_residual: residual,
        coherence: power[mode] / total,
    })
}
