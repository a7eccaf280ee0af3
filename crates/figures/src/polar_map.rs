//! Fig. 1d/1e: polar stability map, angle = director `ψ`, radius = `|ζ|/E`,
//! filled stable/unstable from the numerical maximum growth rate, the numerical
//! onset (white) and the closed form of eq. (15) (black, dashed), labelled
//! points, and room for nonlinear-simulation markers (circle stable, square
//! unstable) as in the paper.

use crate::style::{draw_err as err, titled, Sizes, FONT};
use crate::Drawing;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::f64::consts::PI;

#[derive(Clone, Debug)]
pub struct LabelledPoint {
    pub label: String,
    pub zeta_abs: f64,
    pub psi: f64,
}

/// Outcome of a nonlinear run at `(|ζ|, ψ)`.
#[derive(Clone, Debug)]
pub struct SimulationMarker {
    pub zeta_abs: f64,
    pub psi: f64,
    pub unstable: bool,
}

/// The colour of the simulations' own onset curve.
pub(crate) const RUNS_BOUNDARY: RGBColor = RGBColor(0xff, 0xa5, 0x00);

#[derive(Clone, Debug)]
pub struct PolarMap {
    pub title: String,
    /// Lines of parameter text for the side panel.
    pub notes: Vec<String>,
    pub width: u32,
    pub height: u32,
    /// Cell-centred, uniform, covering `[0, 2π)`, in radians.
    pub psi: Vec<f64>,
    /// Cell-centred, uniform, covering `(0, ζ_max]`.
    pub zeta_abs: Vec<f64>,
    /// Row-major `[psi][zeta]`.
    pub unstable: Vec<bool>,
    /// `|ζ_c|` from the numerical minimisation, per `ψ`.
    pub onset_numeric: Vec<f64>,
    /// `|ζ_c|` of eq. (15) where it is the onset, per `ψ`.
    pub onset_closed_form: Vec<Option<f64>>,
    pub closed_form_label: String,
    pub points: Vec<LabelledPoint>,
    pub simulations: Vec<SimulationMarker>,
    /// The onset the simulation markers are compared with (their own `q₀`,
    /// `h′`; MODEL.md §5), per `ψ`, and its legend entry.
    pub runs_boundary: Option<(Vec<Option<f64>>, String)>,
    /// Lines under the plot (the markers' agreement with their theory).
    pub footer: Vec<String>,
    pub stable_color: RGBColor,
    pub unstable_color: RGBColor,
}

fn polar(r: f64, psi: f64) -> (f64, f64) {
    (r * psi.cos(), r * psi.sin())
}

/// Ring spacing giving 3–6 rings up to `r_max`.
fn ring_step(r_max: f64) -> f64 {
    let mag = 10f64.powf(r_max.log10().floor());
    for m in [0.1, 0.2, 0.25, 0.5, 1.0, 2.0, 2.5, 5.0] {
        let step = m * mag;
        if r_max / step <= 6.0 {
            return step;
        }
    }
    r_max / 4.0
}

