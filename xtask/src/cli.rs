//! The command line: parse (`crate::flags`), set up the context, dispatch to
//! `crate::commands`. Exit codes: 0 success, 1 a check failed, 2 bad input
//! (manifest, arguments) or an error while computing; 130/143 after
//! SIGINT/SIGTERM.

use crate::commands;
use crate::flags::{Cli, Command};
use anyhow::{bail, Result};
use clap::Parser;
use pipeline::Context;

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
        // Finished, but a signal came meanwhile: not a success to a script.
        Ok(code) => match crate::signals::received() {
            Some(sig) => {
                eprintln!(
                    "{}",
                    crate::signals::note().unwrap_or_else(|| "interrupted (what had finished is kept)".into())
                );
                crate::signals::exit_code(sig)
            }
            None => code,
        },
        Err(e) => match crate::signals::received() {
            // A run stopped on a signal says where; other work just stops.
            Some(sig) => {
                let stopped = e.chain().find_map(|c| {
                    c.downcast_ref::<solver::RunError>()
                        .filter(|r| matches!(r, solver::RunError::Interrupted { .. }))
                        .map(|r| r.to_string())
                });
                let said = crate::signals::note().or(stopped);
                eprintln!("{}", said.unwrap_or_else(|| "interrupted; rerun to resume".into()));
                crate::signals::exit_code(sig)
            }
            None => {
                eprintln!("error: {}", crate::terminal::describe(&e));
                2
            }
        },
    }
}

fn context(cli: &Cli) -> Context {
    let defaults = Context::in_workspace(&commands::workspace_root());
    Context {
        experiments: cli.experiments.clone().unwrap_or(defaults.experiments),
        cache: cli.cache_dir.clone().unwrap_or(defaults.cache),
        figures: cli.figures_dir.clone().unwrap_or(defaults.figures),
        regression: cli.regression_dir.clone().unwrap_or(defaults.regression),
        quiet: cli.quiet,
        control: pipeline::Control {
            interrupt: &crate::signals::RECEIVED,
            threads: rayon::current_num_threads(),
            display: std::sync::Arc::new(crate::progress::Terminal {
                quiet: cli.quiet,
                bars: indicatif::MultiProgress::new(),
            }),
        },
        ..defaults
    }
}

fn run(cli: Cli) -> Result<i32> {
    if let Some(n) = cli.threads {
        if n == 0 {
            bail!("--threads: expected a positive integer, got 0");
        }
        // More threads than this only oversubscribes the cores (the kernels
        // split a grid into per-thread strips): hundreds of OS threads
        // for nothing, or a failed spawn mid-run.
        let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
        let max = (4 * cores).max(64);
        if n > max {
            bail!("--threads {n}: at most {max} on this machine ({cores} cores; results do not depend on the count)");
        }
        rayon::ThreadPoolBuilder::new().num_threads(n).build_global()?;
    }
    let mut ctx = context(&cli);
    ctx.overrides = spec::Overrides::parse(&cli.set)?;
    let as_written = matches!(
        cli.command,
        Command::Gc(_) | Command::Bless(_) | Command::RegressionCheck(_)
    );
    if !ctx.overrides.is_empty() && as_written {
        bail!("--set: gc, bless and regression-check work on the manifests as written; leave out --set");
    }
    crate::signals::install(vec![ctx.cache.join("runs"), ctx.figures.clone()]);
    match cli.command {
        Command::ReproduceFigure(a) => commands::reproduce::run(&ctx, a),
        Command::Plan(a) => commands::plan::run(&ctx, a),
        Command::RunHash(a) => commands::run_hash::run(&ctx, a),
        Command::Run(a) => commands::run::run(&ctx, a),
        Command::List(a) => commands::list::run(&ctx, a),
        Command::Status(a) => commands::status::run(&ctx, a),
        Command::Report(a) => commands::report::run(&ctx, a),
        Command::RegressionCheck(a) => commands::regression_check::run(&ctx, a),
        Command::Bless(a) => commands::bless::run(&ctx, a),
        Command::Gc(a) => commands::gc::run(&ctx, a),
        Command::Bench(a) => commands::bench::run(a),
        Command::Verify(a) => commands::verify::run(&ctx, a),
        Command::Movie(a) => commands::movie::run(&ctx, a),
        Command::Paraview(a) => commands::paraview::run(&ctx, a),
        Command::Fixture(a) => commands::fixture::run(&ctx, a),
    }
}
