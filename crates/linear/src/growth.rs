//! Growth rates of a single buckling mode: docs/model.md §5, paper eq. (10)
//! (dimensional), eq. (11) (dimensionless) and the flat-plate limit of the
//! End Matter.

#[cfg(test)]
use model::ModelParams;
use serde::{Deserialize, Serialize};

/// Whether the curvature (stretching) cost `cos⁴φ` of eq. (11) is present.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Geometry {
    /// The cylinder of eq. (11).
    Cylinder,
    /// `R → ∞`: the membrane–curvature coupling vanishes (End Matter, "Flat plate").
    FlatPlate,
}

/// Sign of the effective activity `ζ = ζ̃ − λ`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Activity {
    /// `ζ > 0`.
    Extensile,
    /// `ζ < 0`.
    Contractile,
}

impl Activity {
    /// `+1` for extensile, `−1` for contractile.
    pub fn sign(self) -> f64 {
        match self {
            Activity::Extensile => 1.0,
            Activity::Contractile => -1.0,
        }
    }
}

/// The dimensionless shell of eq. (11).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Shell {
    /// Dimensionless thickness `h' = (h/R)²/(12(1−ν²))`; the paper's Fig. 1
    /// uses `1.2e-5`, its simulations `≈ 9.16e-6`.
    pub h_prime: f64,
    /// Eigenvalue magnitude of the prebuckling `Q⁰` (docs/model.md §5 Decision):
    /// the paper's eq. (11) has `½`, the simulated ordered state `1/√2`.
    pub q0: f64,
    pub geometry: Geometry,
}

impl Shell {
    pub fn cylinder(h_prime: f64, q0: f64) -> Self {
        Shell {
            h_prime,
            q0,
            geometry: Geometry::Cylinder,
        }
    }

    /// The membrane-curvature cost `cos⁴φ` (zero for the flat plate).
    #[inline]
    pub(crate) fn stretching_cost(&self, phi: f64) -> f64 {
        match self.geometry {
            Geometry::Cylinder => phi.cos().powi(4),
            Geometry::FlatPlate => 0.0,
        }
    }

    /// Eq. (11): `σ = −h k⁴ − cos⁴φ + q₀ ζ k² cos(2(ψ − φ))`.
    ///
    /// `k` is `k' = kR`, `phi` the angle of the wavevector with the axis,
    /// `psi` the director angle, `zeta` is `ζ/E`.
    #[inline]
    pub fn growth_rate(&self, k: f64, phi: f64, zeta: f64, psi: f64) -> f64 {
        let k2 = k * k;
        -self.h_prime * k2 * k2 - self.stretching_cost(phi) + self.q0 * zeta * k2 * (2.0 * (psi - phi)).cos()
    }

    /// Maximum of eq. (11) over `k` at fixed `φ`, in closed form: `σ` is a
    /// downward parabola in `k²`, peaked at `k² = a/(2h)` with
    /// `a = q₀ζ cos 2(ψ−φ)`; for `a ≤ 0` the supremum is the `k → 0` limit.
    /// Returns `(σ_max, k_at_max)`.
    #[inline]
    pub(crate) fn max_over_k(&self, phi: f64, zeta: f64, psi: f64) -> (f64, f64) {
        let a = self.q0 * zeta * (2.0 * (psi - phi)).cos();
        let c = self.stretching_cost(phi);
        if a > 0.0 {
            (a * a / (4.0 * self.h_prime) - c, (a / (2.0 * self.h_prime)).sqrt())
        } else {
            (-c, 0.0)
        }
    }

    /// Critical wavenumber `k*² = cos²φ/√h` minimising the onset activity at
    /// fixed `φ` (paper, text before eq. 15). Zero for the flat plate.
    #[inline]
    pub(crate) fn k_star(&self, phi: f64) -> f64 {
        (self.stretching_cost(phi).sqrt() / self.h_prime.sqrt()).sqrt()
    }

    /// Onset activity of one mode, eq. (12) with `q₀` general:
    /// `ζ_c(k, φ) = (h k⁴ + cos⁴φ) / (q₀ k² cos 2(ψ − φ))`. Its sign says which
    /// activity can destabilise the mode.
    #[inline]
    pub fn onset_of_mode(&self, k: f64, phi: f64, psi: f64) -> f64 {
        let k2 = k * k;
        (self.h_prime * k2 * k2 + self.stretching_cost(phi)) / (self.q0 * k2 * (2.0 * (psi - phi)).cos())
    }

    /// The closed-form onset of eq. (15) generalised to any `q₀`:
    /// `ζ_c = 2√h cos 2ψ / q₀` (`= 4√h cos 2ψ` for `q₀ = ½`), reached at
    /// `φ* = 2ψ`, `k*² = cos²φ*/√h`. It is the onset for extensile activity
    /// when `|ψ| < π/4` and for contractile when `|ψ − π/2| < π/4`; elsewhere
    /// circumferential modes go unstable first, at arbitrarily small activity.
    pub fn onset_closed_form(&self, psi: f64) -> f64 {
        2.0 * self.h_prime.sqrt() * (2.0 * psi).cos() / self.q0
    }
}

