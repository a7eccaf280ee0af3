//! Structure factor of the deformation `w` and its peaks: stripes (one ±k
//! pair) versus diamonds (two mirror pairs ±φ of similar weight).
//!
//! `S(k) = |ŵ(k)|²` of `w − ⟨w⟩`, on the domain's discrete wavevectors
//! `k = (2π m/Lz, 2π n/(2πR)) = (α, n/R)`. A mode and its negative are the
//! same real pattern, so peaks are reported once, with `m > 0` or
//! `m = 0, n > 0`.

use crate::fft::{forward_2d, signed_index};
use crate::orientation::{nematic_difference, wrap_half_turn};
use crate::Plane;
use serde::Serialize;
use std::f64::consts::PI;

pub struct StructureFactor {
    pub plane: Plane,
    /// `[nz, ns]`, DFT order, normalised so that the sum over all bins is
    /// the variance of `w`.
    pub power: Vec<f64>,
}

/// One peak of the structure factor.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Peak {
    /// Axial and circumferential mode numbers: `α = 2π m/Lz`, `k_s = n/R`.
    pub m: i64,
    pub n: i64,
    pub kz: f64,
    pub ks: f64,
    /// `2π/|k|`.
    pub wavelength: f64,
    /// `φ = atan(k_s/k_z)` in (−π/2, π/2].
    pub phi: f64,
    /// Fraction of the pattern's variance in the 3×3 bins around the peak
    /// (and their mirror at −k).
    pub weight: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum PatternKind {
    /// No variance at all.
    Flat,
    /// One dominant ± pair.
    Stripes,
    /// Two mirror pairs `±φ` of similar weight and wavelength.
    Diamonds,
}

/// Thresholds of [`pattern`], documented with the classifier (README,
/// "State classifier").
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PatternThresholds {
    /// The mirror pair must carry at least this fraction of the primary's weight.
    pub partner_weight_ratio: f64,
    /// … lie within this angle of `−φ₁` (radians) …
    pub mirror_tolerance: f64,
    /// … and have a wavelength within this relative difference.
    pub wavelength_tolerance: f64,
}

impl Default for PatternThresholds {
    fn default() -> Self {
        PatternThresholds {
            partner_weight_ratio: 0.3,
            mirror_tolerance: 8f64.to_radians(),
            wavelength_tolerance: 0.15,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Pattern {
    pub kind: PatternKind,
    /// The strongest peak (absent for a flat field).
    pub primary: Option<Peak>,
    /// The mirror partner of a diamond pattern.
    pub partner: Option<Peak>,
}

pub fn structure_factor(plane: Plane, w: &[f64]) -> StructureFactor {
    assert_eq!(w.len(), plane.len(), "field of {}×{} expected", plane.nz, plane.ns);
    let n = w.len() as f64;
    let mean = w.iter().sum::<f64>() / n;
    let centred: Vec<f64> = w.iter().map(|x| x - mean).collect();
    let power = forward_2d(plane.nz, plane.ns, &centred)
        .iter()
        .map(|c| c.norm_sqr() / (n * n))
        .collect();
    StructureFactor { plane, power }
}

impl StructureFactor {
    fn at(&self, i: i64, j: i64) -> f64 {
        let (nz, ns) = (self.plane.nz as i64, self.plane.ns as i64);
        self.power[(i.rem_euclid(nz) * ns + j.rem_euclid(ns)) as usize]
    }

    pub fn total(&self) -> f64 {
        self.power.iter().sum()
    }

    fn peak_at(&self, i: usize, j: usize, total: f64) -> Peak {
        let p = self.plane;
        let m = signed_index(i, p.nz);
        let n = signed_index(j, p.ns);
        let (m, n) = if m < 0 || (m == 0 && n < 0) { (-m, -n) } else { (m, n) };
        let kz = 2.0 * PI * m as f64 / p.lz;
        let ks = 2.0 * PI * n as f64 / p.ls;
        let mut local = 0.0;
        for di in -1..=1 {
            for dj in -1..=1 {
                local += self.at(m + di, n + dj) + self.at(-m + di, -n + dj);
            }
        }
        Peak {
            m,
            n,
            kz,
            ks,
            wavelength: 2.0 * PI / kz.hypot(ks),
            phi: wrap_half_turn(ks.atan2(kz)),
            weight: local / total,
        }
    }

    /// Local maxima (8-neighbourhood, periodic) above `min_weight`,
    /// strongest first, each ± pair once.
    pub fn peaks(&self, min_weight: f64) -> Vec<Peak> {
        let total = self.total();
        if total <= 0.0 {
            return vec![];
        }
        let (nz, ns) = (self.plane.nz, self.plane.ns);
        let mut out: Vec<Peak> = vec![];
        for i in 0..nz {
            for j in 0..ns {
                let (m, n) = (signed_index(i, nz), signed_index(j, ns));
                if m < 0 || (m == 0 && n <= 0) {
                    continue;
                }
                let v = self.at(m, n);
                if v <= 0.0 {
                    continue;
                }
                let is_max = (-1..=1).all(|di| {
                    (-1..=1).all(|dj| {
                        (di == 0 && dj == 0) || {
                            let u = self.at(m + di, n + dj);
                            // Ties are broken towards the lower index, so a
                            // plateau gives one peak.
                            u < v || (u == v && (di, dj) > (0, 0))
                        }
                    })
                });
                if is_max {
                    let pk = self.peak_at(i, j, total);
                    if pk.weight >= min_weight {
                        out.push(pk);
                    }
                }
            }
        }
        out.sort_by(|a, b| b.weight.total_cmp(&a.weight));
        out
    }
}

/// Stripes, diamonds or flat, from the peaks of `sf`.
pub fn pattern(sf: &StructureFactor, th: &PatternThresholds) -> Pattern {
    let peaks = sf.peaks(1e-3);
    let Some(&primary) = peaks.first() else {
        return Pattern {
            kind: PatternKind::Flat,
            primary: None,
            partner: None,
        };
    };
    let partner = peaks[1..]
        .iter()
        .filter(|p| p.weight >= th.partner_weight_ratio * primary.weight)
        .filter(|p| nematic_difference(p.phi, -primary.phi).abs() <= th.mirror_tolerance)
        // A mode at φ ≈ 0 or 90° is its own mirror: two of them are not diamonds.
        .filter(|p| nematic_difference(p.phi, primary.phi).abs() > 2.0 * th.mirror_tolerance)
        .find(|p| (p.wavelength - primary.wavelength).abs() <= th.wavelength_tolerance * primary.wavelength)
        .copied();
    Pattern {
        kind: if partner.is_some() {
            PatternKind::Diamonds
        } else {
            PatternKind::Stripes
        },
        primary: Some(primary),
        partner,
    }
}
