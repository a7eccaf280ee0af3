//! Simulation runs through the CLI: the run-file layout, resuming after
//! SIGKILL bit-identically (a real child process, killed twice), blow-ups
//! recorded as failures, and what enters the hash.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use store::ResultReader;
use workspace_tests::scratch;

fn manifest(t_end: f64, dt: f64, extra: &str) -> String {
    manifest_with(t_end, dt, extra, "fd2-euler")
}

fn manifest_with(t_end: f64, dt: f64, extra: &str, scheme: &str) -> String {
    format!(
        "[experiment]\nid = \"sim\"\n\n[model]\nzeta = -0.04\nlambda = 0.01\n\n[grid]\nnz = 64\nns = 128\nlz = 64.0\n\n\
         [time]\nscheme = \"{scheme}\"\ndt = {dt}\nt_end = {t_end}\nsave_every = 50.0\n{extra}\n\n\
         [initial]\ndirector_deg = 45.0\nnoise = {{ fields = [\"w\", \"q2\"], amplitude = 1e-3, seed = 11 }}\n"
    )
}

/// The kymograph lines a run file holds (model::diagnostics::LINES).
fn model_lines() -> Vec<&'static str> {
    vec![
        "q1_savg", "q2_savg", "w_savg", "q1_s0", "q2_s0", "w_s0", "q1_zavg", "q2_zavg", "w_zavg", "q1_z0", "q2_z0",
        "w_z0",
    ]
}

fn json(s: &str) -> serde_json::Value {
    serde_json::from_str(s).unwrap_or_else(|e| panic!("not JSON ({e}): {s}"))
}

fn run_path(out: &str) -> PathBuf {
    PathBuf::from(json(out)["runs"][0]["path"].as_str().unwrap())
}

