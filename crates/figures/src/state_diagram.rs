//! Fig. 2c: the classified state of every run of a `(λ, ζ)` sweep as a
//! coloured square, with a legend of all states and the named points ringed.

use crate::style::{cartesian, draw_err as err, framed, FONT};
use crate::Drawing;
use plotters::coord::Shift;
use plotters::prelude::*;

/// One colour per displayed category: the classifier's states in
/// `analysis::classify::State::ALL` order (stable … travelling wave), then
/// the kinds of "other" (drifting, evolving, irregular) in greys.
pub const STATE_COLOURS: [RGBColor; 8] = [
    RGBColor(0xe0, 0xe0, 0xe0),
    RGBColor(0x00, 0x72, 0xb2),
    RGBColor(0x00, 0x9e, 0x73),
    RGBColor(0xd5, 0x5e, 0x00),
    RGBColor(0xcc, 0x79, 0xa7),
    RGBColor(0x55, 0x55, 0x55),
    RGBColor(0x99, 0x99, 0x99),
    RGBColor(0x11, 0x11, 0x11),
];

#[derive(Clone, Debug)]
pub struct StatePoint {
    pub x: f64,
    pub y: f64,
    pub state: usize,
    /// A named point of the paper, ringed and labelled.
    pub name: Option<String>,
}

#[derive(Clone, Debug)]
pub struct StateDiagram {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub state_names: Vec<String>,
    pub notes: Vec<String>,
    pub width: u32,
    pub height: u32,
    pub points: Vec<StatePoint>,
}

fn span(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| (l.min(x), h.max(x)));
    let pad = if hi > lo { 0.12 * (hi - lo) } else { 0.01 };
    (lo - pad, hi + pad)
}

impl Drawing for StateDiagram {
    fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (body, sz) = framed(root, &self.title, &self.notes, self.width)?;
        let (w, _) = body.dim_in_pixel();
        let (plot, legend) = body.split_horizontally(w - (w * 3 / 10).max(200));
        let (x0, x1) = span(self.points.iter().map(|p| p.x));
        let (y0, y1) = span(self.points.iter().map(|p| p.y));
        let mut chart = cartesian(&plot, x0..x1, y0..y1, (&self.x_label, &self.y_label), true, &sz)?;
        let half = (sz.label as i32).max(10);
        for p in &self.points {
            let col = STATE_COLOURS[p.state % STATE_COLOURS.len()];
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at((p.x, p.y)) + Rectangle::new([(-half, -half), (half, half)], col.filled()),
                ))
                .map_err(err)?;
            if let Some(name) = &p.name {
                chart
                    .draw_series(std::iter::once(
                        EmptyElement::at((p.x, p.y))
                            + Circle::new((0, 0), (half as f64 * 1.7) as i32, BLACK.stroke_width(3))
                            + Text::new(name.clone(), (half * 2, -half * 2), (FONT, sz.legend).into_font()),
                    ))
                    .map_err(err)?;
            }
        }
        let font = (FONT, sz.legend).into_font();
        let y_step = (sz.legend * 2) as i32;
        for (k, name) in self.state_names.iter().enumerate() {
            let y = sz.label as i32 * 2 + k as i32 * y_step;
            let col = STATE_COLOURS[k % STATE_COLOURS.len()];
            let present = self.points.iter().any(|p| p.state == k);
            legend
                .draw(&Rectangle::new(
                    [(10, y), (10 + sz.legend as i32, y + sz.legend as i32)],
                    col.filled(),
                ))
                .map_err(err)?;
            let text = if present {
                name.clone()
            } else {
                format!("{name} (none)")
            };
            legend
                .draw(&Text::new(text, (20 + sz.legend as i32, y), font.clone()))
                .map_err(err)?;
        }
        Ok(())
    }
}
