//! The deformed cylinder with director glyphs (Fig. 1a–c mode renders and
//! the Fig. 2a snapshot): the surface `r = R − ε w` (w positive inward,
//! MODEL.md §1) as quads, rotated to an oblique view, projected
//! orthographically, drawn back to front (painter's algorithm), each quad
//! Lambert-shaded and coloured by `w`; director glyphs `cos ψ ẑ + sin ψ θ̂`
//! are short segments drawn on the quads facing the viewer.

use crate::colormap::{colour_bar, diverging, nice_ceiling};
use crate::style::{draw_err as err, framed};
use crate::Drawing;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::f64::consts::PI;

#[derive(Clone, Debug)]
pub struct CylinderRender {
    pub title: String,
    /// Lines of text under the drawing (parameters, the exaggeration).
    pub notes: Vec<String>,
    pub width: u32,
    pub height: u32,
    /// Surface samples `[nz, ns]` over `z ∈ [0, lz)`, `θ ∈ [0, 2π)`.
    pub nz: usize,
    pub ns: usize,
    /// Axial length in units of `R`.
    pub length: f64,
    /// Displayed inward displacement in units of `R` (already exaggerated).
    pub displacement: Vec<f64>,
    /// The values the colours show (`w` in model units) and their label.
    pub colour: Vec<f64>,
    pub colour_label: String,
    /// Director angle with the axis at each sample.
    pub director: Vec<f64>,
    /// A glyph every this many samples in `z` and `θ`.
    pub glyph_every: (usize, usize),
    /// Glyph length in units of `R`.
    pub glyph_length: f64,
}

type P3 = [f64; 3];

/// Tilt about the axis' horizontal (x) by `tilt`, then turn about the
/// vertical by `turn`: returns (screen x, screen y, depth towards viewer).
fn view(p: P3, tilt: f64, turn: f64) -> P3 {
    let (x, y, z) = (p[0], p[1], p[2]);
    let (y1, z1) = (y * tilt.cos() - z * tilt.sin(), y * tilt.sin() + z * tilt.cos());
    let (x2, z2) = (x * turn.cos() + z1 * turn.sin(), -x * turn.sin() + z1 * turn.cos());
    [x2, y1, z2]
}

fn sub(a: P3, b: P3) -> P3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: P3, b: P3) -> P3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn unit(a: P3) -> P3 {
    let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt().max(1e-300);
    [a[0] / n, a[1] / n, a[2] / n]
}

fn shade(c: RGBColor, f: f64) -> RGBColor {
    let s = |v: u8| (v as f64 * f).round().clamp(0.0, 255.0) as u8;
    RGBColor(s(c.0), s(c.1), s(c.2))
}

const TILT: f64 = 0.35;
const TURN: f64 = -0.22;

impl CylinderRender {
    fn point(&self, i: usize, j: usize) -> P3 {
        let (nz, ns) = (self.nz, self.ns);
        let z = self.length * i as f64 / nz as f64 - 0.5 * self.length;
        let theta = 2.0 * PI * j as f64 / ns as f64;
        let r = 1.0 - self.displacement[(i.min(nz - 1)) * ns + j % ns];
        view([z, r * theta.cos(), r * theta.sin()], TILT, TURN)
    }

    /// Director glyph end points at sample `(i, j)`.
    fn glyph(&self, i: usize, j: usize) -> (P3, P3) {
        let (nz, ns) = (self.nz, self.ns);
        let k = i * ns + j;
        let z = self.length * (i as f64 + 0.5) / nz as f64 - 0.5 * self.length;
        let theta = 2.0 * PI * (j as f64 + 0.5) / ns as f64;
        let r = 1.0 - self.displacement[k] + 0.01;
        let c = [z, r * theta.cos(), r * theta.sin()];
        let psi = self.director[k];
        // ẑ along the axis, θ̂ = (0, −sin θ, cos θ).
        let t = [psi.cos(), -psi.sin() * theta.sin(), psi.sin() * theta.cos()];
        let h = 0.5 * self.glyph_length;
        let a = [c[0] - h * t[0], c[1] - h * t[1], c[2] - h * t[2]];
        let b = [c[0] + h * t[0], c[1] + h * t[1], c[2] + h * t[2]];
        (view(a, TILT, TURN), view(b, TILT, TURN))
    }
}

