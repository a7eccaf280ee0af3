//! Tidiness checks in the manner of rust-analyzer's `tidy.rs`: every source file says what it holds in a `//!` line, and the
//! docs/architecture.md's "Layout and architecture" lists exactly the crates and `xtask`
//! modules that exist — no more, no fewer — and every manifest key the
//! code accepts is in its manifest reference, and no library `pub fn`/const is
//! unused outside its crate.

use std::path::{Path, PathBuf};
use workspace_tests::repo;

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            let name = p.file_name().unwrap().to_string_lossy();
            if name != "target" && !name.starts_with('.') {
                rust_files(&p, out);
            }
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn every_source_file_opens_with_a_module_doc_line() {
    let mut files = vec![];
    for d in ["crates", "xtask", "tests"] {
        rust_files(&repo().join(d), &mut files);
    }
    assert!(files.len() > 50, "found only {} files", files.len());
    let bare: Vec<String> = files
        .iter()
        .filter(|p| !std::fs::read_to_string(p).unwrap().starts_with("//!"))
        .map(|p| p.strip_prefix(repo()).unwrap().display().to_string())
        .collect();
    assert!(bare.is_empty(), "files without a leading `//!` line: {bare:?}");
}

/// The fenced block under "## Layout and architecture".
fn layout_block() -> String {
    let readme = std::fs::read_to_string(repo().join("docs/architecture.md")).unwrap();
    let section = &readme[readme.find("## Layout and architecture").expect("the section")..];
    let start = section.find("```\n").unwrap() + 4;
    let end = start + section[start..].find("```").unwrap();
    section[start..end].to_string()
}

#[test]
fn the_readme_layout_lists_exactly_the_crates_and_xtask_modules() {
    let block = layout_block();
    // `src/<module>.rs` lines at `indent` spaces, in the block's lines
    // from `from` up to the next line indented less than `indent`.
    let listed = |from: &str, indent: usize| -> Vec<String> {
        let pad = " ".repeat(indent);
        let mut v: Vec<String> = block
            .lines()
            .skip_while(|l| !l.starts_with(from))
            .skip(1)
            .take_while(|l| l.starts_with(&pad))
            .filter(|l| !l[indent..].starts_with(' '))
            .filter_map(|l| {
                let w = l.split_whitespace().next()?;
                w.strip_prefix("src/")?.strip_suffix(".rs").map(str::to_string)
            })
            .collect();
        v.sort();
        v
    };
    let existing = |dir: &str, keep: &dyn Fn(&Path) -> Option<String>| -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(repo().join(dir))
            .unwrap()
            .flatten()
            .filter_map(|e| keep(&e.path()))
            .collect();
        v.sort();
        v
    };
    let modules = |dir: &str| {
        existing(dir, &|p| {
            let stem = p.file_stem()?.to_str()?.to_string();
            (p.extension().is_some_and(|x| x == "rs") && stem != "lib" && stem != "main").then_some(stem)
        })
    };
    assert_eq!(
        listed("xtask/", 2),
        modules("xtask/src"),
        "xtask/src modules in docs/architecture.md vs on disk"
    );
    assert_eq!(
        listed("  pipeline/", 4),
        modules("crates/pipeline/src"),
        "crates/pipeline/src modules in docs/architecture.md vs on disk"
    );
    let crates = existing("crates", &|p| {
        p.join("Cargo.toml")
            .is_file()
            .then(|| p.file_name().unwrap().to_string_lossy().into_owned())
    });
    let mut in_readme: Vec<String> = block
        .lines()
        .filter(|l| l.starts_with("  ") && !l.starts_with("   "))
        .filter_map(|l| l.split_whitespace().next()?.strip_suffix('/').map(str::to_string))
        .filter(|w| !w.starts_with("src"))
        .collect();
    in_readme.sort();
    assert_eq!(in_readme, crates, "crates in docs/architecture.md vs on disk");
    // The commands directory: every command module named on its lines.
    let commands = existing("xtask/src/commands", &|p| {
        let stem = p.file_stem()?.to_str()?.to_string();
        (stem != "mod").then_some(stem)
    });
    let text: String = block
        .lines()
        .skip_while(|l| !l.contains("src/commands/"))
        .take_while(|l| l.contains("src/commands/") || l.starts_with("                        "))
        .collect::<Vec<_>>()
        .join(" ");
    let named: Vec<&str> = text
        .split(|c: char| c == ',' || c.is_whitespace() || c == ':' || c == '(' || c == ')')
        .collect();
    let missing: Vec<&String> = commands.iter().filter(|c| !named.contains(&c.as_str())).collect();
    assert!(
        missing.is_empty(),
        "command modules docs/architecture.md does not name: {missing:?}"
    );
}

