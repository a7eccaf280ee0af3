//! Time series on one axis (Fig. 2b: `ψ̄(t)` and `φ̄(t)`), as lines or as
//! markers (the paper plots its nematic angle as green circles and the
//! deformation angle as orange triangles), with the legend in a strip above
//! the plot, never on the data, and lines of notes under it.

use crate::style::{cartesian_with_ticks, draw_err as err, framed, FONT, SERIES};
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

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (body, sz) = framed(root, &self.title, &self.notes, self.width)?;
        let strip = sz.legend * 2 + 4;
        let (legend, plot) = body.split_vertically(strip);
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
        let font = (FONT, sz.legend).into_font();
        let mut x = sz.label as i32 * 4;
        for (k, c) in self.curves.iter().enumerate() {
            let col = c.colour.unwrap_or(SERIES[k % SERIES.len()]);
            let pts = c.points.iter().copied();
            match c.mark {
                Mark::Line => {
                    chart
                        .draw_series(LineSeries::new(pts, col.stroke_width(sz.line)))
                        .map_err(err)?;
                }
                Mark::Circles => {
                    chart
                        .draw_series(pts.map(|p| Circle::new(p, r, col.stroke_width(2))))
                        .map_err(err)?;
                }
                Mark::Triangles => {
                    chart
                        .draw_series(pts.map(|p| TriangleMarker::new(p, r + 1, col.filled())))
                        .map_err(err)?;
                }
            }
            // The legend entry, in the strip above the plot.
            let y = (strip / 2) as i32;
            match c.mark {
                Mark::Line => legend.draw(&PathElement::new(vec![(x, y), (x + 28, y)], col.stroke_width(3))),
                Mark::Circles => legend.draw(&Circle::new((x + 14, y), r, col.stroke_width(2))),
                Mark::Triangles => legend.draw(&TriangleMarker::new((x + 14, y), r + 1, col.filled())),
            }
            .map_err(err)?;
            legend
                .draw(&Text::new(
                    c.label.clone(),
                    (x + 36, y - sz.legend as i32 / 2),
                    font.clone(),
                ))
                .map_err(err)?;
            let (tw, _) = legend.estimate_text_size(&c.label, &font.clone().into()).map_err(err)?;
            x += 36 + tw as i32 + sz.legend as i32 * 2;
        }
        Ok(())
    }
}
