//! Turning a run spec into stored numbers, in the layout of the `results`
//! crate (docs/results.md, "Result files").

use crate::context::Context;
use crate::job::Job;
use anyhow::Result;
use linear::stability_map::{closed_form_applies, onset_sample_angles, stability_map, Modes};
use linear::{Activity, Geometry};
use results::linear::{LinearMode, MapAttrs, Onset, ShellAttrs, Spectrum, SpectrumAttrs, StabilityMap};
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

/// What [`compute_job`] did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Done {
    Computed,
    /// Another process computed it while this one waited for its lock.
    FoundCached,
}

/// Computes `job` into the store under its hash's lock, waiting while another process holds it, and returns the result
/// file; if the result appeared meanwhile it is not computed again (unless
/// the job asks to recompute: `--force`).
pub(crate) fn compute_job(ctx: &Context, store: &Store, job: &Job) -> Result<(PathBuf, Done)> {
    let hash = &job.hash;
    let lock = match store.lock(hash, false) {
        Ok(l) => l,
        Err(store::StoreError::Busy { .. }) => {
            ctx.say(format!(
                "{} ({}): another process is computing it; waiting",
                job.label,
                &hash[..12]
            ));
            store.lock(hash, true)?
        }
        Err(e) => return Err(e.into()),
    };
    if !job.recompute && served_locked(store, hash, &lock) {
        return Ok((store.path_of(hash), Done::FoundCached));
    }
    Ok((compute_locked(ctx, store, &lock, job)?, Done::Computed))
}

/// [`compute_job`] for a caller that holds the hash's lock: `_held` is
/// the proof (the run's work directory has no lock of its own).
pub(crate) fn compute_locked(
    ctx: &Context,
    store: &Store,
    _held: &store::lock::HashLock,
    job: &Job,
) -> Result<PathBuf> {
    let t0 = Instant::now();
    match &job.spec {
        RunSpec::Simulation { sim } => crate::simulate::simulate(ctx, store, job, sim),
        spec => {
            let pending = store.begin(&job.hash)?;
            compute_linear(spec, &pending.writer(), &job.label, ctx.control.display.as_ref())?;
            Ok(pending.commit(&job.provenance(ctx, t0.elapsed().as_secs_f64()))?)
        }
    }
}

fn shell_attrs(shell: &linear::Shell) -> ShellAttrs {
    ShellAttrs {
        h_prime: shell.h_prime,
        q0: shell.q0,
        geometry: geometry_name(shell.geometry).into(),
    }
}

/// Computes a linear-theory `spec` and writes it in the layout of
/// [`results::linear`].
pub(crate) fn compute_linear(
    spec: &RunSpec,
    w: &ResultWriter,
    label: &str,
    display: &dyn crate::Display,
) -> Result<(), StoreError> {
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
            LinearMode {
                sigma: shell.growth_rate(k, phi, *zeta, psi),
                k_prime: k,
                phi,
                zeta_c_of_mode: shell.onset_of_mode(k, phi, psi),
                zeta: *zeta,
                psi_deg: *psi_deg,
                alpha_prime: *alpha_prime,
                n: *n,
                shell: shell_attrs(shell),
            }
            .write(w)
        }
        RunSpec::LinearStabilityMap {
            shell,
            activity,
            modes,
            grid,
        } => map_result(shell, *activity, modes, grid, label, display).write(w),
        RunSpec::LinearSpectrum {
            shell,
            zeta,
            psi_deg,
            phi_count,
        } => {
            let s = linear::spectra::spectrum(shell, *zeta, psi_deg.to_radians(), *phi_count);
            Spectrum {
                phi: s.phi,
                sigma_at_k_star: s.sigma_at_k_star,
                sigma_max_over_k: s.sigma_max_over_k,
                attrs: SpectrumAttrs {
                    zeta: *zeta,
                    psi_deg: *psi_deg,
                    peak_phi: s.peak_phi,
                    peak_sigma: s.peak_sigma,
                    phi_star_closed_form: s.phi_star_closed_form,
                    shell: shell_attrs(shell),
                },
            }
            .write(w)
        }
    }
}

/// Fig. 1d/1e: the stability map on its polar grid with the onset curves,
/// numerical and closed-form, and the onset at the sample angles.
fn map_result(
    shell: &linear::Shell,
    activity: Activity,
    modes: &Modes,
    grid: &linear::stability_map::MapGrid,
    label: &str,
    display: &dyn crate::Display,
) -> StabilityMap {
    let rows = display.count(grid.psi_count as u64, &format!("{label} map rows"));
    let map = stability_map(shell, activity, modes, grid, &|| rows.inc(1));
    rows.finish();
    let col = |v: &[linear::onset::Onset], f: fn(&linear::onset::Onset) -> f64| v.iter().map(f).collect::<Vec<f64>>();
    let angles = onset_sample_angles(activity);
    let samples: Vec<_> = angles.iter().map(|&p| modes.onset(shell, p, activity)).collect();
    StabilityMap {
        onset: Onset {
            zeta_c: col(&map.onset, |o| o.zeta_c),
            phi: col(&map.onset, |o| o.phi),
            k: col(&map.onset, |o| o.k),
            closed_form: map.onset_closed_form.clone(),
        },
        closed_form_applies: map.psi.iter().map(|&p| closed_form_applies(p, activity)).collect(),
        samples: Onset {
            zeta_c: col(&samples, |o| o.zeta_c),
            phi: col(&samples, |o| o.phi),
            k: col(&samples, |o| o.k),
            closed_form: angles.iter().map(|&p| shell.onset_closed_form(p)).collect(),
        },
        samples_psi: angles,
        attrs: MapAttrs {
            activity: activity_name(activity).into(),
            modes: match modes {
                Modes::Continuous => "continuous",
                Modes::Domain(_) => "domain",
            }
            .into(),
            lz_over_r: match modes {
                Modes::Domain(d) => Some(d.lz_over_r),
                Modes::Continuous => None,
            },
            shell: shell_attrs(shell),
        },
        psi: map.psi,
        zeta_abs: map.zeta_abs,
        sigma_max: map.sigma_max,
        phi_at_max: map.phi_at_max,
    }
}

/// [`served_from_cache`] for the holder of the hash's lock: a process that
/// waited for it finds the result done (or damaged: then said, and not served).
pub(crate) fn served_locked(store: &Store, hash: &str, held: &store::lock::HashLock) -> bool {
    match store.usable_locked(hash, held) {
        Ok(usable) => usable,
        Err(e) => {
            eprintln!("{e}; recomputing it");
            false
        }
    }
}

/// Whether the result of `hash` may be served: present and intact (its
/// digest checked once per process, [`Store::usable`]). A damaged one is
/// moved to the quarantine, said on stderr, and is not served.
pub(crate) fn served_from_cache(store: &Store, hash: &str) -> bool {
    match store.usable(hash) {
        Ok(usable) => usable,
        Err(e) => {
            eprintln!("{e}; recomputing it");
            false
        }
    }
}
