//! Building each figure kind's drawing from stored results and saving it.

use crate::context::Context;
use crate::resolved::Resolved;
use anyhow::Result;
use figures::FigureMeta;
use spec::FigureKind;
use std::path::PathBuf;
use store::Store;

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
    let paths = match fig.kind {
        FigureKind::PolarStabilityMap => figures::save(
            &crate::linear_panels::stability_map(store, r, deps, fig, &title)?,
            &stem,
            &meta,
        )?,
        FigureKind::GrowthSpectra => figures::save(
            &crate::linear_panels::growth_spectra(store, r, fig, &title)?,
            &stem,
            &meta,
        )?,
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
