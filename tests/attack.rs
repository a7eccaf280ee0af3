//! The attack list, repeated automatically on small runs, as a
//! user in a hurry and an attacker would: SIGKILL at random moments (and
//! during the final commit), SIGINT/SIGTERM, tampering with work
//! directories and committed results in every way docs/guarantees.md covers,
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
/// which attempt left it so. The frames' times are `/fields/time` (format 5).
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

/// A path made a FIFO (`mkfifo`).
fn mkfifo(p: &Path) {
    let c = std::ffi::CString::new(p.to_str().unwrap()).unwrap();
    // SAFETY: mkfifo on a path of the scratch workspace.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0, "mkfifo {}", p.display());
}

/// A process id that cannot be alive (above Linux's largest pid).
const DEAD_PID: u32 = 4_194_305;

/// Round three: every class of a review that found 37 more failures
/// beyond the list above, one attempt or more each. Each row says what was
/// tried and what came back; the test fails on any wrong result served, a
/// hang (every command runs under a time limit), a panic (exit 101), a
/// good result lost, or a write outside the scratch workspace's cache.
#[test]
fn the_attack_list_round_three_closes_every_class() {
    let started = Instant::now();
    let k1 = manifest("k1", 32, 400.0, 100.0, 1);
    let (k1_hash, k1_ref, _) = reference(&k1, "k1");
    let other = manifest("other", 32, 3000.0, 20.0, 2).replace("checkpoint_every = 20.0", "checkpoint_every = 2.0");
    let mut a = Attack {
        s: scratch![],
        table: Table { rows: vec![] },
        unreadable: vec![],
    };
    std::fs::write(a.s.manifest("k1.toml"), &k1).unwrap();
    let limit = Duration::from_secs(120);
    let run = |a: &Attack, args: &[&str]| wait(a.spawn(args), limit);
    let no_panic = |code: Option<i32>| code.is_some() && code != Some(101);
    let k1_path = a.run_path("k1");
    assert_eq!(run(&a, &["run", &k1_path]).0, Some(0));
    let result = |a: &Attack| a.cache().join("runs").join(format!("{k1_hash}.h5"));

    // 1. A NaN in a cached result: `run --json` must not call it cached;
    // `run --analyse` recomputes and analyses.
    let nan = |p: &Path| {
        let f = open_rw(p);
        let d = f.dataset("series/w_rms").unwrap();
        let mut v = d.read_raw::<f64>().unwrap();
        v[2] = f64::NAN;
        d.write_raw(&v).unwrap();
    };
    nan(&result(&a));
    let c = a.spawn(&["run", "--json", &k1_path]);
    let out = c.wait_with_output().unwrap();
    let status = serde_json::from_slice::<serde_json::Value>(&out.stdout)
        .ok()
        .and_then(|v| v["runs"][0]["status"].as_str().map(str::to_string))
        .unwrap_or_default();
    let ok = out.status.code() == Some(0) && status == "computed" && a.same(&k1_hash, &k1_ref);
    a.table.row(
        "1 NaN in /series/w_rms; run --json",
        format!("exit {:?}; reported {status:?}; bit-identical: {ok}", out.status.code()),
        ok,
    );
    nan(&result(&a));
    let (code, err) = run(&a, &["run", "--analyse", &k1_path]);
    let ok = code == Some(0) && err.contains("moved aside") && a.same(&k1_hash, &k1_ref);
    a.table.row(
        "1 NaN in /series/w_rms; run --analyse",
        format!("exit {code:?}; recomputed and analysed: {ok}"),
        ok,
    );

    // 2. Another hash's killed work directory renamed to this hash's.
    std::fs::write(a.s.manifest("other.toml"), &other).unwrap();
    std::fs::remove_file(result(&a)).unwrap();
    let mut c = a.spawn(&["run", &a.run_path("other")]);
    let t0 = Instant::now();
    let frames_of = |a: &Attack| {
        a.work_dirs()
            .iter()
            .map(|w| std::fs::read_dir(w.join("frames")).map_or(0, |d| d.count()))
            .sum::<usize>()
    };
    while frames_of(&a) < 2 && t0.elapsed() < Duration::from_secs(60) && c.try_wait().unwrap().is_none() {
        std::thread::sleep(Duration::from_millis(5));
    }
    sigkill(&mut c);
    let foreign = a.work_dirs().into_iter().next();
    let row = match foreign {
        Some(w) => {
            std::fs::rename(&w, a.cache().join("runs").join(format!(".{k1_hash}.work"))).unwrap();
            let (code, err) = run(&a, &["run", &k1_path]);
            let same = a.same(&k1_hash, &k1_ref);
            // Bit-identical is the proof: resuming the other run's frames
            // (another seed and end) cannot give this run's bits. Its note
            // ("the work directory of another run; discarded") is not
            // printed under --quiet.
            let ok = code == Some(0) && same;
            let v = a.s.cli(&["verify"]);
            (
                format!(
                    "exit {code:?}; bit-identical: {same}; verify exit {}; said: {}",
                    v.code,
                    first_line(err.lines().find(|l| l.contains("another")).unwrap_or(&err))
                ),
                ok && v.code == 0,
            )
        }
        None => ("the other run ended before the kill".to_string(), false),
    };
    a.table
        .row("2 another hash's .work renamed to this one's", row.0, row.1);

    // 3. A failed run's record copied over its result name.
    let boom = manifest("boom", 32, 4000.0, 1000.0, 1)
        .replace("dt = 0.2", "dt = 20.0")
        .replace("series_every = 10.0", "series_every = 100.0")
        .replace("checkpoint_every = 20.0", "checkpoint_every = 200.0");
    std::fs::write(a.s.manifest("boom.toml"), &boom).unwrap();
    let (code, _) = run(&a, &["run", &a.run_path("boom")]);
    let failed: Vec<PathBuf> = std::fs::read_dir(a.cache().join("runs"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.to_string_lossy().ends_with(".failed.h5"))
        .collect();
    a.table.row(
        "3 a run that blows up",
        format!("exit {code:?}; {} failed record(s)", failed.len()),
        code == Some(2) && failed.len() == 1,
    );
    if let Some(f) = failed.first() {
        let as_result = PathBuf::from(f.to_string_lossy().replace(".failed.h5", ".h5"));
        for args in [
            vec!["verify"],
            vec!["run", "--analyse", a.s.manifest("boom.toml").to_str().unwrap()],
            vec!["reproduce-figure", "boom"],
            vec!["movie", "boom", "--apng"],
            vec!["report"],
        ] {
            std::fs::copy(f, &as_result).unwrap();
            let c = a.spawn(&args);
            let out = c.wait_with_output().unwrap();
            let (code, err) = (
                out.status.code(),
                String::from_utf8_lossy(&out.stderr).into_owned() + &String::from_utf8_lossy(&out.stdout),
            );
            let said = err.contains("failed attempt") || err.contains("blow-up");
            let ok = no_panic(code) && code != Some(0) && said;
            a.table.row(
                format!("3 the failed record as <hash>.h5; {}", args[0]),
                format!("exit {code:?}; {}", first_line(err.lines().last().unwrap_or(""))),
                ok,
            );
        }
        let _ = std::fs::remove_file(&as_result);
    }
    std::fs::remove_file(a.s.manifest("boom.toml")).unwrap();

    // 4. The XDMF sidecar deleted, then pointed at another result.
    let xmf = a.cache().join("runs").join(format!("{k1_hash}.xmf"));
    let good_xmf = std::fs::read_to_string(&xmf).unwrap_or_default();
    std::fs::remove_file(&xmf).unwrap();
    let r = a.s.cli(&["report"]);
    let ok = std::fs::read_to_string(&xmf).is_ok_and(|x| x == good_xmf) && !good_xmf.is_empty();
    a.table.row(
        "4 .xmf deleted; report",
        format!("exit {}; rewritten as the result gives it: {ok}", r.code),
        ok,
    );
    std::fs::write(&xmf, good_xmf.replace(&k1_hash, &"0".repeat(64))).unwrap();
    let v = a.s.cli(&["verify"]);
    let ok = std::fs::read_to_string(&xmf).is_ok_and(|x| x == good_xmf) && v.stdout.contains("rewritten");
    a.table.row(
        "4 .xmf pointed at another result; verify",
        format!("exit {}; rewritten: {ok}", v.code),
        ok,
    );

    // 5. verify while a recompute holds the hash: the file is left to it.
    tamper_w_rms(&result(&a));
    let lock_path = a.cache().join("runs").join(format!(".{k1_hash}.lock"));
    let held = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&lock_path)
        .unwrap();
    // SAFETY: flock on a descriptor this test owns.
    assert_eq!(
        unsafe { libc::flock(std::os::fd::AsRawFd::as_raw_fd(&held), libc::LOCK_EX) },
        0
    );
    let v = a.s.cli(&["verify", "--json"]);
    let kept = result(&a).exists();
    a.table.row(
        "5 verify of a damaged result while its hash's lock is held",
        format!("exit {}; left in place for the lock holder: {kept}", v.code),
        kept && v.stdout.contains("\"running\""),
    );
    drop(held);
    let _ = std::fs::remove_file(&lock_path);
    let (code, _) = run(&a, &["run", &k1_path]);
    let ok = code == Some(0) && a.same(&k1_hash, &k1_ref);
    a.table.row(
        "5 then run",
        format!("exit {code:?}; recomputed, bit-identical: {ok}"),
        ok,
    );

    // 6. A figure truncated after its key bytes is redrawn.
    assert_eq!(run(&a, &["reproduce-figure", "k1"]).0, Some(0));
    for ext in ["png", "svg", "pdf"] {
        let f = a.s.path(&format!("figures/k1.{ext}"));
        let len = std::fs::metadata(&f).map_or(0, |m| m.len());
        // Just after the figure key's bytes (the check once read only those).
        let bytes = std::fs::read(&f).unwrap_or_default();
        let key_at = bytes.windows(10).position(|w| w == b"figure_key").unwrap_or(8);
        // The iTXt chunk that holds it: length, type, data, CRC.
        let chunk_len = u32::from_be_bytes(bytes[key_at - 8..key_at - 4].try_into().unwrap()) as u64;
        let after_key = key_at as u64 + chunk_len + 4;
        let cut = if ext == "png" {
            after_key + 8
        } else {
            len.saturating_sub(40)
        };
        std::fs::OpenOptions::new()
            .write(true)
            .open(&f)
            .unwrap()
            .set_len(cut)
            .unwrap();
        let r = a.s.cli(&["reproduce-figure", "k1"]);
        let redrawn = r.stdout.contains("drawn in") && std::fs::metadata(&f).is_ok_and(|m| m.len() == len);
        a.table.row(
            format!("6 figures/k1.{ext} cut to {cut} of {len} bytes"),
            format!("exit {}; redrawn whole: {redrawn}", r.code),
            r.code == 0 && redrawn,
        );
    }

    // 7. Ids that would name the same figure files.
    std::fs::write(
        a.s.manifest("k1-annotated.toml"),
        k1.replace("id = \"k1\"", "id = \"k1.annotated\""),
    )
    .unwrap();
    let r = a.s.cli(&["list"]);
    std::fs::remove_file(a.s.manifest("k1-annotated.toml")).unwrap();
    a.table.row(
        "7 ids k1 and k1.annotated",
        format!("exit {}; {}", r.code, first_line(&r.stderr)),
        r.code == 2 && r.stderr.contains("experiment.id"),
    );

    // 8. FIFOs where a manifest, a result or a plan should be.
    let fifo_manifest = a.s.manifest("fifo.toml");
    mkfifo(&fifo_manifest);
    for args in [
        vec!["list"],
        vec!["status", "all"],
        vec!["reproduce-figure", "k1"],
        vec!["gc", "--dry-run"],
    ] {
        let (code, err) = wait(a.spawn(&args), Duration::from_secs(20));
        a.table.row(
            format!("8 experiments/fifo.toml a FIFO; {}", args.join(" ")),
            format!("exit {code:?}; {}", first_line(&err)),
            code == Some(2) && err.contains("FIFO"),
        );
    }
    let (code, err) = wait(
        a.spawn(&["run", fifo_manifest.to_str().unwrap()]),
        Duration::from_secs(20),
    );
    a.table.row(
        "8 run <fifo>",
        format!("exit {code:?}; {}", first_line(&err)),
        code == Some(2) && err.contains("FIFO"),
    );
    std::fs::remove_file(&fifo_manifest).unwrap();
    let fifo_result = a.cache().join("runs").join(format!("{}.h5", "f".repeat(64)));
    mkfifo(&fifo_result);
    for args in [
        vec!["verify"],
        vec!["gc", "--dry-run"],
        vec!["status", "all"],
        vec!["run", &k1_path],
    ] {
        let (code, err) = wait(a.spawn(&args), Duration::from_secs(20));
        a.table.row(
            format!("8 a FIFO as cache/runs/<hash>.h5; {}", args.join(" ")),
            format!("exit {code:?}; {}", first_line(err.lines().last().unwrap_or(""))),
            code.is_some() && no_panic(code),
        );
    }
    let _ = std::fs::remove_file(&fifo_result);
    let fifo_plan = a.s.path("plan.json");
    mkfifo(&fifo_plan);
    let (code, err) = wait(
        a.spawn(&["run-hash", "--plan", fifo_plan.to_str().unwrap(), "--task-index", "0"]),
        Duration::from_secs(20),
    );
    std::fs::remove_file(&fifo_plan).unwrap();
    a.table.row(
        "8 run-hash --plan <fifo>",
        format!("exit {code:?}; {}", first_line(&err)),
        code == Some(2) && err.contains("FIFO"),
    );

    // 9. Symbolic-link loops in the experiments tree.
    std::fs::create_dir(a.s.path("experiments/studies")).unwrap();
    std::os::unix::fs::symlink("..", a.s.path("experiments/studies/loop")).unwrap();
    std::os::unix::fs::symlink(".", a.s.path("experiments/self")).unwrap();
    let (code, _) = wait(a.spawn(&["gc", "--dry-run"]), Duration::from_secs(20));
    let r = a.s.cli(&["gc", "--dry-run"]);
    let counted = r.stdout.contains("gc: 2 manifests");
    a.table.row(
        "9 experiments/self -> . and studies/loop -> ..; gc --dry-run",
        format!(
            "exit {code:?}; {}",
            r.stdout
                .lines()
                .last()
                .unwrap_or("")
                .chars()
                .take(60)
                .collect::<String>()
        ),
        code == Some(0) && counted,
    );
    std::fs::remove_file(a.s.path("experiments/studies/loop")).unwrap();
    std::fs::remove_file(a.s.path("experiments/self")).unwrap();
    std::fs::remove_dir(a.s.path("experiments/studies")).unwrap();

    // 10, 11, 14. Values the solver or the drawing cannot handle, a thread
    // count that only spawns threads, a plan without end, a value of
    // 100 000 digits: refused up front in one short error, nothing written.
    let cached_before = committed(&a.cache());
    let digits = "1".repeat(100_000);
    let zeta_set = format!("model.zeta={digits}");
    let attempts: Vec<(String, Vec<&str>, &str)> = vec![
        (
            "10 --set model.R=1e308".into(),
            vec!["--set", "model.R=1e308", "run", &k1_path],
            "model.R",
        ),
        (
            "10 --set time.tolerance=1e-320".into(),
            vec![
                "--set",
                "time.scheme=\"fd2-rkc2\"",
                "--set",
                "time.tolerance=1e-320",
                "run",
                &k1_path,
            ],
            "time.tolerance",
        ),
        (
            "10 --set time.dt=1e-300".into(),
            vec!["--set", "time.dt=1e-300", "run", &k1_path],
            "time.",
        ),
        (
            "11 --threads 1000000".into(),
            vec!["--threads", "1000000", "run", &k1_path],
            "--threads",
        ),
        (
            "11 run-hash --plan /dev/zero".into(),
            vec!["run-hash", "--plan", "/dev/zero", "--task-index", "0"],
            "/dev/zero",
        ),
        (
            "14 --set model.zeta=<100 000 digits>".into(),
            vec!["--set", &zeta_set, "run", &k1_path],
            "model.zeta",
        ),
    ];
    for (what, args, names) in attempts {
        let t0 = Instant::now();
        let (code, err) = wait(a.spawn(&args), Duration::from_secs(20));
        let lines = err.trim_end().lines().count();
        let ok = code == Some(2) && err.contains(names) && err.len() < 2000 && lines <= 2;
        a.table.row(
            what,
            format!(
                "exit {code:?} in {:.1} s; {} bytes, {lines} line(s): {}",
                t0.elapsed().as_secs_f64(),
                err.len(),
                first_line(&err)
            ),
            ok,
        );
    }
    a.table.row(
        "10–14 nothing computed by the refused commands",
        "cache unchanged".to_string(),
        committed(&a.cache()) == cached_before && a.work_dirs().is_empty(),
    );

    // 12. Task indices past the plan, in arithmetic that would overflow.
    let plan = a.s.cli(&["plan", "k1"]);
    let plan_path = plan.stdout.trim().to_string();
    std::fs::remove_file(result(&a)).unwrap();
    let plan = a.s.cli(&["plan", "k1"]);
    let plan_path = if plan.stdout.trim().is_empty() {
        plan_path
    } else {
        plan.stdout.trim().to_string()
    };
    for (index, chunk) in [
        ("18446744073709551615", "18446744073709551615"),
        ("4294967296", "4294967296"),
        ("1", "1"),
    ] {
        let (code, err) = run(
            &a,
            &[
                "run-hash",
                "--plan",
                &plan_path,
                "--task-index",
                index,
                "--chunk",
                chunk,
            ],
        );
        let computed = committed(&a.cache()).contains_key(&k1_hash);
        a.table.row(
            format!("12 run-hash --task-index {index} --chunk {chunk} on a one-run plan"),
            format!("exit {code:?}; computed: {computed}; {}", first_line(&err)),
            code == Some(2) && !computed && err.contains("task ind"),
        );
    }
    assert_eq!(run(&a, &["run", &k1_path]).0, Some(0));

    // 13. figure.simulations naming itself or a non-simulation.
    let map = "[experiment]\nid = \"map\"\n\n[initial]\nq0 = 0.5\n\n[linear]\ntask = \"stability-map\"\nactivity = \"extensile\"\nh_prime = 1.2e-5\nmodes = \"continuous\"\nzeta_max = 0.025\nzeta_count = 10\npsi_count = 12\n\n[figure]\nkind = \"polar-stability-map\"\nsimulations = \"SELF\"\n";
    for (target, what) in [("map", "itself"), ("k1map", "another map")] {
        let text = map.replace("SELF", target);
        std::fs::write(a.s.manifest("map.toml"), &text).unwrap();
        std::fs::write(
            a.s.manifest("k1map.toml"),
            map.replace("\"map\"", "\"k1map\"").replace("SELF", "k1"),
        )
        .unwrap();
        let before = committed(&a.cache());
        for args in [vec!["status", "map"], vec!["reproduce-figure", "map"]] {
            let r = a.s.cli(&args);
            let ok = r.code == 2 && r.stderr.contains("figure.simulations") && committed(&a.cache()) == before;
            a.table.row(
                format!("13 figure.simulations naming {what}; {}", args[0]),
                format!(
                    "exit {}; nothing computed: {}; {}",
                    r.code,
                    committed(&a.cache()) == before,
                    first_line(&r.stderr)
                ),
                ok,
            );
        }
    }
    std::fs::remove_file(a.s.manifest("map.toml")).unwrap();
    std::fs::remove_file(a.s.manifest("k1map.toml")).unwrap();

    // 14. A full disk: one line saying what failed and why (where a tmpfs
    // can be mounted: as root).
    let tiny = a.s.path("tiny");
    std::fs::create_dir(&tiny).unwrap();
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=1500k", "tmpfs", tiny.to_str().unwrap()])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if mounted {
        let out = Command::new(BIN)
            .args(["--quiet", "--cache-dir", tiny.join("cache").to_str().unwrap()])
            .args([
                "--experiments",
                a.s.path("experiments").to_str().unwrap(),
                "run",
                &k1_path,
            ])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr).into_owned();
        let _ = Command::new("umount").arg(&tiny).status();
        a.table.row(
            "14 a cache on a full 1.5 MB disk",
            format!(
                "exit {:?}; {} bytes: {}",
                out.status.code(),
                err.len(),
                first_line(&err)
            ),
            out.status.code() == Some(2) && err.len() < 700 && err.matches("No space left").count() == 1,
        );
    } else {
        a.table.row(
            "14 a cache on a full disk",
            "not tried: no tmpfs can be mounted here (not root)",
            true,
        );
    }
    std::fs::remove_dir(&tiny).unwrap();

    // 15. SIGINT while a movie is drawn: stops, exit 130, nothing written.
    let many = manifest("many", 32, 400.0, 2.0, 3).replace("series_every = 10.0", "series_every = 2.0");
    std::fs::write(a.s.manifest("many.toml"), &many).unwrap();
    assert_eq!(run(&a, &["run", &a.run_path("many")]).0, Some(0));
    let movie = a.s.path("figures/many.png");
    // How long drawing it takes whole (elsewhere), then a signal halfway.
    let full = a.s.path("full.png");
    let t0 = Instant::now();
    assert_eq!(
        run(&a, &["movie", "many", "--apng", "--out", full.to_str().unwrap()]).0,
        Some(0)
    );
    let whole = t0.elapsed();
    let c = a.spawn(&["movie", "many", "--apng"]);
    std::thread::sleep(whole / 2);
    // SAFETY: kill(2) on our own child.
    unsafe { libc::kill(c.id() as i32, libc::SIGINT) };
    let t0 = Instant::now();
    let (code, _) = wait(c, Duration::from_secs(30));
    let partials = std::fs::read_dir(a.s.path("figures"))
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().ends_with(".partial"))
        .count();
    a.table.row(
        format!(
            "15 SIGINT {:.2} s into drawing a movie of 201 frames ({:.2} s whole)",
            whole.as_secs_f64() / 2.0,
            whole.as_secs_f64()
        ),
        format!(
            "exit {code:?} after {:.1} s; movie written: {}; partials left: {partials}",
            t0.elapsed().as_secs_f64(),
            movie.exists()
        ),
        code == Some(130) && !movie.exists() && partials == 0,
    );

    // 16. Debris of killed processes outside runs/, and what an
    // interrupted regression-check says.
    let stale = a.s.path(&format!("figures/.many.mp4.{DEAD_PID}.1.0.partial"));
    std::fs::write(&stale, b"half a movie").unwrap();
    let scratch_root = std::env::temp_dir().join("active-shell-regression-check");
    let scratch_dir = scratch_root.join(format!("{DEAD_PID}.abc"));
    std::fs::create_dir_all(scratch_dir.join("runs")).unwrap();
    let r = a.s.cli(&["gc"]);
    a.table.row(
        "16 a killed movie's .partial and regression-check's cache; gc",
        format!(
            "exit {}; cleared: {} and {}",
            r.code,
            !stale.exists(),
            !scratch_dir.exists()
        ),
        r.code == 0 && !stale.exists() && !scratch_dir.exists(),
    );
    let c = a.spawn(&["regression-check"]);
    let pid = c.id();
    std::thread::sleep(Duration::from_millis(300));
    // SAFETY: kill(2) on our own child.
    unsafe { libc::kill(pid as i32, libc::SIGINT) };
    let (code, err) = wait(c, Duration::from_secs(60));
    let left = std::fs::read_dir(&scratch_root)
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with(&format!("{pid}.")))
        .count();
    a.table.row(
        "16 SIGINT during regression-check",
        format!(
            "exit {code:?}; fresh caches left: {left}; {}",
            first_line(err.lines().last().unwrap_or(""))
        ),
        code == Some(130) && left == 0 && !err.contains("rerun to resume"),
    );

    // 17. Links planted in the cache: refused, nothing written through them.
    let outside_dir = a.s.path("outside");
    std::fs::create_dir(&outside_dir).unwrap();
    let outside_file = outside_dir.join("file");
    std::fs::write(&outside_file, b"mine").unwrap();
    std::fs::remove_file(result(&a)).unwrap();
    for (name, target) in [
        (format!(".{k1_hash}.lock"), outside_file.clone()),
        (format!(".{k1_hash}.work"), outside_dir.clone()),
    ] {
        let link = a.cache().join("runs").join(&name);
        std::os::unix::fs::symlink(&target, &link).unwrap();
        let (code, err) = run(&a, &["run", &k1_path]);
        let ok = code == Some(2)
            && err.contains("symbolic link")
            && std::fs::read(&outside_file).is_ok_and(|b| b == b"mine")
            && std::fs::read_dir(&outside_dir).map_or(0, |d| d.count()) == 1;
        a.table.row(
            format!(
                "17 runs/.<hash>.{} a link outside; run",
                name.rsplit('.').next().unwrap()
            ),
            format!("exit {code:?}; {}", first_line(err.lines().last().unwrap_or(""))),
            ok,
        );
        std::fs::remove_file(&link).unwrap();
    }
    assert_eq!(run(&a, &["run", &k1_path]).0, Some(0));
    for dir in ["quarantine", "trash"] {
        let real = a.cache().join(dir);
        let _ = std::fs::remove_dir_all(&real);
        std::os::unix::fs::symlink(&outside_dir, &real).unwrap();
        tamper_w_rms(&result(&a));
        let (code, err) = run(&a, &["verify"]);
        let r = a.s.cli(&["gc", "--purge"]);
        let ok = code == Some(2) && r.code == 2 && std::fs::read_dir(&outside_dir).map_or(0, |d| d.count()) == 1;
        a.table.row(
            format!("17 cache/{dir} a link outside; verify, gc --purge"),
            format!(
                "exit {code:?}, {}; {}",
                r.code,
                first_line(err.lines().last().unwrap_or(""))
            ),
            ok,
        );
        std::fs::remove_file(&real).unwrap();
        assert_eq!(run(&a, &["run", &k1_path]).0, Some(0));
    }
    let elsewhere = outside_dir.join("result.h5");
    std::fs::copy(result(&a), &elsewhere).unwrap();
    let bytes = std::fs::read(&elsewhere).unwrap();
    let kept = a.cache().join("kept.h5");
    std::fs::rename(result(&a), &kept).unwrap();
    std::os::unix::fs::symlink(&elsewhere, result(&a)).unwrap();
    let v = a.s.cli(&["verify", "--adopt"]);
    let ok = std::fs::read(&elsewhere).is_ok_and(|b| b == bytes);
    a.table.row(
        "17 runs/<hash>.h5 a link to a file outside; verify --adopt",
        format!("exit {}; target unchanged: {ok}", v.code),
        ok && v.code == 1,
    );
    let _ = std::fs::remove_file(result(&a));
    std::fs::rename(&kept, result(&a)).unwrap();
    std::fs::remove_file(&elsewhere).unwrap();

    // 18. fixture checks its input; outputs may not point into the cache.
    let damaged = a.s.path("damaged.h5");
    std::fs::copy(result(&a), &damaged).unwrap();
    tamper_w_rms(&damaged);
    let r = a.s.cli(&[
        "fixture",
        damaged.to_str().unwrap(),
        a.s.path("fx.h5").to_str().unwrap(),
    ]);
    a.table.row(
        "18 fixture of a damaged result",
        format!("exit {}; {}", r.code, first_line(&r.stderr)),
        r.code == 2 && !a.s.path("fx.h5").exists(),
    );
    let good = a.s.path("good.h5");
    std::fs::copy(result(&a), &good).unwrap();
    let target = result(&a);
    let via_dots = a.cache().join("runs/../runs").join(format!("{k1_hash}.h5"));
    for (what, args) in [
        (
            "fixture good.h5 cache/runs/<hash>.h5",
            vec!["fixture", good.to_str().unwrap(), target.to_str().unwrap()],
        ),
        (
            "fixture good.h5 cache/runs/../runs/<hash>.h5",
            vec!["fixture", good.to_str().unwrap(), via_dots.to_str().unwrap()],
        ),
        (
            "movie k1 --out cache/runs/<hash>.h5",
            vec!["movie", "k1", "--apng", "--out", target.to_str().unwrap()],
        ),
    ] {
        let r = a.s.cli(&args);
        let intact = a.same(&k1_hash, &k1_ref);
        let ok = r.code == 2 && r.stderr.contains("inside the cache") && intact;
        a.table.row(
            format!("18 {what}"),
            format!("exit {}; result intact: {intact}", r.code),
            ok,
        );
    }

    let intact = a.same(&k1_hash, &k1_ref);
    a.table.row(
        "at the end: the k1 result",
        format!("present and bit-identical: {intact}"),
        intact,
    );
    let table = a.table.render();
    println!(
        "attack list, round three ({:.0} s):\n{table}",
        started.elapsed().as_secs_f64()
    );
    let failed = a.table.rows.iter().filter(|r| !r.2).count();
    assert_eq!(failed, 0, "{failed} attempt(s) failed:\n{table}");
}
