//! Every manifest in `tests/malformed/` must be refused with one clear error
//! that names the file, the key and what was expected (the file's
//! `# expect-key:` and `# expect:` header lines), a non-zero exit, and
//! nothing written: no cache directory, no figure.

use workspace_tests::{repo, scratch};

#[test]
fn each_malformed_manifest_is_refused_clearly_and_writes_nothing() {
    let dir = repo().join("tests").join("malformed");
    let mut cases: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
    cases.sort();
    assert!(cases.len() >= 12, "the malformed corpus went missing");
    for case in cases {
        let name = case.file_name().unwrap().to_str().unwrap().to_string();
        let text = std::fs::read_to_string(&case).unwrap();
        let header = |tag: &str| {
            text.lines()
                .find_map(|l| l.strip_prefix(tag))
                .unwrap_or_else(|| panic!("{name}: no {tag} line"))
                .trim()
                .to_string()
        };
        let (key, expect) = (header("# expect-key:"), header("# expect:"));
        let s = scratch![];
        std::fs::write(s.manifest(&name), &text).unwrap();
        for args in [
            &["reproduce-figure", "all"][..],
            &["list"][..],
            &["regression-check"][..],
        ] {
            let r = s.cli(args);
            assert_eq!(r.code, 2, "{name} {args:?}: exit {}\n{}", r.code, r.stderr);
            let first = r.stderr.lines().next().unwrap_or("");
            assert!(
                first.starts_with("error: ") && first.contains(&name),
                "{name}: first line must name the file: {first}"
            );
            assert!(
                r.stderr.contains(&format!("key `{key}`")),
                "{name}: must name key `{key}`:\n{}",
                r.stderr
            );
            assert!(r.stderr.contains(&expect), "{name}: must say {expect:?}:\n{}", r.stderr);
            // Said once: the parser's report gives where, not the message again.
            let said = expect.split(';').next().unwrap_or(&expect);
            let without_path = r.stderr.replace(&s.manifest(&name).display().to_string(), "");
            assert_eq!(
                without_path.matches(said).count(),
                1,
                "{name}: {said:?} said twice:\n{}",
                r.stderr
            );
            assert_eq!(
                r.stderr.matches("error:").count(),
                1,
                "{name}: one error, not a cascade:\n{}",
                r.stderr
            );
            assert!(!s.path("cache").exists(), "{name}: a cache directory was created");
            assert!(!s.path("figures").exists(), "{name}: a figure directory was created");
        }
    }
}

#[test]
fn one_bad_manifest_stops_the_whole_batch_before_anything_is_computed() {
    let s = scratch!["fig1f-spectra.toml"];
    std::fs::copy(repo().join("tests/malformed/grid-zero.toml"), s.manifest("zz-bad.toml")).unwrap();
    let r = s.cli(&["reproduce-figure", "all"]);
    assert_eq!(r.code, 2);
    assert!(!s.path("cache").exists() && !s.path("figures").exists());
}

#[test]
fn duplicate_ids_and_unknown_ids_are_errors() {
    let s = scratch!["fig1f-spectra.toml"];
    std::fs::copy(s.manifest("fig1f-spectra.toml"), s.manifest("fig1f-copy.toml")).unwrap();
    let r = s.cli(&["list"]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("fig1f-copy.toml") && r.stderr.contains("already the id of"),
        "{}",
        r.stderr
    );
    std::fs::remove_file(s.manifest("fig1f-copy.toml")).unwrap();
    let r = s.cli(&["status", "fig9z"]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("no experiment with id \"fig9z\"") && r.stderr.contains("fig1f"),
        "{}",
        r.stderr
    );
    let r = s.cli(&["reproduce-figure", "fig1f", "--profile", "huge"]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("profiles.huge") && r.stderr.contains("quick, paper"),
        "{}",
        r.stderr
    );
}
