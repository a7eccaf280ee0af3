//! Time series on one axis (Fig. 2b: `ψ̄(t)` and `φ̄(t)`), as lines or as
//! markers (the paper plots its nematic angle as green circles and the
//! deformation angle as orange triangles), with the legend in a strip above
//! the plot, never on the data, and lines of notes under it.

use crate::pen::ChartLayout;
use crate::style::{
    cartesian_with_ticks, draw_err as err, framed, legend_height, legend_strip, LegendEntry, Swatch, SERIES,
};
use crate::Drawing;
use plotters::coord::Shift;
use plotters::prelude::*;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mark {
    Line,
    Circles,
    Triangles,
}

#[derive(Clone, Debug)]
pub struct Curve {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub mark: Mark,
    /// `None`: the house series colour of its index.
    pub colour: Option<RGBColor>,
}

impl Curve {
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>) -> Curve {
        Curve {
            label: label.into(),
            points,
            mark: Mark::Line,
            colour: None,
        }
    }
}

#[derive(Clone, Debug)]
pub struct TimeSeries {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub notes: Vec<String>,
    pub width: u32,
    pub height: u32,
    pub curves: Vec<Curve>,
    /// A fixed y range with its ticks (wrapped angles: −90…90 by 45), else
    /// the data's range.
    pub y_range: Option<(f64, f64, Vec<f64>)>,
}

fn range(curves: &[Curve], f: impl Fn(&(f64, f64)) -> f64) -> (f64, f64) {
    let (lo, hi) = curves
        .iter()
        .flat_map(|c| c.points.iter().map(&f))
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(v), h.max(v)));
    if !lo.is_finite() {
        (0.0, 1.0)
    } else if hi - lo < 1e-12 {
        (lo - 1.0, hi + 1.0)
    } else {
        (lo, hi)
    }
}

impl Drawing for TimeSeries {
    fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// A time axis wants the width of the page.
    fn paper_inches(&self) -> (f64, f64) {
        (crate::pen::TWO_COLUMN_IN, 2.4)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, pen: &crate::pen::Pen) -> Result<(), String> {
        let (body, sz) = framed(root, &self.title, &self.notes, pen)?;
        let entries: Vec<LegendEntry> = self
            .curves
            .iter()
            .enumerate()
            .map(|(k, c)| LegendEntry {
                swatch: match c.mark {
                    Mark::Line => Swatch::Line,
                    Mark::Circles => Swatch::Circle,
                    Mark::Triangles => Swatch::Triangle,
                },
                colour: c.colour.unwrap_or(SERIES[k % SERIES.len()]),
                label: c.label.clone(),
            })
            .collect();
        let (legend, plot) = body.split_vertically(legend_height(&body, &entries, &sz));
        let (x0, x1) = range(&self.curves, |p| p.0);
        let (y0, y1, ticks) = match &self.y_range {
            Some((a, b, t)) => (*a, *b, Some(t.clone())),
            None => {
                let (a, b) = range(&self.curves, |p| p.1);
                let pad = 0.05 * (b - a);
                (a - pad, b + pad, None)
            }
        };
        let mut chart = cartesian_with_ticks(
            &plot,
            x0..x1,
            y0..y1,
            (&self.x_label, &self.y_label),
            ticks.as_deref(),
            &sz,
        )?;
        let r = (sz.line as i32 + 2).max(3);
        let mut points = vec![];
        for (c, e) in self.curves.iter().zip(&entries) {
            let col = e.colour;
            let pts = c.points.iter().copied();
            points.extend(c.points.iter().map(|p| chart.backend_coord(p)));
            match c.mark {
                Mark::Line => {
                    chart
                        .draw_series(LineSeries::new(pts, col.stroke_width(sz.line)))
                        .map_err(err)?;
                }
                Mark::Circles => {
                    chart
                        .draw_series(pts.map(|p| Circle::new(p, r, col.stroke_width(sz.line.max(2)))))
                        .map_err(err)?;
                }
                Mark::Triangles => {
                    chart
                        .draw_series(pts.map(|p| TriangleMarker::new(p, r + 1, col.filled())))
                        .map_err(err)?;
                }
            }
        }
        pen.chart(ChartLayout {
            legend: Some(legend_strip(&legend, &entries, &sz)?),
            points,
        });
        Ok(())
    }
}
