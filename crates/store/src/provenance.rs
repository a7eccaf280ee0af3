//! Provenance attributes carried by every result file: enough to say which
//! code, on which machine, from which manifest, produced these numbers.

use std::path::Path;
use std::process::Command;
use std::time::SystemTime;

/// Facts about the build and checkout, collected once per process.
#[derive(Clone, Debug, PartialEq)]
pub struct BuildInfo {
    pub crate_version: String,
    pub rustc_version: String,
    /// `git rev-parse HEAD` of the workspace, or `"unknown"` outside a checkout.
    pub git_commit: String,
    /// Uncommitted changes in the checkout; `None` outside one.
    pub git_dirty: Option<bool>,
    pub host: String,
}

fn git(dir: &Path, args: &[&str]) -> Option<String> {
    let out = Command::new("git").arg("-C").arg(dir).args(args).output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

/// The machine's host name, without a dependency: the kernel publishes it.
pub(crate) fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|s| s.trim().to_string())
        .ok()
        .filter(|s| !s.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "unknown".into())
}

impl BuildInfo {
    pub fn collect(workspace: &Path) -> BuildInfo {
        let commit = git(workspace, &["rev-parse", "HEAD"]);
        let dirty = commit
            .as_ref()
            .and_then(|_| git(workspace, &["status", "--porcelain", "--untracked-files=no"]))
            .map(|s| !s.is_empty());
        BuildInfo {
            crate_version: env!("CARGO_PKG_VERSION").to_string(),
            rustc_version: env!("STORE_RUSTC_VERSION").to_string(),
            git_commit: commit.unwrap_or_else(|| "unknown".into()),
            git_dirty: dirty,
            host: host_name(),
        }
    }
}

/// Everything written as attributes on a result's root group.
#[derive(Clone, Debug, PartialEq)]
pub struct Provenance {
    pub hash: String,
    pub kind: String,
    pub numerics_version: u32,
    /// Canonical JSON of the resolved spec (the hashed value).
    pub resolved_spec: String,
    pub experiment_id: String,
    pub profile: String,
    pub manifest_path: String,
    pub manifest_text: String,
    /// Command-line overrides applied after the profile (`key=value`, one a
    /// line; empty when none).
    pub overrides: String,
    pub threads: usize,
    pub wall_time_s: f64,
    /// RFC 3339, UTC.
    pub created_utc: String,
    pub build: BuildInfo,
}

/// Current time as RFC 3339 UTC, second precision.
pub fn now_utc() -> String {
    humantime::format_rfc3339_seconds(SystemTime::now()).to_string()
}

impl Provenance {
    /// `(name, value)` pairs of the string attributes (`git_dirty`, a
    /// flag, is written apart).
    pub(crate) fn string_attrs(&self) -> Vec<(&'static str, String)> {
        vec![
            ("hash", self.hash.clone()),
            ("kind", self.kind.clone()),
            ("resolved_spec", self.resolved_spec.clone()),
            ("experiment_id", self.experiment_id.clone()),
            ("profile", self.profile.clone()),
            ("manifest_path", self.manifest_path.clone()),
            ("manifest_text", self.manifest_text.clone()),
            ("overrides", self.overrides.clone()),
            ("created_utc", self.created_utc.clone()),
            ("crate_version", self.build.crate_version.clone()),
            ("rustc_version", self.build.rustc_version.clone()),
            ("git_commit", self.build.git_commit.clone()),
            ("host", self.build.host.clone()),
        ]
    }
}
