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
    #[serde(rename = "phi_deg", serialize_with = "crate::units::deg")]
    pub phi: f64,
    /// Fraction of the pattern's variance in the 3×3 bins around the peak
    /// (and their mirror at −k).
    pub weight: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PatternKind {
    /// No variance at all.
    Flat,
    /// One dominant ± pair.
    Stripes,
    /// Two mirror pairs `±φ` of similar weight and wavelength.
    Diamonds,
}

/// Thresholds of [`pattern`], documented with the classifier
/// (docs/classifier.md).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PatternThresholds {
    /// The mirror family (the power in a sector around the partner peak) must
    /// carry at least this fraction of the primary family's power …
    pub partner_weight_ratio: f64,
    /// … lie within this angle of `−φ₁` (radians): a lattice distorted by
    /// the domain's quantised modes (on the quick domain `(3, −7)` with
    /// `(2, 7)`: −30° and +41°) is still a mirror pair …
    pub mirror_tolerance: f64,
    /// … with both modes at least this far from 0° and 90° (an axial or
    /// circumferential mode is its own mirror) …
    pub min_mode_angle: f64,
    /// … and a wavelength within this relative difference.
    pub wavelength_tolerance: f64,
}

impl Default for PatternThresholds {
    fn default() -> Self {
        PatternThresholds {
            partner_weight_ratio: 0.3,
            mirror_tolerance: 15f64.to_radians(),
            min_mode_angle: 8f64.to_radians(),
            wavelength_tolerance: 0.3,
        }
    }
}

impl PatternThresholds {
    /// Whether a mode can have a distinct mirror image.
    pub fn oblique(&self, phi: f64) -> bool {
        let a = phi.abs();
        a >= self.min_mode_angle && a <= std::f64::consts::FRAC_PI_2 - self.min_mode_angle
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

/// The wavelengths a deformation pattern can have: long waves at
/// the scale of the domain (the mean shape relaxing, director domains) are
/// not a pattern, yet can hold most of the variance, so peaks are looked
/// for inside a band.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Band {
    pub min_wavelength: f64,
    pub max_wavelength: f64,
}

impl Band {
    /// `[¼, 2½] ×` the classical axisymmetric buckling wavelength of the
    /// cylinder, `λc = 2π √(Rh) / (12(1 − ν²))^¼` (34.6 at the paper's
    /// `R = 100, h = 1, ν = 0.3`): the helices (16), rings (22) and diamond
    /// cells (46–57) measured in a first exploration of the model lie inside, domain-scale `w` (138–628)
    /// outside.
    pub fn around_classical(classical_wavelength: f64) -> Band {
        Band {
            min_wavelength: 0.25 * classical_wavelength,
            max_wavelength: 2.5 * classical_wavelength,
        }
    }

    pub fn contains(&self, wavelength: f64) -> bool {
        (self.min_wavelength..=self.max_wavelength).contains(&wavelength)
    }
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

    /// Wavelength of DFT bin `(i, j)`; infinite for `k = 0`.
    fn wavelength(&self, i: usize, j: usize) -> f64 {
        let p = self.plane;
        let kz = 2.0 * PI * signed_index(i, p.nz) as f64 / p.lz;
        let ks = 2.0 * PI * signed_index(j, p.ns) as f64 / p.ls;
        2.0 * PI / kz.hypot(ks)
    }

    /// Share of the total power in the bins whose wavevector angle lies
    /// within `half_angle` of `phi` (modulo π, so `k` and `−k` both count)
    /// and whose wavelength is within `relative` of `wavelength`: the weight
    /// of a whole family of modes, however the discrete spectrum splits it
    /// into local maxima.
    pub(crate) fn sector(&self, phi: f64, wavelength: f64, half_angle: f64, relative: f64) -> f64 {
        let total = self.total();
        if total <= 0.0 {
            return 0.0;
        }
        let p = self.plane;
        let mut sum = 0.0;
        for i in 0..p.nz {
            let kz = 2.0 * PI * signed_index(i, p.nz) as f64 / p.lz;
            for j in 0..p.ns {
                let v = self.power[i * p.ns + j];
                if v == 0.0 {
                    continue;
                }
                let ks = 2.0 * PI * signed_index(j, p.ns) as f64 / p.ls;
                let k = kz.hypot(ks);
                if k == 0.0 {
                    continue;
                }
                let near = nematic_difference(ks.atan2(kz), phi).abs() <= half_angle
                    && (2.0 * PI / k - wavelength).abs() <= relative * wavelength;
                if near {
                    sum += v;
                }
            }
        }
        sum / total
    }

    /// The same structure factor with every bin outside `band` set to zero.
    pub fn band_limited(&self, band: Band) -> StructureFactor {
        let ns = self.plane.ns;
        StructureFactor {
            plane: self.plane,
            power: self
                .power
                .iter()
                .enumerate()
                .map(|(k, &p)| {
                    if band.contains(self.wavelength(k / ns, k % ns)) {
                        p
                    } else {
                        0.0
                    }
                })
                .collect(),
        }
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
    // The mirror family's weight against the primary's, each summed over a
    // sector around its peak (half the angle between them at most, so the
    // sectors never overlap).
    let partner = peaks[1..]
        .iter()
        .filter(|p| th.oblique(primary.phi) && th.oblique(p.phi))
        .filter(|p| nematic_difference(p.phi, -primary.phi).abs() <= th.mirror_tolerance)
        .find(|p| {
            (p.wavelength - primary.wavelength).abs() <= th.wavelength_tolerance * primary.wavelength.max(p.wavelength)
        })
        .copied()
        .filter(|p| {
            let half = th
                .mirror_tolerance
                .min(0.5 * nematic_difference(p.phi, primary.phi).abs());
            let family = |k: &Peak| sf.sector(k.phi, k.wavelength, half, th.wavelength_tolerance);
            family(p) >= th.partner_weight_ratio * family(&primary)
        });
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
