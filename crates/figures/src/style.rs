//! Fonts, sizes and colours shared by every figure. The font is DejaVu Sans,
//! embedded (its licence is `assets/DejaVuSans.LICENSE`), so that PNGs look
//! the same on every machine; with plotters' `ttf` feature off, ab_glyph
//! renders exactly the font registered here.

use plotters::style::{FontStyle, RGBColor};
use std::sync::Once;

pub(crate) const FONT: &str = "sans-serif";
pub(crate) const FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

/// Registers the embedded font; idempotent.
pub(crate) fn register_fonts() {
    REGISTER.call_once(|| {
        if plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES).is_err() {
            panic!("the embedded DejaVu Sans font failed to load");
        }
    });
}

/// Font sizes in pixels for a figure of `width` pixels: sized so a figure
/// printed one column wide (≈ 8.5 cm) keeps labels near 8–9 pt.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Sizes {
    pub title: u32,
    pub label: u32,
    pub tick: u32,
    pub legend: u32,
    pub line: u32,
    /// The smallest font that prints at 7 pt in this style: text that
    /// would be set smaller (a mark in a narrow band) is left out instead.
    pub min_text: u32,
}

/// Pixels of one typographic point at the paper style's resolution.
pub(crate) fn pt(points: f64) -> u32 {
    (points * crate::pen::PAPER_DPI / 72.0).round() as u32
}

/// Plotters' SVG backend writes a font of size `s` as `font-size = s / 1.24`
/// (its size is the bitmap backend's line height, not the em), so a font
/// asked for at `pt(7)` printed at 5.6 pt. The paper style's sizes are asked
/// for this much larger, so that the SVG (and the PNG and PDF drawn from
/// it) carries the stated em size; `tests/panels.rs` reads every
/// `font-size` back at print size.
pub(crate) const PLOTTERS_SVG_FONT_SCALE: f64 = 1.24;

/// A font of `points` em at the paper style's resolution, as plotters must
/// be asked for it.
pub(crate) fn font_pt(points: f64) -> u32 {
    (points * PLOTTERS_SVG_FONT_SCALE * crate::pen::PAPER_DPI / 72.0).ceil() as u32
}

impl Sizes {
    /// The paper style: 9 pt titles, 8 pt axis labels, 7 pt ticks and
    /// legends, 0.75 pt lines, whatever the figure's width.
    pub(crate) fn paper() -> Sizes {
        Sizes {
            title: font_pt(9.0),
            label: font_pt(8.0),
            tick: font_pt(7.0),
            legend: font_pt(7.0),
            line: pt(0.75),
            min_text: font_pt(7.0),
        }
    }

    pub(crate) fn for_pen(pen: &crate::pen::Pen, width: u32) -> Sizes {
        if pen.paper() {
            Sizes::paper()
        } else {
            Sizes::for_width(width)
        }
    }

    pub(crate) fn for_width(width: u32) -> Sizes {
        let s = |frac: f64| ((width as f64 * frac).round() as u32).max(10);
        Sizes {
            title: s(0.030),
            label: s(0.026),
            tick: s(0.022),
            legend: s(0.021),
            line: (width / 500).max(2),
            min_text: (7.0 * PLOTTERS_SVG_FONT_SCALE * crate::pen::ANNOTATED_DPI / 72.0).ceil() as u32,
        }
    }
}

