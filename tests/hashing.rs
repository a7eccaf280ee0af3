//! The content hash covers exactly what changes the numbers (DESIGN.md, "The
//! hash"): key order, whitespace, comments and spelling of numbers do not
//! move it; titles, colours and figure sizes do not; physics does.

use spec::load_manifest;

fn hashes_of(text: &str, profile: &str) -> Vec<String> {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("m.toml");
    std::fs::write(&p, text).unwrap();
    let e = load_manifest(&p).unwrap().resolve(profile).unwrap();
    e.points
        .iter()
        .map(|pt| store::content_hash(&pt.spec.hash_input()))
        .collect()
}

const MAP: &str = r##"
[experiment]
id = "map"
title = "A map"

[initial]
q0 = 0.5

[linear]
task = "stability-map"
activity = "extensile"
h_prime = 1.2e-5
psi_count = 72
zeta_count = 20

[profiles.quick]
linear = { psi_count = 36 }

[figure]
kind = "polar-stability-map"
width = 1500
stable_color = "#d73027"
"##;

const MAP_REWRITTEN: &str = r##"
# Same physics, written differently.
[figure]
stable_color = "#d73027"     # colour first
kind = "polar-stability-map"
width = 1500

[linear]
zeta_count   =   20
psi_count = 72
h_prime = 0.000012           # = 1.2e-5
activity = "extensile"
task = "stability-map"

[profiles.quick]
linear = { psi_count = 36 }

[initial]
q0 = 0.50

[experiment]
title = "A map"
id = "map"
"##;

const SPECTRUM: &str = r#"
[experiment]
id = "s"

[model]
zeta = 0.014

[initial]
director_deg = 10.0

[linear]
task = "spectrum"
"#;

#[test]
fn layout_of_the_text_does_not_change_the_hash() {
    for profile in ["quick", "paper"] {
        assert_eq!(hashes_of(MAP, profile), hashes_of(MAP_REWRITTEN, profile));
    }
}

#[test]
fn display_settings_do_not_change_the_hash() {
    let base = hashes_of(MAP, "quick");
    for (from, to) in [
        ("title = \"A map\"", "title = \"Another title\""),
        ("width = 1500", "width = 900\nheight = 700"),
        (
            "stable_color = \"#d73027\"",
            "stable_color = \"#00ff00\"\nunstable_color = \"#000000\"",
        ),
        (
            "[figure]",
            "[figure]\nmarkers = [{ label = \"A\", zeta = 0.01, psi_deg = 5.0 }]",
        ),
        ("id = \"map\"", "id = \"renamed\"\ndescription = \"x\"\nfigure = \"1d\""),
    ] {
        assert!(MAP.contains(from));
        assert_eq!(hashes_of(&MAP.replacen(from, to, 1), "quick"), base, "{to}");
    }
}

#[test]
fn physics_and_numerics_change_the_hash() {
    let base = hashes_of(MAP, "quick");
    for (from, to) in [
        ("h_prime = 1.2e-5", "h_prime = 1.3e-5"),
        ("q0 = 0.5", "q0 = 0.7071"),
        ("activity = \"extensile\"", "activity = \"contractile\""),
        ("zeta_count = 20", "zeta_count = 21"),
        ("[linear]", "[linear]\ngeometry = \"flat-plate\""),
    ] {
        assert_ne!(hashes_of(&MAP.replacen(from, to, 1), "quick"), base, "{to}");
    }
    // The profile overlay is part of what is computed.
    assert_ne!(hashes_of(MAP, "paper"), base);
    let s = hashes_of(SPECTRUM, "quick");
    assert_ne!(hashes_of(&SPECTRUM.replace("zeta = 0.014", "zeta = 0.015"), "quick"), s);
    // Without h_prime, h' comes from model.h, R, nu: editing h recomputes.
    assert_ne!(
        hashes_of(&SPECTRUM.replace("zeta = 0.014", "zeta = 0.014\nh = 1.1"), "quick"),
        s
    );
    assert_ne!(
        hashes_of(&SPECTRUM.replace("zeta = 0.014", "zeta = 0.014\nR = 90.0"), "quick"),
        s
    );
    assert_ne!(
        hashes_of(&SPECTRUM.replace("director_deg = 10.0", "director_deg = 11.0"), "quick"),
        s
    );
    // Parameters the task does not use still enter the hash only through
    // what they change: λ does not enter a linear spectrum (ζ is effective).
    assert_eq!(
        hashes_of(&SPECTRUM.replace("zeta = 0.014", "zeta = 0.014\nlambda = 0.3"), "quick"),
        s
    );
}

