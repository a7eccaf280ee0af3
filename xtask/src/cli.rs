//! The command line. Exit codes: 0 success, 1 a check failed, 2 bad input
//! (manifest, arguments) or an error while computing.

use crate::catalog::Catalog;
use crate::context::{workspace_root, Context};
use crate::pipeline::{ensure, resolve, Outcome, Resolved, Status};
use crate::regression::{self, Header, RegressionFile};
use crate::render::Drawn;
use crate::selection::{resolve_targets, Selection};
use anyhow::{bail, Result};
use clap::{Parser, Subcommand};
use serde_json::json;
use std::path::{Path, PathBuf};
use std::time::Instant;
use store::Store;

#[derive(Parser, Debug)]
#[command(
    name = "xtask",
    version,
    about = "Reproducible figure pipeline for active nematic shells: manifests → cached HDF5 results → figures, checked against regression data"
)]
struct Cli {
    /// Result cache [default: <workspace>/cache]
    #[arg(long, global = true, env = "ACTIVE_SHELL_CACHE", value_name = "DIR")]
    cache_dir: Option<PathBuf>,
    /// Directory of experiment manifests [default: <workspace>/experiments]
    #[arg(long, global = true, env = "ACTIVE_SHELL_EXPERIMENTS", value_name = "DIR")]
    experiments: Option<PathBuf>,
    /// Where figures are written [default: <workspace>/figures]
    #[arg(long, global = true, env = "ACTIVE_SHELL_FIGURES", value_name = "DIR")]
    figures_dir: Option<PathBuf>,
    /// Regression data [default: <workspace>/tests/regression]
    #[arg(long, global = true, env = "ACTIVE_SHELL_REGRESSION", value_name = "DIR")]
    regression_dir: Option<PathBuf>,
    /// Worker threads [default: all cores]; results do not depend on it
    #[arg(long, global = true, env = "ACTIVE_SHELL_THREADS")]
    threads: Option<usize>,
    /// No progress or status lines on stderr
    #[arg(long, short, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum Executor {
    Local,
    Slurm,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Compute what is missing and draw figures/<id>.png and .svg
    ReproduceFigure {
        /// Experiment ids, globs over ids ('fig2*'), or `all`
        #[arg(required = true, value_name = "TARGET")]
        targets: Vec<String>,
        #[arg(long, default_value = spec::DEFAULT_PROFILE)]
        profile: String,
        /// Recompute even cached results
        #[arg(long)]
        force: bool,
        /// List what would be computed (as `status` does) and stop
        #[arg(long, short = 'n')]
        dry_run: bool,
        /// Where missing runs are computed: here, or as a Slurm job array
        #[arg(long, value_enum, default_value = "local")]
        executor: Executor,
        /// Slurm: runs per array task
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
        chunk: u64,
        /// Slurm: extra sbatch arguments, e.g. "--partition=short --cpus-per-task=4"
        #[arg(long, allow_hyphen_values = true, value_name = "ARGS")]
        sbatch_args: Option<String>,
        /// Slurm: wait for the job to end, then draw the figure
        #[arg(long)]
        wait: bool,
    },
    /// Write the runs still missing (hash, manifest, profile, spec) to <cache>/plans/<id>-<profile>.json
    Plan {
        /// Experiment id, or `all`
        which: String,
        #[arg(long, default_value = spec::DEFAULT_PROFILE)]
        profile: String,
        /// Print the plan itself instead of its path
        #[arg(long)]
        json: bool,
    },
    /// Compute runs by hash (what a Slurm array task runs): hashes from a plan, or found in the experiments
    RunHash {
        /// Hashes to compute [default with --task-index: that task's share of the plan]
        hashes: Vec<String>,
        /// The plan the hashes come from
        #[arg(long)]
        plan: Option<PathBuf>,
        /// Run the plan's runs task-index·chunk … task-index·chunk + chunk − 1
        #[arg(long, requires = "plan")]
        task_index: Option<usize>,
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
        chunk: u64,
        /// Without --plan: the profile to look the hashes up under
        #[arg(long, default_value = spec::DEFAULT_PROFILE)]
        profile: String,
    },
    /// Run (or find in the cache) every point of a manifest anywhere on disk; print the result files
    Run {
        manifest: PathBuf,
        #[arg(long, default_value = spec::DEFAULT_PROFILE)]
        profile: String,
        #[arg(long)]
        force: bool,
        /// A JSON array of {label, kind, hash, path, status, wall_time_s[, analysis]}
        #[arg(long)]
        json: bool,
        /// Classify each simulation (state, pattern, growth, period, wave speed)
        #[arg(long)]
        analyse: bool,
        /// With --analyse: also the pattern of every K-th saved frame (rings, cells, diamonds: when each appears)
        #[arg(long, value_name = "K", requires = "analyse")]
        timeline: Option<usize>,
    },
    /// Experiments with their cache status
    List {
        #[arg(long, default_value = spec::DEFAULT_PROFILE)]
        profile: String,
        #[arg(long)]
        json: bool,
    },
    /// Dry run: what `reproduce-figure` would compute for these targets (dependencies included), with a cost estimate
    Status {
        /// Experiment ids, globs over ids ('fig2*'), or `all`
        #[arg(required = true, value_name = "TARGET")]
        targets: Vec<String>,
        #[arg(long, default_value = spec::DEFAULT_PROFILE)]
        profile: String,
        #[arg(long)]
        json: bool,
    },
    /// Recompute (in a fresh temporary cache unless --cached) and compare with tests/regression
    RegressionCheck {
        /// One experiment id [default: all]
        id: Option<String>,
        /// Check what the cache holds instead of recomputing
        #[arg(long)]
        cached: bool,
        #[arg(long, default_value = spec::DEFAULT_PROFILE)]
        profile: String,
    },
    /// Rewrite the regression data of an experiment (or `all`) from its results
    Bless {
        which: String,
        #[arg(long, default_value = spec::DEFAULT_PROFILE)]
        profile: String,
    },
    /// Solver speed against this machine's memory bandwidth (point-steps/s, STREAM triad)
    Bench {
        /// Fewer steps: a smoke test of the benchmark itself
        #[arg(long)]
        quick: bool,
    },
    /// Animate a simulation's saved frames: w and the director side by side, time-stamped (MP4 through ffmpeg when present, else animated PNG)
    Movie {
        /// Experiment id, or the path of a manifest anywhere on disk
        experiment: String,
        /// The sweep point, by its label [default: the only point]
        #[arg(long)]
        point: Option<String>,
        #[arg(long, default_value = spec::DEFAULT_PROFILE)]
        profile: String,
        /// Frames per second
        #[arg(long, default_value_t = 12, value_parser = clap::value_parser!(u32).range(1..=60))]
        fps: u32,
        /// Output file [default: <figures>/[<profile>/]<id>[-<point>].mp4 or .png]
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write an animated PNG even when ffmpeg is present
        #[arg(long)]
        apng: bool,
    },
    /// The deformed shell of a run (points at R − w), w, ψ and the director as a vector, for ParaView: writes <cache>/runs/<hash>.view.{h5,xmf}
    Paraview {
        /// Experiment id, or the path of a manifest anywhere on disk
        experiment: String,
        /// The sweep point, by its label [default: the only point]
        #[arg(long)]
        point: Option<String>,
        #[arg(long, default_value = spec::DEFAULT_PROFILE)]
        profile: String,
    },
    /// Write a compact copy of a simulation result for the classifier's tests: the series and lines thinned to every K-th row, the last two frames
    Fixture {
        /// A simulation result file (cache/runs/<hash>.h5)
        result: PathBuf,
        /// Where to write the copy
        out: PathBuf,
        /// Keep every K-th series row (and the last)
        #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..))]
        every: u64,
    },
    /// Check every cached result against its content digest; move damaged ones aside (to <cache>/quarantine)
    Verify {
        /// Vouch for results written before digests existed (format 1): give them the digest of their present content
        #[arg(long)]
        adopt: bool,
        /// A JSON array of {hash, kind, experiment, state, reason, moved_to}
        #[arg(long)]
        json: bool,
    },
    /// Move cache entries that no manifest under the experiments tree reaches (any profile) to <cache>/trash; clear debris of killed runs
    Gc {
        /// List only
        #[arg(long)]
        dry_run: bool,
        /// Also empty the trash
        #[arg(long)]
        purge: bool,
    },
}

