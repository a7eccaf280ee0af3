//! One drawing, three files: plotters draws the SVG once; resvg rasterises
//! that SVG to the PNG and svg2pdf converts it to the PDF, so the three are
//! the same picture. Each carries the provenance (PNG
//! `iTXt`, SVG `<metadata>` in RDF/Dublin Core with a namespace of ours,
//! PDF document info), and each is written atomically (temporary name, then
//! rename) so a crash never leaves a half-written figure under its name.

use crate::pen::{Layout, Pen, Style, ONE_COLUMN_IN};
use base64::Engine as _;
use plotters::coord::Shift;
use plotters::prelude::*;
use resvg::{tiny_skia, usvg};
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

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
    /// Program name and version.
    pub software: String,
    pub commit: String,
    pub dirty: bool,
    /// SHA-256 of the manifest text the figure was drawn from.
    pub manifest_digest: String,
    /// RFC 3339, UTC.
    pub created_utc: String,
    /// Digest of everything the drawing depends on; a figure file that
    /// carries the same key need not be redrawn.
    pub figure_key: String,
}

/// The namespace of the provenance entries in a figure's SVG metadata.
pub const PROVENANCE_NS: &str = "https://active-shell.example.org/ns/figure-provenance/1#";

impl FigureMeta {
    /// `(key, value)` pairs, the same in all three files.
    pub fn pairs(&self, style: Style) -> Vec<(&'static str, String)> {
        vec![
            ("Title", self.title.clone()),
            ("Software", self.software.clone()),
            ("Creation Time", self.created_utc.clone()),
            ("experiment_id", self.experiment_id.clone()),
            ("profile", self.profile.clone()),
            ("style", style.name().to_string()),
            ("git_commit", self.commit.clone()),
            ("git_dirty", self.dirty.to_string()),
            ("manifest_sha256", self.manifest_digest.clone()),
            ("result_hashes", self.hashes.join(",")),
            ("figure_key", self.figure_key.clone()),
        ]
    }
}

/// A figure: one routine that draws on any plotters backend.
pub trait Drawing {
    /// Canvas size in pixels in the annotated style.
    fn size(&self) -> (u32, u32);
    /// Size in inches in the paper style: one column wide unless the
    /// drawing needs both.
    fn paper_inches(&self) -> (f64, f64) {
        (ONE_COLUMN_IN, 0.8 * ONE_COLUMN_IN)
    }
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>, pen: &Pen) -> Result<(), String>;
}

