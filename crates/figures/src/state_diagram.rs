//! Fig. 2c: the classified states of a `(λ, ζ)` sweep as an ensemble
//! diagram. The sweeps' levels are uneven (λ from −0.08 to 0.04 in steps of
//! 0.01 to 0.03), so both axes are categories: one cell per level, evenly
//! spaced and labelled with its value. Each cell is a square split into
//! bands whose widths are the fractions of its runs (seeds) in each state,
//! each band carrying the state's mark as well as its colour, so the diagram
//! reads without colour; the legend lists only the states present, and the
//! paper's named points are boxed.

use crate::pen::{ChartLayout, Rect};
use crate::style::{draw_err as err, framed, legend_height, legend_strip, Chart, LegendEntry, Sizes, Swatch, FONT};
use crate::Drawing;
use plotters::coord::Shift;
use plotters::prelude::*;

/// A state as the diagram draws it.
#[derive(Clone, Debug)]
pub struct StateCategory {
    pub name: String,
    /// One or two letters drawn in the state's bands.
    pub mark: String,
    /// sRGB.
    pub colour: [u8; 3],
}

impl StateCategory {
    fn rgb(&self) -> RGBColor {
        let [r, g, b] = self.colour;
        RGBColor(r, g, b)
    }
}

/// The runs at one `(x, y)`.
#[derive(Clone, Debug)]
pub struct StateCell {
    pub x: f64,
    pub y: f64,
    /// Runs in each category (indices into the diagram's `categories`).
    pub counts: Vec<usize>,
    /// A named point of the paper, boxed and labelled.
    pub name: Option<String>,
}

#[derive(Clone, Debug)]
pub struct StateDiagram {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub categories: Vec<StateCategory>,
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

/// The position of `v` among `levels`.
fn index_of(levels: &[f64], v: f64) -> f64 {
    levels.iter().position(|l| (l - v).abs() < 1e-12).unwrap_or(0) as f64
}

/// A level as its tick label, with a proper minus sign.
fn level_text(v: f64) -> String {
    format!("{v}").replace('-', "−")
}

/// Half the width of a cell, in category units (the gap between cells
/// holds a named point's box and label).
const HALF: f64 = 0.38;

impl StateDiagram {
    /// Runs per category over the whole diagram.
    fn totals(&self) -> Vec<usize> {
        (0..self.categories.len())
            .map(|k| self.cells.iter().map(|c| c.counts.get(k).copied().unwrap_or(0)).sum())
            .collect()
    }

    /// The legend: the categories present, each with its mark and count.
    fn legend(&self) -> Vec<(usize, String)> {
        self.totals()
            .into_iter()
            .enumerate()
            .filter(|(_, n)| *n > 0)
            .map(|(k, n)| {
                let c = &self.categories[k];
                (k, format!("{} {} ({n})", c.mark, c.name))
            })
            .collect()
    }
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
        let present = self.legend();
        let entries: Vec<LegendEntry> = present
            .iter()
            .map(|(k, t)| LegendEntry {
                swatch: Swatch::Fill,
                colour: self.categories[*k].rgb(),
                label: t.clone(),
            })
            .collect();
        let font = (FONT, sz.tick).into_font();
        let widest = present
            .iter()
            .map(|(_, t)| body.estimate_text_size(t, &font.clone().into()).map_or(0, |(tw, _)| tw))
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
        let mut chart = crate::style::categorical(
            &plot,
            (&xs.iter().map(|v| level_text(*v)).collect::<Vec<_>>(), &self.x_label),
            (&ys.iter().map(|v| level_text(*v)).collect::<Vec<_>>(), &self.y_label),
            &sz,
        )?;
        let at = |c: &StateCell| (index_of(&xs, c.x), index_of(&ys, c.y));
        // Every cell's corners and centre, for the legend-overlap check.
        let points: Vec<(i32, i32)> = self
            .cells
            .iter()
            .flat_map(|c| {
                let (x, y) = at(c);
                [(-1.0, -1.0), (1.0, -1.0), (0.0, 0.0), (-1.0, 1.0), (1.0, 1.0)]
                    .map(|(a, b)| (x + a * HALF, y + b * HALF))
            })
            .map(|p| chart.backend_coord(&p))
            .collect();
        self.draw_cells(&mut chart, &at, &sz)?;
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
        self.draw_side_legend(&legend, &present, &font, &sz)
    }
}