/// Eq. (10) in model units: `γσ = −Dk⁴ − Ehα⁴/(R²k⁴) − N⁰_zz α² − 2N⁰_zs αn/R − N⁰_ss n²/R²`
/// with the prebuckling resultants `N⁰ = −ζ h Q⁰`, `Q⁰ = q₀(cos 2ψ, sin 2ψ)`.
/// `alpha` is the axial wavenumber (1/length), `n` the azimuthal mode number
/// (real, so that continuous spectra can use it too); `ζ` and `γ` are taken
/// from `p`. Returns `σ` in 1/time.
// Only the eq. (11) reduction test uses the dimensional form.
#[cfg(test)]
pub(crate) fn growth_rate_dimensional(p: &ModelParams, alpha: f64, n: f64, psi: f64, q0: f64) -> f64 {
    let beta = n / p.R;
    let k2 = alpha * alpha + beta * beta;
    let (q1, q2) = (q0 * (2.0 * psi).cos(), q0 * (2.0 * psi).sin());
    let (n_zz, n_zs, n_ss) = (-p.zeta * p.h * q1, -p.zeta * p.h * q2, p.zeta * p.h * q1);
    let curvature = if k2 > 0.0 {
        p.E * p.h * alpha.powi(4) / (p.R * p.R * k2 * k2)
    } else {
        0.0
    };
    (-p.rigidity() * k2 * k2 - curvature - n_zz * alpha * alpha - 2.0 * n_zs * alpha * beta - n_ss * beta * beta)
        / p.gamma
}

/// Converts a dimensional growth rate to the paper's `σ' = σγR²/(hE)`.
#[cfg(test)]
fn to_dimensionless_rate(p: &ModelParams, sigma: f64) -> f64 {
    sigma / p.rate_unit()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn sim_shell() -> ModelParams {
        ModelParams::default()
    }

    #[test]
    fn simulation_h_prime_matches_model_md() {
        // docs/model.md §5: h' = 1/(12·0.91·10⁴) ≈ 9.16e-6.
        let hp = sim_shell().h_prime();
        assert!((hp - 1.0 / (12.0 * 0.91 * 1e4)).abs() < 1e-18);
        assert!((hp - 9.16e-6).abs() < 1e-8);
    }

    #[test]
    fn dimensional_rate_reduces_to_dimensionless_eq11() {
        let mut p = ModelParams {
            E: 2.5,
            nu: 0.3,
            h: 0.7,
            R: 60.0,
            gamma: 1.7,
            ..ModelParams::default()
        };
        let q0 = 1.0 / 2f64.sqrt();
        let shell = Shell::cylinder(p.h_prime(), q0);
        for &(alpha, n) in &[(0.05, 0.0), (0.0, 4.0), (0.03, 3.0), (0.11, -7.0), (0.002, 25.0)] {
            for &zeta in &[0.02, -0.013] {
                for &psi in &[0.0, 0.4, -1.1, PI / 2.0] {
                    p.zeta = zeta * p.E;
                    let s_dim = growth_rate_dimensional(&p, alpha, n, psi, q0);
                    let k = ((alpha * p.R).powi(2) + n * n).sqrt();
                    let phi = n.atan2(alpha * p.R);
                    let s = shell.growth_rate(k, phi, zeta, psi);
                    let got = to_dimensionless_rate(&p, s_dim);
                    assert!((got - s).abs() <= 1e-12 * (1.0 + s.abs()), "{alpha} {n}: {got} vs {s}");
                }
            }
        }
    }

    #[test]
    fn closed_form_max_over_k_agrees_with_brute_force() {
        let shell = Shell::cylinder(1.2e-5, 0.5);
        for &(phi, zeta, psi) in &[(0.3, 0.02, 0.1), (1.2, -0.03, 0.2), (-0.7, 0.01, -0.5)] {
            let (best, kbest) = shell.max_over_k(phi, zeta, psi);
            let brute = (1..200_000)
                .map(|i| shell.growth_rate(i as f64 * 1e-3, phi, zeta, psi))
                .fold(f64::NEG_INFINITY, f64::max);
            assert!(best >= brute - 1e-12, "closed form below a sample");
            assert!(best - brute < 1e-6, "closed form {best} vs brute {brute}");
            if kbest > 0.0 {
                assert!((shell.growth_rate(kbest, phi, zeta, psi) - best).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn flat_plate_is_the_large_radius_limit() {
        let mut p = sim_shell();
        p.R = 1e9;
        let (alpha, n, zeta, psi) = (0.05, 0.3e9 * 0.05, 0.01, 0.3);
        let flat = Shell {
            h_prime: p.h_prime(),
            q0: 0.5,
            geometry: Geometry::FlatPlate,
        };
        let k = ((alpha * p.R).powi(2) + n * n).sqrt();
        let s = flat.growth_rate(k, n.atan2(alpha * p.R), zeta, psi);
        p.zeta = zeta;
        let got = to_dimensionless_rate(&p, growth_rate_dimensional(&p, alpha, n, psi, 0.5));
        // The curvature term is Eh α⁴/(R² k⁴) ~ 1e-18 of the rest here.
        assert!((got - s).abs() <= 1e-9 * s.abs(), "{got} vs {s}");
    }
}