/// Canvas size in pixels of `fig` drawn in `style`.
pub fn pixels(fig: &impl Drawing, style: Style) -> (u32, u32) {
    match style {
        Style::Annotated => fig.size(),
        Style::Paper => {
            let (w, h) = fig.paper_inches();
            let px = |inches: f64| (inches * style.dpi()).round() as u32;
            (px(w), px(h))
        }
    }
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

/// The three files of one figure in one style.
pub struct Rendered {
    pub svg: String,
    pub png: Vec<u8>,
    pub pdf: Vec<u8>,
    pub layout: Layout,
}

/// What every text element of an SVG names: the embedded font first.
pub const FONT_FAMILY: &str = "DejaVu Sans, sans-serif";

/// Draws the SVG: plotters' elements over a white background and the
/// drawing's raster layers; its size in inches at the style's resolution.
fn draw_svg(fig: &impl Drawing, meta: &FigureMeta, style: Style) -> Result<(String, Layout), FigureError> {
    crate::style::register_fonts();
    let (w, h) = pixels(fig, style);
    let pen = Pen::new(style);
    let mut body = String::new();
    {
        let root = SVGBackend::with_string(&mut body, (w, h)).into_drawing_area();
        fig.draw(&root, &pen).map_err(draw_error(&meta.experiment_id))?;
        root.present().map_err(|e| draw_error("present")(e.to_string()))?;
    }
    let layout = pen.into_layout();
    let open_end = body
        .find("<svg")
        .and_then(|s| body[s..].find('>').map(|e| s + e + 1))
        .ok_or_else(|| draw_error("svg")("no <svg> element".into()))?;
    let inches = |px: u32| format!("{:.4}in", px as f64 / style.dpi());
    let mut svg = format!(
        "<svg width=\"{}\" height=\"{}\" viewBox=\"0 0 {w} {h}\" xmlns=\"http://www.w3.org/2000/svg\">\n<title>{}</title>\n{}\n<rect x=\"0\" y=\"0\" width=\"{w}\" height=\"{h}\" fill=\"#FFFFFF\"/>\n",
        inches(w),
        inches(h),
        xml_escape(&meta.title),
        svg_metadata(meta, style)
    );
    for r in &layout.rasters {
        svg.push_str(&raster_element(r)?);
    }
    // The font is named, not left to the reader's generic "sans-serif": the
    // text was measured and laid out in DejaVu Sans (the embedded font), and
    // an editor or journal pipeline that substitutes another sans overflows
    // boxes that fit.
    let body = body[open_end..].replace("font-family=\"sans-serif\"", &format!("font-family=\"{FONT_FAMILY}\""));
    svg.push_str(&subscripts(&body));
    Ok((svg, layout))
}

/// Labels write a subscript as `ζ_{c}` (plotters has no rich text); in
/// the SVG it becomes a `tspan` shifted down, so the PNG and PDF made from
/// the SVG show it too.
pub(crate) fn subscripts(svg: &str) -> String {
    let mut out = String::with_capacity(svg.len());
    let mut rest = svg;
    while let Some(at) = rest.find("_{") {
        out.push_str(&rest[..at]);
        let body = &rest[at + 2..];
        // A subscript is a few characters of one text node; anything else
        // (no closing brace near, markup or a line break inside) is copied.
        match body
            .find('}')
            .filter(|&n| n <= 8 && !body[..n].contains(['<', '>', '\n']))
        {
            Some(n) => {
                out.push_str(&format!(
                    "<tspan baseline-shift=\"sub\" font-size=\"75%\">{}</tspan>",
                    &body[..n]
                ));
                rest = &body[n + 1..];
            }
            None => {
                out.push_str("_{");
                rest = body;
            }
        }
    }
    out.push_str(rest);
    out
}

/// `<metadata>` as RDF: Dublin Core for title, creator and date, our
/// namespace for the rest.
fn svg_metadata(meta: &FigureMeta, style: Style) -> String {
    let mut md = format!(
        "<metadata id=\"provenance\"><rdf:RDF xmlns:rdf=\"http://www.w3.org/1999/02/22-rdf-syntax-ns#\" xmlns:dc=\"http://purl.org/dc/elements/1.1/\" xmlns:prov=\"{PROVENANCE_NS}\"><rdf:Description rdf:about=\"\">"
    );
    for (k, v) in meta.pairs(style) {
        let tag = match k {
            "Title" => "dc:title".to_string(),
            "Software" => "dc:creator".to_string(),
            "Creation Time" => "dc:date".to_string(),
            other => format!("prov:{other}"),
        };
        md.push_str(&format!("<{tag}>{}</{tag}>", xml_escape(&v)));
    }
    md.push_str("</rdf:Description></rdf:RDF></metadata>");
    md
}

fn raster_element(r: &crate::pen::Raster) -> Result<String, FigureError> {
    let mut png = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut png, r.width, r.height);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        enc.write_header()
            .and_then(|mut w| w.write_image_data(&r.rgba))
            .map_err(|e| draw_error("raster layer")(e.to_string()))?;
    }
    Ok(format!(
        "<image x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" preserveAspectRatio=\"none\" href=\"data:image/png;base64,{}\"/>\n",
        r.at.x0,
        r.at.y0,
        r.at.x1 - r.at.x0,
        r.at.y1 - r.at.y0,
        base64::engine::general_purpose::STANDARD.encode(&png)
    ))
}

/// The embedded DejaVu Sans as the SVG's `sans-serif`, so resvg and svg2pdf
/// set text in the font plotters measured it with.
fn fonts() -> Arc<usvg::fontdb::Database> {
    static DB: OnceLock<Arc<usvg::fontdb::Database>> = OnceLock::new();
    DB.get_or_init(|| {
        let mut db = usvg::fontdb::Database::new();
        db.load_font_data(crate::style::FONT_BYTES.to_vec());
        db.set_sans_serif_family("DejaVu Sans");
        Arc::new(db)
    })
    .clone()
}