/// Fig. 1d/e: unstable warm, stable cool, as a reader expects of a
/// stability map (the paper's own figure has them the other way round:
/// `figure.stable_color = "#d73027"`, `figure.unstable_color = "#1f2a6b"`
/// in a manifest gives its palette back).
pub const STABLE: RGBColor = RGBColor(0x1f, 0x2a, 0x6b);
pub const UNSTABLE: RGBColor = RGBColor(0xd7, 0x30, 0x27);
/// Fig. 2b's markers, as the paper's: the nematic angle in green circles,
/// the deformation angle in orange triangles.
pub const NEMATIC_GREEN: RGBColor = RGBColor(0x1b, 0x9e, 0x4b);
pub const DEFORMATION_ORANGE: RGBColor = RGBColor(0xe6, 0x7e, 0x00);
/// Colour-blind-safe series colours (Okabe–Ito).
pub(crate) const SERIES: [RGBColor; 8] = [
    RGBColor(0x00, 0x72, 0xb2),
    RGBColor(0xd5, 0x5e, 0x00),
    RGBColor(0x00, 0x9e, 0x73),
    RGBColor(0xcc, 0x79, 0xa7),
    RGBColor(0xe6, 0x9f, 0x00),
    RGBColor(0x56, 0xb4, 0xe9),
    RGBColor(0xf0, 0xe4, 0x42),
    RGBColor(0x00, 0x00, 0x00),
];

/// Parses `"#rrggbb"` (validated by the manifest layer).
pub fn parse_hex(s: &str) -> Option<RGBColor> {
    let h = s.strip_prefix('#')?;
    if h.len() != 6 {
        return None;
    }
    let c = |i: usize| u8::from_str_radix(&h[i..i + 2], 16).ok();
    Some(RGBColor(c(0)?, c(2)?, c(4)?))
}

/// A drawing error as the [`crate::Drawing`] trait reports it.
pub(crate) fn draw_err<E: std::fmt::Debug>(e: E) -> String {
    format!("{e:?}")
}

/// Round tick values inside `[lo, hi]`: a step of 1, 2, 2.5 or 5 × 10ᵏ
/// giving three to six ticks.
pub fn nice_ticks(lo: f64, hi: f64) -> Vec<f64> {
    if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
        return vec![lo];
    }
    let raw = (hi - lo) / 4.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| (hi - lo) / s <= 6.0)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// ASCII hyphens used as minus signs (`-5.8`, `(-0.04`, `= -1`) as U+2212;
/// hyphens inside words (`fd2-rkc2`) stay.
pub(crate) fn proper_minus(s: &str) -> String {
    let chars: Vec<char> = s.chars().collect();
    let mut out = String::with_capacity(s.len());
    for (k, &c) in chars.iter().enumerate() {
        let before = if k == 0 { ' ' } else { chars[k - 1] };
        let after = chars.get(k + 1).copied().unwrap_or(' ');
        if c == '-' && after.is_ascii_digit() && (before.is_whitespace() || "([=,±:".contains(before)) {
            out.push('−');
        } else {
            out.push(c);
        }
    }
    out
}

/// The figure's title on top of `root` (with room above it, its font
/// shrunk until it fits the width), the area below it and the sizes for a
/// figure `width` pixels wide.
pub(crate) fn titled<DB: plotters::prelude::DrawingBackend>(
    root: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    pen: &crate::pen::Pen,
) -> Result<(plotters::prelude::DrawingArea<DB, plotters::coord::Shift>, Sizes), String> {
    let width = root.dim_in_pixel().0;
    let sz = Sizes::for_pen(pen, width);
    let title = proper_minus(title);
    let mut size = sz.title;
    while size > sz.legend
        && root
            .estimate_text_size(&title, &(FONT, size).into())
            .is_ok_and(|(w, _)| w + 2 * sz.legend > width)
    {
        size -= 1;
    }
    let area = root
        .margin(sz.title / 2, 0, 0, 0)
        .titled(&title, (FONT, size))
        .map_err(draw_err)?;
    Ok((area, sz))
}

/// An axis tick without float noise and with a proper minus sign: `5000`,
/// `150 000` (thin-space groups), `0.25`, `1.5e−5`.
pub(crate) fn tick(v: &f64) -> String {
    let v = *v;
    // Below 1e-12, a tick on a range of order 1e-2 is zero plus rounding.
    let s = if v.abs() < 1e-12 {
        "0".into()
    } else if v.fract() == 0.0 && v.abs() >= 1e4 && v.abs() < 1e9 {
        let digits = format!("{}", v.abs() as u64);
        let mut g = String::new();
        for (k, c) in digits.chars().enumerate() {
            if k > 0 && (digits.len() - k) % 3 == 0 {
                g.push('\u{2009}');
            }
            g.push(c);
        }
        if v < 0.0 {
            format!("-{g}")
        } else {
            g
        }
    } else if v.abs() >= 1e5 || v.abs() < 1e-3 {
        format!("{v:.1e}")
    } else {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    };
    s.replace('-', "−")
}

