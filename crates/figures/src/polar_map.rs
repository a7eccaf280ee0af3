//! Fig. 1d/1e: polar stability map, angle = director `ψ`, radius = `|ζ|/E`,
//! filled stable/unstable from the numerical maximum growth rate, the numerical
//! onset (white) and the closed form of eq. (15) (black, dashed), labelled
//! points, and room for nonlinear-simulation markers (circle stable, square
//! unstable) as in the paper.

use crate::pen::{ChartLayout, Raster, Rect};
use crate::style::{
    draw_err as err, legend_height, legend_strip, titled, wrap, Chart, LegendEntry, Sizes, Swatch, FONT,
};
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
    /// `h′`; docs/model.md §5), per `ψ`, and its legend entry.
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

/// Rings every `step` of `|ζ|`, spokes every 30° labelled just outside the
/// rim, and the rim itself.
fn draw_polar_grid<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    left: &DrawingArea<DB, Shift>,
    r_max: f64,
    lim: f64,
    step: f64,
    sz: &Sizes,
) -> Result<(), String> {
    let grid_style = WHITE.mix(0.45).stroke_width(1);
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
        // The angular axis says what it is once, at the top where the
        // label has room: the director angle ψ.
        let label = if d == 90 {
            format!("ψ = {d}°")
        } else {
            format!("{d}°")
        };
        let font = (FONT, sz.tick).into_font();
        // The label's centre sits out from the rim by half its extent
        // along the spoke plus a gap, so that a wide label ("150°") at
        // the sides clears the circle as a short one does at the top.
        let (tw, th) = left
            .estimate_text_size(&label, &TextStyle::from(font.clone()))
            .map_err(err)?;
        let per_px = 2.0 * lim / f64::from(chart.plotting_area().dim_in_pixel().0.max(1));
        let half_extent = 0.5 * (f64::from(tw) * t.cos().abs() + f64::from(th) * t.sin().abs());
        let (x, y) = polar(r_max + per_px * (half_extent + f64::from(sz.tick) * 0.3), t);
        chart
            .draw_series(std::iter::once(Text::new(
                label,
                (x, y),
                font.color(&BLACK).pos(anchor),
            )))
            .map_err(err)?;
    }
    let outline: Vec<(f64, f64)> = (0..=720).map(|d| polar(r_max, (d as f64 * 0.5).to_radians())).collect();
    chart
        .draw_series(std::iter::once(PathElement::new(outline, BLACK.stroke_width(2))))
        .map_err(err)?;
    Ok(())
}

/// Ring labels in white along ψ = −45°, which lies in the unstable region
/// between the lobes of both maps (there the onset is zero for either
/// sign): readable without a box hiding the map. The outermost ring's label
/// lies outside the disc, on white, and names the axis.
fn draw_ring_labels<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    r_max: f64,
    step: f64,
    sz: &Sizes,
) -> Result<(), String> {
    let mut r = step;
    let label_dir = -std::f64::consts::FRAC_PI_4;
    while r <= r_max * (1.0 + 1e-9) {
        let outermost = r + step > r_max * (1.0 + 1e-9);
        chart
            .draw_series(std::iter::once(Text::new(
                if outermost {
                    format!("|ζ|/E = {}", tick_label(r))
                } else {
                    tick_label(r)
                },
                polar(r, label_dir),
                (FONT, sz.tick)
                    .into_font()
                    .color(if outermost { &BLACK } else { &WHITE })
                    .pos(Pos::new(HPos::Left, VPos::Top)),
            )))
            .map_err(err)?;
        r += step;
    }
    Ok(())
}

impl PolarMap {
    /// The annotated style's footer lines under the map, wrapped to its width.
    fn draw_footer<DB: DrawingBackend>(
        &self,
        below: &DrawingArea<DB, Shift>,
        lw: u32,
        sz: &Sizes,
    ) -> Result<(), String> {
        let font = (FONT, sz.legend).into_font();
        let lines: Vec<String> = self
            .footer
            .iter()
            .flat_map(|l| wrap(below, l, &font.clone().into(), lw.saturating_sub(4 * sz.legend)))
            .collect();
        for (k, line) in lines.iter().enumerate() {
            below
                .draw(&Text::new(
                    line.clone(),
                    (sz.legend as i32 * 2, (k as u32 * (sz.legend + 8)) as i32),
                    font.clone(),
                ))
                .map_err(err)?;
        }
        Ok(())
    }

