//! The nonlinear panels end to end on tiny runs: every new figure kind is
//! drawn as PNG and SVG from its manifest; a sweep of small runs computed
//! side by side equals the same sweep computed one run at a time, bit for
//! bit; markers on a map come from a referenced experiment, and a missing
//! reference is a clear error; `status` estimates the cost of what is
//! missing from measured speed. Every figure kind in both styles has no
//! ink in its outer frame, no text under 7 pt and no two texts overlapping.

use std::path::{Path, PathBuf};
use store::ResultReader;
use workspace_tests::scratch;

fn sim(id: &str, figure: &str, sweep: &str) -> String {
    format!(
        "[experiment]\nid = \"{id}\"\n\n[model]\nzeta = -0.04\nlambda = 0.01\n\n[grid]\nnz = 16\nns = 32\nlz = 32.0\n\n\
         [time]\nscheme = \"fd2-rkc2\"\ndt = 0.1\ntolerance = 1e-5\nt_end = 400.0\nsave_every = 200.0\nseries_every = 20.0\n\n\
         [initial]\ndirector_deg = 45.0\nnoise = {{ fields = [\"w\"], amplitude = 1e-2, seed = 1 }}\n{sweep}\n{figure}"
    )
}

fn figure_files(dir: &Path, id: &str) -> (PathBuf, PathBuf) {
    (dir.join(format!("{id}.png")), dir.join(format!("{id}.svg")))
}

/// Pixels of ink in a PNG's outer frame, `width` pixels wide: a figure
/// whose text or marks reach the canvas's edge is clipped there.
fn ink_in_frame(png: &Path, width: usize) -> usize {
    let mut r = png::Decoder::new(std::fs::File::open(png).unwrap())
        .read_info()
        .unwrap();
    let mut buf = vec![0; r.output_buffer_size()];
    let info = r.next_frame(&mut buf).unwrap();
    let (w, h, ch) = (info.width as usize, info.height as usize, info.color_type.samples());
    let mut ink = 0;
    for y in 0..h {
        for x in 0..w {
            let edge = x < width || y < width || x >= w - width || y >= h - width;
            let p = &buf[(y * w + x) * ch..(y * w + x) * ch + 3];
            if edge && p.iter().any(|&c| c < 235) {
                ink += 1;
            }
        }
    }
    ink
}

/// Every text of both styles' SVG at 7 pt or more at print size (the
/// paper style's is its size in inches, the annotated style's 150 dpi), and
/// no two texts' boxes overlapping: a referee's two first checks of a
/// figure, read from the text as usvg sets it for the PNG and the PDF.
fn assert_text_readable(svg: &Path) {
    let text = std::fs::read_to_string(svg).unwrap();
    let set = figures::output::set_text(&text).unwrap();
    assert!(set.len() >= 3, "{}: {} texts", svg.display(), set.len());
    for t in &set {
        assert!(
            t.points >= 7.0 - 1e-6,
            "{}: {:?} is set at {:.2} pt (under 7 pt at print size)",
            svg.display(),
            t.text,
            t.points
        );
        // Subscripts are set at 75 % (`output::subscripts`); 5 pt is the floor journals
        // give for them.
        assert!(
            t.smallest_points >= 5.0 - 1e-6,
            "{}: a subscript of {:?} is set at {:.2} pt",
            svg.display(),
            t.text,
            t.smallest_points
        );
    }
    // A pixel of slack: usvg's boxes are the lines' full ascent–descent, so
    // two lines of a note set at their line spacing may touch.
    for (i, a) in set.iter().enumerate() {
        for b in &set[i + 1..] {
            let ox = a.rect[2].min(b.rect[2]) - a.rect[0].max(b.rect[0]);
            let oy = a.rect[3].min(b.rect[3]) - a.rect[1].max(b.rect[1]);
            assert!(
                ox <= 1.0 || oy <= 1.0,
                "{}: {:?} and {:?} overlap ({ox:.1} × {oy:.1} px)",
                svg.display(),
                a.text,
                b.text
            );
        }
    }
}

