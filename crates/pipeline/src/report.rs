//! The gallery of a reproduction: one static HTML page
//! beside a profile's figures, every panel with the paper's caption for it,
//! its manifest, the classifier's verdict on its runs, its regression
//! status, the commit, the run hashes with links to their `.h5` and `.xmf`
//! files, the runs' wall times, and the movies where they exist. No network
//! and no external assets: a page that opens from disk anywhere. The page
//! checks itself on load (every image and video decoded) and records the
//! result on its root element, which the browser test reads.

use crate::catalog::Catalog;
use crate::context::Context;
use crate::regression::RegressionFile;
use crate::resolved::{resolve_set, Resolved};
use anyhow::{Context as _, Result};
use std::fmt::Write as _;
use std::path::{Component, Path, PathBuf};
use store::Store;

/// One panel of the gallery.
struct Panel {
    id: String,
    title: String,
    panel: Option<String>,
    manifest: PathBuf,
    png: PathBuf,
    svg: PathBuf,
    movies: Vec<PathBuf>,
    runs: Vec<RunRow>,
    regression: String,
}

struct RunRow {
    label: String,
    hash: String,
    h5: Option<PathBuf>,
    xmf: Option<PathBuf>,
    wall_s: Option<f64>,
    verdict: Option<String>,
}

/// Where the gallery of `profile` goes: beside that profile's figures.
pub(crate) fn index_path(ctx: &Context, profile: &str) -> PathBuf {
    ctx.figure_stem("index", profile).with_extension("html")
}

/// Writes the gallery of every experiment with a figure; returns its path
/// and the number of panels whose figure is missing.
pub fn write(ctx: &Context, profile: &str) -> Result<(PathBuf, usize)> {
    let catalog = Catalog::load(&ctx.experiments)?;
    let store = Store::open(&ctx.cache)?;
    let index = index_path(ctx, profile);
    let dir = index.parent().expect("a file in a directory").to_path_buf();
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut panels = vec![];
    for m in &catalog.manifests {
        let r = resolve_set(m, profile, &ctx.overrides)?;
        if r.experiment.figure.is_some() {
            panels.push(panel(ctx, &store, &r)?);
        }
    }
    let missing = panels.iter().filter(|p| !p.png.is_file()).count();
    let html = page(ctx, profile, &dir, &panels);
    ctx.control.check()?;
    durable::write(&index, html.as_bytes())?;
    Ok((index, missing))
}

fn panel(ctx: &Context, store: &Store, r: &Resolved) -> Result<Panel> {
    let e = &r.experiment;
    let stem = ctx.figure_stem(&e.id, &e.profile);
    let mut runs = vec![];
    for p in &r.points {
        let h = &p.hash;
        let cached = store.is_cached(h);
        let res = cached.then(|| store.open_result(h)).transpose()?;
        let wall_s = res.as_ref().and_then(|x| x.attr_f64("wall_time_s").ok());
        let verdict = match (&res, &p.spec) {
            (Some(res), spec::RunSpec::Simulation { .. }) => {
                Some(crate::analyse::analyse(res).map_or_else(|e| format!("not analysed: {e:#}"), |a| verdict(&a)))
            }
            _ => None,
        };
        // Linked only as the intact result gives it (rewritten if not).
        let xmf = store.xdmf_path(h);
        let xmf_ok = res.is_some() && crate::xdmf::ensure_fields_xdmf(store, h).is_ok();
        runs.push(RunRow {
            label: p.label.clone(),
            hash: h.clone(),
            h5: cached.then(|| store.path_of(h)),
            xmf: (xmf_ok && xmf.is_file()).then_some(xmf),
            wall_s,
            verdict,
        });
    }
    Ok(Panel {
        id: e.id.clone(),
        title: e.title.clone().unwrap_or_else(|| e.id.clone()),
        panel: e.paper_figure.clone(),
        manifest: e.manifest_path.clone(),
        png: figures::output::file(&stem, figures::Style::Paper, "png"),
        svg: figures::output::file(&stem, figures::Style::Paper, "svg"),
        movies: movies(&stem, &e.id),
        regression: regression_status(ctx, store, r),
        runs,
    })
}

