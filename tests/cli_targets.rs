//! The command line people expect: several targets in
//! one call, `--keep-going` when one of them fails, `--redraw-only` that
//! computes nothing.

use workspace_tests::{scratch, Scratch};

const SPECTRA: &str = "fig1f-spectra.toml";

/// A simulation that blows up (dt far beyond the explicit limit), with a
/// figure, so a target of its own fails.
const BLOWS_UP: &str = r#"[experiment]
id = "blows-up"

[model]
zeta = -0.04

[grid]
nz = 64
ns = 128
lz = 64.0

[time]
dt = 2.0
t_end = 400.0
save_every = 200.0

[initial]
director_deg = 45.0
noise = { fields = ["w"], amplitude = 1e-2, seed = 1 }

[figure]
kind = "orientation-series"
"#;

fn with_a_failing_target() -> Scratch {
    let s = scratch![SPECTRA];
    std::fs::write(s.manifest("blows-up.toml"), BLOWS_UP).unwrap();
    s
}

#[test]
fn keep_going_draws_the_other_targets_and_exits_2() {
    let s = with_a_failing_target();
    let stop = s.cli(&["reproduce-figure", "blows-up", "fig1f"]);
    assert_eq!(stop.code, 2, "{}", stop.stderr);
    assert!(stop.stderr.contains("blow-up"), "{}", stop.stderr);
    assert!(
        !s.path("figures/fig1f.png").exists(),
        "without --keep-going the first failure stops all"
    );

    let s = with_a_failing_target();
    let r = s.cli(&["reproduce-figure", "blows-up", "fig1f", "--keep-going"]);
    assert_eq!(r.code, 2, "{}\n{}", r.stdout, r.stderr);
    assert!(s.path("figures/fig1f.png").is_file() && s.path("figures/fig1f.svg").is_file());
    assert!(!s.path("figures/blows-up.png").exists());
    assert!(r.stderr.contains("error: blows-up:"), "{}", r.stderr);
    assert!(r.stderr.contains("1 of 2 target(s) failed: blows-up"), "{}", r.stderr);
    assert!(r.stdout.contains("fig1f: "), "{}", r.stdout);
}

