//! Onset activity `ζ_c(ψ)` in the continuum, found numerically by minimising
//! eq. (12) over `k` and `φ` (docs/model.md §5), to be compared with the closed
//! form of eq. (15) ([`Shell::onset_closed_form`]).

use crate::optimise::{brent_minimise, grid_then_brent};
use crate::{wrap_half_turn, Activity, Shell};
use std::f64::consts::FRAC_PI_4;

/// The least unstable-able mode at given `ψ` and sign of activity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Onset {
    /// Smallest `|ζ|` (with the activity's sign) at which some mode grows.
    /// Tends to `0` where circumferential modes are admissible (`φ = ±π/2`,
    /// no stretching cost): "unstable at arbitrarily small activity".
    pub zeta_c: f64,
    /// Angle of the critical wavevector with the axis, in `(−π/2, π/2]`.
    pub phi: f64,
    /// Critical `k' = kR`.
    pub k: f64,
}

/// Grid resolution for the outer scan in `φ`: the admissible interval is
/// `π/2` wide, so `2001` points resolve basins of width `~1e-3` rad, far below
/// the distance of `φ* = 2ψ` from the interval's poles except within `5e-4` rad of
/// `|ψ| = π/4` (where `ζ_c → 0` anyway).
const PHI_GRID: usize = 2001;
/// `k'` bracket of the inner minimisation (log scale). `k*` spans `cos φ / h'^{1/4}`,
/// i.e. `≤ 20` for the paper's `h'`; the lower end lets `k → 0` express the
/// zero-cost circumferential limit.
const LN_K_RANGE: (f64, f64) = (-23.0, 9.5);

/// Minimises `s·ζ_c(k, φ)` over `k` at fixed `φ`; returns `(s·ζ_c, k)`.
/// Infinite where the activity of sign `s` cannot destabilise the wave.
fn min_over_k(shell: &Shell, phi: f64, psi: f64, s: f64) -> (f64, f64) {
    let cos_delta = (2.0 * (psi - phi)).cos();
    if s * cos_delta <= 0.0 {
        return (f64::INFINITY, f64::NAN);
    }
    let m = brent_minimise(
        |u| s * shell.onset_of_mode(u.exp(), phi, psi),
        LN_K_RANGE.0,
        LN_K_RANGE.1,
        1e-12,
    );
    (m.f, m.x.exp())
}

/// Numerical onset: `min over (k, φ) of s·ζ_c(k, φ)` for the activity's sign
/// `s`, with `φ` scanned over the admissible interval (`|φ − ψ| < π/4` extensile,
/// `|φ − ψ − π/2| < π/4` contractile; outside it `cos 2(ψ−φ)` has the wrong sign)
/// and refined by Brent.
pub(crate) fn onset_continuum(shell: &Shell, psi: f64, activity: Activity) -> Onset {
    let s = activity.sign();
    let centre = match activity {
        Activity::Extensile => psi,
        Activity::Contractile => psi + std::f64::consts::FRAC_PI_2,
    };
    let margin = 1e-9;
    let best = grid_then_brent(
        |phi| min_over_k(shell, phi, psi, s).0,
        centre - FRAC_PI_4 + margin,
        centre + FRAC_PI_4 - margin,
        PHI_GRID,
        1e-12,
    );
    let (value, k) = min_over_k(shell, best.x, psi, s);
    Onset {
        zeta_c: s * value,
        phi: wrap_half_turn(best.x),
        k,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Geometry;
    use std::f64::consts::FRAC_PI_2;

    fn paper() -> Shell {
        Shell::cylinder(1.2e-5, 0.5)
    }

    #[test]
    fn extensile_minimiser_finds_phi_star_2psi_and_eq15() {
        // Paper eq. (15): φ* = 2ψ, ζ_c = 4√h cos 2ψ for q₀ = ½, |ψ| < π/4.
        for shell in [paper(), Shell::cylinder(9.157e-6, 1.0 / 2f64.sqrt())] {
            for deg in [-40.0, -30.0, -12.5, 0.0, 3.0, 10.0, 22.5, 35.0, 44.0] {
                let psi = f64::to_radians(deg);
                let o = onset_continuum(&shell, psi, Activity::Extensile);
                let exact = shell.onset_closed_form(psi);
                assert!(
                    (o.zeta_c - exact).abs() <= 1e-8 * exact.abs(),
                    "ψ={deg}: {} vs {exact}",
                    o.zeta_c
                );
                assert!((o.phi - wrap_half_turn(2.0 * psi)).abs() < 1e-4, "ψ={deg}: φ={}", o.phi);
                let k_star = shell.k_star(o.phi);
                assert!((o.k - k_star).abs() < 1e-4 * k_star, "k {} vs k* {k_star}", o.k);
            }
        }
        // 4√h cos 2ψ spelled out once, independent of onset_closed_form.
        let o = onset_continuum(&paper(), 0.2, Activity::Extensile);
        assert!((o.zeta_c - 4.0 * 1.2e-5f64.sqrt() * 0.4f64.cos()).abs() < 1e-10);
    }

    #[test]
    fn contractile_onset_is_the_extensile_one_turned_by_a_quarter() {
        // Symmetry (ζ, ψ) → (−ζ, ψ + π/2) of docs/model.md §5.
        let shell = paper();
        for deg in [-80.0, -33.0, 0.0, 17.0, 44.0, 60.0, 89.0] {
            let psi = f64::to_radians(deg);
            let e = onset_continuum(&shell, psi, Activity::Extensile);
            let c = onset_continuum(&shell, psi + FRAC_PI_2, Activity::Contractile);
            assert!(
                (c.zeta_c + e.zeta_c).abs() <= 1e-12 + 1e-10 * e.zeta_c.abs(),
                "{deg}: {e:?} {c:?}"
            );
            if e.zeta_c.abs() > 1e-6 {
                assert!((wrap_half_turn(c.phi - e.phi)).abs() < 1e-6, "{deg}: {e:?} {c:?}");
            }
        }
    }

    #[test]
    fn circumferential_modes_go_unstable_at_vanishing_activity() {
        // Paper eq. (13): for |ψ| > π/4 extensile (|ψ| < π/4 contractile) the
        // onset is zero, reached by φ = ±π/2 as k → 0.
        let shell = paper();
        for (deg, act) in [
            (50.0, Activity::Extensile),
            (90.0, Activity::Extensile),
            (0.0, Activity::Contractile),
            (-30.0, Activity::Contractile),
        ] {
            let o = onset_continuum(&shell, f64::to_radians(deg), act);
            assert!(o.zeta_c.abs() < 1e-12, "{deg}: {o:?}");
            assert!((o.phi.abs() - FRAC_PI_2).abs() < 1e-5, "{deg}: {o:?}");
            let tiny = 1e-9 * act.sign();
            let (sigma, _) = shell.max_over_k(FRAC_PI_2, tiny, f64::to_radians(deg));
            assert!(sigma > 0.0, "circumferential mode stable at ζ = {tiny}");
        }
    }

    #[test]
    fn flat_plate_onset_is_zero_everywhere() {
        let flat = Shell {
            geometry: Geometry::FlatPlate,
            ..paper()
        };
        for deg in [0.0, 20.0, 70.0] {
            for act in [Activity::Extensile, Activity::Contractile] {
                let o = onset_continuum(&flat, f64::to_radians(deg), act);
                assert!(o.zeta_c.abs() < 1e-12, "{deg} {act:?}: {o:?}");
            }
        }
    }
}
