//! The pipeline end to end through the CLI, as a user drives it: reproduce,
//! re-run from cache, edit display and physics, add an experiment with no
//! code, inspect, garbage-collect; and what the result files hold.

use std::path::Path;
use store::ResultReader;
use workspace_tests::scratch;

const MAP: &str = "fig1d-stability-extensile.toml";
const SPECTRA: &str = "fig1f-spectra.toml";

fn json(s: &str) -> serde_json::Value {
    serde_json::from_str(s).unwrap_or_else(|e| panic!("not JSON ({e}): {s}"))
}

fn bytes(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn contains(hay: &[u8], needle: &str) -> bool {
    hay.windows(needle.len()).any(|w| w == needle.as_bytes())
}

/// These tests are about the linear pipeline; the map's simulation markers
/// (another experiment's 15 runs) are tested in `panels.rs`.
fn without_markers(s: &workspace_tests::Scratch) {
    s.edit(MAP, "simulations = \"fig1d-markers\"", "");
}

#[test]
fn reproduce_then_cache_then_edits_then_a_new_experiment() {
    let s = scratch![MAP, SPECTRA];
    without_markers(&s);
    let r = s.cli(&["reproduce-figure", "all"]).ok();
    assert!(
        r.stdout.contains("fig1d: 1 result(s), 1 computed, 0 cached"),
        "{}",
        r.stdout
    );
    assert!(
        r.stdout.contains("fig1f: 4 result(s), 4 computed, 0 cached"),
        "{}",
        r.stdout
    );
    let status = json(&s.cli(&["status", "fig1d", "--json"]).ok().stdout);
    let hash = status["points"][0]["hash"].as_str().unwrap().to_string();
    for id in ["fig1d", "fig1f"] {
        for ext in ["png", "svg"] {
            let f = bytes(&s.path(&format!("figures/{id}.{ext}")));
            assert!(contains(&f, id), "{id}.{ext} lacks its id");
            assert!(contains(&f, "result_hashes"), "{id}.{ext} lacks hashes");
        }
    }
    assert!(bytes(&s.path("figures/fig1d.png")).starts_with(b"\x89PNG"));
    assert!(contains(&bytes(&s.path("figures/fig1d.png")), &hash));
    assert!(contains(
        &bytes(&s.path("figures/fig1d.svg")),
        "<metadata id=\"provenance\">"
    ));
    assert!(contains(&bytes(&s.path("figures/fig1d.svg")), &hash));

    // Again: everything from cache.
    let r = s.cli(&["reproduce-figure", "all"]).ok();
    assert!(
        r.stdout.contains("fig1d: 1 result(s), 0 computed, 1 cached"),
        "{}",
        r.stdout
    );
    assert!(
        r.stdout.contains("fig1f: 4 result(s), 0 computed, 4 cached"),
        "{}",
        r.stdout
    );

    // A new title re-draws without recomputing.
    s.edit(
        MAP,
        "title = \"Fig. 1d: linear stability, extensile (ζ > 0)\"",
        "title = \"Retitled map\"",
    );
    let r = s.cli(&["reproduce-figure", "fig1d"]).ok();
    assert!(
        r.stdout.contains("0 computed, 1 cached") && r.stdout.contains("drawn"),
        "{}",
        r.stdout
    );
    assert!(contains(&bytes(&s.path("figures/fig1d.svg")), "Retitled map"));

    // Physics recomputes.
    s.edit(MAP, "h_prime = 1.2e-5", "h_prime = 1.5e-5");
    let r = s.cli(&["reproduce-figure", "fig1d"]).ok();
    assert!(r.stdout.contains("1 computed, 0 cached"), "{}", r.stdout);

    // A new experiment is a new manifest: no code.
    let text = std::fs::read_to_string(s.manifest(MAP))
        .unwrap()
        .replace("id = \"fig1d\"", "id = \"fig1d-thick\"")
        .replace("h_prime = 1.5e-5", "h_prime = 4.8e-5");
    std::fs::write(s.manifest("fig1d-thick.toml"), text).unwrap();
    let r = s.cli(&["reproduce-figure", "fig1d-thick"]).ok();
    assert!(
        r.stdout.contains("fig1d-thick: 1 result(s), 1 computed"),
        "{}",
        r.stdout
    );
    assert!(s.path("figures/fig1d-thick.png").is_file() && s.path("figures/fig1d-thick.svg").is_file());
    let st = json(&s.cli(&["status", "fig1d-thick", "--json"]).ok().stdout);
    let thick = ResultReader::open(Path::new(st["points"][0]["path"].as_str().unwrap())).unwrap();
    let psi = thick.array_1d("onset_samples/psi").unwrap();
    let zc = thick.array_1d("onset_samples/zeta_c").unwrap();
    for (p, z) in psi.iter().zip(&zc) {
        let exact = 4.0 * 4.8e-5f64.sqrt() * (2.0 * p).cos();
        assert!((z - exact).abs() <= 1e-8 * exact.abs(), "ψ={p}: {z} vs {exact}");
    }

    // list / status report the cache honestly.
    let list = json(&s.cli(&["list", "--json"]).ok().stdout);
    let list = &list["experiments"];
    let ids: Vec<&str> = list
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["id"].as_str().unwrap())
        .collect();
    assert_eq!(ids, ["fig1d", "fig1d-thick", "fig1f"]); // by manifest file name
    assert!(list.as_array().unwrap().iter().all(|e| e["status"] == "cached"));
    let paper = json(&s.cli(&["status", "fig1f", "--profile", "paper", "--json"]).ok().stdout);
    assert_eq!(
        (paper["cached"].as_u64(), paper["to_compute"].as_u64()),
        (Some(0), Some(4))
    );

    // gc: the result of the original h' = 1.2e-5 is no longer reachable.
    assert!(s.path(&format!("cache/runs/{hash}.h5")).is_file());
    let dry = s.cli(&["gc", "--dry-run"]).ok();
    assert!(
        dry.stdout.contains(&hash) && dry.stdout.contains("nothing moved or removed"),
        "{}",
        dry.stdout
    );
    assert!(s.path(&format!("cache/runs/{hash}.h5")).is_file());
    let gc = s.cli(&["gc"]).ok();
    assert!(
        gc.stdout.contains("1 unreachable") && gc.stdout.contains("unreachable moved to"),
        "{}",
        gc.stdout
    );
    assert!(!s.path(&format!("cache/runs/{hash}.h5")).exists());
    // Moved, not deleted, until a purge.
    let trashed = |s: &workspace_tests::Scratch| {
        std::fs::read_dir(s.path("cache/trash"))
            .map(|d| d.flat_map(|t| std::fs::read_dir(t.unwrap().path()).unwrap()).count())
            .unwrap_or(0)
    };
    assert_eq!(trashed(&s), 1);
    let purge = s.cli(&["gc", "--purge"]).ok();
    assert!(purge.stdout.contains("trash emptied"), "{}", purge.stdout);
    assert_eq!(trashed(&s), 0);
    let r = s.cli(&["reproduce-figure", "all"]).ok();
    assert!(
        !r.stdout.contains("1 computed") || r.stdout.matches("computed").count() == 3,
        "{}",
        r.stdout
    );
    assert_eq!(
        r.stdout.matches(" 0 computed").count(),
        3,
        "gc removed something reachable:\n{}",
        r.stdout
    );
}

