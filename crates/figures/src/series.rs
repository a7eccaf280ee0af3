//! Time series on one axis (Fig. 2b: `ψ̄(t)` and `φ̄(t)`), with a legend and
//! lines of notes (measured period and lag) under the plot.

use crate::style::{cartesian, draw_err as err, framed, FONT, SERIES};
use crate::Drawing;
use plotters::coord::Shift;
use plotters::prelude::*;

#[derive(Clone, Debug)]
pub struct Curve {
    pub label: String,
    pub points: Vec<(f64, f64)>,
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
        let (plot, sz) = framed(root, &self.title, &self.notes, self.width)?;
        let (x0, x1) = range(&self.curves, |p| p.0);
        let (y0, y1) = range(&self.curves, |p| p.1);
        let pad = 0.05 * (y1 - y0);
        let mut chart = cartesian(
            &plot,
            x0..x1,
            (y0 - pad)..(y1 + pad),
            (&self.x_label, &self.y_label),
            true,
            &sz,
        )?;
        for (k, c) in self.curves.iter().enumerate() {
            let col = SERIES[k % SERIES.len()];
            chart
                .draw_series(LineSeries::new(c.points.iter().copied(), col.stroke_width(sz.line)))
                .map_err(err)?
                .label(c.label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], col.stroke_width(3)));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, sz.legend))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(err)?;
        Ok(())
    }
}
