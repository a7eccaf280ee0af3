//! Colour maps and a labelled colour bar: a diverging map for signed fields
//! (`w`) and a cyclic one for nematic angles, which are defined modulo π.

use crate::style::{draw_err as err, Sizes, FONT};
use plotters::coord::Shift;
use plotters::prelude::*;

fn lerp(stops: &[(f64, [u8; 3])], x: f64) -> RGBColor {
    let x = x.clamp(0.0, 1.0);
    let k = stops.windows(2).position(|w| x <= w[1].0).unwrap_or(stops.len() - 2);
    let ((a, ca), (b, cb)) = (stops[k], stops[k + 1]);
    let f = if b > a { (x - a) / (b - a) } else { 0.0 };
    let c = |i: usize| (ca[i] as f64 + f * (cb[i] as f64 - ca[i] as f64)).round() as u8;
    RGBColor(c(0), c(1), c(2))
}

/// Blue–white–red (ColorBrewer RdBu, reversed) for `x ∈ [−1, 1]`.
pub fn diverging(x: f64) -> RGBColor {
    const STOPS: [(f64, [u8; 3]); 7] = [
        (0.0, [0x21, 0x66, 0xac]),
        (0.17, [0x67, 0xa9, 0xcf]),
        (0.33, [0xd1, 0xe5, 0xf0]),
        (0.5, [0xf7, 0xf7, 0xf7]),
        (0.67, [0xfd, 0xdb, 0xc7]),
        (0.83, [0xef, 0x8a, 0x62]),
        (1.0, [0xb2, 0x18, 0x2b]),
    ];
    lerp(&STOPS, 0.5 * (x + 1.0))
}

/// A cyclic map for an angle modulo π (both ends the same colour).
pub fn cyclic_half_turn(angle: f64) -> RGBColor {
    const STOPS: [(f64, [u8; 3]); 7] = [
        (0.0, [0xe6, 0xe1, 0xe8]),
        (0.17, [0x6f, 0x8c, 0xc3]),
        (0.33, [0x3f, 0x3a, 0x8a]),
        (0.5, [0x2f, 0x14, 0x36]),
        (0.67, [0x87, 0x2c, 0x36]),
        (0.83, [0xc7, 0x80, 0x5e]),
        (1.0, [0xe6, 0xe1, 0xe8]),
    ];
    let x = (angle / std::f64::consts::PI).rem_euclid(1.0);
    lerp(&STOPS, x)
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
    let label_x = x0 + bar_w + 10 + (widest as f64 * sz.tick as f64 * 0.62) as i32;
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