fn assert_drawn(dir: &Path, id: &str, title: &str) {
    let (png, svg) = figure_files(dir, id);
    for style_svg in [svg.clone(), svg.with_extension("annotated.svg")] {
        assert_text_readable(&style_svg);
    }
    for style_png in [png.clone(), png.with_extension("annotated.png")] {
        let ink = ink_in_frame(&style_png, 3);
        assert_eq!(
            ink,
            0,
            "{}: {ink} pixels of ink in the outer 3-pixel frame (clipped)",
            style_png.display()
        );
    }
    let png = std::fs::read(&png).unwrap_or_else(|e| panic!("{}: {e}", png.display()));
    assert_eq!(&png[1..4], b"PNG", "{id}");
    let svg = std::fs::read_to_string(&svg).unwrap();
    assert!(
        svg.contains("<svg") && svg.contains(title),
        "{id}: the SVG lacks its title {title:?}"
    );
    // Negative numbers are typeset with a minus sign, not a
    // hyphen: no text node starts with `-` and a digit.
    let hyphen = svg
        .split('>')
        .map(|piece| piece.split('<').next().unwrap_or("").trim())
        .find(|text| text.starts_with('-') && text[1..].starts_with(|c: char| c.is_ascii_digit()));
    assert!(hyphen.is_none(), "{id}: a hyphen for a minus in {hyphen:?}");
    // … nor one after "= " (legends, notes: "ζ = -0.0075").
    assert!(
        !svg.contains("= -0") && !svg.contains("= -1"),
        "{id}: a hyphen for a minus after '= '"
    );
}

#[test]
fn every_new_figure_kind_is_drawn_from_its_manifest() {
    let s = scratch!["fig1f-spectra.toml"];
    for (id, kind) in [
        ("surface", "surface-render"),
        ("series", "orientation-series"),
        ("kymo", "kymograph"),
    ] {
        std::fs::write(
            s.manifest(&format!("{id}.toml")),
            sim(id, &format!("[figure]\nkind = \"{kind}\"\ntitle = \"T-{id}\"\n"), ""),
        )
        .unwrap();
    }
    std::fs::write(
        s.manifest("diagram.toml"),
        sim(
            "diagram",
            "[figure]\nkind = \"state-diagram\"\ntitle = \"T-diagram\"\nmarkers = [{ label = \"N\", lambda = 0.01, zeta = -0.04 }]\n",
            "[sweep]\nlambda = [-0.01, 0.01]\n",
        ),
    )
    .unwrap();
    std::fs::write(
        s.manifest("mode.toml"),
        "[experiment]\nid = \"mode\"\n\n[model]\nzeta = -0.04\n\n[initial]\ndirector_deg = -45.0\nq0 = 0.5\n\n\
         [linear]\ntask = \"mode\"\nh_prime = 1.2e-5\nalpha_prime = 3.0\nn = 3\n\n[figure]\nkind = \"mode-render\"\ntitle = \"T-mode\"\n",
    )
    .unwrap();
    s.cli(&["reproduce-figure", "all"]).ok();
    for id in ["surface", "series", "kymo", "diagram", "mode"] {
        assert_drawn(&s.path("figures"), id, &format!("T-{id}"));
    }
    assert_drawn(&s.path("figures"), "fig1f", "growth-rate spectra");
}

/// Every dataset of a run file's series and lines, as bits.
fn series_bits(p: &Path) -> Vec<u64> {
    let r = ResultReader::open(p).unwrap();
    let mut out = vec![];
    for n in [
        "series/w_rms",
        "series/psi_mean",
        "series/phi_w",
        "lines/q2_s0",
        "fields/w",
    ] {
        out.extend(r.array(n).unwrap().1.iter().map(|x| x.to_bits()));
    }
    out
}

#[test]
fn a_sweep_side_by_side_equals_the_sweep_one_run_at_a_time() {
    let text = sim("sweep", "", "[sweep]\nlambda = [-0.05, -0.01, 0.01, 0.03]\n");
    let mut results = vec![];
    for threads in ["1", "2"] {
        let s = scratch![];
        let m = s.manifest("sweep.toml");
        std::fs::write(&m, &text).unwrap();
        let out = s
            .cli(&["--threads", threads, "run", m.to_str().unwrap(), "--json"])
            .ok();
        let v: serde_json::Value = serde_json::from_str(&out.stdout).unwrap();
        let bits: Vec<Vec<u64>> = v["runs"]
            .as_array()
            .unwrap()
            .iter()
            .map(|o| {
                assert_eq!(o["status"], "computed");
                series_bits(Path::new(o["path"].as_str().unwrap()))
            })
            .collect();
        assert_eq!(
            v["runs"][0]["label"], "lambda=-0.05",
            "unlabelled sweep points are named by their values"
        );
        // The measured speed is recorded, and status turns it into an estimate.
        s.cli(&["run", m.to_str().unwrap()]).ok();
        let ledger = std::fs::read_to_string(s.path("cache/speed.jsonl")).unwrap();
        assert_eq!(ledger.lines().count(), 4, "{ledger}");
        results.push(bits);
    }
    assert_eq!(results[0], results[1], "side-by-side runs changed the numbers");
}

