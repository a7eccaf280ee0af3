//! Travelling waves of the director read from its 2-D long-wave
//! coefficients (`/modes` of a run file, recorded at every series row), so
//! that a wave's direction is its wavevector rather than the line it
//! happens to cross.
//!
//! Each coefficient `ĉ(m, n)` belongs to the wavevector
//! `k = (2π m/Lz, n/R)`. A component `e^{i(k·x − ωt)}` has `ĉ ∝ e^{−iωt}`,
//! so its phase speed along `k̂` is `c = ω/|k| = −(dθ/dt)/|k|`. The `±k`
//! test is that of [`crate::kymograph`] in two dimensions: a pattern that
//! travels, `f(x − Vt)`, moves `+k` and `−k` at the same velocity `k̂·V`
//! along `k̂`; a director turning uniformly under a fixed modulation,
//! `e^{iΩt}(a + b cos k·x)`, gives both the phase `e^{iΩt}`, so opposite
//! velocities along `k̂` — a standing pattern, not a wave. A one-sided
//! pair (the weaker under [`ONE_SIDED_SHARE`] of the pair) is a wound
//! director whose winding moves: it travels.
//!
//! Direction: **axial** when `n = 0` (the wave runs along the cylinder
//! axis, as in the paper's Fig. 2d), **around the circumference** when
//! `m = 0`, **helical** otherwise, with the wavevector's angle to the axis
//! `atan((n/R)/(2π m/Lz))` (the paper's `φ` of a buckle mode).

use crate::kymograph::ONE_SIDED_SHARE;
use crate::orientation::unwrap;
use serde::Serialize;
use std::f64::consts::PI;

/// The long-wave coefficients of a run over some rows, as stored.
#[derive(Clone, Copy, Debug)]
pub struct ModeSeries<'a> {
    pub t: &'a [f64],
    /// Signed mode numbers along `z` and along `s`.
    pub m: &'a [i64],
    pub n: &'a [i64],
    /// `[rows, m, n]` row-major.
    pub coefficients: &'a [(f64, f64)],
    /// `Σ |ĉ|²` over all modes, per row (Parseval: the power of the field).
    pub power: &'a [f64],
    /// Axial length `Lz` and radius `R`.
    pub lz: f64,
    pub radius: f64,
}

impl<'a> ModeSeries<'a> {
    fn rows(&self) -> usize {
        self.t.len()
    }

    fn at(&self, row: usize, a: usize, b: usize) -> (f64, f64) {
        self.coefficients[(row * self.m.len() + a) * self.n.len() + b]
    }

    /// The rows whose time is at least `t0`.
    pub fn since(&self, t0: f64) -> ModeSeries<'a> {
        let first = self.t.iter().position(|&x| x >= t0).unwrap_or(self.t.len());
        let per_row = self.m.len() * self.n.len();
        ModeSeries {
            t: &self.t[first..],
            coefficients: &self.coefficients[first * per_row..],
            power: &self.power[first..],
            ..*self
        }
    }

    /// The wavevector `(k_z, k_s)` of `(m, n)`.
    pub fn wavevector(&self, m: i64, n: i64) -> (f64, f64) {
        (2.0 * PI * m as f64 / self.lz, n as f64 / self.radius)
    }
}

/// Which way a wave's wavevector points.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// `n = 0`: along the cylinder axis.
    Axial,
    /// `m = 0`: around the circumference.
    Circumferential,
    /// Both non-zero.
    Helical,
}

impl Direction {
    pub fn of(m: i64, n: i64) -> Direction {
        match (m, n) {
            (_, 0) => Direction::Axial,
            (0, _) => Direction::Circumferential,
            _ => Direction::Helical,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Direction::Axial => "along the axis",
            Direction::Circumferential => "around the circumference",
            Direction::Helical => "helical",
        }
    }
}

/// The phase line of one component of a pair.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ComponentLine {
    pub m: i64,
    pub n: i64,
    /// Phase velocity along the *pair's* `k̂` (that of its member with
    /// `m > 0`, or `m = 0` and `n > 0`): for a travelling pattern both
    /// components agree.
    pub speed: f64,
    /// Wavelengths moved over the window.
    pub travelled_wavelengths: f64,
    /// rms residual of the unwrapped phase about its fitted line (radians).
    pub phase_residual: f64,
    /// Share of the pair's power.
    pub share: f64,
}

/// The strongest `±k` pair of the director's long waves over a window.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PlaneWave {
    pub direction: Direction,
    /// Angle of the pair's wavevector with the cylinder axis, in
    /// (−90°, 90°] (0 axial, 90 circumferential).
    #[serde(rename = "wavevector_angle_deg", serialize_with = "crate::units::deg")]
    pub wavevector_angle: f64,
    pub wavelength: f64,
    pub dominant: ComponentLine,
    pub partner: ComponentLine,
    /// Fraction of the director's non-uniform power (all modes, not only
    /// those recorded) in the pair.
    pub coherence: f64,
    /// Fraction of all of its power, the uniform mode included.
    pub strength: f64,
    /// One-sided, or both components moving the same way along `k̂`.
    pub travelling: bool,
}

impl PlaneWave {
    /// Phase speed along the pair's `k̂` (`+z` for an axial wave, `+s` for
    /// one around the circumference).
    pub fn speed(&self) -> f64 {
        self.dominant.speed
    }

