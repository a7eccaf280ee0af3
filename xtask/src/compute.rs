//! Turning a run spec into stored numbers. The layout of each kind of result
//! file is documented in the README ("Result files"); a test reads them back.

use crate::context::Context;
use crate::pipeline::{provenance, Resolved};
use crate::progress;
use anyhow::Result;
use linear::stability_map::{closed_form_applies, onset_sample_angles, stability_map, Modes};
use linear::{Activity, Geometry};
use spec::RunSpec;
use std::path::PathBuf;
use std::time::Instant;
use store::{ResultWriter, Store, StoreError};

fn activity_name(a: Activity) -> &'static str {
    match a {
        Activity::Extensile => "extensile",
        Activity::Contractile => "contractile",
    }
}

fn geometry_name(g: Geometry) -> &'static str {
    match g {
        Geometry::Cylinder => "cylinder",
        Geometry::FlatPlate => "flat-plate",
    }
}

/// What [`compute_point`] did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Done {
    Computed,
    /// Another process computed it while this one waited for its lock.
    FoundCached,
}

/// Computes point `i` of `r` into the store under the hash's lock (issue
/// 11, item 3), waiting while another process holds it, and returns the
/// result file; if the result appeared meanwhile it is not computed again.
pub fn compute_point(ctx: &Context, store: &Store, r: &Resolved, i: usize, hash: &str) -> Result<(PathBuf, Done)> {
    let _lock = match store.lock(hash, false) {
        Ok(l) => l,
        Err(store::StoreError::Busy { .. }) => {
            ctx.say(format!(
                "{} ({}): another process is computing it; waiting",
                r.label(i),
                &hash[..12]
            ));
            store.lock(hash, true)?
        }
        Err(e) => return Err(e.into()),
    };
    if store.is_cached(hash) {
        return Ok((store.path_of(hash), Done::FoundCached));
    }
    Ok((compute_unlocked(ctx, store, r, i, hash)?, Done::Computed))
}

/// [`compute_point`] for a caller that holds the hash's lock.
pub fn compute_unlocked(ctx: &Context, store: &Store, r: &Resolved, i: usize, hash: &str) -> Result<PathBuf> {
    let spec = &r.experiment.points[i].spec;
    let label = r.label(i);
    let t0 = Instant::now();
    match spec {
        RunSpec::Simulation {
            sim,
            checkpoint_every_steps,
        } => crate::simulate::simulate(ctx, store, r, i, sim, *checkpoint_every_steps),
        _ => {
            let pending = store.begin(hash)?;
            compute_linear(spec, &pending.writer(), &label, ctx.quiet)?;
            Ok(pending.commit(&provenance(ctx, r, i, t0.elapsed().as_secs_f64()))?)
        }
    }
}

/// The shell of eq. (11) as root attributes of a linear result.
fn write_shell(w: &ResultWriter, shell: &linear::Shell) -> Result<(), StoreError> {
    w.attr_f64("/", "h_prime", shell.h_prime)?;
    w.attr_f64("/", "q0", shell.q0)?;
    w.attr_str("/", "geometry", geometry_name(shell.geometry))
}

