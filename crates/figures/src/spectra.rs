//! Fig. 1f: growth-rate spectra `σ(k*, φ)` against the wavevector angle `φ`
//! at labelled `(ζ, ψ)` points, with `φ* = 2ψ` marked. Two panels: the whole
//! spectra, and a zoom on `σ ≈ 0` where near-threshold peaks are visible.

use crate::pen::{ChartLayout, Pen};
use crate::polar_map::tick_label;
use crate::style::{draw_err as err, legend_height, legend_strip, titled, LegendEntry, Sizes, Swatch, FONT, SERIES};
use crate::Drawing;
use plotters::coord::Shift;
use plotters::prelude::*;

#[derive(Clone, Debug)]
pub struct SpectrumCurve {
    pub label: String,
    pub phi_deg: Vec<f64>,
    pub sigma: Vec<f64>,
    /// `2ψ` wrapped to `(−90°, 90°]`.
    pub phi_star_deg: f64,
    pub peak_phi_deg: f64,
    pub peak_sigma: f64,
}

#[derive(Clone, Debug)]
pub struct Spectra {
    pub title: String,
    pub footer: String,
    pub width: u32,
    pub height: u32,
    pub curves: Vec<SpectrumCurve>,
}

/// Splits a polyline into the pieces inside `lo ≤ y ≤ hi`, with the
/// crossing points interpolated, so clipped curves end at the frame instead
/// of running along it.
pub(crate) fn clip_to_band(pts: &[(f64, f64)], lo: f64, hi: f64) -> Vec<Vec<(f64, f64)>> {
    let inside = |y: f64| y >= lo && y <= hi;
    let cross = |a: (f64, f64), b: (f64, f64), level: f64| {
        let t = (level - a.1) / (b.1 - a.1);
        (a.0 + t * (b.0 - a.0), level)
    };
    let mut out = vec![];
    let mut cur: Vec<(f64, f64)> = vec![];
    for (i, &p) in pts.iter().enumerate() {
        if i > 0 {
            let q = pts[i - 1];
            for level in [lo, hi] {
                if (q.1 - level) * (p.1 - level) < 0.0 {
                    let c = cross(q, p, level);
                    if inside(q.1) {
                        cur.push(c);
                        out.push(std::mem::take(&mut cur));
                    } else {
                        cur.push(c);
                    }
                }
            }
        }
        if inside(p.1) {
            cur.push(p);
        }
    }
    if cur.len() > 1 {
        out.push(cur);
    }
    out.retain(|s| s.len() > 1);
    out
}

impl Spectra {
    fn panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        y: (f64, f64),
        caption: &str,
        sz: Sizes,
        pen: &Pen,
    ) -> Result<(), String> {
        let mut chart = ChartBuilder::on(area)
            .caption(caption, (FONT, sz.label))
            .margin(sz.tick)
            .x_label_area_size(sz.label * 2 + sz.tick / 2)
            .y_label_area_size(sz.label * 3 + sz.tick)
            .build_cartesian_2d((-90.0..90.0 + 1e-9).step(30.0), y.0..y.1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("wavevector angle φ to the axis (deg)")
            .y_desc("growth rate σ γR²/(hE)")
            .y_labels(6)
            .x_label_formatter(&|x| format!("{x:.0}").replace('-', "−"))
            .y_label_formatter(&|v| tick_label(*v))
            .label_style((FONT, sz.tick))
            .axis_desc_style((FONT, sz.label))
            .light_line_style(WHITE)
            .bold_line_style(BLACK.mix(0.12))
            .draw()
            .map_err(err)?;
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(-90.0, 0.0), (90.0, 0.0)],
                BLACK.stroke_width(1),
            )))
            .map_err(err)?;
        let mut points = vec![];
        for (i, c) in self.curves.iter().enumerate() {
            let color = SERIES[i % SERIES.len()];
            let style = color.stroke_width(sz.line);
            let pts: Vec<(f64, f64)> = c.phi_deg.iter().copied().zip(c.sigma.iter().copied()).collect();
            for seg in clip_to_band(&pts, y.0, y.1) {
                points.extend(seg.iter().map(|p| chart.backend_coord(p)));
                chart.draw_series(LineSeries::new(seg, style)).map_err(err)?;
            }
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(c.phi_star_deg, y.0), (c.phi_star_deg, y.1)],
                    8,
                    6,
                    color.stroke_width(2),
                ))
                .map_err(err)?;
            if c.peak_sigma >= y.0 && c.peak_sigma <= y.1 {
                chart
                    .draw_series(std::iter::once(Circle::new(
                        (c.peak_phi_deg, c.peak_sigma),
                        5,
                        color.filled(),
                    )))
                    .map_err(err)?;
            }
        }
        pen.chart(ChartLayout { legend: None, points });
        Ok(())
    }
}

