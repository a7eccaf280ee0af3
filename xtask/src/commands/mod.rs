//! One module per command, each with `run(ctx, args)` returning the exit
//! code; `crate::flags` declares their arguments and `crate::cli` only
//! parses and dispatches.

pub mod bench;
pub mod bless;
pub mod fixture;
pub mod gc;
pub mod list;
pub mod movie;
pub mod paraview;
pub mod plan;
pub mod regression_check;
pub mod report;
pub mod reproduce;
pub mod run;
pub mod run_hash;
pub mod status;
pub mod verify;

pub(crate) use crate::terminal::print_json;

/// The workspace this binary was built from (`xtask/..`).
pub(crate) fn workspace_root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the workspace")
        .to_path_buf()
}
