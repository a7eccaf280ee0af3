//! What the command line accepts, declared and nothing else (as
//! rust-analyzer's `xtask/src/flags.rs`): one `Args` struct per command,
//! handed whole to that command's module under `commands/`. No command
//! logic lives here.

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(
    name = "xtask",
    version,
    about = "Reproducible figure pipeline for active nematic shells: manifests → cached HDF5 results → figures, checked against regression data"
)]
pub struct Cli {
    /// Result cache [default: <workspace>/cache]
    #[arg(long, global = true, env = "ACTIVE_SHELL_CACHE", value_name = "DIR")]
    pub cache_dir: Option<PathBuf>,
    /// Directory of experiment manifests [default: <workspace>/experiments]
    #[arg(long, global = true, env = "ACTIVE_SHELL_EXPERIMENTS", value_name = "DIR")]
    pub experiments: Option<PathBuf>,
    /// Where figures are written [default: <workspace>/figures]
    #[arg(long, global = true, env = "ACTIVE_SHELL_FIGURES", value_name = "DIR")]
    pub figures_dir: Option<PathBuf>,
    /// Regression data [default: <workspace>/tests/regression]
    #[arg(long, global = true, env = "ACTIVE_SHELL_REGRESSION", value_name = "DIR")]
    pub regression_dir: Option<PathBuf>,
    /// Worker threads [default: all cores]; results do not depend on it
    #[arg(long, global = true, env = "ACTIVE_SHELL_THREADS")]
    pub threads: Option<usize>,
    /// No progress or status lines on stderr
    #[arg(long, short, global = true)]
    pub quiet: bool,
    /// Override a manifest key after the profile, e.g. --set model.zeta=-0.03 (repeatable;
    /// validated and hashed like the manifest's own keys; figures go to figures/<profile>+set-<digest>/)
    #[arg(long = "set", global = true, value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Executor {
    Local,
    Slurm,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Compute what is missing and draw figures/<id>.png and .svg
    ReproduceFigure(ReproduceFigureArgs),
    /// Write the runs still missing (hash, manifest, profile, spec) to <cache>/plans/<id>-<profile>.json
    Plan(PlanArgs),
    /// Compute runs by hash (what a Slurm array task runs): hashes from a plan, or found in the experiments
    RunHash(RunHashArgs),
    /// Run (or find in the cache) every point of a manifest anywhere on disk; print the result files
    Run(RunArgs),
    /// Experiments with their cache status
    List(ListArgs),
    /// Dry run: what `reproduce-figure` would compute for these targets (dependencies included), with a cost estimate
    Status(StatusArgs),
    /// The gallery: every panel with the paper's caption, manifest, classifier verdict, regression status,
    /// run hashes and files, timings and movies, as one static page beside the profile's figures
    Report(ReportArgs),
    /// Recompute (in a fresh temporary cache unless --cached) and compare with tests/regression
    RegressionCheck(RegressionCheckArgs),
    /// Rewrite the regression data of an experiment (or `all`) from its results
    Bless(BlessArgs),
    /// Solver speed against this machine's memory bandwidth (point-steps/s, STREAM triad)
    Bench(BenchArgs),
    /// Animate a simulation's saved frames: w and the director side by side, time-stamped (MP4 through ffmpeg when present, else animated PNG)
    Movie(MovieArgs),
    /// The shell of a run for ParaView: the undeformed cylinder with the displacement to the deformed shell as a vector (Warp By Vector), w, ψ and the director as a vector; writes <cache>/runs/<hash>.view.{h5,xmf}
    Paraview(ParaviewArgs),
    /// Write a compact copy of a simulation result for the classifier's tests: the series and lines thinned to every K-th row, the last two frames
    Fixture(FixtureArgs),
    /// Check every cached result against its content digest; move damaged ones aside (to <cache>/quarantine)
    Verify(VerifyArgs),
    /// Move cache entries that no manifest under the experiments tree reaches (any profile) to <cache>/trash; clear debris of killed runs
    Gc(GcArgs),
}

