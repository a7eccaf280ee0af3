//! The exact linearisation of the `fd2` semi-discretisation (the model
//! crate's `rhs`) about the uniform ordered state, one `5×5` real matrix per
//! discrete mode `(m, n)`, with in-plane dynamics at finite `η` and the
//! nematic included (docs/model.md §7.1).
//!
//! A mode `x(z, s) = Re[x̂ e^{i(k_z z + k_s s)}]`, `k_z = 2πm/Lz`, `k_s = n/R`,
//! sees the scheme's symbols: `D_z → i a_z` with `a_z = sin(k_z dz)/dz`,
//! `D_s → i a_s`, `Δ_h → −K²` with `K² = (2/dz)² sin²(k_z dz/2) + (2/ds)² sin²(k_s ds/2)`.
//! Writing the in-plane amplitudes as `û = i ũ`, `v̂ = i ṽ` makes the system
//! real: `d/dt (ũ, ṽ, ŵ, q̂1, q̂2) = M (ũ, ṽ, ŵ, q̂1, q̂2)`.
//!
//! The base state is `u = v = w = 0`, `Q = q₀(cos 2ψ, sin 2ψ)`, with the
//! balancing pressure `p = −ζ h q1⁰/R`; it is steady when `q₀ = 1/√2`.

use model::ModelParams;
use nalgebra::{Complex, Matrix3, Matrix5, Vector3};

/// Grid spacings and domain of the discretisation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spacing {
    pub dz: f64,
    pub ds: f64,
    pub lz: f64,
}

/// The scheme's symbols of one mode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Symbols {
    /// `sin(k_z dz)/dz`: the central difference in `z`.
    pub a_z: f64,
    pub a_s: f64,
    /// `−(symbol of Δ_h)`.
    pub k2: f64,
}

impl Symbols {
    pub fn fd2(sp: &Spacing, radius: f64, m: i64, n: i64) -> Symbols {
        let kz = 2.0 * std::f64::consts::PI * m as f64 / sp.lz;
        let ks = n as f64 / radius;
        let (dz, ds) = (sp.dz, sp.ds);
        Symbols {
            a_z: (kz * dz).sin() / dz,
            a_s: (ks * ds).sin() / ds,
            k2: (2.0 / dz * (0.5 * kz * dz).sin()).powi(2) + (2.0 / ds * (0.5 * ks * ds).sin()).powi(2),
        }
    }

    /// The continuum limit (`dz, ds → 0`): `a = k`, `K² = k²`.
    pub fn continuum(lz: f64, radius: f64, m: i64, n: i64) -> Symbols {
        let kz = 2.0 * std::f64::consts::PI * m as f64 / lz;
        let ks = n as f64 / radius;
        Symbols {
            a_z: kz,
            a_s: ks,
            k2: kz * kz + ks * ks,
        }
    }
}

/// The rates of the linearised system at amplitude `x = (ũ, ṽ, ŵ, q̂1, q̂2)`,
/// written term by term from docs/model.md §2–3 (the matrix is built from this).
fn linear_rates(p: &ModelParams, q0: f64, psi: f64, s: &Symbols, x: [f64; 5]) -> [f64; 5] {
    let [u, v, w, q1, q2] = x;
    let c = p.E * p.h / (1.0 - p.nu * p.nu);
    let g = p.E * p.h / (1.0 + p.nu);
    let zh = p.zeta * p.h;
    let lh = p.lambda * p.h;
    let (q10, q20) = (q0 * (2.0 * psi).cos(), q0 * (2.0 * psi).sin());
    // Strains of (iũ, iṽ, ŵ): D_z(iũ) = i·i a_z ũ = −a_z ũ, and so on.
    let ezz = -s.a_z * u;
    let ess = -s.a_s * v - w / p.R;
    let ezs = -0.5 * (s.a_s * u + s.a_z * v);
    let nzz = c * (ezz + p.nu * ess) - zh * q1;
    let nss = c * (ess + p.nu * ezz) + zh * q1;
    let nzs = g * ezs - zh * q2;
    // η i ũ̇ = i a_z N_zz + i a_s N_zs.
    let du = (s.a_z * nzz + s.a_s * nzs) / p.eta;
    let dv = (s.a_z * nzs + s.a_s * nss) / p.eta;
    // Prebuckling resultants N⁰ = −ζ h Q⁰; D_z D_z → −a_z², etc.
    let (n0zz, n0ss, n0zs) = (-zh * q10, zh * q10, -zh * q20);
    let flux = -(n0zz * s.a_z * s.a_z + 2.0 * n0zs * s.a_z * s.a_s + n0ss * s.a_s * s.a_s) * w;
    let dw = (-p.rigidity() * s.k2 * s.k2 * w + flux + nss / p.R) / p.gamma;
    let bulk = 1.0 - 2.0 * q0 * q0;
    let proj = q10 * q1 + q20 * q2;
    let dq1 = p.Gamma * (p.A * (bulk * q1 - 4.0 * q10 * proj) - p.L * s.k2 * q1 - lh * 0.5 * (ezz - ess));
    let dq2 = p.Gamma * (p.A * (bulk * q2 - 4.0 * q20 * proj) - p.L * s.k2 * q2 - lh * ezs);
    [du, dv, dw, dq1, dq2]
}