/// Every dataset of a run file, as bit patterns.
fn contents(p: &Path) -> Vec<(String, Vec<u64>)> {
    let r = ResultReader::open(p).unwrap();
    let mut names: Vec<String> = ["fields/time", "fields/z", "fields/s"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    names.extend(["u", "v", "w", "q1", "q2"].iter().map(|f| format!("fields/{f}")));
    names.extend(
        [
            "time",
            "free_energy",
            "dissipation",
            "w_mean",
            "w_rms",
            "psi_mean",
            "trq2_mean",
            "phi_w",
            "w_anisotropy",
            "mean_order",
            "uniformity",
        ]
        .iter()
        .map(|c| format!("series/{c}")),
    );
    names.extend(model_lines().into_iter().map(|l| format!("lines/{l}")));
    names
        .into_iter()
        .map(|n| {
            let d = r.array(&n).unwrap().1.iter().map(|x| x.to_bits()).collect();
            (n, d)
        })
        .collect()
}

#[test]
fn run_file_layout_and_xdmf_sidecar() {
    let s = scratch![];
    let m = s.path("sim.toml");
    std::fs::write(&m, manifest(200.0, 0.1, "")).unwrap();
    let out = s.cli(&["run", m.to_str().unwrap(), "--json"]).ok();
    let path = run_path(&out.stdout);
    let r = ResultReader::open(&path).unwrap();
    // Frames at t = 0, every save_every, and t_end.
    assert_eq!(r.array_1d("fields/time").unwrap(), vec![0.0, 50.0, 100.0, 150.0, 200.0]);
    for f in ["u", "v", "w", "q1", "q2"] {
        assert_eq!(r.array(&format!("fields/{f}")).unwrap().0, vec![5, 64, 128], "{f}");
    }
    assert_eq!(r.array_1d("fields/z").unwrap().len(), 64);
    assert_eq!(
        r.array_1d("fields/s").unwrap()[1],
        2.0 * std::f64::consts::PI * 100.0 / 128.0
    );
    // Initial frame: the uniform director at 45° (noise is on w and q2 only).
    let q1 = r.frame("fields/q1", 0).unwrap();
    assert!(q1
        .iter()
        .all(|&x| x == std::f64::consts::FRAC_1_SQRT_2 * 90f64.to_radians().cos()));
    // Series every save_every/10 = 5, more often than frames.
    let st = r.array_1d("series/time").unwrap();
    assert_eq!(st.len(), 41);
    assert_eq!((st[0], st[1], st[40]), (0.0, 5.0, 200.0));
    assert!(
        r.array_1d("series/dt").unwrap().iter().all(|&d| d == 0.1),
        "fixed step: dt history is constant"
    );
    let outcome = results::simulation::Run::open(&r).unwrap().outcome().unwrap();
    assert_eq!((outcome.steps, outcome.rejected_steps), (2000, 0));
    assert_eq!(outcome.resumed_from_step, None);
    for c in ["free_energy", "dissipation", "w_mean", "w_rms", "psi_mean", "trq2_mean"] {
        let v = r.array_1d(&format!("series/{c}")).unwrap();
        assert_eq!(v.len(), 41, "{c}");
        assert!(v.iter().all(|x| x.is_finite()), "{c}");
    }
    let trq2 = r.array_1d("series/trq2_mean").unwrap();
    assert!((trq2[0] - 1.0).abs() < 1e-5, "Tr Q² starts at 1: {}", trq2[0]);
    assert_eq!(r.attr_str("kind").unwrap(), "simulation");
    assert_eq!(r.attr_str("scheme").unwrap(), "fd2-euler");
    // XDMF: one grid per frame, pointing into this file's datasets.
    let xmf = std::fs::read_to_string(path.with_extension("xmf")).unwrap();
    let name = path.file_name().unwrap().to_str().unwrap();
    assert_eq!(xmf.matches("GridType=\"Uniform\"").count(), 5);
    assert!(xmf.contains(&format!("{name}:/fields/w")) && xmf.contains("<Time Value=\"200\"/>"));
    // Threads do not change a bit, noise included.
    let s2 = scratch![];
    std::fs::write(s2.path("sim.toml"), manifest(200.0, 0.1, "")).unwrap();
    let p2 = run_path(
        &s2.cli(&["--threads", "1", "run", s2.path("sim.toml").to_str().unwrap(), "--json"])
            .ok()
            .stdout,
    );
    assert_eq!(contents(&path), contents(&p2));
}

#[test]
fn a_run_killed_twice_resumes_and_ends_bit_identical() {
    killed_twice(&manifest(2000.0, 0.1, "checkpoint_every = 5.0"));
}

#[test]
fn a_multistage_run_killed_twice_resumes_bit_identical_too() {
    // A multi-stage scheme with state of its own (stage count from a
    // stiffness estimate, rotating buffers) must resume identically too. The
    // estimate comes from the initial state (`Scheme::prepare`), so a resumed
    // run cannot pick another stage count; this test would not notice if it
    // did, as long as the count happened to stay the same.
    killed_twice(&manifest_with(3000.0, 0.5, "checkpoint_every = 5.0", "fd2-rkc2"));
}

#[test]
fn an_adaptive_run_killed_twice_resumes_bit_identical() {
    // The checkpoint carries t, the next dt and the rejection count.
    killed_twice(&manifest_with(
        3000.0,
        0.05,
        "tolerance = 1e-6\ndt_max = 1.0\ncheckpoint_every = 5.0",
        "fd2-rkc2",
    ));
}

#[test]
fn single_precision_runs_killed_twice_resume_bit_identical() {
    // A checkpoint holds the f32 state widened to f64, which narrows back
    // exactly: fixed steps and adaptive ones resume as if never stopped.
    killed_twice(&manifest_with(2000.0, 0.1, "checkpoint_every = 5.0", "fd2-euler-f32"));
    killed_twice(&manifest_with(
        3000.0,
        0.05,
        "tolerance = 1e-5\ndt_max = 1.0\ncheckpoint_every = 5.0",
        "fd2-rkc2-f32",
    ));
}

/// Starts `run <m>` in the background and SIGKILLs it once `target` frames
/// exist (progress, not wall time, so machine load cannot make the run
/// finish first).
fn kill_at_frame(s: &workspace_tests::Scratch, m: &Path, target: usize) {
    let bin = env!("CARGO_BIN_EXE_active-shell");
    let mut child = Command::new(bin)
        .args([
            "--quiet",
            "--cache-dir",
            s.path("cache").to_str().unwrap(),
            "run",
            m.to_str().unwrap(),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let started = Instant::now();
    loop {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run finished before frame {target} was seen"
        );
        let n = std::fs::read_dir(work_dir(s).join("frames"))
            .map(|d| {
                d.filter_map(|e| e.ok())
                    .filter(|e| e.path().extension().is_some_and(|x| x == "bin"))
                    .count()
            })
            .unwrap_or(0);
        if n >= target {
            break;
        }
        assert!(
            started.elapsed() < Duration::from_secs(300),
            "no progress to frame {target}"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
}

/// The run's work directory (there is one run per scratch here), or a path
/// that does not exist yet.
fn work_dir(s: &workspace_tests::Scratch) -> PathBuf {
    std::fs::read_dir(s.path("cache/runs"))
        .into_iter()
        .flatten()
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .find(|p| p.to_string_lossy().ends_with(".work"))
        .unwrap_or_else(|| s.path("cache/runs/.none.work"))
}

/// Flips one byte of `path` at `at` (from the end when negative).
fn flip_byte(path: &Path, at: i64) {
    let mut b = std::fs::read(path).unwrap();
    let k = if at < 0 {
        (b.len() as i64 + at) as usize
    } else {
        at as usize
    };
    b[k] ^= 0x40;
    std::fs::write(path, b).unwrap();
}

/// A killed run whose work files were then damaged — a
/// byte of the series near its start, of the checkpoint, of a frame —
/// resumes from the latest point the intact files vouch for, says what it
/// discarded, and ends bit-identical to an uninterrupted run (a run could
/// not resume at all with a damaged checkpoint or frame, and a damaged
/// series row was carried into the result).
#[test]
fn damaged_work_files_are_discarded_and_recomputed_bit_identically() {
    let text = manifest(1000.0, 0.1, "checkpoint_every = 5.0");
    let reference = scratch![];
    std::fs::write(reference.path("sim.toml"), &text).unwrap();
    let ref_path = run_path(
        &reference
            .cli(&["run", reference.path("sim.toml").to_str().unwrap(), "--json"])
            .ok()
            .stdout,
    );
    let hash = ref_path.file_stem().unwrap().to_str().unwrap().to_string();
    let total = ResultReader::open(&ref_path)
        .unwrap()
        .array_1d("fields/time")
        .unwrap()
        .len();
    for (damage, force) in [
        ("series-start", false),
        ("series-middle", false),
        ("checkpoint", false),
        ("frame", false),
        ("checkpoint", true),
    ] {
        let s = scratch![];
        let m = s.path("sim.toml");
        std::fs::write(&m, &text).unwrap();
        let work = s.path("cache/runs").join(format!(".{hash}.work"));
        kill_at_frame(&s, &m, total / 2);
        let series = work.join("series.bin");
        match damage {
            "series-start" => flip_byte(&series, 100),
            "series-middle" => flip_byte(&series, std::fs::metadata(&series).unwrap().len() as i64 / 2),
            "checkpoint" => flip_byte(&work.join("checkpoint.bin"), 200),
            _ => flip_byte(&work.join("frames").join(format!("{:06}.bin", total / 4)), 300),
        }
        // Not --quiet: what was discarded is said.
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_active-shell"));
        cmd.args([
            "--cache-dir",
            s.path("cache").to_str().unwrap(),
            "run",
            m.to_str().unwrap(),
        ]);
        if force {
            cmd.arg("--force");
        }
        let out = cmd.output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{damage}: {err}");
        let (said, then) = match damage {
            // Row 0 is damaged: no frame's position is vouched for.
            "series-start" => ("intact; falling back", "starting afresh"),
            "series-middle" => ("intact; falling back", "resuming from the frame at t = "),
            "checkpoint" => (
                "checkpoint.bin: checksum mismatch; discarded",
                "resuming from the frame at t = ",
            ),
            _ => (
                "checksum mismatch; discarded with what follows",
                "resuming from the frame at t = ",
            ),
        };
        assert!(err.contains(said) && err.contains(then), "{damage}: {err}");
        let final_path = run_path(&s.cli(&["run", m.to_str().unwrap(), "--json"]).ok().stdout);
        assert_eq!(
            contents(&final_path),
            contents(&ref_path),
            "{damage}: the recovered run differs from the uninterrupted one"
        );
    }
}

fn killed_twice(text: &str) {
    let text = text.to_string();
    // Reference: uninterrupted.
    let reference = scratch![];
    std::fs::write(reference.path("sim.toml"), &text).unwrap();
    let t0 = Instant::now();
    let ref_path = run_path(
        &reference
            .cli(&["run", reference.path("sim.toml").to_str().unwrap(), "--json"])
            .ok()
            .stdout,
    );
    let _ = t0;
    // Killed with SIGKILL when a third and then two thirds of the frames
    // exist (progress, not wall time, so machine load cannot make the run
    // finish first), then run to the end.
    let s = scratch![];
    let m = s.path("sim.toml");
    std::fs::write(&m, &text).unwrap();
    let final_path = s.path("cache/runs").join(ref_path.file_name().unwrap());
    let total = ResultReader::open(&ref_path)
        .unwrap()
        .array_1d("fields/time")
        .unwrap()
        .len();
    for target in [total / 3, 2 * total / 3] {
        kill_at_frame(&s, &m, target);
        assert!(
            !final_path.exists(),
            "the run finished before it was killed; make it longer"
        );
        let names: Vec<String> = std::fs::read_dir(s.path("cache/runs"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert!(
            names.iter().all(|n| n.starts_with('.')),
            "only hidden work files may exist mid-run: {names:?}"
        );
    }
    let out = s.cli_env(&["run", m.to_str().unwrap(), "--json"], &[]).ok();
    assert_eq!(run_path(&out.stdout), final_path);
    let r = ResultReader::open(&final_path).unwrap();
    let resumed = results::simulation::Run::open(&r)
        .unwrap()
        .outcome()
        .unwrap()
        .resumed_from_step;
    assert!(resumed.is_some_and(|s| s > 0), "the last run should have resumed");
    assert_eq!(
        contents(&final_path),
        contents(&ref_path),
        "resumed run differs from the uninterrupted one"
    );
    assert!(
        !s.path(&format!(
            "cache/runs/.{}.work",
            json(&out.stdout)["runs"][0]["hash"].as_str().unwrap()
        ))
        .exists(),
        "work directory left behind"
    );
}

#[test]
fn a_blow_up_stops_the_run_names_the_point_and_is_not_cached() {
    let s = scratch![];
    let m = s.path("sim.toml");
    // dt = 2 is far beyond the explicit stability limit (~0.3).
    std::fs::write(&m, manifest(400.0, 2.0, "")).unwrap();
    let r = s.cli(&["run", m.to_str().unwrap()]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains("blow-up at step") && r.stderr.contains("grid point (i = "),
        "{}",
        r.stderr
    );
    assert!(
        ["u =", "v =", "w =", "q1 =", "q2 ="]
            .iter()
            .any(|f| r.stderr.contains(f)),
        "{}",
        r.stderr
    );
    assert!(r.stderr.contains("recorded as failed"), "{}", r.stderr);
    let runs: Vec<String> = std::fs::read_dir(s.path("cache/runs"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    let failed: Vec<&String> = runs.iter().filter(|n| n.ends_with(".failed.h5")).collect();
    assert_eq!(failed.len(), 1, "{runs:?}");
    assert!(
        !runs.iter().any(|n| n.ends_with(".h5") && !n.ends_with(".failed.h5")),
        "a failed run must not be cached: {runs:?}"
    );
    let rec = ResultReader::open(&s.path("cache/runs").join(failed[0])).unwrap();
    let failure = results::simulation::Run::open(&rec)
        .unwrap()
        .failure()
        .unwrap()
        .expect("a failure record");
    let step = failure.step as f64;
    assert!(failure.step >= 1 && failure.error.contains("blow-up"), "{failure:?}");
    let w = rec.frame("fields/w", 0).unwrap();
    assert!(w.iter().all(|x| x.is_finite()), "the last good state must be finite");
    assert_eq!(rec.array_1d("fields/time").unwrap(), vec![(step - 1.0) * 2.0]);
    // Asking again fails again, and still caches nothing.
    assert_eq!(s.cli(&["run", m.to_str().unwrap()]).code, 2);
    std::fs::create_dir_all(s.path("experiments")).unwrap();
    std::fs::copy(&m, s.manifest("sim.toml")).unwrap();
    let st = json(&s.cli(&["status", "sim", "--json"]).ok().stdout);
    assert_eq!(
        (st["failed"].as_u64(), st["cached"].as_u64(), st["to_compute"].as_u64()),
        (Some(1), Some(0), Some(1))
    );
    assert_eq!(st["points"][0]["state"], "failed");
    // gc takes the failed record of an entry no manifest reaches (another
    // manifest stays: gc refuses an empty catalog).
    std::fs::write(
        s.manifest("other.toml"),
        manifest(400.0, 0.1, "").replace("id = \"sim\"", "id = \"other\""),
    )
    .unwrap();
    std::fs::remove_file(s.manifest("sim.toml")).unwrap();
    let gc = s.cli(&["gc", "--purge"]).ok();
    assert!(gc.stdout.contains("failed"), "{}", gc.stdout);
    assert_eq!(std::fs::read_dir(s.path("cache/runs")).unwrap().count(), 0);
}

#[test]
fn checkpoint_frequency_is_not_part_of_the_hash_but_dt_is() {
    let hash = |text: String| {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("m.toml");
        std::fs::write(&p, text).unwrap();
        let e = spec::load_manifest(&p).unwrap().resolve("quick").unwrap();
        store::content_hash(&e.points[0].spec.hash_input())
    };
    let base = hash(manifest(200.0, 0.1, ""));
    assert_eq!(hash(manifest(200.0, 0.1, "checkpoint_every = 10.0")), base);
    assert_ne!(hash(manifest(200.0, 0.05, "")), base);
    assert_ne!(hash(manifest(200.0, 0.1, "series_every = 10.0")), base);
    assert_ne!(hash(manifest(200.0, 0.1, "").replace("seed = 11", "seed = 12")), base);
}

/// Progress in a log: with stderr a file, not a
/// terminal, a run prints plain lines (no control characters) at the
/// interval asked for, and an adaptive run counts its real steps — the
/// last line says the number of steps stored in the run file, not a
/// fraction scaled to 10 000.
#[test]
fn progress_in_a_log_is_plain_lines_with_the_real_step_count() {
    let s = scratch![];
    let m = s.manifest("sim.toml");
    std::fs::write(
        &m,
        manifest_with(200.0, 0.1, "tolerance = 1e-5\nseries_every = 10.0", "fd2-rkc2"),
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_active-shell"))
        .args([
            "--cache-dir",
            s.path("cache").to_str().unwrap(),
            "run",
            m.to_str().unwrap(),
            "--json",
        ])
        .env("ACTIVE_SHELL_PROGRESS_EVERY", "0")
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !err.contains('\u{1b}') && !err.contains('\r'),
        "control characters in a log: {err:?}"
    );
    // Each line is stamped with its UTC time ("2026-12-21T18:13:59Z sim: step 1, …").
    let lines: Vec<&str> = err
        .lines()
        .filter_map(|l| {
            let (stamp, rest) = l.split_once(' ')?;
            (stamp.len() == 20 && stamp.ends_with('Z') && stamp.as_bytes()[10] == b'T').then_some(rest)
        })
        .filter(|l| l.starts_with("sim: step "))
        .collect();
    assert!(lines.len() >= 2, "{err}");
    let last = lines.last().unwrap();
    assert!(last.contains("t = 200.0 of 200 (100.0 %)"), "{last}");
    let steps: u64 = last["sim: step ".len()..].split(',').next().unwrap().parse().unwrap();
    let path = run_path(&String::from_utf8_lossy(&out.stdout));
    let reader = ResultReader::open(&path).unwrap();
    let outcome = results::simulation::Run::open(&reader).unwrap().outcome().unwrap();
    assert_eq!(steps, outcome.steps, "{last}");
    assert!(outcome.steps < 10_000);
}
