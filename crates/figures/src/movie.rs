//! One frame of a run's movie: the deformation `w − ⟨w⟩`
//! and the director side by side (or stacked for a short cylinder), on the
//! unrolled `(s, z)` plane at equal scale, with the time in the title and
//! colour bars whose ranges stay fixed over the movie. Fields are drawn as
//! images (nearest grid point per pixel), not as one rectangle per cell, so
//! a 614 × 614 frame renders in milliseconds.

use crate::colormap::colour_bar;
use crate::style::{cartesian, draw_err as err, framed, Sizes, FONT};
use crate::Drawing;
use plotters::coord::Shift;
use plotters::prelude::*;

/// One field on the unrolled cylinder, `[nz, ns]` row-major.
#[derive(Clone)]
pub struct FieldPanel {
    pub title: String,
    pub nz: usize,
    pub ns: usize,
    /// `Lz/R` and `2π`: the axes are `s/R` (across) and `z/R` (up).
    pub z_extent: f64,
    pub s_extent: f64,
    pub values: Vec<f64>,
    /// Colour of a value scaled to `[0, 1]` over `range`.
    pub map: fn(f64) -> RGBColor,
    /// The values at the ends of the colour bar (fixed over a movie).
    pub range: (f64, f64),
    pub ticks: Vec<f64>,
    pub colour_label: String,
    /// Director angles `ψ` (to the axis) drawn as segments every
    /// `glyph_every` points, if any.
    pub glyphs: Option<(Vec<f64>, usize)>,
}

#[derive(Clone)]
pub struct MovieFrame {
    pub title: String,
    pub notes: Vec<String>,
    pub width: u32,
    pub panels: Vec<FieldPanel>,
}

impl MovieFrame {
    /// Stacked when the cylinder is shorter than ⅗ of its circumference.
    fn stacked(&self) -> bool {
        self.panels.first().is_some_and(|p| p.z_extent < 0.6 * p.s_extent)
    }

    fn layout(&self) -> (u32, u32, u32) {
        let sz = Sizes::for_width(self.width);
        let p = &self.panels[0];
        let n = self.panels.len().max(1) as u32;
        let panel_w = if self.stacked() { self.width } else { self.width / n };
        let chrome_w = sz.label * 4 + (panel_w / 5).max(170) + 2 * sz.tick;
        let chrome_h = sz.label * 3 + sz.legend * 2 + 2 * sz.tick;
        let plot_w = panel_w.saturating_sub(chrome_w);
        let plot_h = (plot_w as f64 * p.z_extent / p.s_extent).round() as u32;
        let frame_h = if self.stacked() {
            n * (plot_h + chrome_h)
        } else {
            plot_h + chrome_h
        };
        let head = sz.title * 2 + (self.notes.len() as u32 * 2 + 1) * (sz.legend + 6);
        (plot_w, plot_h, frame_h + head)
    }
}

/// Nearest grid point of each pixel of a `pw × ph` image, `z` upwards.
fn image(p: &FieldPanel, pw: u32, ph: u32) -> Vec<u8> {
    let mut buf = Vec::with_capacity((pw * ph * 3) as usize);
    let (lo, hi) = p.range;
    for y in 0..ph {
        let i = (((ph - 1 - y) as f64 + 0.5) / ph as f64 * p.nz as f64) as usize;
        for x in 0..pw {
            let j = ((x as f64 + 0.5) / pw as f64 * p.ns as f64) as usize;
            let v = p.values[i.min(p.nz - 1) * p.ns + j.min(p.ns - 1)];
            let c = (p.map)((v - lo) / (hi - lo));
            buf.extend_from_slice(&[c.0, c.1, c.2]);
        }
    }
    buf
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &FieldPanel, sz: &Sizes) -> Result<(), String> {
    let (w, _) = area.dim_in_pixel();
    let fmt = |v: f64| crate::style::tick(&v);
    let widest = p.ticks.iter().map(|&t| fmt(t).chars().count()).max().unwrap_or(1);
    // Room for the bar, its tick labels and its rotated label, with a gap
    // of a label's height before the next panel's axis label.
    let bar_w = crate::colormap::colour_bar_width(sz, widest) + sz.label;
    let (plot, bar) = area.split_horizontally(w - bar_w.max(w / 6));
    let plot = plot.titled(&p.title, (FONT, sz.legend)).map_err(err)?;
    let mut chart = cartesian(&plot, 0.0..p.s_extent, 0.0..p.z_extent, ("s / R", "z / R"), false, sz)?;
    let (pw, ph) = chart.plotting_area().dim_in_pixel();
    if pw == 0 || ph == 0 {
        return Err("movie panel too small".into());
    }
    let img = BitMapElement::with_owned_buffer((0.0, p.z_extent), (pw, ph), image(p, pw, ph))
        .ok_or("image buffer of the wrong size")?;
    chart.draw_series(std::iter::once(img)).map_err(err)?;
    if let Some((psi, every)) = &p.glyphs {
        let half = 0.42 * (pw as f64 / p.ns as f64 * *every as f64);
        let mut segments = vec![];
        for i in (every / 2..p.nz).step_by(*every) {
            for j in (every / 2..p.ns).step_by(*every) {
                let a = psi[i * p.ns + j];
                // The director (cos ψ, sin ψ) in (z, s); across is s, up is z.
                let (dx, dy) = ((half * a.sin()) as i32, (half * a.cos()) as i32);
                let at = (
                    (j as f64 + 0.5) / p.ns as f64 * p.s_extent,
                    (i as f64 + 0.5) / p.nz as f64 * p.z_extent,
                );
                segments
                    .push(EmptyElement::at(at) + PathElement::new(vec![(-dx, dy), (dx, -dy)], BLACK.stroke_width(2)));
            }
        }
        chart.draw_series(segments).map_err(err)?;
    }
    colour_bar(
        &bar.margin(sz.legend * 2, sz.label * 3, 0, 0),
        &|v| (p.map)((v - p.range.0) / (p.range.1 - p.range.0)),
        p.range,
        &p.ticks,
        &fmt,
        &p.colour_label,
        sz,
    )
}

impl Drawing for MovieFrame {
    fn size(&self) -> (u32, u32) {
        // Even sizes: H.264 in yuv420p needs them.
        let (_, _, h) = self.layout();
        (self.width & !1, h.max(64) & !1)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, pen: &crate::pen::Pen) -> Result<(), String> {
        let (body, sz) = framed(root, &self.title, &self.notes, pen)?;
        let n = self.panels.len().max(1);
        let areas = if self.stacked() {
            body.split_evenly((n, 1))
        } else {
            body.split_evenly((1, n))
        };
        for (a, p) in areas.iter().zip(&self.panels) {
            draw_panel(a, p, &sz)?;
        }
        Ok(())
    }
}

/// The frame as raw RGB (`width × height × 3` bytes), for a video encoder.
pub fn render_rgb(fig: &impl Drawing) -> Result<(u32, u32, Vec<u8>), String> {
    crate::style::register_fonts();
    let (w, h) = fig.size();
    let mut rgb = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let pen = crate::pen::Pen::new(crate::pen::Style::Annotated);
        fig.draw(&root, &pen)?;
        root.present().map_err(err)?;
        if !pen.into_layout().rasters.is_empty() {
            return Err("a movie frame cannot hold raster layers (it is drawn on a bitmap)".into());
        }
    }
    Ok((w, h, rgb))
}
