//! Helpers for the workspace tests: a scratch workspace (experiments, cache,
//! figures in a temporary directory) and a runner for the CLI binary.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The repository root.
pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf()
}

pub struct Run {
    pub code: i32,
    pub stdout: String,
    pub stderr: String,
}

impl Run {
    pub fn ok(self) -> Run {
        assert_eq!(
            self.code, 0,
            "command failed\nstdout:\n{}\nstderr:\n{}",
            self.stdout, self.stderr
        );
        self
    }
}

/// A temporary workspace: `experiments/`, `cache/`, `figures/` and, unless
/// told otherwise, the repository's own regression data.
pub struct Scratch {
    pub dir: tempfile::TempDir,
    pub regression: PathBuf,
    bin: PathBuf,
}

/// `scratch!["fig1d….toml", …]`: a [`Scratch`] running this package's CLI
/// binary (whose path only integration tests know at compile time).
#[macro_export]
macro_rules! scratch {
    ($($m:expr),* $(,)?) => {
        $crate::Scratch::new(env!("CARGO_BIN_EXE_active-shell"), &[$($m),*])
    };
}

impl Scratch {
    /// With copies of the named manifests from `experiments/`.
    pub fn new(bin: &str, manifests: &[&str]) -> Scratch {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("experiments")).unwrap();
        for m in manifests {
            std::fs::copy(
                repo().join("experiments").join(m),
                dir.path().join("experiments").join(m),
            )
            .unwrap();
        }
        Scratch {
            dir,
            regression: repo().join("tests").join("regression"),
            bin: PathBuf::from(bin),
        }
    }

    pub fn path(&self, rel: &str) -> PathBuf {
        self.dir.path().join(rel)
    }

    pub fn manifest(&self, name: &str) -> PathBuf {
        self.path("experiments").join(name)
    }

    /// Replaces `from` by `to` in a manifest; panics if `from` is absent.
    pub fn edit(&self, name: &str, from: &str, to: &str) {
        let p = self.manifest(name);
        let text = std::fs::read_to_string(&p).unwrap();
        assert!(text.contains(from), "{name} has no {from:?}");
        std::fs::write(&p, text.replacen(from, to, 1)).unwrap();
    }

    pub fn cli(&self, args: &[&str]) -> Run {
        self.cli_env(args, &[])
    }

    pub fn cli_env(&self, args: &[&str], env: &[(&str, &str)]) -> Run {
        let mut cmd = Command::new(&self.bin);
        cmd.arg("--experiments").arg(self.path("experiments"));
        cmd.arg("--cache-dir").arg(self.path("cache"));
        cmd.arg("--figures-dir").arg(self.path("figures"));
        cmd.arg("--regression-dir").arg(&self.regression);
        cmd.arg("--quiet");
        cmd.args(args);
        for (k, v) in env {
            cmd.env(k, v);
        }
        let out = cmd.output().expect("run the CLI");
        Run {
            code: out.status.code().unwrap_or(-1),
            stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
            stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        }
    }
}

/// A result file opened read-write for tampering, closed completely on drop
/// (so the next process sees every change).
pub fn open_rw(p: &Path) -> hdf5::File {
    store::open_h5(p, store::H5Mode::ReadWrite).unwrap()
}

/// Tampering: one value of `/series/w_rms` scaled by 1.0001.
pub fn tamper_w_rms(p: &Path) {
    let f = open_rw(p);
    let d = f.dataset("series/w_rms").unwrap();
    let mut v = d.read_raw::<f64>().unwrap();
    v[3] *= 1.0001;
    d.write_raw(&v).unwrap();
}

/// Runs `tests/<script>` with the test Python and `args`; its stdout, or
/// `None` when it exits 3 (a module it needs is missing: a skip, said on
/// stderr with `installs`, what `make test` puts in the environment).
/// Any other failure panics with the script's output.
///
/// `make test` puts the modules in `target/test-python` (PEP 668 forbids
/// pip in Debian's Python); a plain `cargo test` falls back to the system's
/// python3.
pub fn run_test_python<S: AsRef<std::ffi::OsStr>>(script: &str, args: &[S], installs: &str) -> Option<String> {
    let venv = repo().join("target/test-python/bin/python3");
    let python = if venv.exists() { venv } else { "python3".into() };
    let out = Command::new(&python)
        .arg(repo().join("tests").join(script))
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("{}: {e}", python.display()));
    let said = String::from_utf8_lossy(&out.stdout).into_owned();
    if out.status.code() == Some(3) {
        eprintln!("skipped: {said} (make test installs {installs})");
        return None;
    }
    assert!(
        out.status.success(),
        "{script}: {said}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    Some(said)
}