#[test]
fn explicit_defaults_hash_like_omitted_ones() {
    let s = hashes_of(SPECTRUM, "quick");
    let explicit = SPECTRUM.replace("zeta = 0.014", "zeta = 0.014\nE = 1.0\nnu = 0.3\nh = 1.0\nR = 100.0");
    assert_eq!(hashes_of(&explicit, "quick"), s);
}

/// A job carries its spec to another machine as JSON:
/// for every point of every manifest under every profile, the job read
/// back is the job written, and its spec hashes to the job's hash (exact
/// float round trip included; `Job::check` is what a Slurm task runs).
#[test]
fn every_job_survives_the_plan_file_and_keeps_its_hash() {
    let catalog = ::pipeline::catalog::Catalog::load(&workspace_tests::repo().join("experiments")).unwrap();
    let mut checked = 0;
    for m in &catalog.manifests {
        for profile in m.profiles() {
            let r = ::pipeline::resolved::resolve(m, &profile).unwrap();
            for i in 0..r.points.len() {
                let job = ::pipeline::job::Job::of(&r, i);
                let back: ::pipeline::job::Job = serde_json::from_str(&serde_json::to_string(&job).unwrap()).unwrap();
                assert_eq!(back, job, "{} under {profile}", job.label);
                back.check().unwrap();
                checked += 1;
            }
        }
    }
    assert!(checked > 500, "only {checked} jobs");
}

/// The hashes of a repository manifest under `profile`, with each point's
/// `(λ, ζ)`.
fn repo_points(file: &str, profile: &str) -> Vec<((f64, f64), String)> {
    let m = load_manifest(&workspace_tests::repo().join("experiments").join(file)).unwrap();
    let e = m.resolve(profile).unwrap();
    e.points
        .iter()
        .map(|pt| {
            let spec::RunSpec::Simulation { sim, .. } = &pt.spec else {
                panic!("{file}: a simulation expected")
            };
            (
                (sim.model.lambda, sim.model.zeta),
                store::content_hash(&pt.spec.hash_input()),
            )
        })
        .collect()
}

/// No figure contradicts another: in the default reproduction, the state
/// diagram's cells at the paper's named points are the panels' own runs
/// (2a, 2b, and both rows of 2d), so they cannot report a different state.
/// Fails as soon as a panel's or the diagram's time spec drifts apart.
#[test]
fn the_quick_state_diagram_holds_the_panels_runs() {
    let diagram = repo_points("fig2c-state-diagram.toml", "quick");
    let mut panels = repo_points("fig2a-surface.toml", "quick");
    panels.extend(repo_points("fig2b-orientation.toml", "quick"));
    panels.extend(repo_points("fig2d-kymograph.toml", "quick"));
    assert_eq!(panels.len(), 4);
    for (at, hash) in &panels {
        let cell = diagram.iter().find(|(p, _)| p == at);
        assert_eq!(
            cell.map(|(_, h)| h),
            Some(hash),
            "the diagram's run at (λ, ζ) = {at:?} is not the panel's"
        );
    }
}

/// Every Fig. 2 run of the default reproduction is on the paper's domain:
/// the axial length 614 and radius 100 (what the quick profile cuts is the
/// resolution and, for some states, the end time).
#[test]
fn the_quick_fig2_runs_have_the_papers_domain() {
    for file in [
        "fig2a-surface.toml",
        "fig2b-orientation.toml",
        "fig2c-state-diagram.toml",
        "fig2c-disordered.toml",
        "fig2d-kymograph.toml",
    ] {
        let m = load_manifest(&workspace_tests::repo().join("experiments").join(file)).unwrap();
        for pt in m.resolve("quick").unwrap().points {
            let spec::RunSpec::Simulation { sim, .. } = &pt.spec else {
                panic!("{file}: a simulation expected")
            };
            assert_eq!((sim.grid.lz, sim.grid.radius), (614.0, 100.0), "{file}");
        }
    }
}