// `reproduce-figure`
#[derive(Args, Debug)]
pub struct ReproduceFigureArgs {
    /// Experiment ids, globs over ids ('fig2*'), or `all`
    #[arg(required = true, value_name = "TARGET")]
    pub targets: Vec<String>,
    #[arg(long, default_value = spec::DEFAULT_PROFILE)]
    pub profile: String,
    /// Recompute even cached results
    #[arg(long)]
    pub force: bool,
    /// List what would be computed (as `status` does) and stop
    #[arg(long, short = 'n')]
    pub dry_run: bool,
    /// With -n: print the dry run as JSON (as `status --json`)
    #[arg(long, requires = "dry_run")]
    pub json: bool,
    /// When a target fails, finish the others, then exit 2
    #[arg(long)]
    pub keep_going: bool,
    /// Compute nothing: redraw every target from cached results (an error names what is missing)
    #[arg(long, conflicts_with_all = ["force", "dry_run"])]
    pub redraw_only: bool,
    /// Where missing runs are computed: here, or as a Slurm job array
    #[arg(long, value_enum, default_value = "local")]
    pub executor: Executor,
    /// Slurm: runs per array task
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    pub chunk: u64,
    /// Slurm: extra sbatch arguments, e.g. "--partition=short --cpus-per-task=4"
    #[arg(long, allow_hyphen_values = true, value_name = "ARGS")]
    pub sbatch_args: Option<String>,
    /// Slurm: wait for the job to end, then draw the figure
    #[arg(long)]
    pub wait: bool,
}

// `plan`
#[derive(Args, Debug)]
pub struct PlanArgs {
    /// Experiment id, or `all`
    pub which: String,
    #[arg(long, default_value = spec::DEFAULT_PROFILE)]
    pub profile: String,
    /// Print the plan itself instead of its path
    #[arg(long)]
    pub json: bool,
}

// `run-hash`
#[derive(Args, Debug)]
pub struct RunHashArgs {
    /// Hashes to compute [default with --task-index: that task's share of the plan]
    pub hashes: Vec<String>,
    /// The plan the hashes come from
    #[arg(long)]
    pub plan: Option<PathBuf>,
    /// Run the plan's runs task-index·chunk … task-index·chunk + chunk − 1
    #[arg(long, requires = "plan")]
    pub task_index: Option<usize>,
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    pub chunk: u64,
    /// Without --plan: the profile to look the hashes up under
    #[arg(long, default_value = spec::DEFAULT_PROFILE)]
    pub profile: String,
}

// `run`
#[derive(Args, Debug)]
pub struct RunArgs {
    pub manifest: PathBuf,
    #[arg(long, default_value = spec::DEFAULT_PROFILE)]
    pub profile: String,
    #[arg(long)]
    pub force: bool,
    /// JSON: {schema_version, runs: [{label, kind, hash, path, status, wall_time_s[, analysis]}]}
    #[arg(long)]
    pub json: bool,
    /// Classify each simulation (state, pattern, growth, period, wave speed)
    #[arg(long)]
    pub analyse: bool,
    /// With --analyse: also the pattern of every K-th saved frame (rings, cells, diamonds: when each appears)
    #[arg(long, value_name = "K", requires = "analyse")]
    pub timeline: Option<usize>,
}

// `list`
#[derive(Args, Debug)]
pub struct ListArgs {
    #[arg(long, default_value = spec::DEFAULT_PROFILE)]
    pub profile: String,
    #[arg(long)]
    pub json: bool,
}

// `report`
#[derive(Args, Debug)]
pub struct ReportArgs {
    #[arg(long, default_value = spec::DEFAULT_PROFILE)]
    pub profile: String,
}

// `status`
#[derive(Args, Debug)]
pub struct StatusArgs {
    /// Experiment ids, globs over ids ('fig2*'), or `all`
    #[arg(required = true, value_name = "TARGET")]
    pub targets: Vec<String>,
    #[arg(long, default_value = spec::DEFAULT_PROFILE)]
    pub profile: String,
    #[arg(long)]
    pub json: bool,
}