/// One text of a figure as it is set: what it says, its em size at print
/// size and its box on the page (CSS pixels, 96 per inch; usvg's box of the
/// laid-out line: advance × ascent–descent).
#[derive(Clone, Debug)]
pub struct SetText {
    pub text: String,
    /// The text's own size (its largest span).
    pub points: f64,
    /// Its smallest span: a subscript (`subscripts`) is set smaller.
    pub smallest_points: f64,
    pub rect: [f32; 4],
}

/// Every text of an SVG figure, set in the embedded font as the PNG and PDF
/// set it: what a referee's "is any text under 7 pt, do two labels
/// collide" reads (`tests/panels.rs`).
pub fn set_text(svg: &str) -> Result<Vec<SetText>, FigureError> {
    fn walk(g: &usvg::Group, out: &mut Vec<SetText>) {
        for n in g.children() {
            match n {
                usvg::Node::Group(g) => walk(g, out),
                usvg::Node::Text(t) => {
                    let (sx, sy) = t.abs_transform().get_scale();
                    let scale = f64::from(sx.max(sy));
                    let ems: Vec<f64> = t
                        .chunks()
                        .iter()
                        .flat_map(|c| c.spans())
                        .map(|s| f64::from(s.font_size().get()) * scale * 72.0 / 96.0)
                        .collect();
                    let b = t.abs_bounding_box();
                    out.push(SetText {
                        text: t.chunks().iter().map(|c| c.text()).collect::<Vec<_>>().join(" "),
                        points: ems.iter().copied().fold(0.0, f64::max),
                        smallest_points: ems.iter().copied().fold(f64::INFINITY, f64::min),
                        rect: [b.left(), b.top(), b.right(), b.bottom()],
                    });
                }
                _ => {}
            }
        }
    }
    let tree = parse_svg(svg)?;
    let mut out = vec![];
    walk(tree.root(), &mut out);
    Ok(out)
}

/// The SVG as usvg's tree, text set in the embedded font.
fn parse_svg(svg: &str) -> Result<usvg::Tree, FigureError> {
    let opt = usvg::Options {
        font_family: "DejaVu Sans".into(),
        fontdb: fonts(),
        ..usvg::Options::default()
    };
    usvg::Tree::from_str(svg, &opt).map_err(|e| draw_error("svg parse")(e.to_string()))
}

/// The SVG's tree rasterised at `width × height` pixels onto white, as RGB.
fn rasterise(tree: &usvg::Tree, (width, height): (u32, u32)) -> Result<Vec<u8>, FigureError> {
    let mut pixmap = tiny_skia::Pixmap::new(width, height).ok_or_else(|| draw_error("png")("empty canvas".into()))?;
    pixmap.fill(tiny_skia::Color::WHITE);
    let s = tree.size();
    let t = tiny_skia::Transform::from_scale(width as f32 / s.width(), height as f32 / s.height());
    resvg::render(tree, t, &mut pixmap.as_mut());
    // Opaque (white underneath), so premultiplied RGB is RGB.
    Ok(pixmap.data().chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect())
}

/// PNG of the SVG with its resolution (pHYs) and the provenance (iTXt).
fn png_of(tree: &usvg::Tree, size: (u32, u32), meta: &FigureMeta, style: Style) -> Result<Vec<u8>, FigureError> {
    let rgb = rasterise(tree, size)?;
    let png_err = |e: png::EncodingError| draw_error("png")(e.to_string());
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, size.0, size.1);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let per_metre = (style.dpi() / 0.0254).round() as u32;
        enc.set_pixel_dims(Some(png::PixelDimensions {
            xppu: per_metre,
            yppu: per_metre,
            unit: png::Unit::Meter,
        }));
        for (k, v) in meta.pairs(style) {
            enc.add_itxt_chunk(k.to_string(), v).map_err(png_err)?;
        }
        enc.write_header()
            .and_then(|mut w| w.write_image_data(&rgb))
            .map_err(png_err)?;
    }
    Ok(out)
}

