//! Kymographs along `z` or `s` (Fig. 2d) and the waves
//! read from them.
//!
//! A kymograph is `[nt, n]`: one line of `n` points over a periodic length
//! (at a fixed position of the other coordinate, or averaged over it) per
//! series time. Waves are looked for in complex lines: the director as
//! `e^{2iψ} = (q1 + i q2)/|Q|`, and `w` (real, so its `±m` modes are complex
//! conjugates). For each signed Fourier mode `m` of a line, `ĉ_m(t)`; a
//! component `e^{i(k x − ω t)}` with `k = 2π m/L` gives `ĉ_m ∝ e^{−iωt}`, so
//! its phase speed is `c = ω/k = −(dθ_m/dt)/k` (positive: towards `+x`).
//!
//! The `±m` test: a pattern that travels, `c(x − vt)`, moves every component
//! at the same `v`, so `+m` and `−m` have phase speeds of the *same* sign. A
//! director rotating uniformly under a fixed modulation,
//! `e^{iΩt}(a + b cos kx)`, has both at the phase `e^{iΩt}`: speeds of
//! *opposite* sign, a standing pattern, not a wave.

use crate::fft::forward_rows;
use crate::orientation::{unwrap, wrap_half_turn};
use rustfft::num_complex::Complex64;
use serde::Serialize;
use std::f64::consts::PI;

/// Real lines: `w`, or director angles for display.
#[derive(Clone, Debug, PartialEq)]
pub struct Kymograph {
    pub t: Vec<f64>,
    /// Periodic length of a line (`Lz` or `2πR`).
    pub length: f64,
    /// Points per line.
    pub n: usize,
    /// `[nt, n]`.
    pub values: Vec<f64>,
}

/// Complex lines: `e^{2iψ}` of the director, or a real field as complex.
#[derive(Clone, Debug, PartialEq)]
pub struct ComplexKymograph {
    pub t: Vec<f64>,
    pub length: f64,
    pub n: usize,
    /// `[nt, n]`.
    pub values: Vec<Complex64>,
}

fn first_at_or_after(t: &[f64], t0: f64) -> usize {
    t.iter().position(|&x| x >= t0).unwrap_or(t.len())
}

impl Kymograph {
    pub fn nt(&self) -> usize {
        self.t.len()
    }

    pub fn row(&self, k: usize) -> &[f64] {
        &self.values[k * self.n..(k + 1) * self.n]
    }

    /// The rows whose time is at least `t0`.
    pub fn since(&self, t0: f64) -> Kymograph {
        let first = first_at_or_after(&self.t, t0);
        Kymograph {
            t: self.t[first..].to_vec(),
            length: self.length,
            n: self.n,
            values: self.values[first * self.n..].to_vec(),
        }
    }

    pub fn to_complex(&self) -> ComplexKymograph {
        ComplexKymograph {
            t: self.t.clone(),
            length: self.length,
            n: self.n,
            values: self.values.iter().map(|&v| Complex64::new(v, 0.0)).collect(),
        }
    }
}

impl ComplexKymograph {
    pub fn nt(&self) -> usize {
        self.t.len()
    }

    pub fn since(&self, t0: f64) -> ComplexKymograph {
        let first = first_at_or_after(&self.t, t0);
        ComplexKymograph {
            t: self.t[first..].to_vec(),
            length: self.length,
            n: self.n,
            values: self.values[first * self.n..].to_vec(),
        }
    }
}

/// The nematic orientation `ψ = ½ atan2(q2, q1)` along the lines, in
/// (−π/2, π/2] (for display).
pub fn orientation_kymograph(t: &[f64], length: f64, n: usize, q1: &[f64], q2: &[f64]) -> Kymograph {
    assert_eq!(q1.len(), t.len() * n);
    Kymograph {
        t: t.to_vec(),
        length,
        n,
        values: q1
            .iter()
            .zip(q2)
            .map(|(a, b)| wrap_half_turn(0.5 * b.atan2(*a)))
            .collect(),
    }
}

/// `e^{2iψ} = (q1 + i q2)/|Q|` along the lines (0 where `Q` vanishes).
pub fn director_kymograph(t: &[f64], length: f64, n: usize, q1: &[f64], q2: &[f64]) -> ComplexKymograph {
    assert_eq!(q1.len(), t.len() * n);
    ComplexKymograph {
        t: t.to_vec(),
        length,
        n,
        values: q1
            .iter()
            .zip(q2)
            .map(|(&a, &b)| {
                let r = a.hypot(b);
                if r > 0.0 {
                    Complex64::new(a / r, b / r)
                } else {
                    Complex64::new(0.0, 0.0)
                }
            })
            .collect(),
    }
}

