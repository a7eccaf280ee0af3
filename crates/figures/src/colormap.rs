//! Colour maps and a labelled colour bar: a diverging map for signed fields
//! (`w`) and a cyclic one for nematic angles, which are defined modulo π,
//! both colorcet's published tables (`colorcet.rs`), not hand-picked stops.

use crate::colorcet::{CET_C3, CET_D1};
use crate::style::{draw_err as err, Sizes, FONT};
use plotters::coord::Shift;
use plotters::prelude::*;

/// The table at `x ∈ [0, 1]`, linearly between its 256 entries; `wrap`
/// joins the last entry to the first (a cyclic map).
fn sample(table: &[[u8; 3]; 256], x: f64, wrap: bool) -> RGBColor {
    let n = table.len();
    let (pos, a, b) = if wrap {
        let pos = x.rem_euclid(1.0) * n as f64;
        let a = (pos.floor() as usize) % n;
        (pos, a, (a + 1) % n)
    } else {
        let pos = x.clamp(0.0, 1.0) * (n - 1) as f64;
        let a = (pos.floor() as usize).min(n - 2);
        (pos, a, a + 1)
    };
    let f = pos - pos.floor();
    let c = |i: usize| (table[a][i] as f64 + f * (table[b][i] as f64 - table[a][i] as f64)).round() as u8;
    RGBColor(c(0), c(1), c(2))
}

/// colorcet's diverging blue–white–red (CET-D1, perceptually uniform) for
/// `x ∈ [−1, 1]`.
pub fn diverging(x: f64) -> RGBColor {
    sample(&CET_D1, 0.5 * (x + 1.0), false)
}

/// colorcet's cyclic CET-C3 for an angle modulo π: `0` and `π` are the
/// same colour; 0° white, +45° red, ±90° black, −45° blue, so that the
/// four quarter-turns read apart in lightness as well as hue and stay apart
/// under every colour-vision deficiency (CET-C2, used before, did not:
/// tested below).
pub fn cyclic_half_turn(angle: f64) -> RGBColor {
    sample(&CET_C3, angle / std::f64::consts::PI, true)
}

/// A vertical colour bar in `area` (its full height), `map` over
/// `[lo, hi]`, with `ticks` labelled by `fmt` and a rotated `label`.
pub(crate) fn colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    map: &dyn Fn(f64) -> RGBColor,
    (lo, hi): (f64, f64),
    ticks: &[f64],
    fmt: &dyn Fn(f64) -> String,
    label: &str,
    sz: &Sizes,
) -> Result<(), String> {
    let (w, h) = area.dim_in_pixel();
    let top = sz.tick as i32;
    let bottom = h as i32 - sz.tick as i32;
    let bar_w = (w as i32 / 5).clamp(12, 40);
    let x0 = 4;
    let steps = (bottom - top).max(1);
    for k in 0..steps {
        let v = hi - (hi - lo) * (k as f64 + 0.5) / steps as f64;
        area.draw(&Rectangle::new(
            [(x0, top + k), (x0 + bar_w, top + k + 1)],
            map(v).filled(),
        ))
        .map_err(err)?;
    }
    area.draw(&Rectangle::new(
        [(x0, top), (x0 + bar_w, bottom)],
        BLACK.stroke_width(1),
    ))
    .map_err(err)?;
    let font = (FONT, sz.tick).into_font();
    let widest = ticks.iter().map(|&t| fmt(t).chars().count()).max().unwrap_or(1);
    // The label clear of the widest tick label by half a tick font.
    let label_x = x0 + bar_w + 10 + (widest as f64 * sz.tick as f64 * 0.62) as i32 + sz.tick as i32 / 2;
    for &t in ticks {
        let y = bottom - ((t - lo) / (hi - lo) * (bottom - top) as f64).round() as i32;
        area.draw(&PathElement::new(
            vec![(x0 + bar_w, y), (x0 + bar_w + 5, y)],
            BLACK.stroke_width(1),
        ))
        .map_err(err)?;
        area.draw(&Text::new(
            fmt(t),
            (x0 + bar_w + 8, y - sz.tick as i32 / 2),
            font.clone(),
        ))
        .map_err(err)?;
    }
    let lf = (FONT, sz.label).into_font().transform(FontTransform::Rotate90);
    let _ = w;
    area.draw(&Text::new(
        label.to_string(),
        (label_x + sz.label as i32, top + (bottom - top) / 5),
        lf,
    ))
    .map_err(err)?;
    Ok(())
}

/// The width a [`colour_bar`] needs for tick labels of up to `widest`
/// characters: bar, tick labels, gap and the rotated label.
pub(crate) fn colour_bar_width(sz: &Sizes, widest: usize) -> u32 {
    4 + 40 + 10 + (widest as f64 * sz.tick as f64 * 0.62) as u32 + sz.tick / 2 + sz.label * 3 / 2
}

