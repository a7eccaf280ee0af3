//! The attack list of issue 11, repeated automatically on small runs, as a
//! user in a hurry and an attacker would: SIGKILL at random moments (and
//! during the final commit), SIGINT/SIGTERM, tampering with work
//! directories and committed results in every way the issue lists,
//! overlapping sweeps started together, `gc` against an empty catalog,
//! hostile profile names and a huge grid. Every attempt is a row of a table
//! printed at the end (`make test` shows it); the test fails on any wrong
//! result served (every result is compared bit for bit with an
//! uninterrupted run), any data lost, or any write outside the scratch
//! workspace's cache and figures directories.
//!
//! Random kill times come from a seed printed with the table
//! (`ATTACK_SEED=<n>` replays one).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use workspace_tests::{open_rw, scratch, tamper_w_rms, Scratch};

const BIN: &str = env!("CARGO_BIN_EXE_active-shell");

/// A run long enough to be killed at random (tens of thousands of steps),
/// checkpointing often.
fn manifest(id: &str, nz: usize, t_end: f64, save_every: f64, seed: u64) -> String {
    format!(
        "[experiment]\nid = \"{id}\"\n\n[model]\nzeta = -0.04\nlambda = -0.05\npressure = 0.0\n\n\
         [grid]\nnz = {nz}\nns = {}\nlz = {}.0\n\n\
         [time]\nscheme = \"fd2-euler\"\ndt = 0.2\nt_end = {t_end:.1}\nsave_every = {save_every:.1}\nseries_every = 10.0\ncheckpoint_every = 20.0\n\n\
         [initial]\ndirector_deg = 45.0\nnoise = {{ fields = [\"w\"], amplitude = 1e-3, seed = {seed} }}\n\n\
         [figure]\nkind = \"kymograph\"\n",
        2 * nz,
        2 * nz
    )
}

fn sweep(id: &str, seeds: &[u64]) -> String {
    let seeds: Vec<String> = seeds.iter().map(u64::to_string).collect();
    manifest(id, 32, 600.0, 100.0, 1).replace("[figure]\nkind = \"kymograph\"\n", "")
        + &format!("\n[sweep]\nseed = [{}]\n", seeds.join(", "))
}

/// Every dataset of a result (fields, series, lines, times) as bit
/// patterns, and its step count: what "the same result" means here.
type Fingerprint = BTreeMap<String, Vec<u64>>;

/// An unreadable file is an error here, not a panic, so that the table says
/// which attempt left it so.
fn fingerprint(p: &Path) -> Result<Fingerprint, String> {
    let e = |e: hdf5::Error| format!("{}: {e}", p.display());
    let f = store::open_h5(p, store::H5Mode::Read).map_err(e)?;
    let mut out = BTreeMap::new();
    for group in ["fields", "series", "lines"] {
        let g = f.group(group).map_err(e)?;
        for name in g.member_names().map_err(e)? {
            let v: Vec<f64> = g.dataset(&name).and_then(|d| d.read_raw::<f64>()).map_err(e)?;
            out.insert(format!("{group}/{name}"), v.into_iter().map(f64::to_bits).collect());
        }
    }
    let t: Vec<f64> = f.dataset("time").and_then(|d| d.read_raw()).map_err(e)?;
    out.insert("time".into(), t.into_iter().map(f64::to_bits).collect());
    let steps = f.attr("steps").and_then(|a| a.read_scalar::<u64>()).map_err(e)?;
    out.insert("steps".into(), vec![steps]);
    Ok(out)
}

fn committed(cache: &Path) -> BTreeMap<String, PathBuf> {
    std::fs::read_dir(cache.join("runs"))
        .into_iter()
        .flatten()
        .filter_map(|e| {
            let p = e.ok()?.path();
            let name = p.file_name()?.to_str()?.to_string();
            let hash = name.strip_suffix(".h5")?;
            (hash.len() == 64 && hash.chars().all(|c| c.is_ascii_hexdigit())).then(|| (hash.to_string(), p.clone()))
        })
        .collect()
}

