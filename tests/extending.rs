//! docs/architecture.md, "Extending", checked by doing it: a throwaway figure kind's panel
//! drawn from stored results through `render::draw_with`, and a throwaway
//! analysis of a stored run guarded by the regression check. (The scheme
//! and the executor have theirs in `crates/solver/tests/physics.rs` and
//! `tests/pipeline.rs`.)

use ::pipeline::context::Context;
use ::pipeline::observables::Observable;
use ::pipeline::render::{draw_with, Drawn};
use ::pipeline::resolved::resolve;
use plotters::coord::Shift;
use plotters::prelude::*;

fn context(dir: &std::path::Path, experiments: std::path::PathBuf) -> Context {
    Context {
        experiments,
        cache: dir.join("cache"),
        figures: dir.join("figures"),
        ..Context::in_workspace(&workspace_tests::repo())
    }
}

/// The throwaway panel: the peak growth rate of every spectrum, by point.
struct PeakGrowth {
    peaks: Vec<f64>,
}

impl figures::Drawing for PeakGrowth {
    fn size(&self) -> (u32, u32) {
        (640, 400)
    }

    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>, _pen: &figures::Pen) -> Result<(), String> {
        let e = |e: &dyn std::fmt::Display| e.to_string();
        area.fill(&WHITE).map_err(|x| e(&x))?;
        let top = self.peaks.iter().cloned().fold(0.0, f64::max) * 1.1;
        let mut chart = ChartBuilder::on(area)
            .margin(20)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(-0.5..self.peaks.len() as f64 - 0.5, 0.0..top)
            .map_err(|x| e(&x))?;
        chart
            .configure_mesh()
            .x_desc("point")
            .y_desc("peak σ R²/(E h)")
            .draw()
            .map_err(|x| e(&x))?;
        let dots = self
            .peaks
            .iter()
            .enumerate()
            .map(|(k, &p)| Circle::new((k as f64, p), 5, BLUE.filled()));
        chart.draw_series(dots).map_err(|x| e(&x))?;
        Ok(())
    }
}

/// A new figure kind brings its panel only: `draw_with` gives it the
/// stored results, and saves PNG and SVG with the provenance (title,
/// every result hash) and the up-to-date key every figure carries.
#[test]
fn a_new_figure_kind_is_drawn_from_stored_results() {
    let dir = tempfile::tempdir().unwrap();
    let ctx = context(dir.path(), workspace_tests::repo().join("experiments"));
    let store = store::Store::open(&ctx.cache).unwrap();
    let m = spec::load_manifest(&ctx.experiments.join("fig1f-spectra.toml")).unwrap();
    let r = resolve(&m, "quick").unwrap();
    ::pipeline::ensure::ensure(&ctx, &store, &r, false).unwrap();
    let mut seen = 0;
    let drawn = draw_with(&ctx, &store, &r, &[], false, |p| {
        let peaks =
            p.r.points
                .iter()
                .map(|q| {
                    Ok(results::linear::Spectrum::read(&p.store.open_result(&q.hash)?)?
                        .attrs
                        .peak_sigma)
                })
                .collect::<anyhow::Result<Vec<f64>>>()?;
        seen = peaks.len();
        Ok(PeakGrowth { peaks })
    })
    .unwrap();
    assert_eq!(seen, r.points.len(), "the panel saw every result");
    let Drawn::Drawn(png, svg) = drawn else {
        panic!("a fresh figures directory has nothing up to date")
    };
    assert_eq!(png, ctx.figure_stem("fig1f", "quick").with_extension("png"));
    let bytes = std::fs::read(&png).unwrap();
    let info = png::Decoder::new(std::io::Cursor::new(&bytes)).read_info().unwrap();
    // The paper style (the path `save` returns): one column, 300 dpi.
    assert_eq!((info.info().width, info.info().height), (1020, 816));
    let stem = ctx.figure_stem("fig1f", "quick");
    let annotated = figures::output::file(&stem, figures::Style::Annotated, "png");
    let info = png::Decoder::new(std::io::Cursor::new(std::fs::read(annotated).unwrap()))
        .read_info()
        .unwrap();
    assert_eq!((info.info().width, info.info().height), (640, 400));
    let text = std::fs::read_to_string(&svg).unwrap();
    for h in r.hashes() {
        assert!(text.contains(h.as_str()), "the SVG's provenance names result {h}");
    }
    assert!(text.contains(r.experiment.title.as_deref().unwrap()));
}

