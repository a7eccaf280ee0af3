//! Nothing wrong is ever served (issue 11): cached results are checked
//! against their content digest on the way to use, and a damaged one is
//! moved aside, reported and recomputed — never drawn from; `verify` checks
//! the whole cache.

use std::path::{Path, PathBuf};
use store::ResultReader;
use workspace_tests::scratch;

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

fn rw(p: &Path) -> hdf5::File {
    hdf5::File::with_options()
        .with_fapl(|f| f.fclose_degree(hdf5::file::FileCloseDegree::Strong))
        .open_rw(p)
        .unwrap()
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
        ("a value of /series/w_rms", |p| {
            let f = rw(p);
            let d = f.dataset("series/w_rms").unwrap();
            let mut v = d.read_raw::<f64>().unwrap();
            v[3] *= 1.0001;
            d.write_raw(&v).unwrap();
        }),
        ("the steps attribute", |p| {
            rw(p).attr("steps").unwrap().write_scalar(&1.0f64).unwrap();
        }),
        ("a byte in a compressed chunk of /fields/w", |p| {
            // The frames are most of the file.
            let mut b = std::fs::read(p).unwrap();
            let k = b.len() * 2 / 3;
            b[k] ^= 0x10;
            std::fs::write(p, b).unwrap();
        }),
        ("the /fields/w dataset deleted", |p| {
            rw(p).unlink("fields/w").unwrap();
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
    rw(&path).attr("steps").unwrap().write_scalar(&1.0f64).unwrap();
    let r = s.cli(&["verify", "--json"]);
    assert_eq!(r.code, 1, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(v[0]["state"], "damaged");
    assert!(!path.exists() && Path::new(v[0]["moved_to"].as_str().unwrap()).is_file());
    // A format-1 file (no digest) is legacy until adopted.
    s.cli(&["reproduce-figure", "tiny"]).ok();
    rw(&path).delete_attr("content_digest").unwrap();
    assert_eq!(s.cli(&["verify"]).code, 1);
    let adopted = s.cli(&["verify", "--adopt"]).ok();
    assert!(adopted.stdout.starts_with("adopted"), "{}", adopted.stdout);
    assert!(s.cli(&["verify"]).ok().stdout.starts_with("intact"));
}