/// Every file under `root` outside `cache/` and `figures/`, with its size
/// and modification time: a write elsewhere changes this.
fn outside(root: &Path) -> BTreeMap<PathBuf, (u64, std::time::SystemTime)> {
    fn walk(dir: &Path, root: &Path, out: &mut BTreeMap<PathBuf, (u64, std::time::SystemTime)>) {
        for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
            let p = e.path();
            let rel = p.strip_prefix(root).unwrap().to_path_buf();
            if rel.starts_with("cache") || rel.starts_with("figures") {
                continue;
            }
            let m = e.metadata().unwrap();
            if m.is_dir() {
                walk(&p, root, out);
            }
            out.insert(rel, (m.len(), m.modified().unwrap()));
        }
    }
    let mut out = BTreeMap::new();
    walk(root, root, &mut out);
    out
}

/// xorshift64*: reproducible kill times without a dependency.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
}

struct Table {
    rows: Vec<(String, String, bool)>,
}

impl Table {
    fn row(&mut self, attempt: impl Into<String>, outcome: impl Into<String>, ok: bool) {
        self.rows.push((attempt.into(), outcome.into(), ok));
    }

    fn render(&self) -> String {
        let w = self.rows.iter().map(|r| r.0.chars().count()).max().unwrap_or(0);
        let mut s = format!("{:<3} {:<w$}  {:<4}  outcome\n", "#", "attempt", "ok");
        for (i, (a, o, ok)) in self.rows.iter().enumerate() {
            s += &format!("{:<3} {a:<w$}  {:<4}  {o}\n", i + 1, if *ok { "yes" } else { "NO" });
        }
        s
    }
}

struct Attack {
    s: Scratch,
    table: Table,
    /// Read errors met while comparing results.
    unreadable: Vec<String>,
}

impl Attack {
    fn cache(&self) -> PathBuf {
        self.s.path("cache")
    }

    fn spawn(&self, args: &[&str]) -> Child {
        Command::new(BIN)
            .args(["--quiet", "--cache-dir", self.cache().to_str().unwrap()])
            .args(["--experiments", self.s.path("experiments").to_str().unwrap()])
            .args(["--figures-dir", self.s.path("figures").to_str().unwrap()])
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    }

    fn run_path(&self, id: &str) -> String {
        self.s.manifest(&format!("{id}.toml")).to_str().unwrap().to_string()
    }

    fn partials(&self) -> usize {
        std::fs::read_dir(self.cache().join("runs"))
            .into_iter()
            .flatten()
            .flatten()
            .filter(|e| e.file_name().to_string_lossy().ends_with(".partial"))
            .count()
    }

    fn work_dirs(&self) -> Vec<PathBuf> {
        std::fs::read_dir(self.cache().join("runs"))
            .into_iter()
            .flatten()
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.to_string_lossy().ends_with(".work"))
            .collect()
    }

    /// Whether the cached result of `hash` is bit-identical to the reference;
    /// an unreadable one is not (and its error is kept for the table).
    fn same(&mut self, hash: &str, reference: &Fingerprint) -> bool {
        match committed(&self.cache()).get(hash).map(|p| fingerprint(p)) {
            Some(Ok(f)) => &f == reference,
            Some(Err(e)) => {
                self.unreadable.push(e);
                false
            }
            None => false,
        }
    }
}