/// Rust ignores SIGPIPE, so `xtask list | head` would panic on the closed
/// pipe; a command-line tool should end quietly instead, as `cat` does.
pub fn restore_sigpipe() {
    // SAFETY: called first thing in `main`, before any thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// Runs the command line; returns the process exit code.
pub fn main() -> i32 {
    main_with(std::env::args_os())
}

pub fn main_with<I, T>(args: I) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    match run(cli) {
        Ok(code) => code,
        Err(e) => match crate::signals::received() {
            // A run stopped on a signal says where; other work just stops.
            Some(sig) => {
                let stopped = e.chain().find_map(|c| {
                    c.downcast_ref::<solver::RunError>()
                        .filter(|r| matches!(r, solver::RunError::Interrupted { .. }))
                        .map(|r| r.to_string())
                });
                eprintln!("{}", stopped.unwrap_or_else(|| "interrupted; rerun to resume".into()));
                crate::signals::exit_code(sig)
            }
            None => {
                eprintln!("error: {e:#}");
                2
            }
        },
    }
}

fn context(cli: &Cli) -> Context {
    let root = workspace_root();
    Context {
        experiments: cli.experiments.clone().unwrap_or_else(|| root.join("experiments")),
        cache: cli.cache_dir.clone().unwrap_or_else(|| root.join("cache")),
        figures: cli.figures_dir.clone().unwrap_or_else(|| root.join("figures")),
        regression: cli
            .regression_dir
            .clone()
            .unwrap_or_else(|| root.join("tests").join("regression")),
        build: store::BuildInfo::collect(&root),
        quiet: cli.quiet,
        root,
    }
}