/// `text` broken at spaces into lines no wider than `max` pixels in `font`
/// (a single word wider than that stays whole).
pub fn wrap<DB: plotters::prelude::DrawingBackend>(
    area: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    text: &str,
    font: &plotters::style::TextStyle,
    max: u32,
) -> Vec<String> {
    let width = |s: &str| area.estimate_text_size(s, font).map_or(0, |(w, _)| w);
    let mut lines = vec![];
    let mut line = String::new();
    for word in text.split(' ') {
        let candidate = if line.is_empty() {
            word.to_string()
        } else {
            format!("{line} {word}")
        };
        if width(&candidate) > max && !line.is_empty() {
            lines.push(std::mem::take(&mut line));
            line = format!("    {word}");
        } else {
            line = candidate;
        }
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

/// The title on top and, in the annotated style, `notes` one per line
/// (wrapped to the figure's width) at the bottom; the paper style leaves
/// the notes to the caption and the metadata. Returns the area between and
/// the sizes.
pub(crate) fn framed<DB: plotters::prelude::DrawingBackend>(
    root: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    notes: &[String],
    pen: &crate::pen::Pen,
) -> Result<(plotters::prelude::DrawingArea<DB, plotters::coord::Shift>, Sizes), String> {
    use plotters::prelude::*;
    let (area, sz) = titled(root, title, pen)?;
    let notes = if pen.paper() { &[][..] } else { notes };
    let line_h = sz.legend + 6;
    let (w, h) = area.dim_in_pixel();
    let font: TextStyle = (FONT, sz.legend).into_font().into();
    let lines: Vec<String> = notes
        .iter()
        .flat_map(|n| wrap(&area, &proper_minus(n), &font, w.saturating_sub(2 * sz.legend)))
        .collect();
    let (body, foot) = area.split_vertically(h.saturating_sub((lines.len() as u32 + 1) * line_h));
    for (k, line) in lines.iter().enumerate() {
        foot.draw(&Text::new(
            line.clone(),
            (sz.legend as i32, (k as u32 * line_h) as i32),
            font.clone(),
        ))
        .map_err(draw_err)?;
    }
    Ok((body, sz))
}

pub(crate) type Chart<'a, DB> = plotters::prelude::ChartContext<
    'a,
    DB,
    plotters::prelude::Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// The house margins and label areas, no mesh yet.
fn chart_on<'a, DB: plotters::prelude::DrawingBackend>(
    area: &'a plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
    sz: &Sizes,
) -> Result<Chart<'a, DB>, String> {
    plotters::prelude::ChartBuilder::on(area)
        .margin(sz.tick)
        .x_label_area_size(sz.label * 2 + sz.tick / 2)
        .y_label_area_size(sz.label * 3 + sz.tick)
        .build_cartesian_2d(x, y)
        .map_err(draw_err)
}

/// How many x ticks fit `area` without crowding: one per four tick-font
/// heights of width (≈ six characters), three to eight.
fn x_label_count<DB: plotters::prelude::DrawingBackend>(
    area: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    sz: &Sizes,
) -> usize {
    (area.dim_in_pixel().0 / (sz.tick * 4).max(1)).clamp(3, 8) as usize
}

/// A cartesian chart on `area` with labelled axes in the house style
/// (ticks without float noise; a light grid unless `grid` is false).
pub(crate) fn cartesian<'a, DB: plotters::prelude::DrawingBackend>(
    area: &'a plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
    (x_label, y_label): (&str, &str),
    grid: bool,
    sz: &Sizes,
) -> Result<Chart<'a, DB>, String> {
    use plotters::prelude::*;
    let mut chart = chart_on(area, x, y, sz)?;
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(x_label)
        .y_desc(y_label)
        .label_style((FONT, sz.tick))
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .axis_desc_style((FONT, sz.label))
        .x_labels(x_label_count(area, sz))
        .y_labels(6)
        .light_line_style(TRANSPARENT)
        .bold_line_style(RGBColor(0xe4, 0xe4, 0xe4));
    if !grid {
        mesh.disable_mesh();
    }
    mesh.draw().map_err(draw_err)?;
    Ok(chart)
}

