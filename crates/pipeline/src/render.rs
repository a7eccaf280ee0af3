//! Building each figure kind's drawing from stored results and saving it.

use crate::context::Context;
use crate::resolved::Resolved;
use anyhow::Result;
use figures::FigureMeta;
use spec::{FigureKind, FigureSection};
use std::path::PathBuf;
use store::Store;

/// Bumped when drawing code changes what a figure looks like, so that clean
/// checkouts redraw figures cached by an older version.
pub(crate) const FIGURE_CODE_VERSION: u32 = 8;

/// Digest of everything a figure depends on. In a checkout with uncommitted
/// changes the code itself may differ from any commit, so the key is unique
/// per call and figures are always redrawn.
pub fn figure_key(ctx: &Context, r: &Resolved, deps: &[Resolved]) -> String {
    let labels: Vec<&str> = r.points.iter().map(|p| p.label.as_str()).collect();
    let code = if ctx.build.git_dirty == Some(false) {
        ctx.build.git_commit.clone()
    } else {
        format!("uncommitted {:?}", std::time::SystemTime::now())
    };
    store::content_hash(&serde_json::json!({
        "results": r.hashes(),
        "dependencies": deps.iter().map(Resolved::hashes).collect::<Vec<_>>(),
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
#[derive(Debug)]
pub enum Drawn {
    NoFigure,
    UpToDate(PathBuf, PathBuf),
    Drawn(PathBuf, PathBuf),
}

/// What a figure kind's panel function is given: the experiment's stored
/// results (and those of the experiments it draws besides), its `[figure]`
/// section and its title.
pub struct PanelInput<'a> {
    pub store: &'a Store,
    pub r: &'a Resolved,
    pub deps: &'a [Resolved],
    pub fig: &'a FigureSection,
    pub title: &'a str,
}

/// Draws the experiment's figure unless the files on disk already carry
/// its [`figure_key`] (`force` redraws regardless): the panel of its
/// `figure.kind`. `deps` are the resolved experiments the figure draws
/// besides its own (the simulation markers of a stability map).
pub fn draw(ctx: &Context, store: &Store, r: &Resolved, deps: &[Resolved], force: bool) -> Result<Drawn> {
    let Some(fig) = &r.experiment.figure else {
        return Ok(Drawn::NoFigure);
    };
    match fig.kind {
        FigureKind::PolarStabilityMap => draw_with(ctx, store, r, deps, force, |p| {
            crate::linear_panels::stability_map(p.store, p.r, p.deps, p.fig, p.title)
        }),
        FigureKind::GrowthSpectra => draw_with(ctx, store, r, deps, force, |p| {
            crate::linear_panels::growth_spectra(p.store, p.r, p.fig, p.title)
        }),
        FigureKind::ModeRender => draw_with(ctx, store, r, deps, force, |p| {
            crate::panels::mode_render(p.store, p.r, p.fig, p.title)
        }),
        FigureKind::SurfaceRender => draw_with(ctx, store, r, deps, force, |p| {
            crate::panels::surface_render(p.store, p.r, p.fig, p.title)
        }),
        FigureKind::OrientationSeries => draw_with(ctx, store, r, deps, force, |p| {
            crate::panels::orientation_series(p.store, p.r, p.fig, p.title)
        }),
        FigureKind::Kymograph => draw_with(ctx, store, r, deps, force, |p| {
            crate::panels::kymograph(p.store, p.r, p.fig, p.title)
        }),
        FigureKind::StateDiagram => draw_with(ctx, store, r, deps, force, |p| {
            crate::panels::state_diagram(p.store, p.r, p.fig, p.title)
        }),
    }
}

/// [`draw`] with a given panel: the up-to-date check, the title, the
/// provenance and the PNG and SVG are the same for every figure kind; a new
/// kind brings only its panel (docs/architecture.md, "Extending").
pub fn draw_with<D: figures::Drawing>(
    ctx: &Context,
    store: &Store,
    r: &Resolved,
    deps: &[Resolved],
    force: bool,
    panel: impl FnOnce(&PanelInput) -> Result<D>,
) -> Result<Drawn> {
    let Some(fig) = &r.experiment.figure else {
        return Ok(Drawn::NoFigure);
    };
    let stem = ctx.figure_stem(&r.experiment.id, &r.experiment.profile);
    let key = figure_key(ctx, r, deps);
    if !force && figures::output::up_to_date(&stem, &key) {
        let file = |ext| figures::output::file(&stem, figures::Style::Paper, ext);
        return Ok(Drawn::UpToDate(file("png"), file("svg")));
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
        hashes: r.hashes(),
        software: format!(
            "active-shell xtask {} ({})",
            ctx.build.crate_version, ctx.build.rustc_version
        ),
        commit: ctx.build.git_commit.clone(),
        dirty: ctx.build.git_dirty != Some(false),
        manifest_digest: store::sha256_hex(r.experiment.manifest_text.as_bytes()),
        created_utc: store::provenance::now_utc(),
        figure_key: key,
    };
    let input = PanelInput {
        store,
        r,
        deps,
        fig,
        title: &title,
    };
    ctx.control.check()?;
    let drawing = panel(&input)?;
    let (png, svg) = figures::output::save_unless(&drawing, &stem, &meta, &|| ctx.control.interrupted().is_some())?;
    Ok(Drawn::Drawn(png, svg))
}