fn run(cli: Cli) -> Result<i32> {
    if let Some(n) = cli.threads {
        if n == 0 {
            bail!("--threads: expected a positive integer, got 0");
        }
        rayon::ThreadPoolBuilder::new().num_threads(n).build_global()?;
    }
    let ctx = context(&cli);
    crate::signals::install(vec![ctx.cache.join("runs"), ctx.figures.clone()]);
    match cli.command {
        Command::ReproduceFigure {
            targets,
            profile,
            force,
            dry_run: true,
            ..
        } => crate::dry_run::run(&ctx, &targets, &profile, force, false),
        Command::ReproduceFigure {
            targets,
            profile,
            force,
            executor: Executor::Local,
            ..
        } => reproduce(&ctx, &targets, &profile, force),
        Command::ReproduceFigure {
            targets,
            profile,
            force,
            dry_run: false,
            executor: Executor::Slurm,
            chunk,
            sbatch_args,
            wait,
        } => {
            if force {
                bail!("--force with --executor slurm: remove the results first (`gc`), or run locally");
            }
            let args: Vec<String> = sbatch_args
                .unwrap_or_default()
                .split_whitespace()
                .map(str::to_string)
                .collect();
            let [which] = &targets[..] else {
                bail!("--executor slurm: one target (an id or `all`), got {}", targets.len());
            };
            reproduce_slurm(&ctx, which, &profile, chunk as usize, &args, wait)
        }
        Command::Plan { which, profile, json } => plan_cmd(&ctx, &which, &profile, json),
        Command::RunHash {
            hashes,
            plan,
            task_index,
            chunk,
            profile,
        } => run_hash_cmd(&ctx, &hashes, plan.as_deref(), task_index, chunk as usize, &profile),
        Command::Run {
            manifest,
            profile,
            force,
            json,
            analyse,
            timeline,
        } => run_manifest(&ctx, &manifest, &profile, force, json, analyse, timeline),
        Command::List { profile, json } => list(&ctx, &profile, json),
        Command::Status { targets, profile, json } => crate::dry_run::run(&ctx, &targets, &profile, false, json),
        Command::RegressionCheck { id, cached, profile } => regression_check(&ctx, id.as_deref(), cached, &profile),
        Command::Bless { which, profile } => bless(&ctx, &which, &profile),
        Command::Gc { dry_run, purge } => crate::gc::run(&ctx, dry_run, purge),
        Command::Bench { quick } => Ok(crate::bench::run(quick)),
        Command::Verify { adopt, json } => verify(&ctx, adopt, json),
        Command::Movie {
            experiment,
            point,
            profile,
            fps,
            out,
            apng,
        } => movie(&ctx, &experiment, point.as_deref(), &profile, fps, out, apng),
        Command::Paraview {
            experiment,
            point,
            profile,
        } => paraview(&ctx, &experiment, point.as_deref(), &profile),
        Command::Fixture { result, out, every } => {
            crate::fixture::export(&result, &out, every as usize, &workspace_root())?;
            ctx.say(format!("{} → {}", result.display(), out.display()));
            Ok(0)
        }
    }
}

fn summary(outcomes: &[Outcome]) -> (usize, usize) {
    let computed = outcomes.iter().filter(|o| o.status == Status::Computed).count();
    (computed, outcomes.len() - computed)
}

fn plan_cmd(ctx: &Context, which: &str, profile: &str, json: bool) -> Result<i32> {
    let sel = Selection::resolve(ctx, &[which], profile)?;
    let store = Store::open(&ctx.cache)?;
    let batch = sel.batch();
    let p = crate::plan::plan(&store, which, profile, &batch);
    let path = crate::plan::write(ctx, &p)?;
    if json {
        println!("{}", serde_json::to_string_pretty(&p)?);
    } else {
        println!("{}", path.display());
        ctx.say(format!("{}: {} run(s) missing", p.name(), p.runs.len()));
    }
    Ok(0)
}