const TINY: &str = r#"[experiment]
id = "tiny"

[model]
zeta = -0.04
lambda = 0.01

[grid]
nz = 16
ns = 32
lz = 32.0

[time]
scheme = "fd2-rkc2"
dt = 0.1
tolerance = 1e-5
t_end = 200.0
save_every = 100.0
series_every = 20.0

[initial]
director_deg = 45.0
noise = { fields = ["w"], amplitude = 1e-2, seed = 1 }
"#;

/// The throwaway analysis: a pure function on one frame's array.
fn peak_to_peak(frame: &[f64]) -> f64 {
    let (lo, hi) = frame.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
        (lo.min(v), hi.max(v))
    });
    hi - lo
}

/// A new analysis of a stored run becomes a regression observable with no
/// other change: blessed, it passes against a rerun of the same spec, and
/// a value off by more than its tolerance fails.
#[test]
fn a_new_analysis_is_guarded_by_the_regression_check() {
    assert_eq!(peak_to_peak(&[1.0, -2.0, 0.5]), 3.0);
    let dir = tempfile::tempdir().unwrap();
    let experiments = dir.path().join("experiments");
    std::fs::create_dir_all(&experiments).unwrap();
    std::fs::write(experiments.join("tiny.toml"), TINY).unwrap();
    let ctx = context(dir.path(), experiments.clone());
    let m = spec::load_manifest(&experiments.join("tiny.toml")).unwrap();
    let r = resolve(&m, "quick").unwrap();
    let observe = |cache: &str| -> Observable {
        let store = store::Store::open(&dir.path().join(cache)).unwrap();
        let ctx = Context {
            cache: dir.path().join(cache),
            ..ctx.clone()
        };
        ::pipeline::ensure::ensure(&ctx, &store, &r, false).unwrap();
        let res = store.open_result(&r.points[0].hash).unwrap();
        let run = results::simulation::Run::open(&res).unwrap();
        let w = run.frame(model::Field::W, -1).unwrap();
        Observable {
            name: "tiny.final.w_peak_to_peak".into(),
            value: peak_to_peak(&w),
            atol: 1e-12,
            rtol: 1e-9,
        }
    };
    let first = observe("cache-a");
    assert!(first.value > 0.0, "{first:?}");
    let header = ::pipeline::regression::Header {
        blessed_utc: store::provenance::now_utc(),
        git_commit: "test".into(),
        git_dirty: None,
        crate_version: "0".into(),
        rustc_version: "test".into(),
        host: "test".into(),
        result_hashes: r.hashes(),
    };
    let blessed = ::pipeline::regression::bless("tiny", "quick", header, std::slice::from_ref(&first), None);
    // A second, independent computation (another cache) reproduces it.
    let again = observe("cache-b");
    let rows = ::pipeline::regression::check(&blessed, std::slice::from_ref(&again));
    assert!(rows.iter().all(|r| r.pass), "{rows:?}");
    let off = Observable {
        value: again.value * (1.0 + 1e-6),
        ..again
    };
    let rows = ::pipeline::regression::check(&blessed, &[off]);
    assert!(
        rows.iter().any(|r| !r.pass),
        "a change beyond the tolerance must fail: {rows:?}"
    );
}

/// A display of its own: counts what the pipeline reports.
#[derive(Default)]
struct Counting {
    simulations: std::sync::Mutex<Vec<String>>,
    advanced: std::sync::Arc<std::sync::atomic::AtomicUsize>,
}

struct CountingRun(std::sync::Arc<std::sync::atomic::AtomicUsize>);

impl solver::Progress for CountingRun {
    fn advanced(&self, _: u64, _: f64) {
        self.0.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
    }
}
impl ::pipeline::control::SimulationProgress for CountingRun {}

