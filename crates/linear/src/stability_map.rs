//! Polar stability maps (paper Fig. 1d/1e): the numerical maximum growth rate
//! on a `(ψ, |ζ|)` grid for one sign of activity, the numerical onset curve
//! beside the closed form of eq. (15), and the onset at sixteen sample angles
//! used as regression observables.

use crate::domain::Domain;
use crate::onset::{onset_continuum, Onset};
use crate::spectra::max_growth_continuum;
use crate::{Activity, Shell};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// Which modes exist: the continuum of eq. (11), or those of a periodic domain.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Modes {
    Continuous,
    Domain(Domain),
}

impl Modes {
    /// `(σ_max, φ at max)` over the modes at `(ζ, ψ)`.
    pub fn max_growth(&self, shell: &Shell, zeta: f64, psi: f64) -> (f64, f64) {
        match self {
            Modes::Continuous => max_growth_continuum(shell, zeta, psi),
            Modes::Domain(d) => {
                let (s, md) = d.max_growth(shell, zeta, psi);
                (s, md.phi)
            }
        }
    }

    /// Numerical onset over the modes; `NaN` if no mode can be destabilised.
    pub fn onset(&self, shell: &Shell, psi: f64, activity: Activity) -> Onset {
        match self {
            Modes::Continuous => onset_continuum(shell, psi, activity),
            Modes::Domain(d) => match d.onset(shell, psi, activity) {
                Some((zeta_c, md)) => Onset {
                    zeta_c,
                    phi: md.phi,
                    k: md.k,
                },
                None => Onset {
                    zeta_c: f64::NAN,
                    phi: f64::NAN,
                    k: f64::NAN,
                },
            },
        }
    }
}

/// Resolution of a map. Cells are centred (`ψ_i = (i + ½)·2π/n`,
/// `|ζ|_j = (j + ½)·ζ_max/m`) so no sample sits on a lobe edge `|ψ| = π/4`,
/// where `ζ_c` is exactly zero and relative errors are meaningless.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MapGrid {
    pub psi_count: usize,
    pub zeta_max: f64,
    pub zeta_count: usize,
}