#[test]
fn redraw_only_computes_nothing_and_redraws_what_is_cached() {
    let s = scratch![SPECTRA];
    let r = s.cli(&["reproduce-figure", "fig1f", "--redraw-only"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains("not in the cache") && r.stderr.contains("--redraw-only"),
        "{}",
        r.stderr
    );
    let runs = s.path("cache/runs");
    let stored = |p: &std::path::Path| {
        std::fs::read_dir(p)
            .map(|d| {
                d.filter(|e| e.as_ref().unwrap().path().extension().is_some_and(|x| x == "h5"))
                    .count()
            })
            .unwrap_or(0)
    };
    assert_eq!(stored(&runs), 0, "--redraw-only computed something");

    s.cli(&["reproduce-figure", "fig1f"]).ok();
    let n = stored(&runs);
    assert!(n > 0);
    let redraw = s.cli(&["reproduce-figure", "fig1f", "--redraw-only"]).ok();
    assert!(
        redraw.stdout.contains("0 computed") && redraw.stdout.contains("drawn in"),
        "{}",
        redraw.stdout
    );
    assert_eq!(stored(&runs), n);
    let both = s.cli(&["reproduce-figure", "--redraw-only", "--force", "fig1f"]);
    assert_eq!(both.code, 2, "--redraw-only with --force is refused: {}", both.stderr);
}

fn hashes(s: &Scratch, args: &[&str]) -> Vec<String> {
    let mut all = vec!["status", "fig1f", "--json"];
    all.extend_from_slice(args);
    let out = s.cli(&all).ok().stdout;
    let mut h: Vec<String> = out
        .split('"')
        .filter(|w| w.len() == 64 && w.chars().all(|c| c.is_ascii_hexdigit()))
        .map(str::to_string)
        .collect();
    h.sort();
    h.dedup();
    h
}

/// `--set` is hashed like a manifest key: setting the
/// quick profile's `phi_count` back to the base value gives the paper
/// profile's hashes exactly; it is validated like one; its results record
/// it, and its figure is not the manifest's own.
#[test]
fn set_overrides_are_validated_hashed_and_recorded() {
    let s = scratch![SPECTRA];
    let paper = hashes(&s, &["--profile", "paper"]);
    let quick = hashes(&s, &[]);
    assert_eq!(paper.len(), 4);
    assert_ne!(paper, quick);
    assert_eq!(hashes(&s, &["--set", "linear.phi_count=1441"]), paper);

    let typo = s.cli(&["status", "fig1f", "--set", "linear.phi_cont=3"]);
    assert_eq!(typo.code, 2);
    assert!(
        typo.stderr.contains("--set linear.phi_cont=3") && typo.stderr.contains("phi_count"),
        "{}",
        typo.stderr
    );
    let bad = s.cli(&["status", "fig1f", "--set", "linear.phi_count=-3"]);
    assert_eq!(bad.code, 2);
    assert!(bad.stderr.contains("linear.phi_count"), "{}", bad.stderr);
    let swept = s.cli(&["status", "fig1f", "--set", "model.zeta=0.01"]);
    assert_eq!(swept.code, 2);
    assert!(swept.stderr.contains("set sweep.zeta instead"), "{}", swept.stderr);
    let refused = s.cli(&["regression-check", "fig1f", "--set", "linear.phi_count=361"]);
    assert_eq!(refused.code, 2, "{}", refused.stderr);

    let r = s
        .cli(&["reproduce-figure", "fig1f", "--set", "linear.phi_count=361"])
        .ok();
    let dirs: Vec<String> = std::fs::read_dir(s.path("figures"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    assert!(
        !s.path("figures/fig1f.png").exists(),
        "an overridden figure took the manifest's place"
    );
    let [dir] = &dirs[..] else { panic!("{dirs:?}") };
    assert!(dir.starts_with("quick+set-"), "{dir}");
    assert!(s.path(&format!("figures/{dir}/fig1f.png")).is_file(), "{}", r.stdout);
    let store = store::Store::open(&s.path("cache")).unwrap();
    for h in hashes(&s, &["--set", "linear.phi_count=361"]) {
        let res = store.open_result(&h).unwrap();
        assert_eq!(res.attr_str("overrides").unwrap(), "linear.phi_count=361");
        assert_eq!(&res.attr_str("profile").unwrap(), dir);
    }
}

/// Every `--json` output is an object with `schema_version`; analysis enums are snake_case words, not Rust enum shapes, and
/// angles are in degrees under keys that say so.
#[test]
fn json_outputs_carry_a_schema_version_and_plain_values() {
    let s = scratch![SPECTRA];
    std::fs::write(
        s.manifest("tiny.toml"),
        BLOWS_UP.replace("dt = 2.0", "dt = 0.1").replace("blows-up", "tiny"),
    )
    .unwrap();
    let tiny = s.manifest("tiny.toml");
    let tiny = tiny.to_str().unwrap();
    for args in [
        vec!["list", "--json"],
        vec!["status", "fig1f", "--json"],
        vec!["plan", "fig1f", "--json"],
        vec!["reproduce-figure", "-n", "fig1f", "--json"],
        vec!["run", tiny, "--json", "--analyse"],
        vec!["verify", "--json"],
    ] {
        let out = s.cli(&args);
        assert_eq!(out.code, 0, "{args:?}: {}", out.stderr);
        let v: serde_json::Value = serde_json::from_str(&out.stdout).unwrap_or_else(|e| panic!("{args:?}: {e}"));
        assert_eq!(v["schema_version"], 2, "{args:?}: {v}");
    }
    let v: serde_json::Value = serde_json::from_str(&s.cli(&["run", tiny, "--json", "--analyse"]).ok().stdout).unwrap();
    let a = &v["runs"][0]["analysis"];
    let c = &a["classification"];
    assert!(
        c["state"]
            .as_str()
            .unwrap()
            .chars()
            .all(|ch| ch.is_ascii_lowercase() || ch == '_'),
        "{c}"
    );
    assert!(c["psi"]["kind"].is_string(), "Behaviour as {{kind, …}}: {}", c["psi"]);
    let psi = a["psi_final_deg"].as_f64().unwrap();
    assert!((psi - 45.0).abs() < 5.0, "ψ̄ of a run started at 45° in degrees: {psi}");
    let text = v.to_string();
    for rust_shape in [
        "\"Steady\"",
        "\"Drifting\"",
        "\"Oscillating\"",
        "\"DirectorAlong",
        "\"psi_final\"",
    ] {
        assert!(!text.contains(rust_shape), "{rust_shape} in {text}");
    }
}

/// A movie of an overridden run goes beside that run's figures, never over
/// the manifest's own movie.
#[test]
fn an_overridden_movie_does_not_replace_the_manifests() {
    let s = scratch![];
    std::fs::write(
        s.manifest("tiny.toml"),
        BLOWS_UP.replace("dt = 2.0", "dt = 0.1").replace("blows-up", "tiny"),
    )
    .unwrap();
    s.cli(&["movie", "tiny", "--apng", "--set", "model.lambda=0.02"]).ok();
    assert!(!s.path("figures/tiny.apng").exists());
    let dirs: Vec<String> = std::fs::read_dir(s.path("figures"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    let [dir] = &dirs[..] else { panic!("{dirs:?}") };
    assert!(
        dir.starts_with("quick+set-") && s.path(&format!("figures/{dir}/tiny.apng")).is_file(),
        "{dirs:?}"
    );
}

/// `reproduce-figure -n --json` is the documented machine-readable dry run
/// (the same object as `status --json`); a mistyped id names the id it
/// most likely meant rather than listing every one.
#[test]
fn the_dry_run_speaks_json_and_a_typo_gets_a_suggestion() {
    let s = scratch![SPECTRA];
    let r = s.cli(&["reproduce-figure", "-n", "fig1f", "--json"]).ok();
    let v: serde_json::Value = serde_json::from_str(&r.stdout).expect("JSON");
    let status: serde_json::Value = serde_json::from_str(&s.cli(&["status", "fig1f", "--json"]).ok().stdout).unwrap();
    assert_eq!(v["schema_version"], 2);
    assert_eq!(v["to_compute"], status["to_compute"], "{v}");
    assert_eq!(v["points"], status["points"], "{v}");
    let r = s.cli(&["reproduce-figure", "fig1ff"]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("did you mean fig1f?"), "{}", r.stderr);
    assert_eq!(r.stderr.lines().count(), 1, "{}", r.stderr);
}

/// `movie` and `paraview` take a run's content hash (or its first 12
/// digits, as `status` prints them) as well as an experiment id.
#[test]
fn movie_and_paraview_take_a_hash() {
    let s = scratch![];
    std::fs::write(
        s.manifest("tiny.toml"),
        BLOWS_UP.replace("dt = 2.0", "dt = 0.1").replace("blows-up", "tiny"),
    )
    .unwrap();
    let v: serde_json::Value = serde_json::from_str(
        &s.cli(&["run", s.manifest("tiny.toml").to_str().unwrap(), "--json"])
            .ok()
            .stdout,
    )
    .unwrap();
    let hash = v["runs"][0]["hash"].as_str().unwrap().to_string();
    let by_id = s.cli(&["paraview", "tiny"]).ok().stdout;
    for h in [hash.as_str(), &hash[..12]] {
        assert_eq!(s.cli(&["paraview", h]).ok().stdout, by_id, "{h}");
    }
    let out = s.path("tiny-by-hash.png");
    s.cli(&["movie", &hash[..12], "--apng", "--out", out.to_str().unwrap()])
        .ok();
    assert!(out.is_file());
    let r = s.cli(&["paraview", "0123456789ab"]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("hashes to 0123456789ab"), "{}", r.stderr);
}
