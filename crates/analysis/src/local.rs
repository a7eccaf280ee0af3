//! Two mirror modes in the same place: what makes a diamond
//! lattice, and what a mosaic of single-helix domains of opposite handedness
//! lacks although its global structure factor shows the same `±φ` pair.
//!
//! The field is cut into windows `window_wavelengths` pattern wavelengths
//! wide (at most the domain), overlapping by half, each tapered by a 2D
//! Hann window. In each, the power of the two wavevectors of the global
//! mirror pair is measured as the maximum of `|Σ w(x) h(x) e^{−i k·x}|²`
//! over a small polar search box around each (`|k|` within `[0.8, 1.25]`,
//! the angle within a quarter of the angle between the two, at most 10°), so
//! a local wavelength or angle a little off the global one is still found. A window holds both modes when the weaker has
//! at least `min_power_ratio` of the stronger's power; the *two-mode
//! fraction* is the share of the pair's power (summed over windows) in
//! windows that hold both.
//!
//! Resolution: with 3.5 wavelengths per window, the mirror modes at
//! `φ = ±26°` are `2|k| sin 26° ≈ 0.88|k|` apart, 3.1 window bins, beyond
//! the Hann main lobe (2 bins), so one does not leak into the other's box.
//! Pairs closer than `min_mode_angle` to the axis are not tested
//! ([`crate::spectrum::PatternThresholds`]).

use crate::spectrum::Peak;
use crate::Plane;
use serde::Serialize;
use std::f64::consts::PI;

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LocalThresholds {
    /// Window width in pattern wavelengths (3–4: room for a few cells of both modes).
    pub window_wavelengths: f64,
    /// Weaker / stronger power for a window to hold both modes.
    pub min_power_ratio: f64,
}

impl Default for LocalThresholds {
    fn default() -> Self {
        LocalThresholds {
            window_wavelengths: 3.5,
            min_power_ratio: 0.3,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LocalModes {
    pub windows: usize,
    /// Window size in grid points `(z, s)`.
    pub window: (usize, usize),
    /// Share of the pair's power in windows that hold both modes.
    pub two_mode_fraction: f64,
    /// Median over windows of weaker / stronger power.
    pub median_ratio: f64,
}

fn hann(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| 0.5 - 0.5 * (2.0 * PI * (i as f64 + 0.5) / n as f64).cos())
        .collect()
}

/// Window starts along one axis of `n` points for windows of `len` points:
/// one window when it spans the axis, else every half window (periodic).
fn starts(n: usize, len: usize) -> Vec<usize> {
    if len >= n {
        return vec![0];
    }
    let step = (len / 2).max(1);
    (0..n.div_ceil(step)).map(|k| k * step).collect()
}

/// Largest power over the polar box around `(kz, ks)`.
fn box_power(x: &[f64], (nz, ns): (usize, usize), (dz, ds): (f64, f64), kz: f64, ks: f64, half_angle: f64) -> f64 {
    let (k, phi) = (kz.hypot(ks), ks.atan2(kz));
    let steps = 7;
    let mut best: f64 = 0.0;
    let mut ez = vec![(0.0, 0.0); nz];
    let mut es = vec![(0.0, 0.0); ns];
    for a in 0..steps {
        let r = k * (0.8 + 0.45 * a as f64 / (steps - 1) as f64);
        for b in 0..steps {
            let th = phi + half_angle * (2.0 * b as f64 / (steps - 1) as f64 - 1.0);
            let (qz, qs) = (r * th.cos(), r * th.sin());
            for (i, e) in ez.iter_mut().enumerate() {
                let p = qz * i as f64 * dz;
                *e = (p.cos(), -p.sin());
            }
            for (j, e) in es.iter_mut().enumerate() {
                let p = qs * j as f64 * ds;
                *e = (p.cos(), -p.sin());
            }
            let (mut re, mut im) = (0.0, 0.0);
            for (i, &(cz, sz)) in ez.iter().enumerate() {
                let row = &x[i * ns..(i + 1) * ns];
                let (mut rr, mut ri) = (0.0, 0.0);
                for (v, &(cs, ss)) in row.iter().zip(&es) {
                    rr += v * cs;
                    ri += v * ss;
                }
                re += rr * cz - ri * sz;
                im += rr * sz + ri * cz;
            }
            best = best.max(re * re + im * im);
        }
    }
    best
}

/// The two-mode test of the module doc for the global pair `(a, b)`.
pub fn mirror_modes(plane: Plane, w: &[f64], a: &Peak, b: &Peak, th: &LocalThresholds) -> LocalModes {
    let (dz, ds) = (plane.lz / plane.nz as f64, plane.ls / plane.ns as f64);
    let width = th.window_wavelengths * a.wavelength.max(b.wavelength);
    let nwz = ((width / dz).round() as usize).clamp(4, plane.nz);
    let nws = ((width / ds).round() as usize).clamp(4, plane.ns);
    let (hz, hs) = (hann(nwz), hann(nws));
    let between = crate::orientation::nematic_difference(a.phi, b.phi).abs();
    let half_angle = (0.25 * between).min(10f64.to_radians());
    let mut x = vec![0.0; nwz * nws];
    let mut records = vec![];
    for &i0 in &starts(plane.nz, nwz) {
        for &j0 in &starts(plane.ns, nws) {
            let at = |i: usize, j: usize| w[((i0 + i) % plane.nz) * plane.ns + (j0 + j) % plane.ns];
            let mean = (0..nwz)
                .flat_map(|i| (0..nws).map(move |j| (i, j)))
                .map(|(i, j)| at(i, j))
                .sum::<f64>()
                / (nwz * nws) as f64;
            for i in 0..nwz {
                for j in 0..nws {
                    x[i * nws + j] = (at(i, j) - mean) * hz[i] * hs[j];
                }
            }
            let p1 = box_power(&x, (nwz, nws), (dz, ds), a.kz, a.ks, half_angle);
            let p2 = box_power(&x, (nwz, nws), (dz, ds), b.kz, b.ks, half_angle);
            let (lo, hi) = (p1.min(p2), p1.max(p2));
            records.push((if hi > 0.0 { lo / hi } else { 0.0 }, p1 + p2));
        }
    }
    let total = records.iter().fold(0.0, |a, r| a + r.1);
    let both = records
        .iter()
        .filter(|r| r.0 >= th.min_power_ratio)
        .fold(0.0, |a, r| a + r.1);
    let mut ratios: Vec<f64> = records.iter().map(|r| r.0).collect();
    ratios.sort_by(f64::total_cmp);
    LocalModes {
        windows: records.len(),
        window: (nwz, nws),
        two_mode_fraction: if total > 0.0 { both / total } else { 0.0 },
        median_ratio: ratios[ratios.len() / 2],
    }
}
