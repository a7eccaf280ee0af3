//! Nematic orientation (docs/model.md §1) and angle unwrapping.

use std::f64::consts::PI;

/// Local director angle `ψ = ½ atan2(q2, q1)` at every point.
pub(crate) fn director_angles(q1: &[f64], q2: &[f64]) -> Vec<f64> {
    q1.iter().zip(q2).map(|(a, b)| 0.5 * b.atan2(*a)).collect()
}

/// Mean orientation `ψ̄ = ½ atan2(⟨q2⟩, ⟨q1⟩)`: the angle of the mean
/// tensor, not the mean of angles (which a ±π/2 wrap would ruin).
pub fn mean_director_angle(q1: &[f64], q2: &[f64]) -> f64 {
    let n = q1.len() as f64;
    let (m1, m2) = (q1.iter().sum::<f64>() / n, q2.iter().sum::<f64>() / n);
    0.5 * m2.atan2(m1)
}

/// Removes jumps larger than half a period, so that an angle known modulo
/// `period` becomes continuous in time. Nematic and wavevector angles have
/// period π.
pub fn unwrap(angles: &[f64], period: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(angles.len());
    let mut offset = 0.0;
    for (k, &a) in angles.iter().enumerate() {
        if k > 0 {
            let prev = angles[k - 1];
            let d = a - prev;
            offset -= period * (d / period).round();
        }
        out.push(a + offset);
    }
    out
}

/// Unwraps angles defined modulo π.
pub fn unwrap_nematic(angles: &[f64]) -> Vec<f64> {
    unwrap(angles, PI)
}

/// The representative of an angle modulo π in (−π/2, π/2].
pub fn wrap_half_turn(a: f64) -> f64 {
    let r = a - PI * (a / PI).round();
    if r <= -PI / 2.0 {
        r + PI
    } else {
        r
    }
}

/// The representative of an angle modulo π in `(centre − π/2, centre + π/2]`:
/// a field of headless directors drawn about its own mean angle, so that a
/// director near the cut of [`wrap_half_turn`] (a circumferential one, at
/// ±π/2) does not jump between the two ends from point to point.
pub fn wrap_about(a: f64, centre: f64) -> f64 {
    let d = (a - centre).rem_euclid(PI);
    centre + if d > PI / 2.0 { d - PI } else { d }
}

/// An angle series known modulo π as one continuous curve for a plot:
/// unwrapped, then moved by whole half-turns so that its mean lies in
/// `(−π/2, π/2]`. A curve that turns through more than `max_span` (a bulk
/// rotation) is instead wrapped point by point into `(−π/2, π/2]`: its
/// unwrapped values would leave any fixed axis.
pub fn continuous_half_turns(angles: &[f64], max_span: f64) -> Vec<f64> {
    let u = unwrap_nematic(angles);
    let (lo, hi) = u
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(*v), h.max(*v)));
    if u.is_empty() || hi - lo > max_span {
        return angles.iter().map(|a| wrap_half_turn(*a)).collect();
    }
    let mean = u.iter().sum::<f64>() / u.len() as f64;
    let shift = wrap_half_turn(mean) - mean;
    u.iter().map(|v| v + shift).collect()
}

/// Smallest difference of two angles modulo π.
pub fn nematic_difference(a: f64, b: f64) -> f64 {
    wrap_half_turn(a - b)
}

#[cfg(test)]
mod display_tests {
    use super::*;

    #[test]
    fn a_curve_about_the_cut_is_drawn_without_jumps() {
        // Oscillating about 90° by 40°: wrapped into (−90°, 90°] it jumps.
        let raw: Vec<f64> = (0..400)
            .map(|k| wrap_half_turn((90.0 + 40.0 * (k as f64 * 0.05).sin()).to_radians()))
            .collect();
        assert!(
            raw.windows(2).any(|w| (w[1] - w[0]).abs() > 1.0),
            "the wrapped curve jumps"
        );
        let c = continuous_half_turns(&raw, 1.5 * PI);
        assert!(c.windows(2).all(|w| (w[1] - w[0]).abs() < 0.2), "no jump left");
        let mean = c.iter().sum::<f64>() / c.len() as f64;
        assert!(mean > -PI / 2.0 && mean <= PI / 2.0 + 1e-12, "{mean}");
        for (a, b) in raw.iter().zip(&c) {
            assert!(nematic_difference(*a, *b).abs() < 1e-12, "same angle modulo π");
        }
    }

    #[test]
    fn a_bulk_rotation_stays_wrapped() {
        let raw: Vec<f64> = (0..400).map(|k| wrap_half_turn(k as f64 * 0.02)).collect();
        let c = continuous_half_turns(&raw, 1.5 * PI);
        assert!(c.iter().all(|a| *a > -PI / 2.0 && *a <= PI / 2.0));
    }

