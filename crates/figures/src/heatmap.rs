//! A kymograph (Fig. 2d): a field over `(z/R, t)` as coloured cells, with a
//! colour bar; angles use a cyclic map since they are defined modulo π.

use crate::colormap::colour_bar;
use crate::style::{cartesian, draw_err as err, framed};
use crate::Drawing;
use plotters::coord::Shift;
use plotters::prelude::*;

#[derive(Clone)]
pub struct Heatmap {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub colour_label: String,
    pub notes: Vec<String>,
    pub width: u32,
    pub height: u32,
    /// Cell edges: `x.len() = nx + 1`, `y.len() = ny + 1`.
    pub x_edges: Vec<f64>,
    pub y_edges: Vec<f64>,
    /// `[ny, nx]`.
    pub values: Vec<f64>,
    pub range: (f64, f64),
    pub ticks: Vec<f64>,
    pub map: fn(f64) -> RGBColor,
}

impl Drawing for Heatmap {
    fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (body, sz) = framed(root, &self.title, &self.notes, self.width)?;
        let (w, _) = body.dim_in_pixel();
        let (plot, bar) = body.split_horizontally(w - (w / 8).max(110));
        let (nx, ny) = (self.x_edges.len() - 1, self.y_edges.len() - 1);
        let (x0, x1) = (self.x_edges[0], self.x_edges[nx]);
        let (y0, y1) = (self.y_edges[0], self.y_edges[ny]);
        let mut chart = cartesian(&plot, x0..x1, y0..y1, (&self.x_label, &self.y_label), false, &sz)?;
        let map = self.map;
        chart
            .draw_series((0..ny).flat_map(|r| {
                (0..nx).map(move |c| {
                    Rectangle::new(
                        [
                            (self.x_edges[c], self.y_edges[r]),
                            (self.x_edges[c + 1], self.y_edges[r + 1]),
                        ],
                        map(self.values[r * nx + c]).filled(),
                    )
                })
            }))
            .map_err(err)?;
        let fmt = |v: f64| format!("{v:.0}");
        colour_bar(
            &bar.margin(sz.tick * 2, sz.label * 3, 0, 0),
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
