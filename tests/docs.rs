//! docs/manifest.md documents every key of the schema. The
//! keys are read from the schema itself: an unknown key makes serde list the
//! ones it expects.

use workspace_tests::repo;

fn expected_keys(section_toml: &str) -> Vec<String> {
    let err = toml::from_str::<spec::Manifest>(section_toml).unwrap_err().to_string();
    // serde says "expected one of `a`, `b`, …", or "expected `a` or `b`".
    let list = err
        .split("expected one of")
        .nth(1)
        .or_else(|| {
            err.split("expected `")
                .nth(1)
                .map(|_| &err[err.find("expected `").unwrap()..])
        })
        .unwrap_or_else(|| panic!("no key list in: {err}"));
    list.split('`').skip(1).step_by(2).map(String::from).collect()
}

#[test]
fn readme_documents_every_manifest_key() {
    let readme = std::fs::read_to_string(repo().join("docs/manifest.md")).unwrap();
    let head = "[experiment]\nid = \"x\"\n";
    let mut missing = vec![];
    let sections: Vec<(String, String)> = vec![
        ("".into(), "zzz = 1\n".into()),
        ("experiment".into(), "[experiment]\nid = \"x\"\nzzz = 1\n".into()),
        ("model".into(), format!("{head}[model]\nzzz = 1\n")),
        ("grid".into(), format!("{head}[grid]\nzzz = 1\n")),
        ("time".into(), format!("{head}[time]\nzzz = 1\n")),
        ("initial".into(), format!("{head}[initial]\nzzz = 1\n")),
        ("linear".into(), format!("{head}[linear]\nzzz = 1\n")),
        (
            "figure".into(),
            format!("{head}[figure]\nkind = \"growth-spectra\"\nzzz = 1\n"),
        ),
        (
            "initial.modes[]".into(),
            format!("{head}[initial]\nmodes = [{{ zzz = 1 }}]\n"),
        ),
        (
            "initial.noise".into(),
            format!("{head}[initial]\nnoise = {{ zzz = 1 }}\n"),
        ),
        (
            "initial.disorder".into(),
            format!("{head}[initial]\ndisorder = {{ zzz = 1 }}\n"),
        ),
        (
            "figure.markers[]".into(),
            format!("{head}[figure]\nkind = \"growth-spectra\"\nmarkers = [{{ zzz = 1 }}]\n"),
        ),
    ];
    for (section, src) in sections {
        let keys = expected_keys(&src);
        assert!(!keys.is_empty(), "{section}");
        for k in keys {
            let documented = if section.is_empty() {
                format!("`[{k}]`")
            } else {
                format!("`{section}.{k}`")
            };
            if !readme.contains(&documented) {
                missing.push(documented);
            }
        }
    }
    for key in spec::sweep::SWEEPABLE.iter().map(|s| s.name) {
        if !readme.contains(&format!("`{key}`")) {
            missing.push(format!("sweep axis `{key}`"));
        }
    }
    assert!(missing.is_empty(), "docs/manifest.md lacks: {}", missing.join(", "));
}

/// A clone holds only the repository: every relative link of the README
/// and `docs/` names a file in it, none climbs out of it, and no text
/// points at the team's `shared/` directory, which a clone does not have.
#[test]
fn every_link_in_the_readme_and_docs_resolves_inside_the_repository() {
    let root = std::fs::canonicalize(repo()).unwrap();
    let mut files = vec![root.join("README.md")];
    for e in std::fs::read_dir(root.join("docs")).unwrap().flatten() {
        if e.path().extension().is_some_and(|x| x == "md") {
            files.push(e.path());
        }
    }
    let mut bad = vec![];
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        if text.contains("../shared") || text.contains("shared/paper") {
            bad.push(format!("{}: names ../shared", f.display()));
        }
        for (k, _) in text.match_indices("](") {
            let target = &text[k + 2..];
            let target = &target[..target.find(')').unwrap_or(target.len())];
            let path = target.split('#').next().unwrap();
            if path.is_empty() || path.contains("://") || path.starts_with("mailto:") {
                continue;
            }
            let resolved = f.parent().unwrap().join(path);
            let inside = std::fs::canonicalize(&resolved).is_ok_and(|p| p.starts_with(&root));
            if !inside {
                bad.push(format!(
                    "{}: ({target}) does not resolve inside the repository",
                    f.display()
                ));
            }
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

/// docs/classifier.md describes the classifier's rules in the order
/// `analysis::classify` tries them (its `RULES`), so the prose and the
/// ladder cannot drift apart.
#[test]
fn the_classifier_doc_lists_the_rules_in_the_order_of_the_code() {
    let doc = std::fs::read_to_string(repo().join("docs/classifier.md")).unwrap();
    let names = analysis::classify::rule_names();
    // What each rule is called in the doc's bold headings.
    let key = |name: &str| match name {
        "stationary pattern" => "stationary diamonds / stripes**".to_string(),
        n => format!("{}**", n.split(',').next().unwrap()),
    };
    let at: Vec<usize> = names
        .iter()
        .map(|n| {
            doc.find(&key(n))
                .unwrap_or_else(|| panic!("docs/classifier.md does not name the rule {n:?}"))
        })
        .collect();
    assert!(
        at.windows(2).all(|w| w[0] <= w[1]),
        "docs/classifier.md orders the rules differently from analysis::classify: {names:?} at {at:?}"
    );
}
