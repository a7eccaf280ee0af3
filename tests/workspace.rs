//! The workspace's integration tests, one module per file: the CLI end to
//! end, manifests, hashing, the pipeline, figures, result files, the Slurm
//! executor, the gallery, docs and tidiness. One binary (see
//! `tests/Cargo.toml`); `cargo test --release -p workspace-tests --test
//! workspace <module>::` runs one file's tests. The attack list is its own
//! binary (`attack.rs`).

mod classifier_runs;
mod cli_targets;
mod docs;
mod dry_run;
mod equivalence;
mod extending;
mod figure_files;
mod gallery;
mod hashing;
mod integrity;
mod malformed;
mod movie;
mod panels;
mod pipeline;
mod regression_check;
mod self_describing;
mod simulation;
mod slurm;
mod tidy;
mod xdmf;