impl ::pipeline::Display for Counting {
    fn simulation(&self, label: &str) -> Box<dyn ::pipeline::control::SimulationProgress> {
        self.simulations.lock().unwrap().push(label.to_string());
        Box::new(CountingRun(self.advanced.clone()))
    }
}

/// A caller steers the library through the context's `Control`: its
/// display sees the run's progress, its thread count is what the result
/// records, and its interruption flag stops a run with a checkpoint (the
/// same result, bit for bit, once resumed).
#[test]
fn a_caller_steers_the_pipeline_through_its_control() {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static STOP: AtomicUsize = AtomicUsize::new(0);
    let dir = tempfile::tempdir().unwrap();
    let experiments = dir.path().join("experiments");
    std::fs::create_dir_all(&experiments).unwrap();
    std::fs::write(experiments.join("tiny.toml"), TINY).unwrap();
    let m = spec::load_manifest(&experiments.join("tiny.toml")).unwrap();
    let r = resolve(&m, "quick").unwrap();
    let display = std::sync::Arc::new(Counting::default());
    let mut ctx = context(dir.path(), experiments);
    ctx.control = ::pipeline::Control {
        interrupt: &STOP,
        threads: 1,
        display: display.clone(),
    };
    let store = store::Store::open(&ctx.cache).unwrap();
    // Asked to stop before it starts: it stops, stores nothing, and says so.
    STOP.store(2, Ordering::SeqCst);
    let err = ::pipeline::ensure::ensure(&ctx, &store, &r, false).unwrap_err();
    assert!(
        err.chain().any(|c| matches!(
            c.downcast_ref::<solver::RunError>(),
            Some(solver::RunError::Interrupted { .. })
        )),
        "{err:#}"
    );
    assert!(!store.is_cached(&r.points[0].hash));
    STOP.store(0, Ordering::SeqCst);
    ::pipeline::ensure::ensure(&ctx, &store, &r, false).unwrap();
    assert_eq!(*display.simulations.lock().unwrap(), vec!["tiny".to_string(); 2]);
    assert!(display.advanced.load(Ordering::SeqCst) > 0, "the display saw the steps");
    let res = store.open_result(&r.points[0].hash).unwrap();
    assert_eq!(store::Provenance::read(&res).unwrap().threads, 1);
    // The same run uninterrupted, in another cache, on two threads: the same numbers.
    let other = Context {
        cache: dir.path().join("other"),
        control: ::pipeline::Control {
            threads: 2,
            ..::pipeline::Control::quiet()
        },
        ..ctx.clone()
    };
    let store2 = store::Store::open(&other.cache).unwrap();
    ::pipeline::ensure::ensure_all(&other, &store2, &[&r], false).unwrap();
    let w = |s: &store::Store| {
        let res = s.open_result(&r.points[0].hash).unwrap();
        results::simulation::Run::open(&res)
            .unwrap()
            .frame(model::Field::W, -1)
            .unwrap()
    };
    assert_eq!(w(&store), w(&store2));
    let res2 = store2.open_result(&r.points[0].hash).unwrap();
    assert_eq!(store::Provenance::read(&res2).unwrap().threads, 2);
}

/// The README's library example ("The code"), run as written there on a
/// scratch cache: it reproduces a figure and hands back what it drew.
#[test]
fn the_readmes_library_example_reproduces_a_figure() {
    let readme = std::fs::read_to_string(workspace_tests::repo().join("README.md")).unwrap();
    let call = r#"pipeline::reproduce::reproduce(&ctx, &["fig1f".into()], "quick", Default::default(), &mut |_| {})?;"#;
    assert!(readme.contains(call), "README's example is the call tested here");
    let dir = tempfile::tempdir().unwrap();
    let ctx = context(dir.path(), workspace_tests::repo().join("experiments"));
    let run = || -> anyhow::Result<::pipeline::reproduce::Reproduced> {
        let done = ::pipeline::reproduce::reproduce(&ctx, &["fig1f".into()], "quick", Default::default(), &mut |_| {})?;
        Ok(done)
    };
    let done = run().unwrap();
    assert_eq!(done.drawn, vec!["fig1f".to_string()]);
    assert!(done.failed.is_empty());
    assert!(ctx.figure_stem("fig1f", "quick").with_extension("png").is_file());
}