impl MapGrid {
    pub fn psi(&self) -> Vec<f64> {
        (0..self.psi_count)
            .map(|i| (i as f64 + 0.5) * 2.0 * PI / self.psi_count as f64)
            .collect()
    }
    pub fn zeta_abs(&self) -> Vec<f64> {
        (0..self.zeta_count)
            .map(|j| (j as f64 + 0.5) * self.zeta_max / self.zeta_count as f64)
            .collect()
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct StabilityMap {
    pub psi: Vec<f64>,
    pub zeta_abs: Vec<f64>,
    /// `σ_max(ψ_i, s·|ζ|_j)`, row-major `[psi][zeta]`.
    pub sigma_max: Vec<f64>,
    /// Wavevector angle of the fastest mode, same layout.
    pub phi_at_max: Vec<f64>,
    /// Numerical onset at every `ψ_i`.
    pub onset: Vec<Onset>,
    /// Eq. (15) generalised to `q₀`, at every `ψ_i`, where it applies or not
    /// (see [`closed_form_applies`]).
    pub onset_closed_form: Vec<f64>,
}

/// Whether eq. (15) is the onset at `ψ` for this sign: inside the lobes
/// `|ψ| < π/4` (extensile) or `|ψ − π/2| < π/4` (contractile), modulo `π`.
pub fn closed_form_applies(psi: f64, activity: Activity) -> bool {
    let centre = match activity {
        Activity::Extensile => 0.0,
        Activity::Contractile => FRAC_PI_2,
    };
    crate::wrap_half_turn(psi - centre).abs() < FRAC_PI_4
}

/// Computes the map in parallel over `ψ` rows; `on_row` is called once per
/// finished row (for progress reporting). Row order does not affect results.
pub fn stability_map(
    shell: &Shell,
    activity: Activity,
    modes: &Modes,
    grid: &MapGrid,
    on_row: &(dyn Fn() + Sync),
) -> StabilityMap {
    let psi = grid.psi();
    let zeta_abs = grid.zeta_abs();
    let s = activity.sign();
    let rows: Vec<(Vec<(f64, f64)>, Onset)> = psi
        .par_iter()
        .map(|&p| {
            let row = zeta_abs.iter().map(|&z| modes.max_growth(shell, s * z, p)).collect();
            let onset = modes.onset(shell, p, activity);
            on_row();
            (row, onset)
        })
        .collect();
    let mut sigma_max = Vec::with_capacity(psi.len() * zeta_abs.len());
    let mut phi_at_max = Vec::with_capacity(psi.len() * zeta_abs.len());
    let mut onset = Vec::with_capacity(psi.len());
    for (row, o) in rows {
        for (sg, ph) in row {
            sigma_max.push(sg);
            phi_at_max.push(ph);
        }
        onset.push(o);
    }
    let onset_closed_form = psi.iter().map(|&p| shell.onset_closed_form(p)).collect();
    StabilityMap {
        psi,
        zeta_abs,
        sigma_max,
        phi_at_max,
        onset,
        onset_closed_form,
    }
}

/// Number of regression sample angles.
pub(crate) const ONSET_SAMPLES: usize = 16;

/// Sample angles spread evenly over the open lobe where eq. (15) applies:
/// `ψ_i = c − π/4 + (i + ½)·(π/2)/16` with `c = 0` (extensile) or `π/2`.
pub fn onset_sample_angles(activity: Activity) -> Vec<f64> {
    let centre = match activity {
        Activity::Extensile => 0.0,
        Activity::Contractile => FRAC_PI_2,
    };
    (0..ONSET_SAMPLES)
        .map(|i| centre - FRAC_PI_4 + (i as f64 + 0.5) * FRAC_PI_2 / ONSET_SAMPLES as f64)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn map_sign_matches_the_numerical_onset_and_quarter_turn_symmetry() {
        let shell = Shell::cylinder(1.2e-5, 0.5);
        let grid = MapGrid {
            psi_count: 72,
            zeta_max: 0.03,
            zeta_count: 30,
        };
        let ext = stability_map(&shell, Activity::Extensile, &Modes::Continuous, &grid, &|| {});
        let con = stability_map(&shell, Activity::Contractile, &Modes::Continuous, &grid, &|| {});
        let nz = grid.zeta_count;
        for (i, o) in ext.onset.iter().enumerate() {
            for (j, &z) in ext.zeta_abs.iter().enumerate() {
                let unstable = ext.sigma_max[i * nz + j] > 0.0;
                assert_eq!(unstable, z > o.zeta_c, "ψ={} |ζ|={z} onset={}", ext.psi[i], o.zeta_c);
                // 72 cells of 5°: ψ + 90° is exactly 18 cells on.
                let i2 = (i + 18) % grid.psi_count;
                let (a, b) = (ext.sigma_max[i * nz + j], con.sigma_max[i2 * nz + j]);
                assert!((a - b).abs() <= 1e-12 * (1.0 + a.abs()), "{a} vs {b}");
            }
            if closed_form_applies(ext.psi[i], Activity::Extensile) {
                let cf = ext.onset_closed_form[i];
                assert!((o.zeta_c - cf).abs() <= 1e-8 * cf.abs());
            } else {
                assert!(o.zeta_c.abs() < 1e-12);
            }
        }
    }

    #[test]
    fn sample_angles_lie_inside_the_lobes() {
        for act in [Activity::Extensile, Activity::Contractile] {
            let a = onset_sample_angles(act);
            assert_eq!(a.len(), ONSET_SAMPLES);
            assert!(a.iter().all(|&p| closed_form_applies(p, act)));
        }
    }
}
