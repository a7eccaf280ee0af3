//! Time series on one axis (Fig. 2b: `ψ̄(t)` and `φ̄(t)`), with a legend and
//! lines of notes (measured period and lag) under the plot.

use crate::style::{draw_err as err, tick, titled, FONT, SERIES};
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
        root.fill(&WHITE).map_err(err)?;
        let (area, sz) = titled(root, &self.title, self.width)?;
        let note_h = (self.notes.len() as u32 + 1) * (sz.legend + 6);
        let (_, h) = area.dim_in_pixel();
        let (plot, foot) = area.split_vertically(h.saturating_sub(note_h));
        let (x0, x1) = range(&self.curves, |p| p.0);
        let (y0, y1) = range(&self.curves, |p| p.1);
        let pad = 0.05 * (y1 - y0);
        let mut chart = ChartBuilder::on(&plot)
            .margin(sz.tick)
            .x_label_area_size(sz.label * 3)
            .y_label_area_size(sz.label * 4)
            .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .label_style((FONT, sz.tick))
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .axis_desc_style((FONT, sz.label))
            .light_line_style(RGBColor(0xee, 0xee, 0xee))
            .draw()
            .map_err(err)?;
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
        let font = (FONT, sz.legend).into_font();
        for (k, line) in self.notes.iter().enumerate() {
            foot.draw(&Text::new(
                line.clone(),
                (sz.legend as i32, (k as u32 * (sz.legend + 6)) as i32),
                font.clone(),
            ))
            .map_err(err)?;
        }
        Ok(())
    }
}