/// A chart whose axes are categories: level `k` of each axis sits at
/// `k` (cells from `k − ½` to `k + ½`) and is labelled with its name, so
/// uneven sweep levels are drawn evenly spaced.
pub(crate) fn categorical<'a, DB: plotters::prelude::DrawingBackend>(
    area: &'a plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    (x_names, x_label): (&[String], &str),
    (y_names, y_label): (&[String], &str),
    sz: &Sizes,
) -> Result<Chart<'a, DB>, String> {
    let (nx, ny) = (x_names.len().max(1), y_names.len().max(1));
    let mut chart = chart_on(area, -0.5..nx as f64 - 0.5, -0.5..ny as f64 - 0.5, sz)?;
    let name = |names: &[String], v: f64| {
        let k = v.round();
        if (v - k).abs() < 1e-6 && k >= 0.0 && (k as usize) < names.len() {
            names[k as usize].clone()
        } else {
            String::new()
        }
    };
    let fx = |v: &f64| name(x_names, *v);
    let fy = |v: &f64| name(y_names, *v);
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style((FONT, sz.tick))
        .axis_desc_style((FONT, sz.label))
        .x_labels(nx)
        .y_labels(ny)
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .disable_mesh()
        .draw()
        .map_err(draw_err)?;
    Ok(chart)
}

/// [`cartesian`] with the y ticks exactly at `ticks` (wrapped angles at
/// −90, −45, 0, 45, 90), drawn by hand because plotters picks its own; or
/// plotters' ticks when `None`.
pub(crate) fn cartesian_with_ticks<'a, DB: plotters::prelude::DrawingBackend>(
    area: &'a plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
    (x_label, y_label): (&str, &str),
    ticks: Option<&[f64]>,
    sz: &Sizes,
) -> Result<Chart<'a, DB>, String> {
    use plotters::prelude::*;
    let Some(ticks) = ticks else {
        return cartesian(area, x, y, (x_label, y_label), true, sz);
    };
    let (x0, x1) = (x.start, x.end);
    let mut chart = chart_on(area, x, y, sz)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style((FONT, sz.tick))
        .x_label_formatter(&tick)
        .x_labels(x_label_count(area, sz))
        .y_labels(0)
        .disable_y_mesh()
        .axis_desc_style((FONT, sz.label))
        .light_line_style(TRANSPARENT)
        .bold_line_style(RGBColor(0xe4, 0xe4, 0xe4))
        .draw()
        .map_err(draw_err)?;
    let base = area.get_base_pixel();
    let font = (FONT, sz.tick).into_font();
    for &t in ticks {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(x0, t), (x1, t)],
                RGBColor(0xdd, 0xdd, 0xdd).stroke_width(1),
            )))
            .map_err(draw_err)?;
        let (px, py) = chart.plotting_area().map_coordinate(&(x0, t));
        let label = tick(&t);
        let (tw, th) = area
            .estimate_text_size(&label, &font.clone().into())
            .map_err(draw_err)?;
        let (rx, ry) = (px - base.0, py - base.1);
        area.draw(&PathElement::new(vec![(rx - 6, ry), (rx, ry)], BLACK.stroke_width(1)))
            .map_err(draw_err)?;
        area.draw(&Text::new(
            label,
            (rx - 10 - tw as i32, ry - th as i32 / 2),
            font.clone(),
        ))
        .map_err(draw_err)?;
    }
    Ok(chart)
}

/// How a legend entry shows its series.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Swatch {
    Line,
    Circle,
    Triangle,
    /// A filled patch (a region's colour).
    Fill,
    Dashed,
    Dotted,
    /// A white line on a patch of the entry's colour (a curve drawn on it).
    LineOn,
    /// A marker filled with the entry's colour, outlined in black.
    Dot,
    /// An open square outlined in the entry's colour.
    Square,
}