/// Formats a tick without float noise (`0.005`, `0.01`), negatives with a
/// true minus sign (`−0.5`), as in the titles.
pub(crate) fn tick_label(x: f64) -> String {
    if x.abs() < 1e-12 {
        return "0".into();
    }
    let s = format!("{x:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.replace('-', "−")
}

impl PolarMap {
    fn zeta_max(&self) -> f64 {
        let n = self.zeta_abs.len() as f64;
        self.zeta_abs.last().copied().unwrap_or(1.0) * 2.0 * n / (2.0 * n - 1.0)
    }

    /// Polylines of `r(ψ)`, broken where the curve is undefined or leaves the disc.
    fn curve_segments(&self, r: impl Fn(usize) -> Option<f64>) -> Vec<Vec<(f64, f64)>> {
        let r_max = self.zeta_max();
        let mut segs = vec![];
        let mut cur = vec![];
        let n = self.psi.len();
        for i in 0..=n {
            let k = i % n;
            match r(k) {
                Some(v) if v.is_finite() && v <= r_max => {
                    let psi = self.psi[k] + if i == n { 2.0 * PI } else { 0.0 };
                    cur.push(polar(v, psi));
                }
                _ => {
                    if cur.len() > 1 {
                        segs.push(std::mem::take(&mut cur));
                    }
                    cur.clear();
                }
            }
        }
        if cur.len() > 1 {
            segs.push(cur);
        }
        segs
    }
}

impl Drawing for PolarMap {
    fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (root, sz) = titled(root, &self.title, self.width)?;
        let (w, h) = root.dim_in_pixel();
        let (left, right) = root.split_horizontally((w as f64 * 0.70) as u32);
        // Keep the polar plot round whatever the figure's aspect: a square
        // at the top of the left part.
        let side = left.dim_in_pixel().0.min(h);
        let (left, below) = left.split_vertically(side);
        let font = (FONT, sz.legend).into_font();
        for (k, line) in self.footer.iter().enumerate() {
            below
                .draw(&Text::new(
                    line.clone(),
                    (sz.legend as i32 * 2, (k as u32 * (sz.legend + 8)) as i32),
                    font.clone(),
                ))
                .map_err(err)?;
        }
        let r_max = self.zeta_max();
        let lim = r_max * 1.16;
        let mut chart = ChartBuilder::on(&left)
            .margin(sz.tick)
            .build_cartesian_2d(-lim..lim, -lim..lim)
            .map_err(err)?;

        // Filled cells, merged along the radius into sectors; each sector is
        // widened by a quarter cell in ψ so rasterisers leave no seams.
        let n_psi = self.psi.len();
        let n_z = self.zeta_abs.len();
        let dpsi = 2.0 * PI / n_psi as f64;
        let dz = r_max / n_z as f64;
        let mut sectors = vec![];
        for i in 0..n_psi {
            let (a, b) = (self.psi[i] - 0.625 * dpsi, self.psi[i] + 0.625 * dpsi);
            let mut j0 = 0;
            while j0 < n_z {
                let state = self.unstable[i * n_z + j0];
                let mut j1 = j0;
                while j1 + 1 < n_z && self.unstable[i * n_z + j1 + 1] == state {
                    j1 += 1;
                }
                let (r0, r1) = (j0 as f64 * dz, (j1 + 1) as f64 * dz);
                let color = if state { self.unstable_color } else { self.stable_color };
                let pts = vec![
                    polar(r0, a),
                    polar(r1, a),
                    polar(r1, 0.5 * (a + b)),
                    polar(r1, b),
                    polar(r0, b),
                ];
                sectors.push(Polygon::new(pts, color.filled()));
                j0 = j1 + 1;
            }
        }
        chart.draw_series(sectors).map_err(err)?;

        // Polar grid: rings with labels along ψ = 0, spokes every 30°.
        let grid_style = WHITE.mix(0.45).stroke_width(1);
        let step = ring_step(r_max);
        let mut r = step;
        while r <= r_max * (1.0 + 1e-9) {
            let ring: Vec<(f64, f64)> = (0..=360).map(|d| polar(r, (d as f64).to_radians())).collect();
            chart
                .draw_series(std::iter::once(PathElement::new(ring, grid_style)))
                .map_err(err)?;
            r += step;
        }
        for d in (0..360).step_by(30) {
            let t = (d as f64).to_radians();
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(0.0, 0.0), polar(r_max, t)],
                    grid_style,
                )))
                .map_err(err)?;
            let anchor = Pos::new(HPos::Center, VPos::Center);
            let (x, y) = polar(r_max * 1.085, t);
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("{d}°"),
                    (x, y),
                    (FONT, sz.tick).into_font().color(&BLACK).pos(anchor),
                )))
                .map_err(err)?;
        }
        // Radial axis title beyond the outer ring, on the labelled ray.
        let (x, y) = polar(r_max * 1.09, -std::f64::consts::FRAC_PI_4);
        let anchor = Pos::new(HPos::Left, VPos::Top);
        chart
            .draw_series(std::iter::once(Text::new(
                "|ζ|/E",
                (x, y),
                (FONT, sz.label).into_font().color(&BLACK).pos(anchor),
            )))
            .map_err(err)?;
        let outline: Vec<(f64, f64)> = (0..=720).map(|d| polar(r_max, (d as f64 * 0.5).to_radians())).collect();
        chart
            .draw_series(std::iter::once(PathElement::new(outline, BLACK.stroke_width(2))))
            .map_err(err)?;

        // Onset curves.
        let numeric = self.curve_segments(|k| Some(self.onset_numeric[k]));
        for seg in numeric {
            chart
                .draw_series(LineSeries::new(seg, WHITE.stroke_width(sz.line + 1)))
                .map_err(err)?;
        }
        let closed = self.curve_segments(|k| self.onset_closed_form[k]);
        for seg in closed {
            chart
                .draw_series(DashedLineSeries::new(seg, 10, 7, BLACK.stroke_width(sz.line)))
                .map_err(err)?;
        }

        if let Some((b, _)) = &self.runs_boundary {
            for seg in self.curve_segments(|k| b[k]) {
                chart
                    .draw_series(DashedLineSeries::new(
                        seg,
                        4,
                        5,
                        RUNS_BOUNDARY.stroke_width(sz.line + 1),
                    ))
                    .map_err(err)?;
            }
        }

        // Ring labels on white chips along ψ = −45°, which lies between the
        // lobes of both maps (there the onset is zero for either sign).
        let mut r = step;
        let label_dir = -std::f64::consts::FRAC_PI_4;
        while r <= r_max * (1.0 + 1e-9) {
            let txt = tick_label(r);
            let half_w = (txt.chars().count() as f64 * sz.tick as f64 * 0.31) as i32 + 3;
            let half_h = (sz.tick as f64 * 0.62) as i32;
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at(polar(r, label_dir))
                        + Rectangle::new([(-half_w, -half_h), (half_w, half_h)], WHITE.mix(0.9).filled())
                        + Text::new(
                            txt,
                            (0, 0),
                            (FONT, sz.tick)
                                .into_font()
                                .color(&BLACK)
                                .pos(Pos::new(HPos::Center, VPos::Center)),
                        ),
                ))
                .map_err(err)?;
            r += step;
        }

        // Nonlinear simulation markers.
        let ms = (sz.tick as i32 * 2) / 5;
        for m in &self.simulations {
            if m.zeta_abs > r_max {
                continue;
            }
            let c = polar(m.zeta_abs, m.psi);
            if m.unstable {
                chart
                    .draw_series(std::iter::once(
                        EmptyElement::at(c)
                            + Rectangle::new([(-ms, -ms), (ms, ms)], WHITE.filled())
                            + Rectangle::new([(-ms, -ms), (ms, ms)], BLACK.stroke_width(2)),
                    ))
                    .map_err(err)?;
            } else {
                chart
                    .draw_series(std::iter::once(
                        EmptyElement::at(c)
                            + Circle::new((0, 0), ms, WHITE.filled())
                            + Circle::new((0, 0), ms, BLACK.stroke_width(2)),
                    ))
                    .map_err(err)?;
            }
        }
        // Labelled points.
        for p in &self.points {
            let c = polar(p.zeta_abs, p.psi);
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at(c)
                        + Circle::new((0, 0), ms, RGBColor(0xff, 0xd7, 0x00).filled())
                        + Circle::new((0, 0), ms, BLACK.stroke_width(2))
                        + Text::new(
                            p.label.clone(),
                            (ms + 4, -(sz.label as i32)),
                            (FONT, sz.label).into_font().color(&BLACK),
                        ),
                ))
                .map_err(err)?;
        }

        draw_side_panel(self, &right, sz).map_err(err)
    }
}

