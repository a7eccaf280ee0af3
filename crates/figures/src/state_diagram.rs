//! Fig. 2c: the classified states of a `(λ, ζ)` sweep as an ensemble
//! diagram — each cell a square split into bands whose widths are the
//! fractions of its runs (seeds) in each state — with a legend of all
//! states and the paper's named points ringed.

use crate::pen::{ChartLayout, Rect};
use crate::style::{cartesian, draw_err as err, framed, legend_height, legend_strip, LegendEntry, Swatch, FONT};
use crate::Drawing;
use plotters::coord::Shift;
use plotters::prelude::*;

/// One colour per displayed category: the classifier's states in
/// `analysis::classify::State::ALL` order (stable, stripes, diamonds,
/// oscillating, travelling wave, rotating, domain mosaic), then the kinds
/// of "other" (drifting, evolving, irregular) in greys.
pub(crate) const STATE_COLOURS: [RGBColor; 10] = [
    RGBColor(0xe8, 0xe8, 0xe8),
    RGBColor(0x00, 0x72, 0xb2),
    RGBColor(0x00, 0x9e, 0x73),
    RGBColor(0xd5, 0x5e, 0x00),
    RGBColor(0xcc, 0x79, 0xa7),
    RGBColor(0xe6, 0x9f, 0x00),
    RGBColor(0x56, 0xb4, 0xe9),
    RGBColor(0x66, 0x66, 0x66),
    RGBColor(0xa8, 0xa8, 0xa8),
    RGBColor(0x22, 0x22, 0x22),
];

/// The runs at one `(x, y)`.
#[derive(Clone, Debug)]
pub struct StateCell {
    pub x: f64,
    pub y: f64,
    /// Runs in each category (indices into the diagram's `state_names`).
    pub counts: Vec<usize>,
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
    pub cells: Vec<StateCell>,
}

/// Distinct sorted values.
fn levels(v: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut l: Vec<f64> = v.collect();
    l.sort_by(f64::total_cmp);
    l.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    l
}

/// Half the smallest gap between levels (the cell's half width), and the
/// padded range.
fn extent(l: &[f64]) -> (f64, (f64, f64)) {
    let gap = l.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
    let half = if gap.is_finite() { 0.42 * gap } else { 0.01 };
    (half, (l[0] - 1.4 * half, l[l.len() - 1] + 1.4 * half))
}

impl Drawing for StateDiagram {
    fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// The legend goes under the chart: taller than the default.
    fn paper_inches(&self) -> (f64, f64) {
        (crate::pen::ONE_COLUMN_IN, 3.6)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, pen: &crate::pen::Pen) -> Result<(), String> {
        let (body, sz) = framed(root, &self.title, &self.notes, pen)?;
        let (w, h) = body.dim_in_pixel();
        let totals: Vec<usize> = (0..self.state_names.len())
            .map(|k| self.cells.iter().map(|c| c.counts.get(k).copied().unwrap_or(0)).sum())
            .collect();
        let texts: Vec<String> = self
            .state_names
            .iter()
            .zip(&totals)
            .map(|(name, n)| match n {
                0 => format!("{name} (none)"),
                n => format!("{name} ({n})"),
            })
            .collect();
        let entries: Vec<LegendEntry> = texts
            .iter()
            .enumerate()
            .map(|(k, t)| LegendEntry {
                swatch: Swatch::Fill,
                colour: STATE_COLOURS[k % STATE_COLOURS.len()],
                label: t.clone(),
            })
            .collect();
        let font = (FONT, sz.tick).into_font();
        let widest = texts
            .iter()
            .map(|t| body.estimate_text_size(t, &font.clone().into()).map_or(0, |(tw, _)| tw))
            .max()
            .unwrap_or(0);
        let (plot, legend) = if pen.paper() {
            body.split_vertically(h - legend_height(&body, &entries, &sz))
        } else {
            body.split_horizontally(w - (widest + 30 + 2 * sz.tick).max(w / 4))
        };
        let (xs, ys) = (
            levels(self.cells.iter().map(|c| c.x)),
            levels(self.cells.iter().map(|c| c.y)),
        );
        if xs.is_empty() {
            return Err("a state diagram needs at least one cell".into());
        }
        let ((hx, xr), (hy, yr)) = (extent(&xs), extent(&ys));
        let mut chart = cartesian(
            &plot,
            xr.0..xr.1,
            yr.0..yr.1,
            (&self.x_label, &self.y_label),
            false,
            &sz,
        )?;
        // Every cell's corners and centre, for the legend-overlap check.
        let points: Vec<(i32, i32)> = self
            .cells
            .iter()
            .flat_map(|c| {
                [(-1.0, -1.0), (1.0, -1.0), (0.0, 0.0), (-1.0, 1.0), (1.0, 1.0)]
                    .map(|(a, b)| (c.x + a * hx, c.y + b * hy))
            })
            .map(|p| chart.backend_coord(&p))
            .collect();
        for c in &self.cells {
            let total: usize = c.counts.iter().sum();
            let mut x = c.x - hx;
            for (k, &n) in c.counts.iter().enumerate() {
                if n == 0 {
                    continue;
                }
                let dx = 2.0 * hx * n as f64 / total.max(1) as f64;
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(x, c.y - hy), (x + dx, c.y + hy)],
                        STATE_COLOURS[k % STATE_COLOURS.len()].filled(),
                    )))
                    .map_err(err)?;
                x += dx;
            }
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(c.x - hx, c.y - hy), (c.x + hx, c.y + hy)],
                    BLACK.stroke_width(1),
                )))
                .map_err(err)?;
            if let Some(name) = &c.name {
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(c.x - 1.18 * hx, c.y - 1.18 * hy), (c.x + 1.18 * hx, c.y + 1.18 * hy)],
                        BLACK.stroke_width(3),
                    )))
                    .map_err(err)?;
                chart
                    .draw_series(std::iter::once(
                        EmptyElement::at((c.x - 1.18 * hx, c.y + 1.18 * hy))
                            + Text::new(
                                name.clone(),
                                (2, -(sz.legend as i32) - 4),
                                (FONT, sz.legend).into_font().style(FontStyle::Bold),
                            ),
                    ))
                    .map_err(err)?;
            }
        }
        if pen.paper() {
            let rect = legend_strip(&legend, &entries, &sz)?;
            pen.chart(ChartLayout {
                legend: Some(rect),
                points,
            });
            return Ok(());
        }
        pen.chart(ChartLayout {
            legend: Some(Rect::of_area(&legend)),
            points,
        });
        let y_step = (sz.tick as f64 * 1.7) as i32;
        let runs: usize = totals.iter().sum();
        legend
            .draw(&Text::new(
                format!("{runs} runs in {} cells", self.cells.len()),
                (10, sz.label as i32),
                font.clone(),
            ))
            .map_err(err)?;
        for (k, text) in texts.into_iter().enumerate() {
            let y = sz.label as i32 * 2 + k as i32 * y_step;
            let col = STATE_COLOURS[k % STATE_COLOURS.len()];
            legend
                .draw(&Rectangle::new(
                    [(10, y), (10 + sz.tick as i32, y + sz.tick as i32)],
                    col.filled(),
                ))
                .map_err(err)?;
            legend
                .draw(&Rectangle::new(
                    [(10, y), (10 + sz.tick as i32, y + sz.tick as i32)],
                    BLACK.stroke_width(1),
                ))
                .map_err(err)?;
            legend
                .draw(&Text::new(text, (18 + sz.tick as i32, y), font.clone()))
                .map_err(err)?;
        }
        Ok(())
    }
}
