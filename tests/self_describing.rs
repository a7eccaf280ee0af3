//! Result files anyone can open. Every dataset of every
//! kind says what it is (`long_name`) and in what (`units`); `/fields/*`,
//! the series and the lines carry dimension scales; counts are integers
//! and flags booleans. And files of format 2 (`tests/fixtures/format2/`,
//! written by the code before this change) still read, through the same
//! typed readers, exactly like the same runs written now.

use hdf5::types::TypeDescriptor;
use model::Field;
use results::linear::{LinearMode, Spectrum, StabilityMap};
use results::simulation::Run;
use std::path::{Path, PathBuf};
use store::ResultReader;
use workspace_tests::{repo, scratch, Scratch};

const KINDS: [&str; 4] = ["simulation", "linear-stability-map", "linear-spectrum", "linear-mode"];

fn format2(kind: &str) -> PathBuf {
    repo().join("tests/fixtures/format2").join(format!("{kind}.h5"))
}

/// Runs `tests/fixtures/format2/<kind>.toml` now; the result file.
fn run_now(s: &Scratch, kind: &str) -> PathBuf {
    let m = repo().join("tests/fixtures/format2").join(format!("{kind}.toml"));
    PathBuf::from(s.cli(&["run", m.to_str().unwrap()]).ok().stdout.trim())
}

/// Every dataset under `g`, with its path.
fn datasets(g: &hdf5::Group, at: &str, out: &mut Vec<(String, hdf5::Dataset)>) {
    for n in g.member_names().unwrap() {
        let path = format!("{at}/{n}");
        if let Ok(d) = g.dataset(&n) {
            out.push((path, d));
        } else if let Ok(sub) = g.group(&n) {
            datasets(&sub, &path, out);
        }
    }
}

fn str_attr(d: &hdf5::Dataset, name: &str) -> Option<String> {
    let v: hdf5::types::VarLenUnicode = d.attr(name).ok()?.read_scalar().ok()?;
    Some(v.as_str().to_string())
}

fn type_of(f: &hdf5::File, name: &str) -> TypeDescriptor {
    f.attr(name).unwrap().dtype().unwrap().to_descriptor().unwrap()
}

fn scales(r: &ResultReader, path: &str) -> Vec<Vec<String>> {
    r.scales_of(path).unwrap()
}

