//! A small software rasteriser for the 3D renders:
//! triangles with a depth buffer and per-sample interpolation of a scalar
//! (the colour value) and the normal, so the surface is shaded per pixel
//! (Phong-interpolated normals, no facets) and every stripe of the paper
//! grid is resolved. 2 × 2 supersampling anti-aliases the silhouette; the
//! result is an RGBA image whose alpha is the coverage. Colour is shaded in
//! lightness only (Oklab L), so hue and chroma still read on the colour bar.

use plotters::style::RGBColor;

/// A projected vertex: screen position in pixels (y down), depth (larger is
/// nearer the viewer), the colour value and the unit normal in view space.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Vertex {
    pub x: f64,
    pub y: f64,
    pub depth: f64,
    pub value: f64,
    pub normal: [f64; 3],
}

/// Samples per pixel along each axis.
const SS: usize = 2;

pub(crate) struct Scene {
    width: usize,
    height: usize,
    depth: Vec<f64>,
    value: Vec<f64>,
    normal: Vec<[f32; 3]>,
}

impl Scene {
    pub(crate) fn new(width: u32, height: u32) -> Scene {
        let n = width as usize * SS * height as usize * SS;
        Scene {
            width: width as usize,
            height: height as usize,
            depth: vec![f64::NEG_INFINITY; n],
            value: vec![0.0; n],
            normal: vec![[0.0; 3]; n],
        }
    }

    /// Rasterises one triangle: every sample whose centre it covers and
    /// where it is nearer than what is there takes its interpolated value.
    pub(crate) fn triangle(&mut self, a: &Vertex, b: &Vertex, c: &Vertex) {
        let s = SS as f64;
        let (ax, ay, bx, by, cx, cy) = (a.x * s, a.y * s, b.x * s, b.y * s, c.x * s, c.y * s);
        let area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
        if area.abs() < 1e-12 {
            return;
        }
        let (w, h) = (self.width * SS, self.height * SS);
        let x0 = ax.min(bx).min(cx).floor().max(0.0) as usize;
        let x1 = (ax.max(bx).max(cx).ceil() as usize).min(w);
        let y0 = ay.min(by).min(cy).floor().max(0.0) as usize;
        let y1 = (ay.max(by).max(cy).ceil() as usize).min(h);
        for py in y0..y1 {
            let y = py as f64 + 0.5;
            for px in x0..x1 {
                let x = px as f64 + 0.5;
                let l1 = ((cx - bx) * (y - by) - (cy - by) * (x - bx)) / area;
                let l2 = ((ax - cx) * (y - cy) - (ay - cy) * (x - cx)) / area;
                let l3 = 1.0 - l1 - l2;
                if l1 < 0.0 || l2 < 0.0 || l3 < 0.0 {
                    continue;
                }
                let d = l1 * a.depth + l2 * b.depth + l3 * c.depth;
                let k = py * w + px;
                if d <= self.depth[k] {
                    continue;
                }
                self.depth[k] = d;
                self.value[k] = l1 * a.value + l2 * b.value + l3 * c.value;
                let n = |i: usize| (l1 * a.normal[i] + l2 * b.normal[i] + l3 * c.normal[i]) as f32;
                self.normal[k] = [n(0), n(1), n(2)];
            }
        }
    }

    /// Whether a point at pixel `(x, y)` and `depth` lies on the surface
    /// (within `tol`, or in front of it) where the surface covers that
    /// pixel: a glyph drawn there is neither hidden nor off the silhouette.
    pub(crate) fn visible(&self, x: f64, y: f64, depth: f64, tol: f64) -> bool {
        let (px, py) = ((x * SS as f64) as isize, (y * SS as f64) as isize);
        let (w, h) = ((self.width * SS) as isize, (self.height * SS) as isize);
        if px < 0 || py < 0 || px >= w || py >= h {
            return false;
        }
        let surface = self.depth[(py * w + px) as usize];
        surface > f64::NEG_INFINITY && depth >= surface - tol
    }

    /// The picture: each sample coloured by `colour(value)` (front faces)
    /// or grey (the inside, seen through an open end), shaded by the light
    /// in lightness only; samples averaged per pixel, coverage as alpha.
    pub(crate) fn image(&self, colour: impl Fn(f64) -> RGBColor, light: [f64; 3]) -> Vec<u8> {
        let w = self.width * SS;
        let mut out = vec![0u8; self.width * self.height * 4];
        for py in 0..self.height {
            for px in 0..self.width {
                let (mut acc, mut hits) = ([0.0f64; 3], 0usize);
                for sy in 0..SS {
                    for sx in 0..SS {
                        let k = (py * SS + sy) * w + px * SS + sx;
                        if self.depth[k] == f64::NEG_INFINITY {
                            continue;
                        }
                        let n = self.normal[k].map(f64::from);
                        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt().max(1e-12);
                        let facing = n[2] > 0.0;
                        let lambert = ((n[0] * light[0] + n[1] * light[1] + n[2] * light[2]) / len).abs();
                        let base = if facing {
                            colour(self.value[k])
                        } else {
                            RGBColor(0x9a, 0x9a, 0x9a)
                        };
                        let c = shade_lightness(base, 0.62 + 0.38 * lambert);
                        for (a, v) in acc.iter_mut().zip(c) {
                            *a += v;
                        }
                        hits += 1;
                    }
                }
                if hits == 0 {
                    continue;
                }
                // Straight alpha: the mean colour of the covered samples.
                let o = (py * self.width + px) * 4;
                for i in 0..3 {
                    out[o + i] = (acc[i] / hits as f64 * 255.0).round().clamp(0.0, 255.0) as u8;
                }
                out[o + 3] = (255 * hits / (SS * SS)) as u8;
            }
        }
        out
    }
}