/// Finds `hash` among the points of every experiment under `profile`.
/// Finds `hash` among the points of every experiment under `profile`
/// (cached or not: `run-hash` then reports it cached).
fn find_planned(ctx: &Context, hash: &str, profile: &str) -> Result<crate::plan::PlannedRun> {
    let catalog = Catalog::load(&ctx.experiments)?;
    for m in &catalog.manifests {
        let r = resolve(m, profile)?;
        if let Some(i) = r.hashes.iter().position(|h| h == hash) {
            return Ok(crate::plan::planned_run(&r, i));
        }
    }
    bail!(
        "no point of any experiment in {} hashes to {hash} under profile {profile:?}",
        ctx.experiments.display()
    )
}

fn run_hash_cmd(
    ctx: &Context,
    hashes: &[String],
    plan: Option<&Path>,
    task: Option<usize>,
    chunk: usize,
    profile: &str,
) -> Result<i32> {
    let store = Store::open(&ctx.cache)?;
    let runs: Vec<crate::plan::PlannedRun> = match (plan, task) {
        (Some(p), Some(t)) => {
            let plan = crate::plan::read(p)?;
            crate::slurm::task_runs(&plan, t, chunk).to_vec()
        }
        (Some(p), None) => {
            let plan = crate::plan::read(p)?;
            hashes
                .iter()
                .map(|h| {
                    plan.runs
                        .iter()
                        .find(|r| &r.hash == h)
                        .cloned()
                        .ok_or_else(|| anyhow::anyhow!("{}: no run with hash {h}", p.display()))
                })
                .collect::<Result<_>>()?
        }
        (None, _) => hashes
            .iter()
            .map(|h| find_planned(ctx, h, profile))
            .collect::<Result<_>>()?,
    };
    if runs.is_empty() {
        bail!("run-hash: nothing to run (give hashes, or --plan with --task-index)");
    }
    let mut failed = 0;
    for run in &runs {
        match crate::slurm::run_hash(ctx, &store, run) {
            Ok(o) => println!(
                "{} {}: {}",
                run.hash,
                run.label,
                if o == crate::slurm::RunOutcome::Computed {
                    "computed"
                } else {
                    "already cached"
                }
            ),
            Err(e) => {
                failed += 1;
                eprintln!("error: {e:#}");
            }
        }
    }
    Ok(if failed > 0 { 1 } else { 0 })
}

fn reproduce_slurm(
    ctx: &Context,
    which: &str,
    profile: &str,
    chunk: usize,
    sbatch_args: &[String],
    wait: bool,
) -> Result<i32> {
    let sel = Selection::resolve(ctx, &[which], profile)?;
    let store = Store::open(&ctx.cache)?;
    let batch = sel.batch();
    let p = crate::plan::plan(&store, which, profile, &batch);
    if p.runs.is_empty() {
        ctx.say(format!("{}: nothing missing; drawing from the cache", p.name()));
        return reproduce(ctx, &[which.to_string()], profile, false);
    }
    if let Some(last) = crate::slurm::last_submission(ctx, &p.name()) {
        let queued = crate::slurm::queued_tasks(&last.job_id).unwrap_or_default();
        if !queued.is_empty() && p.runs.iter().any(|r| last.hashes.contains(&r.hash)) {
            println!(
                "{}: job {} still has {} task(s) queued or running; not submitting again (`status {which}` to follow)",
                p.name(),
                last.job_id,
                queued.len()
            );
            return Ok(0);
        }
    }
    let path = crate::plan::write(ctx, &p)?;
    let (sub, ok) = crate::slurm::submit(ctx, &p, &path, chunk, sbatch_args, wait)?;
    let tasks = p.runs.len().div_ceil(chunk);
    let logs = crate::slurm::dir(ctx, &p.name()).join("logs");
    println!(
        "{}: submitted job {} ({tasks} task(s) for {} run(s)); logs in {}",
        p.name(),
        sub.job_id,
        p.runs.len(),
        logs.display()
    );
    if ok.is_none() {
        println!("run the same command again when it has ended (or add --wait) to draw; `status {which}` to follow");
        return Ok(0);
    }
    let still = crate::plan::plan(&store, which, profile, &batch);
    if still.runs.is_empty() {
        return reproduce(ctx, &[which.to_string()], profile, false);
    }
    let prog = crate::slurm::progress(ctx, &store, &p.name(), &sub);
    println!(
        "{}: {} of {} run(s) failed; see {}; submitting again runs only those",
        p.name(),
        still.runs.len(),
        p.runs.len(),
        prog.failed_logs
            .iter()
            .map(|l| l.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(1)
}

/// Whether an error chain holds a result that failed verification (and
/// has been moved aside).
fn damaged(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        matches!(
            c.downcast_ref::<store::StoreError>(),
            Some(store::StoreError::Damaged { .. })
        )
    })
}

