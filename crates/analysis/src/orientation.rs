//! Nematic orientation (MODEL.md §1) and angle unwrapping.

use std::f64::consts::PI;

/// Local director angle `ψ = ½ atan2(q2, q1)` at every point.
pub fn director_angles(q1: &[f64], q2: &[f64]) -> Vec<f64> {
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

/// Smallest difference of two angles modulo π.
pub fn nematic_difference(a: f64, b: f64) -> f64 {
    wrap_half_turn(a - b)
}