fn to_linear(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

fn to_srgb(c: f64) -> f64 {
    if c <= 0.0031308 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// `c` with its Oklab lightness scaled by `f`, hue and chroma kept (clipped
/// to the sRGB gamut); returns sRGB in `[0, 1]`.
pub(crate) fn shade_lightness(c: RGBColor, f: f64) -> [f64; 3] {
    let [r, g, b] = [c.0, c.1, c.2].map(|v| to_linear(v as f64 / 255.0));
    let l = (0.4122214708 * r + 0.5363325363 * g + 0.0514459929 * b).cbrt();
    let m = (0.2119034982 * r + 0.6806995451 * g + 0.1073969566 * b).cbrt();
    let s = (0.0883024619 * r + 0.2817188376 * g + 0.6299787005 * b).cbrt();
    let lab_l = 0.2104542553 * l + 0.7936177850 * m - 0.0040720468 * s;
    let lab_a = 1.9779984951 * l - 2.4285922050 * m + 0.4505937099 * s;
    let lab_b = 0.0259040371 * l + 0.7827717662 * m - 0.8086757660 * s;
    let lab_l = lab_l * f;
    let l = (lab_l + 0.3963377774 * lab_a + 0.2158037573 * lab_b).powi(3);
    let m = (lab_l - 0.1055613458 * lab_a - 0.0638541728 * lab_b).powi(3);
    let s = (lab_l - 0.0894841775 * lab_a - 1.2914855480 * lab_b).powi(3);
    let rgb = [
        4.0767416621 * l - 3.3077115913 * m + 0.2309699292 * s,
        -1.2684380046 * l + 2.6097574011 * m - 0.3413193965 * s,
        -0.0041960863 * l - 0.7034186147 * m + 1.7076147010 * s,
    ];
    rgb.map(|v| to_srgb(v.clamp(0.0, 1.0)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_shading_returns_the_colour_and_darker_keeps_the_hue() {
        let c = RGBColor(0x3a, 0x7b, 0xd0);
        let same = shade_lightness(c, 1.0);
        for (v, orig) in same.iter().zip([c.0, c.1, c.2]) {
            assert!((v * 255.0 - orig as f64).abs() < 0.5, "{same:?}");
        }
        let dark = shade_lightness(c, 0.7);
        // Darker, and the channels keep their order (blue > green > red).
        assert!(dark[2] < same[2] && dark[2] > dark[1] && dark[1] > dark[0], "{dark:?}");
    }

    #[test]
    fn the_nearer_triangle_wins_and_the_edges_are_smooth() {
        let v = |x, y, depth, value| Vertex {
            x,
            y,
            depth,
            value,
            normal: [0.0, 0.0, 1.0],
        };
        let mut s = Scene::new(10, 10);
        // Far triangle, value 0; near one over its left part, value 1.
        s.triangle(&v(0.0, 0.0, 0.0, 0.0), &v(10.0, 0.0, 0.0, 0.0), &v(0.0, 10.0, 0.0, 0.0));
        s.triangle(&v(0.0, 0.0, 1.0, 1.0), &v(4.0, 0.0, 1.0, 1.0), &v(0.0, 4.0, 1.0, 1.0));
        let img = s.image(|x| RGBColor((255.0 * x) as u8, 0, 0), [0.0, 0.0, 1.0]);
        let px = |x: usize, y: usize| &img[(y * 10 + x) * 4..(y * 10 + x) * 4 + 4];
        assert_eq!(px(0, 0), &[255, 0, 0, 255]);
        assert_eq!(px(6, 1)[..], [0, 0, 0, 255]);
        // On the far triangle's hypotenuse the coverage is partial.
        assert!(px(5, 4)[3] > 0 && px(5, 4)[3] < 255, "{:?}", px(5, 4));
        assert_eq!(px(9, 9)[3], 0);
        assert!(s.visible(1.0, 1.0, 1.0, 1e-9) && !s.visible(1.0, 1.0, 0.5, 1e-9));
        assert!(!s.visible(9.8, 9.8, 5.0, 1e-9), "off the surface");
    }
}
