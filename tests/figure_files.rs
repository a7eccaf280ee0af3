//! The PNG, SVG and PDF of a figure are one picture with
//! one provenance. The SVG is rasterised independently of our resvg path
//! (librsvg's `rsvg-convert`) and the PDF by poppler (`pdftoppm`), and both
//! are compared pixel by pixel with our PNG; the PNG must carry its
//! resolution (pHYs) and every file the provenance. The tools come from
//! `make deps-test` (librsvg2-bin, poppler-utils); a missing tool fails
//! the test rather than skipping it.

use figures::cylinder::CylinderRender;
use figures::output::{file, PROVENANCE_NS};
use figures::{FigureMeta, Style};
use std::path::Path;
use std::process::Command;

const HASH: &str = "3f1c9b0a5d7e2468ace013579bdf2468ace013579bdf2468ace013579bdf2468";

/// A helical mode on the cylinder: a raster layer (the surface), vector
/// glyphs, text and a colour bar — every kind of element a figure has.
fn helix() -> CylinderRender {
    let (nz, ns) = (96, 192);
    let length = 2.0 * std::f64::consts::PI;
    let mut w = vec![0.0; nz * ns];
    for i in 0..nz {
        for j in 0..ns {
            let z = length * (i as f64 + 0.5) / nz as f64;
            let t = 2.0 * std::f64::consts::PI * (j as f64 + 0.5) / ns as f64;
            w[i * ns + j] = (3.0 * z + 3.0 * t).cos();
        }
    }
    CylinderRender {
        title: "helical mode, ζ_{c} test".into(),
        notes: vec!["a note under the drawing (annotated style only)".into()],
        width: 900,
        height: 600,
        nz,
        ns,
        length,
        displacement: w.iter().map(|v| 0.1 * v).collect(),
        colour: w,
        colour_label: "w / amplitude".into(),
        director: vec![0.5; nz * ns],
        glyph_every: (8, 12),
        glyph_length: 0.22,
    }
}

fn meta() -> FigureMeta {
    FigureMeta {
        experiment_id: "figure-files-test".into(),
        title: "helical mode".into(),
        profile: "quick".into(),
        hashes: vec![HASH.into()],
        software: "active-shell test".into(),
        commit: "0123456789abcdef".into(),
        dirty: true,
        manifest_digest: "feedbeef".into(),
        created_utc: "2026-12-17T21:40:05Z".into(),
        figure_key: "key-of-the-figure-files-test".into(),
    }
}

/// Decoded RGB pixels, size, pHYs pixels per metre and the text chunks.
struct Png {
    width: u32,
    height: u32,
    rgb: Vec<u8>,
    per_metre: Option<u32>,
    texts: Vec<(String, String)>,
}

fn read_png(path: &Path) -> Png {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut dec = png::Decoder::new(std::io::Cursor::new(bytes));
    dec.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let frame = reader.next_frame(&mut buf).unwrap();
    let info = reader.info();
    let channels = frame.color_type.samples();
    let rgb: Vec<u8> = buf[..frame.buffer_size()]
        .chunks_exact(channels)
        .flat_map(|p| match channels {
            // Grey or grey-alpha: replicate; RGBA: composite on white.
            1 | 2 => [p[0]; 3],
            4 => {
                let a = p[3] as u32;
                [0, 1, 2].map(|i| ((p[i] as u32 * a + 255 * (255 - a)) / 255) as u8)
            }
            _ => [p[0], p[1], p[2]],
        })
        .collect();
    Png {
        width: frame.width,
        height: frame.height,
        rgb,
        per_metre: info.pixel_dims.map(|d| d.xppu),
        texts: info
            .utf8_text
            .iter()
            .map(|t| (t.keyword.clone(), t.get_text().unwrap_or_default()))
            .collect(),
    }
}

/// Mean absolute difference per channel (0–255) of two same-size images,
/// the second shifted right by `shift` pixels.
fn mean_diff(a: &Png, b: &Png, shift: usize) -> f64 {
    assert_eq!((a.width, a.height), (b.width, b.height), "image sizes differ");
    let (w, h) = (a.width as usize, a.height as usize);
    let mut sum = 0u64;
    for y in 0..h {
        for x in shift..w {
            for c in 0..3 {
                let (p, q) = (a.rgb[(y * w + x) * 3 + c], b.rgb[(y * w + x - shift) * 3 + c]);
                sum += (p as i64 - q as i64).unsigned_abs();
            }
        }
    }
    sum as f64 / (3 * h * (w - shift)) as f64
}