    /// The numerical onset (white), eq. (15) (dashed black) and the runs'
    /// own onset when given (dotted).
    fn draw_onsets<DB: DrawingBackend>(&self, chart: &mut Chart<'_, DB>, sz: &Sizes) -> Result<(), String> {
        for seg in self.curve_segments(|k| Some(self.onset_numeric[k])) {
            chart
                .draw_series(LineSeries::new(seg, WHITE.stroke_width(sz.line + 1)))
                .map_err(err)?;
        }
        for seg in self.curve_segments(|k| self.onset_closed_form[k]) {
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
        Ok(())
    }

    /// The nonlinear runs (squares unstable, circles stable: small and
    /// outlined thinly, so neighbours near the origin stay apart) and the
    /// labelled points; their pixel positions, for the legend check.
    fn draw_markers<DB: DrawingBackend>(
        &self,
        chart: &mut Chart<'_, DB>,
        r_max: f64,
        sz: &Sizes,
    ) -> Result<Vec<(i32, i32)>, String> {
        let ms = (sz.tick as i32 * 2) / 7;
        let outline = sz.line.clamp(1, 2);
        let mut points = vec![];
        for m in &self.simulations {
            if m.zeta_abs > r_max {
                continue;
            }
            let c = polar(m.zeta_abs, m.psi);
            points.push(chart.backend_coord(&c));
            if m.unstable {
                chart
                    .draw_series(std::iter::once(
                        EmptyElement::at(c)
                            + Rectangle::new([(-ms, -ms), (ms, ms)], WHITE.filled())
                            + Rectangle::new([(-ms, -ms), (ms, ms)], BLACK.stroke_width(outline)),
                    ))
                    .map_err(err)?;
            } else {
                chart
                    .draw_series(std::iter::once(
                        EmptyElement::at(c)
                            + Circle::new((0, 0), ms, WHITE.filled())
                            + Circle::new((0, 0), ms, BLACK.stroke_width(outline)),
                    ))
                    .map_err(err)?;
            }
        }
        for p in &self.points {
            let c = polar(p.zeta_abs, p.psi);
            points.push(chart.backend_coord(&c));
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
        Ok(points)
    }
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

    /// The map is round: a square one column wide, the legend under it.
    fn paper_inches(&self) -> (f64, f64) {
        (crate::pen::ONE_COLUMN_IN, 4.1)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, pen: &crate::pen::Pen) -> Result<(), String> {
        let (root, sz) = titled(root, &self.title, pen)?;
        let (w, h) = root.dim_in_pixel();
        let entries = self.legend_entries();
        // Paper: the map on top, the legend under it. Annotated: the map on
        // the left, legend and parameters on the right, notes below.
        let (left, right) = if pen.paper() {
            root.split_vertically(h - legend_height(&root, &entries, &sz))
        } else {
            root.split_horizontally((w as f64 * 0.66) as u32)
        };
        // Keep the polar plot round whatever the figure's aspect: a square
        // at the top of the left part, centred across it.
        let (lw, lh) = left.dim_in_pixel();
        let side = lw.min(lh);
        let (left, below) = left.split_vertically(side);
        let left = left.margin(0, 0, (lw - side) / 2, (lw - side) / 2);
        if !pen.paper() {
            self.draw_footer(&below, lw, &sz)?;
        }
        let r_max = self.zeta_max();
        let lim = r_max * 1.16;
        let mut chart = ChartBuilder::on(&left)
            .margin(sz.tick)
            .build_cartesian_2d(-lim..lim, -lim..lim)
            .map_err(err)?;

        // The filled cells as a raster layer at the canvas resolution: one
        // lookup per pixel, no seams between thin sectors near the origin
        // (vector sectors showed them once anti-aliased), and a small file.
        pen.raster(self.fill_raster(chart.plotting_area(), lim));
        let step = ring_step(r_max);
        draw_polar_grid(&mut chart, &left, r_max, lim, step, &sz)?;
        self.draw_onsets(&mut chart, &sz)?;
        draw_ring_labels(&mut chart, r_max, step, &sz)?;
        let points = self.draw_markers(&mut chart, r_max, &sz)?;

        if pen.paper() {
            let legend = legend_strip(&right, &entries, &sz)?;
            pen.chart(ChartLayout {
                legend: Some(legend),
                points,
            });
            return Ok(());
        }
        pen.chart(ChartLayout { legend: None, points });
        draw_side_panel(self, &right, sz).map_err(err)
    }
}

impl PolarMap {
    /// Stable/unstable colour of every pixel of `area` (spanning
    /// `[−lim, lim]²`) inside the disc; transparent outside.
    fn fill_raster<DB: DrawingBackend, C: plotters::coord::CoordTranslate>(
        &self,
        area: &DrawingArea<DB, C>,
        lim: f64,
    ) -> Raster {
        let (xr, yr) = area.get_pixel_range();
        let (w, h) = ((xr.end - xr.start).max(1) as u32, (yr.end - yr.start).max(1) as u32);
        let (n_psi, n_z) = (self.psi.len(), self.zeta_abs.len());
        let (r_max, psi0, dpsi) = (self.zeta_max(), self.psi[0], 2.0 * PI / n_psi as f64);
        let mut rgba = vec![0u8; (w * h * 4) as usize];
        for py in 0..h {
            for px in 0..w {
                // plotters maps [−lim, lim] onto pixels 0 ..= w − 1.
                let x = -lim + 2.0 * lim * px as f64 / (w - 1).max(1) as f64;
                let y = lim - 2.0 * lim * py as f64 / (h - 1).max(1) as f64;
                let r = x.hypot(y);
                if r > r_max {
                    continue;
                }
                let psi = (y.atan2(x) - psi0 + 0.5 * dpsi).rem_euclid(2.0 * PI);
                let i = ((psi / dpsi) as usize).min(n_psi - 1);
                let j = ((r / r_max * n_z as f64) as usize).min(n_z - 1);
                let c = if self.unstable[i * n_z + j] {
                    self.unstable_color
                } else {
                    self.stable_color
                };
                let k = ((py * w + px) * 4) as usize;
                rgba[k..k + 4].copy_from_slice(&[c.0, c.1, c.2, 255]);
            }
        }
        Raster {
            at: Rect {
                x0: xr.start,
                y0: yr.start,
                x1: xr.end,
                y1: yr.end,
            },
            width: w,
            height: h,
            rgba,
        }
    }

    /// The paper style's legend, the same entries as the side panel's.
    fn legend_entries(&self) -> Vec<LegendEntry> {
        let e = |swatch, colour, label: &str| LegendEntry {
            swatch,
            colour,
            label: label.to_string(),
        };
        let mut v = vec![
            e(Swatch::Fill, self.stable_color, "stable: max σ < 0"),
            e(Swatch::Fill, self.unstable_color, "unstable: max σ > 0"),
            e(Swatch::LineOn, self.unstable_color, "numerical onset"),
            e(Swatch::Dashed, BLACK, &self.closed_form_label),
        ];
        if !self.points.is_empty() {
            v.push(e(Swatch::Dot, RGBColor(0xff, 0xd7, 0x00), "points of Fig. 1f"));
        }
        if let Some((_, label)) = &self.runs_boundary {
            v.push(e(Swatch::Dotted, RUNS_BOUNDARY, label));
        }
        if !self.simulations.is_empty() {
            v.push(e(Swatch::Circle, BLACK, "simulation: stable"));
            v.push(e(Swatch::Square, BLACK, "simulation: unstable"));
        }
        v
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
    let max = area.dim_in_pixel().0.saturating_sub(x0 as u32 + 46);
    for (k, piece) in wrap(area, &map.closed_form_label, &font.clone().into(), max)
        .into_iter()
        .enumerate()
    {
        if k > 0 {
            y += line_h;
        }
        area.draw(&Text::new(piece, (x0 + 40, y - 8), font.clone()))?;
    }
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
        let max = area.dim_in_pixel().0.saturating_sub(2 * x0 as u32);
        for piece in wrap(area, &line, &font.clone().into(), max) {
            area.draw(&Text::new(piece, (x0, y), font.clone()))?;
            y += line_h;
        }
    }
    Ok(())
}
