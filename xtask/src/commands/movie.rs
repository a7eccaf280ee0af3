//! `movie`: an animation of a run's saved frames (see [`pipeline::movie`]).

use crate::flags::MovieArgs;
use anyhow::Result;
use pipeline::context::Context;
use pipeline::point::one_simulation_point;
use std::path::PathBuf;
use store::Store;

pub fn run(ctx: &Context, a: MovieArgs) -> Result<i32> {
    movie(ctx, &a.experiment, a.point.as_deref(), &a.profile, a.fps, a.out, a.apng)
}

/// `cargo xtask movie`: computes the point's run if it is missing, then
/// writes the animation.
fn movie(
    ctx: &Context,
    experiment: &str,
    point: Option<&str>,
    profile: &str,
    fps: u32,
    out: Option<PathBuf>,
    apng: bool,
) -> Result<i32> {
    let store = Store::open(&ctx.cache)?;
    if let Some(o) = &out {
        store::refuse_inside(&ctx.cache, o)?;
    }
    let found = one_simulation_point(ctx, &store, "movie", experiment, point, profile)?;
    let r = &found.resolved;
    let format = if apng {
        pipeline::movie::Format::Apng
    } else {
        pipeline::movie::available_format()
    };
    let stem = match point {
        Some(p) => format!(
            "{}-{}",
            r.experiment.id,
            p.replace(|c: char| !c.is_ascii_alphanumeric() && c != '-' && c != '.', "_")
        ),
        None => r.experiment.id.clone(),
    };
    // Not `with_extension`: a point label may hold dots (`lambda=-0.05`).
    let out = out.unwrap_or_else(|| {
        let mut p = ctx.figure_stem(&stem, &r.experiment.profile).into_os_string();
        p.push(format!(".{}", format.extension()));
        PathBuf::from(p)
    });
    let res = store.open_result(found.hash())?;
    let a = pipeline::analyse::analyse(&res)?;
    let text = pipeline::movie::MovieText {
        title: {
            let title = r.experiment.title.clone().unwrap_or_else(|| r.experiment.id.clone());
            if found.label() == r.experiment.id {
                title
            } else {
                format!("{title} ({})", found.label())
            }
        },
        notes: vec![
            pipeline::panels::run_line(&found.sim, &r.experiment.profile),
            format!(
                "classified at the end: {} ({})",
                analysis::states::Category::of(&a.classification).info().name,
                a.classification.reason
            ),
        ],
        comment: format!(
            "active-shell {} commit {}; experiment {} point {} profile {}; result {}",
            ctx.build.crate_version,
            ctx.build.git_commit,
            r.experiment.id,
            found.label(),
            r.experiment.profile,
            found.hash()
        ),
    };
    let n = pipeline::movie::write(&res, &text, &out, format, fps, &ctx.control)?;
    println!("{}", out.display());
    ctx.say(format!(
        "{}: {n} frames at {fps} fps → {}",
        found.label(),
        out.display()
    ));
    Ok(0)
}