/// The top-left `width × height` of `p` (no larger than it).
fn crop(p: &Png, width: u32, height: u32) -> Png {
    let (w, h) = (width.min(p.width), height.min(p.height));
    let rgb = (0..h as usize)
        .flat_map(|y| p.rgb[y * p.width as usize * 3..(y * p.width as usize + w as usize) * 3].to_vec())
        .collect();
    Png {
        width: w,
        height: h,
        rgb,
        per_metre: p.per_metre,
        texts: vec![],
    }
}

fn run(cmd: &mut Command) {
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("{cmd:?}: {e} (install it with `make deps-test`)"));
    assert!(
        out.status.success(),
        "{cmd:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The mean difference allowed between our PNG and an independent
/// rasteriser's: anti-aliasing and hinting of glyph edges differ between
/// resvg, librsvg and poppler (measured 0.1 against librsvg, 1.4–1.7
/// against poppler, which resamples the raster layer); a
/// picture that differs in content (a shift of 3 px, checked below)
/// scores several times more.
const SAME_PICTURE: f64 = 2.5;

#[test]
fn png_svg_and_pdf_are_one_picture_with_one_provenance() {
    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("helix");
    figures::save(&helix(), &stem, &meta()).unwrap();
    for style in Style::ALL {
        // Every text names the font it was laid out in, not a generic family.
        let svg = std::fs::read_to_string(file(&stem, style, "svg")).unwrap();
        let families: Vec<&str> = svg
            .split("font-family=\"")
            .skip(1)
            .map(|t| &t[..t.find('"').unwrap()])
            .collect();
        assert!(
            !families.is_empty() && families.iter().all(|f| *f == figures::output::FONT_FAMILY),
            "{style:?}: {families:?}"
        );
        let ours = read_png(&file(&stem, style, "png"));
        // Resolution: pHYs says the style's dpi.
        let dpi = style.dpi();
        let per_metre = ours.per_metre.expect("PNG without a pHYs chunk");
        assert!(
            ((per_metre as f64) * 0.0254 - dpi).abs() < 0.5,
            "{style:?}: pHYs {per_metre}/m"
        );
        if style == Style::Paper {
            assert_eq!(ours.width, (figures::pen::ONE_COLUMN_IN * dpi).round() as u32);
        }
        // Provenance in all three.
        let text = |k: &str| ours.texts.iter().find(|(key, _)| key == k).map(|(_, v)| v.clone());
        assert_eq!(text("result_hashes").as_deref(), Some(HASH));
        assert_eq!(text("git_commit").as_deref(), Some("0123456789abcdef"));
        assert_eq!(text("style").as_deref(), Some(style.name()));
        for k in [
            "Title",
            "Software",
            "Creation Time",
            "git_dirty",
            "manifest_sha256",
            "figure_key",
        ] {
            assert!(text(k).is_some_and(|v| !v.is_empty()), "{style:?}: PNG lacks {k}");
        }
        let svg = std::fs::read_to_string(file(&stem, style, "svg")).unwrap();
        assert!(svg.contains(PROVENANCE_NS) && svg.contains(HASH), "SVG metadata");
        assert!(
            svg.contains("<dc:date>2026-12-17T21:40:05Z</dc:date>"),
            "SVG creation time"
        );
        let pdf = std::fs::read(file(&stem, style, "pdf")).unwrap();
        let has = |needle: &str| pdf.windows(needle.len()).any(|w| w == needle.as_bytes());
        assert!(
            has(HASH) && has("/figure_key") && has("/CreationDate") && has("/git_commit"),
            "PDF info"
        );

        // The SVG, rasterised by librsvg at our PNG's size.
        let from_svg = dir.path().join(format!("from-svg-{}.png", style.name()));
        run(Command::new("rsvg-convert")
            .args(["-w", &ours.width.to_string(), "-h", &ours.height.to_string()])
            .args(["--background-color", "white", "-o"])
            .arg(&from_svg)
            .arg(file(&stem, style, "svg")));
        let svg_px = read_png(&from_svg);
        let d = mean_diff(&ours, &svg_px, 0);
        assert!(d < SAME_PICTURE, "{style:?}: PNG vs librsvg's SVG differ by {d:.2}");
        let shifted = mean_diff(&ours, &svg_px, 3);
        assert!(
            shifted > 2.0 * d && shifted > SAME_PICTURE,
            "{style:?}: a shifted picture scores {shifted:.2}"
        );

        // The PDF, rasterised by poppler at the style's resolution.
        let prefix = dir.path().join(format!("from-pdf-{}", style.name()));
        run(Command::new("pdftoppm")
            .args(["-png", "-singlefile", "-r", &format!("{dpi}")])
            .arg(file(&stem, style, "pdf"))
            .arg(&prefix));
        let pdf_px = read_png(&prefix.with_extension("png"));
        // poppler rounds the page (244.8 pt at 300 dpi) up: one pixel more.
        assert!(
            pdf_px.width.abs_diff(ours.width) <= 1 && pdf_px.height.abs_diff(ours.height) <= 1,
            "{style:?}: PDF page {}×{} for a PNG of {}×{}",
            pdf_px.width,
            pdf_px.height,
            ours.width,
            ours.height
        );
        let pdf_px = crop(&pdf_px, ours.width, ours.height);
        let d = mean_diff(&crop(&ours, pdf_px.width, pdf_px.height), &pdf_px, 0);
        assert!(d < SAME_PICTURE, "{style:?}: PNG vs poppler's PDF differ by {d:.2}");
        eprintln!(
            "{style:?}: PNG vs SVG (librsvg) {:.2}, shifted 3 px {shifted:.2}; PNG vs PDF (poppler) {d:.2}",
            mean_diff(&ours, &svg_px, 0)
        );
    }
}

/// Every legend's box against every plotted point of its figure, as the
/// drawing reported them: the points a legend covers.
fn covered(layout: &figures::pen::Layout) -> Vec<(i32, i32)> {
    let legends: Vec<_> = layout.charts.iter().filter_map(|c| c.legend).collect();
    layout
        .charts
        .iter()
        .flat_map(|c| c.points.iter().copied())
        .filter(|p| legends.iter().any(|l| l.contains(*p)))
        .collect()
}

fn spectra() -> figures::spectra::Spectra {
    let curve = |k: usize| {
        let phi: Vec<f64> = (0..=180).map(|d| d as f64 - 90.0).collect();
        let star = -60.0 + 40.0 * k as f64;
        let sigma: Vec<f64> = phi
            .iter()
            .map(|p| 0.1 * ((p - star).to_radians()).cos() - 0.12)
            .collect();
        figures::spectra::SpectrumCurve {
            label: format!("{}: ζ = -0.01, ψ = {}°", ["A", "B", "C", "D"][k], 10 * k),
            phi_deg: phi,
            sigma,
            phi_star_deg: star,
            peak_phi_deg: star,
            peak_sigma: -0.02,
        }
    };
    figures::spectra::Spectra {
        title: "spectra".into(),
        footer: "results abc".into(),
        width: 1200,
        height: 1000,
        curves: (0..4).map(curve).collect(),
    }
}

fn series() -> figures::series::TimeSeries {
    use figures::series::{Curve, Mark};
    let pts = |f: fn(f64) -> f64| (0..400).map(|k| (k as f64 * 250.0, f(k as f64 / 40.0))).collect();
    figures::series::TimeSeries {
        title: "orientation".into(),
        x_label: "t".into(),
        y_label: "angle (deg)".into(),
        notes: vec![],
        width: 1400,
        height: 600,
        curves: vec![
            // Both curves reach the top of the range, where an in-chart
            // legend would sit.
            Curve {
                label: "⟨ψ⟩ nematic".into(),
                points: pts(|x| 89.0 * x.sin()),
                mark: Mark::Circles,
                colour: None,
            },
            Curve {
                label: "⟨φ⟩ deformation".into(),
                points: pts(|x| 89.0 * x.cos()),
                mark: Mark::Triangles,
                colour: None,
            },
        ],
        y_range: Some((-90.0, 90.0, vec![-90.0, -45.0, 0.0, 45.0, 90.0])),
    }
}

fn polar_map() -> figures::polar_map::PolarMap {
    use figures::polar_map::{LabelledPoint, SimulationMarker};
    let n_psi = 72;
    let n_z = 20;
    let psi: Vec<f64> = (0..n_psi)
        .map(|i| (i as f64 + 0.5) * 2.0 * std::f64::consts::PI / n_psi as f64)
        .collect();
    let zeta: Vec<f64> = (0..n_z).map(|j| (j as f64 + 0.5) * 0.025 / n_z as f64).collect();
    let onset: Vec<f64> = psi.iter().map(|p| 0.012 * (2.0 * p).cos().max(0.0)).collect();
    let unstable = psi
        .iter()
        .zip(&onset)
        .flat_map(|(_, o)| zeta.iter().map(move |z| z > o))
        .collect();
    figures::polar_map::PolarMap {
        title: "stability".into(),
        notes: vec!["h′ = 1.2e-5".into()],
        width: 1400,
        height: 1000,
        psi: psi.clone(),
        zeta_abs: zeta,
        unstable,
        onset_numeric: onset.clone(),
        onset_closed_form: onset.iter().map(|&o| Some(o)).collect(),
        closed_form_label: "eq. (15): ζ_{c} = 4√h′ cos 2ψ".into(),
        points: vec![LabelledPoint {
            label: "A".into(),
            zeta_abs: 0.013,
            psi: 0.17,
        }],
        // Markers everywhere, the outer corners included.
        simulations: (0..24)
            .map(|k| SimulationMarker {
                zeta_abs: 0.024,
                psi: k as f64 * std::f64::consts::PI / 12.0,
                unstable: k % 2 == 0,
            })
            .collect(),
        runs_boundary: None,
        footer: vec![],
        stable_color: figures::style::STABLE,
        unstable_color: figures::style::UNSTABLE,
    }
}

fn state_diagram() -> figures::state_diagram::StateDiagram {
    let categories = [
        ("stable", "s"),
        ("stationary stripes", "St"),
        ("stationary diamonds", "D"),
        ("not settled by T", "?"),
    ]
    .iter()
    .map(|(n, m)| figures::state_diagram::StateCategory {
        name: n.to_string(),
        mark: m.to_string(),
        colour: [0x56, 0xb4, 0xe9],
    })
    .collect();
    figures::state_diagram::StateDiagram {
        title: "states".into(),
        x_label: "λ / E".into(),
        y_label: "ζ / E".into(),
        notes: vec![],
        width: 1500,
        height: 1100,
        cells: (0..6)
            .map(|k| figures::state_diagram::StateCell {
                x: -0.05 + 0.02 * (k % 3) as f64,
                y: -0.01 - 0.02 * (k / 3) as f64,
                counts: vec![k % 2, 1, 0, k % 3],
                name: None,
            })
            .collect(),
        categories,
    }
}

/// No legend box overlaps a plotted point of its chart —
/// checked on the layout the drawings report, for every figure with a
/// legend, in both styles.
#[test]
fn no_legend_covers_a_plotted_point() {
    let m = meta();
    for style in Style::ALL {
        let layouts = [
            (
                "spectra",
                figures::output::render(&spectra(), &m, style).unwrap().layout,
            ),
            ("series", figures::output::render(&series(), &m, style).unwrap().layout),
            (
                "polar map",
                figures::output::render(&polar_map(), &m, style).unwrap().layout,
            ),
            (
                "state diagram",
                figures::output::render(&state_diagram(), &m, style).unwrap().layout,
            ),
        ];
        for (name, layout) in layouts {
            let points: usize = layout.charts.iter().map(|c| c.points.len()).sum();
            assert!(points > 0, "{name}: no points reported");
            if style == Style::Paper || name != "polar map" {
                assert!(
                    layout.charts.iter().any(|c| c.legend.is_some()),
                    "{name} {style:?}: no legend reported"
                );
            }
            let hit = covered(&layout);
            assert!(
                hit.is_empty(),
                "{name} {style:?}: the legend covers {} points, e.g. {:?}",
                hit.len(),
                hit[0]
            );
        }
    }
}

/// The check itself finds a legend put on the data.
#[test]
fn a_legend_on_the_data_is_found() {
    use figures::pen::{ChartLayout, Layout, Rect};
    let layout = Layout {
        rasters: vec![],
        charts: vec![ChartLayout {
            legend: Some(Rect {
                x0: 10,
                y0: 10,
                x1: 50,
                y1: 30,
            }),
            points: vec![(5, 5), (20, 20), (60, 20)],
        }],
    };
    assert_eq!(covered(&layout), vec![(20, 20)]);
}
