//! The gallery in a real browser: Debian's Chromium,
//! headless, loads `figures/index.html` from disk; the page's own check
//! (recorded on its root element once every image and video has loaded or
//! failed) must report every figure and movie decoded and no script error,
//! and a screenshot is saved. A broken or missing figure makes it fail.
//! Chromium comes with `make test` (`make deps-test`).

use std::path::{Path, PathBuf};
use std::process::Command;
use workspace_tests::{scratch, Scratch};

const SPECTRA: &str = "fig1f-spectra.toml";

const TINY: &str = r#"[experiment]
id = "tiny"
title = "A tiny run"

[model]
zeta = -0.04
lambda = 0.01

[grid]
nz = 32
ns = 64
lz = 32.0

[time]
scheme = "fd2-rkc2"
dt = 0.1
tolerance = 1e-5
t_end = 400.0
save_every = 20.0
series_every = 10.0

[initial]
director_deg = 45.0
noise = { fields = ["w"], amplitude = 1e-2, seed = 1 }

[figure]
kind = "orientation-series"
"#;

fn chromium() -> PathBuf {
    let p = PathBuf::from("/usr/bin/chromium");
    assert!(
        p.is_file(),
        "the gallery test needs Debian's chromium: `make deps-test` installs it (apt-get install chromium)"
    );
    p
}

fn headless(page: &Path, extra: &[&str]) -> std::process::Output {
    let profile = tempfile::tempdir().unwrap();
    Command::new(chromium())
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--allow-file-access-from-files",
            "--virtual-time-budget=20000",
        ])
        .arg(format!("--user-data-dir={}", profile.path().display()))
        .args(extra)
        .arg(format!("file://{}", page.display()))
        .output()
        .expect("run chromium")
}

/// The page's self-check: `{images, videos, broken, errors}`.
fn check(page: &Path) -> serde_json::Value {
    let out = headless(page, &["--dump-dom"]);
    let dom = String::from_utf8_lossy(&out.stdout);
    let start = dom.find("data-check=\"").unwrap_or_else(|| {
        panic!(
            "the page never finished its check:\n{dom}\n{}",
            String::from_utf8_lossy(&out.stderr)
        )
    }) + "data-check=\"".len();
    let end = start + dom[start..].find('"').unwrap();
    let json = dom[start..end].replace("&quot;", "\"").replace("&amp;", "&");
    serde_json::from_str(&json).unwrap_or_else(|e| panic!("{e}: {json}"))
}

fn gallery() -> (Scratch, PathBuf) {
    let s = scratch![SPECTRA];
    std::fs::write(s.manifest("tiny.toml"), TINY).unwrap();
    s.cli(&["reproduce-figure", "all"]).ok();
    s.cli(&["movie", "tiny"]).ok();
    let page = PathBuf::from(s.cli(&["report"]).ok().stdout.trim());
    assert_eq!(page, s.path("figures/index.html"));
    (s, page)
}

#[test]
fn the_gallery_loads_every_figure_and_movie_in_a_browser() {
    let (s, page) = gallery();
    let html = std::fs::read_to_string(&page).unwrap();
    for want in [
        "Growth-rate spectra σ(k*, φ)", // the paper's caption of 1f
        "fig1f-spectra.toml",           // the manifest, linked
        ".h5</a>",
        ".xmf</a>",
        "regression: ",
        "tiny.mp4",
    ] {
        assert!(html.contains(want), "{want} missing from the page");
    }
    assert!(
        !html.contains("http://") && !html.contains("https://"),
        "no network assets"
    );

    let c = check(&page);
    assert_eq!(c["images"], 2, "{c}");
    assert_eq!(c["videos"], 1, "{c}");
    assert_eq!(c["broken"], serde_json::json!([]), "{c}");
    assert_eq!(c["errors"], serde_json::json!([]), "{c}");

    let shot = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("gallery.png");
    let _ = std::fs::remove_file(&shot);
    let out = headless(
        &page,
        &[&format!("--screenshot={}", shot.display()), "--window-size=1280,2400"],
    );
    assert!(
        shot.is_file(),
        "no screenshot: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bytes = std::fs::read(&shot).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    eprintln!("gallery screenshot: {}", shot.display());

    // It can fail: a damaged figure is reported broken, a missing one is
    // missing from the page.
    std::fs::write(s.path("figures/tiny.png"), b"not a png").unwrap();
    let c = check(&page);
    assert_eq!(c["broken"], serde_json::json!(["tiny.png"]), "{c}");
    std::fs::remove_file(s.path("figures/fig1f.png")).unwrap();
    s.cli(&["report"]).ok();
    let c = check(&page);
    assert_eq!(c["images"], 1, "{c}");
    assert!(std::fs::read_to_string(&page).unwrap().contains("Figure not drawn"));
}
