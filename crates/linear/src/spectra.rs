//! Growth-rate spectra along `φ` (paper Fig. 1f): `σ(k*(φ), φ)` with
//! `k*² = cos²φ/√h`, and the supremum over `k`, at one `(ζ, ψ)`.

use crate::optimise::grid_then_brent;
use crate::{wrap_half_turn, Shell};
use std::f64::consts::{FRAC_PI_2, PI};

/// A spectrum on `φ ∈ [−π/2, π/2]` and its refined peak.
#[derive(Clone, Debug, PartialEq)]
pub struct Spectrum {
    pub phi: Vec<f64>,
    /// `σ(k*(φ), φ)`, the quantity the paper plots.
    pub sigma_at_k_star: Vec<f64>,
    /// `max over k of σ(k, φ)`, for reference.
    pub sigma_max_over_k: Vec<f64>,
    /// Argmax of `σ(k*(φ), φ)`, in `(−π/2, π/2]`.
    pub peak_phi: f64,
    pub peak_sigma: f64,
    /// `2ψ` wrapped to `(−π/2, π/2]`: the onset mode of eq. (15).
    pub phi_star_closed_form: f64,
}

/// `σ(k*(φ), φ) = −2cos⁴φ + q₀ζ cos²φ cos 2(ψ−φ)/√h` for the cylinder.
pub fn sigma_at_k_star(shell: &Shell, phi: f64, zeta: f64, psi: f64) -> f64 {
    shell.growth_rate(shell.k_star(phi), phi, zeta, psi)
}

/// Samples `count ≥ 3` points of `[−π/2, π/2]` (ends included) and locates
/// the peak by scanning two periods (so a peak at `±π/2` is interior) and
/// refining with Brent.
pub fn spectrum(shell: &Shell, zeta: f64, psi: f64, count: usize) -> Spectrum {
    let phi: Vec<f64> = (0..count)
        .map(|i| -FRAC_PI_2 + PI * i as f64 / (count - 1) as f64)
        .collect();
    let sampled: Vec<f64> = phi.iter().map(|&p| sigma_at_k_star(shell, p, zeta, psi)).collect();
    let sigma_max_over_k = phi.iter().map(|&p| shell.max_over_k(p, zeta, psi).0).collect();
    let peak = grid_then_brent(|p| -sigma_at_k_star(shell, p, zeta, psi), -PI, PI, 4 * count, 1e-12);
    Spectrum {
        phi,
        sigma_at_k_star: sampled,
        sigma_max_over_k,
        peak_phi: wrap_half_turn(peak.x),
        peak_sigma: -peak.f,
        phi_star_closed_form: wrap_half_turn(2.0 * psi),
    }
}

/// Maximum growth rate over the whole continuum `(k, φ)` at `(ζ, ψ)`:
/// `max_φ` (numerical: grid + Brent over 1.5 periods, so the peak is
/// interior) of the closed-form `max_k` of [`Shell::max_over_k`].
/// Returns `(σ_max, φ_at_max)`.
pub(crate) fn max_growth_continuum(shell: &Shell, zeta: f64, psi: f64) -> (f64, f64) {
    let best = grid_then_brent(|p| -shell.max_over_k(p, zeta, psi).0, -0.75 * PI, 0.75 * PI, 541, 1e-10);
    (-best.f, wrap_half_turn(best.x))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::onset::onset_continuum;
    use crate::{Activity, Geometry};

    #[test]
    fn spectrum_at_onset_peaks_at_2psi_with_zero_rate() {
        let shell = Shell::cylinder(1.2e-5, 0.5);
        for deg in [-30.0, 5.0, 20.0] {
            let psi = f64::to_radians(deg);
            let zc = shell.onset_closed_form(psi);
            let s = spectrum(&shell, zc, psi, 181);
            assert!(s.peak_sigma.abs() < 1e-12, "{deg}: {}", s.peak_sigma);
            assert!(
                (s.peak_phi - wrap_half_turn(2.0 * psi)).abs() < 1e-4,
                "{deg}: {}",
                s.peak_phi
            );
            assert!(s.sigma_at_k_star.iter().all(|&x| x <= 1e-12));
        }
    }

    #[test]
    fn continuum_maximum_changes_sign_at_the_numerical_onset() {
        let shell = Shell::cylinder(1.2e-5, 0.5);
        for (deg, act) in [
            (10.0, Activity::Extensile),
            (-35.0, Activity::Extensile),
            (75.0, Activity::Contractile),
        ] {
            let psi = f64::to_radians(deg);
            let zc = onset_continuum(&shell, psi, act).zeta_c;
            assert!(max_growth_continuum(&shell, zc * (1.0 - 1e-5), psi).0 < 0.0);
            assert!(max_growth_continuum(&shell, zc * (1.0 + 1e-5), psi).0 > 0.0);
        }
    }

    #[test]
    fn flat_plate_selects_phi_psi_extensile_and_perpendicular_contractile() {
        // End Matter, "Flat plate": φ* = ψ (ζ > 0), ψ ± π/2 (ζ < 0), and any
        // activity destabilises.
        let flat = Shell {
            h_prime: 1.2e-5,
            q0: 0.5,
            geometry: Geometry::FlatPlate,
        };
        for deg in [-60.0, -10.0, 0.0, 33.0, 80.0] {
            let psi = f64::to_radians(deg);
            for zeta in [1e-6, 0.02] {
                let (s, phi) = max_growth_continuum(&flat, zeta, psi);
                assert!(s > 0.0);
                assert!(wrap_half_turn(phi - psi).abs() < 1e-5, "{deg} {zeta}: φ = {phi}");
                let (s, phi) = max_growth_continuum(&flat, -zeta, psi);
                assert!(s > 0.0);
                assert!(
                    wrap_half_turn(phi - psi - FRAC_PI_2).abs() < 1e-5,
                    "{deg} {zeta}: φ = {phi}"
                );
            }
        }
    }

    #[test]
    fn growth_rate_has_the_quarter_turn_symmetry() {
        // (ζ, ψ) → (−ζ, ψ + π/2): exact in algebra; in floating point up to the
        // rounding of cos(2ψ + π) against −cos 2ψ.
        let shell = Shell::cylinder(1.2e-5, 0.5);
        for &(k, phi, zeta, psi) in &[
            (3.0, 0.2, 0.013, 0.1),
            (17.0, -1.3, -0.04, 0.9),
            (0.5, 1.55, 0.002, -0.4),
        ] {
            let a = shell.growth_rate(k, phi, zeta, psi);
            let b = shell.growth_rate(k, phi, -zeta, psi + FRAC_PI_2);
            assert!((a - b).abs() <= 4.0 * f64::EPSILON * (1.0 + a.abs() + shell.q0 * zeta.abs() * k * k));
            let (ma, pa) = max_growth_continuum(&shell, zeta, psi);
            let (mb, pb) = max_growth_continuum(&shell, -zeta, psi + FRAC_PI_2);
            assert!((ma - mb).abs() <= 1e-12 * (1.0 + ma.abs()), "{ma} {mb}");
            assert!(wrap_half_turn(pa - pb).abs() < 1e-6);
        }
    }
}