/// The phase line of one component.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PhaseLine {
    /// Signed mode number: the component `e^{+2πi m x/L}`.
    pub mode: i64,
    /// Phase velocity, positive towards `+x`.
    pub speed: f64,
    /// Wavelengths moved over the kymograph's span.
    pub travelled_wavelengths: f64,
    /// rms residual of the unwrapped phase about its fitted line (radians).
    pub phase_residual: f64,
    /// Share of the `±m` pair's power.
    pub share: f64,
}

/// The strongest `±m` pair of a kymograph.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Wave {
    pub wavelength: f64,
    /// The stronger of `+m` and `−m`.
    pub dominant: PhaseLine,
    /// The weaker one.
    pub partner: PhaseLine,
    /// Fraction of the lines' non-uniform power in the pair.
    pub coherence: f64,
    /// Fraction of all the lines' power, the uniform mode included: small
    /// when a weak modulation rides on a uniform field (a director turning
    /// as a whole), whatever its coherence.
    pub strength: f64,
    /// Whether the pair travels: the partner carries less than
    /// `one_sided_share` of the pair's power, or both move the same way.
    pub travelling: bool,
}

impl Wave {
    pub fn speed(&self) -> f64 {
        self.dominant.speed
    }
}

/// Below this share the weaker of `±m` is leakage: the wave is one-sided.
pub(crate) const ONE_SIDED_SHARE: f64 = 0.2;

fn phase_line(t: &[f64], spectra: &[Vec<Complex64>], index: usize, mode: i64, length: f64) -> PhaseLine {
    let phase: Vec<f64> = spectra.iter().map(|s| s[index].arg()).collect();
    let theta = unwrap(&phase, 2.0 * PI);
    let n = t.len() as f64;
    let mt = t.iter().sum::<f64>() / n;
    let mp = theta.iter().sum::<f64>() / n;
    let sxy: f64 = t.iter().zip(&theta).map(|(a, b)| (a - mt) * (b - mp)).sum();
    let sxx: f64 = t.iter().map(|a| (a - mt) * (a - mt)).sum();
    let slope = sxy / sxx;
    let residual = (t
        .iter()
        .zip(&theta)
        .map(|(a, b)| (b - mp - slope * (a - mt)).powi(2))
        .sum::<f64>()
        / n)
        .sqrt();
    let k = 2.0 * PI * mode as f64 / length;
    let span = t[t.len() - 1] - t[0];
    PhaseLine {
        mode,
        speed: -slope / k,
        travelled_wavelengths: (slope * span / (2.0 * PI)).abs(),
        phase_residual: residual,
        share: 0.0,
    }
}

/// The strongest `±m` pair (`m ≥ 1`) and its phase lines, or `None` for
/// fewer than three rows or lines with no structure.
pub fn wave(k: &ComplexKymograph) -> Option<Wave> {
    let (nt, n) = (k.nt(), k.n);
    if nt < 3 || n < 3 {
        return None;
    }
    let spectra = forward_rows(n, &k.values);
    let power: Vec<f64> = (0..n).map(|i| spectra.iter().map(|s| s[i].norm_sqr()).sum()).collect();
    let total: f64 = power[1..].iter().sum();
    if total <= 0.0 {
        return None;
    }
    let all = total + power[0];
    let index_of = |m: i64| m.rem_euclid(n as i64) as usize;
    let m = (1..=(n / 2) as i64)
        .max_by(|&a, &b| {
            let pa = power[index_of(a)] + if 2 * a as usize == n { 0.0 } else { power[index_of(-a)] };
            let pb = power[index_of(b)] + if 2 * b as usize == n { 0.0 } else { power[index_of(-b)] };
            pa.total_cmp(&pb)
        })
        .expect("n ≥ 3");
    let (ip, im) = (index_of(m), index_of(-m));
    let pair = power[ip] + if ip == im { 0.0 } else { power[im] };
    if pair <= 0.0 {
        return None;
    }
    let mut plus = phase_line(&k.t, &spectra, ip, m, k.length);
    let mut minus = phase_line(&k.t, &spectra, im, -m, k.length);
    plus.share = power[ip] / pair;
    minus.share = if ip == im { 0.0 } else { power[im] / pair };
    let (dominant, partner) = if plus.share >= minus.share {
        (plus, minus)
    } else {
        (minus, plus)
    };
    let travelling = partner.share < ONE_SIDED_SHARE || dominant.speed * partner.speed > 0.0;
    Some(Wave {
        wavelength: k.length / m as f64,
        dominant,
        partner,
        coherence: pair / total,
        strength: pair / all,
        travelling,
    })
}