/// `2026-12-17T21:40:05Z` as a PDF date (UTC); `None` if it is not one.
fn pdf_date(rfc3339: &str) -> Option<pdf_writer::Date> {
    let n = |a: usize, b: usize| rfc3339.get(a..b)?.parse::<u16>().ok();
    Some(
        pdf_writer::Date::new(n(0, 4)?)
            .month(n(5, 7)? as u8)
            .day(n(8, 10)? as u8)
            .hour(n(11, 13)? as u8)
            .minute(n(14, 16)? as u8)
            .second(n(17, 19)? as u8)
            .utc_offset_hour(0),
    )
}

/// The SVG as a one-page vector PDF of the same physical size, text
/// embedded (subset) and selectable, the provenance in the document info.
fn pdf_of(tree: &usvg::Tree, meta: &FigureMeta, style: Style) -> Result<Vec<u8>, FigureError> {
    use pdf_writer::{Content, Finish, Name, Pdf, Rect, Ref, TextStr};
    let (chunk, svg_ref) =
        svg2pdf::to_chunk(tree, svg2pdf::ConversionOptions::default()).map_err(|e| draw_error("pdf")(e.to_string()))?;
    let mut alloc = Ref::new(1);
    let (catalog, pages, page, content, info) = (alloc.bump(), alloc.bump(), alloc.bump(), alloc.bump(), alloc.bump());
    let mut map = std::collections::HashMap::new();
    let chunk = chunk.renumber(|old| *map.entry(old).or_insert_with(|| alloc.bump()));
    let svg_ref = map[&svg_ref];
    // usvg sizes in CSS pixels (96 per inch); PDF in points (72 per inch).
    let (w, h) = (tree.size().width() * 0.75, tree.size().height() * 0.75);
    let mut pdf = Pdf::new();
    pdf.catalog(catalog).pages(pages);
    pdf.pages(pages).kids([page]).count(1);
    let mut p = pdf.page(page);
    p.media_box(Rect::new(0.0, 0.0, w, h));
    p.parent(pages);
    p.contents(content);
    p.resources().x_objects().pair(Name(b"S1"), svg_ref);
    p.finish();
    let mut c = Content::new();
    c.transform([w, 0.0, 0.0, h, 0.0, 0.0]).x_object(Name(b"S1"));
    pdf.stream(content, &c.finish());
    pdf.extend(&chunk);
    let mut di = pdf.document_info(info);
    for (k, v) in meta.pairs(style) {
        match k {
            "Title" => di.title(TextStr(&v)),
            "Software" => di
                .creator(TextStr(&v))
                .producer(TextStr("svg2pdf (via active-shell figures)")),
            "Creation Time" => match pdf_date(&v) {
                Some(d) => di.creation_date(d),
                None => &mut di,
            },
            other => {
                di.pair(Name(other.as_bytes()), TextStr(&v));
                &mut di
            }
        };
    }
    di.finish();
    Ok(pdf.finish())
}

/// `fig` in `style`: the SVG, and the PNG and PDF made from it.
pub fn render(fig: &impl Drawing, meta: &FigureMeta, style: Style) -> Result<Rendered, FigureError> {
    let (svg, layout) = draw_svg(fig, meta, style)?;
    // Parsed once: the PNG and the PDF are made from the same tree.
    let tree = parse_svg(&svg)?;
    let png = png_of(&tree, pixels(fig, style), meta, style)?;
    let pdf = pdf_of(&tree, meta, style)?;
    Ok(Rendered { svg, png, pdf, layout })
}

/// `<stem><style suffix>.<ext>`: `figures/fig1d.png`,
/// `figures/fig1d.annotated.pdf`.
pub fn file(stem: &Path, style: Style, ext: &str) -> PathBuf {
    let mut name = stem.file_name().unwrap_or_default().to_os_string();
    name.push(format!("{}.{ext}", style.suffix()));
    stem.with_file_name(name)
}

pub const EXTENSIONS: [&str; 3] = ["png", "svg", "pdf"];