/// Draws the figure; a result that fails verification on the way (issue
/// 11, item 2) has been moved aside: say so, recompute it, and draw again.
fn draw_recomputing_damaged(
    ctx: &Context,
    store: &Store,
    r: &Resolved,
    deps: &[Resolved],
    force: bool,
) -> Result<Drawn> {
    let mut attempts = r.hashes.len() + deps.iter().map(|d| d.hashes.len()).sum::<usize>() + 1;
    loop {
        match crate::render::draw(ctx, store, r, deps, force) {
            Err(e) if damaged(&e) && attempts > 0 => {
                attempts -= 1;
                eprintln!("{}: {e:#}; recomputing it", r.experiment.id);
                let batch: Vec<&Resolved> = std::iter::once(r).chain(deps).collect();
                crate::pipeline::ensure_all(ctx, store, &batch, false)?;
            }
            other => return other,
        }
    }
}

fn reproduce(ctx: &Context, targets: &[String], profile: &str, force: bool) -> Result<i32> {
    let sel = Selection::resolve(ctx, targets, profile)?;
    let (resolved, deps) = (&sel.targets, &sel.dependencies);
    let store = Store::open(&ctx.cache)?;
    // Everything missing, from every experiment and dependency, in one batch
    // (small runs side by side across experiments).
    let t0 = Instant::now();
    let batch = sel.batch();
    let all = crate::pipeline::ensure_all(ctx, &store, &batch, force)?;
    let t_batch = t0.elapsed().as_secs_f64();
    let mut dep_outcomes = all[resolved.len()..].iter();
    for ((r, deps), own) in resolved.iter().zip(deps).zip(&all) {
        let t0 = Instant::now();
        let mut outcomes = own.clone();
        for _ in deps {
            outcomes.extend(dep_outcomes.next().expect("one per dependency").iter().cloned());
        }
        let t_compute: f64 = outcomes.iter().map(|o| o.wall_time_s).sum();
        let drawn = draw_recomputing_damaged(ctx, &store, r, deps, force)?;
        let (computed, cached) = summary(&outcomes);
        let t_draw = t0.elapsed().as_secs_f64();
        let figure = match &drawn {
            Drawn::Drawn(png, svg) => format!("drawn in {t_draw:.2} s → {}, {}", png.display(), svg.display()),
            Drawn::UpToDate(png, svg) => {
                format!("up to date → {}, {}", png.display(), svg.display())
            }
            Drawn::NoFigure => "no [figure] section".into(),
        };
        println!(
            "{}: {} result(s), {computed} computed, {cached} cached ({t_compute:.2} s of runs); figure {figure}",
            r.experiment.id,
            outcomes.len()
        );
    }
    ctx.say(format!("computing took {t_batch:.1} s of wall time in all"));
    Ok(0)
}

fn run_manifest(
    ctx: &Context,
    manifest: &Path,
    profile: &str,
    force: bool,
    json: bool,
    analyse: bool,
    timeline: Option<usize>,
) -> Result<i32> {
    let m = spec::load_manifest(manifest)?;
    let r = resolve(&m, profile)?;
    let store = Store::open(&ctx.cache)?;
    let outcomes = ensure(ctx, &store, &r, force)?;
    let analyses = outcomes
        .iter()
        .map(|o| {
            (analyse && o.kind == "simulation")
                .then(|| crate::analyse::analyse(&store.open_result(&o.hash)?))
                .transpose()
        })
        .collect::<Result<Vec<_>>>()?;
    let timelines = outcomes
        .iter()
        .map(|o| match timeline {
            Some(k) if o.kind == "simulation" => crate::analyse::timeline(&store.open_result(&o.hash)?, k).map(Some),
            _ => Ok(None),
        })
        .collect::<Result<Vec<_>>>()?;
    if json {
        let rows: Vec<_> = outcomes
            .iter()
            .zip(&analyses)
            .zip(&timelines)
            .map(|((o, a), tl)| {
                let mut v = serde_json::to_value(o).expect("serialisable");
                if let Some(a) = a {
                    v["analysis"] = serde_json::to_value(a).expect("serialisable");
                }
                if let Some(tl) = tl {
                    v["timeline"] = serde_json::to_value(tl).expect("serialisable");
                }
                v
            })
            .collect();
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        for ((o, a), tl) in outcomes.iter().zip(&analyses).zip(&timelines) {
            println!("{}", o.path.display());
            if let Some(a) = a {
                println!("  {}", crate::analyse::one_line(a));
            }
            for r in tl.iter().flatten() {
                println!("    {}", crate::analyse::frame_line(r));
            }
            if let Some(t) = tl.as_deref().and_then(crate::analyse::diamonds_since) {
                println!("    diamonds in every frame read since t = {t}");
            }
        }
        let (computed, cached) = summary(&outcomes);
        ctx.say(format!("{}: {computed} computed, {cached} cached", r.experiment.id));
    }
    Ok(0)
}

