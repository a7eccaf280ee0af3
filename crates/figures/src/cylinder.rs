//! The deformed cylinder with director glyphs (Fig. 1a–c mode renders and
//! the Fig. 2a snapshot): the surface `r = R − ε w` (w positive inward,
//! docs/model.md §1), rotated to an oblique view, projected orthographically and
//! rasterised per pixel with a depth buffer (`raster3d`), coloured
//! by `w` and shaded in lightness only; director glyphs `cos ψ ẑ + sin ψ θ̂`
//! are short segments on top, cut where the surface hides them.

use crate::colormap::{colour_bar, diverging, nice_ceiling};
use crate::pen::{Raster, Rect};
use crate::raster3d::{Scene, Vertex};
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

const TILT: f64 = 0.35;
/// Smallest cosine between the surface normal and the view direction at
/// which a glyph is drawn (≈ 73° from face-on).
const GLYPH_MIN_FACING: f64 = 0.3;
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

    /// The parts of the glyph at `(i, j)` the surface does not hide, as
    /// pixel polylines: the glyph is cut into short pieces, each kept if
    /// its middle is in front of the surface there.
    fn visible_pieces(
        &self,
        i: usize,
        j: usize,
        surface: &Scene,
        to_px: &impl Fn(&P3) -> (f64, f64),
    ) -> Vec<Vec<(i32, i32)>> {
        const PIECES: usize = 8;
        let (a, b) = self.glyph(i, j);
        let at = |t: f64| {
            [
                a[0] + t * (b[0] - a[0]),
                a[1] + t * (b[1] - a[1]),
                a[2] + t * (b[2] - a[2]),
            ]
        };
        let px = |p: &P3| {
            let (x, y) = to_px(p);
            (x.round() as i32, y.round() as i32)
        };
        let mut out: Vec<Vec<(i32, i32)>> = vec![];
        let mut open = false;
        for k in 0..PIECES {
            let (t0, t1) = (k as f64 / PIECES as f64, (k + 1) as f64 / PIECES as f64);
            let mid = at(0.5 * (t0 + t1));
            let (mx, my) = to_px(&mid);
            if !surface.visible(mx, my, mid[2], 0.02) {
                open = false;
                continue;
            }
            if !open {
                out.push(vec![px(&at(t0))]);
                open = true;
            }
            if let Some(last) = out.last_mut() {
                last.push(px(&at(t1)));
            }
        }
        out
    }
}

impl CylinderRender {
    /// Every surface point `(i, j)`, `0 ≤ i ≤ nz`, `0 ≤ j < ns`, in view
    /// space, computed once (each vertex reads five of them).
    fn points(&self) -> Vec<P3> {
        (0..=self.nz)
            .flat_map(|i| (0..self.ns).map(move |j| (i, j)))
            .map(|(i, j)| self.point(i, j))
            .collect()
    }

    /// Vertex `(i, j)`, `0 ≤ i ≤ nz`, `j` modulo `ns`, projected to the
    /// scene: screen position, depth, colour value and the outward normal
    /// `(∂θ P) × (∂z P)` from the neighbours (central differences).
    /// `points` is [`CylinderRender::points`].
    fn vertex(&self, points: &[P3], i: usize, j: usize, to_px: &impl Fn(&P3) -> (f64, f64)) -> Vertex {
        let (nz, ns) = (self.nz, self.ns);
        let at = |i: usize, j: usize| points[i * ns + j % ns];
        let p = at(i, j);
        let d_theta = sub(at(i, j + 1), at(i, j + ns - 1));
        let d_z = sub(at((i + 1).min(nz), j), at(i.saturating_sub(1), j));
        let (x, y) = to_px(&p);
        Vertex {
            x,
            y,
            depth: p[2],
            value: self.colour[i.min(nz - 1) * ns + j % ns],
            normal: unit(cross(d_theta, d_z)),
        }
    }
}

impl Drawing for CylinderRender {
    fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    fn paper_inches(&self) -> (f64, f64) {
        (crate::pen::ONE_COLUMN_IN, 2.5)
    }

    /// The surface as a raster layer shaded per pixel at the canvas
    /// resolution, from every sample it is given (no faceting, no
    /// subsampling); the glyphs as vector segments on top, clipped where
    /// the surface hides them.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, pen: &crate::pen::Pen) -> Result<(), String> {
        let (body, sz) = framed(root, &self.title, &self.notes, pen)?;
        let (w, _) = body.dim_in_pixel();
        // Room for the longest tick label the formatter below writes
        // ("−5.0e-3", 7 characters): with 5 the rotated label was clipped.
        let bar_w = crate::colormap::colour_bar_width(&sz, 7).max(w / 7);
        let (scene, bar) = body.split_horizontally(w - bar_w);
        let (nz, ns) = (self.nz, self.ns);
        let points = self.points();
        let (mut xmin, mut xmax, mut ymin, mut ymax) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for p in &points {
            xmin = xmin.min(p[0]);
            xmax = xmax.max(p[0]);
            ymin = ymin.min(p[1]);
            ymax = ymax.max(p[1]);
        }
        let (sw, shh) = scene.dim_in_pixel();
        let pad = 0.04;
        let scale =
            ((sw as f64) * (1.0 - 2.0 * pad) / (xmax - xmin)).min((shh as f64) * (1.0 - 2.0 * pad) / (ymax - ymin));
        let (cx, cy) = (0.5 * (xmin + xmax), 0.5 * (ymin + ymax));
        let to_px = |p: &P3| {
            (
                sw as f64 / 2.0 + (p[0] - cx) * scale,
                shh as f64 / 2.0 - (p[1] - cy) * scale,
            )
        };
        let mut surface = Scene::new(sw, shh);
        let row = |i: usize| (0..ns).map(|j| self.vertex(&points, i, j, &to_px)).collect::<Vec<_>>();
        let mut below = row(0);
        for i in 1..=nz {
            let above = row(i);
            for j in 0..ns {
                // Column ns is column 0: the seam closes.
                let jp = (j + 1) % ns;
                surface.triangle(&below[j], &below[jp], &above[jp]);
                surface.triangle(&below[j], &above[jp], &above[j]);
            }
            below = above;
        }
        let cmax = nice_ceiling(self.colour.iter().fold(0.0f64, |m, v| m.max(v.abs())));
        let light = unit([-0.35, 0.55, 0.76]);
        pen.raster(Raster {
            at: Rect::of_area(&scene),
            width: sw,
            height: shh,
            rgba: surface.image(|v| diverging(v / cmax), light),
        });
        let (gi, gj) = self.glyph_every;
        let glyph_style = BLACK.stroke_width(sz.line.max(2));
        if gi > 0 && gj > 0 {
            for i in (gi / 2..nz).step_by(gi) {
                for j in (gj / 2..ns).step_by(gj) {
                    // Only on the outside facing the viewer (not on the
                    // far wall seen through an open end), and not at grazing
                    // incidence, where a glyph would stand off the outline.
                    if self.vertex(&points, i, j, &to_px).normal[2] < GLYPH_MIN_FACING {
                        continue;
                    }
                    for piece in self.visible_pieces(i, j, &surface, &to_px) {
                        scene.draw(&PathElement::new(piece, glyph_style)).map_err(err)?;
                    }
                }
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
