//! The Slurm executor against a real Slurm: Debian's slurm-wlm, slurmctld + slurmd on
//! localhost with munge, started by `tests/slurm/start-local-slurm.sh`. A
//! small sweep is submitted as a job array, waited for, and its figure drawn
//! from the results; then a task that cannot compute its run (another
//! process holds the hash's lock) fails, and a second submission runs that
//! run only, leaving every other result file untouched. Where no Slurm can
//! be started (no root, no package), the test says why and is skipped.

use std::path::Path;
use std::process::{Child, Command};
use workspace_tests::{repo, scratch, Scratch};

/// Starts the local cluster; `Err(reason)` when this machine cannot.
fn cluster() -> Result<(), String> {
    let script = repo().join("tests/slurm/start-local-slurm.sh");
    let out = Command::new("sh")
        .arg(&script)
        .output()
        .map_err(|e| format!("{}: {e}", script.display()))?;
    match out.status.code() {
        Some(0) => Ok(()),
        Some(77) => Err(String::from_utf8_lossy(&out.stderr).trim().to_string()),
        c => panic!(
            "{} failed (exit {c:?}):\n{}",
            script.display(),
            String::from_utf8_lossy(&out.stderr)
        ),
    }
}

const SWEEP: &str = r#"[experiment]
id = "diag"

[model]
zeta = -0.04
lambda = 0.01

[grid]
nz = 16
ns = 32
lz = 32.0

[time]
scheme = "fd2-rkc2"
dt = 0.1
tolerance = 1e-5
t_end = 400.0
save_every = 200.0
series_every = 20.0

[initial]
director_deg = 45.0
noise = { fields = ["w"], amplitude = 1e-2, seed = 1 }

[sweep]
lambda = [-0.05, -0.01, 0.01, 0.03, 0.05]

[figure]
kind = "state-diagram"
"#;

fn submit(s: &Scratch) -> workspace_tests::Run {
    s.cli(&[
        "reproduce-figure",
        "diag",
        "--executor",
        "slurm",
        "--chunk",
        "2",
        "--wait",
        "--sbatch-args=--time=10",
    ])
}

fn status(s: &Scratch) -> serde_json::Value {
    serde_json::from_str(&s.cli(&["status", "diag", "--json"]).ok().stdout).unwrap()
}

fn mtimes(dir: &Path) -> Vec<(String, std::time::SystemTime)> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".h5"))
        .map(|e| {
            (
                e.file_name().to_string_lossy().to_string(),
                e.metadata().unwrap().modified().unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

/// Holds `<cache>/runs/.<hash>.lock` as another computing process would.
struct Holder(Child);

impl Drop for Holder {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

#[test]
fn a_sweep_runs_as_a_slurm_array_and_a_failed_task_alone_is_rerun() {
    if let Err(why) = cluster() {
        eprintln!("SKIPPED: the Slurm tests need a local Slurm: {why}");
        return;
    }

    // 1. Submit, wait, draw.
    let s = scratch![];
    std::fs::write(s.manifest("diag.toml"), SWEEP).unwrap();
    let r = submit(&s).ok();
    assert!(
        r.stdout.contains("submitted job") && r.stdout.contains("3 task(s) for 5 run(s)"),
        "{}",
        r.stdout
    );
    assert!(s.path("figures/diag.png").is_file() && s.path("figures/diag.svg").is_file());
    let st = status(&s);
    assert_eq!(st["cached"], 5, "{st}");
    assert_eq!(st["slurm"]["done"], 5, "{st}");
    for t in 0..3 {
        let logs = s.path("cache/slurm/diag-quick/logs");
        let found = std::fs::read_dir(&logs)
            .unwrap()
            .any(|e| e.unwrap().file_name().to_string_lossy().ends_with(&format!("_{t}.log")));
        assert!(found, "no log of task {t} in {}", logs.display());
    }
    // Nothing missing: no new job, the figure from the cache.
    let again = submit(&s).ok();
    assert!(!again.stdout.contains("submitted job"), "{}", again.stdout);

    // 2. One run cannot be computed (its lock is held): its task fails.
    let s = scratch![];
    std::fs::write(s.manifest("diag.toml"), SWEEP).unwrap();
    let plan: serde_json::Value = serde_json::from_str(&s.cli(&["plan", "diag", "--json"]).ok().stdout).unwrap();
    let victim = plan["runs"][2]["hash"].as_str().unwrap().to_string();
    std::fs::create_dir_all(s.path("cache/runs")).unwrap();
    let lock = s.path(&format!("cache/runs/.{victim}.lock"));
    let holder = Holder(
        Command::new("flock")
            .arg("--no-fork")
            .arg(&lock)
            .args(["sleep", "600"])
            .spawn()
            .expect("flock (util-linux)"),
    );
    for _ in 0..50 {
        if lock.exists() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    std::thread::sleep(std::time::Duration::from_millis(300));
    let r = submit(&s);
    assert_eq!(r.code, 1, "{}\n{}", r.stdout, r.stderr);
    assert!(r.stdout.contains("1 of 5 run(s) failed"), "{}", r.stdout);
    let st = status(&s);
    assert_eq!(
        (st["slurm"]["done"].as_u64(), st["slurm"]["failed"].as_u64()),
        (Some(4), Some(1)),
        "{st}"
    );
    let failed_log = st["slurm"]["failed_logs"][0].as_str().unwrap().to_string();
    let log = std::fs::read_to_string(&failed_log).unwrap();
    assert!(
        log.contains(&victim) && log.contains("another process is computing this hash"),
        "{log}"
    );
    assert!(
        !s.path("figures/diag.png").exists(),
        "a figure was drawn from incomplete results"
    );

    // 3. Released: the second submission runs that one run and nothing else.
    drop(holder);
    let before = mtimes(&s.path("cache/runs"));
    assert_eq!(before.len(), 4);
    let r = submit(&s).ok();
    assert!(r.stdout.contains("1 task(s) for 1 run(s)"), "{}", r.stdout);
    let after = mtimes(&s.path("cache/runs"));
    assert_eq!(after.len(), 5);
    for (name, t) in &before {
        assert!(after.contains(&(name.clone(), *t)), "{name} was rewritten");
    }
    let subs = std::fs::read_to_string(s.path("cache/slurm/diag-quick/submissions.jsonl")).unwrap();
    let last: serde_json::Value = serde_json::from_str(subs.lines().last().unwrap()).unwrap();
    assert_eq!(last["hashes"], serde_json::json!([victim]));
    assert!(s.path("figures/diag.png").is_file());
}