/// Whether every file of every style exists, carries `key`, and is whole:
/// the entire file is read and checked as its format requires (a PNG
/// decoded to its last pixel with every chunk's CRC and its `IEND`, an SVG
/// parsed as XML to its closing tag, a PDF from `%PDF-` to `%%EOF`). A file
/// cut short after its key bytes, or damaged inside, is redrawn.
pub fn up_to_date(stem: &Path, key: &str) -> bool {
    !key.is_empty()
        && Style::ALL
            .iter()
            .all(|&s| EXTENSIONS.iter().all(|ext| whole(&file(stem, s, ext), ext, key)))
}

/// A figure file larger than this is not one of ours.
const MAX_FIGURE_BYTES: u64 = 512 << 20;

fn whole(path: &Path, ext: &str, key: &str) -> bool {
    let Ok(b) = durable::read_capped(path, MAX_FIGURE_BYTES) else {
        return false;
    };
    if !b.windows(key.len()).any(|w| w == key.as_bytes()) {
        return false;
    }
    match ext {
        "png" => png_whole(&b),
        "svg" => std::str::from_utf8(&b).is_ok_and(|t| {
            t.trim_end().ends_with("</svg>")
                && usvg::roxmltree::Document::parse(t).is_ok_and(|d| d.root_element().has_tag_name("svg"))
        }),
        "pdf" => b.starts_with(b"%PDF-") && b.trim_ascii_end().ends_with(b"%%EOF"),
        _ => false,
    }
}

/// A PNG decoded whole: every chunk's CRC, every pixel, and `IEND` last.
fn png_whole(b: &[u8]) -> bool {
    const IEND: [u8; 12] = [0, 0, 0, 0, b'I', b'E', b'N', b'D', 0xAE, 0x42, 0x60, 0x82];
    if !b.ends_with(&IEND) {
        return false;
    }
    let Ok(mut reader) = png::Decoder::new(std::io::Cursor::new(b)).read_info() else {
        return false;
    };
    let mut buf = vec![0; reader.output_buffer_size()];
    reader.next_frame(&mut buf).is_ok() && reader.finish().is_ok()
}

/// Writes the PNG, SVG and PDF of both styles; returns the paper style's
/// PNG and SVG paths.
pub fn save(fig: &impl Drawing, stem: &Path, meta: &FigureMeta) -> Result<(PathBuf, PathBuf), FigureError> {
    save_unless(fig, stem, meta, &|| false)
}

/// [`save`], asking `stop` before each file is written (a signal, say):
/// every style is rendered first, so the six files are written in a burst,
/// and a stop leaves the files as they were (or some new and some old,
/// which the up-to-date check then redraws), never a torn file.
pub fn save_unless(
    fig: &impl Drawing,
    stem: &Path,
    meta: &FigureMeta,
    stop: &dyn Fn() -> bool,
) -> Result<(PathBuf, PathBuf), FigureError> {
    let mut rendered = vec![];
    for style in Style::ALL {
        if stop() {
            return Err(stopped());
        }
        rendered.push((style, render(fig, meta, style)?));
    }
    for (style, r) in &rendered {
        for (ext, bytes) in [("png", &r.png[..]), ("svg", r.svg.as_bytes()), ("pdf", &r.pdf[..])] {
            if stop() {
                return Err(stopped());
            }
            durable::write(&file(stem, *style, ext), bytes)?;
        }
    }
    Ok((file(stem, Style::Paper, "png"), file(stem, Style::Paper, "svg")))
}

fn stopped() -> FigureError {
    FigureError::Draw {
        what: "the figure files".into(),
        message: "interrupted before they were written".into(),
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn subscripts_become_shifted_tspans() {
        assert_eq!(
            super::subscripts("<text>1.08 ζ_{c}, q_{0}</text>"),
            "<text>1.08 ζ<tspan baseline-shift=\"sub\" font-size=\"75%\">c</tspan>, q<tspan baseline-shift=\"sub\" font-size=\"75%\">0</tspan></text>"
        );
        assert_eq!(super::subscripts("a_{b"), "a_{b");
        // Never across markup: the text node is left as it is.
        let split = "<text>x_{a</text>\n<text>b}</text>";
        assert_eq!(super::subscripts(split), split);
    }
}