/// `cargo xtask verify`: every result against its digest (issue 11, item
/// 2). Exit 1 if any is damaged, or is a format-1 result not adopted.
fn verify(ctx: &Context, adopt: bool, json_out: bool) -> Result<i32> {
    if !ctx.cache.join("runs").is_dir() {
        ctx.say(format!("{}: no cache", ctx.cache.display()));
        return Ok(0);
    }
    let store = Store::open(&ctx.cache)?;
    let mut rows = vec![];
    let mut bad = 0;
    for h in store.hashes()? {
        let (kind, id) = store
            .open_unverified(&h)
            .map(|r| {
                (
                    r.attr_str("kind").unwrap_or_default(),
                    r.attr_str("experiment_id").unwrap_or_default(),
                )
            })
            .unwrap_or_default();
        let (state, reason, moved_to) = match store.verify(&h) {
            store::Verification::Intact => ("intact", String::new(), None),
            store::Verification::Legacy if adopt => match store.adopt(&h) {
                Ok(()) => (
                    "adopted",
                    "format 1: given the digest of its present content".to_string(),
                    None,
                ),
                Err(e) => {
                    bad += 1;
                    ("legacy", e.to_string(), None)
                }
            },
            store::Verification::Legacy => {
                bad += 1;
                (
                    "legacy",
                    "format 1, no digest: `verify --adopt` vouches for it; using it moves it aside".into(),
                    None,
                )
            }
            store::Verification::Damaged(r) => {
                bad += 1;
                ("damaged", r, Some(store.quarantine(&h)?))
            }
        };
        if !json_out {
            println!(
                "{state:<8} {h} {kind:<22} {id}{}{}",
                if reason.is_empty() {
                    String::new()
                } else {
                    format!(": {reason}")
                },
                moved_to
                    .as_ref()
                    .map_or(String::new(), |p| format!(" → {}", p.display()))
            );
        }
        rows.push(
            json!({"hash": h, "kind": kind, "experiment": id, "state": state, "reason": reason, "moved_to": moved_to}),
        );
    }
    if json_out {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    }
    ctx.say(format!("verify: {} results, {bad} not intact", rows.len()));
    Ok(i32::from(bad > 0))
}

/// One simulation point of an experiment (an id in the catalog, or a
/// manifest path), computed if missing: `(its experiment, its index,
/// labels, spec)`.
fn one_simulation_point(
    ctx: &Context,
    store: &Store,
    command: &str,
    experiment: &str,
    point: Option<&str>,
    profile: &str,
) -> Result<(Resolved, usize, Vec<String>, solver::SimSpec)> {
    let m = if experiment.ends_with(".toml") {
        spec::load_manifest(Path::new(experiment))?
    } else {
        let catalog = Catalog::load(&ctx.experiments)?;
        let mut sel = catalog.select(experiment)?;
        anyhow::ensure!(sel.len() == 1, "{command}: name one experiment, not {experiment:?}");
        sel.remove(0).clone()
    };
    let r = resolve(&m, profile)?;
    let labels: Vec<String> = (0..r.hashes.len()).map(|i| r.label(i)).collect();
    let i = match point {
        Some(p) => labels.iter().position(|l| l == p).ok_or_else(|| {
            anyhow::anyhow!(
                "{}: no point labelled {p:?}; the points are {}",
                r.experiment.id,
                labels.join(", ")
            )
        })?,
        None if r.hashes.len() == 1 => 0,
        None => anyhow::bail!(
            "{}: a sweep of {} points; choose one with --point (one of {})",
            r.experiment.id,
            r.hashes.len(),
            labels.join(", ")
        ),
    };
    let spec::RunSpec::Simulation { sim, .. } = &r.experiment.points[i].spec else {
        anyhow::bail!("{}: point {} is not a simulation", r.experiment.id, labels[i]);
    };
    let sim = (**sim).clone();
    let one = Resolved {
        experiment: spec::Experiment {
            points: vec![r.experiment.points[i].clone()],
            ..r.experiment.clone()
        },
        hashes: vec![r.hashes[i].clone()],
    };
    ensure(ctx, store, &one, false)?;
    Ok((r, i, labels, sim))
}