/// Computes a linear-theory `spec` and writes its datasets and attributes.
pub fn compute_linear(spec: &RunSpec, w: &ResultWriter, label: &str, quiet: bool) -> Result<(), StoreError> {
    match spec {
        RunSpec::Simulation { .. } => unreachable!("simulations go through simulate()"),
        RunSpec::LinearMode {
            shell,
            zeta,
            psi_deg,
            alpha_prime,
            n,
        } => {
            // Eq. (11) at k' = |(α', n)|, φ = atan(n/α'), and the mode's own onset (eq. 12).
            let (k, phi) = (alpha_prime.hypot(*n as f64), (*n as f64).atan2(*alpha_prime));
            let psi = psi_deg.to_radians();
            w.attr_f64("/", "sigma", shell.growth_rate(k, phi, *zeta, psi))?;
            w.attr_f64("/", "k_prime", k)?;
            w.attr_f64("/", "phi", phi)?;
            w.attr_f64("/", "zeta_c_of_mode", shell.onset_of_mode(k, phi, psi))?;
            w.attr_f64("/", "zeta", *zeta)?;
            w.attr_f64("/", "psi_deg", *psi_deg)?;
            w.attr_f64("/", "alpha_prime", *alpha_prime)?;
            w.attr_f64("/", "n", *n as f64)?;
            write_shell(w, shell)?;
        }
        RunSpec::LinearStabilityMap {
            shell,
            activity,
            modes,
            grid,
        } => {
            let pb = progress::bar(grid.psi_count as u64, &format!("{label} map rows"), quiet);
            let map = stability_map(shell, *activity, modes, grid, &|| pb.inc(1));
            pb.finish_and_clear();
            w.array_1d("psi", &map.psi)?;
            w.attr_str("psi", "units", "rad")?;
            w.array_1d("zeta_abs", &map.zeta_abs)?;
            w.attr_str(
                "zeta_abs",
                "units",
                "zeta/E, magnitude; the sign is the activity attribute",
            )?;
            w.array_nd("sigma_max", &[map.psi.len(), map.zeta_abs.len()], &map.sigma_max)?;
            w.attr_str("sigma_max", "units", "sigma*gamma*R^2/(h*E)")?;
            w.array_nd("phi_at_max", &[map.psi.len(), map.zeta_abs.len()], &map.phi_at_max)?;
            w.attr_str("phi_at_max", "units", "rad")?;
            let col = |f: fn(&linear::onset::Onset) -> f64| map.onset.iter().map(f).collect::<Vec<f64>>();
            w.array_1d("onset/zeta_c", &col(|o| o.zeta_c))?;
            w.array_1d("onset/phi", &col(|o| o.phi))?;
            w.array_1d("onset/k", &col(|o| o.k))?;
            w.array_1d("onset/closed_form", &map.onset_closed_form)?;
            let applies: Vec<f64> = map
                .psi
                .iter()
                .map(|&p| f64::from(u8::from(closed_form_applies(p, *activity))))
                .collect();
            w.array_1d("onset/closed_form_applies", &applies)?;
            let angles = onset_sample_angles(*activity);
            let samples: Vec<_> = angles.iter().map(|&p| modes.onset(shell, p, *activity)).collect();
            w.array_1d("onset_samples/psi", &angles)?;
            w.array_1d(
                "onset_samples/zeta_c",
                &samples.iter().map(|o| o.zeta_c).collect::<Vec<_>>(),
            )?;
            w.array_1d("onset_samples/phi", &samples.iter().map(|o| o.phi).collect::<Vec<_>>())?;
            w.array_1d("onset_samples/k", &samples.iter().map(|o| o.k).collect::<Vec<_>>())?;
            w.array_1d(
                "onset_samples/closed_form",
                &angles.iter().map(|&p| shell.onset_closed_form(p)).collect::<Vec<_>>(),
            )?;
            w.attr_str("/", "activity", activity_name(*activity))?;
            w.attr_str(
                "/",
                "modes",
                match modes {
                    Modes::Continuous => "continuous",
                    Modes::Domain(_) => "domain",
                },
            )?;
            if let Modes::Domain(d) = modes {
                w.attr_f64("/", "lz_over_R", d.lz_over_r)?;
            }
            write_shell(w, shell)?;
        }
        RunSpec::LinearSpectrum {
            shell,
            zeta,
            psi_deg,
            phi_count,
        } => {
            let s = linear::spectra::spectrum(shell, *zeta, psi_deg.to_radians(), *phi_count);
            w.array_1d("phi", &s.phi)?;
            w.attr_str("phi", "units", "rad")?;
            w.array_1d("sigma_at_k_star", &s.sigma_at_k_star)?;
            w.attr_str("sigma_at_k_star", "units", "sigma*gamma*R^2/(h*E)")?;
            w.array_1d("sigma_max_over_k", &s.sigma_max_over_k)?;
            w.attr_f64("/", "zeta", *zeta)?;
            w.attr_f64("/", "psi_deg", *psi_deg)?;
            w.attr_f64("/", "peak_phi", s.peak_phi)?;
            w.attr_f64("/", "peak_sigma", s.peak_sigma)?;
            w.attr_f64("/", "phi_star_closed_form", s.phi_star_closed_form)?;
            write_shell(w, shell)?;
        }
    }
    Ok(())
}
