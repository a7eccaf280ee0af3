//! Nothing wrong is ever served: cached results are checked
//! against their content digest on the way to use, and a damaged one is
//! moved aside, reported and recomputed — never drawn from; `verify` checks
//! the whole cache.

use std::path::{Path, PathBuf};
use store::ResultReader;
use workspace_tests::{open_rw, scratch, tamper_w_rms};

/// A small simulation with a figure (a kymograph).
const SIM: &str = r#"
[experiment]
id = "tiny"
title = "a tiny run"

[model]
zeta = -0.04
lambda = -0.05
pressure = 0.0

[grid]
nz = 32
ns = 64
lz = 64.0

[time]
scheme = "fd2-euler"
dt = 0.2
t_end = 400.0
save_every = 100.0
series_every = 10.0

[initial]
director_deg = 45.0
noise = { fields = ["w"], amplitude = 1e-3, seed = 1 }

[figure]
kind = "kymograph"
"#;

fn result_of(s: &workspace_tests::Scratch) -> PathBuf {
    std::fs::read_dir(s.path("cache/runs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|x| x == "h5"))
        .expect("a result")
}

/// Every dataset of a result as bit patterns.
fn series(p: &Path) -> Vec<u64> {
    let r = ResultReader::open(p).unwrap();
    ["series/w_rms", "series/psi_mean", "fields/w"]
        .iter()
        .flat_map(|n| r.array(n).unwrap().1.into_iter().map(f64::to_bits))
        .collect()
}

#[test]
fn a_tampered_result_is_moved_aside_and_recomputed_not_drawn_from() {
    let s = scratch![];
    std::fs::write(s.manifest("tiny.toml"), SIM).unwrap();
    s.cli(&["reproduce-figure", "tiny"]).ok();
    let path = result_of(&s);
    let good = series(&path);
    type Tamper = (&'static str, fn(&Path));
    let tampers: [Tamper; 4] = [
        ("a value of /series/w_rms", tamper_w_rms),
        ("the steps attribute", |p| {
            open_rw(p).attr("steps").unwrap().write_scalar(&1.0f64).unwrap();
        }),
        ("a byte in a compressed chunk of /fields/w", |p| {
            // The frames are most of the file.
            let mut b = std::fs::read(p).unwrap();
            let k = b.len() * 2 / 3;
            b[k] ^= 0x10;
            std::fs::write(p, b).unwrap();
        }),
        ("the /fields/w dataset deleted", |p| {
            open_rw(p).unlink("fields/w").unwrap();
        }),
    ];
    for (what, tamper) in tampers {
        tamper(&path);
        // `status` stays cheap: it does not read the file.
        assert!(s.cli(&["status", "tiny"]).ok().stdout.contains("cached"), "{what}");
        // Drawing needs the result: it is checked, moved aside, recomputed.
        std::fs::remove_dir_all(s.path("figures")).unwrap();
        let r = s.cli(&["reproduce-figure", "tiny"]);
        assert_eq!(r.code, 0, "{what}: {}", r.stderr);
        assert!(
            r.stderr.contains("moved aside to") && r.stderr.contains("recomputing it"),
            "{what}: {}",
            r.stderr
        );
        assert_eq!(series(&path), good, "{what}: the recomputed result is the original");
        assert!(s.path("figures/tiny.png").is_file(), "{what}");
    }
    let moved = std::fs::read_dir(s.path("cache/quarantine"))
        .unwrap()
        .filter(|e| e.as_ref().unwrap().path().extension().is_some_and(|x| x == "h5"))
        .count();
    assert_eq!(moved, 4, "every damaged file kept in the quarantine");
}

#[test]
fn verify_checks_the_whole_cache() {
    let s = scratch![];
    std::fs::write(s.manifest("tiny.toml"), SIM).unwrap();
    s.cli(&["reproduce-figure", "tiny"]).ok();
    let ok = s.cli(&["verify"]).ok();
    assert!(ok.stdout.starts_with("intact"), "{}", ok.stdout);
    let path = result_of(&s);
    open_rw(&path).attr("steps").unwrap().write_scalar(&1.0f64).unwrap();
    let r = s.cli(&["verify", "--json"]);
    assert_eq!(r.code, 1, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(v["results"][0]["state"], "damaged");
    assert!(!path.exists() && Path::new(v["results"][0]["moved_to"].as_str().unwrap()).is_file());
    // A format-1 file (no digest) is legacy until adopted.
    s.cli(&["reproduce-figure", "tiny"]).ok();
    open_rw(&path).delete_attr("content_digest").unwrap();
    assert_eq!(s.cli(&["verify"]).code, 1);
    let adopted = s.cli(&["verify", "--adopt"]).ok();
    assert!(adopted.stdout.starts_with("adopted"), "{}", adopted.stdout);
    assert!(s.cli(&["verify"]).ok().stdout.starts_with("intact"));
}

/// A manifest, and 3 s later a sweep one of whose points
/// has the same hash. The second process waits for the first's lock, finds
/// the shared result cached and does not compute or replace it.
#[test]
fn a_hash_being_computed_elsewhere_is_waited_for_not_computed_twice() {
    let s = scratch![];
    // Long enough that the first is still computing when the second starts
    // (3 s after the first's work directory appears): at t_end = 8000 the
    // vectorised kernel finished it in 2.4 s on one thread, and the
    // second then found the result cached instead of waiting for it.
    let single = SIM
        .replace("t_end = 400.0", "t_end = 40000.0")
        .replace("[figure]\nkind = \"kymograph\"\n", "");
    let sweep = format!("{single}\n[sweep]\nlambda = [-0.05, 0.01]\n").replace("id = \"tiny\"", "id = \"tiny-sweep\"");
    std::fs::write(s.path("one.toml"), &single).unwrap();
    std::fs::write(s.path("two.toml"), &sweep).unwrap();
    let bin = env!("CARGO_BIN_EXE_active-shell");
    let cache = s.path("cache");
    let first = std::process::Command::new(bin)
        .args(["--cache-dir", cache.to_str().unwrap(), "--threads", "1", "run"])
        .arg(s.path("one.toml"))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Until the first has started computing (its work directory exists).
    let t0 = std::time::Instant::now();
    while !std::fs::read_dir(cache.join("runs"))
        .map(|d| {
            d.filter_map(|e| e.ok())
                .any(|e| e.file_name().to_string_lossy().ends_with(".work"))
        })
        .unwrap_or(false)
    {
        assert!(t0.elapsed() < std::time::Duration::from_secs(60));
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_secs(3));
    let second = std::process::Command::new(bin)
        .args([
            "--cache-dir",
            cache.to_str().unwrap(),
            "--threads",
            "1",
            "run",
            "--json",
        ])
        .arg(s.path("two.toml"))
        .output()
        .unwrap();
    let first = first.wait_with_output().unwrap();
    assert!(first.status.success(), "{}", String::from_utf8_lossy(&first.stderr));
    let err = String::from_utf8_lossy(&second.stderr);
    assert!(second.status.success(), "{err}");
    assert!(err.contains("another process is computing it; waiting"), "{err}");
    let rows: serde_json::Value = serde_json::from_slice(&second.stdout).unwrap();
    let shared = rows["runs"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["label"] == "lambda=-0.05")
        .unwrap();
    assert_eq!(shared["status"], "cached", "{rows}");
    // The committed file is the first process's: written once.
    let r = ResultReader::open(Path::new(shared["path"].as_str().unwrap())).unwrap();
    assert_eq!(
        r.attr_str("manifest_path").unwrap(),
        s.path("one.toml").to_str().unwrap()
    );
}

/// `gc` refuses an empty catalog, keeps what studies
/// reach, moves the unreachable to a trash that `--purge` empties, and
/// clears the debris of killed processes.
#[test]
fn gc_refuses_an_empty_catalog_keeps_studies_and_trashes_the_rest() {
    let s = scratch![];
    std::fs::write(s.manifest("tiny.toml"), SIM).unwrap();
    let study = SIM
        .replace("id = \"tiny\"", "id = \"study-tiny\"")
        .replace("lambda = -0.05", "lambda = 0.01")
        .replace("[figure]\nkind = \"kymograph\"\n", "");
    std::fs::create_dir_all(s.path("experiments/studies")).unwrap();
    std::fs::write(s.path("experiments/studies/tiny.toml"), &study).unwrap();
    s.cli(&["reproduce-figure", "tiny"]).ok();
    s.cli(&["run", s.path("experiments/studies/tiny.toml").to_str().unwrap()])
        .ok();
    let cached = |s: &workspace_tests::Scratch| {
        std::fs::read_dir(s.path("cache/runs"))
            .unwrap()
            .filter(|e| e.as_ref().unwrap().path().extension().is_some_and(|x| x == "h5"))
            .count()
    };
    assert_eq!(cached(&s), 2);
    // Debris: an orphaned partial and the work directory of a committed hash.
    let hash = result_of(&s).file_stem().unwrap().to_string_lossy().into_owned();
    std::fs::write(s.path(&format!("cache/runs/.{hash}.99999.1.partial")), vec![0u8; 1000]).unwrap();
    std::fs::create_dir_all(s.path(&format!("cache/runs/.{hash}.work/frames"))).unwrap();
    // An empty experiments directory: refused, nothing touched.
    std::fs::create_dir_all(s.path("empty")).unwrap();
    let r = std::process::Command::new(env!("CARGO_BIN_EXE_active-shell"))
        .args(["--experiments", s.path("empty").to_str().unwrap()])
        .args(["--cache-dir", s.path("cache").to_str().unwrap(), "gc"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{err}");
    assert!(err.contains("no manifest under") && err.contains("refusing"), "{err}");
    assert_eq!(cached(&s), 2);
    // A manifest that fails to load: refused too.
    std::fs::write(
        s.path("experiments/studies/bad.toml"),
        "[experiment]\nid = \"x\"\nzzz = 1\n",
    )
    .unwrap();
    let r = s.cli(&["gc"]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("refusing"), "{}", r.stderr);
    std::fs::remove_file(s.path("experiments/studies/bad.toml")).unwrap();
    // Studies are reachable: nothing unreachable; the debris goes.
    let r = s.cli(&["gc"]).ok();
    assert!(
        r.stdout.contains("2 cached results kept; 0 unreachable") && r.stdout.contains("2 debris"),
        "{}",
        r.stdout
    );
    assert_eq!(cached(&s), 2);
    assert!(!s.path(&format!("cache/runs/.{hash}.work")).exists());
    // Without the study it is unreachable: moved to the trash, then purged.
    std::fs::remove_file(s.path("experiments/studies/tiny.toml")).unwrap();
    let r = s.cli(&["gc"]).ok();
    assert!(
        r.stdout.contains("1 unreachable") && r.stdout.contains("moved to"),
        "{}",
        r.stdout
    );
    assert_eq!(cached(&s), 1);
    assert!(s.path("cache/trash").is_dir());
    let r = s.cli(&["gc", "--purge"]).ok();
    assert!(r.stdout.contains("trash emptied"), "{}", r.stdout);
    assert!(!s.path("cache/trash").exists());
}

/// From the command line: a hostile profile name,
/// a manifest that is a path to /dev/zero, deeply nested TOML and a grid
/// beyond the machine's memory are refused with one short error, write
/// nothing, and write nothing outside the given directories.
#[test]
fn hostile_inputs_are_refused_with_short_errors_and_write_nothing() {
    let s = scratch![];
    std::fs::write(s.manifest("tiny.toml"), SIM).unwrap();
    let outside: Vec<_> = std::fs::read_dir(s.path(""))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    let check = |r: workspace_tests::Run, what: &str, says: &str| {
        assert_eq!(r.code, 2, "{what}: {}", r.stderr);
        assert!(r.stderr.contains(says), "{what}: {}", r.stderr);
        assert!(r.stderr.lines().all(|l| l.len() < 700), "{what}: a long error line");
    };
    for profile in ["../../../escaped", "/tmp/escaped", "..", "a/b"] {
        check(
            s.cli(&["reproduce-figure", "tiny", "--profile", profile]),
            profile,
            "a profile name names a directory",
        );
    }
    let zero = s.path("zero.toml");
    std::os::unix::fs::symlink("/dev/zero", &zero).unwrap();
    check(
        s.cli(&["run", zero.to_str().unwrap()]),
        "/dev/zero",
        "not a regular file (a device)",
    );
    let deep = s.path("deep.toml");
    std::fs::write(&deep, format!("a = {}1{}\n", "[".repeat(50_000), "]".repeat(50_000))).unwrap();
    let r = s.cli(&["run", deep.to_str().unwrap()]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.lines().all(|l| l.len() < 700),
        "deep nesting: {} bytes of error",
        r.stderr.len()
    );
    let huge = s.path("huge.toml");
    std::fs::write(&huge, "[experiment]\nid = \"huge\"\n[grid]\nnz = 100000\nns = 100000\n").unwrap();
    check(
        s.cli(&["run", huge.to_str().unwrap()]),
        "huge grid",
        "of memory; this machine has",
    );
    // Nothing new anywhere but the scratch's own files.
    let now: Vec<_> = std::fs::read_dir(s.path(""))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    let new: Vec<_> = now.iter().filter(|p| !outside.contains(p)).collect();
    assert!(
        new.iter()
            .all(|p| ["zero.toml", "deep.toml", "huge.toml"].iter().any(|n| p.ends_with(n))),
        "{new:?}"
    );
    assert!(!s.path("cache").exists() && !s.path("figures").exists());
    assert!(!std::path::Path::new("/tmp/escaped").exists());
}

/// SIGINT and SIGTERM during a run end it with a
/// checkpoint, "interrupted at t = …; rerun to resume" and exit 130 / 143,
/// leaving no temporary files; the rerun resumes.
#[test]
fn a_signal_checkpoints_says_where_and_exits_with_the_shells_code() {
    for (sig, code) in [(libc::SIGINT, 130), (libc::SIGTERM, 143)] {
        let s = scratch![];
        let long = SIM.replace("t_end = 400.0", "t_end = 20000.0");
        std::fs::write(s.path("long.toml"), &long).unwrap();
        let child = std::process::Command::new(env!("CARGO_BIN_EXE_active-shell"))
            .args([
                "--cache-dir",
                s.path("cache").to_str().unwrap(),
                "--threads",
                "1",
                "run",
            ])
            .arg(s.path("long.toml"))
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let frames = |s: &workspace_tests::Scratch| {
            std::fs::read_dir(s.path("cache/runs"))
                .into_iter()
                .flatten()
                .filter_map(|e| e.ok())
                .filter(|e| e.file_name().to_string_lossy().ends_with(".work"))
                .map(|e| std::fs::read_dir(e.path().join("frames")).map_or(0, |d| d.count()))
                .sum::<usize>()
        };
        let t0 = std::time::Instant::now();
        while frames(&s) < 3 {
            assert!(t0.elapsed() < std::time::Duration::from_secs(120), "no progress");
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
        // SAFETY: kill(2) on our own child.
        unsafe { libc::kill(child.id() as i32, sig) };
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{err}");
        assert!(
            err.contains("interrupted at t = ") && err.contains("rerun to resume"),
            "{err}"
        );
        let names: Vec<String> = std::fs::read_dir(s.path("cache/runs"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert!(names.iter().all(|n| !n.contains(".partial")), "{names:?}");
        let work = names
            .iter()
            .find(|n| n.ends_with(".work"))
            .expect("a work directory to resume");
        assert!(s.path(&format!("cache/runs/{work}/checkpoint.bin")).is_file());
    }
}