/// The keys a manifest section accepts, read from the code itself: serde's
/// `deny_unknown_fields` error for a probe key lists every field.
fn accepted_keys(toml_with_probe: &str) -> Vec<String> {
    let e = toml::from_str::<spec::manifest::Manifest>(toml_with_probe)
        .expect_err("the probe key is unknown")
        .to_string();
    let list = e
        .split("expected one of ")
        .nth(1)
        .or_else(|| e.split("expected ").nth(1))
        .unwrap_or_else(|| panic!("no list of fields in: {e}"));
    list.split('`').skip(1).step_by(2).map(str::to_string).collect()
}

/// Every key the manifest structs accept is in docs/manifest.md
/// as `` `section.key` ``, so a new key cannot land undocumented.
#[test]
fn every_manifest_key_is_in_the_readme_reference() {
    let readme = std::fs::read_to_string(repo().join("docs/manifest.md")).unwrap();
    let base = "[experiment]\nid = \"x\"\n";
    let sections = [
        ("experiment", "[experiment]\nid = \"x\"\nzz_probe = 1\n".to_string()),
        ("model", format!("{base}[model]\nzz_probe = 1\n")),
        ("grid", format!("{base}[grid]\nzz_probe = 1\n")),
        ("time", format!("{base}[time]\nzz_probe = 1\n")),
        ("initial", format!("{base}[initial]\nzz_probe = 1\n")),
        ("initial.disorder", format!("{base}[initial.disorder]\nzz_probe = 1\n")),
        ("initial.noise", format!("{base}[initial.noise]\nzz_probe = 1\n")),
        ("initial.modes[]", format!("{base}[[initial.modes]]\nzz_probe = 1\n")),
        ("linear", format!("{base}[linear]\nzz_probe = 1\n")),
        ("figure", format!("{base}[figure]\nzz_probe = 1\n")),
        (
            "figure.markers[]",
            format!("{base}[figure]\nkind = \"state-diagram\"\n[[figure.markers]]\nzz_probe = 1\n"),
        ),
    ];
    let mut missing = vec![];
    let mut seen = 0;
    for (path, src) in &sections {
        let keys = accepted_keys(src);
        assert!(keys.len() >= 2, "{path}: read {keys:?}");
        for k in keys {
            seen += 1;
            let entry = format!("`{path}.{k}`");
            if !readme.contains(&entry) {
                missing.push(entry);
            }
        }
    }
    assert!(
        seen > 60,
        "only {seen} keys read: the probe no longer reaches the sections"
    );
    assert!(missing.is_empty(), "manifest keys not in docs/manifest.md: {missing:?}");
}

fn has_word(text: &str, word: &str) -> bool {
    let ident = |c: char| c.is_alphanumeric() || c == '_';
    text.match_indices(word).any(|(k, _)| {
        let before = text[..k].chars().next_back();
        let after = text[k + word.len()..].chars().next();
        !before.is_some_and(ident) && !after.is_some_and(ident)
    })
}