impl Drawing for CylinderRender {
    fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (body, sz) = framed(root, &self.title, &self.notes, self.width)?;
        let (w, _) = body.dim_in_pixel();
        let bar_w = (w / 6).max(140);
        let (scene, bar) = body.split_horizontally(w - bar_w);
        let (nz, ns) = (self.nz, self.ns);
        // Quads: corners, depth, outward normal.
        let mut quads = Vec::with_capacity(nz * ns);
        let (mut xmin, mut xmax, mut ymin, mut ymax) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for i in 0..nz {
            for j in 0..ns {
                let c = [
                    self.point(i, j),
                    self.point(i + 1, j),
                    self.point(i + 1, j + 1),
                    self.point(i, j + 1),
                ];
                for p in &c {
                    xmin = xmin.min(p[0]);
                    xmax = xmax.max(p[0]);
                    ymin = ymin.min(p[1]);
                    ymax = ymax.max(p[1]);
                }
                let depth = c.iter().map(|p| p[2]).sum::<f64>() / 4.0;
                // Outward: (∂θ P) × (∂z P).
                let n = unit(cross(sub(c[3], c[0]), sub(c[1], c[0])));
                quads.push((i, j, c, depth, n));
            }
        }
        quads.sort_by(|a, b| a.3.total_cmp(&b.3));
        let (sw, shh) = scene.dim_in_pixel();
        let pad = 0.04;
        let scale =
            ((sw as f64) * (1.0 - 2.0 * pad) / (xmax - xmin)).min((shh as f64) * (1.0 - 2.0 * pad) / (ymax - ymin));
        let (cx, cy) = (0.5 * (xmin + xmax), 0.5 * (ymin + ymax));
        let px = |p: &P3| {
            (
                (sw as f64 / 2.0 + (p[0] - cx) * scale).round() as i32,
                (shh as f64 / 2.0 - (p[1] - cy) * scale).round() as i32,
            )
        };
        let cmax = nice_ceiling(self.colour.iter().fold(0.0f64, |m, v| m.max(v.abs())));
        let light = unit([-0.35, 0.55, 0.76]);
        let (gi, gj) = self.glyph_every;
        for (i, j, c, _, n) in &quads {
            let facing = n[2] > 0.0;
            let lambert = (n[0] * light[0] + n[1] * light[1] + n[2] * light[2]).abs();
            let base = if facing {
                diverging(self.colour[i * ns + j] / cmax)
            } else {
                RGBColor(0x9a, 0x9a, 0x9a)
            };
            let col = shade(base, 0.35 + 0.65 * lambert);
            let poly: Vec<(i32, i32)> = c.iter().map(&px).collect();
            scene.draw(&Polygon::new(poly, col.filled())).map_err(err)?;
            if facing && gi > 0 && gj > 0 && i % gi == gi / 2 && j % gj == gj / 2 {
                let (a, b) = self.glyph(*i, *j);
                scene
                    .draw(&PathElement::new(
                        vec![px(&a), px(&b)],
                        BLACK.stroke_width(sz.line.max(2)),
                    ))
                    .map_err(err)?;
            }
        }
        let ticks = [-cmax, -0.5 * cmax, 0.0, 0.5 * cmax, cmax];
        let fmt = |v: f64| {
            let s = if v == 0.0 {
                "0".to_string()
            } else if !(1e-2..1e3).contains(&cmax) {
                format!("{v:.1e}")
            } else {
                let s = format!("{v:.3}");
                s.trim_end_matches('0').trim_end_matches('.').to_string()
            };
            s.replace('-', "−")
        };
        colour_bar(
            &bar,
            &|v| diverging(v / cmax),
            (-cmax, cmax),
            &ticks,
            &fmt,
            &self.colour_label,
            &sz,
        )?;
        Ok(())
    }
}