/// `cargo xtask paraview`: the deformed shell of a run for ParaView.
fn paraview(ctx: &Context, experiment: &str, point: Option<&str>, profile: &str) -> Result<i32> {
    let store = Store::open(&ctx.cache)?;
    let (r, i, labels, _) = one_simulation_point(ctx, &store, "paraview", experiment, point, profile)?;
    let xmf = crate::xdmf::write_view(&store, &r.hashes[i])?;
    println!("{}", xmf.display());
    ctx.say(format!(
        "{}: the deformed shell, w, ψ and the director for ParaView (open the .xmf with the XDMF reader)",
        labels[i]
    ));
    Ok(0)
}

/// `cargo xtask movie`: computes the point's run if it is missing, then
/// writes the animation.
fn movie(
    ctx: &Context,
    experiment: &str,
    point: Option<&str>,
    profile: &str,
    fps: u32,
    out: Option<PathBuf>,
    apng: bool,
) -> Result<i32> {
    let store = Store::open(&ctx.cache)?;
    let (r, i, labels, sim) = one_simulation_point(ctx, &store, "movie", experiment, point, profile)?;
    let sim = &sim;
    let format = if apng {
        crate::movie::Format::Apng
    } else {
        crate::movie::available_format()
    };
    let stem = match point {
        Some(p) => format!(
            "{}-{}",
            r.experiment.id,
            p.replace(|c: char| !c.is_ascii_alphanumeric() && c != '-' && c != '.', "_")
        ),
        None => r.experiment.id.clone(),
    };
    // Not `with_extension`: a point label may hold dots (`lambda=-0.05`).
    let out = out.unwrap_or_else(|| {
        let mut p = ctx.figure_stem(&stem, profile).into_os_string();
        p.push(format!(".{}", format.extension()));
        PathBuf::from(p)
    });
    let res = store.open_result(&r.hashes[i])?;
    let a = crate::analyse::analyse(&res)?;
    let text = crate::movie::MovieText {
        title: {
            let title = r.experiment.title.clone().unwrap_or_else(|| r.experiment.id.clone());
            if labels[i] == r.experiment.id {
                title
            } else {
                format!("{title} ({})", labels[i])
            }
        },
        notes: vec![
            crate::panels::run_line(sim, profile),
            format!(
                "classified at the end: {} ({})",
                a.classification.state.name(),
                a.classification.reason
            ),
        ],
        comment: format!(
            "active-shell {} commit {}; experiment {} point {} profile {profile}; result {}",
            ctx.build.crate_version, ctx.build.git_commit, r.experiment.id, labels[i], r.hashes[i]
        ),
    };
    let n = crate::movie::write(&res, &text, &out, format, fps, ctx.quiet)?;
    println!("{}", out.display());
    ctx.say(format!("{}: {n} frames at {fps} fps → {}", labels[i], out.display()));
    Ok(0)
}

fn peek_cached(ctx: &Context, hash: &str) -> bool {
    crate::dry_run::peek(ctx, hash) == store::EntryState::Cached
}

fn list(ctx: &Context, profile: &str, json: bool) -> Result<i32> {
    let catalog = Catalog::load(&ctx.experiments)?;
    let mut rows = vec![];
    for m in &catalog.manifests {
        let r = resolve(m, profile)?;
        let cached = r.hashes.iter().filter(|h| peek_cached(ctx, h)).count();
        let state = if cached == r.hashes.len() {
            "cached".to_string()
        } else if cached == 0 {
            "missing".to_string()
        } else {
            format!("partial {cached}/{}", r.hashes.len())
        };
        rows.push(json!({
            "id": r.experiment.id,
            "paper_figure": r.experiment.paper_figure,
            "title": r.experiment.title,
            "manifest": m.path.display().to_string(),
            "points": r.hashes.len(),
            "cached": cached,
            "status": state,
            "profiles": m.profiles(),
        }));
    }
    if json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        println!("{:<24} {:<6} {:>6}  {:<12} title", "id", "panel", "points", "status");
        for r in &rows {
            println!(
                "{:<24} {:<6} {:>6}  {:<12} {}",
                r["id"].as_str().unwrap_or(""),
                r["paper_figure"].as_str().unwrap_or("-"),
                r["points"],
                r["status"].as_str().unwrap_or(""),
                r["title"].as_str().unwrap_or("")
            );
        }
    }
    Ok(0)
}

