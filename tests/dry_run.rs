//! The dry run tells the truth: on a fresh cache,
//! `status <targets>` and `reproduce-figure -n <targets>` list exactly the
//! runs that `reproduce-figure <targets>` then computes — the experiments a
//! figure draws from included, a hash shared by two experiments once — for
//! one target, several, a glob and `all`. `regression-check` repeats the
//! check on every experiment of the real catalog (see `dry_run_matches` in
//! `xtask/src/cli.rs`).

use std::collections::BTreeSet;
use workspace_tests::{scratch, Scratch};

fn sim(id: &str, sweep: &str) -> String {
    format!(
        "[experiment]\nid = \"{id}\"\n\n[model]\nzeta = -0.04\nlambda = 0.01\n\n[grid]\nnz = 16\nns = 32\nlz = 32.0\n\n\
         [time]\nscheme = \"fd2-rkc2\"\ndt = 0.1\ntolerance = 1e-5\nt_end = 200.0\nsave_every = 100.0\nseries_every = 20.0\n\n\
         [initial]\ndirector_deg = 45.0\nnoise = {{ fields = [\"w\"], amplitude = 1e-2, seed = 1 }}\n{sweep}\n"
    )
}

const MAP: &str = "[experiment]\nid = \"map\"\n\n[initial]\nq0 = 0.5\n\n[linear]\ntask = \"stability-map\"\n\
                   activity = \"contractile\"\nh_prime = 1.2e-5\nzeta_count = 6\npsi_count = 12\n\n\
                   [figure]\nkind = \"polar-stability-map\"\nsimulations = \"marks\"\n";

/// A catalog with a dependency (`map` draws `marks`) and a shared hash
/// (`one` is the λ = 0.01 point of `diagram`).
fn catalog() -> Scratch {
    let s = scratch![];
    std::fs::write(s.manifest("map.toml"), MAP).unwrap();
    std::fs::write(
        s.manifest("marks.toml"),
        sim("marks", "[sweep]\nzeta = [-0.002, -0.03]\n")
            .replace("lambda = 0.01", "lambda = 0.0\npressure = \"balanced\""),
    )
    .unwrap();
    std::fs::write(s.manifest("one.toml"), sim("one", "")).unwrap();
    std::fs::write(
        s.manifest("diagram.toml"),
        sim("diagram", "[sweep]\nlambda = [-0.01, 0.01]\n"),
    )
    .unwrap();
    s
}

fn status(s: &Scratch, args: &[&str]) -> serde_json::Value {
    let mut a = vec!["status", "--json"];
    a.extend_from_slice(args);
    serde_json::from_str(&s.cli(&a).ok().stdout).unwrap()
}

fn listed(v: &serde_json::Value) -> BTreeSet<String> {
    let runs = v["runs_to_compute"].as_array().unwrap_or_else(|| panic!("{v}"));
    let set: BTreeSet<String> = runs.iter().map(|r| r.as_str().unwrap().to_string()).collect();
    assert_eq!(set.len(), runs.len(), "a hash listed twice: {v}");
    assert_eq!(v["to_compute"].as_u64(), Some(runs.len() as u64), "{v}");
    set
}

/// The committed results in the cache.
fn committed(s: &Scratch) -> BTreeSet<String> {
    let Ok(dir) = std::fs::read_dir(s.path("cache/runs")) else {
        return BTreeSet::new();
    };
    dir.filter_map(|e| {
        let name = e.ok()?.file_name().into_string().ok()?;
        let hash = name.strip_suffix(".h5")?;
        (hash.len() == 64 && hash.chars().all(|c| c.is_ascii_hexdigit())).then(|| hash.to_string())
    })
    .collect()
}