/// The matrix `M` of one mode.
pub fn operator(p: &ModelParams, q0: f64, psi: f64, s: &Symbols) -> Matrix5<f64> {
    let mut m = Matrix5::zeros();
    for col in 0..5 {
        let mut e = [0.0; 5];
        e[col] = 1.0;
        let r = linear_rates(p, q0, psi, s, e);
        for (row, v) in r.iter().enumerate() {
            m[(row, col)] = *v;
        }
    }
    m
}

/// The eigenvalue of largest real part.
pub fn leading_eigenvalue(m: &Matrix5<f64>) -> Complex<f64> {
    m.complex_eigenvalues()
        .iter()
        .copied()
        .max_by(|a, b| a.re.total_cmp(&b.re))
        .expect("5 eigenvalues")
}

/// Forward Euler multiplies a mode by `I + dt·M` per step; its leading
/// eigenvalue `μ` gives the rate a run measures, `ln|μ|/dt`, which tends to
/// `Re λ` as `dt → 0` (the solver's tests use each scheme's own
/// amplification instead).
#[cfg(test)]
fn euler_rate(m: &Matrix5<f64>, dt: f64) -> f64 {
    let step = Matrix5::identity() + m * dt;
    step.complex_eigenvalues()
        .iter()
        .map(|mu| mu.norm().ln() / dt)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// docs/model.md §5 evaluated with the scheme's symbols: the in-plane fields
/// slaved (`η → 0`: their rows set to zero and eliminated) and the director
/// frozen. Returns `σ`; with continuum symbols this is eq. (10).
pub fn slaved_rate(p: &ModelParams, q0: f64, psi: f64, s: &Symbols) -> f64 {
    let m = operator(p, q0, psi, s);
    let a = Matrix3::new(m[(0, 0)], m[(0, 1)], 0.0, m[(1, 0)], m[(1, 1)], 0.0, 0.0, 0.0, 1.0);
    let b = Vector3::new(m[(0, 2)], m[(1, 2)], 0.0);
    let c = [m[(2, 0)], m[(2, 1)]];
    if s.a_z == 0.0 && s.a_s == 0.0 {
        return m[(2, 2)];
    }
    // 0 = A x + b w  ⇒  x = −A⁻¹ b w; σ = M_ww + c·x.
    let x = a.lu().solve(&(-b)).expect("in-plane block is invertible for k ≠ 0");
    m[(2, 2)] + c[0] * x[0] + c[1] * x[1]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::growth::growth_rate_dimensional;

    fn params(zeta: f64) -> ModelParams {
        ModelParams {
            zeta,
            ..ModelParams::default()
        }
    }

    #[test]
    fn slaved_continuum_rate_is_eq10() {
        // The discrete operator, slaved, with continuum symbols, must be the
        // paper's eq. (10): an independent formula.
        for &(zeta, psi_deg, m, n) in &[
            (0.04, 0.0, 0, 20),
            (-0.04, 45.0, 7, -9),
            (0.02, 30.0, 3, 12),
            (-0.03, 90.0, 12, 0),
        ] {
            let p = params(zeta);
            let psi = f64::to_radians(psi_deg);
            let s = Symbols::continuum(614.0, p.R, m, n);
            let got = slaved_rate(&p, 0.5, psi, &s);
            let alpha = 2.0 * std::f64::consts::PI * m as f64 / 614.0;
            let want = growth_rate_dimensional(&p, alpha, n as f64, psi, 0.5);
            assert!(
                (got - want).abs() <= 1e-12 * want.abs().max(1e-9),
                "{m},{n}: {got} vs {want}"
            );
        }
    }

    #[test]
    fn finite_eta_lowers_the_rate_slightly_and_euler_tends_to_it() {
        // docs/model.md §7.1: at η = 1 the true rate is 0.03–1 % below the slaved one.
        let p = params(-0.04);
        let sp = Spacing {
            dz: 1.0,
            ds: 2.0 * std::f64::consts::PI * 100.0 / 614.0,
            lz: 614.0,
        };
        let s = Symbols::fd2(&sp, p.R, 0, 27);
        let m = operator(&p, std::f64::consts::FRAC_1_SQRT_2, 0.0, &s);
        let full = leading_eigenvalue(&m).re;
        let slaved = slaved_rate(&p, std::f64::consts::FRAC_1_SQRT_2, 0.0, &s);
        assert!(
            full > 0.0 && full < slaved && (slaved - full) / slaved < 0.01,
            "{full} vs {slaved}"
        );
        let e1 = euler_rate(&m, 0.1);
        let e2 = euler_rate(&m, 0.05);
        assert!(((e1 - full) / (e2 - full) - 2.0).abs() < 0.01, "Euler's error is O(dt)");
    }

    #[test]
    fn quarter_turn_symmetry_of_the_discrete_operator() {
        // (ζ, ψ) → (−ζ, ψ + π/2) leaves N⁰ and so the u, v, w block unchanged.
        let sp = Spacing {
            dz: 1.0,
            ds: 1.0,
            lz: 64.0,
        };
        let s = Symbols::fd2(&sp, 100.0, 3, 7);
        let a = operator(&params(0.03), 0.7, 0.3, &s);
        let b = operator(&params(-0.03), 0.7, 0.3 + std::f64::consts::FRAC_PI_2, &s);
        for r in 0..3 {
            for c in 0..3 {
                assert!((a[(r, c)] - b[(r, c)]).abs() < 1e-15);
            }
        }
    }
}
