//! A throwaway drawing, as a contributor adding a figure kind writes one
//! (docs/architecture.md, "Extending"): implement `figures::Drawing` and `figures::save`
//! gives the PNG, SVG and PDF of both styles with the provenance every
//! figure carries.

use figures::{save, Drawing, FigureMeta};
use plotters::coord::Shift;
use plotters::prelude::*;

/// A decaying sine, drawn with plain plotters.
struct Decay;

impl Drawing for Decay {
    fn size(&self) -> (u32, u32) {
        (640, 400)
    }

    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>, _pen: &figures::Pen) -> Result<(), String> {
        let e = |e: &dyn std::fmt::Display| e.to_string();
        area.fill(&WHITE).map_err(|x| e(&x))?;
        let mut chart = ChartBuilder::on(area)
            .margin(20)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..10.0, -1.0..1.0)
            .map_err(|x| e(&x))?;
        chart
            .configure_mesh()
            .x_desc("t")
            .y_desc("w")
            .draw()
            .map_err(|x| e(&x))?;
        let curve = (0..200).map(|k| {
            let t = k as f64 * 0.05;
            (t, (-0.3 * t).exp() * (3.0 * t).sin())
        });
        chart.draw_series(LineSeries::new(curve, &BLUE)).map_err(|x| e(&x))?;
        Ok(())
    }
}

#[test]
fn a_new_drawing_is_saved_as_png_and_svg_with_its_provenance() {
    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("sub/decay");
    let meta = FigureMeta {
        experiment_id: "decay".into(),
        title: "A decaying mode".into(),
        profile: "quick".into(),
        hashes: vec!["ab".repeat(32)],
        software: "test".into(),
        figure_key: "key-0123456789".into(),
        ..FigureMeta::default()
    };
    let (png, svg) = save(&Decay, &stem, &meta).unwrap();
    let png_bytes = std::fs::read(&png).unwrap();
    assert_eq!(&png_bytes[1..4], b"PNG");
    let decoder = png::Decoder::new(std::io::Cursor::new(&png_bytes));
    let info = decoder.read_info().unwrap();
    // The paper style (the path `save` returns): one column, 300 dpi.
    assert_eq!((info.info().width, info.info().height), (1020, 816));
    let annotated = figures::output::file(&stem, figures::Style::Annotated, "png");
    let info = png::Decoder::new(std::io::Cursor::new(std::fs::read(annotated).unwrap()))
        .read_info()
        .unwrap();
    assert_eq!((info.info().width, info.info().height), (640, 400));
    let svg_text = std::fs::read_to_string(&svg).unwrap();
    assert!(svg_text.contains("A decaying mode") && svg_text.contains(&"ab".repeat(32)));
    assert!(figures::output::up_to_date(&stem, "key-0123456789"));
    assert!(!figures::output::up_to_date(&stem, "another-key"));
}