#[test]
fn on_a_fresh_cache_the_dry_run_lists_what_the_real_run_computes() {
    for targets in [
        &["map"][..],
        &["one", "diagram"],
        &["m*"],
        &["all"],
        &["diagram", "one", "diagram"],
    ] {
        let s = catalog();
        let dry = status(&s, targets);
        let before = listed(&dry);
        // Each run once (schema 2): its state and path are not repeated
        // under the experiments that share it.
        let points = dry["points"].as_array().unwrap();
        let hashes: BTreeSet<&str> = points.iter().map(|p| p["hash"].as_str().unwrap()).collect();
        assert_eq!(hashes.len(), points.len(), "{targets:?}: a run listed twice: {dry}");
        let text = dry.to_string();
        assert_eq!(text.matches("\"path\"").count(), points.len(), "{targets:?}: {dry}");
        for e in dry["experiments"].as_array().unwrap() {
            for p in e["points"].as_array().unwrap() {
                assert!(hashes.contains(p["hash"].as_str().unwrap()), "{p}");
            }
        }
        assert!(!s.path("cache").exists(), "{targets:?}: the dry run wrote a cache");
        // `reproduce-figure -n` prints what `status` prints.
        let mut n = vec!["reproduce-figure", "-n"];
        n.extend_from_slice(targets);
        let mut st = vec!["status"];
        st.extend_from_slice(targets);
        assert_eq!(s.cli(&n).ok().stdout, s.cli(&st).ok().stdout, "{targets:?}");
        let mut real = vec!["reproduce-figure"];
        real.extend_from_slice(targets);
        s.cli(&real).ok();
        assert_eq!(committed(&s), before, "{targets:?}: listed ≠ computed");
        assert_eq!(status(&s, targets)["to_compute"], 0, "{targets:?}");
    }
}

#[test]
fn dependencies_and_shared_hashes_are_counted_once_and_partial_caches_are_honest() {
    let s = catalog();
    // map: its own map and the two runs its markers come from.
    let map = status(&s, &["map"]);
    assert_eq!(listed(&map).len(), 3, "{map}");
    let ids: Vec<(&str, Option<&str>)> = map["experiments"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| (e["id"].as_str().unwrap(), e["needed_by"].as_str()))
        .collect();
    assert_eq!(ids, [("map", None), ("marks", Some("map"))]);
    // one + diagram: three points, two distinct hashes.
    let both = status(&s, &["one", "diagram"]);
    assert_eq!(listed(&both).len(), 2, "{both}");
    s.cli(&["reproduce-figure", "one"]).ok();
    let after = status(&s, &["diagram"]);
    assert_eq!(listed(&after).len(), 1, "{after}");
    assert_eq!(after["cached"], 1, "{after}");
    // With --force everything would be recomputed, and the dry run says so.
    let forced = s.cli(&["reproduce-figure", "-n", "--force", "diagram"]).ok().stdout;
    assert!(forced.contains("to compute: 2 run(s)"), "{forced}");
    // A target that names nothing is an error, not "nothing to do".
    let r = s.cli(&["status", "x*"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("no experiment id matches \"x*\""), "{}", r.stderr);
}

#[test]
fn the_estimate_comes_from_runs_on_the_same_grid() {
    let s = catalog();
    s.cli(&["reproduce-figure", "one"]).ok();
    // diagram's missing point has one's grid: same grid, another experiment.
    let v = status(&s, &["diagram"]);
    assert_eq!(v["estimate_basis"], "same_grid", "{v}");
    assert!(v["estimated_seconds"].as_f64().is_some_and(|x| x > 0.0), "{v}");
    // marks runs on the same grid too, but a 32 × 64 grid was never measured.
    std::fs::write(
        s.manifest("big.toml"),
        sim("big", "").replace("nz = 16\nns = 32", "nz = 32\nns = 64"),
    )
    .unwrap();
    let v = status(&s, &["big"]);
    assert_eq!(v["estimate_basis"], "other_grids", "{v}");
    let text = s.cli(&["status", "big"]).ok().stdout;
    assert!(text.contains("on other grid sizes"), "{text}");
}
