//! `cargo xtask`: the command line of the figure pipeline (the `pipeline`
//! crate). Here are the flags and the commands (parse, call, print, exit
//! code), the signal handlers, the terminal's progress display and the
//! benchmarks; every stage, reduction and product is in `pipeline`.

pub mod bench;
mod bench_exponential;
mod bench_precision;
mod bench_side_by_side;
pub mod cli;
pub mod commands;
pub mod flags;
pub mod progress;
pub mod run_progress;
pub mod signals;
pub mod terminal;
