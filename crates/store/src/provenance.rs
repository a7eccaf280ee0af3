//! Provenance attributes carried by every result file: enough to say which
//! code, on which machine, from which manifest, produced these numbers.

use std::path::Path;
use std::process::Command;
use std::time::SystemTime;

crate::root_attrs! {
    /// Facts about the build and checkout, collected once per process.
    #[derive(Clone, Debug, PartialEq)]
    pub struct BuildInfo {
        pub crate_version: String = "crate_version",
        pub rustc_version: String = "rustc_version",
        /// `git rev-parse HEAD` of the workspace, or `"unknown"` outside a checkout.
        pub git_commit: String = "git_commit",
        /// Uncommitted changes in the checkout; `None` (no attribute) outside one.
        pub git_dirty: Option<bool> = "git_dirty",
        pub host: String = "host",
    }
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

crate::root_attrs! {
    /// Everything written as attributes on a result's root group, read back
    /// by [`Provenance::read`] from the same table.
    #[derive(Clone, Debug, PartialEq)]
    pub struct Provenance {
        pub hash: String = "hash",
        pub kind: String = "kind",
        pub numerics_version: u32 = "numerics_version",
        /// Canonical JSON of the resolved spec (the hashed value).
        pub resolved_spec: String = "resolved_spec",
        pub experiment_id: String = "experiment_id",
        pub profile: String = "profile",
        pub manifest_path: String = "manifest_path",
        pub manifest_text: String = "manifest_text",
        /// Command-line overrides applied after the profile (`key=value`, one a
        /// line; empty when none, and in files written before overrides existed).
        pub overrides: String = "overrides" or String::new(),
        pub threads: usize = "threads",
        pub wall_time_s: f64 = "wall_time_s",
        /// RFC 3339, UTC.
        pub created_utc: String = "created_utc",
    }
    nested {
        pub build: BuildInfo,
    }
}

/// Current time as RFC 3339 UTC, second precision.
pub fn now_utc() -> String {
    humantime::format_rfc3339_seconds(SystemTime::now()).to_string()
}

impl Provenance {
    /// The provenance a result file carries.
    pub fn read(r: &crate::ResultReader) -> Result<Provenance, crate::StoreError> {
        crate::attrs::RootAttrs::read_attrs(r)
    }

    /// Writes it on the root group of `w`.
    pub(crate) fn write(&self, w: &crate::ResultWriter) -> Result<(), crate::StoreError> {
        crate::attrs::RootAttrs::write_attrs(self, w)
    }
}