fn verdict(a: &crate::analyse::RunAnalysis) -> String {
    let c = &a.classification;
    // The category of the one table of states (analysis::states), as the
    // diagrams and the kymograph name it; for "not settled by T" the reason
    // begins with its kind (drifting, evolving, irregular).
    let name = analysis::states::Category::of(c).info().name;
    format!("{name}: {}", c.reason)
}

/// The movies `cargo xtask movie` wrote for this experiment (`<id>.mp4`,
/// `<id>-<point>.apng`, …) beside its figure.
fn movies(stem: &Path, id: &str) -> Vec<PathBuf> {
    let Some(dir) = stem.parent() else { return vec![] };
    let Ok(entries) = std::fs::read_dir(dir) else {
        return vec![];
    };
    let mut out: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or_default();
            let ext = p.extension().and_then(|x| x.to_str()).unwrap_or_default();
            let base = name.strip_suffix(&format!(".{ext}")).unwrap_or(name);
            matches!(ext, "mp4" | "apng") && (base == id || base.starts_with(&format!("{id}-")))
        })
        .collect();
    out.sort();
    out
}

/// The regression check of the cached results, in words.
fn regression_status(ctx: &Context, store: &Store, r: &Resolved) -> String {
    let path = ctx.regression_file(&r.experiment.id);
    let Ok(expected) = RegressionFile::read(&path) else {
        return "no regression data".into();
    };
    if expected.profile != r.experiment.profile {
        return format!("regression data is for profile {}", expected.profile);
    }
    if r.points.iter().any(|p| !store.is_cached(&p.hash)) {
        return "results not all computed".into();
    }
    match crate::observables::observables(r, store) {
        Ok(obs) => {
            let rows = crate::regression::check(&expected, &obs);
            let bad = rows.iter().filter(|x| !x.pass).count();
            if bad == 0 {
                format!("pass: {} of {} quantities", rows.len(), rows.len())
            } else {
                format!("FAIL: {bad} of {} quantities", rows.len())
            }
        }
        Err(e) => format!("not checked: {e:#}"),
    }
}

