//! How a colour looks with a colour-vision deficiency, as a point in Oklab:
//! what the state colours, the colour maps and the gallery are checked with
//! (a figure's colours must stay apart for the one reader in twelve who
//! sees them differently).
//!
//! The simulations are Machado, Oliveira & Fernandes (2009), "A
//! physiologically-based model for simulation of color vision deficiency",
//! severity 1 (full dichromacy), applied to linear sRGB; distances are
//! Euclidean in Oklab (Ottosson 2020), where a just-noticeable difference is
//! about 0.02 and about 0.1 separates patches at a glance.

/// sRGB byte to linear light.
fn linear(c: u8) -> f64 {
    let c = c as f64 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Oklab of linear sRGB.
fn oklab([r, g, b]: [f64; 3]) -> [f64; 3] {
    let l = (0.4122214708 * r + 0.5363325363 * g + 0.0514459929 * b).cbrt();
    let m = (0.2119034982 * r + 0.6806995451 * g + 0.1073969566 * b).cbrt();
    let s = (0.0883024619 * r + 0.2817188376 * g + 0.6299787005 * b).cbrt();
    [
        0.2104542553 * l + 0.7936177850 * m - 0.0040720468 * s,
        1.9779984951 * l - 2.4285922050 * m + 0.4505937099 * s,
        0.0259040371 * l + 0.7827717662 * m - 0.8086757660 * s,
    ]
}

/// Normal vision and the three dichromacies, as matrices on linear RGB.
pub const SIMULATIONS: [(&str, [[f64; 3]; 3]); 4] = [
    ("normal", [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]),
    (
        "protanopia",
        [
            [0.152286, 1.052583, -0.204868],
            [0.114503, 0.786281, 0.099216],
            [-0.003882, -0.048116, 1.051998],
        ],
    ),
    (
        "deuteranopia",
        [
            [0.367322, 0.860646, -0.227968],
            [0.280085, 0.672501, 0.047413],
            [-0.011820, 0.042940, 0.968881],
        ],
    ),
    (
        "tritanopia",
        [
            [1.255528, -0.076749, -0.178779],
            [-0.078411, 0.930809, 0.147602],
            [0.004733, 0.691367, 0.303900],
        ],
    ),
];

/// An sRGB colour as seen through `m` (one of [`SIMULATIONS`]), in Oklab.
pub fn seen(rgb: [u8; 3], m: [[f64; 3]; 3]) -> [f64; 3] {
    let c = rgb.map(linear);
    oklab([0, 1, 2].map(|i| (m[i][0] * c[0] + m[i][1] * c[1] + m[i][2] * c[2]).clamp(0.0, 1.0)))
}

/// Euclidean distance in Oklab.
pub fn distance(p: [f64; 3], q: [f64; 3]) -> f64 {
    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
}