#[test]
fn stored_map_matches_eq15_and_carries_provenance() {
    let s = scratch![MAP];
    without_markers(&s);
    s.cli(&["reproduce-figure", "fig1d"]).ok();
    let st = json(&s.cli(&["status", "fig1d", "--json"]).ok().stdout);
    let path = st["points"][0]["path"].as_str().unwrap().to_string();
    let hash = st["points"][0]["hash"].as_str().unwrap().to_string();
    let r = ResultReader::open(Path::new(&path)).unwrap();
    let psi = r.array_1d("psi").unwrap();
    let zc = r.array_1d("onset/zeta_c").unwrap();
    let applies = r.array_1d("onset/closed_form_applies").unwrap();
    let h = 1.2e-5f64;
    let mut checked = 0;
    for i in 0..psi.len() {
        let exact = 4.0 * h.sqrt() * (2.0 * psi[i]).cos();
        if applies[i] > 0.5 {
            assert!(
                (zc[i] - exact).abs() <= 1e-6 * exact.abs(),
                "ψ={}: {} vs {exact}",
                psi[i],
                zc[i]
            );
            checked += 1;
        } else {
            // Circumferential modes: unstable at vanishing activity.
            assert!(zc[i].abs() < 1e-12, "ψ={}: onset {}", psi[i], zc[i]);
        }
    }
    assert_eq!(checked, psi.len() / 2);
    let (shape, sigma) = r.array("sigma_max").unwrap();
    assert_eq!(shape, vec![psi.len(), r.array_1d("zeta_abs").unwrap().len()]);
    assert!(sigma.iter().all(|x| x.is_finite()));
    assert_eq!(r.attr_str("hash").unwrap(), hash);
    assert_eq!(
        r.attr_str("manifest_text").unwrap(),
        std::fs::read_to_string(s.manifest(MAP)).unwrap()
    );
    assert_eq!(r.attr_str("profile").unwrap(), "quick");
    assert_eq!(r.attr_str("kind").unwrap(), "linear-stability-map");
    let spec = json(&r.attr_str("resolved_spec").unwrap());
    assert_eq!(spec["spec"]["shell"]["h_prime"], 1.2e-5);
    assert_eq!(store::content_hash(&spec), hash, "the stored spec is what was hashed");
    for a in [
        "git_commit",
        "crate_version",
        "rustc_version",
        "host",
        "created_utc",
        "experiment_id",
        "manifest_path",
    ] {
        assert!(!r.attr_str(a).unwrap().is_empty(), "{a}");
    }
    assert!(r.attr_str("rustc_version").unwrap().starts_with("rustc "));
    assert!(r.attr_u64("threads").unwrap() >= 1 && r.attr_f64("wall_time_s").unwrap() > 0.0);
    // In this checkout `git_dirty` is known: a flag, not a string.
    r.attr_bool("git_dirty").unwrap();
    // No temporary files are left next to results.
    let names: Vec<String> = std::fs::read_dir(s.path("cache/runs"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        names.iter().all(|n| n.ends_with(".h5") && !n.starts_with('.')),
        "{names:?}"
    );
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let mut per_threads = vec![];
    for t in ["1", "2"] {
        let s = scratch![MAP];
        let out = s
            .cli(&["--threads", t, "run", s.manifest(MAP).to_str().unwrap(), "--json"])
            .ok();
        let runs = json(&out.stdout);
        let r = ResultReader::open(Path::new(runs["runs"][0]["path"].as_str().unwrap())).unwrap();
        assert_eq!(r.attr_u64("threads").unwrap(), t.parse::<u64>().unwrap());
        per_threads.push((
            r.array("sigma_max").unwrap(),
            r.array_1d("onset/zeta_c").unwrap(),
            r.array("phi_at_max").unwrap(),
        ));
    }
    let (a, b) = (&per_threads[0], &per_threads[1]);
    assert!(
        a.0 .1.iter().zip(&b.0 .1).all(|(x, y)| x.to_bits() == y.to_bits()),
        "σ_max differs between 1 and 2 threads"
    );
    assert!(a.1.iter().zip(&b.1).all(|(x, y)| x.to_bits() == y.to_bits()));
    assert!(a.2 .1.iter().zip(&b.2 .1).all(|(x, y)| x.to_bits() == y.to_bits()));
}

#[test]
fn run_takes_a_manifest_from_anywhere_and_reports_json() {
    let s = scratch![];
    let elsewhere = s.path("elsewhere.toml");
    std::fs::write(&elsewhere, "[experiment]\nid = \"loose\"\n\n[model]\nzeta = 0.02\n\n[linear]\ntask = \"spectrum\"\nphi_count = 91\n\n[sweep]\ndirector_deg = [0.0, 15.0]\n").unwrap();
    let first = json(&s.cli(&["run", elsewhere.to_str().unwrap(), "--json"]).ok().stdout);
    let runs = first["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    for r in runs {
        assert_eq!(r["status"], "computed");
        assert_eq!(r["hash"].as_str().unwrap().len(), 64);
        assert!(Path::new(r["path"].as_str().unwrap()).is_file());
    }
    let again = json(&s.cli(&["run", elsewhere.to_str().unwrap(), "--json"]).ok().stdout);
    assert!(again["runs"]
        .as_array()
        .unwrap()
        .iter()
        .all(|r| r["status"] == "cached"));
    let plain = s.cli(&["run", elsewhere.to_str().unwrap()]).ok();
    assert_eq!(plain.stdout.lines().count(), 2);
}

/// A throwaway executor, as a contributor would add one (docs/architecture.md,
/// "Extending"): it runs the missing points in reverse order. Through
/// `pipeline::ensure_with` it gives every point the same result, under the
/// same hash, as the built-in one, and a second call finds all cached.
#[test]
fn a_new_executor_plugs_into_the_pipeline() {
    use ::pipeline::context::Context;
    use ::pipeline::ensure::{ensure_with, missing, run_job, Computed, Executor, Status};
    use ::pipeline::job::Job;
    use ::pipeline::resolved::resolve;
    use std::collections::HashMap;

    struct Reversed;
    impl Executor for Reversed {
        fn execute(&self, ctx: &Context, store: &store::Store, jobs: &[Job]) -> HashMap<String, Computed> {
            jobs.iter()
                .rev()
                .map(|j| (j.hash.clone(), run_job(ctx, store, j)))
                .collect()
        }
    }

    let dir = tempfile::tempdir().unwrap();
    let root = workspace_tests::repo();
    let ctx = Context {
        cache: dir.path().join("cache"),
        figures: dir.path().join("figures"),
        ..Context::in_workspace(&root)
    };
    let store = store::Store::open(&ctx.cache).unwrap();
    let m = spec::load_manifest(&root.join("experiments").join(SPECTRA)).unwrap();
    let r = resolve(&m, "quick").unwrap();
    let rs = [&r];
    let todo = missing(&store, &rs, false);
    assert_eq!(todo.len(), r.points.len(), "a fresh cache misses every point");
    assert!(todo.len() >= 2, "the order must matter");
    let out = ensure_with(&ctx, &store, &rs, &Job::all_of(&rs, &todo, false), &Reversed).unwrap();
    assert!(out[0].iter().all(|o| o.status == Status::Computed));
    for (o, p) in out[0].iter().zip(&r.points) {
        assert_eq!(o.hash, p.hash);
        assert!(store.usable(&p.hash).unwrap(), "{} verifies", o.label);
    }
    assert!(missing(&store, &rs, false).is_empty(), "all cached afterwards");
}

/// A plan is enough to compute its runs: with the
/// manifest removed after planning, `run-hash --plan` still computes the
/// planned spec under its hash, and records the manifest as planned; a
/// plan whose spec was changed by hand is refused, not stored under a
/// hash it is not the hash of.
#[test]
fn a_task_computes_from_the_plan_alone() {
    let s = scratch![SPECTRA];
    let plan_json = s.cli(&["plan", "fig1f", "--json"]).ok().stdout;
    let plan: serde_json::Value = serde_json::from_str(&plan_json).unwrap();
    let n = plan["runs"].as_array().unwrap().len();
    assert!(n >= 2, "{plan_json}");
    let planned_text = std::fs::read_to_string(s.manifest(SPECTRA)).unwrap();
    let path = s.path("cache/plans/fig1f-quick.json");
    assert!(path.is_file());

    // Tampered: the first run's spec changed, its hash kept.
    let mut bad = plan.clone();
    let zeta = bad["runs"][0]["spec"]["zeta"].as_f64().unwrap();
    bad["runs"][0]["spec"]["zeta"] = serde_json::json!(zeta * 1.5);
    let bad_path = s.path("bad-plan.json");
    std::fs::write(&bad_path, serde_json::to_string(&bad).unwrap()).unwrap();
    let r = s.cli(&[
        "run-hash",
        "--plan",
        bad_path.to_str().unwrap(),
        "--task-index",
        "0",
        "--chunk",
        "1",
    ]);
    assert_eq!(r.code, 1, "{}\n{}", r.stdout, r.stderr);
    assert!(r.stderr.contains("plan again"), "{}", r.stderr);
    let first = plan["runs"][0]["hash"].as_str().unwrap();
    assert!(!s.path(&format!("cache/runs/{first}.h5")).exists());

    // The manifest is gone after planning: the plan's runs are still computed.
    std::fs::remove_file(s.manifest(SPECTRA)).unwrap();
    let chunk = n.to_string();
    let r = s
        .cli(&[
            "run-hash",
            "--plan",
            path.to_str().unwrap(),
            "--task-index",
            "0",
            "--chunk",
            &chunk,
        ])
        .ok();
    assert_eq!(r.stdout.matches(": computed").count(), n, "{}", r.stdout);
    let store = store::Store::open(&s.path("cache")).unwrap();
    for run in plan["runs"].as_array().unwrap() {
        let h = run["hash"].as_str().unwrap();
        assert!(store.usable(h).unwrap(), "{h} verifies");
        let recorded = store.open_result(h).unwrap().attr_str("manifest_text").unwrap();
        assert_eq!(recorded, planned_text, "provenance records the manifest as planned");
    }
}

/// `--force` recomputes what is cached (the re-check under the hash's lock,
/// which spares a run another process finished meanwhile, must not turn
/// it into a cache hit): every point is computed again and its file
/// replaced, with the same numbers.
#[test]
fn force_recomputes_cached_results() {
    let s = scratch![SPECTRA];
    let m = s.manifest(SPECTRA);
    let m = m.to_str().unwrap();
    let first = json(&s.cli(&["run", m, "--json"]).ok().stdout);
    let runs = first["runs"].as_array().unwrap();
    assert!(runs.iter().all(|r| r["status"] == "computed"));
    let created = |r: &serde_json::Value| {
        ResultReader::open(Path::new(r["path"].as_str().unwrap()))
            .unwrap()
            .attr_str("created_utc")
            .unwrap()
    };
    let before: Vec<String> = runs.iter().map(created).collect();
    let cached = json(&s.cli(&["run", m, "--json"]).ok().stdout);
    assert!(cached["runs"]
        .as_array()
        .unwrap()
        .iter()
        .all(|r| r["status"] == "cached"));
    std::thread::sleep(std::time::Duration::from_millis(1100));
    let forced = json(&s.cli(&["run", m, "--json", "--force"]).ok().stdout);
    let forced = forced["runs"].as_array().unwrap();
    assert!(forced.iter().all(|r| r["status"] == "computed"), "{forced:?}");
    for (r, b) in forced.iter().zip(&before) {
        assert_ne!(&created(r), b, "{} was not rewritten", r["label"]);
        let store = store::Store::open(&s.path("cache")).unwrap();
        assert!(store.usable(r["hash"].as_str().unwrap()).unwrap());
    }
}