/// The smallest of `{1, 2, 2.5, 5}·10ᵏ` at least `x` (a colour-bar limit).
pub(crate) fn nice_ceiling(x: f64) -> f64 {
    if x <= 0.0 || !x.is_finite() {
        return 1.0;
    }
    let mag = 10f64.powf(x.log10().floor());
    [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|&v| v >= x * (1.0 - 1e-12))
        .unwrap_or(10.0 * mag)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lightness(c: RGBColor) -> f64 {
        // Rec. 709 luma of the sRGB values: enough to see monotony.
        0.2126 * c.0 as f64 + 0.7152 * c.1 as f64 + 0.0722 * c.2 as f64
    }

    #[test]
    fn the_cyclic_map_closes_and_the_diverging_map_is_white_in_the_middle() {
        let pi = std::f64::consts::PI;
        let (a, b) = (cyclic_half_turn(0.0), cyclic_half_turn(pi - 1e-9));
        let d = |x: u8, y: u8| (x as i32 - y as i32).abs();
        assert!(
            d(a.0, b.0) <= 4 && d(a.1, b.1) <= 4 && d(a.2, b.2) <= 4,
            "{a:?} vs {b:?}"
        );
        assert_eq!(cyclic_half_turn(0.3), cyclic_half_turn(0.3 + pi));
        assert_eq!(cyclic_half_turn(-0.3), cyclic_half_turn(pi - 0.3));
        let mid = diverging(0.0);
        assert!(mid.0 > 200 && mid.1 > 200 && mid.2 > 200, "{mid:?}");
        // Lightness rises from each end to the white middle.
        let l: Vec<f64> = (0..=20).map(|k| lightness(diverging(-1.0 + k as f64 / 10.0))).collect();
        assert!(l[..=10].windows(2).all(|w| w[1] >= w[0] - 0.5), "{l:?}");
        assert!(l[10..].windows(2).all(|w| w[1] <= w[0] + 0.5), "{l:?}");
        assert!(diverging(-1.0).2 > diverging(-1.0).0, "−1 is blue");
        assert!(diverging(1.0).0 > diverging(1.0).2, "+1 is red");
    }
}

#[cfg(test)]
mod colour_vision_tests {
    use super::*;
    use analysis::colour_vision::{distance, seen, SIMULATIONS};

    fn bytes(c: RGBColor) -> [u8; 3] {
        [c.0, c.1, c.2]
    }

    /// The smallest Oklab distance, under `m`, between two entries of a map
    /// at least `apart` of its range from each other around the circle.
    fn worst(map: impl Fn(f64) -> RGBColor, apart: f64, m: [[f64; 3]; 3]) -> f64 {
        let n = 128;
        let xs: Vec<f64> = (0..n).map(|k| k as f64 / n as f64).collect();
        let mut worst = f64::INFINITY;
        for (i, a) in xs.iter().enumerate() {
            for b in &xs[i + 1..] {
                let d = (b - a).min(1.0 - (b - a));
                if d >= apart {
                    worst = worst.min(distance(seen(bytes(map(*a)), m), seen(bytes(map(*b)), m)));
                }
            }
        }
        worst
    }

    /// Director angles a quarter of a half-turn (45°) or more apart stay
    /// ≥ 0.12 apart in Oklab (about the distance that separates patches at
    /// a glance) for normal vision and under protanopia, deuteranopia and
    /// tritanopia; CET-C2, the cyclic map before, reached only 0.085 under
    /// protanopia. A signed value and its opposite (the sign of `w`) keep
    /// under each deficiency at least 80 % of the distance normal vision
    /// sees (protanopia keeps 83 % at the ends), and ≥ 0.08 from a quarter
    /// of the range out (the diverging
    /// map's light centre is near-white by design: ±¼ are 0.094 apart even
    /// for normal vision).
    #[test]
    fn the_colour_maps_read_under_colour_vision_deficiency() {
        let pi = std::f64::consts::PI;
        for (name, m) in SIMULATIONS {
            let cyclic = worst(|x| cyclic_half_turn(x * pi), 0.25, m);
            assert!(
                cyclic >= 0.12,
                "{name}: the cyclic map's 45° steps are {cyclic:.3} apart"
            );
            let normal = SIMULATIONS[0].1;
            for x in (32..=128).map(|k| k as f64 / 128.0) {
                let apart = |m| distance(seen(bytes(diverging(x)), m), seen(bytes(diverging(-x)), m));
                let (d, d0) = (apart(m), apart(normal));
                assert!(
                    d >= 0.08 && d >= 0.8 * d0,
                    "{name}: ±{x} of the diverging map are {d:.3} apart ({d0:.3} for normal vision)"
                );
            }
        }
    }
}
