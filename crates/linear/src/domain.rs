//! Domain-quantised spectra (docs/model.md §5, last paragraph): on a periodic
//! cylinder of axial length `Lz` the modes are `α = 2πm/Lz`, `n ∈ ℤ`, i.e.
//! `α' = αR = 2πm/(Lz/R)`, `k'² = α'² + n²`, `φ = atan(n/α')`.

use crate::{Activity, Shell};
use serde::{Deserialize, Serialize};

/// A periodic domain, measured in units of `R`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Domain {
    /// `Lz / R`; the paper's simulations have `614/100`.
    pub lz_over_r: f64,
}

/// One discrete mode `(m, n)` with its dimensionless wavenumber and angle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mode {
    pub m: i64,
    pub n: i64,
    pub k: f64,
    pub phi: f64,
}

impl Domain {
    pub fn mode(&self, m: i64, n: i64) -> Mode {
        let alpha = 2.0 * std::f64::consts::PI * m as f64 / self.lz_over_r;
        let n_f = n as f64;
        Mode {
            m,
            n,
            k: (alpha * alpha + n_f * n_f).sqrt(),
            phi: n_f.atan2(alpha),
        }
    }

    /// Every distinct mode with `0 < k' ≤ k_max`: `(m, n)` and `(−m, −n)` are
    /// one real wave, so `m > 0`, or `m = 0` and `n > 0`.
    pub(crate) fn modes_within(&self, k_max: f64) -> Vec<Mode> {
        let m_max = (k_max * self.lz_over_r / (2.0 * std::f64::consts::PI)).floor() as i64;
        let n_max = k_max.floor() as i64;
        let mut modes = Vec::new();
        for m in 0..=m_max {
            let n_lo = if m == 0 { 1 } else { -n_max };
            for n in n_lo..=n_max {
                let mode = self.mode(m, n);
                if mode.k <= k_max {
                    modes.push(mode);
                }
            }
        }
        modes
    }

    /// Exact discrete onset: the smallest `|ζ_c(m, n)|` of eq. (12) over the
    /// modes that activity of this sign can destabilise. The enumeration is
    /// complete because `s·ζ_c ≥ h k²/q₀` bounds every mode outside the
    /// searched disc.
    pub fn onset(&self, shell: &Shell, psi: f64, activity: Activity) -> Option<(f64, Mode)> {
        let s = activity.sign();
        let mut k_max = 32.0;
        loop {
            let best = self
                .modes_within(k_max)
                .into_iter()
                .filter(|md| s * (2.0 * (psi - md.phi)).cos() > 0.0)
                .map(|md| (s * shell.onset_of_mode(md.k, md.phi, psi), md))
                .min_by(|a, b| a.0.total_cmp(&b.0));
            match best {
                Some((value, md)) if value * shell.q0 / shell.h_prime <= k_max * k_max => return Some((s * value, md)),
                Some((value, _)) => k_max = (value * shell.q0 / shell.h_prime).sqrt() + 1.0,
                None if k_max > 1e4 => return None,
                None => k_max *= 4.0,
            }
        }
    }