fn regression_check(ctx: &Context, id: Option<&str>, cached: bool, profile: &str) -> Result<i32> {
    let resolved = resolve_targets(ctx, &[id.unwrap_or("all")], profile)?;
    let fresh = tempfile::tempdir()?;
    let store = Store::open(if cached { &ctx.cache } else { fresh.path() })?;
    let mut failures = 0;
    for r in &resolved {
        let id = &r.experiment.id;
        if cached {
            if let Some(h) = r.hashes.iter().find(|h| !store.is_cached(h)) {
                println!("{id}: FAIL: --cached, but result {h} is not in {}", ctx.cache.display());
                failures += 1;
                continue;
            }
        } else if !dry_run_matches(ctx, fresh.path(), &store, r, profile)? {
            failures += 1;
            continue;
        }
        let obs = crate::observables::observables(r, &store)?;
        let path = ctx.regression_file(id);
        let expected = match RegressionFile::read(&path) {
            Ok(f) => f,
            Err(e) => {
                println!("{id}: FAIL: {e:#}");
                failures += 1;
                continue;
            }
        };
        if expected.profile != r.experiment.profile {
            println!(
                "{id}: FAIL: {} holds profile {:?}, checked profile is {profile:?}",
                path.display(),
                expected.profile
            );
            failures += 1;
            continue;
        }
        let rows = regression::check(&expected, &obs);
        regression::print_table(id, &rows);
        let bad = rows.iter().filter(|r| !r.pass).count();
        println!(
            "{id}: {} of {} quantities pass{}",
            rows.len() - bad,
            rows.len(),
            if cached {
                " (cached results)"
            } else {
                " (recomputed in a fresh cache)"
            }
        );
        if bad > 0 {
            failures += 1;
        }
    }
    println!(
        "regression-check: {} passed, {failures} failed",
        resolved.len() - failures
    );
    Ok(if failures > 0 { 1 } else { 0 })
}

/// Computes `r` and the experiments its figure draws from into the fresh
/// cache at `cache`, and checks that the dry run listed beforehand exactly
/// what was then computed (issue 11, item 10). Run for every experiment by
/// `regression-check`, so CI tests the dry run on all of them at no extra
/// cost.
fn dry_run_matches(ctx: &Context, cache: &Path, store: &Store, r: &Resolved, profile: &str) -> Result<bool> {
    let fresh = Context {
        cache: cache.to_path_buf(),
        ..ctx.clone()
    };
    let id = r.experiment.id.clone();
    let sel = Selection::resolve(&fresh, std::slice::from_ref(&id), profile)?;
    let listed = crate::dry_run::dry_run(&fresh, &sel, std::slice::from_ref(&id), profile, false);
    let mut listed: Vec<String> = listed.to_compute.into_iter().map(|p| p.hash).collect();
    let all = crate::pipeline::ensure_all(&fresh, store, &sel.batch(), false)?;
    let mut computed: Vec<String> = all
        .iter()
        .flatten()
        .filter(|o| o.status == Status::Computed)
        .map(|o| o.hash.clone())
        .collect();
    listed.sort();
    computed.sort();
    computed.dedup();
    if listed == computed {
        println!(
            "{id}: the dry run listed {} run(s), and computing made exactly those",
            listed.len()
        );
        Ok(true)
    } else {
        let only = |a: &[String], b: &[String]| a.iter().filter(|h| !b.contains(h)).cloned().collect::<Vec<_>>();
        println!(
            "{id}: FAIL: the dry run listed {} run(s), computing made {}; listed only: {:?}; computed only: {:?}",
            listed.len(),
            computed.len(),
            only(&listed, &computed),
            only(&computed, &listed)
        );
        Ok(false)
    }
}

fn bless(ctx: &Context, which: &str, profile: &str) -> Result<i32> {
    let resolved = resolve_targets(ctx, &[which], profile)?;
    let store = Store::open(&ctx.cache)?;
    for r in &resolved {
        ensure(ctx, &store, r, false)?;
        let obs = crate::observables::observables(r, &store)?;
        let path = ctx.regression_file(&r.experiment.id);
        let previous = RegressionFile::read(&path).ok();
        let b = &ctx.build;
        let header = Header {
            blessed_utc: store::provenance::now_utc(),
            git_commit: b.git_commit.clone(),
            git_dirty: b.git_dirty,
            crate_version: b.crate_version.clone(),
            rustc_version: b.rustc_version.clone(),
            host: b.host.clone(),
            result_hashes: r.hashes.clone(),
        };
        regression::bless(&r.experiment.id, profile, header, &obs, previous.as_ref()).write(&path)?;
        println!("{}: {} quantities → {}", r.experiment.id, obs.len(), path.display());
    }
    Ok(0)
}
