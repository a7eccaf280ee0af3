//! Fonts, sizes and colours shared by every figure. The font is DejaVu Sans,
//! embedded (its licence is `assets/DejaVuSans.LICENSE`), so that PNGs look
//! the same on every machine; with plotters' `ttf` feature off, ab_glyph
//! renders exactly the font registered here.

use plotters::style::{FontStyle, RGBColor};
use std::sync::Once;

pub const FONT: &str = "sans-serif";
static REGISTER: Once = Once::new();

/// Registers the embedded font; idempotent.
pub fn register_fonts() {
    REGISTER.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../assets/DejaVuSans.ttf");
        if plotters::style::register_font(FONT, FontStyle::Normal, bytes).is_err() {
            panic!("the embedded DejaVu Sans font failed to load");
        }
    });
}

/// Font sizes in pixels for a figure of `width` pixels: sized so a figure
/// printed one column wide (≈ 8.5 cm) keeps labels near 8–9 pt.
#[derive(Clone, Copy, Debug)]
pub struct Sizes {
    pub title: u32,
    pub label: u32,
    pub tick: u32,
    pub legend: u32,
    pub line: u32,
}

impl Sizes {
    pub fn for_width(width: u32) -> Sizes {
        let s = |frac: f64| ((width as f64 * frac).round() as u32).max(10);
        Sizes {
            title: s(0.030),
            label: s(0.026),
            tick: s(0.022),
            legend: s(0.021),
            line: (width / 500).max(2),
        }
    }
}

/// The paper's Fig. 1d/e palette: stable red, unstable navy.
pub const STABLE: RGBColor = RGBColor(0xd7, 0x30, 0x27);
pub const UNSTABLE: RGBColor = RGBColor(0x1f, 0x2a, 0x6b);
/// Colour-blind-safe series colours (Okabe–Ito).
pub const SERIES: [RGBColor; 8] = [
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
pub fn draw_err<E: std::fmt::Debug>(e: E) -> String {
    format!("{e:?}")
}

/// The figure's title on top of `root` (with room above it), the area below
/// it and the sizes for a figure `width` pixels wide.
pub fn titled<DB: plotters::prelude::DrawingBackend>(
    root: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    width: u32,
) -> Result<(plotters::prelude::DrawingArea<DB, plotters::coord::Shift>, Sizes), String> {
    let sz = Sizes::for_width(width);
    let area = root
        .margin(sz.title / 2, 0, 0, 0)
        .titled(title, (FONT, sz.title))
        .map_err(draw_err)?;
    Ok((area, sz))
}

/// An axis tick without float noise: `5000`, `0.25`, `1.5e-5`.
pub fn tick(v: &f64) -> String {
    let v = *v;
    // Below 1e-12, a tick on a range of order 1e-2 is zero plus rounding.
    if v.abs() < 1e-12 {
        "0".into()
    } else if v.abs() >= 1e5 || v.abs() < 1e-3 {
        format!("{v:.1e}")
    } else {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// A white figure with the title on top and `notes`, one per line, at the
/// bottom; returns the area between them and the sizes.
pub fn framed<DB: plotters::prelude::DrawingBackend>(
    root: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    notes: &[String],
    width: u32,
) -> Result<(plotters::prelude::DrawingArea<DB, plotters::coord::Shift>, Sizes), String> {
    use plotters::prelude::*;
    root.fill(&WHITE).map_err(draw_err)?;
    let (area, sz) = titled(root, title, width)?;
    let line_h = sz.legend + 6;
    let (_, h) = area.dim_in_pixel();
    let (body, foot) = area.split_vertically(h.saturating_sub((notes.len() as u32 + 1) * line_h));
    let font = (FONT, sz.legend).into_font();
    for (k, line) in notes.iter().enumerate() {
        foot.draw(&Text::new(
            line.clone(),
            (sz.legend as i32, (k as u32 * line_h) as i32),
            font.clone(),
        ))
        .map_err(draw_err)?;
    }
    Ok((body, sz))
}

type Chart<'a, DB> = plotters::prelude::ChartContext<
    'a,
    DB,
    plotters::prelude::Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// A cartesian chart on `area` with labelled axes in the house style
/// (ticks without float noise; a light grid unless `grid` is false).
pub fn cartesian<'a, DB: plotters::prelude::DrawingBackend>(
    area: &'a plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
    (x_label, y_label): (&str, &str),
    grid: bool,
    sz: &Sizes,
) -> Result<Chart<'a, DB>, String> {
    use plotters::prelude::*;
    let mut chart = ChartBuilder::on(area)
        .margin(sz.tick)
        .x_label_area_size(sz.label * 3)
        .y_label_area_size(sz.label * 4)
        .build_cartesian_2d(x, y)
        .map_err(draw_err)?;
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(x_label)
        .y_desc(y_label)
        .label_style((FONT, sz.tick))
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .axis_desc_style((FONT, sz.label))
        .light_line_style(RGBColor(0xee, 0xee, 0xee));
    if !grid {
        mesh.disable_mesh();
    }
    mesh.draw().map_err(draw_err)?;
    Ok(chart)
}