    /// The fastest-growing discrete mode at `(ζ, ψ)`. Complete: outside the
    /// disc `k' ≤ K`, `σ < −hK⁴ + q₀|ζ|K²`, and `K` grows until that bound is
    /// below the best rate found.
    pub fn max_growth(&self, shell: &Shell, zeta: f64, psi: f64) -> (f64, Mode) {
        let bound = |k: f64| -shell.h_prime * k.powi(4) + shell.q0 * zeta.abs() * k * k;
        let mut k_max = (shell.q0 * zeta.abs() / shell.h_prime).sqrt().max(2.0) * 1.05;
        loop {
            let (sigma, md) = self
                .modes_within(k_max)
                .into_iter()
                .map(|md| (shell.growth_rate(md.k, md.phi, zeta, psi), md))
                .max_by(|a, b| a.0.total_cmp(&b.0))
                .expect("the disc k' >= 1 always holds the mode (0, 1)");
            if sigma >= bound(k_max) {
                return (sigma, md);
            }
            k_max *= 1.5;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::onset::onset_continuum;

    fn paper_domain() -> Domain {
        Domain { lz_over_r: 6.14 }
    }

    /// Independent of the enumeration above: every (m, n) in a big box.
    fn brute_onset(d: &Domain, shell: &Shell, psi: f64, s: f64) -> f64 {
        let mut best = f64::INFINITY;
        for m in -80i64..=80 {
            for n in -80i64..=80 {
                if m == 0 && n == 0 {
                    continue;
                }
                let md = d.mode(m, n);
                if s * (2.0 * (psi - md.phi)).cos() > 0.0 {
                    best = best.min(s * shell.onset_of_mode(md.k, md.phi, psi));
                }
            }
        }
        s * best
    }

    #[test]
    fn circumferential_onset_on_a_domain_is_the_n1_mode_exactly() {
        // φ = π/2, k' = n: σ = −h n⁴ − q₀ ζ n² cos 2ψ, so the threshold of the
        // first ring (m = 0, n = 1) is ζ = −h/(q₀ cos 2ψ).
        let shell = Shell::cylinder(1.2e-5, 0.5);
        for (deg, act) in [
            (0.0, Activity::Contractile),
            (20.0, Activity::Contractile),
            (90.0, Activity::Extensile),
            (60.0, Activity::Extensile),
        ] {
            let psi = f64::to_radians(deg);
            let (zc, md) = paper_domain().onset(&shell, psi, act).unwrap();
            let exact = -shell.h_prime / (shell.q0 * (2.0 * psi).cos());
            assert!((zc - exact).abs() <= 1e-12 * exact.abs(), "{deg}: {zc} vs {exact}");
            assert_eq!((md.m, md.n), (0, 1));
            // Just below threshold every mode decays; just above, one grows.
            let below = paper_domain().max_growth(&shell, zc * (1.0 - 1e-6), psi).0;
            let above = paper_domain().max_growth(&shell, zc * (1.0 + 1e-6), psi).0;
            assert!(below < 0.0 && above > 0.0, "{below} {above}");
            // The continuum has no threshold there at all.
            assert!(onset_continuum(&shell, psi, act).zeta_c.abs() < 1e-12);
        }
    }

    #[test]
    fn discrete_onset_agrees_with_brute_force_and_bounds_the_continuum() {
        let shell = Shell::cylinder(1.2e-5, 0.5);
        let d = paper_domain();
        for (deg, act) in [
            (10.0, Activity::Extensile),
            (-30.0, Activity::Extensile),
            (70.0, Activity::Contractile),
        ] {
            let psi = f64::to_radians(deg);
            let (zc, _) = d.onset(&shell, psi, act).unwrap();
            let brute = brute_onset(&d, &shell, psi, act.sign());
            assert!((zc - brute).abs() <= 1e-14 * brute.abs(), "{deg}: {zc} vs {brute}");
            let cont = onset_continuum(&shell, psi, act).zeta_c;
            assert!(
                zc.abs() >= cont.abs() * (1.0 - 1e-12),
                "discrete onset below the continuum infimum"
            );
        }
    }

    #[test]
    fn max_growth_matches_brute_force() {
        let shell = Shell::cylinder(9.157e-6, 1.0 / 2f64.sqrt());
        let d = paper_domain();
        for &(zeta, deg) in &[(0.02, 10.0), (-0.04, 45.0), (0.001, 0.0), (-0.03, 90.0)] {
            let psi = f64::to_radians(deg);
            let (sigma, _) = d.max_growth(&shell, zeta, psi);
            let mut brute = f64::NEG_INFINITY;
            for m in 0i64..=150 {
                for n in -150i64..=150 {
                    if m == 0 && n <= 0 {
                        continue;
                    }
                    let md = d.mode(m, n);
                    brute = brute.max(shell.growth_rate(md.k, md.phi, zeta, psi));
                }
            }
            assert_eq!(sigma, brute, "ζ={zeta} ψ={deg}");
        }
    }
}