fn draw_side_panel<DB: DrawingBackend>(
    map: &PolarMap,
    area: &DrawingArea<DB, Shift>,
    sz: Sizes,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let font = (FONT, sz.legend).into_font();
    let line_h = (sz.legend as f64 * 1.6) as i32;
    let mut y = (sz.legend * 2) as i32;
    let x0 = 6;
    let swatch = |area: &DrawingArea<DB, Shift>, y: i32, c: RGBColor| {
        area.draw(&Rectangle::new([(x0, y - 9), (x0 + 30, y + 9)], c.filled()))
    };
    area.draw(&Text::new("Legend", (x0, y - line_h / 2), (FONT, sz.label).into_font()))?;
    y += line_h;
    swatch(area, y, map.stable_color)?;
    area.draw(&Text::new("stable: max σ < 0", (x0 + 40, y - 8), font.clone()))?;
    y += line_h;
    swatch(area, y, map.unstable_color)?;
    area.draw(&Text::new("unstable: max σ > 0", (x0 + 40, y - 8), font.clone()))?;
    y += line_h;
    area.draw(&Rectangle::new(
        [(x0, y - 5), (x0 + 30, y + 5)],
        map.unstable_color.filled(),
    ))?;
    area.draw(&PathElement::new(vec![(x0, y), (x0 + 30, y)], WHITE.stroke_width(4)))?;
    area.draw(&Text::new("numerical onset", (x0 + 40, y - 8), font.clone()))?;
    y += line_h;
    for k in 0..3 {
        area.draw(&PathElement::new(
            vec![(x0 + k * 11, y), (x0 + k * 11 + 7, y)],
            BLACK.stroke_width(3),
        ))?;
    }
    area.draw(&Text::new(
        map.closed_form_label.clone(),
        (x0 + 40, y - 8),
        font.clone(),
    ))?;
    y += line_h;
    if !map.points.is_empty() {
        area.draw(
            &(EmptyElement::at((x0 + 15, y))
                + Circle::new((0, 0), 7, RGBColor(0xff, 0xd7, 0x00).filled())
                + Circle::new((0, 0), 7, BLACK.stroke_width(2))),
        )?;
        area.draw(&Text::new("points of Fig. 1f", (x0 + 40, y - 8), font.clone()))?;
        y += line_h;
    }
    if let Some((_, label)) = &map.runs_boundary {
        for k in 0..4 {
            area.draw(&PathElement::new(
                vec![(x0 + k * 8, y), (x0 + k * 8 + 4, y)],
                RUNS_BOUNDARY.stroke_width(3),
            ))?;
        }
        area.draw(&Text::new(label.clone(), (x0 + 40, y - 8), font.clone()))?;
        y += line_h;
    }
    if !map.simulations.is_empty() {
        area.draw(&(EmptyElement::at((x0 + 15, y)) + Circle::new((0, 0), 7, BLACK.stroke_width(2))))?;
        area.draw(&Text::new("simulation: stable", (x0 + 40, y - 8), font.clone()))?;
        y += line_h;
        area.draw(&(EmptyElement::at((x0 + 15, y)) + Rectangle::new([(-7, -7), (7, 7)], BLACK.stroke_width(2))))?;
        area.draw(&Text::new("simulation: unstable", (x0 + 40, y - 8), font.clone()))?;
        y += line_h;
    }
    y += line_h / 2;
    area.draw(&Text::new("Axes", (x0, y - line_h / 2), (FONT, sz.label).into_font()))?;
    y += line_h / 2;
    for line in [
        "angle: director ψ to the axis",
        "radius: |ζ| / E",
        "rings labelled along ψ = −45°",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain(map.notes.iter().cloned())
    {
        area.draw(&Text::new(line, (x0, y), font.clone()))?;
        y += line_h;
    }
    Ok(())
}
