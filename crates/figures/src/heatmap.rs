//! Kymographs (Fig. 2d): one or more fields over `(x, t)` as coloured cells,
//! side by side with a shared time axis and one colour bar; angles use a
//! cyclic map since they are defined modulo π.

use crate::colormap::colour_bar;
use crate::style::{cartesian, draw_err as err, framed, FONT};
use crate::Drawing;
use plotters::coord::Shift;
use plotters::prelude::*;

#[derive(Clone)]
pub struct HeatPanel {
    /// Printed above the panel (which line, the measured wave).
    pub subtitle: String,
    pub x_label: String,
    /// Cell edges: `x.len() = nx + 1`, `y.len() = ny + 1`.
    pub x_edges: Vec<f64>,
    pub y_edges: Vec<f64>,
    /// `[ny, nx]`.
    pub values: Vec<f64>,
}

#[derive(Clone)]
pub struct Heatmap {
    pub title: String,
    pub y_label: String,
    pub colour_label: String,
    pub notes: Vec<String>,
    pub width: u32,
    pub height: u32,
    pub panels: Vec<HeatPanel>,
    /// Panels per row (a run's kymographs along `z` and `s` side by side,
    /// one row per run); 0 puts them all in one row.
    pub columns: usize,
    pub range: (f64, f64),
    pub ticks: Vec<f64>,
    pub map: fn(f64) -> RGBColor,
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &HeatPanel,
    y_label: &str,
    map: fn(f64) -> RGBColor,
    sz: &crate::style::Sizes,
) -> Result<(), String> {
    let area = area.titled(&p.subtitle, (FONT, sz.legend)).map_err(err)?;
    let (nx, ny) = (p.x_edges.len() - 1, p.y_edges.len() - 1);
    let (x0, x1) = (p.x_edges[0], p.x_edges[nx]);
    let (y0, y1) = (p.y_edges[0], p.y_edges[ny]);
    let mut chart = cartesian(&area, x0..x1, y0..y1, (&p.x_label, y_label), false, sz)?;
    chart
        .draw_series((0..ny).flat_map(|r| {
            (0..nx).map(move |c| {
                Rectangle::new(
                    [(p.x_edges[c], p.y_edges[r]), (p.x_edges[c + 1], p.y_edges[r + 1])],
                    map(p.values[r * nx + c]).filled(),
                )
            })
        }))
        .map_err(err)?;
    Ok(())
}

impl Drawing for Heatmap {
    fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// Both columns of the page: two kymographs side by side, each with its
    /// time axis and subtitle, and a colour bar do not fit one column at
    /// 7 pt (tried: the subtitles ran into each other and into the bar).
    fn paper_inches(&self) -> (f64, f64) {
        let n = self.panels.len().max(1);
        let cols = if self.columns == 0 { n } else { self.columns.min(n) };
        (crate::pen::TWO_COLUMN_IN, 0.5 + 2.0 * n.div_ceil(cols) as f64)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, pen: &crate::pen::Pen) -> Result<(), String> {
        let (body, sz) = framed(root, &self.title, &self.notes, pen)?;
        let (w, _) = body.dim_in_pixel();
        let widest = self
            .ticks
            .iter()
            .map(|t| format!("{t:.0}").chars().count())
            .max()
            .unwrap_or(1);
        let (plots, bar) = body.split_horizontally(w - crate::colormap::colour_bar_width(&sz, widest).max(w / 8));
        let n = self.panels.len().max(1);
        let cols = if self.columns == 0 { n } else { self.columns.min(n) };
        let rows = n.div_ceil(cols);
        let (pw, ph) = plots.dim_in_pixel();
        let x_breaks: Vec<u32> = (1..cols).map(|k| k as u32 * pw / cols as u32).collect();
        let y_breaks: Vec<u32> = (1..rows).map(|k| k as u32 * ph / rows as u32).collect();
        for (area, p) in plots.split_by_breakpoints(x_breaks, y_breaks).iter().zip(&self.panels) {
            draw_panel(area, p, &self.y_label, self.map, &sz)?;
        }
        let fmt = |v: f64| format!("{v:.0}").replace('-', "−");
        let map = self.map;
        colour_bar(
            &bar.margin(sz.tick * 2, sz.label * 2 + sz.tick, 0, 0),
            &|v| map(v),
            self.range,
            &self.ticks,
            &fmt,
            &self.colour_label,
            &sz,
        )?;
        Ok(())
    }
}
