//! Rendering one drawing to PNG and SVG with provenance metadata, written
//! atomically (temporary name, then rename) so a crash never leaves a
//! half-written figure under its final name.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("drawing {what}: {message}")]
    Draw { what: String, message: String },
}

impl From<durable::Error> for FigureError {
    fn from(e: durable::Error) -> Self {
        FigureError::Io {
            path: e.path,
            source: e.source,
        }
    }
}

/// What a figure file says about itself.
#[derive(Clone, Debug, Default)]
pub struct FigureMeta {
    pub experiment_id: String,
    pub title: String,
    pub profile: String,
    /// Content hashes of the results drawn.
    pub hashes: Vec<String>,
    pub software: String,
    /// Digest of everything the drawing depends on; a figure file that
    /// carries the same key need not be redrawn.
    pub figure_key: String,
}

impl FigureMeta {
    fn pairs(&self) -> Vec<(&'static str, String)> {
        vec![
            ("Title", self.title.clone()),
            ("Software", self.software.clone()),
            ("experiment_id", self.experiment_id.clone()),
            ("profile", self.profile.clone()),
            ("result_hashes", self.hashes.join(",")),
            ("figure_key", self.figure_key.clone()),
        ]
    }
}

/// A figure: one routine that draws on any plotters backend.
pub trait Drawing {
    fn size(&self) -> (u32, u32);
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace("--", "&#45;&#45;")
}

fn draw_error(what: &str) -> impl Fn(String) -> FigureError + '_ {
    move |message| FigureError::Draw {
        what: what.to_string(),
        message,
    }
}

/// Background, the figure, and the flush: the same for every backend.
fn paint<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    fig: &impl Drawing,
    meta: &FigureMeta,
) -> Result<(), FigureError> {
    root.fill(&WHITE).map_err(|e| draw_error("background")(e.to_string()))?;
    fig.draw(&root).map_err(draw_error(&meta.experiment_id))?;
    root.present().map_err(|e| draw_error("present")(e.to_string()))
}

/// Renders to an RGB buffer and encodes a PNG with `iTXt` chunks.
pub(crate) fn render_png(fig: &impl Drawing, meta: &FigureMeta) -> Result<Vec<u8>, FigureError> {
    crate::style::register_fonts();
    let (w, h) = fig.size();
    let mut rgb = vec![255u8; (w * h * 3) as usize];
    paint(
        BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area(),
        fig,
        meta,
    )?;
    let png_err = |e: png::EncodingError| draw_error("png")(e.to_string());
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        for (k, v) in meta.pairs() {
            enc.add_itxt_chunk(k.to_string(), v).map_err(png_err)?;
        }
        enc.write_header()
            .and_then(|mut w| w.write_image_data(&rgb))
            .map_err(png_err)?;
    }
    Ok(out)
}

/// Renders SVG and inserts a `<metadata>` element right after `<svg …>`.
pub(crate) fn render_svg(fig: &impl Drawing, meta: &FigureMeta) -> Result<String, FigureError> {
    crate::style::register_fonts();
    let mut svg = String::new();
    paint(
        SVGBackend::with_string(&mut svg, fig.size()).into_drawing_area(),
        fig,
        meta,
    )?;
    let mut md = String::from("<metadata id=\"provenance\">");
    for (k, v) in meta.pairs() {
        md.push_str(&format!("<entry key=\"{k}\">{}</entry>", xml_escape(&v)));
    }
    md.push_str("</metadata>");
    let at = svg
        .find("<svg")
        .and_then(|s| svg[s..].find('>').map(|e| s + e + 1))
        .ok_or_else(|| FigureError::Draw {
            what: "svg".into(),
            message: "no <svg> element".into(),
        })?;
    svg.insert_str(at, &format!("\n<title>{}</title>\n{md}\n", xml_escape(&meta.title)));
    Ok(svg)
}

/// Whether `<stem>.png` and `<stem>.svg` both exist and carry `key`.
pub fn up_to_date(stem: &Path, key: &str) -> bool {
    let has = |ext: &str| {
        std::fs::read(stem.with_extension(ext)).is_ok_and(|b| b.windows(key.len()).any(|w| w == key.as_bytes()))
    };
    !key.is_empty() && has("png") && has("svg")
}

/// Writes `<stem>.png` and `<stem>.svg`; returns both paths.
pub fn save(fig: &impl Drawing, stem: &Path, meta: &FigureMeta) -> Result<(PathBuf, PathBuf), FigureError> {
    let png_path = stem.with_extension("png");
    let svg_path = stem.with_extension("svg");
    durable::write(&png_path, &render_png(fig, meta)?)?;
    durable::write(&svg_path, render_svg(fig, meta)?.as_bytes())?;
    Ok((png_path, svg_path))
}