#[derive(Clone, Debug)]
pub(crate) struct LegendEntry {
    pub swatch: Swatch,
    pub colour: RGBColor,
    pub label: String,
}

const SWATCH_W: i32 = 30;

/// Where each entry of a legend goes when laid out left to right and
/// wrapped at `width`: `(x, row)` per entry, and the number of rows.
fn legend_places<DB: plotters::prelude::DrawingBackend>(
    area: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    entries: &[LegendEntry],
    sz: &Sizes,
    width: u32,
) -> (Vec<(i32, i32)>, i32) {
    let font: plotters::style::TextStyle = (FONT, sz.legend).into();
    let gap = sz.legend as i32;
    let (mut x, mut row) = (gap, 0);
    let mut at = vec![];
    for e in entries {
        let tw = area.estimate_text_size(&e.label, &font).map_or(0, |(w, _)| w as i32);
        let w = SWATCH_W + gap / 2 + tw;
        if x > gap && x + w > width as i32 - gap {
            x = gap;
            row += 1;
        }
        at.push((x, row));
        x += w + 2 * gap;
    }
    (at, row + 1)
}

/// Height of the strip [`legend_strip`] needs on `area`.
pub(crate) fn legend_height<DB: plotters::prelude::DrawingBackend>(
    area: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    entries: &[LegendEntry],
    sz: &Sizes,
) -> u32 {
    let (_, rows) = legend_places(area, entries, sz, area.dim_in_pixel().0);
    rows as u32 * (sz.legend * 8 / 5) + sz.legend
}

/// A legend in its own strip (outside every chart, so it covers no data);
/// returns the strip's rectangle in canvas pixels.
pub(crate) fn legend_strip<DB: plotters::prelude::DrawingBackend>(
    area: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    entries: &[LegendEntry],
    sz: &Sizes,
) -> Result<crate::pen::Rect, String> {
    use plotters::prelude::*;
    let w = area.dim_in_pixel().0;
    let (places, _) = legend_places(area, entries, sz, w);
    let row_h = (sz.legend * 8 / 5) as i32;
    let font: plotters::style::TextStyle = (FONT, sz.legend).into();
    let r = (sz.line as i32 + 3).max(4);
    for (e, (x, row)) in entries.iter().zip(places) {
        let y = row * row_h + row_h / 2 + sz.legend as i32 / 4;
        let c = e.colour;
        match e.swatch {
            Swatch::Line => area.draw(&PathElement::new(
                vec![(x, y), (x + SWATCH_W, y)],
                c.stroke_width(sz.line + 1),
            )),
            Swatch::Circle => area.draw(&Circle::new((x + SWATCH_W / 2, y), r, c.stroke_width(sz.line.max(2)))),
            Swatch::Triangle => area.draw(&TriangleMarker::new((x + SWATCH_W / 2, y), r + 1, c.filled())),
            Swatch::Fill => area.draw(&Rectangle::new([(x, y - r - 2), (x + SWATCH_W, y + r + 2)], c.filled())),
            Swatch::Dashed | Swatch::Dotted => {
                let (on, off) = if matches!(e.swatch, Swatch::Dashed) {
                    (7, 4)
                } else {
                    (3, 3)
                };
                let mut x0 = x;
                while x0 < x + SWATCH_W {
                    area.draw(&PathElement::new(
                        vec![(x0, y), ((x0 + on).min(x + SWATCH_W), y)],
                        c.stroke_width(sz.line + 1),
                    ))
                    .map_err(draw_err)?;
                    x0 += on + off;
                }
                Ok(())
            }
            Swatch::LineOn => area
                .draw(&Rectangle::new([(x, y - r), (x + SWATCH_W, y + r)], c.filled()))
                .and_then(|_| {
                    area.draw(&PathElement::new(
                        vec![(x, y), (x + SWATCH_W, y)],
                        WHITE.stroke_width(sz.line + 1),
                    ))
                }),
            Swatch::Dot => area.draw(
                &(EmptyElement::at((x + SWATCH_W / 2, y))
                    + Circle::new((0, 0), r, c.filled())
                    + Circle::new((0, 0), r, BLACK.stroke_width(sz.line.max(1)))),
            ),
            Swatch::Square => area.draw(&Rectangle::new(
                [(x + SWATCH_W / 2 - r, y - r), (x + SWATCH_W / 2 + r, y + r)],
                c.stroke_width(sz.line.max(1)),
            )),
        }
        .map_err(draw_err)?;
        area.draw(&Text::new(
            e.label.clone(),
            (x + SWATCH_W + sz.legend as i32 / 2, y),
            font.clone().pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Left,
                plotters::style::text_anchor::VPos::Center,
            )),
        ))
        .map_err(draw_err)?;
    }
    Ok(crate::pen::Rect::of_area(area))
}