#[test]
fn every_dataset_of_every_kind_is_described_scaled_and_typed() {
    let s = scratch![];
    for kind in KINDS {
        let path = run_now(&s, kind);
        let f = store::open_h5(&path, store::H5Mode::Read).unwrap();
        let mut all = vec![];
        datasets(&f, "", &mut all);
        // A single mode is attributes only.
        assert_eq!(all.is_empty(), kind == "linear-mode", "{kind}: {} datasets", all.len());
        for (p, d) in &all {
            let long = str_attr(d, "long_name").unwrap_or_default();
            let units = str_attr(d, "units").unwrap_or_default();
            assert!(
                long.len() > 3 && !units.is_empty(),
                "{kind} {p}: long_name {long:?}, units {units:?}"
            );
        }
        for a in ["threads", "numerics_version", "format_version"] {
            assert!(
                matches!(type_of(&f, a), TypeDescriptor::Unsigned(_)),
                "{kind}: {a} is {:?}",
                type_of(&f, a)
            );
        }
        assert_eq!(type_of(&f, "git_dirty"), TypeDescriptor::Boolean, "{kind}");
        let r = ResultReader::open(&path).unwrap();
        assert_eq!(r.format_version().unwrap(), store::FORMAT_VERSION);
        assert!(r.attr_str("units_convention").unwrap().contains("docs/model.md"));
        match kind {
            "simulation" => {
                for a in ["nz", "ns", "steps", "rejected_steps"] {
                    assert!(matches!(type_of(&f, a), TypeDescriptor::Unsigned(_)), "{a}");
                }
                assert_eq!(type_of(&f, "adaptive"), TypeDescriptor::Boolean);
                assert_eq!(type_of(&f, "resumed"), TypeDescriptor::Boolean);
                for fld in Field::ALL {
                    assert_eq!(
                        scales(&r, &format!("fields/{}", fld.name())),
                        [["/fields/time"], ["/fields/z"], ["/fields/s"]],
                        "{}",
                        fld.name()
                    );
                }
                assert_eq!(scales(&r, "series/w_rms"), [["/series/time"]]);
                assert_eq!(scales(&r, "lines/w_savg"), [["/lines/time"], ["/lines/z"]]);
                assert_eq!(scales(&r, "lines/q2_z0"), [["/lines/time"], ["/lines/s"]]);
                assert_eq!(
                    scales(&r, "modes/director_re"),
                    [["/modes/time"], ["/modes/m"], ["/modes/n"]]
                );
                for g in ["lines", "modes"] {
                    let t = r.array_1d(&format!("{g}/time")).unwrap();
                    assert_eq!(bits(&t), bits(&r.array_1d("series/time").unwrap()), "/{g}/time");
                }
                assert!(
                    !r.has_dataset("time") && !r.has_dataset("grid/z"),
                    "format 5 has no root /time or /grid"
                );
                let units = |p: &str| str_attr(&f.dataset(p).unwrap(), "units").unwrap();
                assert_eq!(units("fields/w"), "length");
                assert_eq!(units("fields/q1"), "1");
                assert_eq!(units("series/psi_mean"), "rad");
                assert_eq!(units("series/dissipation"), "energy/time");
            }
            "linear-stability-map" => {
                let d = f.dataset("onset/closed_form_applies").unwrap();
                assert_eq!(d.dtype().unwrap().to_descriptor().unwrap(), TypeDescriptor::Boolean);
                assert_eq!(scales(&r, "sigma_max"), [["/psi"], ["/zeta_abs"]]);
                assert_eq!(scales(&r, "onset/zeta_c"), [["/psi"]]);
            }
            "linear-spectrum" => assert_eq!(scales(&r, "sigma_at_k_star"), [["/phi"]]),
            "linear-mode" => assert!(matches!(type_of(&f, "n"), TypeDescriptor::Integer(_))),
            _ => unreachable!(),
        }
        // The digest covers the new attributes and the scales: intact.
        let store = store::Store::open(&s.path("cache")).unwrap();
        let hash = r.attr_str("hash").unwrap();
        assert_eq!(store.verify(&hash), store::Verification::Intact, "{kind}");
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn same_simulation(old: &Path, new: &Path) {
    let (ro, rn) = (ResultReader::open(old).unwrap(), ResultReader::open(new).unwrap());
    assert_eq!(ro.format_version().unwrap(), 2, "the fixture is a format-2 file");
    let (o, n) = (Run::open(&ro).unwrap(), Run::open(&rn).unwrap());
    assert_eq!(o.attrs, n.attrs, "run attributes");
    assert_eq!(bits(o.times()), bits(n.times()));
    for k in 0..o.times().len() as isize {
        for f in Field::ALL {
            assert_eq!(
                bits(&o.frame(f, k).unwrap()),
                bits(&n.frame(f, k).unwrap()),
                "{} frame {k}",
                f.name()
            );
        }
    }
    let (so, sn) = (o.series().unwrap(), n.series().unwrap());
    for ((q, a), (_, b)) in so.named().zip(sn.named()) {
        assert_eq!(bits(a), bits(b), "series {}", q.name);
    }
    for (name, _) in model::diagnostics::LINES {
        assert_eq!(
            bits(&o.line(name).unwrap()),
            bits(&n.line(name).unwrap()),
            "line {name}"
        );
    }
    // Format 2 said `resumed_from_step = −1` and `tolerance = −1`.
    assert_eq!(o.outcome().unwrap(), n.outcome().unwrap());
    assert_eq!(o.outcome().unwrap().resumed_from_step, None);
    assert_eq!(o.attrs.time.tolerance, None);
    // And `git_dirty` was a string.
    ro.attr_bool("git_dirty").unwrap();
}

#[test]
fn format_2_files_read_like_the_same_runs_written_now() {
    let s = scratch![];
    for kind in KINDS {
        let (old, new) = (format2(kind), run_now(&s, kind));
        let (ro, rn) = (ResultReader::open(&old).unwrap(), ResultReader::open(&new).unwrap());
        assert_eq!(ro.attr_str("hash").unwrap(), rn.attr_str("hash").unwrap(), "{kind}");
        assert_eq!(ro.attr_u64("threads").unwrap() as f64, ro.attr_f64("threads").unwrap());
        match kind {
            "simulation" => same_simulation(&old, &new),
            "linear-stability-map" => {
                assert_eq!(StabilityMap::read(&ro).unwrap(), StabilityMap::read(&rn).unwrap())
            }
            "linear-spectrum" => assert_eq!(Spectrum::read(&ro).unwrap(), Spectrum::read(&rn).unwrap()),
            "linear-mode" => assert_eq!(LinearMode::read(&ro).unwrap(), LinearMode::read(&rn).unwrap()),
            _ => unreachable!(),
        }
    }
}

/// A cache of format-2 files is used as it is: no recomputation, and the
/// pipeline's analysis reads it.
#[test]
fn a_format_2_cache_is_used_without_recomputing() {
    let s = scratch![];
    let store = store::Store::open(&s.path("cache")).unwrap();
    let hash = ResultReader::open(&format2("simulation"))
        .unwrap()
        .attr_str("hash")
        .unwrap();
    std::fs::copy(format2("simulation"), store.path_of(&hash)).unwrap();
    assert_eq!(store.verify(&hash), store::Verification::Intact);
    let m = repo().join("tests/fixtures/format2/simulation.toml");
    let out = s.cli(&["run", m.to_str().unwrap(), "--json", "--analyse"]).ok();
    let runs: serde_json::Value = serde_json::from_str(&out.stdout).unwrap();
    let runs = &runs["runs"];
    assert_eq!(runs[0]["status"], "cached", "{}", out.stdout);
    assert!(
        runs[0]["analysis"]["classification"]["state"].is_string(),
        "{}",
        out.stdout
    );
}

/// xarray's `h5netcdf` engine opens `/fields`, `/series`, `/lines` and
/// `/modes` of a fresh result on their own, with labelled dimensions whose
/// coordinates are the group's own scales (`tests/xarray/open_with_xarray.py`).
/// `make test` installs xarray and h5netcdf into `target/test-python`;
/// without them this test says so and skips.
#[test]
fn xarray_opens_every_group_of_a_simulation() {
    let s = scratch![];
    let path = run_now(&s, "simulation");
    let Some(said) = workspace_tests::run_test_python("xarray/open_with_xarray.py", &[&path], "xarray, h5netcdf")
    else {
        return;
    };
    assert!(
        said.contains("/fields:") && said.contains("/lines:") && said.ends_with("OK\n"),
        "{said}"
    );
}
