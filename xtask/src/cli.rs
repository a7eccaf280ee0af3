//! The command line: parse (`crate::flags`), set up the context, dispatch to
//! `crate::commands`. Exit codes: 0 success, 1 a check failed, 2 bad input
//! (manifest, arguments) or an error while computing; 130/143 after
//! SIGINT/SIGTERM.

use crate::commands;
use crate::context::{workspace_root, Context};
use crate::flags::{Cli, Command};
use anyhow::{bail, Result};
use clap::Parser;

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
                eprintln!("error: {}", describe(&e));
                2
            }
        },
    }
}

/// An error chain as one line for a person: each cause once (an error
/// whose text already holds its source's is not followed by it again —
/// `{e:#}` printed such causes twice), HDF5's stack of calls cut to what
/// failed and why, and any word longer than 256 characters (a pasted value
/// of 100 000 digits) cut to its start and length; paths stay whole.
pub fn describe(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let msg = condense(&cause.to_string());
        if msg.is_empty() || out.contains(&msg) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&msg);
    }
    out
}

/// At most this many characters of one error line.
const MAX_ERROR_CHARS: usize = 1500;

fn condense(msg: &str) -> String {
    let mut words: Vec<String> = msg
        .split(' ')
        .map(|w| {
            let n = w.chars().count();
            if n > 256 {
                format!("{}… ({n} characters)", w.chars().take(60).collect::<String>())
            } else {
                w.to_string()
            }
        })
        .collect();
    // HDF5 reports its whole call stack ("H5Dwrite(): … : H5FD_sec2_write():
    // … errno = 28, …"): the first call and the system's reason say it.
    let text = words.join(" ");
    let hdf5_calls: Vec<&str> = text
        .split(": ")
        .filter(|p| p.contains("(): ") || p.ends_with("()"))
        .collect();
    if hdf5_calls.len() > 3 {
        let parts: Vec<&str> = text.split(": ").collect();
        let reason = parts
            .iter()
            .rev()
            .find(|p| p.contains("errno") || p.contains("error message"))
            .copied();
        let first = parts.iter().take(2).copied().collect::<Vec<_>>().join(": ");
        words = vec![match reason {
            Some(r) if !first.contains(r) => format!("{first}: … {r}"),
            _ => first,
        }];
    }
    let mut s = words.join(" ");
    // HDF5's low-level write report ("file write failed: time = …,
    // filename = …, file descriptor = 6, errno = 28, error message = 'No
    // space left on device', buf = 0x…, …"): the system's words say it.
    if let (Some(at), Some(m)) = (s.find(": time = "), s.find("error message = '")) {
        let reason = s[m + 17..].split('\'').next().unwrap_or("").to_string();
        let errno = s
            .split("errno = ")
            .nth(1)
            .and_then(|e| e.split(',').next())
            .unwrap_or("?")
            .to_string();
        s = format!("{}: {reason} (errno {errno})", &s[..at]);
    }
    if s.chars().count() > MAX_ERROR_CHARS {
        s = format!(
            "{}… (cut at {MAX_ERROR_CHARS} characters)",
            s.chars().take(MAX_ERROR_CHARS).collect::<String>()
        );
    }
    s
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
        overrides: spec::Overrides::default(),
        root,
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

#[cfg(test)]
mod tests {
    /// HDF5's report of a full disk, as a 1.5 MB tmpfs gave it: one line
    /// with what failed and the system's reason, not 600 characters.
    #[test]
    fn an_hdf5_disk_full_report_is_cut_to_what_failed_and_why() {
        let raw = "/c/runs/.a.h5.1.2.26.partial: HDF5: H5Fflush(): unable to flush file's cached information: file write failed: time = Mon Dec 21 17:02:27 2026\n, filename = '/c/runs/.a.h5.1.2.26.partial', file descriptor = 6, errno = 28, error message = 'No space left on device', buf = 0x55698e38edd0, total write size = 2688, bytes this sub-write = 2688, bytes actually written = 18446744073709551615, offset = 0";
        assert_eq!(
            super::condense(raw),
            "/c/runs/.a.h5.1.2.26.partial: HDF5: H5Fflush(): unable to flush file's cached information: file write failed: No space left on device (errno 28)"
        );
    }

    #[test]
    fn a_huge_value_is_cut_and_a_cause_already_said_is_not_repeated() {
        let digits = "1".repeat(100_000);
        let inner = std::io::Error::other(format!("bad value {digits}"));
        let outer = anyhow::Error::new(inner).context(format!("--set model.zeta={digits}"));
        let said = super::describe(&outer);
        assert!(said.len() < 400, "{} bytes", said.len());
        assert_eq!(said.matches(" characters)").count(), 2, "{said}");
        let io = std::io::Error::other("disk full");
        let e = anyhow::Error::new(io).context("writing x: disk full");
        assert_eq!(super::describe(&e), "writing x: disk full");
    }
}