    /// The phase velocity `(v_z, v_s)`: `c k̂`.
    pub fn velocity(&self) -> (f64, f64) {
        let c = self.speed();
        (c * self.wavevector_angle.cos(), c * self.wavevector_angle.sin())
    }

    /// `axial wave (1, 0), c = +0.057` — the words the figures use.
    /// How the pair moves, in words: "standing" when its members move
    /// oppositely, "not moving" when it moved less than a wavelength over
    /// the window (a fixed modulation), else "travelling".
    pub fn motion(&self) -> &'static str {
        if !self.travelling {
            "standing"
        } else if self.dominant.travelled_wavelengths < 1.0 {
            "not moving"
        } else {
            "travelling"
        }
    }

    pub fn describe(&self) -> String {
        let angle = match self.direction {
            Direction::Helical => format!(" at {:+.0}° to the axis", self.wavevector_angle.to_degrees()),
            _ => String::new(),
        };
        format!(
            "{}{angle}, mode ({}, {}), wavelength {:.0}, c = {:+.3}",
            self.direction.name(),
            self.dominant.m,
            self.dominant.n,
            self.wavelength,
            self.speed()
        )
    }
}

fn component_line(s: &ModeSeries, a: usize, b: usize, along: f64) -> ComponentLine {
    let (m, n) = (s.m[a], s.n[b]);
    let phase: Vec<f64> = (0..s.rows())
        .map(|r| {
            let (re, im) = s.at(r, a, b);
            im.atan2(re)
        })
        .collect();
    let theta = unwrap(&phase, 2.0 * PI);
    let rows = s.rows() as f64;
    let mt = s.t.iter().sum::<f64>() / rows;
    let mp = theta.iter().sum::<f64>() / rows;
    let sxy: f64 = s.t.iter().zip(&theta).map(|(x, y)| (x - mt) * (y - mp)).sum();
    let sxx: f64 = s.t.iter().map(|x| (x - mt) * (x - mt)).sum();
    let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    let residual =
        (s.t.iter()
            .zip(&theta)
            .map(|(x, y)| (y - mp - slope * (x - mt)).powi(2))
            .sum::<f64>()
            / rows)
            .sqrt();
    let (kz, ks) = s.wavevector(m, n);
    let k = kz.hypot(ks);
    let span = s.t[s.rows() - 1] - s.t[0];
    ComponentLine {
        m,
        n,
        // ω/|k| along this component's own k̂; `along` is ±1 as its k̂
        // points with or against the pair's.
        speed: along * (-slope / k),
        travelled_wavelengths: (slope * span / (2.0 * PI)).abs(),
        phase_residual: residual,
        share: 0.0,
    }
}

/// The strongest `±k` pair (`k ≠ 0`) of the window and its phase lines;
/// `None` for fewer than three rows or a field with no modulation.
pub fn plane_wave(s: &ModeSeries) -> Option<PlaneWave> {
    let (rows, nm, nn) = (s.rows(), s.m.len(), s.n.len());
    if rows < 3 || nm == 0 || nn == 0 {
        return None;
    }
    let index = |v: &[i64], x: i64| v.iter().position(|&y| y == x);
    let (zero_m, zero_n) = (index(s.m, 0)?, index(s.n, 0)?);
    let power_of = |a: usize, b: usize| -> f64 {
        (0..rows)
            .map(|r| {
                let (re, im) = s.at(r, a, b);
                re * re + im * im
            })
            .sum()
    };
    let uniform = power_of(zero_m, zero_n);
    let all: f64 = s.power.iter().sum();
    let non_uniform = all - uniform;
    if non_uniform <= 0.0 {
        return None;
    }
    // Every pair once: the member with m > 0, or m = 0 and n > 0.
    // (power of the pair, m index, n index, its mirror's indices)
    type Pair = (f64, usize, usize, Option<(usize, usize)>);
    let mut best: Option<Pair> = None;
    for a in 0..nm {
        for b in 0..nn {
            let (m, n) = (s.m[a], s.n[b]);
            if !(m > 0 || (m == 0 && n > 0)) {
                continue;
            }
            let mirror = index(s.m, -m).zip(index(s.n, -n));
            let p = power_of(a, b) + mirror.map_or(0.0, |(c, d)| power_of(c, d));
            if best.is_none_or(|(q, ..)| p > q) {
                best = Some((p, a, b, mirror));
            }
        }
    }
    let (pair, a, b, mirror) = best?;
    if pair <= 0.0 {
        return None;
    }
    let (c, d) = mirror?;
    // Speeds are along the canonical member's k̂ (m > 0, or m = 0 and
    // n > 0), so a positive speed of an axial wave runs towards +z and of a
    // circumferential one towards +s, whichever member is stronger.
    let mut plus = component_line(s, a, b, 1.0);
    let mut minus = component_line(s, c, d, -1.0);
    plus.share = power_of(a, b) / pair;
    minus.share = power_of(c, d) / pair;
    let (dominant, partner) = if plus.share >= minus.share {
        (plus, minus)
    } else {
        (minus, plus)
    };
    let (kz, ks) = s.wavevector(s.m[a], s.n[b]);
    let angle = ks.atan2(kz);
    let travelling = partner.share < ONE_SIDED_SHARE || dominant.speed * partner.speed > 0.0;
    Some(PlaneWave {
        direction: Direction::of(dominant.m, dominant.n),
        wavevector_angle: angle,
        wavelength: 2.0 * PI / kz.hypot(ks),
        dominant,
        partner,
        coherence: pair / non_uniform,
        strength: pair / all,
        travelling,
    })
}