/// Links to the files of both figure styles beside the paper PNG that
/// exist: `paper: PNG · SVG · PDF; annotated (parameters, hashes): …`.
fn style_links(paper_png: &Path, rel: &dyn Fn(&Path) -> String) -> String {
    let stem = paper_png.with_extension("");
    figures::Style::ALL
        .iter()
        .map(|&style| {
            let links: Vec<String> = figures::output::EXTENSIONS
                .iter()
                .map(|ext| figures::output::file(&stem, style, ext))
                .filter(|f| f.is_file())
                .map(|f| {
                    let ext = f
                        .extension()
                        .map(|e| e.to_string_lossy().to_uppercase())
                        .unwrap_or_default();
                    format!("<a href=\"{}\">{ext}</a>", rel(&f))
                })
                .collect();
            let name = match style {
                figures::Style::Paper => "paper style",
                figures::Style::Annotated => "annotated (parameters, verdict, hashes)",
            };
            format!("{name}: {}", links.join(" · "))
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// `to` relative to the directory `from` (both made absolute), for links
/// that survive moving the workspace.
fn relative(from: &Path, to: &Path) -> String {
    let abs = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    let (from, to) = (abs(from), abs(to));
    let f: Vec<Component> = from.components().collect();
    let t: Vec<Component> = to.components().collect();
    let common = f.iter().zip(&t).take_while(|(a, b)| a == b).count();
    let mut out = PathBuf::new();
    for _ in common..f.len() {
        out.push("..");
    }
    for c in &t[common..] {
        out.push(c);
    }
    out.to_string_lossy().replace('\\', "/")
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The paper's words for a panel (the captions of its Figs. 1 and 2,
/// LaTeX turned into plain text).
pub fn caption(panel: &str) -> Option<&'static str> {
    Some(match panel {
        "1a" => "Axial mode (n = 0, α = 4): purely z-dependent deformation forming axial stripes, with director aligned along the azimuthal direction (ψ = ±90°).",
        "1b" => "Circumferential mode (n = 4, α = 0): purely θ-dependent deformation forming circumferential rings, with director along the cylinder axis (ψ = 0°).",
        "1c" => "Helical mode (n = α = 3): combined deformation forming helices at φ = 45°, with director along the opposite direction (ψ = −45°).",
        "1d" => "Polar phase diagram for extensile (ζ > 0) activity. Filled regions indicate the numerical prediction of stable (red) and unstable (navy) states; the black dashed curve is the analytical critical activity (eq. 15). Markers denote non-linear simulation outcomes, circles (stable) and squares (unstable).",
        "1e" => "Polar phase diagram for contractile (ζ < 0) activity. Filled regions indicate the numerical prediction of stable (red) and unstable (navy) states; the black dashed curve is the analytical critical activity (eq. 15). Markers denote non-linear simulation outcomes, circles (stable) and squares (unstable).",
        "1f" => "Growth-rate spectra σ(k*, φ) at the four labelled (ζ, ψ) points, evaluated at the critical wavenumber k*. h = 1.2 × 10⁻⁵.",
        "2a" => "Simulated snapshot of the nematic director surface deformation corresponding to a diamond pattern for parameters ζ = −0.04 and λ = 0.01.",
        "2b" => "Time series of the coupled oscillatory dynamics for the nematic (green circles) and deformation (orange triangles) orientations for ζ, λ = −0.04, −0.01.",
        "2c" => "Phase diagram showing structural states of oscillatory stripes, traveling waves, and stationary diamonds in the (λ, ζ) parameter space.",
        "2d" => "Kymograph of the nematic orientation along a 1D slice, showing a traveling wave moving along the cylinder axis (ζ, λ = −0.04, −0.05).",
        _ => return None,
    })
}

const STYLE: &str = "body{font-family:system-ui,sans-serif;margin:2em auto;max-width:1200px;color:#222;line-height:1.4}\
h1{font-size:1.6em}h2{font-size:1.25em;margin-top:2em;border-top:1px solid #ccc;padding-top:1em}\
figure{margin:0}img,video{max-width:100%;height:auto;border:1px solid #ddd}\
.caption{font-style:italic;color:#444}.meta{font-size:.9em}table{border-collapse:collapse;font-size:.85em}\
td,th{border:1px solid #ddd;padding:2px 6px;text-align:left}code{font-size:.9em}.fail{color:#b00}.missing{color:#b00;font-weight:bold}";

/// Decodes every image and video, then records `{images, videos, broken,
/// errors}` as JSON in `data-check` on the root element.
const SELF_CHECK: &str = "(function(){var errors=[];window.addEventListener('error',function(e){errors.push(String(e.message||e.type))},true);\
var ce=console.error;console.error=function(){errors.push(Array.prototype.join.call(arguments,' '));ce.apply(console,arguments)};\
window.addEventListener('load',function(){var imgs=Array.prototype.slice.call(document.images);\
var vids=Array.prototype.slice.call(document.querySelectorAll('video'));\
var broken=imgs.filter(function(i){return !(i.complete&&i.naturalWidth>0)}).map(function(i){return i.getAttribute('src')});\
Promise.all(vids.map(function(v){return new Promise(function(ok){if(v.readyState>=1){ok()}else{v.addEventListener('loadedmetadata',ok);v.addEventListener('error',ok);setTimeout(ok,5000)}})}))\
.then(function(){vids.forEach(function(v){if(!(v.videoWidth>0)){broken.push(v.getAttribute('src'))}});\
document.documentElement.setAttribute('data-check',JSON.stringify({images:imgs.length,videos:vids.length,broken:broken,errors:errors}))})})})();";

fn page(ctx: &Context, profile: &str, dir: &Path, panels: &[Panel]) -> String {
    let b = &ctx.build;
    let commit = format!(
        "{}{}",
        b.git_commit,
        match b.git_dirty {
            Some(true) => " (with uncommitted changes)",
            Some(false) => "",
            None => " (not a git checkout)",
        }
    );
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>Reproduction ({p})</title><style>{STYLE}</style><script>{SELF_CHECK}</script></head><body>\n\
         <h1>Active oriented shells: the reproduction, profile <code>{p}</code></h1>\n\
         <p class=\"meta\">Commit <code>{c}</code>, {v}; written {t}. {n} panels.</p>\n",
        p = esc(profile),
        c = esc(&commit),
        v = esc(&b.crate_version),
        t = store::provenance::now_utc(),
        n = panels.len()
    );
    for p in panels {
        panel_html(&mut h, dir, p);
    }
    h.push_str("</body></html>\n");
    h
}

fn panel_html(h: &mut String, dir: &Path, p: &Panel) {
    let rel = |q: &Path| esc(&relative(dir, q));
    let _ = writeln!(
        h,
        "<section id=\"{id}\"><h2>{panel}{title}</h2>",
        id = esc(&p.id),
        panel = p
            .panel
            .as_deref()
            .filter(|x| !p.title.starts_with(&format!("Fig. {x}")))
            .map(|x| format!("Fig. {} — ", esc(x)))
            .unwrap_or_default(),
        title = esc(&p.title)
    );
    if let Some(c) = p.panel.as_deref().and_then(caption) {
        let _ = writeln!(h, "<p class=\"caption\">Paper: {}</p>", esc(c));
    }
    if p.png.is_file() {
        let _ = writeln!(
            h,
            "<figure><a href=\"{svg}\"><img src=\"{png}\" alt=\"{id}\"></a><figcaption>{files}</figcaption></figure>",
            svg = rel(&p.svg),
            png = rel(&p.png),
            id = esc(&p.id),
            files = style_links(&p.png, &rel)
        );
    } else {
        let _ = writeln!(
            h,
            "<p class=\"missing\">Figure not drawn: <code>cargo xtask reproduce-figure {}</code></p>",
            esc(&p.id)
        );
    }
    for m in &p.movies {
        let _ = writeln!(
            h,
            "<figure><video controls preload=\"metadata\" src=\"{}\"></video><figcaption>{}</figcaption></figure>",
            rel(m),
            esc(&m.file_name().unwrap_or_default().to_string_lossy())
        );
    }
    let _ = writeln!(
        h,
        "<p class=\"meta\">Manifest <a href=\"{m}\">{name}</a> · regression: <span class=\"{cls}\">{reg}</span></p>",
        m = rel(&p.manifest),
        name = esc(&p.manifest.file_name().unwrap_or_default().to_string_lossy()),
        cls = if p.regression.starts_with("FAIL") { "fail" } else { "" },
        reg = esc(&p.regression)
    );
    h.push_str("<table><tr><th>run</th><th>hash</th><th>files</th><th>wall time</th><th>classifier</th></tr>\n");
    for r in &p.runs {
        let files = match (&r.h5, &r.xmf) {
            (Some(a), Some(x)) => format!("<a href=\"{}\">.h5</a> <a href=\"{}\">.xmf</a>", rel(a), rel(x)),
            (Some(a), None) => format!("<a href=\"{}\">.h5</a>", rel(a)),
            _ => "not computed".into(),
        };
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td><code>{}</code></td><td>{files}</td><td>{}</td><td>{}</td></tr>",
            esc(&r.label),
            esc(&r.hash[..16.min(r.hash.len())]),
            r.wall_s.map(|w| format!("{w:.2} s")).unwrap_or_default(),
            esc(r.verdict.as_deref().unwrap_or(""))
        );
    }
    h.push_str("</table></section>\n");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn links_are_relative_to_the_page() {
        assert_eq!(
            relative(Path::new("/a/figures"), Path::new("/a/figures/x.png")),
            "x.png"
        );
        assert_eq!(
            relative(Path::new("/a/figures/paper"), Path::new("/a/cache/runs/h.h5")),
            "../../cache/runs/h.h5"
        );
        assert_eq!(esc("<a & \"b\">"), "&lt;a &amp; &quot;b&quot;&gt;");
        assert!(caption("2a").unwrap().contains("diamond"));
        assert!(caption("9z").is_none());
    }
}
