//! `regression-check` against the committed regression data: it passes on
//! the code as it is, recomputing in a fresh cache, and fails when the physics
//! is perturbed, even though nobody bumped a version constant.

use workspace_tests::scratch;

#[test]
fn committed_regression_data_passes_for_every_experiment() {
    let s = scratch![
        "fig1d-stability-extensile.toml",
        "fig1e-stability-contractile.toml",
        "fig1f-spectra.toml"
    ];
    // The maps' markers are other experiments (and other regression files);
    // without them the maps' own numbers are unchanged.
    s.edit("fig1d-stability-extensile.toml", "simulations = \"fig1d-markers\"", "");
    s.edit(
        "fig1e-stability-contractile.toml",
        "simulations = \"fig1e-markers\"",
        "",
    );
    let r = s.cli(&["regression-check"]).ok();
    assert!(
        r.stdout.contains("regression-check: 3 passed, 0 failed"),
        "{}",
        r.stdout
    );
    assert!(r.stdout.contains("recomputed in a fresh cache"));
    assert!(
        !s.path("cache").exists(),
        "a fresh check must not touch the user's cache"
    );
}

#[test]
fn a_perturbed_physics_parameter_fails_the_check() {
    let s = scratch!["fig1d-stability-extensile.toml", "fig1f-spectra.toml"];
    s.edit("fig1d-stability-extensile.toml", "simulations = \"fig1d-markers\"", "");
    s.edit(
        "fig1d-stability-extensile.toml",
        "h_prime = 1.2e-5",
        "h_prime = 1.2001e-5",
    );
    let r = s.cli(&["regression-check", "fig1d"]);
    assert_eq!(r.code, 1, "{}\n{}", r.stdout, r.stderr);
    assert!(
        r.stdout.contains("FAIL") && r.stdout.contains("onset.zeta_c"),
        "{}",
        r.stdout
    );
    s.edit("fig1f-spectra.toml", "zeta = [0.014,", "zeta = [0.0141,");
    let r = s.cli(&["regression-check", "fig1f"]);
    assert_eq!(r.code, 1, "{}", r.stdout);
    assert!(
        r.stdout.contains("A.sigma_peak") && r.stdout.contains("FAIL"),
        "{}",
        r.stdout
    );
    // A simulation: λ changed by 1e-4.
    std::fs::copy(
        workspace_tests::repo().join("experiments/fig2a-surface.toml"),
        s.manifest("fig2a-surface.toml"),
    )
    .unwrap();
    s.edit("fig2a-surface.toml", "lambda = 0.01", "lambda = 0.0101");
    let r = s.cli(&["regression-check", "fig2a-surface"]);
    assert_eq!(r.code, 1, "{}", r.stdout);
    assert!(
        r.stdout.contains("final.w_rms") && r.stdout.contains("FAIL"),
        "{}",
        r.stdout
    );
}

#[test]
fn cached_mode_checks_the_cache_and_bless_round_trips() {
    let mut s = scratch!["fig1f-spectra.toml"];
    s.regression = s.path("regression");
    let r = s.cli(&["regression-check", "fig1f", "--cached"]);
    assert_eq!(r.code, 1);
    assert!(r.stdout.contains("not in"), "{}", r.stdout);
    s.cli(&["bless", "fig1f"]).ok();
    let blessed: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(s.path("regression/fig1f.json")).unwrap()).unwrap();
    assert_eq!(blessed["quantities"].as_array().unwrap().len(), 12);
    for k in ["git_commit", "rustc_version", "host", "blessed_utc"] {
        assert!(blessed["header"][k].is_string(), "{k}");
    }
    assert_eq!(blessed["header"]["result_hashes"].as_array().unwrap().len(), 4);
    let r = s.cli(&["regression-check", "fig1f", "--cached"]).ok();
    assert!(
        r.stdout.contains("12 of 12 quantities pass (cached results)"),
        "{}",
        r.stdout
    );
}