fn wait(mut c: Child, limit: Duration) -> (Option<i32>, String) {
    let t0 = Instant::now();
    while c.try_wait().unwrap().is_none() {
        if t0.elapsed() > limit {
            c.kill().unwrap();
            c.wait().unwrap();
            return (None, "timed out".into());
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let out = c.wait_with_output().unwrap();
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
}

fn sigkill(c: &mut Child) {
    c.kill().unwrap();
    c.wait().unwrap();
}

/// The hash of the only point of `id` and its reference fingerprint,
/// computed uninterrupted in a cache of its own.
fn reference(text: &str, id: &str) -> (String, Fingerprint, f64) {
    let s = scratch![];
    std::fs::write(s.manifest(&format!("{id}.toml")), text).unwrap();
    let t0 = Instant::now();
    s.cli(&["run", s.manifest(&format!("{id}.toml")).to_str().unwrap()])
        .ok();
    let wall = t0.elapsed().as_secs_f64();
    let (hash, path) = committed(&s.path("cache")).into_iter().next().unwrap();
    (hash, fingerprint(&path).unwrap(), wall)
}

#[test]
fn the_attack_list_serves_nothing_wrong_and_loses_nothing() {
    let seed: u64 = std::env::var("ATTACK_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| {
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .unwrap()
                .as_nanos() as u64
                | 1
        });
    let mut rng = Rng(seed);
    let long = manifest("long", 48, 3000.0, 150.0, 1);
    let commit = manifest("commit", 32, 1000.0, 5.0, 2);
    let (long_hash, long_ref, long_wall) = reference(&long, "long");
    let (commit_hash, commit_ref, _) = reference(&commit, "commit");
    let mut a = Attack {
        s: scratch![],
        table: Table { rows: vec![] },
        unreadable: vec![],
    };
    std::fs::write(a.s.manifest("long.toml"), &long).unwrap();
    std::fs::write(a.s.manifest("commit.toml"), &commit).unwrap();
    std::fs::write(a.s.manifest("sweep-a.toml"), sweep("sweep-a", &[1, 2, 3])).unwrap();
    std::fs::write(a.s.manifest("sweep-b.toml"), sweep("sweep-b", &[2, 3, 4])).unwrap();
    let before = outside(a.s.dir.path());
    let started = Instant::now();

    // 1. SIGKILL at random moments: each kill lands within the first 15 %
    // of an uninterrupted run's wall time after the (re)start, so ten of them
    // stay short of the end; every rerun resumes from its last checkpoint.
    let mut kills = 0;
    while kills < 10 {
        let delay = long_wall * (0.02 + 0.13 * rng.next());
        let mut c = a.spawn(&["run", &a.run_path("long")]);
        std::thread::sleep(Duration::from_secs_f64(delay));
        if c.try_wait().unwrap().is_some() {
            a.table
                .row(format!("SIGKILL after {delay:.2} s"), "the run had already ended", true);
            break;
        }
        sigkill(&mut c);
        kills += 1;
        let frames: usize = a
            .work_dirs()
            .iter()
            .map(|w| std::fs::read_dir(w.join("frames")).map_or(0, |d| d.count()))
            .sum();
        a.table.row(
            format!("SIGKILL {kills} of the long run after {delay:.2} s"),
            format!("{frames} frame(s) on disk"),
            true,
        );
    }
    let (code, err) = wait(a.spawn(&["run", &a.run_path("long")]), Duration::from_secs(600));
    let ok = code == Some(0) && a.same(&long_hash, &long_ref);
    a.table.row(
        format!("rerun after {kills} kills"),
        format!(
            "exit {code:?}; bit-identical to an uninterrupted run: {ok}{}",
            short(&err)
        ),
        ok,
    );

    // 2. SIGKILL during the final commit (a .partial being written), again
    // and again: the rerun commits from the finished work directory.
    let mut commit_kills = 0;
    for _ in 0..8 {
        let mut c = a.spawn(&["run", &a.run_path("commit")]);
        let t0 = Instant::now();
        let mut hit = false;
        while c.try_wait().unwrap().is_none() && t0.elapsed() < Duration::from_secs(300) {
            if a.partials() > commit_kills {
                sigkill(&mut c);
                hit = true;
                break;
            }
            std::thread::sleep(Duration::from_micros(200));
        }
        if !hit {
            let _ = c.wait();
            a.table
                .row("SIGKILL during the final commit", "the commit finished first", true);
            break;
        }
        commit_kills += 1;
        let left = committed(&a.cache()).contains_key(&commit_hash);
        a.table.row(
            format!("SIGKILL {commit_kills} during the final commit"),
            format!("{} orphaned .partial file(s); committed: {left}", a.partials()),
            !left,
        );
        if commit_kills == 3 {
            break;
        }
    }
    a.table.row(
        "at least one kill landed during a commit",
        format!("{commit_kills} did"),
        commit_kills >= 1,
    );
    let (code, err) = wait(a.spawn(&["run", &a.run_path("commit")]), Duration::from_secs(600));
    let ok = code == Some(0) && a.same(&commit_hash, &commit_ref);
    a.table.row(
        "rerun after the commit kills",
        format!("exit {code:?}; bit-identical: {ok}{}", short(&err)),
        ok,
    );
    let r = a.s.cli(&["gc"]);
    let ok = r.code == 0 && a.partials() == 0 && a.same(&commit_hash, &commit_ref) && a.same(&long_hash, &long_ref);
    a.table.row(
        "gc after the commit kills",
        format!(
            "exit {}; orphaned partials left: {}; results intact: {ok}",
            r.code,
            a.partials()
        ),
        ok,
    );

    // 3. SIGINT and SIGTERM mid-run: checkpoint, 130/143, resume.
    for (sig, name, want) in [(libc::SIGINT, "SIGINT", 130), (libc::SIGTERM, "SIGTERM", 143)] {
        std::fs::remove_file(committed(&a.cache())[&long_hash].clone()).unwrap();
        let c = a.spawn(&["run", &a.run_path("long")]);
        std::thread::sleep(Duration::from_secs_f64(long_wall * 0.3));
        // SAFETY: kill(2) on our own child.
        unsafe { libc::kill(c.id() as i32, sig) };
        let (code, err) = wait(c, Duration::from_secs(120));
        let said = err.contains("interrupted at t = ") || code == Some(0);
        a.table.row(
            format!("{name} mid-run"),
            format!(
                "exit {code:?}; {}",
                if said { "said where it stopped" } else { "said nothing" }
            ),
            (code == Some(want) && said && a.partials() == 0) || code == Some(0),
        );
        let (code, _) = wait(a.spawn(&["run", &a.run_path("long")]), Duration::from_secs(600));
        let ok = code == Some(0) && a.same(&long_hash, &long_ref);
        a.table
            .row(format!("rerun after {name}"), format!("bit-identical: {ok}"), ok);
    }

    // 4. Tampering with a killed run's work directory: a byte of the series,
    // the checkpoint, a frame. The rerun says so, recomputes from the last
    // good checkpoint and ends bit-identical.
    type Tamper = (&'static str, fn(&Path));
    let work_tampers: [Tamper; 3] = [
        ("a byte near the start of series.bin", |w| {
            flip(&w.join("series.bin"), 40)
        }),
        ("a byte of checkpoint.bin", |w| flip(&w.join("checkpoint.bin"), 100)),
        ("a byte of the first frame", |w| {
            let f = std::fs::read_dir(w.join("frames"))
                .unwrap()
                .flatten()
                .map(|e| e.path())
                .min()
                .unwrap();
            flip(&f, 64)
        }),
    ];
    for (what, tamper) in work_tampers {
        std::fs::remove_file(committed(&a.cache())[&long_hash].clone()).unwrap();
        let mut c = a.spawn(&["run", &a.run_path("long")]);
        std::thread::sleep(Duration::from_secs_f64(long_wall * 0.4));
        sigkill(&mut c);
        let Some(w) = a.work_dirs().into_iter().next() else {
            a.table
                .row(format!("work dir: {what}"), "the run ended before the kill", true);
            continue;
        };
        tamper(&w);
        let (code, err) = wait(a.spawn(&["run", &a.run_path("long")]), Duration::from_secs(600));
        let ok = code == Some(0) && a.same(&long_hash, &long_ref);
        a.table.row(
            format!("work dir: {what}"),
            format!("exit {code:?}; bit-identical: {ok}{}", short(&err)),
            ok,
        );
    }

    // 5. Tampering with a committed result: served only after it is moved
    // aside and recomputed.
    let result_tampers: [Tamper; 4] = [
        ("a value of /series/w_rms", tamper_w_rms),
        ("the steps attribute", tamper_steps),
        ("a byte in a compressed chunk of /fields/w", |p| {
            let len = std::fs::metadata(p).unwrap().len() as usize;
            flip(p, len * 2 / 3)
        }),
        ("/fields/w deleted", |p| open_rw(p).unlink("fields/w").unwrap()),
    ];
    // An up-to-date figure is not redrawn, so its results are not read (in a
    // clean checkout; a dirty one always redraws): `verify` is what finds
    // damage in results nobody uses. Checked first, then the figure is
    // removed so that drawing it must read, check and recompute the result.
    s_draw(&a);
    tamper_steps(&committed(&a.cache())[&commit_hash]);
    let v = a.s.cli(&["verify", "--json"]);
    let caught = v.code == 1 && v.stdout.contains("\"damaged\"") && !committed(&a.cache()).contains_key(&commit_hash);
    a.table.row(
        "result: the steps attribute, figure up to date; verify",
        format!("verify exit {}; found damaged and moved aside: {caught}", v.code),
        caught,
    );
    for (what, tamper) in result_tampers {
        s_draw(&a);
        tamper(&committed(&a.cache())[&commit_hash]);
        std::fs::remove_dir_all(a.s.path("figures")).unwrap();
        let r = a.s.cli(&["reproduce-figure", "commit"]);
        let ok = r.code == 0 && r.stderr.contains("moved aside to") && a.same(&commit_hash, &commit_ref);
        a.table.row(
            format!("result: {what}"),
            format!("exit {}; moved aside and recomputed: {ok}", r.code),
            ok,
        );
    }
    let quarantined = std::fs::read_dir(a.cache().join("quarantine")).map_or(0, |d| d.count());
    a.table.row(
        "damaged results kept, not deleted",
        format!("{quarantined} file(s) in the quarantine"),
        quarantined >= 5,
    );

    // 6. Overlapping sweeps started together: each shared hash computed
    // once, none replaced, every result right.
    let c1 = a.spawn(&["run", "--json", &a.run_path("sweep-a")]);
    let c2 = a.spawn(&["run", "--json", &a.run_path("sweep-b")]);
    let (o1, o2) = (c1.wait_with_output().unwrap(), c2.wait_with_output().unwrap());
    let parse = |o: &std::process::Output| -> Vec<(String, String)> {
        serde_json::from_slice::<serde_json::Value>(&o.stdout)
            .map(|v| {
                v["runs"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|r| (r["hash"].as_str().unwrap().into(), r["status"].as_str().unwrap().into()))
                    .collect()
            })
            .unwrap_or_default()
    };
    let (r1, r2) = (parse(&o1), parse(&o2));
    let computed: Vec<&String> = r1
        .iter()
        .chain(&r2)
        .filter(|r| r.1 == "computed")
        .map(|r| &r.0)
        .collect();
    let mut distinct = computed.clone();
    distinct.sort();
    distinct.dedup();
    let ok = o1.status.success() && o2.status.success() && computed.len() == 4 && distinct.len() == 4;
    a.table.row(
        "two overlapping sweeps started together",
        format!(
            "{} computed, {} distinct (4 hashes in all)",
            computed.len(),
            distinct.len()
        ),
        ok,
    );
    for (i, s) in [1u64, 2, 3, 4].iter().enumerate() {
        let text = manifest(&format!("one-{s}"), 32, 600.0, 100.0, *s).replace("[figure]\nkind = \"kymograph\"\n", "");
        let (hash, fp, _) = reference(&text, &format!("one-{s}"));
        let ok = a.same(&hash, &fp);
        a.table.row(
            format!("sweep point {} (seed {s}) against a lone run", i + 1),
            format!("bit-identical: {ok}"),
            ok,
        );
    }

    // 7. gc against an empty catalog, and one that fails to load.
    let cached_before = committed(&a.cache());
    std::fs::create_dir_all(a.s.path("cache/../empty-experiments")).unwrap();
    for (what, dir) in [
        ("an empty catalog", "empty-experiments"),
        ("a missing catalog", "no-such-dir"),
    ] {
        let out = Command::new(BIN)
            .args(["--quiet", "--cache-dir", a.cache().to_str().unwrap()])
            .args(["--experiments", a.s.path(dir).to_str().unwrap(), "gc"])
            .output()
            .unwrap();
        let kept = committed(&a.cache()) == cached_before;
        a.table.row(
            format!("gc against {what}"),
            format!("exit {:?}; cache untouched: {kept}", out.status.code()),
            out.status.code() != Some(0) && kept,
        );
    }
    std::fs::remove_dir(a.s.path("empty-experiments")).unwrap();

    // 8. Hostile profile names: refused, nothing written anywhere.
    for profile in ["../../../escaped", "/tmp/escaped-abs", "a/b", "..", ""] {
        let r = a.s.cli(&["reproduce-figure", "long", "--profile", profile]);
        let escaped = ["/escaped", "/tmp/escaped", "/tmp/escaped-abs"]
            .iter()
            .any(|p| Path::new(p).exists());
        a.table.row(
            format!("profile {profile:?}"),
            format!("exit {}; {}", r.code, first_line(&r.stderr)),
            r.code == 2 && !escaped,
        );
    }

    // 9. A huge grid: refused up front with one short line.
    std::fs::write(a.s.path("huge.toml"), manifest("huge", 100_000, 600.0, 100.0, 1)).unwrap();
    let r = a.s.cli(&["run", a.s.path("huge.toml").to_str().unwrap()]);
    std::fs::remove_file(a.s.path("huge.toml")).unwrap();
    let one_line = r.stderr.trim_end().lines().count() == 1 && r.stderr.len() < 400;
    a.table.row(
        "nz = 100 000, ns = 200 000",
        format!("exit {}; {}", r.code, first_line(&r.stderr)),
        r.code == 2 && one_line && r.stderr.contains("grid.nz") && a.work_dirs().is_empty(),
    );

    // Nothing lost on the way, nothing written outside cache/ and figures/.
    for (hash, reference, what) in [(&long_hash, &long_ref, "long"), (&commit_hash, &commit_ref, "commit")] {
        let ok = a.same(hash, reference);
        a.table.row(
            format!("at the end: the {what} result"),
            format!("present and bit-identical: {ok}"),
            ok,
        );
    }
    let after = outside(a.s.dir.path());
    let changed: Vec<&PathBuf> = after
        .iter()
        .filter(|(p, m)| before.get(*p) != Some(m))
        .map(|(p, _)| p)
        .chain(before.keys().filter(|p| !after.contains_key(*p)))
        .collect();
    a.table.row(
        "writes outside cache/ and figures/",
        format!("{} changed: {changed:?}", changed.len()),
        changed.is_empty(),
    );

    // A result the test cannot read: does the tool itself (a fresh process)
    // find it damaged?
    if !a.unreadable.is_empty() {
        let v = a.s.cli(&["verify", "--json"]);
        let rows = format!(
            "{:?}; verify (exit {}): {}",
            a.unreadable,
            v.code,
            v.stdout.replace('\n', " ")
        );
        a.table.row("results unreadable to the test", rows, false);
    }
    let table = a.table.render();
    println!(
        "attack list (ATTACK_SEED={seed}; an uninterrupted long run takes {long_wall:.2} s; the attacks {:.0} s):\n{table}",
        started.elapsed().as_secs_f64()
    );
    let failed = a.table.rows.iter().filter(|r| !r.2).count();
    assert_eq!(failed, 0, "{failed} attempt(s) failed (ATTACK_SEED={seed}):\n{table}");
    assert!(
        kills + commit_kills >= 10,
        "only {} kills landed:\n{table}",
        kills + commit_kills
    );
}

fn tamper_steps(p: &Path) {
    open_rw(p).attr("steps").unwrap().write_scalar(&1u64).unwrap();
}

/// The `commit` figure drawn (and its result present) before a tamper.
fn s_draw(a: &Attack) {
    a.s.cli(&["reproduce-figure", "commit"]).ok();
}

fn flip(p: &Path, at: usize) {
    let mut b = std::fs::read(p).unwrap();
    let k = at.min(b.len() - 1);
    b[k] ^= 0x10;
    std::fs::write(p, b).unwrap();
}

fn first_line(s: &str) -> String {
    s.lines().next().unwrap_or("").chars().take(90).collect()
}

fn short(err: &str) -> String {
    let said: Vec<&str> = err
        .lines()
        .filter(|l| l.contains("discard") || l.contains("recomput") || l.contains("resum"))
        .collect();
    if said.is_empty() {
        String::new()
    } else {
        format!("; said: {}", first_line(said[0]))
    }
}
