//! Building each figure kind's drawing from stored results and saving it.

use crate::context::Context;
use crate::resolved::Resolved;
use anyhow::{bail, Result};
use figures::polar_map::{LabelledPoint, PolarMap};
use figures::spectra::{Spectra, SpectrumCurve};
use figures::style::{parse_hex, sci, STABLE, UNSTABLE};
use figures::FigureMeta;
use spec::{FigureKind, RunSpec};
use std::path::PathBuf;
use store::Store;

fn q0_text(q0: f64) -> String {
    if (q0 - 0.5).abs() < 1e-15 {
        "½".into()
    } else if (q0 - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-15 {
        "1/√2".into()
    } else {
        format!("{q0}")
    }
}

/// Bumped when drawing code changes what a figure looks like, so that clean
/// checkouts redraw figures cached by an older version.
pub const FIGURE_CODE_VERSION: u32 = 1;

/// Digest of everything a figure depends on. In a checkout with uncommitted
/// changes the code itself may differ from any commit, so the key is unique
/// per call and figures are always redrawn.
pub fn figure_key(ctx: &Context, r: &Resolved, deps: &[Resolved]) -> String {
    let labels: Vec<String> = (0..r.hashes.len()).map(|i| r.label(i)).collect();
    let code = if ctx.build.git_dirty == Some(false) {
        ctx.build.git_commit.clone()
    } else {
        format!("uncommitted {:?}", std::time::SystemTime::now())
    };
    store::content_hash(&serde_json::json!({
        "results": r.hashes,
        "dependencies": deps.iter().map(|d| &d.hashes).collect::<Vec<_>>(),
        "labels": labels,
        "figure": r.experiment.figure,
        "title": r.experiment.title,
        "profile": r.experiment.profile,
        "figure_code_version": FIGURE_CODE_VERSION,
        "crate_version": ctx.build.crate_version,
        "code": code,
    }))
}

/// What [`draw`] did.
pub enum Drawn {
    NoFigure,
    UpToDate(PathBuf, PathBuf),
    Drawn(PathBuf, PathBuf),
}

/// Draws the experiment's figure unless the files on disk already carry
/// its [`figure_key`] (`force` redraws regardless).
/// `deps` are the resolved experiments the figure draws besides its own
/// (the simulation markers of a stability map).
pub fn draw(ctx: &Context, store: &Store, r: &Resolved, deps: &[Resolved], force: bool) -> Result<Drawn> {
    let Some(fig) = &r.experiment.figure else {
        return Ok(Drawn::NoFigure);
    };
    let stem = ctx.figure_stem(&r.experiment.id, &r.experiment.profile);
    let key = figure_key(ctx, r, deps);
    if !force && figures::output::up_to_date(&stem, &key) {
        return Ok(Drawn::UpToDate(stem.with_extension("png"), stem.with_extension("svg")));
    }
    let title = fig
        .title
        .clone()
        .or_else(|| r.experiment.title.clone())
        .unwrap_or_else(|| r.experiment.id.clone());
    let meta = FigureMeta {
        experiment_id: r.experiment.id.clone(),
        title: title.clone(),
        profile: r.experiment.profile.clone(),
        hashes: r.hashes.clone(),
        software: format!(
            "active-shell xtask {} ({}, commit {})",
            ctx.build.crate_version, ctx.build.rustc_version, ctx.build.git_commit
        ),
        figure_key: key,
    };
    let short: Vec<&str> = r.hashes.iter().map(|h| &h[..10]).collect();
    let paths = match fig.kind {
        FigureKind::PolarStabilityMap => {
            let (
                RunSpec::LinearStabilityMap {
                    shell,
                    activity,
                    modes,
                    grid,
                },
                Some(hash),
            ) = (&r.experiment.points[0].spec, r.hashes.first())
            else {
                bail!(
                    "{}: a polar-stability-map figure needs one stability-map result",
                    r.experiment.id
                )
            };
            let res = store.open_result(hash)?;
            let stored = results::linear::StabilityMap::read(&res)?;
            let (sigma, zc, cf, applies) = (
                &stored.sigma_max,
                &stored.onset.zeta_c,
                &stored.onset.closed_form,
                &stored.closed_form_applies,
            );
            let sign = activity.sign();
            let q0 = q0_text(shell.q0);
            let psi_cells = &stored.psi;
            let markers = deps
                .first()
                .map(|d| crate::panels::markers(store, d, *activity, psi_cells))
                .transpose()?;
            let footer = markers.as_ref().map(|m| m.notes.clone()).unwrap_or_default();
            let map = PolarMap {
                title,
                notes: vec![
                    format!("h′ = {}, q₀ = {q0}", sci(shell.h_prime)),
                    format!(
                        "{} (ζ {} 0)",
                        if sign > 0.0 { "extensile" } else { "contractile" },
                        if sign > 0.0 { ">" } else { "<" }
                    ),
                    match modes {
                        linear::stability_map::Modes::Continuous => "modes: continuum (k, φ)".into(),
                        linear::stability_map::Modes::Domain(d) => {
                            format!("modes: α = 2πm/Lz, Lz/R = {}", d.lz_over_r)
                        }
                    },
                    format!("grid: {} ψ × {} |ζ| cells", grid.psi_count, grid.zeta_count),
                    format!("profile: {}", r.experiment.profile),
                    format!("result: {}…", short[0]),
                ],
                footer,
                width: fig.width.unwrap_or(1500),
                height: fig.height.unwrap_or(if deps.is_empty() { 1100 } else { 1400 }),
                psi: stored.psi.clone(),
                zeta_abs: stored.zeta_abs.clone(),
                unstable: sigma.iter().map(|&s| s > 0.0).collect(),
                onset_numeric: zc.iter().map(|z| (sign * z).max(0.0)).collect(),
                onset_closed_form: cf.iter().zip(applies).map(|(&c, &a)| a.then_some(sign * c)).collect(),
                closed_form_label: if shell.q0 == 0.5 {
                    "eq. (15): ζc = 4√h′ cos 2ψ".into()
                } else {
                    format!("eq. (15): ζc = 2√h′ cos 2ψ / q₀, q₀ = {q0}")
                },
                points: fig
                    .markers
                    .iter()
                    .map(|m| LabelledPoint {
                        label: m.label.clone(),
                        zeta_abs: m.zeta.abs(),
                        psi: m.psi_deg.unwrap_or_default().to_radians(),
                    })
                    .collect(),
                simulations: markers.as_ref().map(|m| m.markers.clone()).unwrap_or_default(),
                runs_boundary: markers.as_ref().map(|m| (m.boundary.clone(), m.boundary_label.clone())),
                stable_color: fig.stable_color.as_deref().and_then(parse_hex).unwrap_or(STABLE),
                unstable_color: fig.unstable_color.as_deref().and_then(parse_hex).unwrap_or(UNSTABLE),
            };
            figures::save(&map, &stem, &meta)?
        }
        FigureKind::GrowthSpectra => {
            let mut curves = vec![];
            let mut params = String::new();
            for (i, (point, hash)) in r.experiment.points.iter().zip(&r.hashes).enumerate() {
                let RunSpec::LinearSpectrum {
                    shell, zeta, psi_deg, ..
                } = &point.spec
                else {
                    bail!("{}: a growth-spectra figure needs spectrum results", r.experiment.id)
                };
                params = format!("h′ = {}, q₀ = {}", sci(shell.h_prime), q0_text(shell.q0));
                let sp = results::linear::Spectrum::read(&store.open_result(hash)?)?;
                let zc = shell.onset_closed_form(psi_deg.to_radians());
                curves.push(SpectrumCurve {
                    label: format!("{}: ζ = {zeta:+.4} ({:.2} ζc), ψ = {psi_deg}°", r.label(i), zeta / zc),
                    phi_deg: sp.phi.iter().map(|p| p.to_degrees()).collect(),
                    sigma: sp.sigma_at_k_star,
                    phi_star_deg: sp.phi_star_closed_form.to_degrees(),
                    peak_phi_deg: sp.peak_phi.to_degrees(),
                    peak_sigma: sp.peak_sigma,
                });
            }
            let spectra = Spectra {
                title,
                footer: format!(
                    "k*² = cos²φ/√h′, {params}; profile {}\nresults {}",
                    r.experiment.profile,
                    short.join(" ")
                ),
                width: fig.width.unwrap_or(1400),
                height: fig.height.unwrap_or(1300),
                curves,
            };
            figures::save(&spectra, &stem, &meta)?
        }
        FigureKind::ModeRender => figures::save(&crate::panels::mode_render(store, r, fig, &title)?, &stem, &meta)?,
        FigureKind::SurfaceRender => {
            figures::save(&crate::panels::surface_render(store, r, fig, &title)?, &stem, &meta)?
        }
        FigureKind::OrientationSeries => {
            figures::save(&crate::panels::orientation_series(store, r, fig, &title)?, &stem, &meta)?
        }
        FigureKind::Kymograph => figures::save(&crate::panels::kymograph(store, r, fig, &title)?, &stem, &meta)?,
        FigureKind::StateDiagram => figures::save(&crate::panels::state_diagram(store, r, fig, &title)?, &stem, &meta)?,
    };
    Ok(Drawn::Drawn(paths.0, paths.1))
}