    #[test]
    fn wrapping_about_a_centre_keeps_the_angle_and_the_window() {
        for centre in [0.0, 1.2, PI / 2.0, -1.4] {
            for k in -20..=20 {
                let a = k as f64 * 0.13;
                let w = wrap_about(a, centre);
                assert!(w > centre - PI / 2.0 - 1e-12 && w <= centre + PI / 2.0 + 1e-12);
                assert!(nematic_difference(a, w).abs() < 1e-12, "{a} → {w}");
            }
        }
        // A circumferential director with q2 = ±0 reads one angle.
        let raw = [0.5 * (1e-17f64).atan2(-0.7), 0.5 * (-1e-17f64).atan2(-0.7)];
        assert!(raw[0] > 0.0 && raw[1] < 0.0, "{raw:?}");
        let centre = mean_director_angle(&[-0.7, -0.7], &[1e-17, -1e-17]);
        for a in raw {
            assert!((wrap_about(a, centre) - PI / 2.0).abs() < 1e-9);
        }
    }
}

/// Director uniformity `A = |⟨Q⟩| / ⟨|Q|⟩`: 1 for a uniform
/// director whatever its degree of order, small for a mosaic of domains; 0
/// where `Q` vanishes everywhere.
pub fn uniformity(q1: &[f64], q2: &[f64]) -> f64 {
    let n = q1.len() as f64;
    let (m1, m2) = (q1.iter().sum::<f64>() / n, q2.iter().sum::<f64>() / n);
    let norm = q1.iter().zip(q2).map(|(a, b)| a.hypot(*b)).sum::<f64>() / n;
    if norm > 0.0 {
        m1.hypot(m2) / norm
    } else {
        0.0
    }
}

/// Disclinations of a director field on the periodic `[nz, ns]` grid.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct Defects {
    /// Plaquettes of winding `+½` and `−½`.
    pub plus_half: usize,
    pub minus_half: usize,
}

impl Defects {
    pub fn total(&self) -> usize {
        self.plus_half + self.minus_half
    }
}

/// Counts ±½ disclinations: the director angle `ψ` (defined modulo π) summed
/// around every plaquette of four neighbouring points, each step taken as
/// the smallest difference modulo π, winds by `2π · k` with `k ∈ {0, ±½}`;
/// summed over all plaquettes of a torus, the windings cancel.
pub fn defects(nz: usize, ns: usize, q1: &[f64], q2: &[f64]) -> Defects {
    assert_eq!(q1.len(), nz * ns, "field of {nz}×{ns} expected");
    let psi = director_angles(q1, q2);
    let at = |i: usize, j: usize| psi[(i % nz) * ns + (j % ns)];
    let mut d = Defects::default();
    for i in 0..nz {
        for j in 0..ns {
            let loop_ = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)];
            let winding: f64 = (0..4).map(|k| nematic_difference(loop_[(k + 1) % 4], loop_[k])).sum();
            let k = (winding / PI).round() as i64;
            match k {
                1 => d.plus_half += 1,
                -1 => d.minus_half += 1,
                _ => {}
            }
        }
    }
    d
}

/// How many half-turns the director makes going once round each periodic
/// direction: `m` along the axis (at fixed `s`), `n` around the
/// circumference (at fixed `z`), each the most common value over the lines,
/// with the fraction of lines that have it. `e^{2iψ}` then winds `m` and `n`
/// times: the mode `(m, n)` of [`crate::director_waves`]. Without
/// disclinations every line has the same winding (it is topological), so
/// `agreement` below 1 means defects or walls too sharp for the grid.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Winding {
    pub m: i64,
    pub n: i64,
    /// Fractions of the lines along `z` and along `s` with the winding reported.
    pub agreement_m: f64,
    pub agreement_n: f64,
}

impl Winding {
    pub fn is_wound(&self) -> bool {
        self.m != 0 || self.n != 0
    }
}

/// The [`Winding`] of a director field on the periodic `[nz, ns]` grid.
pub fn winding(nz: usize, ns: usize, q1: &[f64], q2: &[f64]) -> Winding {
    assert_eq!(q1.len(), nz * ns, "field of {nz}×{ns} expected");
    let psi = director_angles(q1, q2);
    let turns = |len: usize, at: &dyn Fn(usize) -> f64| -> i64 {
        let total: f64 = (0..len).map(|k| nematic_difference(at((k + 1) % len), at(k))).sum();
        (total / PI).round() as i64
    };
    let most_common = |v: Vec<i64>| -> (i64, f64) {
        let mut counts = std::collections::BTreeMap::new();
        for x in &v {
            *counts.entry(*x).or_insert(0usize) += 1;
        }
        let (value, count) = counts
            .into_iter()
            .max_by(|a, b| a.1.cmp(&b.1).then(b.0.abs().cmp(&a.0.abs())))
            .unwrap_or((0, 0));
        (value, count as f64 / v.len().max(1) as f64)
    };
    let (n, agreement_n) = most_common((0..nz).map(|i| turns(ns, &|j| psi[i * ns + j])).collect());
    let (m, agreement_m) = most_common((0..ns).map(|j| turns(nz, &|i| psi[i * ns + j])).collect());
    Winding {
        m,
        n,
        agreement_m,
        agreement_n,
    }
}
