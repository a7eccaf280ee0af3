//! The figure pipeline: manifests → content-hashed results → observables →
//! figures and regression checks. `cli` is the command line; the other
//! modules are the stages, usable from tests without a subprocess.

pub mod analyse;
pub mod bench;
mod bench_exponential;
pub mod catalog;
pub mod cli;
pub mod commands;
pub mod compute;
pub mod context;
pub mod dry_run;
pub mod fixture;
pub mod flags;
pub mod gc;
pub mod job;
pub mod linear_panels;
pub mod movie;
pub mod observables;
pub mod panels;
pub mod pipeline;
pub mod plan;
pub mod progress;
pub mod regression;
pub mod render;
pub mod report;
pub mod resolved;
pub mod run_progress;
pub mod selection;
pub mod signals;
pub mod simulate;
pub mod slurm;
pub mod speed;
pub mod terminal;
pub mod xdmf;