/// `1.2e-5` as `1.2×10⁻⁵`, `−0.5` with a proper minus sign.
pub fn sci(x: f64) -> String {
    if x == 0.0 || (1e-2..1e3).contains(&x.abs()) {
        // Four significant digits, no float noise.
        let digits = 3 - x.abs().log10().floor() as i32;
        let scale = 10f64.powi(digits.max(0));
        return format!("{}", (x * scale).round() / scale).replace('-', "−");
    }
    let e = x.abs().log10().floor() as i32;
    let m = x / 10f64.powi(e);
    let sup: String = e
        .to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            d => ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'][d.to_digit(10).unwrap_or(0) as usize],
        })
        .collect();
    let m = format!("{m:.3}");
    let m = m.trim_end_matches('0').trim_end_matches('.').replace('-', "−");
    format!("{m}×10{sup}")
}

#[cfg(test)]
mod tests {
    /// A stability map reads "red is unstable": the unstable fill is the
    /// warm one, and the two differ in lightness too (not by hue alone).
    #[test]
    fn unstable_is_drawn_warm_and_stable_cool() {
        let (u, s) = (super::UNSTABLE, super::STABLE);
        assert!(u.0 > u.2 + 100 && s.2 > s.0 + 50, "{u:?} {s:?}");
        let luma = |c: plotters::style::RGBColor| 0.299 * c.0 as f64 + 0.587 * c.1 as f64 + 0.114 * c.2 as f64;
        assert!((luma(u) - luma(s)).abs() > 30.0);
    }

    use super::{proper_minus, tick};

    #[test]
    fn minus_signs_are_typeset_and_hyphens_kept() {
        assert_eq!(proper_minus("about -5.8°, (-0.04, = -1"), "about −5.8°, (−0.04, = −1");
        assert_eq!(proper_minus("fd2-rkc2 e-5 x-1"), "fd2-rkc2 e-5 x-1");
    }

    #[test]
    fn tick_labels_use_the_minus_sign() {
        assert_eq!(tick(&-0.5), "−0.5");
        assert_eq!(crate::polar_map::tick_label(-0.025), "−0.025");
        assert_eq!(crate::polar_map::tick_label(0.005), "0.005");
    }

    #[test]
    fn nice_ticks_are_round_and_inside() {
        assert_eq!(super::nice_ticks(-6.596, 6.596), vec![-5.0, -2.5, 0.0, 2.5, 5.0]);
        let t = super::nice_ticks(0.0, 1.0);
        assert_eq!(t.len(), 6);
        assert!(
            t.iter()
                .zip([0.0, 0.2, 0.4, 0.6, 0.8, 1.0])
                .all(|(a, b)| (a - b).abs() < 1e-12),
            "{t:?}"
        );
    }

    #[test]
    fn ticks_have_minus_signs_and_grouped_thousands() {
        assert_eq!(tick(&-0.02), "−0.02");
        assert_eq!(tick(&150_000.0), "150\u{2009}000");
        assert_eq!(tick(&5000.0), "5000");
        assert_eq!(tick(&0.0), "0");
    }
}