/// No `pub fn`, `pub const` or `pub static` of a library crate is unused
/// outside it: what only the crate itself uses is `pub(crate)`, so a
/// crate's public surface is what others use (by name: a conservative
/// check, a name used elsewhere counts). Types are not checked: one that
/// appears in a public signature must stay `pub` even if nobody names it.
#[test]
fn no_pub_fn_or_const_is_unused_outside_its_crate() {
    let root = repo();
    let mut all: Vec<PathBuf> = vec![];
    for d in ["crates", "xtask", "tests"] {
        rust_files(&root.join(d), &mut all);
    }
    let text: Vec<(PathBuf, String)> = all
        .iter()
        .map(|p| (p.clone(), std::fs::read_to_string(p).unwrap()))
        .collect();
    let mut unused = vec![];
    let mut checked = 0;
    for krate in std::fs::read_dir(root.join("crates")).unwrap() {
        let src = krate.unwrap().path().join("src");
        let outside: String = text
            .iter()
            .filter(|(p, _)| !p.starts_with(&src))
            .map(|(_, t)| t.as_str())
            .collect();
        for (p, t) in text.iter().filter(|(p, _)| p.starts_with(&src)) {
            for (k, line) in t.lines().enumerate() {
                let t = line.trim_start();
                let Some(rest) = ["pub fn ", "pub const ", "pub static "]
                    .iter()
                    .find_map(|p| t.strip_prefix(p))
                else {
                    continue;
                };
                let name: String = rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
                checked += 1;
                if !has_word(&outside, &name) {
                    unused.push(format!(
                        "{}:{}: {name}",
                        p.strip_prefix(&root).unwrap().display(),
                        k + 1
                    ));
                }
            }
        }
    }
    assert!(checked > 100, "only {checked} pub items seen");
    assert!(
        unused.is_empty(),
        "pub but used only inside their crate (make them pub(crate)):\n{}",
        unused.join("\n")
    );
}

/// Comments say why, not which tracker issue asked for a thing: a reader of
/// the repository cannot look an "issue 11, item 6" up.
#[test]
fn no_comment_cites_a_tracker_issue() {
    let mut found = vec![];
    for dir in ["crates", "xtask", "tests"] {
        rust_files(&repo().join(dir), &mut found);
    }
    let mut cites = vec![];
    for f in &found {
        let text = std::fs::read_to_string(f).unwrap();
        for (i, line) in text.lines().enumerate() {
            let l = line.trim_start();
            let words: Vec<&str> = l.split_whitespace().collect();
            let cites_issue = words.windows(2).any(|w| {
                w[0].trim_start_matches('(').eq_ignore_ascii_case("issue")
                    && w[1].starts_with(|c: char| c.is_ascii_digit())
            });
            if l.starts_with("//") && cites_issue {
                cites.push(format!("{}:{}: {l}", f.display(), i + 1));
            }
        }
    }
    assert!(
        cites.is_empty(),
        "comments citing an issue number:\n{}",
        cites.join("\n")
    );
}

/// The lengths of the functions in `src` (Rust source): `(name, first line,
/// lines)` for every `fn` with a body outside `#[cfg(test)]` modules. Braces
/// are counted outside strings, raw strings, char literals and comments, so
/// a `"{"` in a format string does not end a function early.
fn function_lengths(src: &str) -> Vec<(String, usize, usize)> {
    let b = src.as_bytes();
    // Byte offsets of the braces that count, with their line numbers.
    let mut braces: Vec<(usize, u8, usize)> = vec![];
    let (mut i, mut line) = (0, 1);
    while i < b.len() {
        match b[i] {
            b'\n' => line += 1,
            b'/' if b.get(i + 1) == Some(&b'/') => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            b'/' if b.get(i + 1) == Some(&b'*') => {
                while i + 1 < b.len() && !(b[i] == b'*' && b[i + 1] == b'/') {
                    line += usize::from(b[i] == b'\n');
                    i += 1;
                }
                i += 2;
                continue;
            }
            b'r' if matches!(b.get(i + 1), Some(b'#') | Some(b'"'))
                && (i == 0 || !b[i - 1].is_ascii_alphanumeric()) =>
            {
                let hashes = b[i + 1..].iter().take_while(|&&c| c == b'#').count();
                if b.get(i + 1 + hashes) == Some(&b'"') {
                    let close: Vec<u8> = std::iter::once(b'"').chain(std::iter::repeat_n(b'#', hashes)).collect();
                    i += 2 + hashes;
                    while i < b.len() && !b[i..].starts_with(&close) {
                        line += usize::from(b[i] == b'\n');
                        i += 1;
                    }
                    i += close.len();
                    continue;
                }
            }
            b'"' => {
                i += 1;
                while i < b.len() && b[i] != b'"' {
                    line += usize::from(b[i] == b'\n');
                    i += if b[i] == b'\\' { 2 } else { 1 };
                }
            }
            // A char literal ('{', '\n', '\''), not a lifetime ('a).
            b'\'' => {
                if b.get(i + 1) == Some(&b'\\') {
                    i += 2;
                    while i < b.len() && b[i] != b'\'' {
                        i += 1;
                    }
                } else if let Some(c) = src[i + 1..].chars().next() {
                    if src[i + 1 + c.len_utf8()..].starts_with('\'') {
                        i += 1 + c.len_utf8();
                    }
                }
            }
            c @ (b'{' | b'}') => braces.push((i, c, line)),
            _ => {}
        }
        i += 1;
    }
    let mut out = vec![];
    let lines: Vec<&str> = src.lines().collect();
    let mut k = 0;
    for (n, l) in lines.iter().enumerate() {
        let t = l.trim_start();
        if t.starts_with("#[cfg(test)]") {
            break;
        }
        let Some(at) = t.find("fn ").filter(|&a| {
            let head = &t[..a];
            head.is_empty()
                || head
                    .split_whitespace()
                    .all(|w| ["pub", "pub(crate)", "pub(super)", "const", "unsafe", "async"].contains(&w))
        }) else {
            continue;
        };
        let name: String = t[at + 3..]
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        // The body opens at the first counted brace on or after this line.
        while k < braces.len() && braces[k].2 < n + 1 {
            k += 1;
        }
        let Some(&(_, b'{', _)) = braces.get(k) else { continue };
        let mut depth = 0;
        for &(_, c, end_line) in &braces[k..] {
            depth += if c == b'{' { 1 } else { -1 };
            if depth == 0 {
                out.push((name.clone(), n + 1, end_line - n));
                break;
            }
        }
    }
    out
}