impl StateDiagram {
    /// Each cell's bands (one per state, width by its share of the runs),
    /// their marks, the cell's outline and, for a named point, a heavy
    /// frame and its name.
    fn draw_cells<DB: DrawingBackend>(
        &self,
        chart: &mut Chart<'_, DB>,
        at: &dyn Fn(&StateCell) -> (f64, f64),
        sz: &Sizes,
    ) -> Result<(), String> {
        let cell_px = {
            let (a, b) = (
                chart.backend_coord(&(0.0, 0.0)),
                chart.backend_coord(&(2.0 * HALF, 0.0)),
            );
            (b.0 - a.0).abs()
        };
        for c in &self.cells {
            let (cx, cy) = at(c);
            let total: usize = c.counts.iter().sum();
            let mut x = cx - HALF;
            for (k, &n) in c.counts.iter().enumerate() {
                if n == 0 {
                    continue;
                }
                let cat = &self.categories[k];
                let dx = 2.0 * HALF * n as f64 / total.max(1) as f64;
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(x, cy - HALF), (x + dx, cy + HALF)],
                        cat.rgb().filled(),
                    )))
                    .map_err(err)?;
                // The mark, in black or white by the band's luminance, in
                // the tick font or smaller so that it fits a narrow band (a
                // third of a cell for one run of three), but never under
                // 7 pt: a band too narrow for that is told by its colour
                // and the legend's counts.
                let band_px = cell_px as f64 * dx / (2.0 * HALF);
                let chars = cat.mark.chars().count().max(1) as f64;
                let size = (sz.tick as f64).min(band_px / (0.7 * chars + 0.4)).floor() as u32;
                if size >= sz.min_text {
                    let [r, g, b] = cat.colour;
                    let luma = 0.2126 * r as f64 + 0.7152 * g as f64 + 0.0722 * b as f64;
                    let ink = if luma < 110.0 { WHITE } else { BLACK };
                    let style = (FONT, size).into_font().style(FontStyle::Bold).color(&ink).pos(
                        plotters::style::text_anchor::Pos::new(
                            plotters::style::text_anchor::HPos::Center,
                            plotters::style::text_anchor::VPos::Center,
                        ),
                    );
                    chart
                        .draw_series(std::iter::once(Text::new(cat.mark.clone(), (x + 0.5 * dx, cy), style)))
                        .map_err(err)?;
                }
                x += dx;
            }
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(cx - HALF, cy - HALF), (cx + HALF, cy + HALF)],
                    BLACK.stroke_width(1),
                )))
                .map_err(err)?;
            if let Some(name) = &c.name {
                let r = 1.1 * HALF;
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(cx - r, cy - r), (cx + r, cy + r)],
                        BLACK.stroke_width(3),
                    )))
                    .map_err(err)?;
                chart
                    .draw_series(std::iter::once(
                        EmptyElement::at((cx - r, cy + r))
                            + Text::new(
                                name.clone(),
                                (2, -(sz.tick as i32) - 2),
                                (FONT, sz.tick).into_font().style(FontStyle::Bold),
                            ),
                    ))
                    .map_err(err)?;
            }
        }
        Ok(())
    }

    /// The annotated style's legend beside the diagram: the run count, then
    /// a swatch and a label per state present.
    fn draw_side_legend<DB: DrawingBackend>(
        &self,
        legend: &DrawingArea<DB, Shift>,
        present: &[(usize, String)],
        font: &FontDesc<'_>,
        sz: &Sizes,
    ) -> Result<(), String> {
        let y_step = (sz.tick as f64 * 1.7) as i32;
        let runs: usize = self.totals().iter().sum();
        legend
            .draw(&Text::new(
                format!("{runs} runs in {} cells", self.cells.len()),
                (10, sz.label as i32),
                font.clone(),
            ))
            .map_err(err)?;
        for (row, (k, text)) in present.iter().enumerate() {
            let y = sz.label as i32 * 2 + row as i32 * y_step;
            let col = self.categories[*k].rgb();
            for style in [col.filled(), BLACK.stroke_width(1)] {
                legend
                    .draw(&Rectangle::new(
                        [(10, y), (10 + sz.tick as i32, y + sz.tick as i32)],
                        style,
                    ))
                    .map_err(err)?;
            }
            legend
                .draw(&Text::new(text.as_str(), (18 + sz.tick as i32, y), font.clone()))
                .map_err(err)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn diagram(counts: &[[usize; 3]]) -> StateDiagram {
        StateDiagram {
            title: "t".into(),
            x_label: "λ".into(),
            y_label: "ζ".into(),
            categories: ["a", "b", "c"]
                .iter()
                .map(|n| StateCategory {
                    name: n.to_string(),
                    mark: n.to_uppercase(),
                    colour: [0, 0, 0],
                })
                .collect(),
            notes: vec![],
            width: 400,
            height: 300,
            cells: counts
                .iter()
                .enumerate()
                .map(|(i, c)| StateCell {
                    x: [-0.08, -0.05, 0.04][i % 3],
                    y: -0.04,
                    counts: c.to_vec(),
                    name: None,
                })
                .collect(),
        }
    }

    /// The legend lists only the states that some run is in.
    #[test]
    fn legend_lists_only_present_states() {
        let d = diagram(&[[2, 0, 0], [0, 0, 1]]);
        let names: Vec<String> = d.legend().into_iter().map(|(_, t)| t).collect();
        assert_eq!(names, vec!["A a (2)".to_string(), "C c (1)".to_string()]);
    }

    /// A cell split among three states keeps every text at 7 pt or more in
    /// both styles: a mark that would be set smaller in its narrow band is
    /// left out (it was drawn down to 7 px, 1.4 pt at print size).
    #[test]
    fn marks_in_narrow_bands_are_never_under_seven_points() {
        let mut d = diagram(&[[1, 1, 1], [3, 0, 0], [0, 2, 1]]);
        // The annotated size the state diagrams are drawn at.
        (d.width, d.height) = (1500, 1100);
        for c in &mut d.categories {
            c.mark = format!("{}w", c.mark);
        }
        for style in [crate::Style::Paper, crate::Style::Annotated] {
            let r = crate::output::render(&d, &crate::FigureMeta::default(), style).unwrap();
            let set = crate::output::set_text(&r.svg).unwrap();
            assert!(
                set.iter().any(|t| t.text == "Aw"),
                "{style:?}: the whole cell's mark is drawn"
            );
            for t in set {
                assert!(t.points >= 7.0 - 1e-6, "{style:?}: {:?} at {:.2} pt", t.text, t.points);
            }
        }
    }

    /// Uneven levels become evenly spaced categories, in order.
    #[test]
    fn uneven_levels_are_categories() {
        let xs = levels([0.04, -0.08, -0.05, -0.05].into_iter());
        assert_eq!(xs, vec![-0.08, -0.05, 0.04]);
        assert_eq!(index_of(&xs, 0.04), 2.0);
        assert_eq!(index_of(&xs, -0.05), 1.0);
    }
}
