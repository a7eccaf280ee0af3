//! What a drawing is handed besides its canvas: the figure style, and a
//! place to report what the canvas alone cannot hold — the raster layers
//! of the 3D renders (embedded in the SVG as images, so the SVG, the PNG
//! rasterised from it and the PDF converted from it stay one picture) and
//! where legends and data went (so a test can check that no legend covers a
//! plotted point).

use std::cell::RefCell;

/// How a figure is dressed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Style {
    /// For a journal: sized in inches at `PAPER_DPI`, fonts 7–9 pt, no
    /// notes under the drawing (parameters and hashes stay in the file's
    /// metadata), legends outside the data.
    Paper,
    /// For a lab notebook: large, with the parameters, the classifier's
    /// reading and the run hashes written under the drawing.
    Annotated,
}

/// Print resolution of the paper style; the PNG's pHYs chunk says it.
pub(crate) const PAPER_DPI: f64 = 300.0;
/// Nominal resolution of the annotated style (screen figures).
pub(crate) const ANNOTATED_DPI: f64 = 150.0;
/// A one-column figure of a two-column journal, in inches.
pub const ONE_COLUMN_IN: f64 = 3.4;
/// A figure across both columns, in inches.
pub(crate) const TWO_COLUMN_IN: f64 = 7.0;

impl Style {
    pub fn dpi(self) -> f64 {
        match self {
            Style::Paper => PAPER_DPI,
            Style::Annotated => ANNOTATED_DPI,
        }
    }

    /// The file-name suffix of the style (`fig1d.png`, `fig1d.annotated.png`).
    pub(crate) fn suffix(self) -> &'static str {
        match self {
            Style::Paper => "",
            Style::Annotated => ".annotated",
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Style::Paper => "paper",
            Style::Annotated => "annotated",
        }
    }

    pub const ALL: [Style; 2] = [Style::Paper, Style::Annotated];
}

/// A rectangle in canvas pixels, `x0 ≤ x < x1`, `y0 ≤ y < y1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rect {
    pub x0: i32,
    pub y0: i32,
    pub x1: i32,
    pub y1: i32,
}

impl Rect {
    /// Where `area` lies on the canvas.
    pub(crate) fn of_area<DB: plotters::prelude::DrawingBackend>(
        area: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    ) -> Rect {
        let ((x, y), (w, h)) = (area.get_base_pixel(), area.dim_in_pixel());
        Rect {
            x0: x,
            y0: y,
            x1: x + w as i32,
            y1: y + h as i32,
        }
    }

    pub fn contains(&self, (x, y): (i32, i32)) -> bool {
        x >= self.x0 && x < self.x1 && y >= self.y0 && y < self.y1
    }
}

/// An RGBA image placed on the canvas (straight alpha, row-major).
#[derive(Clone, Debug)]
pub struct Raster {
    pub at: Rect,
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
}

/// One chart's legend and the data points it must not cover.
#[derive(Clone, Debug, Default)]
pub struct ChartLayout {
    pub legend: Option<Rect>,
    pub points: Vec<(i32, i32)>,
}

/// Everything a drawing reported.
#[derive(Clone, Debug, Default)]
pub struct Layout {
    pub rasters: Vec<Raster>,
    pub charts: Vec<ChartLayout>,
}

pub struct Pen {
    pub style: Style,
    layout: RefCell<Layout>,
}

impl Pen {
    pub fn new(style: Style) -> Pen {
        Pen {
            style,
            layout: RefCell::new(Layout::default()),
        }
    }

    pub fn paper(&self) -> bool {
        self.style == Style::Paper
    }

    pub(crate) fn raster(&self, r: Raster) {
        self.layout.borrow_mut().rasters.push(r);
    }

    pub(crate) fn chart(&self, c: ChartLayout) {
        self.layout.borrow_mut().charts.push(c);
    }

    pub(crate) fn into_layout(self) -> Layout {
        self.layout.into_inner()
    }
}