// `regression-check`
#[derive(Args, Debug)]
pub struct RegressionCheckArgs {
    /// One experiment id [default: all]
    pub id: Option<String>,
    /// Check what the cache holds instead of recomputing
    #[arg(long)]
    pub cached: bool,
    #[arg(long, default_value = spec::DEFAULT_PROFILE)]
    pub profile: String,
}

// `bless`
#[derive(Args, Debug)]
pub struct BlessArgs {
    pub which: String,
    #[arg(long, default_value = spec::DEFAULT_PROFILE)]
    pub profile: String,
}

// `bench`
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Fewer steps: a smoke test of the benchmark itself
    #[arg(long)]
    pub quick: bool,
    /// Instead: measure whether an exponential integrator on fd2's Fourier-diagonal linear part could
    /// beat fd2-rkc2, from the last frame of this simulation result (docs/solver.md, "Why there is no exponential integrator")
    #[arg(long, value_name = "RESULT.h5")]
    pub exponential: Option<std::path::PathBuf>,
    /// Instead: a sweep's throughput, one thread per run side by side against all threads one run after
    /// another, grid by grid (what the executor's choice stands on)
    #[arg(long, conflicts_with = "exponential")]
    pub side_by_side: bool,
    /// With --exponential: the ETD2RK steps to try
    #[arg(long, value_delimiter = ',', default_values_t = [2.0, 5.0, 7.0, 10.0, 50.0], requires = "exponential")]
    pub steps: Vec<f64>,
    /// With --exponential: the model time each ETD2RK run covers
    #[arg(long, default_value_t = 500.0, requires = "exponential")]
    pub span: f64,
}

// `movie`
#[derive(Args, Debug)]
pub struct MovieArgs {
    /// Experiment id, the path of a manifest anywhere on disk, or a run's content hash (8+ leading hex digits)
    pub experiment: String,
    /// The sweep point, by its label [default: the only point]
    #[arg(long)]
    pub point: Option<String>,
    #[arg(long, default_value = spec::DEFAULT_PROFILE)]
    pub profile: String,
    /// Frames per second
    #[arg(long, default_value_t = 12, value_parser = clap::value_parser!(u32).range(1..=60))]
    pub fps: u32,
    /// Output file [default: <figures>/[<profile>/]<id>[-<point>].mp4 or .png]
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write an animated PNG even when ffmpeg is present
    #[arg(long)]
    pub apng: bool,
}

// `paraview`
#[derive(Args, Debug)]
pub struct ParaviewArgs {
    /// Experiment id, the path of a manifest anywhere on disk, or a run's content hash (8+ leading hex digits)
    pub experiment: String,
    /// The sweep point, by its label [default: the only point]
    #[arg(long)]
    pub point: Option<String>,
    #[arg(long, default_value = spec::DEFAULT_PROFILE)]
    pub profile: String,
}

// `fixture`
#[derive(Args, Debug)]
pub struct FixtureArgs {
    /// A simulation result file (cache/runs/<hash>.h5)
    pub result: PathBuf,
    /// Where to write the copy
    pub out: PathBuf,
    /// Keep every K-th series row (and the last)
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..))]
    pub every: u64,
}

// `verify`
#[derive(Args, Debug)]
pub struct VerifyArgs {
    /// Vouch for results written before digests existed (format 1): give them the digest of their present content
    #[arg(long)]
    pub adopt: bool,
    /// JSON: {schema_version, results: [{hash, kind, experiment, state, reason, moved_to}]}
    #[arg(long)]
    pub json: bool,
}

// `gc`
#[derive(Args, Debug)]
pub struct GcArgs {
    /// List only
    #[arg(long)]
    pub dry_run: bool,
    /// Also empty the trash
    #[arg(long)]
    pub purge: bool,
}