impl Drawing for Spectra {
    fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// Two stacked charts and the legend: taller than the default.
    fn paper_inches(&self) -> (f64, f64) {
        (crate::pen::ONE_COLUMN_IN, 4.2)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, pen: &Pen) -> Result<(), String> {
        let (root, sz) = titled(root, &self.title, pen)?;
        let entries: Vec<LegendEntry> = self
            .curves
            .iter()
            .enumerate()
            .map(|(i, c)| LegendEntry {
                swatch: Swatch::Line,
                colour: SERIES[i % SERIES.len()],
                label: crate::style::proper_minus(&c.label),
            })
            .collect();
        let (_, h) = root.dim_in_pixel();
        // The footer is the annotated style's (the paper style carries no
        // notes), with room for every line: drawn into no room, its lines
        // were clipped at the canvas's edge.
        let footer: Vec<&str> = if pen.paper() {
            vec![]
        } else {
            self.footer.lines().collect()
        };
        let line_h = sz.tick * 5 / 4;
        let foot_h = if footer.is_empty() {
            0
        } else {
            footer.len() as u32 * line_h + sz.tick / 2
        };
        let (root, foot) = root.split_vertically(h - foot_h);
        let (body, legend) = root.split_vertically(h - foot_h - legend_height(&root, &entries, &sz));
        let (_, bh) = body.dim_in_pixel();
        let (top, bottom) = body.split_vertically(bh / 2);
        let lo = self
            .curves
            .iter()
            .flat_map(|c| c.sigma.iter().copied())
            .fold(f64::INFINITY, f64::min);
        let hi = self
            .curves
            .iter()
            .map(|c| c.peak_sigma)
            .fold(f64::NEG_INFINITY, f64::max);
        let pad = 0.06 * (hi - lo).max(1e-12);
        self.panel(
            &top,
            (lo - pad, hi + pad),
            "whole spectra; dashed: φ* = 2ψ; dots: peaks",
            sz,
            pen,
        )?;
        let zoom = hi.abs().max(1e-6) * 4.0;
        self.panel(
            &bottom,
            (-zoom, hi.max(0.0) + zoom * 0.4),
            "zoom on σ = 0: only modes near φ* grow",
            sz,
            pen,
        )?;
        let rect = legend_strip(&legend, &entries, &sz)?;
        pen.chart(ChartLayout {
            legend: Some(rect),
            points: vec![],
        });
        for (i, line) in footer.iter().enumerate() {
            foot.draw(&Text::new(
                line.to_string(),
                (sz.tick as i32, (i as u32 * line_h) as i32),
                (FONT, sz.tick * 4 / 5).into_font().color(&BLACK.mix(0.7)),
            ))
            .map_err(err)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_keeps_inside_pieces_and_interpolates_crossings() {
        let pts = [(0.0, 0.0), (1.0, 2.0), (2.0, 0.0), (3.0, -2.0), (4.0, 0.0)];
        let segs = clip_to_band(&pts, -1.0, 1.0);
        assert_eq!(segs.len(), 3);
        assert_eq!(segs[0], vec![(0.0, 0.0), (0.5, 1.0)]);
        assert_eq!(segs[1], vec![(1.5, 1.0), (2.0, 0.0), (2.5, -1.0)]);
        assert_eq!(segs[2], vec![(3.5, -1.0), (4.0, 0.0)]);
    }
}