/// No function outside tests is longer than 100 lines: a longer one is
/// several steps that want names of their own.
#[test]
fn no_function_outside_tests_is_over_100_lines() {
    let mut files = vec![];
    for d in ["crates", "xtask"] {
        rust_files(&repo().join(d), &mut files);
    }
    let mut long = vec![];
    for p in files
        .iter()
        .filter(|p| !p.components().any(|c| c.as_os_str() == "tests"))
    {
        for (name, first, n) in function_lengths(&std::fs::read_to_string(p).unwrap()) {
            if n > 100 {
                long.push(format!(
                    "{}:{first}: {name} ({n} lines)",
                    p.strip_prefix(repo()).unwrap().display()
                ));
            }
        }
    }
    assert!(long.is_empty(), "functions over 100 lines:\n{}", long.join("\n"));
}

#[test]
fn function_lengths_skip_braces_in_strings_and_chars() {
    let src = "fn a() {\n    let s = \"{{\";\n    let c = '{';\n    let r = r#\"}\"#;\n    // }\n}\nfn b<'x>(v: &'x str) -> &'x str {\n    v\n}\n";
    assert_eq!(
        function_lengths(src),
        vec![("a".to_string(), 1, 6), ("b".to_string(), 7, 3)]
    );
}

/// A resolved experiment keeps its points in `Resolved::points`, each with
/// its hash and label; `Resolved::experiment.points` is empty. Reading it
/// (on one line or split over several, as rustfmt writes long chains)
/// would silently see no points: only `resolved.rs`, which empties it, may.
#[test]
fn nothing_reads_the_emptied_points_of_a_resolved_experiment() {
    let mut files = vec![];
    for d in ["crates/pipeline", "xtask"] {
        rust_files(&repo().join(d), &mut files);
    }
    let mut found = vec![];
    for p in files.iter().filter(|p| !p.ends_with("resolved.rs")) {
        let text = std::fs::read_to_string(p).unwrap();
        let squeezed: String = text.split_whitespace().collect();
        let mut at = 0;
        while let Some(i) = squeezed[at..].find("experiment.points") {
            found.push(format!(
                "{}: …{}…",
                p.strip_prefix(repo()).unwrap().display(),
                &squeezed[(at + i).saturating_sub(30)..at + i + 17]
            ));
            at += i + 17;
        }
    }
    assert!(found.is_empty(), "reads of experiment.points:\n{}", found.join("\n"));
}
