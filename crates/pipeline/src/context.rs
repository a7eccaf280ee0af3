//! Where things live: the workspace, manifests, cache, figures and
//! regression data, each overridable from the command line or environment.

use crate::control::Control;
use std::path::{Path, PathBuf};
use store::BuildInfo;

/// Paths and process-wide facts shared by every command.
#[derive(Clone, Debug)]
pub struct Context {
    pub root: PathBuf,
    pub experiments: PathBuf,
    pub cache: PathBuf,
    pub figures: PathBuf,
    pub regression: PathBuf,
    pub build: BuildInfo,
    pub quiet: bool,
    /// `--set key=value`: applied to every manifest after its profile.
    pub overrides: spec::Overrides,
    /// Interruption, threads and the progress display.
    pub control: Control,
}

impl Context {
    /// The workspace at `root` in its standard layout (`experiments/`,
    /// `cache/`, `figures/`, `tests/regression/`), quiet, never interrupted
    /// and on the current rayon pool: what a script or a test starts from,
    /// changing the fields it needs.
    pub fn in_workspace(root: &Path) -> Context {
        Context {
            root: root.to_path_buf(),
            experiments: root.join("experiments"),
            cache: root.join("cache"),
            figures: root.join("figures"),
            regression: root.join("tests").join("regression"),
            build: BuildInfo::collect(root),
            quiet: true,
            overrides: spec::Overrides::default(),
            control: Control::quiet(),
        }
    }

    pub fn figure_stem(&self, id: &str, profile: &str) -> PathBuf {
        if profile == spec::DEFAULT_PROFILE {
            self.figures.join(id)
        } else {
            self.figures.join(profile).join(id)
        }
    }

    /// Where `regression-check` keeps its fresh caches, `<pid>.<random>`
    /// each: in the system's temporary directory (a fresh check never
    /// touches the user's cache), under a name of ours so that `gc` finds
    /// one a kill left.
    pub(crate) fn regression_scratch(&self) -> PathBuf {
        std::env::temp_dir().join("active-shell-regression-check")
    }

    pub fn regression_file(&self, id: &str) -> PathBuf {
        self.regression.join(format!("{id}.json"))
    }

    /// Prints a status line on stderr unless `--quiet`.
    pub fn say(&self, msg: impl AsRef<str>) {
        if !self.quiet {
            eprintln!("{}", msg.as_ref());
        }
    }
}