#[test]
fn status_estimates_the_cost_of_missing_runs_from_measured_speed() {
    let s = scratch![];
    std::fs::write(s.manifest("one.toml"), sim("one", "", "")).unwrap();
    let r = s.cli(&["status", "one"]).ok();
    assert!(
        r.stdout
            .contains("estimated cost of what is missing: unknown: no adaptive fd2-rkc2 run measured"),
        "{}",
        r.stdout
    );
    s.cli(&["reproduce-figure", "one"]).ok();
    // Nothing missing is said as such, not as "0 s".
    let r = s.cli(&["status", "one"]).ok();
    assert!(
        r.stdout
            .contains("estimated cost of what is missing: none: nothing to compute"),
        "{}",
        r.stdout
    );
    // Another run of the same scheme, twice as long: estimated from the first.
    std::fs::write(
        s.manifest("two.toml"),
        sim("two", "", "").replace("t_end = 400.0", "t_end = 800.0"),
    )
    .unwrap();
    let r = s.cli(&["status", "two", "--json"]).ok();
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let est = v["estimated_seconds"].as_f64().unwrap_or_else(|| panic!("{v}"));
    let ledger = std::fs::read_to_string(s.path("cache/speed.jsonl")).unwrap();
    let measured: serde_json::Value = serde_json::from_str(ledger.lines().next().unwrap()).unwrap();
    // Core-seconds per point and time unit, times twice the time, over the cores.
    let expected = 2.0 * measured["wall_s"].as_f64().unwrap() * measured["threads"].as_f64().unwrap();
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get()) as f64;
    assert!(
        (est - expected / threads).abs() <= 1e-9 * expected,
        "{est} vs {expected}/{threads}"
    );
}

#[test]
fn map_markers_come_from_a_referenced_experiment_and_a_bad_reference_is_an_error() {
    let s = scratch![];
    let map = |sims: &str| {
        format!(
            "[experiment]\nid = \"map\"\n\n[initial]\nq0 = 0.5\n\n[linear]\ntask = \"stability-map\"\nactivity = \"contractile\"\n\
             h_prime = 1.2e-5\nzeta_count = 10\npsi_count = 36\n\n[figure]\nkind = \"polar-stability-map\"\nsimulations = \"{sims}\"\n"
        )
    };
    std::fs::write(s.manifest("map.toml"), map("nowhere")).unwrap();
    let r = s.cli(&["reproduce-figure", "map"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains("map.toml") && r.stderr.contains("figure.simulations") && r.stderr.contains("nowhere"),
        "{}",
        r.stderr
    );
    std::fs::write(s.manifest("map.toml"), map("marks")).unwrap();
    std::fs::write(
        s.manifest("marks.toml"),
        sim("marks", "", "[sweep]\nzeta = [-0.002, -0.03]\n")
            .replace("lambda = 0.01", "lambda = 0.0\npressure = \"balanced\""),
    )
    .unwrap();
    s.cli(&["reproduce-figure", "map"]).ok();
    let svg = std::fs::read_to_string(s.path("figures/map.annotated.svg")).unwrap();
    assert!(
        svg.contains("Simulation markers (marks)"),
        "the markers' note is missing"
    );
}

/// The state diagram's axes are λ/E and ζ/E: with
/// E = 2 the runs at λ = ±0.02, ζ = −0.08 are the cells at ±0.01, −0.04,
/// where the named point (given in the axes' units) finds them. Plotting
/// raw λ, ζ would leave the marker with "no run at".
#[test]
fn the_state_diagram_plots_parameters_over_e() {
    let s = scratch![];
    let text = sim(
        "stiff",
        "[figure]\nkind = \"state-diagram\"\ntitle = \"T-stiff\"\nmarkers = [{ label = \"N\", lambda = 0.01, zeta = -0.04 }]\n",
        "[sweep]\nlambda = [-0.02, 0.02]\n",
    )
    .replace("[model]\nzeta = -0.04\nlambda = 0.01\n", "[model]\nE = 2.0\nzeta = -0.08\nlambda = 0.02\n");
    assert!(text.contains("E = 2.0"), "{text}");
    std::fs::write(s.manifest("stiff.toml"), text).unwrap();
    s.cli(&["reproduce-figure", "stiff"]).ok();
    let svg = std::fs::read_to_string(s.path("figures/stiff.annotated.svg")).unwrap();
    assert!(svg.contains("N (λ = "), "the named point's comparison is missing");
    assert!(
        !svg.contains("no run at"),
        "the named point found no cell: axes not over E"
    );
}
